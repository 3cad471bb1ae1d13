// The spirit of the paper's Table 1: bending flat-faced models adds many triangles relative to
// their size, bending an already finely tessellated one adds few; and where they go.
#include <cstdio>
#include <numeric>

#include <doctest/doctest.h>

#include <latticeskin/scenarios/table1.h>

using namespace latticeskin;

TEST_CASE("Table 1: flat models gain far more triangles than a fine sphere") {
    Result<latticeskin::Vector<scenarios::Table1Row>> rows = scenarios::run_table1();
    REQUIRE(rows.ok());
    REQUIRE(rows->size() == 3);
    std::printf("Table 1 (RBF bend along y, threshold %g of the diagonal, depth %u)\n",
                scenarios::table1_options().threshold, scenarios::table1_options().max_depth);
    std::printf("  %-10s %10s %10s %8s  added along y\n", "model", "undeformed", "deformed",
                "ratio");
    for (const scenarios::Table1Row& row : *rows) {
        std::printf("  %-10s %10u %10u %8.2f ", row.model.c_str(), row.undeformed, row.deformed,
                    double(row.deformed) / row.undeformed);
        for (const std::int64_t added : row.added_histogram)
            std::printf(" %lld", static_cast<long long>(added));
        std::printf("\n");
        // The histogram accounts for every added triangle.
        CHECK(std::accumulate(row.added_histogram.begin(), row.added_histogram.end(),
                              std::int64_t(0)) == std::int64_t(row.deformed) - row.undeformed);
    }
    const scenarios::Table1Row &cube = (*rows)[0], &bookcase = (*rows)[1], &sphere = (*rows)[2];
    // Undeformed: nothing is refined.
    CHECK(cube.undeformed == 12);
    CHECK(bookcase.undeformed == 108);
    CHECK(sphere.undeformed == 2 * 64 * 31);
    auto ratio = [](const scenarios::Table1Row& r) { return double(r.deformed) / r.undeformed; };
    // The flat models multiply their count; the sphere's small triangles barely feel the bend
    // (at this fineness their centroid errors stay below the threshold: it may gain none).
    CHECK(ratio(cube) >= 5.0);
    CHECK(ratio(bookcase) >= 5.0);
    CHECK(ratio(sphere) >= 1.0);
    CHECK(ratio(sphere) < 1.5);
    CHECK(ratio(cube) >= 4.0 * ratio(sphere));
    CHECK(ratio(bookcase) >= 4.0 * ratio(sphere));
}
