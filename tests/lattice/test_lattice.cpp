// offline::build_lattice's validation, the generators, the bounds and the LTT's coverage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <span>
#include <vector>

#include <doctest/doctest.h>

#include <glm/matrix.hpp>

#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/lattice/lattice.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/lattice_builder.h>

#include "lattice_fixtures.h"

using namespace latticeskin;

namespace {

// A regular grid of dims with unit spacing, control point (i,j,k) at (i,j,k).
latticeskin::Vector<glm::dvec3> unit_grid(const lattice::LatticeDims& dims) {
    latticeskin::Vector<glm::dvec3> points(dims.point_count());
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            for (std::uint32_t i = 0; i < dims.nx; ++i)
                points[dims.point_index(i, j, k)] = glm::dvec3(i, j, k);
        }
    }
    return points;
}

// Eq. 1 in one cell, written out here (uniform cubic B-spline weights of the cell's 4x4x4 block)
// so the coverage check below shares no code with the library's evaluation or embedding.
void cubic_bspline(double t, double b[4], double d[4]) {
    const double u = 1.0 - t;
    b[0] = u * u * u / 6.0;
    b[1] = (3.0 * t * t * t - 6.0 * t * t + 4.0) / 6.0;
    b[2] = (-3.0 * t * t * t + 3.0 * t * t + 3.0 * t + 1.0) / 6.0;
    b[3] = t * t * t / 6.0;
    d[0] = -0.5 * u * u;
    d[1] = 1.5 * t * t - 2.0 * t;
    d[2] = -1.5 * t * t + t + 0.5;
    d[3] = 0.5 * t * t;
}

glm::dvec3 cell_image(const lattice::Lattice& lattice, const glm::uvec3& c, const glm::dvec3& stu,
                      glm::dmat3& jacobian) {
    double bs[4], bt[4], bu[4], ds[4], dt[4], du[4];
    cubic_bspline(stu.x, bs, ds);
    cubic_bspline(stu.y, bt, dt);
    cubic_bspline(stu.z, bu, du);
    glm::dvec3 q(0.0), qs(0.0), qt(0.0), qu(0.0);
    for (std::uint32_t n = 0; n < 4; ++n) {
        for (std::uint32_t m = 0; m < 4; ++m) {
            for (std::uint32_t l = 0; l < 4; ++l) {
                const glm::dvec3& p = lattice.rest_points()[lattice.dims().block_point(c, l, m, n)];
                q += bs[l] * bt[m] * bu[n] * p;
                qs += ds[l] * bt[m] * bu[n] * p;
                qt += bs[l] * dt[m] * bu[n] * p;
                qu += bs[l] * bt[m] * du[n] * p;
            }
        }
    }
    jacobian = glm::dmat3(qs, qt, qu);
    return q;
}

// Per cell, the bounding box of its image: by the convex-hull property, that of the cell's 64
// Bezier control points, converted here from its B-spline block along each axis.
latticeskin::Vector<lattice::Aabb> bezier_hulls(const lattice::Lattice& lattice) {
    static constexpr double to_bezier[4][4] = {
        {1.0 / 6, 4.0 / 6, 1.0 / 6, 0.0},
        {0.0, 4.0 / 6, 2.0 / 6, 0.0},
        {0.0, 2.0 / 6, 4.0 / 6, 0.0},
        {0.0, 1.0 / 6, 4.0 / 6, 1.0 / 6},
    };
    const lattice::LatticeDims& dims = lattice.dims();
    latticeskin::Vector<lattice::Aabb> hulls(lattice.cell_count());
    for (std::uint32_t cell = 0; cell < lattice.cell_count(); ++cell) {
        const glm::uvec3 c = dims.cell_coords(cell);
        glm::dvec3 block[4][4][4];
        for (std::uint32_t n = 0; n < 4; ++n)
            for (std::uint32_t m = 0; m < 4; ++m)
                for (std::uint32_t l = 0; l < 4; ++l)
                    block[n][m][l] = lattice.rest_points()[dims.block_point(c, l, m, n)];
        for (int axis = 0; axis < 3; ++axis) {
            glm::dvec3 next[4][4][4] = {};
            for (int n = 0; n < 4; ++n)
                for (int m = 0; m < 4; ++m)
                    for (int l = 0; l < 4; ++l)
                        for (int r = 0; r < 4; ++r) {
                            const int at[3] = {l, m, n};
                            int from[3] = {l, m, n};
                            from[axis] = r;
                            next[n][m][l] +=
                                to_bezier[at[axis]][r] * block[from[2]][from[1]][from[0]];
                        }
            std::copy(&next[0][0][0], &next[0][0][0] + 64, &block[0][0][0]);
        }
        for (const glm::dvec3& p : std::span<const glm::dvec3>(&block[0][0][0], 64))
            hulls[cell].extend(p);
    }
    return hulls;
}

