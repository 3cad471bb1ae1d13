#include "latticeskin/manipulation/surface_drag.h"
#include "latticeskin/common/memory.h"

#include <cmath>
#include <limits>
#include <memory>

#include <glm/geometric.hpp>

#include <latticeskin/lattice/bspline.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/offline/dmffd_builder.h>

namespace latticeskin::manipulation {

namespace {

// Where the ray crosses triangle abc (Moller-Trumbore): distance and barycentric coordinates of
// b and c; false when it misses, runs parallel or crosses behind the origin.
bool intersect(const Ray& ray, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
               double& distance, double& u, double& v) {
    const glm::dvec3 ab = b - a, ac = c - a;
    const glm::dvec3 p = glm::cross(ray.direction, ac);
    const double det = glm::dot(ab, p);
    if (!(std::abs(det) > 0.0)) return false;
    const double inverse = 1.0 / det;
    const glm::dvec3 s = ray.origin - a;
    u = glm::dot(s, p) * inverse;
    if (u < 0.0 || u > 1.0) return false;
    const glm::dvec3 q = glm::cross(s, ab);
    v = glm::dot(ray.direction, q) * inverse;
    if (v < 0.0 || u + v > 1.0) return false;
    distance = glm::dot(ac, q) * inverse;
    return distance > 0.0;
}

// Eq. 1 in double of float control points (the float kernel's rounding would hide how close the
// drag gets).
glm::dvec3 evaluate(const lattice::LatticeDims& dims, std::span<const glm::vec3> points,
                    const lattice::Embedding& e) {
    double b[3][4];
    for (int a = 0; a < 3; ++a)
        lattice::bspline_basis(double(e.stu[a]), b[a]);
    const glm::uvec3 c = dims.cell_coords(e.cell);
    glm::dvec3 q(0.0);
    for (std::uint32_t n = 0; n < 4; ++n) {
        for (std::uint32_t m = 0; m < 4; ++m) {
            for (std::uint32_t l = 0; l < 4; ++l) {
                q += glm::dvec3(points[dims.block_point(c, l, m, n)]) *
                     (b[0][l] * b[1][m] * b[2][n]);
            }
        }
    }
    return q;
}

}  // namespace

Result<std::optional<SurfacePick>> pick_surface(character::CharacterInstance& instance,
                                                const Ray& ray) {
    if (!(glm::length(ray.direction) > 0.0) || !std::isfinite(glm::length(ray.direction)) ||
        !std::isfinite(glm::length(ray.origin))) {
        return invalid_argument("pick: the ray needs a finite origin and a non-zero direction");
    }
    const character::CharacterAsset& asset = instance.asset();
    const anim::Model& model = asset.model();
    std::optional<SurfacePick> best;
    Vector<glm::vec3> positions;
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            const std::int32_t index = asset.lattice_primitive(mi, p);
            if (index < 0) continue;
            const character::LatticePrimitive& lp =
                asset.primitives()[static_cast<std::uint32_t>(index)];
            const anim::Primitive& primitive = mesh.primitives[p];
            positions.resize(primitive.vertex_count());
            LATTICESKIN_RETURN_IF_ERROR(instance.deform(mi, p, positions));
            const Vector<std::uint32_t>& indices = primitive.indices;
            for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
                const std::uint32_t i0 = indices[t], i1 = indices[t + 1], i2 = indices[t + 2];
                if (lp.direct_weight[i0] != 0.0f || lp.direct_weight[i1] != 0.0f ||
                    lp.direct_weight[i2] != 0.0f) {
                    continue;
                }
                double distance = 0.0, u = 0.0, v = 0.0;
                if (!intersect(ray, glm::dvec3(positions[i0]), glm::dvec3(positions[i1]),
                               glm::dvec3(positions[i2]), distance, u, v)) {
                    continue;
                }
                if (best && distance >= best->distance) continue;
                SurfacePick pick;
                pick.mesh_instance = mi;
                pick.primitive = p;
                pick.lattice_primitive = static_cast<std::uint32_t>(index);
                pick.skeleton_lattice = lp.skeleton_lattice;
                pick.triangle = static_cast<std::uint32_t>(t / 3);
                pick.barycentric = glm::dvec3(1.0 - u - v, u, v);
                pick.distance = distance;
                pick.hit = ray.origin + distance * ray.direction;
                best = pick;
            }
        }
    }
    if (!best) return best;
    // The rest point under the hit, embedded where the corners are (the skin's lattice frame).
    const anim::Primitive& primitive =
        model.meshes[model.mesh_instances[best->mesh_instance].mesh].primitives[best->primitive];
    const std::uint32_t* corners = primitive.indices.data() + 3 * std::size_t(best->triangle);
    glm::dvec3 rest(0.0);
    for (int k = 0; k < 3; ++k)
        rest += best->barycentric[k] * glm::dvec3(primitive.positions[corners[k]]);
    const lattice::EmbedResult embedded =
        lattice::embed_point(asset.skeleton_lattices()[best->skeleton_lattice].lattice, rest);
    if (embedded.outcome != lattice::EmbedOutcome::inside) return std::optional<SurfacePick>();
    best->embedding = lattice::to_float(embedded.embedding);
    return best;
}

