// The offline half of the skeletal lattice: the least-squares fit of the coefficients.
#include "latticeskin/offline/skeletal_fit.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "latticeskin/lattice/bspline.h"

namespace latticeskin::offline {

using control::SkeletalFitOptions;
using control::SkeletalLatticeWeights;

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

// Rows of B: each inside vertex's 64 Eq. 1 weights.
SparseMatrix vertex_weights(const lattice::LatticeDims& dims,
                            std::span<const lattice::Embedding> embeddings,
                            Vector<std::uint32_t>& rows_to_vertices) {
    Vector<Triplet> triplets;
    triplets.reserve(embeddings.size() * 64);
    for (std::uint32_t v = 0; v < embeddings.size(); ++v) {
        const lattice::Embedding& e = embeddings[v];
        if (!e.inside()) continue;
        const auto row = static_cast<int>(rows_to_vertices.size());
        rows_to_vertices.push_back(v);
        double bs[4], bt[4], bu[4];
        lattice::bspline_basis<double>(e.stu.x, bs);
        lattice::bspline_basis<double>(e.stu.y, bt);
        lattice::bspline_basis<double>(e.stu.z, bu);
        const glm::uvec3 c = dims.cell_coords(e.cell);
        for (std::uint32_t n = 0; n < 4; ++n) {
            for (std::uint32_t m = 0; m < 4; ++m) {
                for (std::uint32_t l = 0; l < 4; ++l) {
                    const std::size_t point = dims.block_point(c, l, m, n);
                    triplets.emplace_back(row, static_cast<int>(point), bs[l] * bt[m] * bu[n]);
                }
            }
        }
    }
    SparseMatrix b(static_cast<int>(rows_to_vertices.size()), static_cast<int>(dims.point_count()));
    b.setFromTriplets(triplets.begin(), triplets.end());
    return b;
}

// Second differences of a field over the control grid along each axis: zero exactly for
// fields affine in (i,j,k). Along a periodic axis they run across the seam too (modulo).
SparseMatrix second_differences(const lattice::LatticeDims& dims) {
    Vector<Triplet> triplets;
    int row = 0;
    const glm::uvec3 size{dims.nx, dims.ny, dims.nz};
    for (int axis = 0; axis < 3; ++axis) {
        glm::uvec3 step{0};
        step[axis] = 1;
        glm::uvec3 end = size;
        if (!dims.is_periodic(axis)) end[axis] -= 2;
        for (std::uint32_t k = 0; k < end.z; ++k) {
            for (std::uint32_t j = 0; j < end.y; ++j) {
                for (std::uint32_t i = 0; i < end.x; ++i) {
                    const auto at = [&](std::uint32_t s) {
                        return static_cast<int>(dims.point_index(dims.wrap(0, i + s * step.x),
                                                                 dims.wrap(1, j + s * step.y),
                                                                 dims.wrap(2, k + s * step.z)));
                    };
                    triplets.emplace_back(row, at(0), 1.0);
                    triplets.emplace_back(row, at(1), -2.0);
                    triplets.emplace_back(row, at(2), 1.0);
                    ++row;
                }
            }
        }
    }
    SparseMatrix l(row, static_cast<int>(dims.point_count()));
    l.setFromTriplets(triplets.begin(), triplets.end());
    return l;
}

double trace(const SparseMatrix& m) {
    return m.diagonal().sum();
}

// Bone weights of every control point for the rigid prior: the weights of the vertices in its
// support (B^T W, column 4j+3 of the data's right-hand side), spread over the grid, one ring of
// neighbours at a time, to control points with no vertex, then normalised.
Eigen::MatrixXd prior_bone_weights(const lattice::LatticeDims& dims, const Eigen::MatrixXd& rhs,
                                   std::uint32_t joint_count) {
    const auto points = static_cast<int>(dims.point_count());
    const auto joints = static_cast<int>(joint_count);
    Eigen::MatrixXd omega(points, joints);
    for (int j = 0; j < joints; ++j)
        omega.col(j) = rhs.col(4 * j + 3);
    Vector<std::uint8_t> known(static_cast<std::size_t>(points));
    for (int c = 0; c < points; ++c)
        known[std::size_t(c)] = omega.row(c).sum() > 0.0;
    const int sizes[3] = {int(dims.nx), int(dims.ny), int(dims.nz)};
    for (bool grew = true; grew;) {
        grew = false;
        Vector<std::uint8_t> next = known;
        for (int c = 0; c < points; ++c) {
            if (known[std::size_t(c)]) continue;
            const int at[3] = {c % sizes[0], (c / sizes[0]) % sizes[1], c / (sizes[0] * sizes[1])};
            for (int axis = 0; axis < 3; ++axis) {
                for (const int side : {-1, 1}) {
                    int to[3] = {at[0], at[1], at[2]};
                    to[axis] += side;
                    if (dims.is_periodic(axis)) to[axis] = (to[axis] + sizes[axis]) % sizes[axis];
                    if (to[axis] < 0 || to[axis] >= sizes[axis]) continue;
                    const auto n = static_cast<int>(dims.point_index(
                        std::uint32_t(to[0]), std::uint32_t(to[1]), std::uint32_t(to[2])));
                    if (!known[std::size_t(n)]) continue;
                    omega.row(c) += omega.row(n) / omega.row(n).sum();
                    next[std::size_t(c)] = 1;
                    grew = true;
                }
            }
        }
        known = std::move(next);
    }
    for (int c = 0; c < points; ++c) {
        const double sum = omega.row(c).sum();
        if (sum > 0.0) omega.row(c) /= sum;
    }
    return omega;
}

// A[s, s] for the sorted index set s.
SparseMatrix principal_submatrix(const SparseMatrix& a, const Vector<int>& subset) {
    Vector<int> position(static_cast<std::size_t>(a.rows()), -1);
    for (std::size_t n = 0; n < subset.size(); ++n)
        position[subset[n]] = static_cast<int>(n);
    Vector<Triplet> triplets;
    for (const int column : subset) {
        for (SparseMatrix::InnerIterator it(a, column); it; ++it) {
            const int row = position[static_cast<std::size_t>(it.row())];
            if (row >= 0) triplets.emplace_back(row, position[column], it.value());
        }
    }
    const auto size = static_cast<int>(subset.size());
    SparseMatrix sub(size, size);
    sub.setFromTriplets(triplets.begin(), triplets.end());
    return sub;
}

}  // namespace

