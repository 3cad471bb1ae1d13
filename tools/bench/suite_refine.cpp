// Suite "refine": adaptive refinement of a 20,000-triangle tube under a 120-frame bend (an
// elbow: the middle quarter curves, the ends follow rigidly), against uniform midpoint
// subdivision to the same depth, both producing a deformed mesh on the CPU every frame, with
// each one's largest deviation from the exactly deformed surface at the most bent frame; and
// the Table 1 counts.
//
// Per frame, adaptive = RefineInstance::update + deform_vertices of its output; uniform =
// deform_vertices of the uniformly subdivided mesh (its topology never changes). The exact
// surface is Eq. 1 applied to the input's rest triangles: each output triangle is sampled on a
// barycentric grid and compared with Eq. 1 at the same rest point (parameterised in closed form,
// the lattice being a box).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>

#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/refine_mesh_builder.h>
#include <latticeskin/refine/refine_instance.h>
#include <latticeskin/scenarios/bend.h>
#include <latticeskin/scenarios/shapes.h>
#include <latticeskin/scenarios/table1.h>

#include "bench.h"

namespace latticeskin::bench {

namespace {

constexpr int frames = 120;
constexpr int peak_frame = 60;
constexpr double peak_angle = 1.5707963267948966;
constexpr std::uint32_t depth = 2;
constexpr double threshold = 3e-6;
constexpr int samples_per_edge = 4;  // barycentric grid for the deviation

struct IndexedMesh {
    std::vector<refine::RefineVertex> vertices;
    std::vector<std::uint32_t> indices;
};

// Midpoint subdivision of every triangle, `levels` times, sharing each edge's midpoint between
// the triangles that use the same two corners; new vertices are parameterised as the refine
// layer does in an affine rest lattice (the mean of the ends' global parameters), so where both
// meshes reach the same depth they have the same vertices.
IndexedMesh uniform_subdivision(const refine::RefineMesh& mesh, std::uint32_t levels) {
    const lattice::Lattice& lattice = mesh.lattice();
    const lattice::LatticeDims& dims = lattice.dims();
    const glm::dvec3 cells(dims.cells());
    auto parameter = [&](const lattice::Embedding& e) {
        return glm::dvec3(dims.cell_coords(e.cell)) + glm::dvec3(e.stu);
    };
    IndexedMesh out;
    out.vertices.assign(mesh.corners().begin(), mesh.corners().end());
    for (const refine::RootTriangle& root : mesh.roots())
        out.indices.insert(out.indices.end(), root.corners.begin(), root.corners.end());
    for (std::uint32_t level = 0; level < levels; ++level) {
        std::unordered_map<std::uint64_t, std::uint32_t> midpoints;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
            const auto found = midpoints.find(key);
            if (found != midpoints.end()) return found->second;
            const refine::RefineVertex &va = out.vertices[a], &vb = out.vertices[b];
            const glm::vec3 rest(0.5 *
                                 (glm::dvec3(va.rest_position) + glm::dvec3(vb.rest_position)));
            const glm::dvec3 p = 0.5 * (parameter(va.embedding) + parameter(vb.embedding));
            const glm::dvec3 cell = glm::clamp(glm::floor(p), glm::dvec3(0.0), cells - 1.0);
            const lattice::Embedding e{dims.cell_index(glm::uvec3(cell)),
                                       glm::vec3(glm::clamp(p - cell, 0.0, 1.0))};
            const glm::vec3 normal = glm::normalize(va.rest_normal + vb.rest_normal);
            out.vertices.push_back(
                refine::make_refine_vertex(lattice, e, rest, normal, 0.5f * (va.uv + vb.uv)));
            const std::uint32_t id = static_cast<std::uint32_t>(out.vertices.size() - 1);
            midpoints.emplace(key, id);
            return id;
        };
        std::vector<std::uint32_t> finer;
        finer.reserve(out.indices.size() * 4);
        for (std::size_t t = 0; t < out.indices.size() / 3; ++t) {
            const std::uint32_t a = out.indices[3 * t], b = out.indices[3 * t + 1],
                                c = out.indices[3 * t + 2];
            const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            finer.insert(finer.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
        }
        out.indices = std::move(finer);
    }
    return out;
}

// Largest distance, over a barycentric grid on every triangle, between the triangle with its
// deformed vertices and Eq. 1 at the same point of the rest surface. The lattice is a box, so a
// rest point's global parameters (cell + (s,t,u)) are an affine function of it: the point at
// barycentric b of a triangle has parameters sum b_i p_i of its vertices' parameters.
double max_deviation(const lattice::Lattice& lattice, std::span<const glm::dvec3> control_points,
                     std::span<const refine::RefineVertex> vertices,
                     std::span<const glm::vec3> deformed, std::span<const std::uint32_t> indices) {
    const lattice::LatticeDims& dims = lattice.dims();
    const glm::dvec3 cells(dims.cells());
    double worst = 0.0;
    for (std::size_t t = 0; t < indices.size() / 3; ++t) {
        glm::dvec3 p[3], y[3];
        for (int k = 0; k < 3; ++k) {
            const lattice::Embedding& e = vertices[indices[3 * t + k]].embedding;
            p[k] = glm::dvec3(dims.cell_coords(e.cell)) + glm::dvec3(e.stu);
            y[k] = glm::dvec3(deformed[indices[3 * t + k]]);
        }
        for (int i = 0; i <= samples_per_edge; ++i) {
            for (int j = 0; i + j <= samples_per_edge; ++j) {
                const double b1 = double(i) / samples_per_edge, b2 = double(j) / samples_per_edge;
                const double b0 = 1.0 - b1 - b2;
                const glm::dvec3 q = b0 * p[0] + b1 * p[1] + b2 * p[2];
                const glm::dvec3 cell = glm::clamp(glm::floor(q), glm::dvec3(0.0), cells - 1.0);
                const lattice::EmbeddingD e{dims.cell_index(glm::uvec3(cell)), q - cell};
                const glm::dvec3 exact = lattice::evaluate_ffd(dims, control_points, e);
                const glm::dvec3 approx = b0 * y[0] + b1 * y[1] + b2 * y[2];
                worst = std::max(worst, glm::length(approx - exact));
            }
        }
    }
    return worst;
}

}  // namespace

void run_refine_suite(Json& out) {
    // The Table 1 counts first (the same experiment as tests/refine/test_table1.cpp).
    Result<std::vector<scenarios::Table1Row>> table = scenarios::run_table1();
    if (!table) {
        out["skipped"] = table.status().message();
        return;
    }

    const scenarios::TriangleMesh tube = scenarios::make_tube(1.0, 8.0, 100, 100);
    Result<lattice::Lattice> lattice = scenarios::fit_box_lattice(tube.bounds(), {7, 19, 7}, 0.02);
    if (!lattice) {
        out["skipped"] = lattice.status().message();
        return;
    }
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(*lattice, tube.input(), "tube");
    if (!mesh) {
        out["skipped"] = mesh.status().message();
        return;
    }
    refine::RefineOptions options;
    options.threshold = threshold;
    options.max_depth = depth;
    options.triangle_budget = 16 * mesh->triangle_count();
    Result<refine::RefineInstance> instance = refine::RefineInstance::create(*mesh, options);
    // The same refinement deciding everything with Eq. 1: what the bounds save.
    refine::RefineOptions exact_options = options;
    exact_options.use_bounds = false;
    Result<refine::RefineInstance> exact = refine::RefineInstance::create(*mesh, exact_options);
    if (!instance || !exact) {
        out["skipped"] = (instance ? exact.status() : instance.status()).message();
        return;
    }
    const double build_start = now_seconds();
    const IndexedMesh uniform = uniform_subdivision(*mesh, depth);
    const double uniform_build_seconds = now_seconds() - build_start;

    // The elbow: y in [-1, 1] curves by up to a quarter turn toward +x.
    scenarios::Bend bend;
    bend.begin = -1.0;
    bend.end = 1.0;
    const std::span<const glm::dvec3> rest = lattice->rest_points();
    std::vector<std::vector<glm::vec3>> poses(frames, std::vector<glm::vec3>(rest.size()));
    for (int f = 0; f < frames; ++f) {
        bend.angle = peak_angle * std::sin(3.14159265358979323846 * f / (2.0 * peak_frame));
        scenarios::bend_points(bend, rest, poses[f]);
    }

    const lattice::LatticeDims& dims = lattice->dims();
    std::vector<glm::vec3> positions(instance->capacity().vertices);
    std::vector<glm::vec3> normals(instance->capacity().vertices);
    std::vector<glm::vec3> uniform_positions(uniform.vertices.size());
    std::vector<glm::vec3> uniform_normals(uniform.vertices.size());
    std::vector<double> adaptive_times, update_times, uniform_times, exact_times;
    std::vector<double> evaluated, exact_evaluated, visited, uploaded_index_fraction;
    std::uint32_t triangles_adaptive = 0, adaptive_vertices = 0;
    double deviation_adaptive = 0.0, deviation_uniform = 0.0;
    bool ok = true;
    // Two passes of the animation, adaptive and uniform frame by frame in turn, so that both
    // see the same machine state; the first pass warms up.
    for (int pass = 0; pass < 2 && ok; ++pass) {
        for (int f = 0; f < frames && ok; ++f) {
            const double t0 = now_seconds();
            ok = instance->update(poses[f]).ok();
            const double t1 = now_seconds();
            const std::size_t n = instance->vertices().size();
            ok = ok &&
                 refine::deform_vertices(dims, poses[f], instance->vertices(),
                                         std::span(positions).first(n), std::span(normals).first(n))
                     .ok();
            const double t2 = now_seconds();
            ok = ok && refine::deform_vertices(dims, poses[f], uniform.vertices, uniform_positions,
                                               uniform_normals)
                           .ok();
            const double t3 = now_seconds();
            ok = ok && exact->update(poses[f]).ok();
            const double t4 = now_seconds();
            do_not_optimize(positions[0]);
            do_not_optimize(uniform_positions[0]);
            if (pass == 0) continue;
            adaptive_times.push_back(t2 - t0);
            update_times.push_back(t1 - t0);
            uniform_times.push_back(t3 - t2);
            exact_times.push_back(t4 - t3);
            exact_evaluated.push_back(exact->stats().evaluated_nodes);
            const refine::RefineStats& stats = instance->stats();
            evaluated.push_back(stats.evaluated_nodes);
            visited.push_back(stats.visited_lists);
            std::size_t uploaded = 0;
            for (const refine::IndexRange& r : instance->dirty_index_ranges())
                uploaded += r.end - r.begin;
            uploaded_index_fraction.push_back(double(uploaded) / instance->indices().size());
            if (f == peak_frame) {
                triangles_adaptive = instance->triangle_count();
                adaptive_vertices = stats.vertices;
                // Eq. 1 with the control points the frame used, in double.
                const std::vector<glm::dvec3> exact_points(poses[f].begin(), poses[f].end());
                deviation_adaptive = max_deviation(*lattice, exact_points, instance->vertices(),
                                                   positions, instance->indices());
                deviation_uniform = max_deviation(*lattice, exact_points, uniform.vertices,
                                                  uniform_positions, uniform.indices);
            }
        }
    }
    if (!ok) {
        out["skipped"] = "an update or deformation failed";
        return;
    }

    const double diagonal = mesh->diagonal();
    const std::uint32_t triangles_uniform = static_cast<std::uint32_t>(uniform.indices.size() / 3);
    const double adaptive_us = 1e6 * median(adaptive_times);
    const double uniform_us = 1e6 * median(uniform_times);
    out["update_us_per_frame"] = adaptive_us;
    out["uniform_us_per_frame"] = uniform_us;
    out["update_time_ratio"] = adaptive_us / uniform_us;
    out["triangles_adaptive"] = triangles_adaptive;
    out["triangles_uniform"] = triangles_uniform;
    out["triangle_ratio"] = double(triangles_adaptive) / triangles_uniform;
    out["deviation_adaptive"] = deviation_adaptive / diagonal;
    out["deviation_uniform"] = deviation_uniform / diagonal;
    // What the figures above stand on.
    out["input_triangles"] = mesh->triangle_count();
    out["max_depth"] = depth;
    out["threshold"] = threshold;
    out["refine_only_us_per_frame"] = 1e6 * median(update_times);
    out["evaluated_nodes_per_frame"] = median(evaluated);
    out["refine_only_without_bounds_us_per_frame"] = 1e6 * median(exact_times);
    out["evaluated_nodes_without_bounds_per_frame"] = median(exact_evaluated);
    out["visited_lists_per_frame"] = median(visited);
    out["cells"] = lattice->cell_count();
    out["index_upload_fraction_per_frame"] = median(uploaded_index_fraction);
    out["vertices_adaptive"] = adaptive_vertices;
    out["vertices_uniform"] = uniform.vertices.size();
    out["instance_mib"] = double(instance->capacity().bytes) / (1 << 20);
    out["uniform_build_s"] = uniform_build_seconds;
    Json rows = Json::object();
    for (const scenarios::Table1Row& row : *table)
        rows[row.model] = {{"undeformed", row.undeformed}, {"deformed", row.deformed}};
    out["table1"] = rows;
}

}  // namespace latticeskin::bench
