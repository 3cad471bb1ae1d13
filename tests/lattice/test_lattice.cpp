// offline::build_lattice's validation, the generators, the bounds and the LTT's coverage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <doctest/doctest.h>

#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/lattice/lattice.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/lattice_builder.h>

#include "lattice_fixtures.h"

using namespace latticeskin;

namespace {

// A regular grid of dims with unit spacing, control point (i,j,k) at (i,j,k).
std::vector<glm::dvec3> unit_grid(const lattice::LatticeDims& dims) {
    std::vector<glm::dvec3> points(dims.point_count());
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            for (std::uint32_t i = 0; i < dims.nx; ++i)
                points[dims.point_index(i, j, k)] = glm::dvec3(i, j, k);
        }
    }
    return points;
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

    std::vector<glm::dvec3> points = unit_grid({5, 4, 4});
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
    std::vector<glm::dvec3> points = unit_grid(dims);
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
    std::vector<glm::dvec3> flat = unit_grid(dims);
    for (glm::dvec3& p : flat)
        p.z = 0.0;
    const Result<lattice::Lattice> degenerate = offline::build_lattice(dims, flat);
    REQUIRE_FALSE(degenerate.ok());
    CHECK(degenerate.status().message().find("cell 0 (0,0,0): the lattice is degenerate") == 0);
}

TEST_CASE("a mirrored lattice is valid and reports its orientation") {
    const lattice::LatticeDims dims{5, 5, 5};
    std::vector<glm::dvec3> points = unit_grid(dims);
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
    // Includes the concave star, where the sweep alone misses cubes and the growing pass and
    // the candidate lists must cover them.
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        const lattice::Ltt& table = lattice.ltt();
        const glm::uvec3 dims = table.dims();
        int inside = 0, missing = 0, unlisted = 0;
        for (std::uint32_t z = 0; z < dims.z; ++z) {
            for (std::uint32_t y = 0; y < dims.y; ++y) {
                for (std::uint32_t x = 0; x < dims.x; ++x) {
                    const glm::dvec3 centre =
                        table.origin() + (glm::dvec3(x, y, z) + 0.5) * table.cube_edge();
                    const std::uint32_t cube = table.cube_at(centre);
                    REQUIRE(cube == x + dims.x * (y + dims.y * z));
                    const lattice::EmbedResult result = lattice::embed_point(lattice, centre);
                    REQUIRE(result.outcome != lattice::EmbedOutcome::not_converged);
                    if (result.outcome != lattice::EmbedOutcome::inside) continue;
                    ++inside;
                    if (table.cell(cube) == lattice::outside_cell) ++missing;
                    const auto candidates = table.candidates(cube);
                    if (std::find(candidates.begin(), candidates.end(), result.embedding.cell) ==
                        candidates.end()) {
                        ++unlisted;
                    }
                }
            }
        }
        CHECK(inside > 100);
        CHECK(missing == 0);
        CHECK(unlisted == 0);
        CHECK(table.filled_cube_count() >= static_cast<std::uint32_t>(inside));
    }
}
