// Embedding: round trips, the closed form of the box, invariance, extrapolation, faces,
// extreme scales, warm starts and reported failures.
#include <algorithm>
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/lattice_builder.h>

#include "lattice_fixtures.h"

using namespace latticeskin;

namespace {

double max_abs(const glm::dvec3& d) {
    return std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
}

// Cell coordinates plus (s,t,u): the point's position in the whole lattice's parameter space,
// which is the same whichever of two adjacent cells holds a point on their common face.
glm::dvec3 global_parameter(const lattice::Lattice& lattice, const lattice::EmbeddingD& e) {
    return glm::dvec3(lattice.dims().cell_coords(e.cell)) + e.stu;
}

// The difference of two global parameters, modulo the cell count along periodic axes (a point
// on the seam is at 0 in the first cell and at the cell count in the last).
glm::dvec3 parameter_difference(const lattice::Lattice& lattice, const glm::dvec3& a,
                                const glm::dvec3& b) {
    const lattice::LatticeDims& dims = lattice.dims();
    glm::dvec3 d = a - b;
    for (int axis = 0; axis < 3; ++axis) {
        if (!dims.is_periodic(axis)) continue;
        const double n = dims.cells()[axis];
        d[axis] -= n * std::round(d[axis] / n);
    }
    return d;
}

double residual(const lattice::Lattice& lattice, const lattice::EmbeddingD& e,
                const glm::dvec3& x) {
    return glm::length(lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), e) - x);
}

// A point on one of the outer faces of the cell grid (not across a periodic axis, which has
// none), with the face's outward unit normal.
struct BoundaryPoint {
    glm::dvec3 x;
    glm::dvec3 outward;
    double size;
};

BoundaryPoint random_boundary_point(std::mt19937_64& rng, const lattice::Lattice& lattice) {
    std::uniform_real_distribution<double> unit(0.05, 0.95);
    const lattice::LatticeDims& dims = lattice.dims();
    const glm::uvec3 cells = dims.cells();
    int axis = static_cast<int>(rng() % 3);
    while (dims.is_periodic(axis))
        axis = (axis + 1) % 3;
    const int side = static_cast<int>(rng() % 2);
    glm::uvec3 c(rng() % cells.x, rng() % cells.y, rng() % cells.z);
    c[axis] = side == 0 ? 0 : cells[axis] - 1;
    lattice::EmbeddingD e{dims.cell_index(c), {unit(rng), unit(rng), unit(rng)}};
    e.stu[axis] = side;
    glm::dmat3 jacobian;
    const glm::dvec3 x = lattice::evaluate_ffd_jacobian(dims, lattice.rest_points(), e, jacobian);
    // cross(J[a+1], J[a+2]) points toward increasing parameter a when det J > 0.
    const glm::dvec3 normal =
        glm::normalize(glm::cross(jacobian[(axis + 1) % 3], jacobian[(axis + 2) % 3]));
    const double sign = (side == 1 ? 1.0 : -1.0) * lattice.orientation();
    return {x, sign * normal, test::stencil_size(lattice, e.cell)};
}

}  // namespace

TEST_CASE("round trip: 10,000 points per generator embed back to themselves") {
    std::mt19937_64 rng(21);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        lattice::EmbedStats stats;
        double worst = 0.0;
        for (int i = 0; i < 10'000; ++i) {
            const lattice::EmbeddingD truth = test::random_embedding(rng, lattice);
            const glm::dvec3 x =
                lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), truth);
            const lattice::EmbedResult result = lattice::embed_point(lattice, x);
            stats.add(result);
            if (result.outcome != lattice::EmbedOutcome::inside) continue;
            worst = std::max(worst, residual(lattice, result.embedding, x) /
                                        test::stencil_size(lattice, result.embedding.cell));
        }
        CHECK(stats.inside == 10'000);
        CHECK(worst <= 1e-9);
        MESSAGE(name << ": " << stats.extrapolated << " extrapolated (" << stats.extrapolation_steps
                     << " steps), " << stats.fallback << " fallback, "
                     << double(stats.newton_iterations) / stats.points
                     << " Newton iterations per point");
    }
}

