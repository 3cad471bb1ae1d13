#include "latticeskin/control/dmffd.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "latticeskin/common/finite.h"

namespace latticeskin::control {

namespace {

template <class Vec>
bool all_finite(std::span<const Vec> values) {
    for (const Vec& v : values) {
        if (!is_finite(v)) return false;
    }
    return true;
}

const DmffdSolver& non_null(const std::shared_ptr<const DmffdSolver>& solver) {
    assert(solver != nullptr);
    return *solver;
}

// x = G^-1 b for the cached factor (P G P^T = L L^T), in place, three right-hand sides at once.
void cholesky_solve(std::span<const std::uint32_t> column_starts,
                    std::span<const std::uint32_t> rows, std::span<const double> values,
                    std::span<const std::uint32_t> permutation, std::span<glm::dvec3> b,
                    std::span<glm::dvec3> scratch) {
    const std::size_t n = permutation.size();
    for (std::size_t g = 0; g < n; ++g)
        scratch[permutation[g]] = b[g];
    for (std::size_t j = 0; j < n; ++j) {  // L z = P b
        const std::uint32_t begin = column_starts[j], end = column_starts[j + 1];
        const glm::dvec3 z = scratch[j] / values[begin];
        scratch[j] = z;
        for (std::uint32_t p = begin + 1; p < end; ++p)
            scratch[rows[p]] -= values[p] * z;
    }
    for (std::size_t j = n; j-- > 0;) {  // L^T y = z
        const std::uint32_t begin = column_starts[j], end = column_starts[j + 1];
        glm::dvec3 sum = scratch[j];
        for (std::uint32_t p = begin + 1; p < end; ++p)
            sum -= values[p] * scratch[rows[p]];
        scratch[j] = sum / values[begin];
    }
    for (std::size_t g = 0; g < n; ++g)
        b[g] = scratch[permutation[g]];
}

}  // namespace

DmffdWorkspace::DmffdWorkspace(const DmffdSolver& solver)
    : residual_(solver.point_count()),
      reduced_(solver.permutation_.size()),
      change_(solver.active_control_point_count()) {}

template <class Vec>
Status DmffdSolver::solve(std::span<const Vec> request, bool request_is_target,
                          std::span<Vec> control_points, DmffdWorkspace& ws) const {
    if (request.size() != rows_ || control_points.size() != dims_.point_count()) {
        return invalid_argument(
            format("DMFFD: %zu %s and %zu control points given, the solver needs %zu and %zu",
                   request.size(), request_is_target ? "targets" : "displacements",
                   control_points.size(), rows_, dims_.point_count()));
    }
    if (ws.residual_.size() != rows_ || ws.reduced_.size() != permutation_.size() ||
        ws.change_.size() != active_to_point_.size()) {
        return invalid_argument("DMFFD: the workspace was made for another solver");
    }
    if (!all_finite(request)) {
        return invalid_argument(
            format("DMFFD: a %s is not finite", request_is_target ? "target" : "displacement"));
    }

    // r = request (displacements) or request - A P (targets).
    for (std::size_t i = 0; i < rows_; ++i) {
        glm::dvec3 r(request[i]);
        if (request_is_target) {
            const std::size_t base = i * weights_per_point;
            for (std::size_t e = base; e < base + weights_per_point; ++e) {
                r -= weights_[e] * glm::dvec3(control_points[active_to_point_[columns_[e]]]);
            }
        }
        ws.residual_[i] = r;
    }

    // Dual: dP = A^T (A A^T + lambda)^-1 r. Primal: dP = (A^T A + lambda)^-1 A^T r.
    std::fill(ws.change_.begin(), ws.change_.end(), glm::dvec3(0.0));
    if (!primal_) {
        cholesky_solve(factor_column_starts_, factor_rows_, factor_values_, permutation_,
                       ws.residual_, ws.reduced_);
    }
    for (std::size_t i = 0; i < rows_; ++i) {
        const glm::dvec3 r = ws.residual_[i];
        const std::size_t base = i * weights_per_point;
        for (std::size_t e = base; e < base + weights_per_point; ++e)
            ws.change_[columns_[e]] += weights_[e] * r;
    }
    if (primal_) {
        cholesky_solve(factor_column_starts_, factor_rows_, factor_values_, permutation_,
                       ws.change_, ws.reduced_);
    }
    for (std::size_t j = 0; j < active_to_point_.size(); ++j)
        control_points[active_to_point_[j]] += Vec(ws.change_[j]);
    return {};
}

Status DmffdSolver::apply_displacements(std::span<const glm::dvec3> displacements,
                                        std::span<glm::dvec3> control_points,
                                        DmffdWorkspace& ws) const {
    return solve(displacements, false, control_points, ws);
}

Status DmffdSolver::apply_displacements(std::span<const glm::vec3> displacements,
                                        std::span<glm::vec3> control_points,
                                        DmffdWorkspace& ws) const {
    return solve(displacements, false, control_points, ws);
}

Status DmffdSolver::apply_targets(std::span<const glm::dvec3> targets,
                                  std::span<glm::dvec3> control_points, DmffdWorkspace& ws) const {
    return solve(targets, true, control_points, ws);
}

Status DmffdSolver::apply_targets(std::span<const glm::vec3> targets,
                                  std::span<glm::vec3> control_points, DmffdWorkspace& ws) const {
    return solve(targets, true, control_points, ws);
}

Status retarget(const DmffdSolver& solver, std::span<const glm::vec3> reference,
                std::span<const glm::vec3> targets, std::span<glm::vec3> out, DmffdWorkspace& ws) {
    if (reference.size() != out.size()) {
        return invalid_argument(format("retarget: %zu reference control points, %zu outputs",
                                       reference.size(), out.size()));
    }
    if (reference.data() != out.data()) std::copy(reference.begin(), reference.end(), out.begin());
    return solver.apply_targets(targets, out, ws);
}

DmffdController::DmffdController(std::shared_ptr<const DmffdSolver> solver, TargetMode mode)
    : solver_(std::move(solver)),
      mode_(mode),
      enabled_(mode == TargetMode::displacements),
      targets_(non_null(solver_).point_count(), glm::vec3(0.0f)),
      workspace_(*solver_) {}

Status DmffdController::set_targets(std::span<const glm::vec3> targets) {
    if (targets.size() != targets_.size()) {
        return invalid_argument(format("DMFFD controller: %zu targets given for %zu points",
                                       targets.size(), targets_.size()));
    }
    if (!all_finite(targets)) return invalid_argument("DMFFD controller: a target is not finite");
    std::copy(targets.begin(), targets.end(), targets_.begin());
    enabled_ = true;
    return {};
}

Status DmffdController::update(const ControlFrame& frame, std::span<glm::vec3> control_points) {
    LATTICESKIN_RETURN_IF_ERROR(check_frame("DMFFD controller", dims(), frame, control_points));
    if (!enabled_) return {};
    return mode_ == TargetMode::positions
               ? solver_->apply_targets(std::span<const glm::vec3>(targets_), control_points,
                                        workspace_)
               : solver_->apply_displacements(std::span<const glm::vec3>(targets_), control_points,
                                              workspace_);
}

}  // namespace latticeskin::control
