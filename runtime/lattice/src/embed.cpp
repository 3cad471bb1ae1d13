#include "latticeskin/lattice/embed.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "lattice_internal.h"
#include "latticeskin/lattice/evaluate.h"

namespace latticeskin::lattice {

namespace {

using detail::LatticeAccess;

// The boxes Newton's iterates stay in. The walk searches one cell beyond each face, far enough
// to tell which neighbour to step to, near enough for the cubic's extension to behave; the
// final decision whether a cell holds x searches the cell itself.
struct SearchBox {
    double low, high;
    // Whether parameters pushed against the box slide along it (to decide), or the search
    // stops there (the walk only needs the direction).
    bool slide;
    // Iterations at most (besides EmbedOptions's cap): in the walk a slow Newton means the
    // cubic's extension misbehaves, and the fallback will decide anyway.
    std::uint32_t max_iterations;
};
constexpr SearchBox walk_box{-1.0, 2.0, false, 16};
constexpr SearchBox cell_box{0.0, 1.0, true, 0xFFFFFFFFu};
// Backtracking halvings before a step counts as failed.
constexpr int line_search_steps = 12;
// Armijo constant: a step must achieve this fraction of the decrease the linear model predicts.
constexpr double sufficient_decrease = 1e-4;
// A step shorter than this (in s,t,u) that does not reach the tolerance, or a predicted
// decrease below this fraction of the residual, means a stationary point.
constexpr double stationary_step = 1e-9;
constexpr double stationary_decrease = 1e-10;
// Cell bounds are padded by this fraction of the cell size before rejecting a point with them.
constexpr double bounds_padding = 1e-6;

// The Newton step, or where some parameters sit on the box and the step pushes them out, the
// Gauss-Newton step over the others with those held: projected Newton, whose stationary points
// on the boundary are the closest points of the box's image when x lies outside it.
glm::dvec3 projected_step(const glm::dmat3& jacobian, const glm::dvec3& residual,
                          const glm::dvec3& stu, const SearchBox& box, bool& pinned) {
    glm::dvec3 step = -(glm::inverse(jacobian) * residual);
    const double det = glm::determinant(jacobian);
    const bool newton_ok = std::abs(det) > 0.0 && std::isfinite(det);
    bool fixed[3];
    pinned = false;
    for (int a = 0; a < 3; ++a) {
        const bool at_low = stu[a] <= box.low, at_high = stu[a] >= box.high;
        // Without a usable Newton step, hold every parameter at the box and descend the rest.
        fixed[a] =
            (at_low && (!newton_ok || step[a] < 0.0)) || (at_high && (!newton_ok || step[a] > 0.0));
        pinned = pinned || fixed[a];
    }
    if (newton_ok && !pinned) return step;
    // Least squares over the free columns: (A^T A) d = -A^T r.
    int free_axes[3], count = 0;
    for (int a = 0; a < 3; ++a) {
        if (!fixed[a]) free_axes[count++] = a;
    }
    step = glm::dvec3(0.0);
    if (count == 0) return step;
    double normal[3][3], rhs[3];
    for (int i = 0; i < count; ++i) {
        rhs[i] = -glm::dot(jacobian[free_axes[i]], residual);
        for (int j = 0; j < count; ++j)
            normal[i][j] = glm::dot(jacobian[free_axes[i]], jacobian[free_axes[j]]);
    }
    double solution[3] = {0.0, 0.0, 0.0};
    if (count == 1) {
        if (normal[0][0] > 0.0) solution[0] = rhs[0] / normal[0][0];
    } else if (count == 2) {
        const double d = normal[0][0] * normal[1][1] - normal[0][1] * normal[1][0];
        if (std::abs(d) > 0.0) {
            solution[0] = (rhs[0] * normal[1][1] - normal[0][1] * rhs[1]) / d;
            solution[1] = (normal[0][0] * rhs[1] - normal[1][0] * rhs[0]) / d;
        }
    } else {
        const glm::dmat3 m(normal[0][0], normal[1][0], normal[2][0], normal[0][1], normal[1][1],
                           normal[2][1], normal[0][2], normal[1][2], normal[2][2]);
        const double d = glm::determinant(m);
        if (std::abs(d) > 0.0) {
            const glm::dvec3 r = glm::inverse(m) * glm::dvec3(rhs[0], rhs[1], rhs[2]);
            for (int i = 0; i < 3; ++i)
                solution[i] = r[i];
        }
    }
    for (int i = 0; i < count; ++i)
        step[free_axes[i]] = solution[i];
    return step;
}

// Damped projected Newton for q_cell(stu) = xl inside box; xl in local coordinates.
CellSolve solve_local(const Lattice& lattice, std::uint32_t cell, const glm::dvec3& xl,
                      const glm::dvec3& start, const EmbedOptions& options, const SearchBox& box) {
    const LatticeDims& dims = lattice.dims();
    // Through the dispatched evaluate_ffd_jacobian (latticeskin/common/cpu.h): the solve is
    // most of an embedding's time.
    const std::span<const glm::dvec3> points = LatticeAccess::local_points(lattice);
    const double h = lattice.cell_size(cell) / LatticeAccess::local_scale(lattice);
    const double tolerance = options.tolerance * h;

    CellSolve solve;
    glm::dvec3 stu = glm::clamp(start, box.low, box.high);
    glm::dmat3 jacobian;
    glm::dvec3 residual = evaluate_ffd_jacobian(dims, points, {cell, stu}, jacobian) - xl;
    double norm = glm::length(residual);
    for (std::uint32_t iteration = 0;; ++iteration) {
        solve.iterations = iteration;
        if (norm <= tolerance) {
            solve.status = CellSolveStatus::converged;
            break;
        }
        if (iteration == std::min(options.max_newton_iterations, box.max_iterations)) {
            solve.status = CellSolveStatus::not_converged;
            break;
        }
        bool pinned = false;
        const glm::dvec3 step = projected_step(jacobian, residual, stu, box, pinned);
        if (pinned && !box.slide) {
            solve.status = CellSolveStatus::left_cell;
            break;
        }
        // Go no further than the box along the step: the parameter that reaches it first lands
        // exactly on it (and is held there next time if the step still pushes it out).
        double longest = 1.0;
        int blocking = -1;
        for (int a = 0; a < 3; ++a) {
            const double room = step[a] < 0.0   ? (box.low - stu[a]) / step[a]
                                : step[a] > 0.0 ? (box.high - stu[a]) / step[a]
                                                : 1.0;
            if (room < longest) {
                longest = std::max(room, 0.0);
                blocking = a;
            }
        }
        // The decrease of |r| the linear model predicts for that step (a fraction of |r| for a
        // Newton step, less for a Gauss-Newton one; about zero at a stationary point).
        const double predicted = norm - glm::length(residual + longest * (jacobian * step));
        const bool tiny =
            std::max({std::abs(step.x), std::abs(step.y), std::abs(step.z)}) <= stationary_step;
        bool moved = false;
        if (tiny || predicted > stationary_decrease * norm) {
            double lambda = longest;
            for (int attempt = 0; attempt < line_search_steps; ++attempt, lambda *= 0.5) {
                glm::dvec3 candidate = glm::clamp(stu + lambda * step, box.low, box.high);
                if (attempt == 0 && blocking >= 0) {
                    candidate[blocking] = step[blocking] < 0.0 ? box.low : box.high;
                }
                glm::dmat3 candidate_jacobian;
                const glm::dvec3 candidate_residual =
                    evaluate_ffd_jacobian(dims, points, {cell, candidate}, candidate_jacobian) - xl;
                const double candidate_norm = glm::length(candidate_residual);
                // A tiny step either finishes the solve or shows that it is stationary.
                const bool accepted =
                    tiny ? candidate_norm <= tolerance
                         : candidate_norm < norm &&
                               candidate_norm <=
                                   norm - sufficient_decrease * (lambda / longest) * predicted;
                if (accepted) {
                    stu = candidate;
                    residual = candidate_residual;
                    jacobian = candidate_jacobian;
                    norm = candidate_norm;
                    moved = true;
                }
                if (accepted || tiny) break;
            }
        }
        if (!moved) {
            // Stationary with x unreached: on the box's boundary that is the closest point of
            // its image, so x lies outside it; inside, Newton failed.
            solve.status = pinned ? CellSolveStatus::left_cell : CellSolveStatus::not_converged;
            break;
        }
    }
    solve.stu = stu;
    solve.residual = norm / h;
    return solve;
}

// Exclusion by de Casteljau subdivision, for cells where Newton could not decide: every
// sub-patch's image lies inside the bounds of its Bezier points, so a point outside the bounds
// of all sub-patches at some depth is outside the cell, and a sub-patch that may hold it gives
// Newton a start close to the answer.
constexpr int subdivision_depth = 5;
constexpr int subdivision_starts = 8;

void split(const detail::BezierPatch& in, int axis, detail::BezierPatch& low,
           detail::BezierPatch& high) {
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
            auto index = [&](int k) {
                return axis == 0   ? k + 4 * (i + 4 * j)
                       : axis == 1 ? i + 4 * (k + 4 * j)
                                   : i + 4 * (j + 4 * k);
            };
            const glm::dvec3 b0 = in.points[index(0)], b1 = in.points[index(1)];
            const glm::dvec3 b2 = in.points[index(2)], b3 = in.points[index(3)];
            const glm::dvec3 b01 = 0.5 * (b0 + b1), b12 = 0.5 * (b1 + b2), b23 = 0.5 * (b2 + b3);
            const glm::dvec3 b012 = 0.5 * (b01 + b12), b123 = 0.5 * (b12 + b23);
            const glm::dvec3 mid = 0.5 * (b012 + b123);
            low.points[index(0)] = b0, low.points[index(1)] = b01;
            low.points[index(2)] = b012, low.points[index(3)] = mid;
            high.points[index(0)] = mid, high.points[index(1)] = b123;
            high.points[index(2)] = b23, high.points[index(3)] = b3;
        }
    }
}