TEST_CASE(
    "points pushed just outside the region along the normal are outside, just inside inside") {
    std::mt19937_64 rng(22);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        int out_wrong = 0, in_wrong = 0;
        for (int i = 0; i < 1000; ++i) {
            const BoundaryPoint p = random_boundary_point(rng, lattice);
            const double push = (i % 2 == 0 ? 1e-6 : 1e-2) * p.size;
            if (lattice::embed_point(lattice, p.x + push * p.outward).outcome !=
                lattice::EmbedOutcome::outside) {
                ++out_wrong;
            }
            const lattice::EmbedResult in =
                lattice::embed_point(lattice, p.x - 1e-6 * p.size * p.outward);
            if (in.outcome != lattice::EmbedOutcome::inside) ++in_wrong;
        }
        CHECK(out_wrong == 0);
        CHECK(in_wrong == 0);
        // Far away and off the table.
        const lattice::Aabb& bounds = lattice.control_bounds();
        CHECK(lattice::embed_point(lattice, bounds.max + bounds.extent()).outcome ==
              lattice::EmbedOutcome::outside);
        CHECK(lattice::embed_point(lattice, glm::dvec3(NAN)).outcome ==
              lattice::EmbedOutcome::outside);
    }
}

TEST_CASE("the box lattice's embedding is its affine closed form") {
    const lattice::Aabb region{{-1.0, 0.5, 2.0}, {1.5, 2.0, 3.0}};
    const lattice::LatticeDims dims{7, 6, 5};
    const Result<lattice::Lattice> box = offline::make_box_lattice(region, dims);
    REQUIRE(box.ok());
    const glm::dvec3 cells(dims.cells());
    const glm::dvec3 spacing = region.extent() / cells;
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    double worst = 0.0;
    int failed = 0;
    for (int i = 0; i < 3000; ++i) {
        glm::dvec3 x = region.min + glm::dvec3(unit(rng), unit(rng), unit(rng)) * region.extent();
        // Every third point exactly on a plane between cells, or on the region's boundary.
        if (i % 3 == 0) x.x = region.min.x + double(rng() % (dims.nx - 2)) * spacing.x;
        if (i % 5 == 0) x.z = region.min.z + double(rng() % (dims.nz - 2)) * spacing.z;
        const lattice::EmbedResult result = lattice::embed_point(*box, x);
        if (result.outcome != lattice::EmbedOutcome::inside) {
            ++failed;
            continue;
        }
        const glm::dvec3 expected = (x - region.min) / spacing;
        const glm::dvec3 got = global_parameter(*box, result.embedding);
        worst = std::max(worst, max_abs(got - expected));
    }
    CHECK(failed == 0);
    CHECK(worst < 1e-12);
    // Just beyond each face of the region.
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 low = 0.5 * (region.min + region.max), high = low;
        low[a] = region.min[a] - 1e-6 * spacing[a];
        high[a] = region.max[a] + 1e-6 * spacing[a];
        CHECK(lattice::embed_point(*box, low).outcome == lattice::EmbedOutcome::outside);
        CHECK(lattice::embed_point(*box, high).outcome == lattice::EmbedOutcome::outside);
    }
}

TEST_CASE("points on cell faces, edges and corners embed consistently") {
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        const lattice::LatticeDims& dims = lattice.dims();
        double worst_parameter = 0.0, worst_residual = 0.0;
        int failed = 0;
        for (std::uint32_t cell = 0; cell < lattice.cell_count(); ++cell) {
            // The 27 points of {0, 1/2, 1}^3: corners, edge and face midpoints, the centre.
            for (int code = 0; code < 27; ++code) {
                const lattice::EmbeddingD e{cell,
                                            glm::dvec3(code % 3, (code / 3) % 3, code / 9) * 0.5};
                const glm::dvec3 x = lattice::evaluate_ffd(dims, lattice.rest_points(), e);
                const lattice::EmbedResult result = lattice::embed_point(lattice, x);
                if (result.outcome != lattice::EmbedOutcome::inside) {
                    ++failed;
                    continue;
                }
                const glm::dvec3 d =
                    parameter_difference(lattice, global_parameter(lattice, result.embedding),
                                         global_parameter(lattice, e));
                worst_parameter = std::max(worst_parameter, max_abs(d));
                worst_residual = std::max(worst_residual, residual(lattice, result.embedding, x) /
                                                              test::stencil_size(lattice, cell));
            }
        }
        CHECK(failed == 0);
        CHECK(worst_parameter < 1e-9);
        CHECK(worst_residual < 1e-9);
    }
}

