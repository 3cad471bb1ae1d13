// Suite "crowd": what refinement costs a game. Per model (CesiumMan, Fox, the generated 50k
// character), 100 instances on a 10 x 10 grid, each on its own clip and phase, seen by a camera
// that flies through the grid (1280x720, 60 degrees vertically) in 240 frames on one thread,
// refining in the screen-space mode at 1 pixel with an evaluation budget once their rest
// diagonal covers 250 pixels, their refinement memory leased from one pool of 8 slots. Every figure
// is measured against a baseline in the same process, frame by frame in turn:
//   crowd_frame_us                      median over frames of all instances' update (the pose,
//                                       the control points, the refinement)
//   crowd_frame_without_refinement_us   the same crowd with refinement off
//   crowd_lbs_cpu_us                    sampling, joint matrices and CPU LBS of every vertex
//   crowd_gpu_skinning_cpu_us           sampling and joint matrices only (a GPU-skinning runtime)
//   crowd_worst_over_median             the slowest frame over the median
//   crowd_heap_mib (_without_refinement) the heap the crowd holds (instances and pool)
//   instance_heap_kib (_without_refinement) one instance with its own refinement at the finest
//                                       level of detail (without: a pooled one, not refining)
//   instance_construct_us               one pooled instance made (median)
//   refine_lag_frames                   the most frames a triangle stayed unsplit while its exact
//                                       criterion was above twice the threshold (measured by
//                                       evaluating every leaf outside the timed loop)
//   nearest_refinement_us / nearest_control_point_skinning_us   the instance nearest the
//                                       camera: its refinement's cost per frame, and its
//                                       control-point skinning's
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/offline/character_builder.h>
#include "bench.h"
#include "latticeskin/character/character.h"
#include "latticeskin/gltf/import.h"
#include "latticeskin/procedural/creature.h"

namespace latticeskin::bench {

namespace {

constexpr int grid = 10;
constexpr int frames = 240;
constexpr float frame_dt = 1.0f / 60.0f;
constexpr std::uint32_t pool_slots = 8;
constexpr std::uint32_t evaluation_budget = 256;
// Characters whose rest diagonal covers fewer pixels do not refine: about the nearest eight.
constexpr double min_screen_diagonal = 250.0;
const glm::vec2 viewport(1280.0f, 720.0f);

std::size_t heap_bytes() {
    return mallinfo2().uordblks;
}

struct Placement {
    glm::mat4 model;   // world from model
    glm::vec3 centre;  // model space: the rest bounds' centre
};

// The camera at frame f: it enters the grid at one corner's side and leaves at the opposite
// one, at the characters' mid height, looking ahead and slightly down.
glm::mat4 camera(int f, float spacing, float height) {
    const float t = float(f) / float(frames - 1);
    const float span = spacing * float(grid);
    const glm::vec3 eye(-0.6f * span + 1.7f * span * t, height * 1.2f,
                        -0.3f * span + 0.9f * span * t);
    const glm::vec3 ahead = eye + glm::vec3(1.7f, -0.15f, 0.9f);
    const glm::mat4 projection = glm::perspective(glm::radians(60.0f), viewport.x / viewport.y,
                                                  0.05f * spacing, 50.0f * span);
    return projection * glm::lookAt(eye, ahead, glm::vec3(0, 1, 0));
}

struct Crowd {
    UniquePtr<character::RefinementPool> pool;
    std::vector<character::CharacterInstance> instances;
};

Result<Crowd> make_crowd(const std::shared_ptr<const character::CharacterAsset>& asset,
                         bool refine) {
    Crowd crowd;
    if (refine) {
        Result<UniquePtr<character::RefinementPool>> pool =
            character::RefinementPool::create(asset, pool_slots);
        if (!pool) return pool.status();
        crowd.pool = std::move(pool).value();
    }
    character::InstanceOptions options;
    options.refinement = refine;
    options.refinement_pool = crowd.pool.get();
    crowd.instances.reserve(grid * grid);
    const std::size_t clips = asset->model().clips.size();
    for (int i = 0; i < grid * grid; ++i) {
        character::CharacterInstance& c =
            crowd.instances.emplace_back(make_instance(asset, options));
        character::RefinementLod lod;
        if (refine) {
            lod.mode = character::RefinementLod::Mode::pixels;
            lod.threshold = 1.0;
            lod.min_screen_diagonal = min_screen_diagonal;
            lod.evaluation_budget = evaluation_budget;
        } else {
            lod.mode = character::RefinementLod::Mode::off;
        }
        LATTICESKIN_RETURN_IF_ERROR(c.set_refinement_lod(lod));
        if (clips > 0) {
            const std::uint32_t clip = static_cast<std::uint32_t>(i % clips);
            LATTICESKIN_RETURN_IF_ERROR(c.animation().animator().play(clip));
            LATTICESKIN_RETURN_IF_ERROR(c.animation().animator().advance(
                asset->model().clips[clip].duration * float(i) / float(grid * grid)));
        }
    }
    return crowd;
}

// Frames a leaf stayed unsplit with its criterion above twice the threshold, per leaf episode.
struct LagTracker {
    std::map<std::pair<std::size_t, std::uint64_t>, int> running;
    int longest = 0;
    double sum = 0.0;
    int episodes = 0;

