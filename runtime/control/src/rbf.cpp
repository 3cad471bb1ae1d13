#include "latticeskin/control/rbf.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace latticeskin::control {

namespace {

template <class Vec>
Status displace_impl(const lattice::LatticeDims& dims, std::span<const double> weights,
                     std::size_t point_count, std::span<const glm::dvec3> displacements,
                     std::span<Vec> control_points) {
    if (displacements.size() != point_count || control_points.size() != dims.point_count()) {
        return invalid_argument(
            format("RBF: %zu displacements and %zu control points given, expected %zu and %zu",
                   displacements.size(), control_points.size(), point_count, dims.point_count()));
    }
    const double* w = weights.data();
    for (Vec& p : control_points) {
        glm::dvec3 motion(0.0);
        for (std::size_t i = 0; i < point_count; ++i)
            motion += w[i] * displacements[i];
        p += Vec(motion);
        w += point_count;
    }
    return {};
}

}  // namespace

Vector<std::uint32_t> lattice_corners(const lattice::LatticeDims& dims) {
    Vector<std::uint32_t> corners;
    for (std::uint32_t k : {0u, dims.nz - 1}) {
        for (std::uint32_t j : {0u, dims.ny - 1}) {
            for (std::uint32_t i : {0u, dims.nx - 1})
                corners.push_back(static_cast<std::uint32_t>(dims.point_index(i, j, k)));
        }
    }
    return corners;
}

Status RbfInterpolation::displace(std::span<const glm::dvec3> displacements,
                                  std::span<glm::dvec3> control_points) const {
    return displace_impl(dims_, weights_, points_.size(), displacements, control_points);
}

Status RbfInterpolation::displace(std::span<const glm::dvec3> displacements,
                                  std::span<glm::vec3> control_points) const {
    return displace_impl(dims_, weights_, points_.size(), displacements, control_points);
}

RbfController::RbfController(std::shared_ptr<const RbfInterpolation> rbf, TargetMode mode)
    : rbf_(std::move(rbf)), mode_(mode) {
    assert(rbf_ != nullptr);
    const auto rest = rbf_->interpolation_rest_points();
    if (mode_ == TargetMode::positions) {
        targets_.assign(rest.begin(), rest.end());
    } else {
        targets_.assign(rest.size(), glm::dvec3(0.0));
    }
    motion_.resize(rest.size());
}

Status RbfController::update(const ControlFrame& frame, std::span<glm::vec3> control_points) {
    LATTICESKIN_RETURN_IF_ERROR(check_frame("RBF controller", dims(), frame, control_points));
    const auto points = rbf_->interpolation_points();
    for (std::size_t i = 0; i < points.size(); ++i) {
        motion_[i] = mode_ == TargetMode::positions
                         ? targets_[i] - glm::dvec3(control_points[points[i]])
                         : targets_[i];
    }
    return rbf_->displace(motion_, control_points);
}

glm::dvec3 bend_along_y(const glm::dvec3& p, const lattice::Aabb& box, double angle) {
    const double height = box.max.y - box.min.y;
    if (angle == 0.0 || !(height > 0.0)) return p;
    // The axis x = centre.x bends onto a circle of radius R = height / angle around
    // (centre.x + R, min.y); a point at offset dx = x - centre.x from the axis keeps it. R (1 -
    // cos theta) and R sin theta are written so that a tiny angle loses no precision.
    const double centre_x = 0.5 * (box.min.x + box.max.x);
    const double dx = p.x - centre_x;
    const double theta = angle * (p.y - box.min.y) / height;
    const double half_sin = std::sin(0.5 * theta);
    return {centre_x + 2.0 * height * half_sin * half_sin / angle + dx * std::cos(theta),
            box.min.y + height * std::sin(theta) / angle - dx * std::sin(theta), p.z};
}

Status bend_targets(const RbfInterpolation& rbf, const lattice::Aabb& box, double angle,
                    std::span<glm::dvec3> targets) {
    const auto rest = rbf.interpolation_rest_points();
    if (targets.size() != rest.size()) {
        return invalid_argument(
            format("bend targets: %zu targets given for %zu interpolation points", targets.size(),
                   rest.size()));
    }
    if (!std::isfinite(angle)) return invalid_argument("bend targets: the angle is not finite");
    for (std::size_t i = 0; i < rest.size(); ++i)
        targets[i] = bend_along_y(rest[i], box, angle);
    return {};
}

}  // namespace latticeskin::control