struct SubdivisionSearch {
    glm::dvec3 xl;
    double pad;
    std::array<glm::dvec3, subdivision_starts> starts{};
    int count = 0;

    // patch covers parameters lo .. lo + size on every axis.
    void run(const detail::BezierPatch& patch, const glm::dvec3& lo, double size, int depth) {
        if (count == subdivision_starts) return;
        const Aabb box = patch.bounds();
        if (!glm::all(glm::greaterThanEqual(xl, box.min - pad)) ||
            !glm::all(glm::lessThanEqual(xl, box.max + pad))) {
            return;
        }
        if (depth == 0) {
            starts[count++] = lo + 0.5 * size;
            return;
        }
        const double half = 0.5 * size;
        detail::BezierPatch s[2], t[2], u[2];
        split(patch, 0, s[0], s[1]);
        for (int a = 0; a < 2; ++a) {
            split(s[a], 1, t[0], t[1]);
            for (int b = 0; b < 2; ++b) {
                split(t[b], 2, u[0], u[1]);
                for (int c = 0; c < 2; ++c)
                    run(u[c], lo + half * glm::dvec3(a, b, c), half, depth - 1);
            }
        }
    }
};

// Whether `cell` holds xl, by Newton within the cell from its centre and, when that cannot
// decide, by subdivision and Newton again from every sub-patch that may hold xl. The result is
// converged (the cell holds xl at solve.stu), left_cell (it does not) or not_converged.
CellSolve decide_cell(const Lattice& lattice, std::uint32_t cell, const glm::dvec3& xl,
                      const EmbedOptions& options, std::uint32_t& iterations) {
    const CellSolve centre = solve_local(lattice, cell, xl, glm::dvec3(0.5), options, cell_box);
    iterations += centre.iterations;
    if (centre.status != CellSolveStatus::not_converged) return centre;
    SubdivisionSearch search{
        xl, bounds_padding * lattice.cell_size(cell) / LatticeAccess::local_scale(lattice)};
    detail::BezierPatch patch;
    detail::bezier_points(lattice.dims(), LatticeAccess::local_points(lattice).data(), cell, patch);
    search.run(patch, glm::dvec3(0.0), 1.0, subdivision_depth);
    CellSolve decided = centre;
    decided.status = CellSolveStatus::left_cell;  // no sub-patch can hold xl
    for (int i = 0; i < search.count; ++i) {
        const CellSolve restart =
            solve_local(lattice, cell, xl, search.starts[i], options, cell_box);
        iterations += restart.iterations;
        if (restart.status == CellSolveStatus::converged) return restart;
        if (restart.status == CellSolveStatus::not_converged) decided = restart;
    }
    return decided;
}

