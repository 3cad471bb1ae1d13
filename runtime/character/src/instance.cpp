#include <algorithm>
#include <cassert>
#include <cmath>

#include "latticeskin/anim/skinning.h"
#include "latticeskin/character/character.h"
#include "latticeskin/lattice/evaluate.h"
#include "latticeskin/refine/refine_vertex.h"

namespace latticeskin::character {

namespace {

glm::vec3 normalized_or_zero(const glm::vec3& v) {
    const float length = glm::length(v);
    return length > 0.0f ? v / length : glm::vec3(0.0f);
}

}  // namespace

CharacterInstance::CharacterInstance(std::shared_ptr<const CharacterAsset> asset,
                                     std::uint32_t max_layers)
    : asset_(std::move(asset)), animation_(asset_->shared_model(), max_layers) {
    std::uint32_t total = 0;
    for (const SkinLattice& skin_lattice : asset_->skin_lattices()) {
        first_control_point_.push_back(total);
        total += static_cast<std::uint32_t>(skin_lattice.lattice.dims().point_count());
        control::ControllerStack& stack = stacks_.emplace_back(skin_lattice.lattice);
        const Status pushed =
            stack.push(std::make_unique<control::SkeletalController>(skin_lattice.weights));
        assert(pushed.ok());
        (void)pushed;
    }
    first_control_point_.push_back(total);
    control_points_.resize(total);
    std::size_t largest_direct = 0;
    for (const LatticePrimitive& lp : asset_->primitives()) {
        largest_direct = std::max(largest_direct, lp.direct_vertices.size());
    }
    direct_positions_.resize(largest_direct);
    direct_normals_.resize(largest_direct);
    morphed_positions_.resize(largest_direct);
    morphed_normals_.resize(largest_direct);
    const CharacterOptions& options = asset_->options();
    if (options.refinement) {
        for (const LatticePrimitive& lp : asset_->primitives()) {
            refine::RefineOptions refine = options.refine;
            refine.triangle_budget =
                refine_triangle_budget(options, lp.refine_mesh.triangle_count());
            // The options were validated when the asset was built or loaded.
            Result<refine::RefineInstance> refiner =
                refine::RefineInstance::create(lp.refine_mesh, refine);
            assert(refiner.ok());
            refiners_.push_back(std::move(refiner).value());
        }
    }
    (void)update_from_matrices();
}

Status CharacterInstance::update(float dt) {
    LATTICESKIN_RETURN_IF_ERROR(animation_.update(dt));
    return update_from_matrices(dt);
}

Status CharacterInstance::evaluate() {
    animation_.evaluate();
    return update_from_matrices(0.0f);
}

Status CharacterInstance::update_from_matrices(float dt) {
    if (!std::isfinite(dt) || dt < 0.0f) {
        return invalid_argument(
            format("update_from_matrices: dt %g is not finite and >= 0", double(dt)));
    }
    for (std::uint32_t sl = 0; sl < asset_->skin_lattices().size(); ++sl) {
        const control::ControlFrame frame{
            dt, animation_.skinning_matrices(asset_->skin_lattices()[sl].skin)};
        LATTICESKIN_RETURN_IF_ERROR(stacks_[sl].update(frame, control_points(sl)));
    }
    for (std::size_t n = 0; n < refiners_.size(); ++n) {
        LATTICESKIN_RETURN_IF_ERROR(
            refiners_[n].update(control_points(asset_->primitives()[n].skin_lattice)));
    }
    return {};
}

const refine::RefineInstance* CharacterInstance::refinement(std::uint32_t lattice_primitive) const {
    return lattice_primitive < refiners_.size() ? &refiners_[lattice_primitive] : nullptr;
}

std::span<const glm::vec3> CharacterInstance::control_points(std::uint32_t skin_lattice) const {
    return std::span<const glm::vec3>(control_points_)
        .subspan(first_control_point_[skin_lattice],
                 first_control_point_[skin_lattice + 1] - first_control_point_[skin_lattice]);
}

std::span<glm::vec3> CharacterInstance::control_points(std::uint32_t skin_lattice) {
    return std::span<glm::vec3>(control_points_)
        .subspan(first_control_point_[skin_lattice],
                 first_control_point_[skin_lattice + 1] - first_control_point_[skin_lattice]);
}

Status CharacterInstance::deform(std::uint32_t mesh_instance, std::uint32_t primitive_index,
                                 std::span<glm::vec3> positions, std::span<glm::vec3> normals) {
    const std::int32_t index = asset_->lattice_primitive(mesh_instance, primitive_index);
    if (index < 0) return animation_.deform(mesh_instance, primitive_index, positions, normals);
    const LatticePrimitive& lp = asset_->primitives()[static_cast<std::uint32_t>(index)];
    const std::size_t n = lp.embeddings.size();
    const bool with_normals = !normals.empty();
    if (positions.size() != n || (with_normals && normals.size() != n)) {
        return invalid_argument(format("deform: %zu positions and %zu normals for %zu vertices",
                                       positions.size(), normals.size(), n));
    }
    const std::span<const glm::vec3> points = control_points(lp.skin_lattice);
    const lattice::LatticeDims& dims = asset_->skin_lattices()[lp.skin_lattice].lattice.dims();
    // Lattice vertices (and the lattice half of blended ones); direct ones are overwritten.
    if (with_normals) {
        const std::span<const refine::RefineVertex> corners = lp.refine_mesh.corners();
        for (std::size_t v = 0; v < n; ++v) {
            if (lp.direct_weight[v] == 1.0f) continue;
            glm::mat3 jacobian;
            positions[v] = lattice::evaluate_ffd_jacobian(dims, points, lp.embeddings[v], jacobian);
            normals[v] = refine::deformed_normal(jacobian, corners[v].lattice_normal);
        }
    } else {
        LATTICESKIN_RETURN_IF_ERROR(lattice::deform_points(lp.grouped, points, positions));
    }
    blend_direct_part(lp, mesh_instance, positions, normals);
    return {};
}

Status CharacterInstance::deform_refined(std::uint32_t mesh_instance,
                                         std::uint32_t lattice_primitive,
                                         std::span<glm::vec3> positions,
                                         std::span<glm::vec3> normals) {
    const refine::RefineInstance* refiner = refinement(lattice_primitive);
    if (refiner == nullptr) {
        return invalid_argument(
            format("deform_refined: lattice primitive %u has no refinement", lattice_primitive));
    }
    const LatticePrimitive& lp = asset_->primitives()[lattice_primitive];
    LATTICESKIN_RETURN_IF_ERROR(refine::deform_vertices(
        asset_->skin_lattices()[lp.skin_lattice].lattice.dims(), control_points(lp.skin_lattice),
        refiner->vertices(), positions, normals));
    blend_direct_part(lp, mesh_instance, positions, normals);
    return {};
}

void CharacterInstance::blend_direct_part(const LatticePrimitive& lp, std::uint32_t mesh_instance,
                                          std::span<glm::vec3> positions,
                                          std::span<glm::vec3> normals) {
    if (lp.direct_vertices.empty()) return;
    const bool with_normals = !normals.empty();
    // Directly skinned vertices: morph targets, then their bones.
    const anim::Primitive& part = lp.direct_part;
    const std::size_t count = part.vertex_count();
    const anim::MorphedVertices source =
        anim::morph_primitive(part, animation_.morph_weights(mesh_instance), with_normals,
                              morphed_positions_, morphed_normals_);
    anim::skin_primitive(
        part, source, animation_.skinning_matrices(asset_->skin_lattices()[lp.skin_lattice].skin),
        std::span<glm::vec3>(direct_positions_.data(), count),
        with_normals ? std::span<glm::vec3>(direct_normals_.data(), count)
                     : std::span<glm::vec3>());
    for (std::size_t d = 0; d < count; ++d) {
        const std::uint32_t v = lp.direct_vertices[d];
        const float w = lp.direct_weight[v];
        if (w == 1.0f) {
            positions[v] = direct_positions_[d];
            if (with_normals) normals[v] = direct_normals_[d];
        } else {
            positions[v] = glm::mix(positions[v], direct_positions_[d], w);
            if (with_normals) {
                normals[v] = normalized_or_zero(glm::mix(normals[v], direct_normals_[d], w));
            }
        }
    }
}

namespace {

// Extends `bounds` by the eight corners of `box` moved by `matrix`.
void extend_transformed(lattice::AabbF& bounds, const glm::mat4& matrix, const lattice::Aabb& box) {
    if (box.empty()) return;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p((corner & 1) ? box.max.x : box.min.x,
                          (corner & 2) ? box.max.y : box.min.y,
                          (corner & 4) ? box.max.z : box.min.z);
        bounds.extend(glm::vec3(matrix * glm::vec4(p, 1.0f)));
    }
}

}  // namespace

lattice::AabbF CharacterInstance::bounds() const {
    lattice::AabbF bounds;
    for (std::uint32_t sl = 0; sl < asset_->skin_lattices().size(); ++sl) {
        const lattice::AabbF b = lattice::control_point_bounds(control_points(sl));
        bounds.extend(b.min);
        bounds.extend(b.max);
        const SkinLattice& skin_lattice = asset_->skin_lattices()[sl];
        const std::span<const glm::mat4> matrices = animation_.skinning_matrices(skin_lattice.skin);
        for (std::size_t j = 0; j < skin_lattice.direct_joint_bounds.size(); ++j) {
            extend_transformed(bounds, matrices[j], skin_lattice.direct_joint_bounds[j]);
        }
    }
    for (const ReferenceBounds& reference : asset_->reference_bounds()) {
        extend_transformed(bounds, animation_.model_matrices()[reference.joint], reference.local);
    }
    return bounds;
}

}  // namespace latticeskin::character