// A root of Eq. 1 = x in one cell; how far (s,t,u) lies outside [0,1]^3 (0 when within).
struct CellRoot {
    std::uint32_t cell = 0;
    glm::dvec3 stu{0.0};
    double beyond = 0.0;
};

// Every cell with a root of Eq. 1 = x: damped Newton (backtracking on |residual|) from up to 9
// starts (the centre, then near the corners; the first that converges gives the cell's root), in
// each cell whose Bezier hull holds x (no other cell's image reaches x). Newton searches the
// widened box [-0.5, 1.5]^3, so a root just past a face is found too and reported with its
// distance beyond the cell.
latticeskin::Vector<CellRoot> solve_every_cell(const lattice::Lattice& lattice,
                                               std::span<const lattice::Aabb> hulls,
                                               const glm::dvec3& x) {
    const lattice::LatticeDims& dims = lattice.dims();
    latticeskin::Vector<CellRoot> roots;
    for (std::uint32_t cell = 0; cell < lattice.cell_count(); ++cell) {
        const glm::uvec3 c = dims.cell_coords(cell);
        const lattice::Aabb& hull = hulls[cell];
        if (!hull.contains(x)) continue;
        const glm::dvec3 e = hull.extent();
        const double tolerance = 1e-13 * std::max({e.x, e.y, e.z});
        for (int start = 0; start < 9; ++start) {
            const int corner = start - 1;
            glm::dvec3 stu = start == 0 ? glm::dvec3(0.5)
                                        : glm::dvec3(corner & 1 ? 0.8 : 0.2, corner & 2 ? 0.8 : 0.2,
                                                     corner & 4 ? 0.8 : 0.2);
            glm::dmat3 jacobian;
            glm::dvec3 residual = cell_image(lattice, c, stu, jacobian) - x;
            for (int iteration = 0; iteration < 40 && glm::length(residual) > tolerance;
                 ++iteration) {
                if (!(std::abs(glm::determinant(jacobian)) > 0.0)) break;
                const glm::dvec3 step = -(glm::inverse(jacobian) * residual);
                double scale = 1.0;
                glm::dvec3 next_stu, next_residual;
                glm::dmat3 next_jacobian;
                for (int halving = 0; halving < 12; ++halving, scale *= 0.5) {
                    next_stu = glm::clamp(stu + scale * step, -0.5, 1.5);
                    next_residual = cell_image(lattice, c, next_stu, next_jacobian) - x;
                    if (glm::length(next_residual) < glm::length(residual)) break;
                }
                if (!(glm::length(next_residual) < glm::length(residual))) break;
                stu = next_stu;
                residual = next_residual;
                jacobian = next_jacobian;
            }
            if (!(glm::length(residual) <= tolerance)) continue;
            const glm::dvec3 past = glm::max(-stu, stu - 1.0);
            roots.push_back({cell, stu, std::max({past.x, past.y, past.z, 0.0})});
            break;
        }
    }
    return roots;
}

}  // namespace

TEST_CASE("create rejects too few control points, a wrong count and non-finite points") {
    const Result<lattice::Lattice> small = offline::build_lattice({3, 4, 4}, unit_grid({3, 4, 4}));
    REQUIRE_FALSE(small.ok());
    CHECK(small.status().code() == StatusCode::invalid_argument);
    CHECK(small.status().message() == "lattice 3x4x4: every axis needs at least 4 control points");

    const Result<lattice::Lattice> count = offline::build_lattice({4, 4, 4}, unit_grid({4, 4, 5}));
    REQUIRE_FALSE(count.ok());
    CHECK(count.status().message() == "lattice 4x4x4 needs 64 control points, got 80");

    latticeskin::Vector<glm::dvec3> points = unit_grid({5, 4, 4});
    points[lattice::LatticeDims{5, 4, 4}.point_index(2, 1, 2)].y = NAN;
    const Result<lattice::Lattice> nan = offline::build_lattice({5, 4, 4}, points);
    REQUIRE_FALSE(nan.ok());
    CHECK(nan.status().message() == "control point 47 (2,1,2) is not finite");

    const Result<lattice::Lattice> huge = offline::build_lattice({1024, 1024, 1024}, {});
    REQUIRE_FALSE(huge.ok());
    CHECK(huge.status().code() == StatusCode::out_of_memory);
}