bool padded_contains(const Lattice& lattice, std::uint32_t cell, const glm::dvec3& x) {
    const Aabb& box = lattice.cell_bounds(cell);
    const double pad = bounds_padding * lattice.cell_size(cell);
    return glm::all(glm::greaterThanEqual(x, box.min - pad)) &&
           glm::all(glm::lessThanEqual(x, box.max + pad));
}

void mark_undecided(EmbedResult& result, std::uint32_t cell, const CellSolve& solve) {
    if (result.undecided_cell != outside_cell) return;
    result.undecided_cell = cell;
    result.undecided_residual = solve.residual;
}

void accept(EmbedResult& result, std::uint32_t cell, const glm::dvec3& stu) {
    result.outcome = EmbedOutcome::inside;
    result.embedding.cell = cell;
    result.embedding.stu = glm::clamp(stu, 0.0, 1.0);
}

// The LTT lookup, the walk from `start_cell` (outside_cell: the LTT's cell), the fallback.
EmbedResult embed(const Lattice& lattice, const glm::dvec3& x, std::uint32_t start_cell,
                  const glm::dvec3& start_stu, const EmbedOptions& options) {
    EmbedResult result;
    const Ltt& table = lattice.ltt();
    const std::uint32_t cube = table.cube_at(x);
    if (cube == outside_cell) return result;
    const std::span<const std::uint32_t> candidates = table.candidates(cube);
    if (candidates.empty()) return result;
    const glm::dvec3 xl = LatticeAccess::to_local(lattice, x);

    if (start_cell == outside_cell) start_cell = table.cell(cube);
    if (start_cell == outside_cell) {
        // The sweep found no cell in this cube: start from a candidate that can hold x.
        start_cell = candidates[0];
        for (const std::uint32_t cell : candidates) {
            if (padded_contains(lattice, cell, x)) {
                start_cell = cell;
                break;
            }
        }
    }
    detail::VisitedCells visited;
    if (detail::walk(lattice, xl, start_cell, start_stu, options, visited, result)) return result;

    // Whether a cell holds x is decided by Newton within the cell itself, for every candidate
    // whose bounds contain x (the walk's cells included: their search ran in the extension).
    bool undecided = false;
    result.used_fallback = true;
    for (const std::uint32_t cell : candidates) {
        if (!padded_contains(lattice, cell, x)) continue;
        const CellSolve solve = decide_cell(lattice, cell, xl, options, result.newton_iterations);
        if (solve.status == CellSolveStatus::converged) {
            accept(result, cell, solve.stu);
            return result;
        }
        if (solve.status == CellSolveStatus::not_converged) {
            undecided = true;
            mark_undecided(result, cell, solve);
        }
    }
    result.outcome = undecided ? EmbedOutcome::not_converged : EmbedOutcome::outside;
    return result;
}

}  // namespace

