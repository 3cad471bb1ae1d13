// The offline half of DMFFD: the point set's B-spline weights and the Cholesky factorisation of
// its Gram matrix, which DmffdSolver applies per frame.
#include <algorithm>
#include <cmath>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "latticeskin/common/memory.h"
#include "latticeskin/lattice/bspline.h"
#include "latticeskin/offline/dmffd_builder.h"

namespace latticeskin {

// The solver's private parts; DmffdSolver befriends this struct, defined here only.
struct control::detail::DmffdSolverAccess {
    template <class Embed>
    static Result<control::DmffdSolver> build(const lattice::LatticeDims& dims,
                                              std::span<const Embed> points,
                                              const offline::DmffdOptions& options);
};

namespace offline {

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

}  // namespace

}  // namespace offline

template <class Embed>
Result<control::DmffdSolver> control::detail::DmffdSolverAccess::build(
    const lattice::LatticeDims& dims, std::span<const Embed> points,
    const offline::DmffdOptions& options) {
    using offline::check_embedding;
    using offline::max_points;
    using offline::max_regularization;
    constexpr std::size_t weights_per_point = control::DmffdSolver::weights_per_point;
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

    control::DmffdSolver solver;
    solver.dims_ = dims;
    solver.rows_ = points.size();
    const std::size_t m = points.size();
    solver.columns_.resize(m * weights_per_point);
    solver.weights_.resize(m * weights_per_point);
    Vector<std::int64_t> point_to_active(dims.point_count(), -1);
    Vector<Eigen::Triplet<double>> entries;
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

Result<control::DmffdSolver> offline::build_dmffd_solver(const lattice::LatticeDims& dims,
                                                         std::span<const lattice::Embedding> points,
                                                         const DmffdOptions& options) {
    return control::detail::DmffdSolverAccess::build(dims, points, options);
}

Result<control::DmffdSolver> offline::build_dmffd_solver(
    const lattice::LatticeDims& dims, std::span<const lattice::EmbeddingD> points,
    const DmffdOptions& options) {
    return control::detail::DmffdSolverAccess::build(dims, points, options);
}

}  // namespace latticeskin
