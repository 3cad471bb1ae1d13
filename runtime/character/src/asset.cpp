// The runtime side of CharacterAsset: the options' checks, and everything a LatticePrimitive
// derives from what the set-up computed (CharacterAssetAccess::finish).
#include <algorithm>
#include <cmath>
#include <utility>

#include "character_internal.h"
#include "latticeskin/character/character.h"

namespace latticeskin::character {

namespace {

bool positive(double x) {
    return x > 0.0 && std::isfinite(x);
}

}  // namespace

Status validate(const LatticeFitOptions& options) {
    if (!positive(options.cell_size) || !(options.margin >= 0.0 && std::isfinite(options.margin))) {
        return invalid_argument("lattice fit: margin must be >= 0 and cell_size > 0, both finite");
    }
    return {};
}

Status validate(const CharacterOptions& options) {
    LATTICESKIN_RETURN_IF_ERROR(validate(options.lattice));
    if (!positive(options.direct_threshold)) {
        return invalid_argument("character: direct_threshold must be positive and finite");
    }
    if (!positive(options.skeletal.smoothness) || !positive(options.skeletal.rigid_prior)) {
        return invalid_argument(
            "character: smoothness and rigid_prior must be positive and finite");
    }
    if (options.skeletal.bones_per_point == 0) {
        return invalid_argument("character: bones_per_point must be at least 1");
    }
    if (options.samples_per_clip > 4096) {
        return invalid_argument(
            format("character: samples_per_clip %u exceeds 4096", options.samples_per_clip));
    }
    LATTICESKIN_RETURN_IF_ERROR(validate(options.refine));
    if (!(options.refine_budget_factor >= 1.0) || options.refine_budget_factor > 64.0) {
        return invalid_argument("character: refine_budget_factor must lie in [1, 64]");
    }
    return {};
}

std::uint32_t refine_triangle_budget(const CharacterOptions& options, std::uint32_t triangles) {
    const double budget = options.refine.triangle_budget != 0
                              ? double(options.refine.triangle_budget)
                              : options.refine_budget_factor * double(triangles);
    return static_cast<std::uint32_t>(std::clamp(
        budget, double(triangles), double(std::max(triangles, refine::max_refine_budget))));
}

namespace {

// The primitive's vertices selected by `vertices`, with everything skinning them needs.
anim::Primitive select_vertices(const anim::Primitive& source, std::span<const glm::vec3> normals,
                                std::span<const std::uint32_t> vertices) {
    anim::Primitive part;
    part.topology = anim::Topology::points;
    const std::uint32_t per_vertex = source.influences.per_vertex;
    part.influences.per_vertex = per_vertex;
    part.morph_targets.resize(source.morph_targets.size());
    for (const std::uint32_t v : vertices) {
        part.positions.push_back(source.positions[v]);
        part.normals.push_back(normals[v]);
        for (std::uint32_t k = 0; k < per_vertex; ++k) {
            part.influences.joints.push_back(source.influences.joints[v * per_vertex + k]);
            part.influences.weights.push_back(source.influences.weights[v * per_vertex + k]);
        }
        for (std::size_t t = 0; t < source.morph_targets.size(); ++t) {
            const anim::MorphTarget& from = source.morph_targets[t];
            anim::MorphTarget& to = part.morph_targets[t];
            if (!from.positions.empty()) to.positions.push_back(from.positions[v]);
            if (!from.normals.empty()) to.normals.push_back(from.normals[v]);
        }
        part.indices.push_back(static_cast<std::uint32_t>(part.indices.size()));
    }
    return part;
}

// Bounds of a vertex's position under morph weights in [-1, 1].
void extend_with_morphs(lattice::Aabb& box, const anim::Primitive& primitive, std::uint32_t v) {
    glm::dvec3 reach(0.0);
    for (const anim::MorphTarget& target : primitive.morph_targets) {
        if (!target.positions.empty()) reach += glm::abs(glm::dvec3(target.positions[v]));
    }
    box.extend(glm::dvec3(primitive.positions[v]) - reach);
    box.extend(glm::dvec3(primitive.positions[v]) + reach);
}

// Area-weighted face normals at the vertices: the normals of a primitive that has none.
std::vector<glm::vec3> face_normals(const anim::Primitive& primitive) {
    std::vector<glm::vec3> normals(primitive.vertex_count(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < primitive.indices.size(); t += 3) {
        const std::uint32_t a = primitive.indices[t], b = primitive.indices[t + 1],
                            c = primitive.indices[t + 2];
        const glm::vec3 n = glm::cross(primitive.positions[b] - primitive.positions[a],
                                       primitive.positions[c] - primitive.positions[a]);
        normals[a] += n;
        normals[b] += n;
        normals[c] += n;
    }
    for (glm::vec3& n : normals) {
        const float length = glm::length(n);
        if (length > 0.0f) n /= length;
    }
    return normals;
}

}  // namespace

std::vector<glm::vec3> CharacterAssetAccess::lattice_normals(const anim::Primitive& primitive) {
    return primitive.normals.empty() ? face_normals(primitive) : primitive.normals;
}

refine::RefineMeshInput CharacterAssetAccess::refine_input(const anim::Primitive& primitive,
                                                           const StoredPrimitive& stored,
                                                           std::vector<std::uint8_t>& refinable) {
    // Triangles with a vertex off the lattice (direct weight above zero) are not refined.
    refinable.assign(primitive.indices.size() / 3, 1);
    for (std::size_t t = 0; t < refinable.size(); ++t) {
        for (int c = 0; c < 3; ++c) {
            if (stored.direct_weight[primitive.indices[3 * t + c]] > 0.0f) refinable[t] = 0;
        }
    }
    refine::RefineMeshInput input;
    input.positions = primitive.positions;
    input.normals = stored.normals;
    input.uvs = primitive.uv0;
    input.embeddings = stored.embeddings;
    input.indices = primitive.indices;
    input.refinable = refinable;
    return input;
}

Status CharacterAssetAccess::finish(CharacterAsset& asset, std::vector<StoredPrimitive> stored) {
    const anim::Model& model = *asset.model_;
    for (SkinLattice& skin_lattice : asset.skin_lattices_) {
        skin_lattice.direct_joint_bounds.assign(model.skins[skin_lattice.skin].joint_count(), {});
    }
    for (StoredPrimitive& sp : stored) {
        const anim::Primitive& primitive = model.meshes[sp.mesh].primitives[sp.primitive];
        SkinLattice& skin_lattice = asset.skin_lattices_[sp.skin_lattice];
        const std::uint32_t n = primitive.vertex_count();
        std::vector<std::uint32_t> direct_vertices;
        std::uint32_t lattice_vertex_count = 0;
        std::vector<lattice::Embedding> lattice_embeddings = sp.embeddings;
        for (std::uint32_t v = 0; v < n; ++v) {
            const float weight = sp.direct_weight[v];
            if (weight > 0.0f) direct_vertices.push_back(v);
            if (weight == 0.0f) ++lattice_vertex_count;
            if (weight == 1.0f) lattice_embeddings[v].cell = lattice::outside_cell;
        }
        Result<lattice::CellGroupedEmbeddings> grouped = lattice::CellGroupedEmbeddings::create(
            skin_lattice.lattice.dims(), lattice_embeddings, primitive.positions);
        if (!grouped) return grouped.status();
        const std::uint32_t per_vertex = primitive.influences.per_vertex;
        for (const std::uint32_t v : direct_vertices) {
            for (std::uint32_t k = 0; k < per_vertex; ++k) {
                if (primitive.influences.weights[v * per_vertex + k] == 0.0f) continue;
                extend_with_morphs(
                    skin_lattice
                        .direct_joint_bounds[primitive.influences.joints[v * per_vertex + k]],
                    primitive, v);
            }
        }
        anim::Primitive direct_part = select_vertices(primitive, sp.normals, direct_vertices);
        asset.primitives_.push_back(LatticePrimitive{
            sp.mesh, sp.primitive, sp.skin_lattice, std::move(sp.embeddings),
            std::move(sp.direct_weight), std::move(sp.normals), std::move(direct_vertices),
            std::move(direct_part), std::move(grouped).value(), lattice_vertex_count,
            std::move(*sp.refine_mesh)});
    }

    // Drawn primitives of unskinned mesh instances stay on the reference path.
    for (const anim::MeshInstance& instance : model.mesh_instances) {
        if (instance.skin >= 0) continue;
        for (const anim::Primitive& primitive : model.meshes[instance.mesh].primitives) {
            if (!primitive.drawn()) continue;
            ReferenceBounds& bounds = asset.reference_bounds_.emplace_back();
            bounds.joint = instance.joint;
            for (std::uint32_t v = 0; v < primitive.vertex_count(); ++v) {
                extend_with_morphs(bounds.local, primitive, v);
            }
        }
    }

    // Per mesh instance, its first LatticePrimitive.
    asset.first_primitive_.assign(model.mesh_instances.size(), -1);
    for (std::uint32_t i = 0; i < model.mesh_instances.size(); ++i) {
        const anim::MeshInstance& instance = model.mesh_instances[i];
        for (std::uint32_t n = 0; n < asset.primitives_.size(); ++n) {
            const LatticePrimitive& lp = asset.primitives_[n];
            if (lp.mesh == instance.mesh &&
                asset.skin_lattices_[lp.skin_lattice].skin == std::uint32_t(instance.skin)) {
                asset.first_primitive_[i] = static_cast<std::int32_t>(n);
                break;
            }
        }
    }
    return {};
}

std::int32_t CharacterAsset::lattice_primitive(std::uint32_t mesh_instance,
                                               std::uint32_t primitive) const {
    if (mesh_instance >= first_primitive_.size() || first_primitive_[mesh_instance] < 0) {
        return -1;
    }
    const auto first = static_cast<std::uint32_t>(first_primitive_[mesh_instance]);
    for (std::uint32_t n = first; n < primitives_.size(); ++n) {
        if (primitives_[n].mesh != primitives_[first].mesh ||
            primitives_[n].skin_lattice != primitives_[first].skin_lattice) {
            break;
        }
        if (primitives_[n].primitive == primitive) return static_cast<std::int32_t>(n);
    }
    return -1;
}

double CharacterAsset::lattice_vertex_fraction() const {
    std::size_t on_lattice = 0, total = 0;
    for (const LatticePrimitive& lp : primitives_) {
        on_lattice += lp.lattice_vertex_count;
        total += lp.direct_weight.size();
    }
    return total == 0 ? 0.0 : double(on_lattice) / double(total);
}

}  // namespace latticeskin::character
