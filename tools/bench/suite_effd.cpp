// Suite "effd": embedding with the LTT against trying every cell, and the array evaluation of
// Eq. 1 against this machine's FMA peak, on a 12x12x12 twisted lattice.
#include <cstdint>
#include <random>
#include <vector>

#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/generators.h>

#include "bench.h"

namespace latticeskin::bench {

namespace {

constexpr std::size_t embed_count = 100'000;
constexpr std::size_t bruteforce_count = 2'000;
// Eq. 1 nominally: 64 weights x 3 coordinates x (multiply + add).
constexpr double flops_per_evaluation = 384.0;

// The brute-force baseline: Newton from the cell centre in every cell until one holds x.
bool embed_bruteforce(const lattice::Lattice& lattice, const glm::dvec3& x,
                      lattice::EmbeddingD& found) {
    const lattice::EmbedOptions options;
    for (std::uint32_t cell = 0; cell < lattice.cell_count(); ++cell) {
        const lattice::CellSolve solve =
            lattice::solve_in_cell(lattice, cell, x, glm::dvec3(0.5), options);
        if (solve.status == lattice::CellSolveStatus::converged &&
            lattice::inside_unit_cube(solve.stu, options.face_tolerance)) {
            found = {cell, solve.stu};
            return true;
        }
    }
    return false;
}

}  // namespace

void run_effd_suite(Json& out) {
    Result<lattice::Lattice> made = offline::make_twisted_lattice({12, 12, 12});
    if (!made) {
        out["skipped"] = made.status().message();
        return;
    }
    const lattice::Lattice& lattice = *made;
    const lattice::LatticeDims& dims = lattice.dims();

    // Points spread uniformly over cells and parameters, so every one is inside.
    std::mt19937_64 rng(20010601);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<glm::dvec3> points(embed_count);
    for (glm::dvec3& x : points) {
        const lattice::EmbeddingD e{static_cast<std::uint32_t>(rng() % lattice.cell_count()),
                                    {unit(rng), unit(rng), unit(rng)}};
        x = lattice::evaluate_ffd(dims, lattice.rest_points(), e);
    }

    std::vector<lattice::Embedding> embeddings(embed_count);
    std::size_t inside = 0;
    const double embed_seconds = median_seconds(3, [&] {
        Result<lattice::EmbedStats> result = lattice::embed_points(lattice, points, embeddings);
        inside = result ? result->inside : 0;
    });
    std::size_t bruteforce_inside = 0;
    const double bruteforce_seconds = median_seconds(1, [&] {
        bruteforce_inside = 0;
        for (std::size_t i = 0; i < bruteforce_count; ++i) {
            lattice::EmbeddingD found;
            bruteforce_inside += embed_bruteforce(lattice, points[i], found) ? 1 : 0;
        }
    });
    // Every point was made inside; a search that misses one is broken, not slow.
    if (inside != embed_count || bruteforce_inside != bruteforce_count) {
        out["skipped"] = format("embedding found %zu of %zu points, brute force %zu of %zu", inside,
                                embed_count, bruteforce_inside, bruteforce_count);
        return;
    }
    const double embed_rate = double(embed_count) / embed_seconds;
    const double bruteforce_rate = double(bruteforce_count) / bruteforce_seconds;
    out["embed_points_per_s"] = embed_rate;
    out["embed_bruteforce_points_per_s"] = bruteforce_rate;
    out["embed_speedup"] = embed_rate / bruteforce_rate;

    // The vertex order a mesh would be stored in after sorting it by cell offline (cell_order),
    // so that the output is written sequentially.
    const std::vector<std::uint32_t> order = lattice::cell_order(embeddings);
    std::vector<lattice::Embedding> sorted(embed_count);
    std::vector<glm::vec3> rest(embed_count);
    for (std::size_t i = 0; i < embed_count; ++i) {
        sorted[i] = embeddings[order[i]];
        rest[i] = glm::vec3(points[order[i]]);
    }
    Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(dims, sorted, rest);
    if (!groups) {
        out["skipped"] = groups.status().message();
        return;
    }
    const std::vector<glm::vec3> control_points = lattice.rest_points_float();
    std::vector<glm::vec3> deformed(embed_count);
    const int passes = 20;
    const double eval_seconds = median_seconds(7, [&] {
        for (int pass = 0; pass < passes; ++pass) {
            const Status status = lattice::deform_points(*groups, control_points, deformed);
            do_not_optimize(status.ok());
            do_not_optimize(deformed[pass]);
        }
    });
    const double eval_rate = double(embed_count) * passes / eval_seconds;
    const double eval_gflops = eval_rate * flops_per_evaluation * 1e-9;
    const double fma_gflops = measure_fma_gflops();
    out["eval_points_per_s"] = eval_rate;
    out["eval_gflops"] = eval_gflops;
    out["fma_gflops"] = fma_gflops;
    out["eval_fraction_of_fma_peak"] = fma_gflops > 0.0 ? eval_gflops / fma_gflops : 0.0;
}

}  // namespace latticeskin::bench