TEST_CASE("a folding lattice is rejected with a message naming the folding cell") {
    const lattice::LatticeDims dims{8, 8, 8};
    latticeskin::Vector<glm::dvec3> points = unit_grid(dims);
    // Swap the layers x = 5 and x = 6. Along x, cell c uses layers c..c+3, and dx/ds is
    // sum_l B'_l(s) x_l: cells 2 and 3 (layers 2,3,4,6 and 3,4,6,5) stay increasing, but cell 4
    // (layers 4,6,5,7) has dx/ds = 1/2 at s = 0 and -1/4 at s = 1/2. The first folding cell in
    // index order is therefore (4,0,0).
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            std::swap(points[dims.point_index(5, j, k)].x, points[dims.point_index(6, j, k)].x);
        }
    }
    const Result<lattice::Lattice> folded = offline::build_lattice(dims, points);
    REQUIRE_FALSE(folded.ok());
    CHECK(folded.status().message().find("cell 4 (4,0,0): the lattice folds: Jacobian determinant "
                                         "changes sign") == 0);

    // Flattening a whole layer makes cells degenerate rather than folded.
    latticeskin::Vector<glm::dvec3> flat = unit_grid(dims);
    for (glm::dvec3& p : flat)
        p.z = 0.0;
    const Result<lattice::Lattice> degenerate = offline::build_lattice(dims, flat);
    REQUIRE_FALSE(degenerate.ok());
    CHECK(degenerate.status().message().find("cell 0 (0,0,0): the lattice is degenerate") == 0);
}

TEST_CASE("a mirrored lattice is valid and reports its orientation") {
    const lattice::LatticeDims dims{5, 5, 5};
    latticeskin::Vector<glm::dvec3> points = unit_grid(dims);
    const Result<lattice::Lattice> right = offline::build_lattice(dims, points);
    REQUIRE(right.ok());
    CHECK(right->orientation() == 1);
    for (glm::dvec3& p : points)
        p.x = -p.x;
    const Result<lattice::Lattice> mirrored = offline::build_lattice(dims, points);
    REQUIRE(mirrored.ok());
    CHECK(mirrored->orientation() == -1);
}

TEST_CASE("generators reject nonsense shapes") {
    CHECK_FALSE(
        offline::make_box_lattice(lattice::Aabb{{0, 0, 0}, {1, 0, 1}}, {5, 5, 5}).ok());  // flat
    CHECK_FALSE(offline::make_box_lattice(lattice::Aabb{{0, 0, 0}, {1, 1, 1}}, {5, 3, 5}).ok());
    CHECK_FALSE(offline::make_bent_lattice({5, 5, 5}, offline::BentShape{2.0, 1.0, 1.0}).ok());
    CHECK_FALSE(
        offline::make_bulged_lattice({5, 5, 5}, offline::BulgedShape{glm::dvec3(1.0), 1.5}).ok());
    CHECK_FALSE(
        offline::make_twisted_lattice({5, 5, 5}, offline::TwistedShape{glm::dvec3(1.0), NAN}).ok());
    CHECK_FALSE(offline::make_star_lattice({5, 5, 5}, offline::StarShape{1, 1.0, 0.5, 1.0}).ok());
}

TEST_CASE("the box lattice's region and cells are exactly the requested box") {
    const lattice::Aabb region{{-1.0, 0.5, 2.0}, {1.5, 2.0, 3.0}};
    const Result<lattice::Lattice> box = offline::make_box_lattice(region, {7, 6, 5});
    REQUIRE(box.ok());
    CHECK(box->cell_count() == 4 * 3 * 2);
    for (int a = 0; a < 3; ++a) {
        CHECK(box->region_bounds().min[a] == doctest::Approx(region.min[a]).epsilon(1e-14));
        CHECK(box->region_bounds().max[a] == doctest::Approx(region.max[a]).epsilon(1e-14));
    }
    // Cell (1,2,1) spans [min + (1,2,1) * spacing, min + (2,3,2) * spacing].
    const glm::dvec3 spacing = region.extent() / glm::dvec3(4, 3, 2);
    const lattice::Aabb& cell = box->cell_bounds(box->dims().cell_index({1, 2, 1}));
    for (int a = 0; a < 3; ++a) {
        const double lo = region.min[a] + glm::dvec3(1, 2, 1)[a] * spacing[a];
        CHECK(cell.min[a] == doctest::Approx(lo).epsilon(1e-14));
        CHECK(cell.max[a] == doctest::Approx(lo + spacing[a]).epsilon(1e-14));
    }
}

TEST_CASE("every cell's image lies inside its bounds, every control point inside the lattice's") {
    std::mt19937_64 rng(7);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        const lattice::Aabb all = lattice::control_point_bounds(lattice.rest_points());
        CHECK(all.min == lattice.control_bounds().min);
        CHECK(all.max == lattice.control_bounds().max);
        int outside = 0;
        for (int i = 0; i < 2000; ++i) {
            const lattice::EmbeddingD e = test::random_embedding(rng, lattice);
            const glm::dvec3 x = lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), e);
            const lattice::Aabb& cell = lattice.cell_bounds(e.cell);
            const double slack = 1e-12 * lattice.cell_size(e.cell);
            const bool in_cell = glm::all(glm::greaterThanEqual(x, cell.min - slack)) &&
                                 glm::all(glm::lessThanEqual(x, cell.max + slack));
            if (!in_cell || !lattice.region_bounds().contains(x) || !all.contains(x)) ++outside;
        }
        CHECK(outside == 0);
        // The Bezier bounds are tighter than the 64 control points of the cell.
        const std::uint32_t middle = lattice.cell_count() / 2;
        CHECK(lattice.cell_size(middle) < 3.0 * test::stencil_size(lattice, middle));
    }
}

