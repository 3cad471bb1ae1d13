// Suite "refine": adaptive refinement of a 5,000-triangle tube under a 120-frame bend (an
// elbow: the middle eighth curves, the ends follow rigidly), looking at a quarter of the lattice
// per update as a character does, against uniform midpoint
// subdivision at equal accuracy: the shallowest uniform level whose largest deviation from the
// exactly deformed surface at the most bent frame is at most the adaptive output's (RMS beside
// the maxima), both producing a deformed mesh on the CPU every frame; and the Table 1 counts.
//
// Figs. 6-7, what the two boundary policies cost ("policies": "split" and "resubdivide"): on the
// same tube with the same options bent from rest to the most bent frame in one update, and on
// CesiumMan (../shared) through the character layer (its default refinement options) over its
// clip, the output triangles, the splits the criterion
// asked for against the closure splits the resubdivide policy adds to boundary triangles (Fig.
// 7's cascade) and the balance splits of coarser neighbours, and the minimum angles of the new
// triangles (those with a refinement midpoint), in rest space: how many slivers the split
// policy's three-way cuts (Fig. 6c) make. All from RefineInstance's public output and stats.
//
// Per frame, adaptive = RefineInstance::update + deform_vertices of its output; uniform =
// deform_vertices of the uniformly subdivided mesh (its topology never changes); medians of
// those, and means of the update alone (refine_only_*), with and without the bounds. The exact
// surface is Eq. 1 applied to the input's rest triangles: each output triangle is sampled on a
// barycentric grid and compared with Eq. 1 at the same rest point (parameterised in closed form,
// the lattice being a box).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/character_builder.h>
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
constexpr std::uint32_t depth = 3;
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

// How far a triangle mesh with deformed vertices lies from Eq. 1 at the same points of the
// rest surface, over a barycentric grid on every triangle: the largest distance and the RMS
// (each triangle's samples weighted by its rest area). The lattice is a box, so a rest point's
// global parameters (cell + (s,t,u)) are an affine function of it: the point at barycentric b of
// a triangle has parameters sum b_i p_i of its vertices' parameters.
struct Deviation {
    double max = 0.0, rms = 0.0;
};

template <class VertexAt>
Deviation deviation(const lattice::Lattice& lattice, std::span<const glm::dvec3> control_points,
                    VertexAt vertex, std::span<const glm::vec3> deformed,
                    std::span<const std::uint32_t> indices) {
    const lattice::LatticeDims& dims = lattice.dims();
    const glm::dvec3 cells(dims.cells());
    Deviation d;
    double weighted = 0.0, area = 0.0;
    for (std::size_t t = 0; t < indices.size() / 3; ++t) {
        glm::dvec3 p[3], y[3], x[3];
        for (int k = 0; k < 3; ++k) {
            const refine::RefineVertex& v = vertex(indices[3 * t + k]);
            p[k] = glm::dvec3(dims.cell_coords(v.embedding.cell)) + glm::dvec3(v.embedding.stu);
            y[k] = glm::dvec3(deformed[indices[3 * t + k]]);
            x[k] = glm::dvec3(v.rest_position);
        }
        const double a = 0.5 * glm::length(glm::cross(x[1] - x[0], x[2] - x[0]));
        double sum = 0.0;
        int samples = 0;
        for (int i = 0; i <= samples_per_edge; ++i) {
            for (int j = 0; i + j <= samples_per_edge; ++j) {
                const double b1 = double(i) / samples_per_edge, b2 = double(j) / samples_per_edge;
                const double b0 = 1.0 - b1 - b2;
                const glm::dvec3 q = b0 * p[0] + b1 * p[1] + b2 * p[2];
                const glm::dvec3 cell = glm::clamp(glm::floor(q), glm::dvec3(0.0), cells - 1.0);
                const lattice::EmbeddingD e{dims.cell_index(glm::uvec3(cell)), q - cell};
                const glm::dvec3 exact = lattice::evaluate_ffd(dims, control_points, e);
                const double distance = glm::length(b0 * y[0] + b1 * y[1] + b2 * y[2] - exact);
                d.max = std::max(d.max, distance);
                sum += distance * distance;
                ++samples;
            }
        }
        weighted += a * sum / samples;
        area += a;
    }
    d.rms = area > 0.0 ? std::sqrt(weighted / area) : 0.0;
    return d;
}

