#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

#include "latticeskin/anim/skinning.h"
#include "latticeskin/character/character.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/lattice/evaluate.h"
#include "latticeskin/refine/refine_vertex.h"

namespace latticeskin::character {

namespace {

glm::vec3 normalized_or_zero(const glm::vec3& v) {
    const float length = glm::length(v);
    return length > 0.0f ? v / length : glm::vec3(0.0f);
}

// Part i of a flat per-instance array whose parts start at first[i] (first has one more entry,
// the array's end).
template <class T>
std::span<T> part(std::span<T> all, const Vector<std::uint32_t>& first, std::uint32_t i) {
    return all.subspan(first[i], first[i + 1] - first[i]);
}

}  // namespace

Result<CharacterInstance> CharacterInstance::create(std::shared_ptr<const CharacterAsset> asset,
                                                    const InstanceOptions& options) {
    if (asset == nullptr) return invalid_argument("character instance: the asset is null");
    if (options.max_layers == 0) {
        return invalid_argument("character instance: max_layers is 0 (at least one layer)");
    }
    if (options.refinement && options.refinement_pool != nullptr &&
        &options.refinement_pool->asset() != asset.get()) {
        return invalid_argument("character instance: the refinement pool is another asset's");
    }
    CharacterInstance instance(std::move(asset), options);
    for (std::uint32_t sl = 0; sl < instance.stacks_.size(); ++sl) {
        const SkeletonLattice& skeleton_lattice = instance.asset_->skeleton_lattices()[sl];
        LATTICESKIN_RETURN_IF_ERROR(instance.stacks_[sl].push(
            new_unique<control::SkeletalController>(skeleton_lattice.weights)));
    }
    if (instance.refinable_ && instance.pool_ == nullptr) {
        Result<RefinementSlot> slot = make_refinement_slot(*instance.asset_);
        if (!slot.ok()) return slot.status();
        instance.slot_.reset(
            ::new (detail::allocate(sizeof(RefinementSlot), alignof(RefinementSlot)))
                RefinementSlot(std::move(slot).value()));
        instance.active_ = true;  // at the asset's threshold from the first update
    }
    LATTICESKIN_RETURN_IF_ERROR(instance.update_from_matrices());
    return instance;
}

CharacterInstance::CharacterInstance(std::shared_ptr<const CharacterAsset> asset,
                                     const InstanceOptions& options)
    : asset_(std::move(asset)), animation_(asset_->shared_model(), options.max_layers) {
    std::uint32_t total = 0, joints = 0;
    for (const SkeletonLattice& skeleton_lattice : asset_->skeleton_lattices()) {
        first_control_point_.push_back(total);
        total += static_cast<std::uint32_t>(skeleton_lattice.lattice.dims().point_count());
        first_joint_.push_back(joints);
        joints += static_cast<std::uint32_t>(skeleton_lattice.joints.size());
        stacks_.emplace_back(skeleton_lattice.lattice);
    }
    first_control_point_.push_back(total);
    control_points_.resize(total);
    first_joint_.push_back(joints);
    skinning_matrices_.resize(joints, glm::mat4(1.0f));
    std::size_t largest_direct = 0;
    for (const LatticePrimitive& lp : asset_->primitives()) {
        largest_direct = std::max(largest_direct, lp.direct_vertices.size());
    }
    direct_positions_.resize(largest_direct);
    direct_normals_.resize(largest_direct);
    morphed_positions_.resize(largest_direct);
    morphed_normals_.resize(largest_direct);

    const CharacterOptions& asset_options = asset_->options();
    refinable_ = asset_options.refinement && options.refinement;
    if (!refinable_) lod_.mode = RefinementLod::Mode::off;
    lod_.threshold = asset_options.refine.threshold;
    lod_.max_depth = asset_options.refine.max_depth;
    thresholds_.assign(asset_->primitives().size(), lod_.threshold);
    budget_shares_.assign(asset_->primitives().size(), 0);
    pool_ = options.refinement ? options.refinement_pool : nullptr;
}

void CharacterInstance::SlotReturn::operator()(RefinementSlot* slot) const {
    if (pool != nullptr) {
        pool->release(slot);
    } else {
        slot->~RefinementSlot();
        latticeskin_deallocate(slot, sizeof(RefinementSlot), alignof(RefinementSlot));
    }
}

Status CharacterInstance::set_refinement_lod(const RefinementLod& lod) {
    LATTICESKIN_RETURN_IF_ERROR(validate(lod));
    if (!refinable_ && lod.mode != RefinementLod::Mode::off) {
        return invalid_argument(asset_->options().refinement
                                    ? "refinement lod: the instance was made without refinement"
                                    : "refinement lod: the asset was built without refinement");
    }
    if (lod.max_depth > asset_->options().refine.max_depth) {
        return invalid_argument(format("refinement lod: max_depth %u exceeds the asset's %u",
                                       lod.max_depth, asset_->options().refine.max_depth));
    }
    lod_ = lod;
    return {};
}

Status CharacterInstance::set_pixels_per_unit(float pixels) {
    if (!(pixels >= 0.0f) || !std::isfinite(pixels)) {
        return invalid_argument(
            format("pixels per unit %g must be finite and not negative", double(pixels)));
    }
    pixels_per_unit_ = pixels;
    return {};
}

// Per update: whether the level of detail wants refinement, and each primitive's threshold,
// which moves toward its target by at most a factor 2 per update (and toward "nothing split"
// by doubling while refinement is not wanted), so a change of level of detail spreads over
// updates. False when the refiners are not to be updated.
// Merged back to the input with refinement no longer wanted: it stops (and a leased slot goes
// back to its pool).
void CharacterInstance::stop_refining() {
    active_ = false;
    if (pool_ != nullptr) slot_.reset();
}

bool CharacterInstance::update_refinement() {
    const std::span<const LatticePrimitive> primitives = asset_->primitives();
    const double screen_diagonal = asset_->diagonal() * pixels_per_unit_;
    wanted_ = lod_.mode == RefinementLod::Mode::fraction ||
              (lod_.mode == RefinementLod::Mode::pixels && pixels_per_unit_ > 0.0f &&
               screen_diagonal >= lod_.min_screen_diagonal);
    if (wanted_ && !active_) {
        if (slot_ == nullptr && pool_ != nullptr) {
            slot_ = std::unique_ptr<RefinementSlot, SlotReturn>(pool_->lease(), SlotReturn{pool_});
        }
        if (slot_ == nullptr) {
            ++starved_;
            return false;
        }
        active_ = true;
        // Refinement starts coarse and refines toward the target over a few updates.
        std::fill(thresholds_.begin(), thresholds_.end(), 0.0);
    }
    if (!active_) return false;
    if (!wanted_ && std::all_of(slot_->refiners.begin(), slot_->refiners.end(),
                                [](const refine::RefineInstance& r) { return r.unrefined(); })) {
        stop_refining();
        return false;
    }

    const double finest = asset_->options().refine.threshold;
    std::uint64_t total_triangles = 0;
    for (const LatticePrimitive& lp : primitives)
        total_triangles += lp.refine_mesh.triangle_count();
    for (std::size_t n = 0; n < primitives.size(); ++n) {
        const LatticePrimitive& lp = primitives[n];
        double& current = thresholds_[n];
        if (wanted_) {
            const double target = std::max(
                finest, lod_.mode == RefinementLod::Mode::pixels
                            ? lod_.threshold / (pixels_per_unit_ * lp.refine_mesh.diagonal())
                            : lod_.threshold);
            current = current == 0.0 ? 8.0 * target : std::max(target, 0.5 * current);
        } else {
            current = std::min(2.0 * current, max_threshold);
        }
        refine::RefineSettings settings;
        settings.threshold = current;
        settings.hysteresis = lod_.hysteresis;
        // At the largest threshold what is left (nothing a criterion would keep) merges at once.
        settings.max_depth = current < max_threshold ? lod_.max_depth : 0;
        settings.evaluation_budget =
            lod_.evaluation_budget == 0
                ? 0
                : static_cast<std::uint32_t>(std::max<std::uint64_t>(
                      1, std::uint64_t(lod_.evaluation_budget) * lp.refine_mesh.triangle_count() /
                             std::max<std::uint64_t>(1, total_triangles)));
        (void)slot_->refiners[n].set_settings(settings);  // in range by construction
    }
    return true;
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
    // One skinning matrix per joint of each lattice, then its control points once.
    for (std::uint32_t sl = 0; sl < asset_->skeleton_lattices().size(); ++sl) {
        const std::span<glm::mat4> matrices =
            part(std::span<glm::mat4>(skinning_matrices_), first_joint_, sl);
        asset_->skeleton_lattices()[sl].gather_skinning_matrices(animation_, matrices);
        LATTICESKIN_RETURN_IF_ERROR(
            stacks_[sl].update(control::ControlFrame{dt, matrices}, control_points(sl)));
    }
    refinement_time_ = std::chrono::nanoseconds(0);
    const auto started = std::chrono::steady_clock::now();
    if (!update_refinement()) return {};
    bool unrefined = true;
    for (std::size_t n = 0; n < slot_->refiners.size(); ++n) {
        refine::RefineInstance& refiner = slot_->refiners[n];
        LATTICESKIN_RETURN_IF_ERROR(
            refiner.update(control_points(asset_->primitives()[n].skeleton_lattice)));
        unrefined = unrefined && refiner.unrefined();
    }
    refinement_time_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::steady_clock::now() - started);
    if (!wanted_ && unrefined) stop_refining();
    return {};
}

