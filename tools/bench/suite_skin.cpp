// Suite "skin": the skeletal lattice's CPU cost per character per frame against plain CPU
// linear blend skinning of every vertex, measured interleaved in this process, and its
// fidelity on the shared skinned models against the independent reference files.
//
// frame_cpu_us: what the CPU does per frame when the GPU deforms the mesh: sample the clip,
//   joint matrices, skin the control points (control points x K), update the refinement.
//   lbs_cpu_us: the same sampling and joint matrices, then the reference SIMD skinning of every
//   vertex (positions only, the cheapest baseline), what a CPU-skinning runtime does.
//   frame_cpu_without_refinement_us: frame_cpu_us with refinement off, for the split.
//   refinement_per_frame: means of the refinement's RefineStats per frame (cells moved, lists
//   visited, decisions from the bounds, exact evaluations, splits, merges, triangles).
// multi_skin: the walker split into 4 parts on 4 skins over its skeleton (procedural::
//   split_skins): multi_skin_lattices (1: one lattice per skeleton), its frame_cpu_us over the
//   same parts on one skin (multi_skin_frame_ratio), and the frame of the same parts on 4 skins
//   in 4 bind spaces, which keep a lattice each as every skin did before, over it
//   (lattice_per_skin_ratio); the same without refinement (..._without_refinement_...),
//   interleaved in this process.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "bench.h"
#include "latticeskin/character/character.h"
#include "latticeskin/gltf/import.h"
#include "latticeskin/offline/character_builder.h"
#include "latticeskin/procedural/creature.h"
#include "latticeskin/procedural/skins.h"
#include "reference.h"

