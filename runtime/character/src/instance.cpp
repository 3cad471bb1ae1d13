#include <algorithm>
#include <cassert>
#include <limits>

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

CharacterInstance::CharacterInstance(std::shared_ptr<const CharacterAsset> asset)
    : asset_(std::move(asset)), animation_(asset_->shared_model()) {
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
    animation_.animator().advance(dt);
    animation_.evaluate();
    return update_from_matrices(dt);
}

Status CharacterInstance::evaluate() {
    animation_.evaluate();
    return update_from_matrices(0.0f);
}

Status CharacterInstance::update_from_matrices(float dt) {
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

// Extends `bounds` by the 64 Bezier control points of a patch of a cell (CellPatch): the
// tensor product of the patch's per-axis matrices applied to the cell's control points, one
// axis at a time on rows of four values of one coordinate (this runs for every patch every
// frame, so each x-row of points is read once, as the 12 floats it is).
void extend_patch(lattice::AabbF& bounds, const lattice::LatticeDims& dims,
                  std::span<const glm::vec3> points, const CellPatch& patch) {
    const glm::uvec3 c = dims.cell_coords(patch.cell);
    const glm::mat4 &mx = patch.bezier[0], &my = patch.bezier[1], &mz = patch.bezier[2];
    glm::vec4 q[3][4][4];  // [coordinate][k][j]: Bezier along i
    for (std::uint32_t k = 0; k < 4; ++k) {
        for (std::uint32_t j = 0; j < 4; ++j) {
            const glm::vec3* row = &points[dims.point_index(c.x, c.y + j, c.z + k)];
            for (int a = 0; a < 3; ++a)
                q[a][k][j] = mx * glm::vec4(row[0][a], row[1][a], row[2][a], row[3][a]);
        }
    }
    for (int a = 0; a < 3; ++a) {
        glm::vec4 r[4][4];  // [k][o]: Bezier along j
        for (int k = 0; k < 4; ++k)
            for (int o = 0; o < 4; ++o)
                r[k][o] = my[0][o] * q[a][k][0] + my[1][o] * q[a][k][1] + my[2][o] * q[a][k][2] +
                          my[3][o] * q[a][k][3];
        glm::vec4 low(std::numeric_limits<float>::infinity()), high(-low);
        for (int o = 0; o < 4; ++o) {
            for (int j = 0; j < 4; ++j) {
                const glm::vec4 bezier = mz[0][o] * r[0][j] + mz[1][o] * r[1][j] +
                                         mz[2][o] * r[2][j] + mz[3][o] * r[3][j];
                low = glm::min(low, bezier);
                high = glm::max(high, bezier);
            }
        }
        bounds.min[a] = std::min({bounds.min[a], low.x, low.y, low.z, low.w});
        bounds.max[a] = std::max({bounds.max[a], high.x, high.y, high.z, high.w});
    }
}

}  // namespace

lattice::AabbF CharacterInstance::bounds() const {
    lattice::AabbF bounds;
    for (const LatticePrimitive& lp : asset_->primitives()) {
        const lattice::LatticeDims& dims = asset_->skin_lattices()[lp.skin_lattice].lattice.dims();
        for (const CellPatch& patch : lp.patches)
            extend_patch(bounds, dims, control_points(lp.skin_lattice), patch);
    }
    const anim::Model& model = asset_->model();
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            const std::int32_t index = asset_->lattice_primitive(mi, p);
            if (index < 0) continue;
            const LatticePrimitive& lp = asset_->primitives()[static_cast<std::size_t>(index)];
            const std::span<const glm::mat4> matrices =
                animation_.skinning_matrices(asset_->skin_lattices()[lp.skin_lattice].skin);
            for (const JointBounds& joint : lp.direct_bounds) {
                extend_transformed(bounds, matrices[joint.joint],
                                   joint.local.morphed(animation_.morph_weights(mi)));
            }
        }
    }
    for (const ReferenceBounds& reference : asset_->reference_bounds()) {
        extend_transformed(
            bounds, animation_.model_matrices()[reference.joint],
            reference.local.morphed(animation_.morph_weights(reference.mesh_instance)));
    }
    if (bounds.empty()) return bounds;
    // Float rounding: the points these bound are computed with different roundings.
    const float largest = std::max(glm::length(bounds.min), glm::length(bounds.max));
    bounds.min -= glm::vec3(1e-5f * largest);
    bounds.max += glm::vec3(1e-5f * largest);
    return bounds;
}

}  // namespace latticeskin::character