TEST_CASE("the LTT gives a cell to every cube whose centre lies in the region") {
    // Inside is decided here without embed_point: a point is inside when some cell has a root
    // of Eq. 1 = point within [0,1]^3 (to 1e-9 in (s,t,u), embed_point's face tolerance being
    // 1e-10), outside when no cell has one within 1e-6; points between are too close to the
    // surface to call and are left out (counted). Samples: every cube's centre, and random
    // points over the LTT's box. Includes the concave star, where the sweep alone misses cubes
    // and the growing pass and the candidate lists must cover them.
    constexpr double inside_slack = 1e-9, outside_slack = 1e-6;
    std::mt19937_64 rng(15);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        const lattice::Ltt& table = lattice.ltt();
        const glm::uvec3 dims = table.dims();
        const latticeskin::Vector<lattice::Aabb> hulls = bezier_hulls(lattice);
        latticeskin::Vector<glm::dvec3> samples;
        for (std::uint32_t z = 0; z < dims.z; ++z) {
            for (std::uint32_t y = 0; y < dims.y; ++y) {
                for (std::uint32_t x = 0; x < dims.x; ++x) {
                    samples.push_back(table.origin() +
                                      (glm::dvec3(x, y, z) + 0.5) * table.cube_edge());
                    REQUIRE(table.cube_at(samples.back()) == x + dims.x * (y + dims.y * z));
                }
            }
        }
        const std::size_t centres = samples.size();
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        for (int i = 0; i < 1000; ++i) {
            const glm::dvec3 f(unit(rng), unit(rng), unit(rng));
            samples.push_back(table.origin() + f * glm::dvec3(dims) * table.cube_edge());
        }
        int inside = 0, outside = 0, undecided = 0, wrong_outcome = 0, wrong_cell = 0,
            wrong_stu = 0, inside_centres = 0, missing = 0, unlisted = 0;
        for (std::size_t i = 0; i < samples.size(); ++i) {
            const glm::dvec3& point = samples[i];
            const latticeskin::Vector<CellRoot> roots = solve_every_cell(lattice, hulls, point);
            double nearest = INFINITY;
            for (const CellRoot& root : roots)
                nearest = std::min(nearest, root.beyond);
            const lattice::EmbedResult result = lattice::embed_point(lattice, point);
            REQUIRE(result.outcome != lattice::EmbedOutcome::not_converged);
            if (nearest > inside_slack && nearest <= outside_slack) {
                ++undecided;
                continue;
            }
            if (nearest > outside_slack) {
                ++outside;
                if (result.outcome != lattice::EmbedOutcome::outside) ++wrong_outcome;
                continue;
            }
            ++inside;
            const std::uint32_t cube = table.cube_at(point);
            if (i < centres) {
                ++inside_centres;
                if (table.cell(cube) == lattice::outside_cell) ++missing;
            }
            const auto candidates = table.candidates(cube);
            for (const CellRoot& root : roots) {
                if (root.beyond <= inside_slack && std::find(candidates.begin(), candidates.end(),
                                                             root.cell) == candidates.end()) {
                    ++unlisted;
                }
            }
            if (result.outcome != lattice::EmbedOutcome::inside) {
                ++wrong_outcome;
                continue;
            }
            const auto root = std::find_if(roots.begin(), roots.end(), [&](const CellRoot& r) {
                return r.cell == result.embedding.cell && r.beyond <= inside_slack;
            });
            if (root == roots.end()) {
                ++wrong_cell;
            } else if (glm::length(glm::clamp(root->stu, 0.0, 1.0) - result.embedding.stu) > 1e-8) {
                ++wrong_stu;
            }
        }
        MESSAGE(name, ": ", inside, " inside, ", outside, " outside, ", undecided, " undecided");
        CHECK(inside > 100);
        CHECK(outside > 10);
        CHECK(undecided <= 2);
        CHECK(wrong_outcome == 0);
        CHECK(wrong_cell == 0);
        CHECK(wrong_stu == 0);
        CHECK(missing == 0);
        CHECK(unlisted == 0);
        CHECK(table.filled_cube_count() >= static_cast<std::uint32_t>(inside_centres));
    }
}