namespace latticeskin::bench {

namespace {

constexpr float frame_dt = 1.0f / 60.0f;

struct FrameCosts {
    double frame_us = 0.0;
    double lbs_us = 0.0;
};

// Interleaved rounds of `frames` frames each, medians of the per-round means.
FrameCosts measure_frames(const std::shared_ptr<const character::CharacterAsset>& asset, int frames,
                          int rounds) {
    character::CharacterInstance character = make_instance(asset);
    anim::ModelInstance plain(asset->shared_model());
    const bool animated = !asset->model().clips.empty();
    if (animated) {
        (void)character.animation().animator().play(0);
        (void)plain.animator().play(0);
    }
    // Output buffers for every skinned primitive, as a CPU-skinning runtime keeps them.
    struct Target {
        std::uint32_t instance, primitive;
        std::vector<glm::vec3> positions;
    };
    std::vector<Target> targets;
    const anim::Model& model = asset->model();
    for (std::uint32_t i = 0; i < model.mesh_instances.size(); ++i) {
        if (model.mesh_instances[i].skin < 0) continue;
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[i].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            if (!mesh.primitives[p].drawn()) continue;
            targets.push_back({i, p, std::vector<glm::vec3>(mesh.primitives[p].vertex_count())});
        }
    }
    std::vector<double> lattice_rounds, lbs_rounds;
    for (int r = 0; r < rounds; ++r) {
        lattice_rounds.push_back(median_seconds(1, [&] {
            for (int f = 0; f < frames; ++f)
                (void)character.update(frame_dt);
            do_not_optimize(character.control_points(0)[0]);
        }));
        lbs_rounds.push_back(median_seconds(1, [&] {
            for (int f = 0; f < frames; ++f) {
                (void)plain.update(frame_dt);
                for (Target& t : targets)
                    (void)plain.deform(t.instance, t.primitive, t.positions);
            }
            do_not_optimize(targets.front().positions[0]);
        }));
    }
    return {median(lattice_rounds) / frames * 1e6, median(lbs_rounds) / frames * 1e6};
}

// What the refinement does per frame (means over `frames` frames of every lattice primitive's
// RefineStats), to tell where frame_cpu_us goes.
Json refinement_per_frame(const std::shared_ptr<const character::CharacterAsset>& asset,
                          int frames) {
    character::CharacterInstance character = make_instance(asset);
    if (!asset->model().clips.empty()) (void)character.animation().animator().play(0);
    refine::RefineStats sum;
    for (int f = 0; f < frames; ++f) {
        (void)character.update(frame_dt);
        for (std::uint32_t p = 0; p < asset->primitives().size(); ++p) {
            const refine::RefineInstance* refinement = character.refinement(p);
            if (refinement == nullptr) continue;
            const refine::RefineStats& s = refinement->stats();
            sum.moved_cells += s.moved_cells;
            sum.visited_lists += s.visited_lists;
            sum.bounded_nodes += s.bounded_nodes;
            sum.evaluated_nodes += s.evaluated_nodes;
            sum.splits += s.splits;
            sum.merges += s.merges;
            sum.triangles += s.triangles;
        }
    }
    const auto mean = [&](std::uint32_t total) { return double(total) / frames; };
    return Json{{"moved_cells", mean(sum.moved_cells)},
                {"visited_lists", mean(sum.visited_lists)},
                {"bounded_nodes", mean(sum.bounded_nodes)},
                {"evaluated_nodes", mean(sum.evaluated_nodes)},
                {"splits", mean(sum.splits)},
                {"merges", mean(sum.merges)},
                {"triangles", mean(sum.triangles)}};
}

// frame_cpu_us, lbs_cpu_us and their ratio, the frame without refinement and what the
// refinement did per frame.
void measure_frame_costs(const std::shared_ptr<const anim::Model>& model,
                         const std::shared_ptr<const character::CharacterAsset>& asset, int frames,
                         int rounds, Json& out) {
    const FrameCosts costs = measure_frames(asset, frames, rounds);
    out["frame_cpu_us"] = costs.frame_us;
    out["lbs_cpu_us"] = costs.lbs_us;
    out["frame_cpu_ratio"] = costs.frame_us / costs.lbs_us;
    out["refinement_per_frame"] = refinement_per_frame(asset, frames);
    character::CharacterOptions options = asset->options();
    options.refinement = false;
    Result<character::CharacterAsset> plain = offline::build_character(model, options);
    if (!plain) return;
    const FrameCosts without =
        measure_frames(std::make_shared<const character::CharacterAsset>(std::move(plain).value()),
                       frames, rounds);
    out["frame_cpu_without_refinement_us"] = without.frame_us;
    out["lbs_cpu_us_same_run"] = without.lbs_us;
}

// The largest, over 24 frames of every clip, of bounds()'s volume over the volume of the box of
// every vertex drawn that frame (refinement's output included), each extent taken as at least
// 1% of that box's diagonal (so that flat models compare by area).
double bounds_volume_ratio(const std::shared_ptr<const character::CharacterAsset>& asset) {
    character::CharacterInstance instance = make_instance(asset);
    const anim::Model& model = asset->model();
    std::vector<glm::vec3> positions;
    double worst = 0.0;
    const auto frame = [&] {
        lattice::AabbF box;
        for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
            const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
            for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
                if (!mesh.primitives[p].drawn()) continue;
                const std::int32_t lp = asset->lattice_primitive(mi, p);
                const refine::RefineInstance* refinement =
                    lp >= 0 ? instance.refinement(static_cast<std::uint32_t>(lp)) : nullptr;
                if (refinement != nullptr) {
                    positions.resize(refinement->vertex_count());
                    if (!instance.deform_refined(mi, static_cast<std::uint32_t>(lp), positions)
                             .ok())
                        return;
                    for (const std::uint32_t v : refinement->indices())
                        box.extend(positions[v]);
                } else {
                    positions.resize(mesh.primitives[p].vertex_count());
                    if (!instance.deform(mi, p, positions).ok()) return;
                    for (const glm::vec3& v : positions)
                        box.extend(v);
                }
            }
        }
        if (box.empty()) return;
        const glm::dvec3 bounds(instance.bounds().extent()), vertices(box.extent());
        const double floor = 0.01 * glm::length(vertices);
        const auto volume = [&](const glm::dvec3& e) {
            return std::max(e.x, floor) * std::max(e.y, floor) * std::max(e.z, floor);
        };
        worst = std::max(worst, volume(bounds) / volume(vertices));
    };
    for (std::uint32_t clip = 0; clip < model.clips.size(); ++clip) {
        (void)instance.animation().animator().play(clip);
        for (int s = 0; s < 24; ++s) {
            instance.animation().animator().set_time(model.clips[clip].duration * float(s) / 24.0f);
            if (instance.evaluate().ok()) frame();
        }
    }
    return worst;
}

std::size_t control_point_count(const character::CharacterAsset& asset) {
    std::size_t points = 0;
    for (const character::SkeletonLattice& sl : asset.skeleton_lattices())
        points += sl.lattice.dims().point_count();
    return points;
}

// Instance updates per second that `threads` threads sustain, each with its own instance of one
// shared asset. Thread start, instance construction and a first update (which sizes the
// instance's buffers) happen before every thread has reported ready; only the updates between
// the start signal and the stop signal are timed.
double instances_per_second(const std::shared_ptr<const character::CharacterAsset>& asset,
                            int threads, double seconds) {
    std::atomic<int> ready{0};
    std::atomic<bool> go{false}, stop{false};
    std::atomic<long> updates{0};
    const auto work = [&] {
        character::CharacterInstance character = make_instance(asset);
        (void)character.animation().animator().play(0);
        (void)character.update(frame_dt);
        ++ready;
        while (!go.load(std::memory_order_acquire))
            std::this_thread::yield();
        long count = 0;
        while (!stop.load(std::memory_order_relaxed)) {
            (void)character.update(frame_dt);
            ++count;
        }
        do_not_optimize(character.control_points(0)[0]);
        updates += count;
    };
    std::vector<std::thread> workers;
    for (int i = 0; i < threads; ++i)
        workers.emplace_back(work);
    while (ready.load() < threads)
        std::this_thread::yield();
    const double start = now_seconds();
    go.store(true, std::memory_order_release);
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    stop = true;
    const double elapsed = now_seconds() - start;
    for (std::thread& worker : workers)
        worker.join();
    return double(updates.load()) / elapsed;
}