const refine::RefineInstance* CharacterInstance::refinement(std::uint32_t lattice_primitive) const {
    return active_ && lattice_primitive < slot_->refiners.size()
               ? &slot_->refiners[lattice_primitive]
               : nullptr;
}

std::span<const glm::vec3> CharacterInstance::control_points(std::uint32_t skeleton_lattice) const {
    if (skeleton_lattice >= stacks_.size()) return {};
    return part(std::span<const glm::vec3>(control_points_), first_control_point_,
                skeleton_lattice);
}

std::span<glm::vec3> CharacterInstance::control_points(std::uint32_t skeleton_lattice) {
    if (skeleton_lattice >= stacks_.size()) return {};
    return part(std::span<glm::vec3>(control_points_), first_control_point_, skeleton_lattice);
}

std::span<const glm::mat4> CharacterInstance::skinning_matrices(
    std::uint32_t skeleton_lattice) const {
    if (skeleton_lattice >= stacks_.size()) return {};
    return part(std::span<const glm::mat4>(skinning_matrices_), first_joint_, skeleton_lattice);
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
    const std::span<const glm::vec3> points = control_points(lp.skeleton_lattice);
    const lattice::LatticeDims& dims =
        asset_->skeleton_lattices()[lp.skeleton_lattice].lattice.dims();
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
        const lattice::FfdDeformJob deform{&lp.grouped, points, positions};
        if (!deform.run()) return deform.validate();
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
    LATTICESKIN_RETURN_IF_ERROR(
        refine::deform_output(*refiner, control_points(lp.skeleton_lattice), positions, normals));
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
    anim::skin_primitive(part, source, skinning_matrices(lp.skeleton_lattice),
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
        const lattice::LatticeDims& dims =
            asset_->skeleton_lattices()[lp.skeleton_lattice].lattice.dims();
        for (const CellPatch& patch : lp.patches)
            extend_patch(bounds, dims, control_points(lp.skeleton_lattice), patch);
    }
    const anim::Model& model = asset_->model();
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            const std::int32_t index = asset_->lattice_primitive(mi, p);
            if (index < 0) continue;
            const LatticePrimitive& lp = asset_->primitives()[static_cast<std::size_t>(index)];
            const std::span<const glm::mat4> matrices = skinning_matrices(lp.skeleton_lattice);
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
