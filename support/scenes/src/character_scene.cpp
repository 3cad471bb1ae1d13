#include "latticeskin/demo/character_scene.h"

#include <algorithm>

#include "latticeskin/anim/skinning.h"
#include "latticeskin/control/mass_spring.h"
#include "latticeskin/gltf/image_decode.h"

namespace latticeskin::demo {

namespace {

constexpr control::MassSpringPreset kJigglePreset = control::MassSpringPreset::soft;

gl::LatticeShape shape_of(const lattice::LatticeDims& dims) {
    return {static_cast<int>(dims.nx), static_cast<int>(dims.ny), static_cast<int>(dims.nz)};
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

CharacterScene::CharacterScene(std::shared_ptr<const character::CharacterAsset> asset,
                               std::string name)
    : asset_(std::move(asset)), name_(std::move(name)), instance_(asset_) {}

CharacterScene::~CharacterScene() = default;

Result<std::unique_ptr<CharacterScene>> CharacterScene::create(
    gl::Renderer& renderer, std::shared_ptr<const character::CharacterAsset> asset,
    std::string name, const LogSink& log) {
    std::unique_ptr<CharacterScene> scene(new CharacterScene(std::move(asset), std::move(name)));
    const character::CharacterAsset& a = *scene->asset_;
    const anim::Model& model = a.model();

    // Base colour textures, decoded once per image that a drawn material uses.
    std::vector<std::int32_t> texture_of_image(model.images.size(), -1);
    const auto material_of = [&](const anim::Primitive& primitive) {
        SurfaceMaterial material;
        if (primitive.material < 0) return material;
        const anim::Material& m = model.materials[static_cast<std::size_t>(primitive.material)];
        material.base_color = m.base_color_factor;
        if (m.base_color_texture < 0) return material;
        const std::int32_t image =
            model.textures[static_cast<std::size_t>(m.base_color_texture)].image;
        if (image < 0) return material;
        std::int32_t& texture = texture_of_image[static_cast<std::size_t>(image)];
        if (texture == -1) {
            texture = -2;  // tried
            Result<gltf::DecodedImage> decoded =
                gltf::decode_image(model.images[static_cast<std::size_t>(image)]);
            Result<gl::Texture2D> uploaded =
                decoded ? renderer.create_texture(static_cast<int>(decoded->width),
                                                  static_cast<int>(decoded->height), decoded->rgba)
                        : Result<gl::Texture2D>(decoded.status());
            if (uploaded) {
                texture = static_cast<std::int32_t>(scene->textures_.size());
                scene->textures_.push_back(std::move(uploaded).value());
            } else {
                log.warn(format("images[%d]: drawn without its texture: %s", image,
                                uploaded.status().message().c_str()));
            }
        }
        if (texture >= 0) material.texture = texture;
        if (m.base_color_texcoord != 0) {
            log.warn(format("materials[%d] reads TEXCOORD_%u; the samples draw TEXCOORD_0",
                            primitive.material, m.base_color_texcoord));
        }
        return material;
    };

    for (const character::SkinLattice& skin_lattice : a.skin_lattices()) {
        Result<gl::DeformerBuffers> deformer = renderer.create_deformer(
            shape_of(skin_lattice.lattice.dims()), model.skins[skin_lattice.skin].joint_count());
        if (!deformer) return deformer.status();
        scene->deformers_.push_back(std::move(deformer).value());
    }

    std::size_t largest = 0;
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            const anim::Primitive& primitive = mesh.primitives[p];
            if (!primitive.drawn()) continue;
            largest = std::max<std::size_t>(largest, primitive.vertex_count());
            const std::int32_t index = a.lattice_primitive(mi, p);
            if (index >= 0) {
                const auto lattice_primitive = static_cast<std::uint32_t>(index);
                const character::LatticePrimitive& lp = a.primitives()[lattice_primitive];
                const character::SkinLattice& skin_lattice = a.skin_lattices()[lp.skin_lattice];
                std::shared_ptr<DirectSkin> skin;
                if (!lp.direct_vertices.empty()) {
                    skin = std::make_shared<DirectSkin>();
                    skin->joint_count = model.skins[skin_lattice.skin].joint_count();
                    skin->direct_weight = lp.direct_weight;
                    four_heaviest(primitive.influences, primitive.vertex_count(), skin->joints,
                                  skin->weights);
                }
                const refine::RefineInstance* refinement =
                    scene->instance_.refinement(lattice_primitive);
                const std::uint32_t vertex_capacity = refinement != nullptr
                                                          ? refinement->capacity().vertices
                                                          : primitive.vertex_count();
                const std::uint32_t triangle_capacity =
                    refinement != nullptr
                        ? refinement->capacity().triangles
                        : static_cast<std::uint32_t>(primitive.indices.size() / 3);
                Result<LatticeMesh> gpu =
                    LatticeMesh::create(renderer, shape_of(skin_lattice.lattice.dims()),
                                        vertex_capacity, triangle_capacity, std::move(skin));
                if (!gpu) return gpu.status();
                if (refinement == nullptr) {  // static: the primitive's own vertices, once
                    const refine::IndexRange all{0, primitive.vertex_count()};
                    const refine::IndexRange triangles{
                        0, static_cast<std::uint32_t>(primitive.indices.size())};
                    LATTICESKIN_RETURN_IF_ERROR(gpu->update(lp.refine_mesh.corners(),
                                                            std::span(&all, 1), primitive.indices,
                                                            std::span(&triangles, 1)));
                }
                scene->morphed_positions_.resize(
                    std::max(scene->morphed_positions_.size(), lp.direct_vertices.size()));
                scene->lattice_draws_.push_back(
                    {mi, p, lattice_primitive, std::move(gpu).value(), material_of(primitive)});
            } else {
                gl::MeshLayout layout;
                layout.uvs = true;
                Result<gl::MeshBuffers> gpu = renderer.create_mesh(layout);
                if (!gpu) return gpu.status();
                ReferenceDraw draw{mi,
                                   p,
                                   std::move(gpu).value(),
                                   material_of(primitive),
                                   primitive.normals.empty(),
                                   {},
                                   {},
                                   primitive.uv0};
                draw.positions.resize(primitive.vertex_count());
                draw.normals.resize(primitive.vertex_count());
                draw.uvs.resize(primitive.vertex_count(), glm::vec2(0.0f));
                scene->reference_draws_.push_back(std::move(draw));
            }
        }
    }
    scene->morphed_normals_.resize(scene->morphed_positions_.size());
    scene->deformed_.resize(largest);
    // The reference meshes' indices never change: uploaded once, after the first vertices.
    for (ReferenceDraw& draw : scene->reference_draws_) {
        const anim::Primitive& primitive =
            model.meshes[model.mesh_instances[draw.mesh_instance].mesh].primitives[draw.primitive];
        LATTICESKIN_RETURN_IF_ERROR(scene->upload_reference(draw));
        const gl::IndexRange triangles{0, static_cast<std::uint32_t>(primitive.indices.size())};
        LATTICESKIN_RETURN_IF_ERROR(
            draw.mesh.upload_indices(primitive.indices, std::span(&triangles, 1)));
        LATTICESKIN_RETURN_IF_ERROR(
            draw.mesh.set_draw_ranges(gl::Deformation::none, std::span(&triangles, 1)));
    }
    if (!model.clips.empty()) LATTICESKIN_RETURN_IF_ERROR(scene->select_animation(0));
    LATTICESKIN_RETURN_IF_ERROR(scene->update(0.0, 0.0));
    return scene;
}

Status CharacterScene::add_jiggle() {
    for (std::uint32_t sl = 0; sl < asset_->skin_lattices().size(); ++sl) {
        const lattice::Lattice& lattice = asset_->skin_lattices()[sl].lattice;
        const lattice::LatticeDims& dims = lattice.dims();
        // Control points no drawn vertex depends on are pinned to the skeleton's: they carry no
        // surface, and far from the mesh the skeletal fit may swing them widely, which would
        // only drag their neighbours through the springs.
        std::vector<std::uint8_t> used(dims.point_count(), 0);
        for (const character::LatticePrimitive& lp : asset_->primitives()) {
            if (lp.skin_lattice != sl) continue;
            for (const lattice::Embedding& e : lp.embeddings) {
                if (!e.inside()) continue;
                const glm::uvec3 c = dims.cell_coords(e.cell);
                for (std::uint32_t k = 0; k < 4; ++k)
                    for (std::uint32_t j = 0; j < 4; ++j)
                        for (std::uint32_t i = 0; i < 4; ++i)
                            used[dims.point_index(c.x + i, c.y + j, c.z + k)] = 1;
            }
        }
        std::vector<std::uint32_t> pinned;
        for (std::uint32_t p = 0; p < used.size(); ++p)
            if (used[p] == 0) pinned.push_back(p);
        Result<control::SpringNetwork> network = control::SpringNetwork::create(
            lattice, control::mass_spring_preset(kJigglePreset), pinned);
        if (!network) return network.status();
        LATTICESKIN_RETURN_IF_ERROR(
            instance_.controllers(sl).push(std::make_unique<control::MassSpringController>(
                std::make_shared<const control::SpringNetwork>(std::move(network).value()))));
    }
    jiggle_ = true;
    return {};
}

std::string CharacterScene::description() const {
    std::uint32_t lattice_vertices = 0;
    for (const LatticeDraw& draw : lattice_draws_) {
        lattice_vertices += asset_->model()
                                .meshes[asset_->model().mesh_instances[draw.mesh_instance].mesh]
                                .primitives[draw.primitive]
                                .vertex_count();
    }
    std::string lattices;
    for (const character::SkinLattice& skin_lattice : asset_->skin_lattices()) {
        const lattice::LatticeDims& d = skin_lattice.lattice.dims();
        lattices += format("%s%ux%ux%u", lattices.empty() ? "" : ", ", d.nx, d.ny, d.nz);
    }
    const std::string lattice_part =
        lattices.empty() ? std::string("no lattice")
                         : "lattice(s) " + lattices +
                               (jiggle_ ? "; skeleton + mass-spring jiggle" : "; skeleton");
    return format(
        "%s: %zu skinned primitive(s) on the GPU path (%u vertices, %.1f%% on the lattice), "
        "%zu on the CPU reference path; %s",
        name_.c_str(), lattice_draws_.size(), lattice_vertices,
        100.0 * asset_->lattice_vertex_fraction(), reference_draws_.size(), lattice_part.c_str());
}

std::uint32_t CharacterScene::animation_count() const {
    return std::max<std::uint32_t>(1, static_cast<std::uint32_t>(asset_->model().clips.size()));
}

std::string CharacterScene::animation_name(std::uint32_t animation) const {
    const std::vector<anim::AnimationClip>& clips = asset_->model().clips;
    if (animation >= clips.size()) return "rest pose";
    return clips[animation].name.empty() ? format("animation %u", animation)
                                         : clips[animation].name;
}

Status CharacterScene::select_animation(std::uint32_t animation) {
    if (asset_->model().clips.empty()) {
        if (animation == 0) return {};
        return invalid_argument(format("animation %u: the model has no animations", animation));
    }
    LATTICESKIN_RETURN_IF_ERROR(instance_.animation().animator().play(animation));
    clip_ = animation;
    return {};
}

double CharacterScene::duration() const {
    const std::vector<anim::AnimationClip>& clips = asset_->model().clips;
    return clips.empty() ? 0.0 : clips[clip_].duration;
}

Status CharacterScene::update(double time, double dt) {
    instance_.animation().animator().set_time(static_cast<float>(time));
    instance_.animation().evaluate();
    LATTICESKIN_RETURN_IF_ERROR(instance_.update_from_matrices(static_cast<float>(dt)));
    return upload();
}

Status CharacterScene::advance(double dt) {
    LATTICESKIN_RETURN_IF_ERROR(instance_.update(static_cast<float>(dt)));
    return upload();
}

void CharacterScene::reset() {
    for (std::uint32_t sl = 0; sl < asset_->skin_lattices().size(); ++sl)
        instance_.controllers(sl).reset();
}

Status CharacterScene::upload() {
    for (std::uint32_t sl = 0; sl < deformers_.size(); ++sl) {
        LATTICESKIN_RETURN_IF_ERROR(
            deformers_[sl].set_control_points(instance_.control_points(sl)));
        LATTICESKIN_RETURN_IF_ERROR(deformers_[sl].set_skinning_matrices(
            instance_.animation().skinning_matrices(asset_->skin_lattices()[sl].skin)));
    }
    for (LatticeDraw& draw : lattice_draws_) {
        const character::LatticePrimitive& lp = asset_->primitives()[draw.lattice_primitive];
        if (const refine::RefineInstance* refinement =
                instance_.refinement(draw.lattice_primitive)) {
            LATTICESKIN_RETURN_IF_ERROR(
                draw.mesh.update(refinement->vertices(), refinement->dirty_vertex_ranges(),
                                 refinement->indices(), refinement->dirty_index_ranges()));
        }
        const anim::Primitive& part = lp.direct_part;
        if (part.morph_targets.empty()) continue;
        // The GPU programs skin the uploaded rest data: give them the morphed one.
        const std::size_t count = part.vertex_count();
        anim::MorphJob morph;
        morph.targets = part.morph_targets;
        morph.weights = instance_.animation().morph_weights(draw.mesh_instance);
        morph.positions = part.positions;
        morph.out_positions = std::span(morphed_positions_).first(count);
        const std::span<glm::vec3> normals = std::span(morphed_normals_).first(count);
        if (!part.normals.empty()) {
            morph.normals = part.normals;
            morph.out_normals = normals;
        } else {
            for (std::size_t d = 0; d < count; ++d)
                normals[d] = lp.normals[lp.direct_vertices[d]];
        }
        LATTICESKIN_RETURN_IF_ERROR(morph.validate());
        morph.run();
        LATTICESKIN_RETURN_IF_ERROR(
            draw.mesh.set_rest(lp.direct_vertices, morph.out_positions, normals));
    }
    for (ReferenceDraw& draw : reference_draws_)
        LATTICESKIN_RETURN_IF_ERROR(upload_reference(draw));
    return {};
}

Status CharacterScene::upload_reference(ReferenceDraw& draw) {
    const anim::Model& model = asset_->model();
    const anim::Primitive& primitive =
        model.meshes[model.mesh_instances[draw.mesh_instance].mesh].primitives[draw.primitive];
    if (draw.computed_normals) {
        LATTICESKIN_RETURN_IF_ERROR(
            instance_.deform(draw.mesh_instance, draw.primitive, draw.positions));
        face_normals(draw.positions, primitive.indices, draw.normals);
    } else {
        LATTICESKIN_RETURN_IF_ERROR(
            instance_.deform(draw.mesh_instance, draw.primitive, draw.positions, draw.normals));
    }
    gl::VertexStreams streams;
    streams.positions = draw.positions;
    streams.normals = draw.normals;
    streams.uvs = draw.uvs;
    const gl::VertexRange all{0, primitive.vertex_count()};
    return draw.mesh.upload_vertices(streams, std::span(&all, 1));
}

lattice::AabbF CharacterScene::bounds() {
    lattice::AabbF bounds;
    for (const LatticeDraw& draw : lattice_draws_) {
        const std::span<glm::vec3> positions = std::span(deformed_).first(
            asset_->primitives()[draw.lattice_primitive].embeddings.size());
        if (instance_.deform(draw.mesh_instance, draw.primitive, positions).ok()) {
            for (const glm::vec3& p : positions)
                bounds.extend(p);
        }
    }
    for (const ReferenceDraw& draw : reference_draws_) {
        for (const glm::vec3& p : draw.positions)
            bounds.extend(p);
    }
    return bounds;
}

SceneStats CharacterScene::stats() const {
    SceneStats stats;
    for (const LatticeDraw& draw : lattice_draws_) {
        const TriangleCounts& counts = draw.mesh.counts();
        stats.vertices += draw.mesh.vertex_count();
        stats.lattice_triangles += counts.lattice;
        stats.blend_triangles += counts.blend;
        stats.direct_triangles += counts.direct;
        stats.draw_ranges += counts.draw_ranges;
    }
    for (const ReferenceDraw& draw : reference_draws_) {
        stats.vertices += static_cast<std::uint32_t>(draw.positions.size());
        stats.reference_triangles += draw.mesh.index_count() / 3;
        stats.draw_ranges += 1;
    }
    return stats;
}

Status CharacterScene::draw(gl::Renderer& renderer, const gl::Camera& camera,
                            const SceneDraw& options) {
    const auto draw_options = [&](const SurfaceMaterial& material) {
        gl::DrawOptions o;
        o.base_color = material.base_color;
        o.base_color_texture = material.texture >= 0
                                   ? &textures_[static_cast<std::size_t>(material.texture)]
                                   : nullptr;
        o.light_direction = options.light_direction;
        o.wireframe = options.wireframe;
        return o;
    };
    for (const LatticeDraw& draw : lattice_draws_) {
        const std::uint32_t sl = asset_->primitives()[draw.lattice_primitive].skin_lattice;
        LATTICESKIN_RETURN_IF_ERROR(renderer.draw(draw.mesh.buffers(), &deformers_[sl], camera,
                                                  draw_options(draw.material)));
    }
    for (const ReferenceDraw& draw : reference_draws_) {
        LATTICESKIN_RETURN_IF_ERROR(
            renderer.draw(draw.mesh, nullptr, camera, draw_options(draw.material)));
    }
    if (options.cage) {
        for (gl::DeformerBuffers& deformer : deformers_) {
            LATTICESKIN_RETURN_IF_ERROR(renderer.draw_cage(deformer, camera, glm::mat4(1.0f),
                                                           glm::vec4(0.35f, 0.8f, 1.0f, 1.0f)));
        }
    }
    return {};
}

}  // namespace latticeskin::demo
