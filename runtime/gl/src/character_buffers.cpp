#include "latticeskin/gl/character_buffers.h"
#include "latticeskin/common/memory.h"

#include <algorithm>

#include "latticeskin/anim/skinning.h"
#include "latticeskin/gl/renderer.h"

namespace latticeskin::gl {

namespace {

// The GPU programs index a cell's 4x4x4 block without wrapping, so a lattice with a periodic
// axis (a cylinder or sphere, offline/generators.h) is refused rather than drawn wrong.
Result<LatticeShape> shape_of(const lattice::LatticeDims& dims, std::uint32_t skeleton_lattice) {
    if (dims.periodic != 0) {
        return unsupported(
            format("skeleton lattice %u: the %ux%ux%u lattice wraps (periodic axes 0x%x), which "
                   "the GPU FFD "
                   "programs do not support; deform it on the CPU (CharacterInstance::deform)",
                   skeleton_lattice, dims.nx, dims.ny, dims.nz, unsigned(dims.periodic)));
    }
    return LatticeShape{static_cast<int>(dims.nx), static_cast<int>(dims.ny),
                        static_cast<int>(dims.nz)};
}

// Area-weighted vertex normals of a triangle list (for primitives that have none).
void face_normals(std::span<const glm::vec3> positions, std::span<const std::uint32_t> indices,
                  std::span<glm::vec3> normals) {
    std::fill(normals.begin(), normals.end(), glm::vec3(0.0f));
    for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
        const glm::vec3 a = positions[indices[i]], b = positions[indices[i + 1]],
                        c = positions[indices[i + 2]];
        const glm::vec3 n = glm::cross(b - a, c - a);
        for (std::size_t k = 0; k < 3; ++k)
            normals[indices[i + k]] += n;
    }
    for (glm::vec3& n : normals) {
        const float length = glm::length(n);
        n = length > 0.0f ? n / length : glm::vec3(0.0f, 1.0f, 0.0f);
    }
}

}  // namespace

// A lattice-bound primitive: its LatticeMesh and the morph scratch of its directly skinned
// vertices.
struct LatticeDraw {
    LatticeDraw(std::uint32_t primitive_, std::uint32_t lattice_primitive_, LatticeMesh mesh_)
        : primitive(primitive_), lattice_primitive(lattice_primitive_), mesh(std::move(mesh_)) {}

    std::uint32_t primitive = 0;          // into CharacterBuffers::Impl::primitives
    std::uint32_t lattice_primitive = 0;  // into CharacterAsset::primitives()
    LatticeMesh mesh;
    bool uploaded = false;
    bool refined = false;  // the last upload was of a refinement's output
    Vector<glm::vec3> morphed_positions, morphed_normals;
};

// A rigid (node-animated) primitive's rest data as uploaded.
struct RigidDraw {
    RigidDraw(std::uint32_t primitive_, std::uint32_t joint_, MeshBuffers mesh_)
        : primitive(primitive_), joint(joint_), mesh(std::move(mesh_)) {}

    std::uint32_t primitive = 0;  // into CharacterBuffers::Impl::primitives
    std::uint32_t joint = 0;
    MeshBuffers mesh;
    bool computed_normals = false;  // the primitive has none: area-weighted face normals
    Vector<glm::vec3> positions, normals;
    Vector<glm::vec2> uvs;
    Vector<float> weights;  // the morph weights uploaded
    bool uploaded = false;
};

struct CharacterBuffers::Impl {
    const character::CharacterAsset* asset = nullptr;
    Vector<DeformerBuffers> deformers;  // per skeleton lattice
    Vector<CharacterPrimitive> primitives;
    Vector<std::int32_t> lattice_draw_of;  // per primitive, into lattice_draws or -1
    Vector<LatticeDraw> lattice_draws;
    Vector<RigidDraw> rigid_draws;

    Status update(LatticeDraw& draw, const character::CharacterInstance& instance);
    Status update(RigidDraw& draw, const character::CharacterInstance& instance);
};

