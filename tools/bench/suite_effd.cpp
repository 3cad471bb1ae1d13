// Suite "effd": embedding with the LTT against trying every cell (each rejected by its bounds
// first, as the fallback does), and the array evaluation of Eq. 1 against this machine's FMA
// peak, on a 12x12x12 twisted lattice; the same evaluation on a real mesh's embeddings in mesh
// order (eval_mesh_*) and on a cylinder lattice of as many points (blocks across the periodic
// seam are gathered); and the
// twisted limb of scenarios/twist.h (a cylinder lattice against the box the character layer
// fits, with as many control points).
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/procedural/creature.h>
#include <latticeskin/scenarios/twist.h>

#include "bench.h"

namespace latticeskin::bench {

namespace {

constexpr std::size_t embed_count = 100'000;
constexpr std::size_t bruteforce_count = 20'000;
// Eq. 1 nominally: 64 weights x 3 coordinates x (multiply + add).
constexpr double flops_per_evaluation = 384.0;

// The brute-force baseline: every cell in turn, rejected by its bounds (padded as the embedding's
// fallback pads them) before Newton from the cell centre, until one holds x. What the LTT adds
// over it is only the search: the per-cell test is the one the fallback makes.
bool embed_bruteforce(const lattice::Lattice& lattice, const glm::dvec3& x,
                      lattice::EmbeddingD& found) {
    constexpr double bounds_padding = 1e-6;  // of the cell size, as lattice/src/embed.cpp
    const lattice::EmbedOptions options;
    for (std::uint32_t cell = 0; cell < lattice.cell_count(); ++cell) {
        const lattice::Aabb& box = lattice.cell_bounds(cell);
        const double pad = bounds_padding * lattice.cell_size(cell);
        if (!glm::all(glm::greaterThanEqual(x, box.min - pad)) ||
            !glm::all(glm::lessThanEqual(x, box.max + pad))) {
            continue;
        }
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

// Points per second of FfdDeformJob over these embeddings, in the order given (a mesh's own
// vertex order writes the output where its vertices lie) or, with in_cell_order, stored in cell
// order (as a mesh sorted by cell offline, cell_order) so that the output is written
// sequentially.
double eval_points_per_s(const lattice::Lattice& lattice,
                         std::span<const lattice::Embedding> embeddings,
                         std::span<const glm::vec3> positions, bool in_cell_order,
                         std::string& error) {
    const std::size_t count = embeddings.size();
    latticeskin::Vector<std::uint32_t> order(count);
    for (std::size_t i = 0; i < count; ++i)
        order[i] = static_cast<std::uint32_t>(i);
    if (in_cell_order) order = lattice::cell_order(embeddings);
    latticeskin::Vector<lattice::Embedding> sorted(count);
    latticeskin::Vector<glm::vec3> rest(count);
    for (std::size_t i = 0; i < count; ++i) {
        sorted[i] = embeddings[order[i]];
        rest[i] = positions[order[i]];
    }
    Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(lattice.dims(), sorted, rest);
    if (!groups) {
        error = groups.status().message();
        return 0.0;
    }
    const latticeskin::Vector<glm::vec3> control_points = lattice.rest_points_float();
    latticeskin::Vector<glm::vec3> deformed(count);
    const int passes = 20;
    const double seconds = median_seconds(7, [&] {
        for (int pass = 0; pass < passes; ++pass) {
            do_not_optimize(lattice::FfdDeformJob{&*groups, control_points, deformed}.run());
            do_not_optimize(deformed[pass]);
        }
    });
    return double(count) * passes / seconds;
}

// Points spread uniformly over cells and parameters, so every one is inside.
void random_points(const lattice::Lattice& lattice, std::mt19937_64& rng, std::size_t count,
                   latticeskin::Vector<lattice::Embedding>& embeddings,
                   latticeskin::Vector<glm::dvec3>& points) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    embeddings.resize(count);
    points.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
        const lattice::EmbeddingD e{static_cast<std::uint32_t>(rng() % lattice.cell_count()),
                                    {unit(rng), unit(rng), unit(rng)}};
        embeddings[i] = lattice::to_float(e);
        points[i] = lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), e);
    }
}

