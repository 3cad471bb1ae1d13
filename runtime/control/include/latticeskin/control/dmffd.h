// Directly Manipulated FFD (paper §6.3) and the retargeting layer (§3).
//
// For a fixed set of embedded points (handles a user drags, or every vertex a mesh-space
// simulator moves), Eq. 1 is linear in the control points: q = A P, with A the points' B-spline
// weights (64 per point). A solver for that set finds the control-point change dP that moves the
// points by r (r = targets - A P, or given displacements):
//     dP = argmin |A dP - r|^2 + lambda |dP|^2,   lambda = regularization * mean(diag(G)),
// the damped least-squares solution: least norm when the request is under-determined (more
// free control points than points), least squares when it is over-determined, and as lambda ->
// 0 the pseudo-inverse solution A^+ r, also when A is rank-deficient (repeated points, flat
// meshes). Control points that influence no point never move. Under-determined changes lie in
// the row space of A by construction (dP = A^T y); over-determined ones are as free of
// null-space components as the rounding of A^T r over lambda allows (~5e-5 relative for a flat
// mesh of 20,000 points; thousands of exactly repeated points do worse, their fit stays exact).
//
// The factorisation is computed offline, once per point set (latticeskin/offline/dmffd_builder.h):
// the Gram matrix G of the smaller side (A A^T with m points <= n influencing control points,
// else A^T A), plus lambda on its diagonal, is sparse and positive definite; its Cholesky factor
// (fill-reducing order) is computed once, in double.
// (lambda follows G's scale, so it grows with the number of points once they outnumber the
// control points, like the data term it balances; it is raised where it does not clear G's
// rounding, see regularization().)
// A solve is then two sparse products with A and two triangular solves for the three
// coordinates at once: no allocation, no threads, a fixed order of summation.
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

class DmffdSolver;
namespace detail {
struct DmffdSolverAccess;
}

// Per-instance scratch for one solver's solves (allocated once, reused every frame).
class DmffdWorkspace {
public:
    explicit DmffdWorkspace(const DmffdSolver& solver);

private:
    friend class DmffdSolver;
    Vector<glm::dvec3> residual_;  // one per point
    Vector<glm::dvec3> reduced_;   // one per Gram row (the permuted triangular solves)
    Vector<glm::dvec3> change_;    // one per influencing control point
};

// Immutable, shared by instances; built offline (offline::build_dmffd_solver).
class DmffdSolver {
public:
    const lattice::LatticeDims& dims() const { return dims_; }
    std::size_t point_count() const { return rows_; }
    // Control points with a non-zero weight at some point: the only ones a solve changes.
    std::size_t active_control_point_count() const { return active_to_point_.size(); }
    // More points than influencing control points: solves are least squares, not exact.
    bool overdetermined() const { return primal_; }
    // The regularization in effect: the requested one, or raised tenfold at a time (to at most
    // 1e-6) where double precision could not factorise G with it (massively repeated or
    // otherwise rank-deficient points, when they outnumber the control points).
    double regularization() const { return regularization_; }

    // control_points += dP, the change that moves the points by `displacements` (one per point).
    Status apply_displacements(std::span<const glm::dvec3> displacements,
                               std::span<glm::dvec3> control_points, DmffdWorkspace& ws) const;
    Status apply_displacements(std::span<const glm::vec3> displacements,
                               std::span<glm::vec3> control_points, DmffdWorkspace& ws) const;
    // control_points += dP, the change that moves the points' Eq. 1 images to `targets`.
    Status apply_targets(std::span<const glm::dvec3> targets, std::span<glm::dvec3> control_points,
                         DmffdWorkspace& ws) const;
    Status apply_targets(std::span<const glm::vec3> targets, std::span<glm::vec3> control_points,
                         DmffdWorkspace& ws) const;

private:
    friend class DmffdWorkspace;
    friend struct detail::DmffdSolverAccess;
    template <class Vec>
    Status solve(std::span<const Vec> request, bool request_is_target,
                 std::span<Vec> control_points, DmffdWorkspace& ws) const;
    DmffdSolver() = default;

    static constexpr std::size_t weights_per_point = 64;

    lattice::LatticeDims dims_;
    std::size_t rows_ = 0;
    bool primal_ = false;  // Gram matrix A^T A (over-determined) rather than A A^T
    double regularization_ = 0.0;
    // A by rows: weights_per_point entries per point (zero weights have column 0 and weight 0).
    Vector<std::uint32_t> columns_;  // active column of each entry
    Vector<double> weights_;
    Vector<std::uint32_t> active_to_point_;  // active column -> control point index
    // Cholesky factor of the permuted Gram matrix: P G P^T = L L^T, L lower, by columns with the
    // diagonal first in each column; gram row g is factor row permutation_[g].
    Vector<std::uint32_t> factor_column_starts_;
    Vector<std::uint32_t> factor_rows_;
    Vector<double> factor_values_;
    Vector<std::uint32_t> permutation_;
};

// Retargeting (§3, §6.3): the control points whose Eq. 1 images of the solver's points come
// closest to `targets` (e.g. the vertex positions a mesh-space simulator produced), changing
// `reference` (e.g. this frame's skinned control points) as little as possible:
// out = reference + dP. out may alias reference.
Status retarget(const DmffdSolver& solver, std::span<const glm::vec3> reference,
                std::span<const glm::vec3> targets, std::span<glm::vec3> out, DmffdWorkspace& ws);

// Per instance, on a stack: moves the solver's points to (or by) targets the caller sets between
// frames, on top of the layers below. Targets start as "no change" (zero displacements, or in
// positions mode disabled until set_targets).
class DmffdController final : public Controller {
public:
    DmffdController(std::shared_ptr<const DmffdSolver> solver, TargetMode mode);

    const lattice::LatticeDims& dims() const override { return solver_->dims(); }
    TargetMode mode() const { return mode_; }

    // One target per point; checks the count and finiteness, and enables the controller.
    Status set_targets(std::span<const glm::vec3> targets);
    // A disabled controller passes its input through (e.g. between drags).
    void set_enabled(bool enabled) { enabled_ = enabled; }
    bool enabled() const { return enabled_; }

    Status update(const ControlFrame& frame, std::span<glm::vec3> control_points) override;

private:
    std::shared_ptr<const DmffdSolver> solver_;
    TargetMode mode_;
    bool enabled_;
    Vector<glm::vec3> targets_;
    DmffdWorkspace workspace_;
};

}  // namespace latticeskin::control