void measure_shared_model(const std::filesystem::path& shared, const std::string& name, Json& out) {
    const std::filesystem::path folder = shared / "assets/reference" / name;
    const latticeskin::Vector<std::filesystem::path> files = reference::files_in(folder);
    Result<reference::File> first = reference::load(files.front());
    if (!first) {
        out["skipped"] = first.status().message();
        return;
    }
    Result<anim::Model> imported = gltf::import_file(shared / "assets/gltf" / first->model);
    if (!imported) {
        out["skipped"] = imported.status().message();
        return;
    }
    const auto model = std::make_shared<const anim::Model>(std::move(imported).value());
    Result<character::CharacterAsset> built = offline::build_character(model);
    if (!built) {
        out["skipped"] = built.status().message();
        return;
    }
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    character::CharacterInstance instance = make_instance(asset);
    Result<reference::Deviation> fidelity = reference::lattice_fidelity(instance, folder);
    if (!fidelity) {
        out["skipped"] = fidelity.status().message();
        return;
    }
    out["control_points"] = control_point_count(*asset);
    out["fidelity_rms"] = fidelity->rms();
    out["fidelity_max"] = fidelity->max;
    out["lattice_vertex_fraction"] = asset->lattice_vertex_fraction();
    out["bounds_volume_ratio"] = bounds_volume_ratio(asset);
    measure_frame_costs(model, asset, 200, 7, out);

    // Fidelity from coarse to fine lattices (the finest capped at 4096 control points): with
    // the default per-vertex choice, and with every vertex forced onto the lattice (what the
    // lattice alone reproduces).
    Json resolutions = Json::array();
    std::size_t previous = 0;
    for (const double cell_size : {0.16, 0.11, 0.08, 0.06, 0.045, 0.035}) {
        Json step = Json::object();
        for (const bool lattice_only : {false, true}) {
            character::CharacterOptions options;
            options.lattice.cell_size = cell_size;
            if (lattice_only) options.direct_threshold = 1e30;
            Result<character::CharacterAsset> built_step = offline::build_character(model, options);
            if (!built_step) break;
            const std::size_t points = control_point_count(*built_step);
            character::CharacterInstance step_instance = make_instance(
                std::make_shared<const character::CharacterAsset>(std::move(built_step).value()));
            Result<reference::Deviation> d = reference::lattice_fidelity(step_instance, folder);
            if (!d) break;
            if (lattice_only) {
                step["lattice_only_rms"] = d->rms();
                step["lattice_only_max"] = d->max;
            } else {
                step["cell_size"] = cell_size;
                step["control_points"] = points;
                step["fidelity_rms"] = d->rms();
                step["fidelity_max"] = d->max;
                step["lattice_vertex_fraction"] = step_instance.asset().lattice_vertex_fraction();
            }
        }
        if (step.contains("lattice_only_max") &&
            step["control_points"].get<std::size_t>() != previous) {
            previous = step["control_points"].get<std::size_t>();
            resolutions.push_back(std::move(step));
        }
    }
    out["resolutions"] = std::move(resolutions);
}

// Median per-frame update cost (us) of each asset, in interleaved rounds of `frames` frames.
std::vector<double> interleaved_frame_us(
    const std::vector<std::shared_ptr<const character::CharacterAsset>>& assets, int frames,
    int rounds) {
    std::vector<character::CharacterInstance> instances;
    for (const auto& asset : assets) {
        instances.push_back(make_instance(asset));
        (void)instances.back().animation().animator().play(0);
    }
    std::vector<std::vector<double>> seconds(assets.size());
    for (int r = 0; r < rounds; ++r) {
        for (std::size_t a = 0; a < instances.size(); ++a) {
            seconds[a].push_back(median_seconds(1, [&] {
                for (int f = 0; f < frames; ++f)
                    (void)instances[a].update(frame_dt);
                do_not_optimize(instances[a].control_points(0)[0]);
            }));
        }
    }
    std::vector<double> us;
    for (std::vector<double>& s : seconds)
        us.push_back(median(s) / frames * 1e6);
    return us;
}