// Smallest interior angle of a triangle, degrees.
double min_angle_degrees(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const auto angle = [](const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& r) {
        const glm::dvec3 u = q - p, v = r - p;
        return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
    };
    return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)}) * 57.29577951308232;
}

// What a boundary policy did, summed over updates.
struct PolicyTally {
    double triangles = 0.0;  // output triangles, summed over the sampled states
    std::uint32_t states = 0;
    std::uint64_t splits = 0, forced = 0, closure = 0;
    std::vector<double> min_angles;  // of new triangles, every sampled state

    void add_update(const refine::RefineStats& stats) {
        splits += stats.splits;
        forced += stats.forced_splits;
        closure += stats.closure_splits;
    }
    // The output's new triangles: those with a vertex beyond the input's corners.
    void add_state(const refine::RefineInstance& refined) {
        triangles += refined.triangle_count();
        ++states;
        const std::uint32_t corners = refined.mesh().corner_count();
        const std::span<const std::uint32_t> indices = refined.indices();
        const auto rest = [&](std::size_t i) {
            return glm::dvec3(refined.vertex(indices[i]).rest_position);
        };
        for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
            if (indices[t] < corners && indices[t + 1] < corners && indices[t + 2] < corners)
                continue;
            min_angles.push_back(min_angle_degrees(rest(t), rest(t + 1), rest(t + 2)));
        }
    }
    Json json() const {
        const std::uint64_t criterion = splits - forced - closure;
        std::vector<std::uint64_t> histogram(6, 0);  // 10-degree bins, 0 .. 60
        std::size_t slivers = 0;
        for (const double a : min_angles) {
            ++histogram[std::min<std::size_t>(5, static_cast<std::size_t>(a / 10.0))];
            slivers += a < 10.0;
        }
        Json j;
        j["triangles"] = states > 0 ? triangles / states : 0.0;
        j["splits"] = splits;
        // A closure split may split a triangle the criterion would have split later in the
        // same update, so the criterion's count depends on the policy too.
        j["criterion_splits"] = criterion;
        j["closure_splits"] = closure;
        j["forced_splits"] = forced;
        j["closure_splits_per_criterion_split"] = criterion > 0 ? double(closure) / criterion : 0.0;
        j["forced_splits_per_criterion_split"] = criterion > 0 ? double(forced) / criterion : 0.0;
        j["new_triangles"] = states > 0 ? double(min_angles.size()) / states : 0.0;
        j["new_min_angle_histogram_deg"] = histogram;  // [0,10), [10,20), ... [50,60]
        j["new_sliver_fraction"] = min_angles.empty() ? 0.0 : double(slivers) / min_angles.size();
        j["new_min_angle_deg"] =
            min_angles.empty() ? 0.0 : *std::min_element(min_angles.begin(), min_angles.end());
        j["new_median_min_angle_deg"] = min_angles.empty() ? 0.0 : median(min_angles);
        return j;
    }
};

// The tube from rest to `bent` in one update (looking at the whole lattice).
Json tube_policy(const refine::RefineMesh& mesh, refine::RefineOptions options,
                 refine::BoundaryPolicy policy, std::span<const glm::vec3> rest,
                 std::span<const glm::vec3> bent) {
    options.boundary = policy;
    options.sweep_period = 1;
    Result<refine::RefineInstance> instance = refine::RefineInstance::create(mesh, options);
    if (!instance) return Json{{"skipped", instance.status().message()}};
    PolicyTally tally;
    if (!instance->update(rest).ok() || !instance->update(bent).ok())
        return Json{{"skipped", "an update failed"}};
    tally.add_update(instance->stats());
    tally.add_state(*instance);
    Json j = tally.json();
    j["input_triangles"] = mesh.triangle_count();
    return j;
}