Status CharacterBuffers::Impl::update(LatticeDraw& draw,
                                      const character::CharacterInstance& instance) {
    CharacterPrimitive& p = primitives[draw.primitive];
    const character::LatticePrimitive& lp = asset->primitives()[draw.lattice_primitive];
    // A refinement starts from the primitive's own triangles and reports every change since;
    // when the instance stops refining, the own triangles are uploaded again.
    LatticeMeshAttributes attributes;
    attributes.base_uv1 = lp.refine_mesh.corner_uv1();
    attributes.base_colors = lp.refine_mesh.corner_colors();
    if (const refine::RefineInstance* refinement = instance.refinement(draw.lattice_primitive)) {
        attributes.added_uv1 = refinement->added_uv1();
        attributes.added_colors = refinement->added_colors();
        LATTICESKIN_RETURN_IF_ERROR(
            draw.mesh.update(lp.refine_mesh.corners(), refinement->added_vertices(),
                             refinement->dirty_vertex_ranges(), refinement->indices(),
                             refinement->dirty_index_ranges(), attributes));
        draw.refined = true;
    } else if (!draw.uploaded || draw.refined) {
        const std::span<const std::uint32_t> indices =
            asset->model().meshes[lp.mesh].primitives[lp.primitive].indices;
        const refine::IndexRange vertices{0, static_cast<std::uint32_t>(lp.embeddings.size())};
        const refine::IndexRange triangles{0, static_cast<std::uint32_t>(indices.size())};
        LATTICESKIN_RETURN_IF_ERROR(draw.mesh.update(lp.refine_mesh.corners(), {},
                                                     std::span(&vertices, 1), indices,
                                                     std::span(&triangles, 1), attributes));
        draw.refined = false;
    }
    draw.uploaded = true;
    for (int k = 0; k < kDeformationCount; ++k)
        p.vertices[k] = draw.mesh.vertices(static_cast<Deformation>(k));

    const anim::Primitive& part = lp.direct_part;
    if (part.morph_targets.empty()) return {};
    // The GPU programs skin the uploaded rest data: give them the morphed one.
    anim::MorphJob morph;
    morph.targets = part.morph_targets;
    morph.weights = instance.animation().morph_weights(p.mesh_instance);
    morph.positions = part.positions;
    morph.normals = part.normals;
    morph.out_positions = draw.morphed_positions;
    morph.out_normals = draw.morphed_normals;
    LATTICESKIN_RETURN_IF_ERROR(morph.validate());
    morph.run();
    return draw.mesh.set_rest(lp.direct_vertices, draw.morphed_positions, draw.morphed_normals);
}

Status CharacterBuffers::Impl::update(RigidDraw& draw,
                                      const character::CharacterInstance& instance) {
    CharacterPrimitive& p = primitives[draw.primitive];
    p.node_matrix = instance.animation().model_matrices()[draw.joint];
    const anim::Model& model = asset->model();
    const anim::Primitive& primitive =
        model.meshes[model.mesh_instances[p.mesh_instance].mesh].primitives[p.primitive];
    const std::span<const float> weights = instance.animation().morph_weights(p.mesh_instance);
    const bool morphed = !primitive.morph_targets.empty();
    if (draw.uploaded && (!morphed || std::equal(weights.begin(), weights.end(),
                                                 draw.weights.begin(), draw.weights.end()))) {
        return {};
    }
    if (morphed) {
        anim::MorphJob morph;
        morph.targets = primitive.morph_targets;
        morph.weights = weights;
        morph.positions = primitive.positions;
        morph.out_positions = draw.positions;
        if (!draw.computed_normals) {
            morph.normals = primitive.normals;
            morph.out_normals = draw.normals;
        }
        LATTICESKIN_RETURN_IF_ERROR(morph.validate());
        morph.run();
        std::copy(weights.begin(), weights.end(), draw.weights.begin());
    }
    if (draw.computed_normals) face_normals(draw.positions, primitive.indices, draw.normals);
    VertexStreams streams;
    streams.positions = draw.positions;
    streams.normals = draw.normals;
    streams.uvs = draw.uvs;
    streams.uv1 = primitive.uv1;
    streams.colors = primitive.colors;
    const VertexRange all{0, primitive.vertex_count()};
    LATTICESKIN_RETURN_IF_ERROR(draw.mesh.upload_vertices(streams, std::span(&all, 1)));
    if (!draw.uploaded) {
        const IndexRange triangles{0, static_cast<std::uint32_t>(primitive.indices.size())};
        LATTICESKIN_RETURN_IF_ERROR(
            draw.mesh.upload_indices(primitive.indices, std::span(&triangles, 1)));
        LATTICESKIN_RETURN_IF_ERROR(
            draw.mesh.set_draw_ranges(Deformation::none, std::span(&triangles, 1)));
        p.vertices[static_cast<int>(Deformation::none)] = all;
    }
    draw.uploaded = true;
    return {};
}

