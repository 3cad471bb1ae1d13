// The offline half of the RBF controller: the interpolation system's factorisation, turned into
// the cardinal weights RbfInterpolation applies per frame.
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "latticeskin/common/memory.h"
#include "latticeskin/offline/rbf_builder.h"

namespace latticeskin {

// The interpolation's private parts; RbfInterpolation befriends this struct, defined here only.
struct control::detail::RbfInterpolationAccess {
    static Result<control::RbfInterpolation> build(
        const lattice::Lattice& lattice, std::span<const std::uint32_t> interpolation_points,
        const offline::RbfOptions& options);
};

namespace {

// Below this reciprocal condition number the interpolation points are treated as degenerate
// (repeated, or coplanar with the affine term): the weights would amplify rounding too much.
constexpr double min_rcond = 1e-12;
// Bounds on what a choice of points may cost: the dense factorisation is cubic in the number
// of interpolation points, the weights are one double per control point and per point.
constexpr std::size_t max_interpolation_points = 2048;
constexpr std::size_t max_weights = std::size_t(1) << 26;

}  // namespace

Result<control::RbfInterpolation> control::detail::RbfInterpolationAccess::build(
    const lattice::Lattice& lattice, std::span<const std::uint32_t> interpolation_points,
    const offline::RbfOptions& options) {
    const lattice::LatticeDims& dims = lattice.dims();
    RbfInterpolation rbf;
    rbf.dims_ = dims;
    rbf.affine_ = options.affine;
    if (interpolation_points.empty()) {
        rbf.points_ = lattice_corners(dims);
    } else {
        rbf.points_.assign(interpolation_points.begin(), interpolation_points.end());
    }
    const std::size_t n = rbf.points_.size();
    Vector<std::uint32_t> sorted = rbf.points_;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 0; i < n; ++i) {
        if (sorted[i] >= dims.point_count()) {
            return invalid_argument(
                format("RBF: interpolation point %u is not a control point of "
                       "the %ux%ux%u lattice",
                       sorted[i], dims.nx, dims.ny, dims.nz));
        }
        if (i > 0 && sorted[i] == sorted[i - 1])
            return invalid_argument(format("RBF: interpolation point %u given twice", sorted[i]));
    }
    if (n > max_interpolation_points || n * dims.point_count() > max_weights) {
        return invalid_argument(
            format("RBF: %zu interpolation points for %zu control points; at "
                   "most %zu, and at most %zu weights",
                   n, dims.point_count(), max_interpolation_points, max_weights));
    }
    const std::size_t poly = options.affine ? 4 : 0;
    if (n < std::max<std::size_t>(poly, 1)) {
        return invalid_argument(
            format("RBF: %zu interpolation points; the affine term needs at "
                   "least 4 that are not coplanar",
                   n));
    }

    // Work in coordinates centred on the interpolation points and scaled to unit size: the
    // kernel is homogeneous, so this changes only the conditioning of the system.
    const auto rest = lattice.rest_points();
    glm::dvec3 centre(0.0);
    for (std::uint32_t index : rbf.points_) {
        rbf.rest_.push_back(rest[index]);
        centre += rest[index];
    }
    centre /= double(n);
    double scale = 0.0;
    for (const glm::dvec3& x : rbf.rest_)
        scale = std::max(scale, glm::length(x - centre));
    if (!(scale > 0.0)) scale = 1.0;
    auto normalised = [&](const glm::dvec3& x) { return (x - centre) / scale; };

    // System matrix M = [H P; P^T 0] (or H), and B with one row per control point:
    // [phi(|x_k - x_i|)..., 1, x_k]. Then W^T = the first n rows of M^-1 B^T (M is symmetric).
    const std::size_t size = n + poly;
    const std::size_t count = dims.point_count();
    auto basis_row = [&](const glm::dvec3& x, auto&& out) {
        for (std::size_t i = 0; i < n; ++i)
            out(i) = glm::length(x - normalised(rbf.rest_[i]));
        if (poly == 4) {
            out(n) = 1.0;
            for (int a = 0; a < 3; ++a)
                out(n + 1 + a) = x[a];
        }
    };
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(size, size);
    for (std::size_t j = 0; j < n; ++j) {
        Eigen::VectorXd row(size);
        basis_row(normalised(rbf.rest_[j]), row);
        m.row(j) = row.transpose();
        m.col(j) = row;
    }
    m.bottomRightCorner(poly, poly).setZero();
    Eigen::MatrixXd bt(size, count);
    for (std::size_t k = 0; k < count; ++k)
        basis_row(normalised(rest[k]), bt.col(k));

    const Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
    const double rcond = lu.rcond();
    if (!lu.isInvertible() || !(rcond > min_rcond)) {
        return invalid_data(
            format("RBF: the %s system of %zu interpolation points is singular "
                   "(reciprocal condition %g)%s",
                   options.affine ? "affine-augmented" : "distance", n, rcond,
                   options.affine ? ": are they coplanar?" : ""));
    }
    const Eigen::MatrixXd z = lu.solve(bt);
    rbf.weights_.resize(count * n);
    for (std::size_t k = 0; k < count; ++k) {
        for (std::size_t i = 0; i < n; ++i)
            rbf.weights_[k * n + i] = z(Eigen::Index(i), Eigen::Index(k));
    }
    return rbf;
}

Result<control::RbfInterpolation> offline::build_rbf_interpolation(
    const lattice::Lattice& lattice, std::span<const std::uint32_t> interpolation_points,
    const RbfOptions& options) {
    return control::detail::RbfInterpolationAccess::build(lattice, interpolation_points, options);
}

}  // namespace latticeskin