latticeskin::Vector<glm::vec3> rest_of(const latticeskin::Vector<glm::dvec3>& points) {
    return latticeskin::Vector<glm::vec3>(points.begin(), points.end());
}

// Eq. 1 over a real mesh's embeddings: the generated centipede's bind-pose vertices (as many as
// the uniform points) in the box lattice the character set-up fits around them. Its cells hold
// very different point counts (empty ones too), and in mesh order neighbouring vertices share
// cells but the output is written in the cells' visiting order.
// Fills the eval_mesh_* figures of `out`; eval_mesh_ratio is against the uniform points' rate.
void mesh_eval_experiment(double uniform_rate, Json& out) {
    const auto skip = [&](const std::string& why) { out["eval_mesh_skipped"] = why; };
    Result<anim::Model> model =
        procedural::build_creature(procedural::centipede(std::uint32_t(embed_count), 60));
    if (!model) return skip(model.status().message());
    latticeskin::Vector<glm::dvec3> points;
    lattice::Aabb bounds;
    for (const anim::Mesh& mesh : model->meshes) {
        for (const anim::Primitive& primitive : mesh.primitives) {
            for (const glm::vec3& p : primitive.positions) {
                points.emplace_back(p);
                bounds.extend(points.back());
            }
        }
    }
    Result<lattice::Lattice> lattice = offline::fit_box_lattice(bounds, {});
    if (!lattice) return skip(lattice.status().message());
    latticeskin::Vector<lattice::Embedding> embeddings(points.size());
    Result<lattice::EmbedStats> embedded = lattice::embed_points(*lattice, points, embeddings);
    if (!embedded) return skip(embedded.status().message());
    std::string error;
    const double mesh_order =
        eval_points_per_s(*lattice, embeddings, rest_of(points), false, error);
    const double cell_order = eval_points_per_s(*lattice, embeddings, rest_of(points), true, error);
    if (!error.empty()) return skip(error);
    const lattice::LatticeDims& dims = lattice->dims();
    out["eval_mesh_model"] =
        format("generated centipede, %zu vertices (%zu inside), %ux%ux%u lattice", points.size(),
               embedded->inside, dims.nx, dims.ny, dims.nz);
    out["eval_mesh_points_per_s"] = mesh_order;
    out["eval_mesh_cell_order_points_per_s"] = cell_order;
    out["eval_mesh_ratio"] = mesh_order / uniform_rate;
}

Json twist_json(const scenarios::TwistFit& fit) {
    Json j;
    j["lattice"] = fit.lattice;
    j["control_points"] = fit.control_points;
    j["max_deviation"] = fit.max_deviation;
    j["roundness"] = fit.roundness;
    j["retarget_max_deviation"] = fit.retarget_max_deviation;
    j["retarget_roundness"] = fit.retarget_roundness;
    return j;
}

