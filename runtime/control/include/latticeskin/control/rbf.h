// Radial basis function controller (paper §6.1, Eq. 3): a few chosen control points (by default
// the lattice's 8 corners) are moved, and every other control point follows the interpolant
//     f(x) = sum_i c_i |x - x_i|  [+ d_0 + d . x]
// whose kernel is phi(r) = r, as in Eq. 3. The optional affine term (the usual polynomial
// augmentation, with side conditions sum_i c_i = 0 and sum_i c_i x_i = 0) makes an affine
// motion of the interpolation points reproduce exactly.
//
// What is interpolated is the motion, f(x_i) = target_i - x_i, not the position: with the affine
// term the two are the same, without it the position form would move an interior control point
// even while every interpolation point stays where it is (Eq. 3 without polynomial part does
// not reproduce constants).
//
// The system matrix (H, or [H P; P^T 0]) is factorised offline once per choice of points, in
// double (latticeskin/offline/rbf_builder.h), and immediately turned into cardinal weights: control
// point k moves by sum_i W_ki d_i, so one factorisation serves the three coordinates and every
// frame, and an update is a small dense product.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/control/controller.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::control {

// The 8 corner control points of a lattice, in the order (i,j,k) = (0|nx-1, 0|ny-1, 0|nz-1)
// with i fastest.
Vector<std::uint32_t> lattice_corners(const lattice::LatticeDims& dims);

namespace detail {
struct RbfInterpolationAccess;
}

// Immutable, shared by instances; built offline (offline::build_rbf_interpolation).
class RbfInterpolation {
public:
    const lattice::LatticeDims& dims() const { return dims_; }
    std::span<const std::uint32_t> interpolation_points() const { return points_; }
    // Rest positions of the interpolation points.
    std::span<const glm::dvec3> interpolation_rest_points() const { return rest_; }
    bool affine() const { return affine_; }

    // control_points[k] += sum_i W_ki displacements[i] for every control point k, so that the
    // interpolation points move by exactly their displacement and the rest follow. Checks the
    // sizes; no allocation.
    Status displace(std::span<const glm::dvec3> displacements,
                    std::span<glm::dvec3> control_points) const;
    Status displace(std::span<const glm::dvec3> displacements,
                    std::span<glm::vec3> control_points) const;

private:
    friend struct detail::RbfInterpolationAccess;
    RbfInterpolation() = default;

    lattice::LatticeDims dims_;
    Vector<std::uint32_t> points_;
    Vector<glm::dvec3> rest_;
    Vector<double> weights_;  // W, point_count() rows of interpolation_points().size()
    bool affine_ = true;
};

// Per instance: the interpolation points' targets and the controller on the stack.
class RbfController final : public Controller {
public:
    // Targets start at the interpolation points' rest positions (positions mode) or at zero
    // (displacements mode): either way the controller passes its input through until moved.
    RbfController(std::shared_ptr<const RbfInterpolation> rbf, TargetMode mode);

    const lattice::LatticeDims& dims() const override { return rbf_->dims(); }
    const RbfInterpolation& interpolation() const { return *rbf_; }
    TargetMode mode() const { return mode_; }

    // One target per interpolation point, in interpolation_points() order; the caller writes
    // them between frames (e.g. with bend_targets).
    std::span<glm::dvec3> targets() { return targets_; }

    // Each interpolation point goes to its target (positions) or moves by it from its input
    // (displacements); every control point moves by the interpolated motion.
    Status update(const ControlFrame& frame, std::span<glm::vec3> control_points) override;

private:
    std::shared_ptr<const RbfInterpolation> rbf_;
    TargetMode mode_;
    Vector<glm::dvec3> targets_;
    Vector<glm::dvec3> motion_;  // scratch: this frame's displacement of each point
};

// The bend of the paper's Table 1 ("bending along the y-axis"): the axis through the centre of
// `box` parallel to y becomes a circular arc of the same length in the x-y plane, turning by
// `angle` radians between the box's bottom (y = min.y, which stays where it is) and its top,
// toward +x for a positive angle; planes y = const stay planes and z is unchanged. p is mapped
// as a point of that bent space (angle 0 is the identity).
glm::dvec3 bend_along_y(const glm::dvec3& p, const lattice::Aabb& box, double angle);

// targets[i] = bend_along_y(interpolation point i at rest, box, angle): the positions-mode
// targets that bend a lattice (with the default corners and box = lattice.control_bounds(), a
// box lattice bends as the paper's cube and bookcase). Checks the size.
Status bend_targets(const RbfInterpolation& rbf, const lattice::Aabb& box, double angle,
                    std::span<glm::dvec3> targets);

}  // namespace latticeskin::control