CharacterBuffers::CharacterBuffers(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
CharacterBuffers::CharacterBuffers(CharacterBuffers&&) noexcept = default;
CharacterBuffers& CharacterBuffers::operator=(CharacterBuffers&&) noexcept = default;
CharacterBuffers::~CharacterBuffers() = default;

Result<CharacterBuffers> CharacterBuffers::create(Renderer& renderer,
                                                  const character::CharacterInstance& instance) {
    auto impl = new_unique<Impl>();
    const character::CharacterAsset& a = instance.asset();
    const anim::Model& model = a.model();
    impl->asset = &a;
    for (std::uint32_t sl = 0; sl < a.skeleton_lattices().size(); ++sl) {
        const character::SkeletonLattice& skeleton_lattice = a.skeleton_lattices()[sl];
        const Result<LatticeShape> shape = shape_of(skeleton_lattice.lattice.dims(), sl);
        if (!shape) return shape.status();
        Result<DeformerBuffers> deformer = renderer.create_deformer(
            *shape, static_cast<std::uint32_t>(skeleton_lattice.joints.size()));
        if (!deformer) return deformer.status();
        impl->deformers.push_back(std::move(deformer).value());
    }
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::MeshInstance& mesh_instance = model.mesh_instances[mi];
        const anim::Mesh& mesh = model.meshes[mesh_instance.mesh];
        for (std::uint32_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const anim::Primitive& primitive = mesh.primitives[pi];
            if (!primitive.drawn()) continue;
            const std::int32_t index = a.lattice_primitive(mi, pi);
            CharacterPrimitive& p = impl->primitives.emplace_back();
            p.mesh_instance = mi;
            p.primitive = pi;
            p.material = primitive.material;
            const auto slot = static_cast<std::uint32_t>(impl->primitives.size() - 1);
            if (index < 0) {
                if (mesh_instance.skin >= 0) {
                    return invalid_argument(
                        format("GL: character buffers: meshes[%u].primitives[%u] is skinned "
                               "but bound to no lattice",
                               mesh_instance.mesh, pi));
                }
                MeshLayout layout;
                layout.uvs = true;
                layout.uv1 = !primitive.uv1.empty();
                layout.colors = !primitive.colors.empty();
                Result<MeshBuffers> buffers = renderer.create_mesh(layout);
                if (!buffers) return buffers.status();
                impl->lattice_draw_of.push_back(-1);
                RigidDraw& draw = impl->rigid_draws.emplace_back(slot, mesh_instance.joint,
                                                                 std::move(buffers).value());
                draw.computed_normals = primitive.normals.empty();
                draw.positions = primitive.positions;
                draw.normals = draw.computed_normals ? Vector<glm::vec3>(primitive.vertex_count())
                                                     : primitive.normals;
                draw.uvs = primitive.uv0.empty()
                               ? Vector<glm::vec2>(primitive.vertex_count(), glm::vec2(0.0f))
                               : primitive.uv0;
                draw.weights.resize(mesh.morph_target_count());
                continue;
            }
            const auto lattice_primitive = static_cast<std::uint32_t>(index);
            const character::LatticePrimitive& lp = a.primitives()[lattice_primitive];
            const character::SkeletonLattice& skeleton_lattice =
                a.skeleton_lattices()[lp.skeleton_lattice];
            // Room for what the instance's refinement of the primitive can reach, whether it
            // refines now or later (its level of detail changes at run time).
            const std::uint32_t own = primitive.vertex_count();
            const bool refines = a.options().refinement;
            const refine::RefineCapacity capacity =
                refines ? refine::plan_capacity(lp.refine_mesh, lp.refine_options)
                        : refine::RefineCapacity{};
            // The deformer's matrices are the lattice's joints': so are the skin streams' joints.
            anim::SkinInfluences influences = primitive.influences;
            const std::span<const std::uint32_t> joint_map = skeleton_lattice.joint_map(lp.skin);
            for (std::uint16_t& joint : influences.joints)
                joint = static_cast<std::uint16_t>(joint_map[joint]);
            const LatticeMeshSkin skin{static_cast<std::uint32_t>(skeleton_lattice.joints.size()),
                                       lp.direct_weight, &influences};
            LatticeMeshStreams streams;
            streams.uv1 = !lp.refine_mesh.corner_uv1().empty();
            streams.colors = !lp.refine_mesh.corner_colors().empty();
            Result<LatticeMesh> mesh_buffers = LatticeMesh::create(
                renderer, impl->deformers[lp.skeleton_lattice].lattice(), own,
                own + capacity.vertices,
                refines ? capacity.triangles
                        : static_cast<std::uint32_t>(primitive.indices.size() / 3),
                lp.direct_vertices.empty() ? nullptr : &skin, streams);
            if (!mesh_buffers) return mesh_buffers.status();
            p.skeleton_lattice = static_cast<std::int32_t>(lp.skeleton_lattice);
            p.lattice_primitive = index;
            impl->lattice_draw_of.push_back(static_cast<std::int32_t>(impl->lattice_draws.size()));
            LatticeDraw& draw = impl->lattice_draws.emplace_back(slot, lattice_primitive,
                                                                 std::move(mesh_buffers).value());
            draw.morphed_positions.resize(lp.direct_part.vertex_count());
            draw.morphed_normals.resize(lp.direct_part.vertex_count());
        }
    }
    // The draws' buffers no longer move.
    for (LatticeDraw& draw : impl->lattice_draws)
        impl->primitives[draw.primitive].mesh = &draw.mesh.buffers();
    for (RigidDraw& draw : impl->rigid_draws)
        impl->primitives[draw.primitive].mesh = &draw.mesh;
    CharacterBuffers buffers(std::move(impl));
    LATTICESKIN_RETURN_IF_ERROR(buffers.update(instance));
    return buffers;
}