namespace detail {

bool walk(const Lattice& lattice, const glm::dvec3& xl, std::uint32_t cell, const glm::dvec3& start,
          const EmbedOptions& options, VisitedCells& visited, EmbedResult& result) {
    const LatticeDims& dims = lattice.dims();
    const glm::uvec3 cells = dims.cells();
    const std::uint32_t max_steps =
        std::min(options.max_extrapolation_steps, VisitedCells::capacity - 1);
    const double tolerance = options.face_tolerance;
    glm::dvec3 stu = start;
    for (std::uint32_t steps = 0;; ++steps) {
        visited.add(cell);
        const CellSolve solve = solve_local(lattice, cell, xl, stu, options, walk_box);
        result.newton_iterations += solve.iterations;
        // Newton may stall in the cubic's extension, where it can fold; the fallback decides.
        if (solve.status == CellSolveStatus::not_converged) return false;
        if (solve.status == CellSolveStatus::converged && inside_unit_cube(solve.stu, tolerance)) {
            accept(result, cell, solve.stu);
            return true;
        }
        // §4.3: the parameter that left [0,1] points to the neighbour holding x; along a
        // periodic axis the first and last cells are neighbours across the seam.
        const glm::uvec3 at = dims.cell_coords(cell);
        glm::ivec3 direction(0);
        glm::uvec3 to = at;
        for (int a = 0; a < 3; ++a) {
            const bool periodic = dims.is_periodic(a);
            if (solve.stu[a] < -tolerance && (at[a] > 0 || periodic)) {
                direction[a] = -1;
                to[a] = at[a] > 0 ? at[a] - 1 : cells[a] - 1;
            }
            if (solve.stu[a] > 1.0 + tolerance && (at[a] + 1 < cells[a] || periodic)) {
                direction[a] = 1;
                to[a] = at[a] + 1 < cells[a] ? at[a] + 1 : 0;
            }
        }
        if (direction == glm::ivec3(0) || steps == max_steps) return false;
        const std::uint32_t next = dims.cell_index(to);
        if (visited.contains(next)) return false;
        stu = glm::clamp(solve.stu - glm::dvec3(direction), 0.0, 1.0);
        cell = next;
        ++result.extrapolation_steps;
    }
}

}  // namespace detail