TEST_CASE("embedding is invariant under affine maps of lattice and points") {
    const glm::dmat3 rotation(
        glm::rotate(glm::dmat4(1.0), 2.1, glm::normalize(glm::dvec3(-1, 0.5, 2))));
    const glm::dmat3 shear(glm::dvec3(1.5, 0.2, 0.0), glm::dvec3(0.4, 0.8, 0.1),
                           glm::dvec3(0.0, -0.3, 1.2));
    const glm::dvec3 offset(-3.0, 7.0, 0.25);
    std::mt19937_64 rng(24);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        for (const glm::dmat3& a : {rotation, shear}) {
            INFO(name);
            const Result<lattice::Lattice> moved =
                offline::build_lattice(lattice.dims(), test::transformed(lattice, a, offset));
            REQUIRE(moved.ok());
            double worst = 0.0;
            int mismatched = 0;
            for (int i = 0; i < 300; ++i) {
                const lattice::EmbeddingD truth = test::random_embedding(rng, lattice, 0.01);
                const glm::dvec3 x =
                    lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), truth);
                const lattice::EmbedResult original = lattice::embed_point(lattice, x);
                const lattice::EmbedResult mapped = lattice::embed_point(*moved, a * x + offset);
                if (original.outcome != lattice::EmbedOutcome::inside ||
                    mapped.outcome != lattice::EmbedOutcome::inside ||
                    original.embedding.cell != mapped.embedding.cell) {
                    ++mismatched;
                    continue;
                }
                const glm::dvec3 d = mapped.embedding.stu - original.embedding.stu;
                worst = std::max(worst, max_abs(d));
                // The deformed image moves by the same map.
                const glm::dvec3 image =
                    lattice::evaluate_ffd(moved->dims(), moved->rest_points(), mapped.embedding);
                const double size = glm::length(moved->control_bounds().extent());
                worst = std::max(worst, glm::length(image - (a * x + offset)) / size);
            }
            CHECK(mismatched == 0);
            CHECK(worst < 1e-5);
        }
    }
}

TEST_CASE(
    "extrapolation: a coarse LTT holds the wrong cell, the walk still lands in the right one") {
    // Cubes about two cells wide overlap up to 27 cells; each holds one of them.
    offline::LttOptions coarse;
    coarse.cubes_per_cell = 1.0 / 8.0;
    const Result<lattice::Lattice> made = offline::make_twisted_lattice({8, 8, 8}, {}, coarse);
    REQUIRE(made.ok());
    const lattice::Lattice& lattice = *made;
    std::mt19937_64 rng(25);
    int wrong_start = 0, stepped = 0, mismatched = 0, wrong_cell = 0;
    lattice::EmbedStats stats;
    for (int i = 0; i < 2000; ++i) {
        // Away from faces, so exactly one cell holds each point.
        const lattice::EmbeddingD truth = test::random_embedding(rng, lattice, 0.02);
        const glm::dvec3 x = lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), truth);
        const lattice::EmbedResult result = lattice::embed_point(lattice, x);
        stats.add(result);
        if (result.embedding.cell != truth.cell) ++wrong_cell;
        const bool started_wrong = lattice.ltt().cell(lattice.ltt().cube_at(x)) != truth.cell;
        const bool searched = result.extrapolation_steps > 0 || result.used_fallback;
        wrong_start += started_wrong ? 1 : 0;
        stepped += result.extrapolation_steps > 0 ? 1 : 0;
        if (started_wrong != searched) ++mismatched;
    }
    MESSAGE(wrong_start << " of 2000 points started in the wrong cell; " << stats.extrapolated
                        << " needed " << stats.extrapolation_steps << " extrapolation steps, "
                        << stats.fallback << " the fallback");
    CHECK(stats.inside == 2000);
    CHECK(wrong_cell == 0);
    CHECK(mismatched == 0);
    CHECK(wrong_start > 1000);  // most cubes overlap several cells
    CHECK(stepped == static_cast<int>(stats.extrapolated));
    CHECK(stats.extrapolated > 900);
    CHECK(stats.extrapolation_steps >= stats.extrapolated);
}