DragController::DragController(const lattice::LatticeDims& dims)
    : dims_(dims),
      edits_(dims.point_count(), glm::vec3(0.0f)),
      change_(dims.point_count(), glm::vec3(0.0f)),
      before_(dims.point_count()) {}

Status DragController::grab(const lattice::Embedding& embedding) {
    release();
    Result<control::DmffdSolver> solver =
        offline::build_dmffd_solver(dims_, std::span<const lattice::Embedding>(&embedding, 1));
    if (!solver) return solver.status();
    solver_.emplace(std::move(solver).value());
    workspace_.emplace(*solver_);
    return {};
}

Status DragController::set_target(const glm::vec3& target) {
    if (!std::isfinite(target.x) || !std::isfinite(target.y) || !std::isfinite(target.z)) {
        return invalid_argument(
            format("drag: target (%g, %g, %g) is not finite", target.x, target.y, target.z));
    }
    target_ = target;
    return {};
}

void DragController::release() {
    for (std::size_t i = 0; i < edits_.size(); ++i)
        edits_[i] += change_[i];
    std::fill(change_.begin(), change_.end(), glm::vec3(0.0f));
    workspace_.reset();
    solver_.reset();
    target_.reset();
}

void DragController::clear() {
    release();
    std::fill(edits_.begin(), edits_.end(), glm::vec3(0.0f));
}

Status DragController::update(const control::ControlFrame&, std::span<glm::vec3> control_points) {
    if (control_points.size() != edits_.size()) {
        return invalid_argument(format("drag: %zu control points for a lattice of %zu",
                                       control_points.size(), edits_.size()));
    }
    for (std::size_t i = 0; i < control_points.size(); ++i)
        control_points[i] += edits_[i];
    if (!solver_ || !target_) return {};
    std::copy(control_points.begin(), control_points.end(), before_.begin());
    LATTICESKIN_RETURN_IF_ERROR(solver_->apply_targets(std::span<const glm::vec3>(&*target_, 1),
                                                       control_points, *workspace_));
    for (std::size_t i = 0; i < control_points.size(); ++i)
        change_[i] = control_points[i] - before_[i];
    return {};
}

Result<SurfaceDrag> SurfaceDrag::attach(character::CharacterInstance& instance) {
    SurfaceDrag drag(instance);
    for (std::uint32_t sl = 0; sl < instance.asset().skeleton_lattices().size(); ++sl) {
        auto controller = std::make_unique<DragController>(
            instance.asset().skeleton_lattices()[sl].lattice.dims());
        drag.controllers_.push_back(controller.get());
        LATTICESKIN_RETURN_IF_ERROR(instance.controllers(sl)->push(std::move(controller)));
    }
    return drag;
}

Result<bool> SurfaceDrag::begin(const Ray& ray) {
    end();
    Result<std::optional<SurfacePick>> picked = pick_surface(*instance_, ray);
    if (!picked) return picked.status();
    if (!picked->has_value()) return false;
    const SurfacePick& pick = **picked;
    LATTICESKIN_RETURN_IF_ERROR(controllers_[pick.skeleton_lattice]->grab(pick.embedding));
    pick_ = pick;
    const glm::dvec3 grabbed = grabbed_position();
    plane_normal_ = glm::normalize(ray.direction);
    plane_point_ = grabbed;
    const double t =
        glm::dot(grabbed - ray.origin, plane_normal_) / glm::dot(ray.direction, plane_normal_);
    plane_offset_ = grabbed - (ray.origin + t * ray.direction);
    LATTICESKIN_RETURN_IF_ERROR(set_target(glm::vec3(grabbed)));
    return true;
}

Status SurfaceDrag::drag_to(const Ray& ray) {
    if (!pick_) return invalid_argument("drag: no drag in progress");
    const double facing = glm::dot(ray.direction, plane_normal_);
    if (!(std::abs(facing) > 1e-12 * glm::length(ray.direction))) return {};
    const double t = glm::dot(plane_point_ - ray.origin, plane_normal_) / facing;
    return set_target(glm::vec3(ray.origin + t * ray.direction + plane_offset_));
}

Status SurfaceDrag::set_target(const glm::vec3& target) {
    if (!pick_) return invalid_argument("drag: no drag in progress");
    LATTICESKIN_RETURN_IF_ERROR(controllers_[pick_->skeleton_lattice]->set_target(target));
    target_ = target;
    return {};
}

void SurfaceDrag::end() {
    if (!pick_) return;
    controllers_[pick_->skeleton_lattice]->release();
    pick_.reset();
}

void SurfaceDrag::clear() {
    pick_.reset();
    for (DragController* controller : controllers_)
        controller->clear();
}

glm::dvec3 SurfaceDrag::grabbed_position() const {
    return evaluate(instance_->asset().skeleton_lattices()[pick_->skeleton_lattice].lattice.dims(),
                    instance_->control_points(pick_->skeleton_lattice), pick_->embedding);
}

double SurfaceDrag::grabbed_cell_size() const {
    return instance_->asset().skeleton_lattices()[pick_->skeleton_lattice].lattice.cell_size(
        pick_->embedding.cell);
}

}  // namespace latticeskin::manipulation