const char* to_string(EmbedOutcome outcome) {
    switch (outcome) {
        case EmbedOutcome::inside: return "inside";
        case EmbedOutcome::outside: return "outside";
        case EmbedOutcome::not_converged: return "not converged";
    }
    return "unknown";
}

bool inside_unit_cube(const glm::dvec3& stu, double tolerance) {
    return glm::all(glm::greaterThanEqual(stu, glm::dvec3(-tolerance))) &&
           glm::all(glm::lessThanEqual(stu, glm::dvec3(1.0 + tolerance)));
}

CellSolve solve_in_cell(const Lattice& lattice, std::uint32_t cell, const glm::dvec3& x,
                        const glm::dvec3& start, const EmbedOptions& options) {
    if (cell >= lattice.cell_count()) return CellSolve{};
    return solve_local(lattice, cell, LatticeAccess::to_local(lattice, x), start, options,
                       cell_box);
}

EmbedResult embed_point(const Lattice& lattice, const glm::dvec3& x, const EmbedOptions& options) {
    return embed(lattice, x, outside_cell, glm::dvec3(0.5), options);
}

EmbedResult embed_point_from(const Lattice& lattice, const glm::dvec3& x, const EmbeddingD& guess,
                             const EmbedOptions& options) {
    const bool usable = guess.cell < lattice.cell_count() && std::isfinite(guess.stu.x) &&
                        std::isfinite(guess.stu.y) && std::isfinite(guess.stu.z);
    if (!usable) return embed_point(lattice, x, options);
    return embed(lattice, x, guess.cell, glm::clamp(guess.stu, 0.0, 1.0), options);
}

void EmbedStats::add(const EmbedResult& result) {
    ++points;
    switch (result.outcome) {
        case EmbedOutcome::inside: ++inside; break;
        case EmbedOutcome::outside: ++outside; break;
        case EmbedOutcome::not_converged: ++not_converged; break;
    }
    if (result.extrapolation_steps > 0) ++extrapolated;
    extrapolation_steps += result.extrapolation_steps;
    if (result.used_fallback) ++fallback;
    newton_iterations += result.newton_iterations;
}

namespace {

template <class Vec>
Result<EmbedStats> embed_all(const Lattice& lattice, std::span<const Vec> points,
                             std::span<Embedding> out, const EmbedOptions& options) {
    if (out.size() != points.size()) {
        return invalid_argument(format("embed_points: %zu points but room for %zu embeddings",
                                       points.size(), out.size()));
    }
    EmbedStats stats;
    std::size_t first_failure = points.size();
    EmbedResult failure;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const glm::dvec3 x(points[i]);
        const EmbedResult result = embed_point(lattice, x, options);
        stats.add(result);
        out[i] = to_float(result.embedding);
        if (result.outcome == EmbedOutcome::not_converged && first_failure == points.size()) {
            first_failure = i;
            failure = result;
        }
    }
    if (first_failure < points.size()) {
        const glm::dvec3 x(points[first_failure]);
        const glm::uvec3 c = lattice.dims().cell_coords(failure.undecided_cell);
        return Status(
            StatusCode::not_converged,
            format("points[%zu] (%g, %g, %g): Newton-Raphson did not converge in cell %u "
                   "(%u,%u,%u) within %u iterations (residual %.3g cell sizes); %zu "
                   "point(s) in all",
                   first_failure, x.x, x.y, x.z, failure.undecided_cell, c.x, c.y, c.z,
                   options.max_newton_iterations, failure.undecided_residual, stats.not_converged));
    }
    return stats;
}

}  // namespace

Result<EmbedStats> embed_points(const Lattice& lattice, std::span<const glm::dvec3> points,
                                std::span<Embedding> out, const EmbedOptions& options) {
    return embed_all(lattice, points, out, options);
}

Result<EmbedStats> embed_points(const Lattice& lattice, std::span<const glm::vec3> points,
                                std::span<Embedding> out, const EmbedOptions& options) {
    return embed_all(lattice, points, out, options);
}

}  // namespace latticeskin::lattice