TEST_CASE("tiny and huge lattices embed to the same relative tolerance") {
    const Result<lattice::Lattice> unit = offline::make_twisted_lattice({6, 6, 7});
    REQUIRE(unit.ok());
    std::mt19937_64 rng(26);
    for (const double scale : {1e-4, 1e4}) {
        INFO("scale " << scale);
        const glm::dvec3 offset = glm::dvec3(3.0, -2.0, 1.0) * scale * 10.0;
        const Result<lattice::Lattice> scaled = offline::build_lattice(
            unit->dims(), test::transformed(*unit, glm::dmat3(scale), offset));
        REQUIRE(scaled.ok());
        double worst_residual = 0.0, worst_parameter = 0.0;
        int failed = 0;
        for (int i = 0; i < 1000; ++i) {
            const lattice::EmbeddingD truth = test::random_embedding(rng, *scaled, 0.01);
            const glm::dvec3 x =
                lattice::evaluate_ffd(scaled->dims(), scaled->rest_points(), truth);
            const lattice::EmbedResult result = lattice::embed_point(*scaled, x);
            if (result.outcome != lattice::EmbedOutcome::inside ||
                result.embedding.cell != truth.cell) {
                ++failed;
                continue;
            }
            worst_residual = std::max(worst_residual, residual(*scaled, result.embedding, x) /
                                                          test::stencil_size(*scaled, truth.cell));
            const glm::dvec3 d = result.embedding.stu - truth.stu;
            worst_parameter = std::max(worst_parameter, max_abs(d));
        }
        CHECK(failed == 0);
        CHECK(worst_residual < 1e-9);
        CHECK(worst_parameter < 1e-9);
    }
}

TEST_CASE("a Newton that cannot converge is reported, not accepted") {
    const Result<lattice::Lattice> bent = offline::make_bent_lattice({7, 8, 5});
    REQUIRE(bent.ok());
    lattice::EmbedOptions starved;
    starved.max_newton_iterations = 1;
    std::mt19937_64 rng(27);
    latticeskin::Vector<glm::dvec3> points;
    int inside_wrong = 0, outside = 0, not_converged = 0;
    for (int i = 0; i < 200; ++i) {
        const lattice::EmbeddingD truth = test::random_embedding(rng, *bent, 0.05);
        const glm::dvec3 x = lattice::evaluate_ffd(bent->dims(), bent->rest_points(), truth);
        points.push_back(x);
        const lattice::EmbedResult result = lattice::embed_point(*bent, x, starved);
        if (result.outcome == lattice::EmbedOutcome::outside) ++outside;
        if (result.outcome == lattice::EmbedOutcome::not_converged) {
            ++not_converged;
            CHECK(result.embedding.cell == lattice::outside_cell);
            CHECK(result.undecided_cell < bent->cell_count());
            CHECK(result.undecided_residual > starved.tolerance);
        }
        if (result.outcome == lattice::EmbedOutcome::inside &&
            residual(*bent, result.embedding, x) > 1e-9 * test::stencil_size(*bent, truth.cell)) {
            ++inside_wrong;
        }
    }
    CHECK(outside == 0);
    CHECK(inside_wrong == 0);
    CHECK(not_converged > 150);

    latticeskin::Vector<lattice::Embedding> out(points.size());
    const Result<lattice::EmbedStats> all = lattice::embed_points(*bent, points, out, starved);
    REQUIRE_FALSE(all.ok());
    CHECK(all.status().code() == StatusCode::not_converged);
    CHECK(all.status().message().find("points[") == 0);
    CHECK(all.status().message().find("did not converge in cell") != std::string::npos);

    // With the default options every one of them embeds.
    const Result<lattice::EmbedStats> fine = lattice::embed_points(*bent, points, out);
    REQUIRE(fine.ok());
    CHECK(fine->inside == points.size());
}