    void frame(const std::vector<character::CharacterInstance>& instances) {
        std::map<std::pair<std::size_t, std::uint64_t>, int> next;
        Vector<refine::LeafReport> leaves;
        for (std::size_t i = 0; i < instances.size(); ++i) {
            const character::CharacterInstance& c = instances[i];
            for (std::uint32_t p = 0; p < c.asset().primitives().size(); ++p) {
                const refine::RefineInstance* r = c.refinement(p);
                if (r == nullptr) continue;
                if (!r->leaf_report(c.control_points(c.asset().primitives()[p].skeleton_lattice),
                                    leaves)
                         .ok())
                    continue;
                const double twice = 2.0 * r->settings().threshold * r->mesh().diagonal();
                for (const refine::LeafReport& leaf : leaves) {
                    if (leaf.error <= twice || leaf.state != refine::LeafState::pending) continue;
                    const auto key =
                        std::make_pair(i, (std::uint64_t(p) << 40) ^
                                              (std::uint64_t(leaf.level) << 32) ^ leaf.node);
                    const auto found = running.find(key);
                    next[key] = found == running.end() ? 1 : found->second + 1;
                }
            }
        }
        for (const auto& [key, count] : running) {
            if (next.count(key)) continue;
            longest = std::max(longest, count);
            sum += count;
            ++episodes;
        }
        running = std::move(next);
    }
    void finish() {
        for (const auto& [key, count] : running) {
            longest = std::max(longest, count);
            sum += count;
            ++episodes;
        }
        running.clear();
    }
};

void measure_model(const std::shared_ptr<const anim::Model>& model, Json& out) {
    character::CharacterOptions options;
    Result<character::CharacterAsset> built = offline::build_character(model, options);
    if (!built) {
        out["skipped"] = built.status().message();
        return;
    }
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    std::uint64_t vertices = 0;
    for (const anim::MeshInstance& mi : model->mesh_instances) {
        for (const anim::Primitive& p : model->meshes[mi.mesh].primitives)
            vertices += p.drawn() ? p.vertex_count() : 0;
    }
    out["vertices"] = vertices;
    out["instances"] = grid * grid;
    out["pool_slots"] = pool_slots;
    out["evaluation_budget"] = evaluation_budget;
    out["min_screen_diagonal"] = min_screen_diagonal;

    // One instance: heap and construction.
    {
        const std::size_t before = heap_bytes();
        character::CharacterInstance own = make_instance(asset);
        out["instance_heap_kib"] = double(heap_bytes() - before) / 1024.0;
    }
    Result<UniquePtr<character::RefinementPool>> lone_pool =
        character::RefinementPool::create(asset, 1);
    if (!lone_pool) {
        out["skipped"] = lone_pool.status().message();
        return;
    }
    character::InstanceOptions pooled, plain_options;
    pooled.refinement_pool = lone_pool->get();
    plain_options.refinement = false;
    {
        const std::size_t before = heap_bytes();
        character::CharacterInstance plain = make_instance(asset, plain_options);
        out["instance_heap_without_refinement_kib"] = double(heap_bytes() - before) / 1024.0;
    }
    out["instance_construct_us"] = median_seconds(21,
                                                  [&] {
                                                      character::CharacterInstance c =
                                                          make_instance(asset, pooled);
                                                      do_not_optimize(c);
                                                  }) *
                                   1e6;

    // The crowds, and the skinning baselines.
    const std::size_t heap0 = heap_bytes();
    Result<Crowd> refined = make_crowd(asset, true);
    const std::size_t heap1 = heap_bytes();
    Result<Crowd> plain = make_crowd(asset, false);
    const std::size_t heap2 = heap_bytes();
    if (!refined || !plain) {
        out["skipped"] = (!refined ? refined.status() : plain.status()).message();
        return;
    }
    out["crowd_heap_mib"] = double(heap1 - heap0) / double(1 << 20);
    out["crowd_heap_without_refinement_mib"] = double(heap2 - heap1) / double(1 << 20);
    std::vector<anim::ModelInstance> skinned, matrices_only;
    for (int i = 0; i < grid * grid; ++i) {
        for (std::vector<anim::ModelInstance>* v : {&skinned, &matrices_only}) {
            anim::ModelInstance& m = v->emplace_back(model);
            if (!model->clips.empty()) {
                const std::uint32_t clip = static_cast<std::uint32_t>(i % model->clips.size());
                (void)m.animator().play(clip);
                (void)m.animator().advance(model->clips[clip].duration * float(i) /
                                           float(grid * grid));
            }
        }
    }
    struct Target {
        std::uint32_t instance, primitive;
        std::vector<glm::vec3> positions;
    };
    std::vector<Target> targets;
    for (std::uint32_t i = 0; i < model->mesh_instances.size(); ++i) {
        const anim::Mesh& mesh = model->meshes[model->mesh_instances[i].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            if (mesh.primitives[p].drawn())
                targets.push_back(
                    {i, p, std::vector<glm::vec3>(mesh.primitives[p].vertex_count())});
        }
    }

    // The grid: spaced by the character's size, the characters upright.
    lattice::Aabb rest;
    for (const character::SkeletonLattice& sl : asset->skeleton_lattices()) {
        rest.extend(sl.lattice.region_bounds().min);
        rest.extend(sl.lattice.region_bounds().max);
    }
    const float size = float(asset->diagonal());
    const float spacing = 1.2f * size;
    std::vector<Placement> placements;
    for (int i = 0; i < grid * grid; ++i) {
        const glm::vec3 at(spacing * float(i % grid), 0.0f, spacing * float(i / grid));
        placements.push_back(
            {glm::translate(glm::mat4(1.0f), at), glm::vec3(0.5 * (rest.min + rest.max))});
    }

    // The twin of the nearest instance without refinement, for the nearest figures.
    std::vector<double> crowd_times, plain_times, lbs_times, matrices_times, nearest_refine,
        nearest_skinning, refining_counts;
    LagTracker lag;
    for (int f = 0; f < frames; ++f) {
        const glm::mat4 clip_from_world = camera(f, spacing, float(rest.extent().y));
        double refining = 0.0;
        std::size_t nearest = 0;
        std::vector<float> pixels(grid * grid);
        for (std::size_t i = 0; i < pixels.size(); ++i) {
            pixels[i] = character::pixels_per_unit(clip_from_world * placements[i].model, viewport,
                                                   placements[i].centre);
            if (pixels[i] > pixels[nearest]) nearest = i;
        }
        // Each loop times its nearest instance on its own too.
        double near_refined = 0.0, near_plain = 0.0, near_bare = 0.0;
        const double t0 = now_seconds();
        for (std::size_t i = 0; i < pixels.size(); ++i) {
            character::CharacterInstance& c = refined->instances[i];
            const double start = i == nearest ? now_seconds() : 0.0;
            (void)c.set_pixels_per_unit(pixels[i]);
            (void)c.update(frame_dt);
            if (i == nearest) near_refined = now_seconds() - start;
        }
        const double t1 = now_seconds();
        for (std::size_t i = 0; i < pixels.size(); ++i) {
            const double start = i == nearest ? now_seconds() : 0.0;
            (void)plain->instances[i].update(frame_dt);
            if (i == nearest) near_plain = now_seconds() - start;
        }
        const double t2 = now_seconds();
        for (anim::ModelInstance& m : skinned) {
            (void)m.update(frame_dt);
            for (Target& t : targets)
                (void)m.deform(t.instance, t.primitive, t.positions);
        }
        const double t3 = now_seconds();
        for (std::size_t i = 0; i < pixels.size(); ++i) {
            const double start = i == nearest ? now_seconds() : 0.0;
            (void)matrices_only[i].update(frame_dt);
            if (i == nearest) near_bare = now_seconds() - start;
        }
        const double t4 = now_seconds();
        do_not_optimize(targets.front().positions[0]);
        crowd_times.push_back(t1 - t0);
        plain_times.push_back(t2 - t1);
        lbs_times.push_back(t3 - t2);
        matrices_times.push_back(t4 - t3);
        for (const character::CharacterInstance& c : refined->instances)
            refining += c.refining() ? 1.0 : 0.0;
        refining_counts.push_back(refining);
        // The nearest instance's refinement: its update minus its plain twin's (same clip and
        // phase); its control-point skinning: the twin's update minus sampling and matrices.
        if (refined->instances[nearest].refining()) {
            nearest_refine.push_back(near_refined - near_plain);
            nearest_skinning.push_back(near_plain - near_bare);
        }
        lag.frame(refined->instances);
    }
    lag.finish();
    const double crowd = median(crowd_times);
    out["crowd_frame_us"] = crowd * 1e6;
    out["crowd_frame_without_refinement_us"] = median(plain_times) * 1e6;
    out["crowd_frame_ratio"] = crowd / median(plain_times);
    out["crowd_lbs_cpu_us"] = median(lbs_times) * 1e6;
    out["crowd_gpu_skinning_cpu_us"] = median(matrices_times) * 1e6;
    out["crowd_worst_over_median"] =
        *std::max_element(crowd_times.begin(), crowd_times.end()) / crowd;
    out["refining_instances_mean"] = [&] {
        double sum = 0.0;
        for (const double r : refining_counts)
            sum += r;
        return sum / double(refining_counts.size());
    }();
    std::uint64_t starved = 0;
    for (const character::CharacterInstance& c : refined->instances)
        starved += c.refinement_starved();
    out["starved_updates"] = starved;
    out["refine_lag_frames"] = lag.longest;
    out["refine_lag_frames_mean"] = lag.episodes == 0 ? 0.0 : lag.sum / lag.episodes;
    if (!nearest_refine.empty()) {
        out["nearest_refinement_us"] = median(nearest_refine) * 1e6;
        out["nearest_control_point_skinning_us"] = median(nearest_skinning) * 1e6;
        out["nearest_refinement_over_skinning"] = median(nearest_refine) / median(nearest_skinning);
    }
}

}  // namespace

void run_crowd_suite(Json& out) {
    Result<anim::Model> generated = procedural::build_creature(procedural::centipede(50000, 60));
    if (generated) {
        Json model = Json::object();
        measure_model(std::make_shared<const anim::Model>(std::move(generated).value()), model);
        out["generated"] = std::move(model);
    }
    const std::optional<std::filesystem::path> shared = shared_dir();
    if (!shared) {
        out["shared_models"] = Json{{"skipped", "../shared not found"}};
        return;
    }
    for (const char* name : {"CesiumMan", "Fox"}) {
        Result<anim::Model> model = gltf::import_file(*shared / "assets/gltf" / name /
                                                      "glTF-Binary" / (std::string(name) + ".glb"));
        Json model_out = Json::object();
        if (!model) {
            model_out["skipped"] = model.status().message();
        } else {
            measure_model(std::make_shared<const anim::Model>(std::move(model).value()), model_out);
        }
        out[name] = std::move(model_out);
    }
}

}  // namespace latticeskin::bench