Status CharacterBuffers::update(const character::CharacterInstance& instance) {
    Impl& impl = *impl_;
    if (&instance.asset() != impl.asset) {
        return invalid_argument("GL: character buffers: the instance is of another asset");
    }
    for (std::uint32_t sl = 0; sl < impl.deformers.size(); ++sl) {
        LATTICESKIN_RETURN_IF_ERROR(
            impl.deformers[sl].set_control_points(instance.control_points(sl)));
        LATTICESKIN_RETURN_IF_ERROR(
            impl.deformers[sl].set_skinning_matrices(instance.skinning_matrices(sl)));
    }
    for (LatticeDraw& draw : impl.lattice_draws)
        LATTICESKIN_RETURN_IF_ERROR(impl.update(draw, instance));
    for (RigidDraw& draw : impl.rigid_draws)
        LATTICESKIN_RETURN_IF_ERROR(impl.update(draw, instance));
    return {};
}

std::span<const CharacterPrimitive> CharacterBuffers::primitives() const {
    return impl_->primitives;
}
DeformerBuffers& CharacterBuffers::deformer(std::uint32_t skeleton_lattice) {
    return impl_->deformers[skeleton_lattice];
}
const DeformerBuffers& CharacterBuffers::deformer(std::uint32_t skeleton_lattice) const {
    return impl_->deformers[skeleton_lattice];
}
const LatticeMesh* CharacterBuffers::lattice_mesh(std::uint32_t primitive) const {
    const std::int32_t draw = impl_->lattice_draw_of[primitive];
    return draw < 0 ? nullptr : &impl_->lattice_draws[static_cast<std::size_t>(draw)].mesh;
}

std::uint32_t CharacterBuffers::draw_calls() const {
    std::uint32_t calls = 0;
    for (const CharacterPrimitive& p : impl_->primitives) {
        for (int k = 0; k < kDeformationCount; ++k)
            calls +=
                static_cast<std::uint32_t>(p.mesh->draw_ranges(static_cast<Deformation>(k)).size());
    }
    return calls;
}

}  // namespace latticeskin::gl