TEST_CASE("a warm start from a neighbour's embedding gives the same result in fewer steps") {
    const Result<lattice::Lattice> made = offline::make_twisted_lattice({7, 7, 7});
    REQUIRE(made.ok());
    const lattice::Lattice& lattice = *made;
    std::mt19937_64 rng(28);
    std::uniform_real_distribution<double> nudge(-0.3, 0.3);
    std::size_t cold_iterations = 0, warm_iterations = 0, cold_steps = 0, warm_steps = 0;
    int different = 0, outside = 0;
    for (int i = 0; i < 1000; ++i) {
        // Two endpoints of a short edge, possibly in adjacent cells, and its midpoint (which
        // can lie just outside, the twisted boundary not being convex).
        const lattice::EmbeddingD a = test::random_embedding(rng, lattice);
        const glm::dvec3 pa = lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), a);
        glm::dvec3 pb_global =
            global_parameter(lattice, a) + glm::dvec3(nudge(rng), nudge(rng), nudge(rng));
        pb_global = glm::clamp(pb_global, glm::dvec3(0.0), glm::dvec3(lattice.dims().cells()));
        const glm::uvec3 cb = glm::min(glm::uvec3(pb_global), lattice.dims().cells() - 1u);
        const lattice::EmbeddingD b{lattice.dims().cell_index(cb), pb_global - glm::dvec3(cb)};
        const glm::dvec3 mid =
            0.5 * (pa + lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), b));

        const lattice::EmbedResult cold = lattice::embed_point(lattice, mid);
        const lattice::EmbedResult warm = lattice::embed_point_from(lattice, mid, a);
        REQUIRE(cold.outcome != lattice::EmbedOutcome::not_converged);
        REQUIRE(warm.outcome == cold.outcome);
        if (cold.outcome != lattice::EmbedOutcome::inside) {
            ++outside;
            continue;
        }
        cold_iterations += cold.newton_iterations;
        warm_iterations += warm.newton_iterations;
        cold_steps += cold.extrapolation_steps;
        warm_steps += warm.extrapolation_steps;
        const glm::dvec3 d =
            global_parameter(lattice, warm.embedding) - global_parameter(lattice, cold.embedding);
        if (max_abs(d) > 1e-9) ++different;
    }
    CHECK(different == 0);
    CHECK(outside < 10);
    MESSAGE("Newton iterations: cold " << cold_iterations << ", warm " << warm_iterations
                                       << "; extrapolation steps: cold " << cold_steps << ", warm "
                                       << warm_steps);
    CHECK(warm_steps < cold_steps);
    CHECK(warm_iterations <= cold_iterations);

    // An unusable guess falls back to the LTT.
    const glm::dvec3 x = lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(),
                                               lattice::EmbeddingD{5, glm::dvec3(0.3)});
    for (const lattice::EmbeddingD& guess :
         {lattice::EmbeddingD{}, lattice::EmbeddingD{lattice.cell_count(), glm::dvec3(0.5)},
          lattice::EmbeddingD{0, glm::dvec3(NAN)}}) {
        const lattice::EmbedResult result = lattice::embed_point_from(lattice, x, guess);
        REQUIRE(result.outcome == lattice::EmbedOutcome::inside);
        CHECK(result.embedding.cell == 5);
    }
}

TEST_CASE("embed_points stores float embeddings and counts outside points") {
    const Result<lattice::Lattice> made = offline::make_bulged_lattice({6, 6, 6});
    REQUIRE(made.ok());
    std::mt19937_64 rng(29);
    latticeskin::Vector<glm::vec3> points;
    latticeskin::Vector<lattice::EmbeddingD> truths;
    for (int i = 0; i < 500; ++i) {
        truths.push_back(test::random_embedding(rng, *made, 0.01));
        points.push_back(
            glm::vec3(lattice::evaluate_ffd(made->dims(), made->rest_points(), truths.back())));
    }
    points.push_back(glm::vec3(made->control_bounds().max) * 2.0f);
    latticeskin::Vector<lattice::Embedding> out(points.size());
    const Result<lattice::EmbedStats> stats = lattice::embed_points(*made, points, out);
    REQUIRE(stats.ok());
    CHECK(stats->points == 501);
    CHECK(stats->inside == 500);
    CHECK(stats->outside == 1);
    CHECK(out.back().cell == lattice::outside_cell);
    for (std::size_t i = 0; i < truths.size(); ++i) {
        // Embedding the float position moves (s,t,u) by about float precision.
        CHECK(out[i].cell == truths[i].cell);
        CHECK(glm::length(glm::dvec3(out[i].stu) - truths[i].stu) < 1e-5);
    }
    latticeskin::Vector<lattice::Embedding> too_small(3);
    CHECK(lattice::embed_points(*made, points, too_small).status().code() ==
          StatusCode::invalid_argument);
}
