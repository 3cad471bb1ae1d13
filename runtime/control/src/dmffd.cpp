#include "latticeskin/control/dmffd.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "latticeskin/lattice/bspline.h"

namespace latticeskin::control {

namespace {

// Largest point set a solver accepts: building one takes about 2 KB per point (64 weights,
// their triplets and the sparse products), so this bounds it to about half a gigabyte.
constexpr std::size_t max_points = std::size_t(1) << 18;
// The most the regularization is raised to when the factorisation fails.
constexpr double max_regularization = 1e-6;

template <class Embed>
Status check_embedding(const lattice::LatticeDims& dims, const Embed& e, std::size_t index) {
    if (!e.inside()) {
        return invalid_argument(
            format("DMFFD: points[%zu] is outside the lattice, no control point moves it", index));
    }
    if (e.cell >= dims.cell_count()) {
        return invalid_argument(format("DMFFD: points[%zu] has cell %u, the lattice has %u cells",
                                       index, e.cell, dims.cell_count()));
    }
    for (int a = 0; a < 3; ++a) {
        const double x = double(e.stu[a]);
        if (!(x >= 0.0 && x <= 1.0)) {
            return invalid_argument(
                format("DMFFD: points[%zu] has (s,t,u) = (%g, %g, %g) outside "
                       "[0,1]^3",
                       index, double(e.stu.x), double(e.stu.y), double(e.stu.z)));
        }
    }
    return {};
}

template <class Vec>
bool all_finite(std::span<const Vec> values) {
    for (const Vec& v : values) {
        if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) return false;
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

template <class Embed>
Result<DmffdSolver> DmffdSolver::create_impl(const lattice::LatticeDims& dims,
                                             std::span<const Embed> points,
                                             const DmffdOptions& options) {
    LATTICESKIN_RETURN_IF_ERROR(lattice::validate_dims(dims));
    if (points.empty()) return invalid_argument("DMFFD: no points to steer");
    if (points.size() > max_points) {
        return invalid_argument(
            format("DMFFD: %zu points, at most %zu per solver", points.size(), max_points));
    }
    if (!(std::isfinite(options.regularization) && options.regularization >= 0.0)) {
        return invalid_argument(
            format("DMFFD: regularization %g must be finite and >= 0", options.regularization));
    }
    for (std::size_t i = 0; i < points.size(); ++i)
        LATTICESKIN_RETURN_IF_ERROR(check_embedding(dims, points[i], i));

    DmffdSolver solver;
    solver.dims_ = dims;
    solver.rows_ = points.size();
    const std::size_t m = points.size();
    solver.columns_.resize(m * weights_per_point);
    solver.weights_.resize(m * weights_per_point);
    std::vector<std::int64_t> point_to_active(dims.point_count(), -1);
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(m * weights_per_point);
    for (std::size_t i = 0; i < m; ++i) {
        double b[3][4];
        for (int a = 0; a < 3; ++a)
            lattice::bspline_basis(double(points[i].stu[a]), b[a]);
        const glm::uvec3 c = dims.cell_coords(points[i].cell);
        std::size_t entry = i * weights_per_point;
        for (std::uint32_t n = 0; n < 4; ++n) {
            for (std::uint32_t mm = 0; mm < 4; ++mm) {
                for (std::uint32_t l = 0; l < 4; ++l, ++entry) {
                    const double w = b[0][l] * b[1][mm] * b[2][n];
                    solver.weights_[entry] = w;
                    solver.columns_[entry] = 0;
                    if (w == 0.0) continue;  // s, t or u exactly 0 or 1
                    const std::size_t point = dims.block_point(c, l, mm, n);
                    if (point_to_active[point] < 0) {
                        point_to_active[point] = std::int64_t(solver.active_to_point_.size());
                        solver.active_to_point_.push_back(static_cast<std::uint32_t>(point));
                    }
                    solver.columns_[entry] = static_cast<std::uint32_t>(point_to_active[point]);
                    entries.emplace_back(int(i), int(solver.columns_[entry]), w);
                }
            }
        }
    }

    const std::size_t n = solver.active_to_point_.size();
    solver.primal_ = m > n;
    Eigen::SparseMatrix<double> a{Eigen::Index(m), Eigen::Index(n)};
    a.setFromTriplets(entries.begin(), entries.end());
    entries = {};
    const Eigen::SparseMatrix<double> at = a.transpose();
    Eigen::SparseMatrix<double> gram =
        solver.primal_ ? Eigen::SparseMatrix<double>(at * a) : Eigen::SparseMatrix<double>(a * at);
    // lambda relative to G's mean diagonal, raised tenfold while the factorisation fails (G is
    // then numerically rank-deficient: its rounding reaches lambda).
    double trace = 0.0;
    for (Eigen::Index k = 0; k < gram.rows(); ++k)
        trace += gram.coeff(k, k);
    const double mean_diagonal = trace / double(gram.rows());
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt;
    llt.analyzePattern(gram);
    double regularization = options.regularization;
    double applied = 0.0;  // lambda now on gram's diagonal
    for (;;) {
        const double lambda = regularization * mean_diagonal;
        for (Eigen::Index k = 0; k < gram.rows(); ++k)
            gram.coeffRef(k, k) += lambda - applied;
        applied = lambda;
        llt.factorize(gram);
        if (llt.info() == Eigen::Success) break;
        if (!(regularization < max_regularization) || regularization == 0.0) {
            return invalid_data(format(
                "DMFFD: the %zu x %zu Gram matrix of %zu points is singular%s (regularization "
                "%g)",
                std::size_t(gram.rows()), std::size_t(gram.rows()), m,
                regularization == 0.0 ? "; give it a regularization > 0" : "", regularization));
        }
        regularization = std::min(10.0 * regularization, max_regularization);
    }
    solver.regularization_ = regularization;
    const Eigen::SparseMatrix<double>& factor = llt.matrixL().nestedExpression();
    const std::size_t size = std::size_t(factor.cols());
    solver.factor_column_starts_.reserve(size + 1);
    solver.factor_rows_.reserve(std::size_t(factor.nonZeros()));
    solver.factor_values_.reserve(std::size_t(factor.nonZeros()));
    for (std::size_t j = 0; j < size; ++j) {
        solver.factor_column_starts_.push_back(std::uint32_t(solver.factor_rows_.size()));
        solver.factor_rows_.push_back(std::uint32_t(j));
        solver.factor_values_.push_back(factor.coeff(Eigen::Index(j), Eigen::Index(j)));
        for (Eigen::SparseMatrix<double>::InnerIterator it(factor, Eigen::Index(j)); it; ++it) {
            if (it.row() <= Eigen::Index(j)) continue;
            solver.factor_rows_.push_back(std::uint32_t(it.row()));
            solver.factor_values_.push_back(it.value());
        }
    }
    solver.factor_column_starts_.push_back(std::uint32_t(solver.factor_rows_.size()));
    const auto& indices = llt.permutationP().indices();
    solver.permutation_.resize(size);
    for (std::size_t g = 0; g < size; ++g)
        solver.permutation_[g] = std::uint32_t(indices(Eigen::Index(g)));
    return solver;
}

Result<DmffdSolver> DmffdSolver::create(const lattice::LatticeDims& dims,
                                        std::span<const lattice::Embedding> points,
                                        const DmffdOptions& options) {
    return create_impl(dims, points, options);
}

Result<DmffdSolver> DmffdSolver::create(const lattice::LatticeDims& dims,
                                        std::span<const lattice::EmbeddingD> points,
                                        const DmffdOptions& options) {
    return create_impl(dims, points, options);
}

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