// CesiumMan's clip through the character layer (its default refinement options but for the
// policy), 60 frames, every lattice primitive refined.
Json cesium_man_policy(refine::BoundaryPolicy policy) {
    const std::optional<std::filesystem::path> shared = shared_dir();
    if (!shared) return Json{{"skipped", "../shared not found"}};
    Result<anim::Model> model =
        gltf::import_file(*shared / "assets/gltf/CesiumMan/glTF/CesiumMan.gltf");
    if (!model) return Json{{"skipped", model.status().message()}};
    character::CharacterOptions options;
    options.refine.boundary = policy;
    Result<character::CharacterAsset> built = offline::build_character(
        std::make_shared<const anim::Model>(std::move(model).value()), options);
    if (!built) return Json{{"skipped", built.status().message()}};
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    character::CharacterInstance instance = make_instance(asset);
    if (!instance.animation().animator().play(0).ok())
        return Json{{"skipped", "CesiumMan's clip does not play"}};
    const double duration = asset->model().clips.empty() ? 0.0 : asset->model().clips[0].duration;
    constexpr int clip_frames = 60;
    PolicyTally tally;
    std::uint32_t input_triangles = 0;
    for (std::uint32_t lp = 0; lp < asset->primitives().size(); ++lp)
        input_triangles += asset->primitives()[lp].refine_mesh.triangle_count();
    for (int f = 0; f < clip_frames; ++f) {
        if (!instance.update(float(duration / clip_frames)).ok())
            return Json{{"skipped", "an update failed"}};
        for (std::uint32_t lp = 0; lp < asset->primitives().size(); ++lp) {
            const refine::RefineInstance* refined = instance.refinement(lp);
            if (refined == nullptr) continue;
            tally.add_update(refined->stats());
            tally.add_state(*refined);
        }
    }
    Json j = tally.json();
    j["input_triangles"] = input_triangles;
    j["frames"] = clip_frames;
    return j;
}

}  // namespace