// The multi_skin figures (see the top of this file), with refinement and without (what the
// lattices' control points cost, without what refining differently shaped lattices costs).
void measure_multi_skin(Json& out) {
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    if (!walker) {
        out["skipped"] = walker.status().message();
        return;
    }
    out["character"] = "walker in 4 parts on 4 skins";
    out["vertices"] = walker->meshes[0].primitives[0].vertex_count();
    out["joints"] = walker->skins[0].joint_count();
    for (const bool refinement : {true, false}) {
        character::CharacterOptions options;
        options.refinement = refinement;
        // The parts on 4 skins over one skeleton, on one skin, and on 4 skins in 4 bind spaces.
        std::vector<std::shared_ptr<const character::CharacterAsset>> assets;
        for (const procedural::PartSkins skins :
             {procedural::PartSkins::permuted, procedural::PartSkins::shared,
              procedural::PartSkins::rebound}) {
            Result<anim::Model> split = procedural::split_skins(*walker, 4, skins);
            if (!split) {
                out["skipped"] = split.status().message();
                return;
            }
            Result<character::CharacterAsset> built = offline::build_character(
                std::make_shared<const anim::Model>(std::move(split).value()), options);
            if (!built) {
                out["skipped"] = built.status().message();
                return;
            }
            assets.push_back(
                std::make_shared<const character::CharacterAsset>(std::move(built).value()));
        }
        const std::vector<double> us = interleaved_frame_us(assets, 200, 9);
        // The figures' names in full, so that they can be found as written.
        struct Names {
            const char *frame, *one_skin_frame, *per_skin_frame, *multi_skin_ratio, *per_skin_ratio;
        };
        const Names names = refinement ? Names{"frame_cpu_us", "one_skin_frame_cpu_us",
                                               "lattice_per_skin_frame_cpu_us",
                                               "multi_skin_frame_ratio", "lattice_per_skin_ratio"}
                                       : Names{"frame_cpu_without_refinement_us",
                                               "one_skin_frame_cpu_without_refinement_us",
                                               "lattice_per_skin_frame_cpu_without_refinement_us",
                                               "multi_skin_frame_without_refinement_ratio",
                                               "lattice_per_skin_without_refinement_ratio"};
        if (refinement) {
            out["multi_skin_lattices"] = assets[0]->skeleton_lattices().size();
            out["control_points"] = control_point_count(*assets[0]);
            out["one_skin_control_points"] = control_point_count(*assets[1]);
            out["lattice_per_skin_lattices"] = assets[2]->skeleton_lattices().size();
            out["lattice_per_skin_control_points"] = control_point_count(*assets[2]);
        }
        out[names.frame] = us[0];
        out[names.one_skin_frame] = us[1];
        out[names.per_skin_frame] = us[2];
        out[names.multi_skin_ratio] = us[0] / us[1];
        out[names.per_skin_ratio] = us[2] / us[0];
    }
}

}  // namespace

void run_skin_suite(Json& out) {
    // The generated character: about 50,000 vertices, 60 joints.
    Result<anim::Model> generated = procedural::build_creature(procedural::centipede(50000, 60));
    if (!generated) {
        out["skipped"] = generated.status().message();
        return;
    }
    const auto model = std::make_shared<const anim::Model>(std::move(generated).value());
    Result<character::CharacterAsset> built = offline::build_character(model);
    if (!built) {
        out["skipped"] = built.status().message();
        return;
    }
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    out["kernels"] = kernels();
    out["character"] = "generated centipede";
    out["vertices"] = model->meshes[0].primitives[0].vertex_count();
    out["joints"] = model->skins[0].joint_count();
    out["control_points"] = control_point_count(*asset);
    out["bones_per_point"] = asset->skeleton_lattices()[0].weights.bones_per_point;
    out["lattice_vertex_fraction"] = asset->lattice_vertex_fraction();
    measure_frame_costs(model, asset, 100, 9, out);
    // The same work on one thread and on two: the speedup is 2 only on two idle cores.
    const double one_thread = instances_per_second(asset, 1, 1.0);
    const double two_threads = instances_per_second(asset, 2, 1.0);
    out["instances_per_s_1thread"] = one_thread;
    out["instances_per_s_2threads"] = two_threads;
    out["instances_2threads_speedup"] = two_threads / one_thread;
    Json multi_skin = Json::object();
    measure_multi_skin(multi_skin);
    out["multi_skin"] = std::move(multi_skin);

    const std::optional<std::filesystem::path> shared = shared_dir();
    if (!shared) {
        out["shared_models"] = Json{{"skipped", "../shared not found"}};
        return;
    }
    for (const char* name : {"SimpleSkin", "RiggedSimple", "RiggedFigure", "CesiumMan", "Fox"}) {
        Json model_out = Json::object();
        measure_shared_model(*shared, name, model_out);
        out[name] = std::move(model_out);
    }
}

}  // namespace latticeskin::bench