// The twisted limb: the tilted tube in a cylinder lattice of 4 x 6 x 13 control points (the
// fewest around it, the rest along it) and in the box the character layer fits with at most as
// many; then the same tube along z, where a box with the cylinder's layers follows the twist
// exactly as well (the error is the blend between rigidly rotated layers, the same for both).
Json twist_experiment() {
    Json out;
    const scenarios::TwistedTube tube;
    out["tube_radius"] = tube.radius;
    out["tube_length"] = tube.length;
    out["twist_radians"] = tube.twist;
    out["tilt_radians"] = std::acos(tube.axis.z);
    const lattice::LatticeDims cylinder_dims{4, 6, 13};
    Result<lattice::Lattice> cylinder = scenarios::tube_cylinder_lattice(tube, cylinder_dims);
    if (!cylinder) return Json{{"skipped", cylinder.status().message()}};
    Result<lattice::Lattice> box = scenarios::tube_box_lattice(tube, cylinder_dims.point_count());
    if (!box) return Json{{"skipped", box.status().message()}};
    const Result<scenarios::TwistFit> on_cylinder = scenarios::measure_twist(*cylinder, tube);
    const Result<scenarios::TwistFit> on_box = scenarios::measure_twist(*box, tube);
    if (!on_cylinder || !on_box) {
        return Json{{"skipped", (on_cylinder ? on_box : on_cylinder).status().message()}};
    }
    out["cylinder"] = twist_json(*on_cylinder);
    out["box"] = twist_json(*on_box);
    out["max_deviation_ratio"] = on_box->max_deviation / on_cylinder->max_deviation;
    out["retarget_max_deviation_ratio"] =
        on_box->retarget_max_deviation / on_cylinder->retarget_max_deviation;

    scenarios::TwistedTube aligned = tube;
    aligned.axis = glm::dvec3(0.0, 0.0, 1.0);
    Result<lattice::Lattice> aligned_cylinder =
        scenarios::tube_cylinder_lattice(aligned, cylinder_dims);
    const double half = 1.25 * aligned.radius;
    Result<lattice::Lattice> aligned_box = offline::make_box_lattice(
        lattice::Aabb{{-half, -half, 0.0}, {half, half, aligned.length}}, {4, 4, cylinder_dims.nz});
    if (!aligned_cylinder || !aligned_box) return out;
    const Result<scenarios::TwistFit> a = scenarios::measure_twist(*aligned_cylinder, aligned);
    const Result<scenarios::TwistFit> b = scenarios::measure_twist(*aligned_box, aligned);
    if (!a || !b) return out;
    out["aligned"] = {{"cylinder_max_deviation", a->max_deviation},
                      {"box_lattice", b->lattice},
                      {"box_max_deviation", b->max_deviation}};
    return out;
}

}  // namespace

void run_effd_suite(Json& out) {
    Result<lattice::Lattice> made = offline::make_twisted_lattice({12, 12, 12});
    if (!made) {
        out["skipped"] = made.status().message();
        return;
    }
    const lattice::Lattice& lattice = *made;

    std::mt19937_64 rng(20010601);
    latticeskin::Vector<glm::dvec3> points;
    latticeskin::Vector<lattice::Embedding> embeddings;
    random_points(lattice, rng, embed_count, embeddings, points);
    std::size_t inside = 0;
    const double embed_seconds = median_seconds(3, [&] {
        Result<lattice::EmbedStats> result = lattice::embed_points(lattice, points, embeddings);
        inside = result ? result->inside : 0;
    });
    std::size_t bruteforce_inside = 0;
    const double bruteforce_seconds = median_seconds(5, [&] {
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

    std::string error;
    const double eval_rate = eval_points_per_s(lattice, embeddings, rest_of(points), true, error);
    if (!error.empty()) {
        out["skipped"] = error;
        return;
    }
    const double eval_gflops = eval_rate * flops_per_evaluation * 1e-9;
    const double fma_gflops = measure_fma_gflops();
    out["kernels"] = kernels();
    out["eval_points_per_s"] = eval_rate;
    out["eval_gflops"] = eval_gflops;
    out["fma_gflops"] = fma_gflops;
    out["eval_fraction_of_fma_peak"] = fma_gflops > 0.0 ? eval_gflops / fma_gflops : 0.0;
    mesh_eval_experiment(eval_rate, out);

    // A cylinder lattice with the twisted one's point count (12 x 12 x 12, 12 angular cells, a
    // quarter of them across the seam), the same number of points.
    Result<lattice::Lattice> cylinder = offline::make_cylinder_lattice({12, 12, 12});
    if (cylinder) {
        latticeskin::Vector<lattice::Embedding> cylinder_embeddings;
        latticeskin::Vector<glm::dvec3> cylinder_points;
        random_points(*cylinder, rng, embed_count, cylinder_embeddings, cylinder_points);
        const double rate = eval_points_per_s(*cylinder, cylinder_embeddings,
                                              rest_of(cylinder_points), true, error);
        out["eval_cylinder_points_per_s"] = rate;
        out["eval_cylinder_ratio"] = rate / eval_rate;
    }
    out["twist"] = twist_experiment();
}

}  // namespace latticeskin::bench