void run_refine_suite(Json& out) {
    // The Table 1 counts first (the same experiment as tests/refine/test_table1.cpp).
    Result<latticeskin::Vector<scenarios::Table1Row>> table = scenarios::run_table1();
    if (!table) {
        out["skipped"] = table.status().message();
        return;
    }

    const scenarios::TriangleMesh tube = scenarios::make_tube(1.0, 8.0, 50, 50);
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
    options.triangle_budget = 32 * mesh->triangle_count();
    // Looks at a quarter of the lattice per update, as a character's refinement does.
    options.sweep_period = 4;
    Result<refine::RefineInstance> instance = refine::RefineInstance::create(*mesh, options);
    // The same refinement deciding everything with Eq. 1: what the bounds save.
    refine::RefineOptions exact_options = options;
    exact_options.use_bounds = false;
    Result<refine::RefineInstance> exact = refine::RefineInstance::create(*mesh, exact_options);
    if (!instance || !exact) {
        out["skipped"] = (instance ? exact.status() : instance.status()).message();
        return;
    }

    // The elbow: y in [-0.5, 0.5] (an eighth of the tube) curves by up to a quarter turn
    // toward +x; the rest follows rigidly.
    scenarios::Bend bend;
    bend.begin = -0.5;
    bend.end = 0.5;
    const std::span<const glm::dvec3> rest = lattice->rest_points();
    std::vector<std::vector<glm::vec3>> poses(frames, std::vector<glm::vec3>(rest.size()));
    for (int f = 0; f < frames; ++f) {
        bend.angle = peak_angle * std::sin(3.14159265358979323846 * f / (2.0 * peak_frame));
        scenarios::bend_points(bend, rest, poses[f]);
    }
    const std::vector<glm::dvec3> peak_points(poses[peak_frame].begin(), poses[peak_frame].end());
    const lattice::LatticeDims& dims = lattice->dims();

    // Equal accuracy: the adaptive output's deviation at the most bent frame (after the
    // animation up to it), and the shallowest uniform subdivision that is at least as accurate.
    std::vector<glm::vec3> positions(instance->vertex_capacity());
    std::vector<glm::vec3> normals(instance->vertex_capacity());
    bool ok = true;
    for (int f = 0; f <= peak_frame && ok; ++f)
        ok = instance->update(poses[f]).ok();
    const std::size_t peak_vertices = instance->vertex_count();
    ok = ok && refine::deform_output(*instance, poses[peak_frame],
                                     std::span(positions).first(peak_vertices), {})
                   .ok();
    if (!ok) {
        out["skipped"] = "an update or deformation failed";
        return;
    }
    const std::uint32_t triangles_adaptive = instance->triangle_count();
    const std::uint32_t adaptive_vertices = instance->stats().vertices;
    const Deviation adaptive = deviation(
        *lattice, peak_points,
        [&](std::uint32_t v) -> const refine::RefineVertex& { return instance->vertex(v); },
        positions, instance->indices());
    const double build_start = now_seconds();
    IndexedMesh uniform;
    Deviation uniform_deviation;
    std::uint32_t uniform_level = 0;
    for (;; ++uniform_level) {
        uniform = uniform_subdivision(*mesh, uniform_level);
        std::vector<glm::vec3> deformed(uniform.vertices.size());
        if (!refine::deform_vertices(dims, poses[peak_frame], uniform.vertices, deformed, {})
                 .ok()) {
            out["skipped"] = "the uniform deformation failed";
            return;
        }
        uniform_deviation = deviation(
            *lattice, peak_points,
            [&](std::uint32_t v) -> const refine::RefineVertex& { return uniform.vertices[v]; },
            deformed, uniform.indices);
        if (uniform_deviation.max <= adaptive.max || uniform_level == depth) break;
    }
    const double uniform_build_seconds = now_seconds() - build_start;

    // The animation, timed: adaptive (update and CPU deformation of its output) and the uniform
    // mesh's CPU deformation, frame by frame in turn so both see the same machine state; the
    // first pass warms up.
    std::vector<glm::vec3> uniform_positions(uniform.vertices.size());
    std::vector<glm::vec3> uniform_normals(uniform.vertices.size());
    std::vector<double> adaptive_times, update_times, uniform_times, exact_times;
    std::vector<double> evaluated, exact_evaluated, visited, uploaded_index_fraction;
    for (int pass = 0; pass < 2 && ok; ++pass) {
        for (int f = 0; f < frames && ok; ++f) {
            const double t0 = now_seconds();
            ok = instance->update(poses[f]).ok();
            const double t1 = now_seconds();
            const std::size_t n = instance->vertex_count();
            ok = ok && refine::deform_output(*instance, poses[f], std::span(positions).first(n),
                                             std::span(normals).first(n))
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
        }
    }
    if (!ok) {
        out["skipped"] = "an update or deformation failed";
        return;
    }

    const double diagonal = mesh->diagonal();
    const std::uint32_t triangles_uniform = static_cast<std::uint32_t>(uniform.indices.size() / 3);
    const double adaptive_us = 1e6 * mean(adaptive_times);
    const double uniform_us = 1e6 * mean(uniform_times);
    out["update_us_per_frame"] = adaptive_us;
    out["uniform_us_per_frame"] = uniform_us;
    out["update_time_ratio"] = adaptive_us / uniform_us;
    out["triangles_adaptive"] = triangles_adaptive;
    out["triangles_uniform"] = triangles_uniform;
    out["triangle_ratio"] = double(triangles_adaptive) / triangles_uniform;
    out["uniform_level"] = uniform_level;
    out["deviation_adaptive"] = adaptive.max / diagonal;
    out["deviation_uniform"] = uniform_deviation.max / diagonal;
    out["rms_deviation_adaptive"] = adaptive.rms / diagonal;
    out["rms_deviation_uniform"] = uniform_deviation.rms / diagonal;
    // What the figures above stand on.
    out["input_triangles"] = mesh->triangle_count();
    out["max_depth"] = depth;
    out["threshold"] = threshold;
    // Means: with slabs most updates of this animation look at a slab that did not move, so a
    // median is the cost of doing nothing, not the cost per frame.
    out["refine_only_us_per_frame"] = 1e6 * mean(update_times);
    out["evaluated_nodes_per_frame"] = mean(evaluated);
    out["refine_only_without_bounds_us_per_frame"] = 1e6 * mean(exact_times);
    out["evaluated_nodes_without_bounds_per_frame"] = mean(exact_evaluated);
    out["visited_lists_per_frame"] = mean(visited);
    out["cells"] = lattice->cell_count();
    out["index_upload_fraction_per_frame"] = median(uploaded_index_fraction);
    out["vertices_adaptive"] = adaptive_vertices;
    out["vertices_uniform"] = uniform.vertices.size();
    out["instance_mib"] = double(instance->capacity().bytes) / (1 << 20);
    out["uniform_build_s"] = uniform_build_seconds;
    Json rows = Json::object();
    for (const scenarios::Table1Row& row : *table)
        rows[row.model] = {{"undeformed", row.undeformed},
                           {"deformed", row.deformed},
                           {"added_histogram", row.added_histogram}};
    out["table1"] = rows;

    // Figs. 6-7: the boundary policies, on the tube at its most bent frame and on CesiumMan.
    Json policies;
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        Json p;
        p["tube"] = tube_policy(*mesh, options, policy, poses[0], poses[peak_frame]);
        p["cesium_man"] = cesium_man_policy(policy);
        policies[refine::to_string(policy)] = p;
    }
    out["policies"] = policies;
}

}  // namespace latticeskin::bench
