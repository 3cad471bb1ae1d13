// The grouped array path against Eq. 1 evaluated point by point in double.
#include <limits>
#include <random>

#include <doctest/doctest.h>

#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/evaluate.h>

#include "lattice_fixtures.h"

using namespace latticeskin;

TEST_CASE("FfdDeformJob matches Eq. 1 per point, in the caller's order, outside points at rest") {
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> jitter(-0.2, 0.2);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        // Deformed control points: the rest lattice jittered by a fraction of its size.
        const double size = glm::length(lattice.control_bounds().extent());
        latticeskin::Vector<glm::dvec3> moved(lattice.rest_points().begin(),
                                              lattice.rest_points().end());
        for (glm::dvec3& p : moved)
            p += 0.1 * size * glm::dvec3(jitter(rng), jitter(rng), jitter(rng));
        const latticeskin::Vector<glm::vec3> moved_float(moved.begin(), moved.end());

        // Random cells in random order (runs of every length, incl. partial groups of 8), with
        // every seventh point outside.
        const std::size_t count = 1237;
        latticeskin::Vector<lattice::Embedding> embeddings(count);
        latticeskin::Vector<glm::vec3> rest(count);
        for (std::size_t i = 0; i < count; ++i) {
            rest[i] = glm::vec3(float(i), -1.0f, 2.0f);
            if (i % 7 == 3) continue;
            embeddings[i] = lattice::to_float(test::random_embedding(rng, lattice));
        }
        const Result<lattice::CellGroupedEmbeddings> groups =
            lattice::CellGroupedEmbeddings::create(lattice.dims(), embeddings, rest);
        REQUIRE(groups.ok());
        CHECK(groups->point_count() == count);
        CHECK(groups->outside_count() == (count + 3) / 7);

        latticeskin::Vector<glm::vec3> out(count, glm::vec3(NAN));
        REQUIRE(lattice::FfdDeformJob{&*groups, moved_float, out}.run());
        double worst = 0.0;
        int outside_moved = 0;
        for (std::size_t i = 0; i < count; ++i) {
            if (!embeddings[i].inside()) {
                if (out[i] != rest[i]) ++outside_moved;
                continue;
            }
            const lattice::EmbeddingD e{embeddings[i].cell, glm::dvec3(embeddings[i].stu)};
            const glm::dvec3 expected = lattice::evaluate_ffd(lattice.dims(), moved, e);
            worst = std::max(worst, glm::length(glm::dvec3(out[i]) - expected) / size);
        }
        CHECK(outside_moved == 0);
        CHECK(worst < 1e-6);
    }
}

TEST_CASE("cell_order sorts by cell, stably, outside points last") {
    const latticeskin::Vector<lattice::Embedding> embeddings = {
        {4, {}}, {lattice::outside_cell, {}}, {1, {}}, {4, {}}, {0, {}},
        {1, {}}, {lattice::outside_cell, {}}};
    const latticeskin::Vector<std::uint32_t> order = lattice::cell_order(embeddings);
    CHECK(order == latticeskin::Vector<std::uint32_t>{4, 2, 5, 0, 3, 1, 6});
}

TEST_CASE("grouping and deforming reject inconsistent input") {
    const lattice::LatticeDims dims{5, 5, 5};
    const latticeskin::Vector<glm::vec3> rest(2);
    const latticeskin::Vector<lattice::Embedding> bad_cell = {{8, {0.5f, 0.5f, 0.5f}}, {}};
    const Result<lattice::CellGroupedEmbeddings> cell =
        lattice::CellGroupedEmbeddings::create(dims, bad_cell, rest);
    REQUIRE_FALSE(cell.ok());
    CHECK(cell.status().message() == "cell groups: embeddings[0]: cell 8 out of range (8 cells)");

    const latticeskin::Vector<lattice::Embedding> bad_stu = {{1, {0.5f, 1.5f, 0.5f}}, {}};
    CHECK_FALSE(lattice::CellGroupedEmbeddings::create(dims, bad_stu, rest).ok());
    const latticeskin::Vector<lattice::Embedding> nan_stu = {{1, {0.5f, NAN, 0.5f}}, {}};
    CHECK_FALSE(lattice::CellGroupedEmbeddings::create(dims, nan_stu, rest).ok());
    CHECK_FALSE(
        lattice::CellGroupedEmbeddings::create(dims, bad_cell, latticeskin::Vector<glm::vec3>(3))
            .ok());

    const latticeskin::Vector<lattice::Embedding> good = {{7, {0.5f, 0.5f, 0.5f}}, {}};
    const Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(dims, good, rest);
    REQUIRE(groups.ok());
    latticeskin::Vector<glm::vec3> out(2);
    const latticeskin::Vector<glm::vec3> too_few(124), enough(125);
    CHECK_FALSE(lattice::FfdDeformJob{&*groups, too_few, out}.run());
    CHECK(lattice::FfdDeformJob{&*groups, too_few, out}.validate().message() ==
          "ffd deform: 124 control points for a 5x5x5 lattice");
    latticeskin::Vector<glm::vec3> short_out(1);
    CHECK_FALSE(lattice::FfdDeformJob{&*groups, enough, short_out}.run());
    CHECK(lattice::FfdDeformJob{&*groups, enough, short_out}.validate().message() ==
          "ffd deform: output holds 1 points, the embeddings 2");
    CHECK_FALSE(lattice::FfdDeformJob{nullptr, enough, out}.run());
    CHECK(lattice::FfdDeformJob{nullptr, enough, out}.validate().message() ==
          "ffd deform: no embeddings");
    latticeskin::Vector<glm::vec3> not_finite(125);
    not_finite[31].y = std::numeric_limits<float>::quiet_NaN();
    CHECK(lattice::FfdDeformJob{&*groups, not_finite, out}.validate().message() ==
          "ffd deform: control point 31 is not finite");
    CHECK(lattice::FfdDeformJob{&*groups, enough, out}.validate().ok());
    // Nothing written by a refused run.
    latticeskin::Vector<glm::vec3> untouched(2, glm::vec3(7.0f));
    CHECK_FALSE(lattice::FfdDeformJob{&*groups, too_few, untouched}.run());
    CHECK(untouched == latticeskin::Vector<glm::vec3>(2, glm::vec3(7.0f)));
}