Result<SkeletalLatticeWeights> fit_skeletal_lattice(const lattice::Lattice& lattice,
                                                    std::span<const glm::dvec3> rest_positions,
                                                    std::span<const lattice::Embedding> embeddings,
                                                    const InfluenceView& influences,
                                                    std::uint32_t joint_count,
                                                    const SkeletalFitOptions& options) {
    const lattice::LatticeDims& dims = lattice.dims();
    const std::size_t vertex_count = rest_positions.size();
    if (embeddings.size() != vertex_count || influences.vertex_count() != vertex_count) {
        return invalid_argument(
            format("skeletal fit: %zu positions, %zu embeddings and %zu "
                   "influence rows must agree",
                   vertex_count, embeddings.size(), influences.vertex_count()));
    }
    if (joint_count == 0 || options.bones_per_point == 0) {
        return invalid_argument("skeletal fit: needs at least one joint and one bone per point");
    }
    if (!(options.smoothness > 0.0) || !(options.rigid_prior > 0.0)) {
        return invalid_argument("skeletal fit: smoothness and rigid_prior must be positive");
    }
    if (influences.joints.size() != influences.weights.size() ||
        influences.joints.size() != vertex_count * influences.per_vertex) {
        return invalid_argument(
            format("skeletal fit: %zu joints and %zu weights for %zu vertices "
                   "with %u influences each",
                   influences.joints.size(), influences.weights.size(), vertex_count,
                   influences.per_vertex));
    }
    for (std::size_t v = 0; v < vertex_count; ++v) {
        if (embeddings[v].inside() && embeddings[v].cell >= dims.cell_count()) {
            return invalid_argument(
                format("skeletal fit: vertex %zu: cell %u beyond the lattice's "
                       "%u cells",
                       v, embeddings[v].cell, dims.cell_count()));
        }
        for (std::size_t n = v * influences.per_vertex; n < (v + 1) * influences.per_vertex; ++n) {
            if (influences.weights[n] != 0.0f && influences.joints[n] >= joint_count) {
                return invalid_argument(
                    format("skeletal fit: vertex %zu: joint %u beyond the "
                           "skin's %u joints",
                           v, influences.joints[n], joint_count));
            }
        }
    }

    Vector<std::uint32_t> rows_to_vertices;
    const SparseMatrix b = vertex_weights(dims, embeddings, rows_to_vertices);
    if (rows_to_vertices.empty()) {
        return invalid_argument("skeletal fit: no vertex lies inside the lattice");
    }
    const SparseMatrix l = second_differences(dims);
    const SparseMatrix btb = SparseMatrix(b.transpose()) * b;
    const SparseMatrix ltl = SparseMatrix(l.transpose()) * l;
    const double lambda = options.smoothness * trace(btb) / trace(ltl);
    const double mu = options.rigid_prior * trace(btb) / double(btb.rows());
    SparseMatrix identity(btb.rows(), btb.cols());
    identity.setIdentity();
    const SparseMatrix system = btb + lambda * ltl + mu * identity;

    const auto points = static_cast<int>(dims.point_count());
    const auto columns = static_cast<int>(4 * joint_count);
    // Column block j of the right-hand side: B^T (w_j * (v, 1)), B stored by columns (one
    // column per control point).
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(points, columns);
    for (int point = 0; point < b.outerSize(); ++point) {
        for (SparseMatrix::InnerIterator it(b, point); it; ++it) {
            const std::uint32_t v = rows_to_vertices[static_cast<std::size_t>(it.row())];
            const glm::dvec3& p = rest_positions[v];
            const std::size_t first = v * influences.per_vertex;
            const std::size_t end = first + influences.per_vertex;
            double weight_sum = 0.0;
            for (std::size_t n = first; n < end; ++n)
                weight_sum += influences.weights[n];
            if (!(weight_sum > 0.0)) continue;
            for (std::size_t n = first; n < end; ++n) {
                const double w = it.value() * double(influences.weights[n]) / weight_sum;
                const int c = 4 * static_cast<int>(influences.joints[n]);
                rhs(point, c + 0) += w * p.x;
                rhs(point, c + 1) += w * p.y;
                rhs(point, c + 2) += w * p.z;
                rhs(point, c + 3) += w;
            }
        }
    }
    // The prior's side of the right-hand side: mu * omega_cj * (rest point, 1).
    const Eigen::MatrixXd omega = prior_bone_weights(dims, rhs, joint_count);
    const std::span<const glm::dvec3> rest = lattice.rest_points();
    for (int point = 0; point < points; ++point) {
        const glm::dvec3& p = rest[static_cast<std::size_t>(point)];
        for (int j = 0; j < static_cast<int>(joint_count); ++j) {
            const double w = mu * omega(point, j);
            rhs(point, 4 * j + 0) += w * p.x;
            rhs(point, 4 * j + 1) += w * p.y;
            rhs(point, 4 * j + 2) += w * p.z;
            rhs(point, 4 * j + 3) += w;
        }
    }

    Eigen::SimplicialLDLT<SparseMatrix> full_solver(system);
    if (full_solver.info() != Eigen::Success) {
        return Status(StatusCode::not_converged,
                      "skeletal fit: the least-squares system is not positive definite");
    }
    const Eigen::MatrixXd unpruned = full_solver.solve(rhs);

    // Keep each control point's K strongest bones by |a.w|, strongest first.
    const std::uint32_t bones = std::min(options.bones_per_point, joint_count);
    SkeletalLatticeWeights result;
    result.dims = dims;
    result.joint_count = joint_count;
    result.bones_per_point = bones;
    result.joints.assign(dims.point_count() * bones, 0);
    result.coefficients.assign(dims.point_count() * bones, glm::vec4(0.0f));
    Vector<Vector<int>> points_of_joint(joint_count);
    Vector<std::uint32_t> order(joint_count);
    Vector<std::uint32_t> kept_count(dims.point_count(), 0);
    for (int point = 0; point < points; ++point) {
        std::iota(order.begin(), order.end(), 0u);
        const auto importance = [&](std::uint32_t j) {
            return std::abs(unpruned(point, 4 * static_cast<int>(j) + 3));
        };
        std::partial_sort(order.begin(), order.begin() + bones, order.end(),
                          [&](std::uint32_t x, std::uint32_t y) {
                              return importance(x) > importance(y) ||
                                     (importance(x) == importance(y) && x < y);
                          });
        for (std::uint32_t k = 0; k < bones && importance(order[k]) > 0.0; ++k) {
            result.joints[std::size_t(point) * bones + k] = order[k];
            points_of_joint[order[k]].push_back(point);
            ++kept_count[static_cast<std::size_t>(point)];
        }
    }

    // Refit each bone's field on the control points that kept it.
    Vector<glm::dvec4> fitted(dims.point_count() * bones, glm::dvec4(0.0));
    for (std::uint32_t j = 0; j < joint_count; ++j) {
        const Vector<int>& subset = points_of_joint[j];
        if (subset.empty()) continue;
        Eigen::SimplicialLDLT<SparseMatrix> solver(principal_submatrix(system, subset));
        if (solver.info() != Eigen::Success) {
            return Status(StatusCode::not_converged,
                          format("skeletal fit: joint %u: the pruned system is not positive "
                                 "definite",
                                 j));
        }
        Eigen::MatrixXd sub_rhs(static_cast<int>(subset.size()), 4);
        for (std::size_t n = 0; n < subset.size(); ++n) {
            sub_rhs.row(static_cast<int>(n)) = rhs.block(subset[n], 4 * static_cast<int>(j), 1, 4);
        }
        const Eigen::MatrixXd solution = solver.solve(sub_rhs);
        for (std::size_t n = 0; n < subset.size(); ++n) {
            const auto point = static_cast<std::size_t>(subset[n]);
            for (std::uint32_t k = 0; k < kept_count[point]; ++k) {
                if (result.joints[point * bones + k] != j) continue;
                const auto r = static_cast<int>(n);
                fitted[point * bones + k] =
                    glm::dvec4(solution(r, 0), solution(r, 1), solution(r, 2), solution(r, 3));
            }
        }
    }

    // Exact rigidity: the coefficients of a control point must sum to (rest point, 1). The
    // difference goes to the strongest bone, after rounding to float so that the stored values
    // themselves sum correctly.
    for (std::size_t point = 0; point < dims.point_count(); ++point) {
        glm::dvec4 sum(0.0);
        for (std::uint32_t k = 1; k < bones; ++k) {
            const glm::vec4 rounded(fitted[point * bones + k]);
            result.coefficients[point * bones + k] = rounded;
            sum += glm::dvec4(rounded);
        }
        result.coefficients[point * bones] = glm::vec4(glm::dvec4(rest[point], 1.0) - sum);
    }
    LATTICESKIN_RETURN_IF_ERROR(result.validate());
    return result;
}

}  // namespace latticeskin::offline
