// Suite "gpu": the GPU deformation's vertex stage against plain linear blend skinning on the
// same 100,000-vertex mesh, in one process (issue: GPU deformation).
//
// The demo scene's cylinder (400 rings x 250 segments) is embedded in an 8x12x8 lattice that
// bends, and skinned to 60 joints with 4 influences per vertex. Each program runs as a
// transform feedback pass over every vertex with the rasterizer discarded (so rasterisation
// does not hide the vertex stage), waited for with glFinish; all programs take turns within
// each round, and each figure is the median over the rounds (the FFD/LBS ratios: the median of
// the rounds' ratios). The control points are already
// on the GPU in every path's storage, so the passes time evaluation only. frame_ms is a whole
// 512x512 frame (control point upload, clear, lit draw with the default path, glFinish).
// walker_frame_ms is a whole 512x512 frame of the default asset as the turntable renders it
// (demo::Scene and Stage): walker_update_ms on the CPU (animation, skeleton controller,
// refinement, dirty-range uploads) plus walker_draw_ms (clear, floor, the FFD/blend/LBS draws,
// glFinish), medians over one loop of its walk. The keys keep the name of the walker, the
// default asset when they were introduced; the default asset is now the implicit body
// (procedural/body.h, 882 vertices against the walker's 1,400), which default_asset names.
// variant_paths: the storage each variant's pass actually read (a lattice a path cannot hold
// would be drawn by another). deform_once_ms: the same mesh deformed once into a vertex buffer
// (deform_once_method), against the vertex-stage FFD per pass; break_even_passes: the passes
// from which deforming once costs less. Instancing, draw calls and MSAA: see below. On this
// machine (Mesa llvmpipe) every figure is llvmpipe's: the vertex stage runs on the CPU, one
// thread. The suite's context is single-sampled, so these figures measure what they measured
// before the turntable's default became 4x MSAA; the MSAA figures (below) compare both.
// turntable_frame_ms_cesiumman_512 and turntable_anim_all_ms: latticeskin-turntable's work on
// the shared models (see measure_turntable).
#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <latticeskin/character/character.h>
#include <latticeskin/demo/bending_cylinder.h>
#include <latticeskin/demo/image.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/character_buffers.h>
#include <latticeskin/gl/functions.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offscreen/context.h>
#include <latticeskin/procedural/creature.h>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "bench.h"

namespace latticeskin::bench {

namespace {

constexpr int kRings = 400;
constexpr int kSegments = 250;
constexpr gl::LatticeShape kLattice{8, 12, 8};
constexpr std::uint32_t kJoints = 60;
constexpr int kRounds = 15;
constexpr int kFrameSize = 512;
constexpr std::uint32_t kInstances = 100;

// 100 instances of the walker without refinement (a far level of detail) on a grid, each at its
// own phase of the walk: one instanced call per program against one draw per instance and
// program, each with its own upload (the batch's quantised points and 3x4 joints, the deformer's
// float points and 4x4 joints) and glFinish, medians over the rounds.
void measure_instancing(gl::Renderer& renderer, Json& out) {
    Result<anim::Model> model = procedural::build_creature(procedural::walker());
    character::CharacterOptions options;
    options.refinement = false;
    Result<character::CharacterAsset> built =
        model ? offline::build_character(
                    std::make_shared<const anim::Model>(std::move(model).value()), options)
              : Result<character::CharacterAsset>(model.status());
    if (!built) {
        out["instancing_skipped"] = built.status().message();
        return;
    }
    character::CharacterInstance instance =
        make_instance(std::make_shared<const character::CharacterAsset>(std::move(built).value()));
    (void)instance.animation().animator().play(0);
    Result<gl::CharacterBuffers> buffers = gl::CharacterBuffers::create(renderer, instance);
    if (!buffers) {
        out["instancing_skipped"] = buffers.status().message();
        return;
    }
    const gl::CharacterPrimitive& primitive = buffers->primitives()[0];
    gl::DeformerBuffers& deformer = buffers->deformer(0);
    const auto joints =
        static_cast<std::uint32_t>(instance.asset().skeleton_lattices()[0].joints.size());
    Result<gl::InstanceBatch> batch = renderer.create_batch(deformer.lattice(), joints, kInstances);
    if (!batch) {
        out["instancing_skipped"] = batch.status().message();
        return;
    }
    const lattice::AabbF rest = instance.bounds();
    const float spacing = 1.2f * std::max(rest.extent().x, rest.extent().z);
    std::vector<std::vector<glm::vec3>> points(kInstances);
    std::vector<std::vector<glm::mat4>> matrices(kInstances);
    const float duration = instance.asset().model().clips[0].duration;
    for (std::uint32_t k = 0; k < kInstances; ++k) {
        instance.animation().animator().set_time(duration * float(k) / float(kInstances));
        (void)instance.evaluate();
        const glm::vec3 offset(spacing * float(k % 10), 0.0f, spacing * float(k / 10));
        for (const glm::vec3& p : instance.control_points(0))
            points[k].push_back(p + offset);
        for (glm::mat4 m : instance.skinning_matrices(0)) {
            m[3] += glm::vec4(offset, 0.0f);
            matrices[k].push_back(m);
        }
    }
    const glm::vec3 center =
        0.5f * (rest.min + rest.max) + glm::vec3(4.5f * spacing, 0, 4.5f * spacing);
    gl::Camera camera;
    camera.view =
        glm::lookAt(center + glm::vec3(0.0f, 9.0f, 12.0f) * spacing, center, glm::vec3(0, 1, 0));
    camera.projection = glm::perspective(0.8f, 1.0f, 0.5f * spacing, 60.0f * spacing);
    std::vector<double> instanced, separate;
    double largest_bound = 0.0;
    for (int round = -1; round < kRounds; ++round) {
        double start = now_seconds();
        Status status;
        for (std::uint32_t k = 0; k < kInstances && status; ++k) {
            status = deformer.set_control_points(points[k]);
            if (status) status = deformer.set_skinning_matrices(matrices[k]);
            if (status) status = renderer.draw(*primitive.mesh, &deformer, camera);
        }
        renderer.gl().Finish();
        if (round >= 0) separate.push_back((now_seconds() - start) * 1e3);
        start = now_seconds();
        for (std::uint32_t k = 0; k < kInstances && status; ++k)
            status = batch->set_instance(k, points[k], matrices[k]);
        if (status) status = batch->set_count(kInstances);
        if (status) status = renderer.draw_instances(*primitive.mesh, *batch, camera);
        renderer.gl().Finish();
        if (round >= 0) instanced.push_back((now_seconds() - start) * 1e3);
        if (!status) {
            out["instancing_skipped"] = status.message();
            return;
        }
    }
    for (std::uint32_t k = 0; k < kInstances; ++k)
        largest_bound = std::max(largest_bound, double(glm::length(batch->error_bound(k))));
    std::uint32_t calls = 0;
    for (int k = 0; k < gl::kDeformationCount; ++k)
        calls += static_cast<std::uint32_t>(
            primitive.mesh->draw_ranges(static_cast<gl::Deformation>(k)).size());
    out["instances"] = kInstances;
    out["instanced_asset"] = "walker without refinement";
    out["instanced_draw_ms"] = median(instanced);
    out["separate_draws_ms"] = median(separate);
    out["instanced_speedup"] = median(separate) / median(instanced);
    out["instanced_draw_calls"] = calls;
    out["separate_draw_calls"] = calls * kInstances;
    out["upload_bytes_per_instance"] = batch->upload_bytes_per_instance();
    out["upload_bytes_per_instance_separate"] =
        deformer.lattice().control_point_count() * 16u + joints * 64u;
    out["instance_error_bound_of_diagonal"] = largest_bound / glm::length(rest.extent());
}

// Draw calls one pass of each of the turntable's models takes (the walker, and every shared
// glTF model): at most one per program (FFD, blend, LBS) per lattice-bound primitive and one per
// rigid primitive; the largest over a loop of its first animation, refinement on.
Json draw_calls_per_frame(gl::Renderer& renderer, Json& detail) {
    std::vector<std::pair<std::string, Result<anim::Model>>> models;
    models.emplace_back("walker", procedural::build_creature(procedural::walker()));
    if (const std::optional<std::filesystem::path> shared = shared_dir()) {
        std::vector<std::filesystem::path> files;
        for (const auto& entry : std::filesystem::directory_iterator(*shared / "assets/gltf")) {
            const std::string name = entry.path().filename().string();
            for (const std::filesystem::path& file :
                 {entry.path() / "glTF-Binary" / (name + ".glb"),
                  entry.path() / "glTF" / (name + ".gltf")}) {
                if (std::filesystem::exists(file)) {
                    files.push_back(file);
                    break;
                }
            }
        }
        std::sort(files.begin(), files.end());
        for (const std::filesystem::path& file : files)
            models.emplace_back(file.stem().string(), gltf::import_file(file));
    }
    Json calls = Json::object();
    for (auto& [name, model] : models) {
        Result<character::CharacterAsset> built =
            model ? offline::build_character(
                        std::make_shared<const anim::Model>(std::move(model).value()))
                  : Result<character::CharacterAsset>(model.status());
        if (!built) continue;
        character::CharacterInstance instance = make_instance(
            std::make_shared<const character::CharacterAsset>(std::move(built).value()));
        const bool animated = !instance.asset().model().clips.empty();
        if (animated) (void)instance.animation().animator().play(0);
        Result<gl::CharacterBuffers> buffers = gl::CharacterBuffers::create(renderer, instance);
        if (!buffers) continue;
        const float step = animated ? instance.asset().model().clips[0].duration / 24.0f : 0.0f;
        std::uint32_t most = buffers->draw_calls(), lattice = 0;
        for (int frame = 0; frame < 24; ++frame) {
            if (!instance.update(step).ok() || !buffers->update(instance).ok()) break;
            most = std::max(most, buffers->draw_calls());
        }
        for (const gl::CharacterPrimitive& p : buffers->primitives())
            lattice += p.lattice_primitive >= 0;
        calls[name] = most;
        detail[name] = {{"primitives", buffers->primitives().size()},
                        {"lattice_bound", lattice},
                        {"bound", 3 * lattice + (buffers->primitives().size() - lattice)}};
    }
    return calls;
}

// A turntable run of `file` as latticeskin-turntable renders it (defaults: 36 frames a clip,
// 512x512, the orbit): per clip the framing over the loop (demo::animation_bounds), then per
// frame the update, the stage's draw, glFinish and the read-back; PNG writing excluded.
struct TurntableRun {
    std::vector<double> frame_ms;  // every frame of every clip
    double total_ms = 0.0;         // import and set-up excluded
    std::uint32_t clips = 0;
};

Result<TurntableRun> run_turntable(offscreen::Context& context, gl::Renderer& renderer,
                                   demo::Stage& stage, const std::filesystem::path& file,
                                   bool all_clips) {
    constexpr int kTurntableFrames = 36;
    demo::SceneOptions options;
    options.model = file;
    Result<std::unique_ptr<demo::Scene>> created = demo::create_scene(renderer, options);
    if (!created) return created.status();
    demo::Scene& scene = **created;
    TurntableRun run;
    run.clips = all_clips ? scene.animation_count() : 1;
    const double start = now_seconds();
    for (std::uint32_t clip = 0; clip < run.clips; ++clip) {
        LATTICESKIN_RETURN_IF_ERROR(scene.select_animation(clip));
        Result<lattice::AabbF> framing = demo::animation_bounds(scene, kTurntableFrames);
        if (!framing) return framing.status();
        const double step = scene.duration() / kTurntableFrames;
        for (int frame = 0; frame < kTurntableFrames; ++frame) {
            const double frame_start = now_seconds();
            LATTICESKIN_RETURN_IF_ERROR(scene.update(frame * step, frame > 0 ? step : 0.0));
            demo::Orbit orbit;
            orbit.yaw += 6.2831853f * static_cast<float>(frame) / kTurntableFrames;
            context.bind_framebuffer();
            LATTICESKIN_RETURN_IF_ERROR(stage.draw(renderer, scene, *framing, orbit, 1.0f, {}));
            do_not_optimize(context.read_pixels().rgba[0]);  // waits for the frame
            run.frame_ms.push_back((now_seconds() - frame_start) * 1e3);
        }
    }
    run.total_ms = (now_seconds() - start) * 1e3;
    return run;
}

// turntable_frame_ms_cesiumman_512: the median frame of CesiumMan's turntable (its first
// clip); turntable_anim_all_ms: every clip of the shared model with the most clips (first by
// name on a tie), all its frames and framings. Both need ../shared.
void measure_turntable(offscreen::Context& context, gl::Renderer& renderer, demo::Stage& stage,
                       Json& out) {
    const std::optional<std::filesystem::path> shared = shared_dir();
    if (!shared) {
        out["turntable_skipped"] = "../shared not found";
        return;
    }
    const std::filesystem::path gltf = *shared / "assets/gltf";
    Result<TurntableRun> cesium =
        run_turntable(context, renderer, stage, gltf / "CesiumMan/glTF/CesiumMan.gltf", false);
    if (cesium) {
        out["turntable_frame_ms_cesiumman_512"] = median(cesium->frame_ms);
    } else {
        out["turntable_skipped"] = "CesiumMan: " + cesium.status().message();
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(gltf)) {
        const std::filesystem::path file =
            entry.path() / "glTF" / (entry.path().filename().string() + ".gltf");
        if (std::filesystem::exists(file)) files.push_back(file);
    }
    std::sort(files.begin(), files.end());
    std::filesystem::path most;
    std::size_t most_clips = 0;
    for (const std::filesystem::path& file : files) {
        Result<anim::Model> model = gltf::import_file(file);
        if (model && model->clips.size() > most_clips) {
            most_clips = model->clips.size();
            most = file;
        }
    }
    if (most_clips == 0) return;
    Result<TurntableRun> all = run_turntable(context, renderer, stage, most, true);
    if (!all) {
        out["turntable_skipped"] = most.stem().string() + ": " + all.status().message();
        return;
    }
    out["turntable_anim_all_ms"] = all->total_ms;
    out["turntable_anim_all_model"] = most.stem().string();
    out["turntable_anim_all_clips"] = all->clips;
    out["turntable_anim_all_frames"] = all->frame_ms.size();
}

// One context's turntable: its renderer, stage and scene (destroyed with the context current).
struct TurntableTarget {
    std::optional<offscreen::Context> context;
    std::optional<gl::Renderer> renderer;
    std::optional<demo::Stage> stage;
    std::unique_ptr<demo::Scene> scene;
    lattice::AabbF framing;
    std::vector<double> frames;

    ~TurntableTarget() {
        if (context && context->make_current().ok()) {
            scene.reset();
            stage.reset();
            renderer.reset();
        }
    }
};

// turntable_frame_ms_msaa / _no_msaa: a whole 512x512 frame of CesiumMan (the default asset when
// ../shared is missing: turntable_msaa_model says which) as samples/turntable makes it: the
// scene's update, the stage's draw and the read-back (which resolves the multisampled
// framebuffer), in a context with the default samples and in a single-sampled one. Each context
// has its own renderer (on `path`) and scene; frames alternate between the two over one loop of
// the first animation (36 frames), and msaa_cost_ratio is the median of the frames' ratios.
void measure_msaa(gl::FfdPath path, Json& out) {
    demo::SceneOptions options;
    out["turntable_msaa_model"] = "default asset";
    if (const std::optional<std::filesystem::path> shared = shared_dir()) {
        const std::filesystem::path file =
            *shared / "assets/gltf/CesiumMan/glTF-Binary/CesiumMan.glb";
        if (std::filesystem::exists(file)) {
            options.model = file;
            out["turntable_msaa_model"] = "CesiumMan";
        }
    }
    TurntableTarget targets[2];
    const int samples[2] = {offscreen::kDefaultSamples, 0};
    for (int t = 0; t < 2; ++t) {
        TurntableTarget& target = targets[t];
        Result<offscreen::Context> context = offscreen::Context::create(
            offscreen::Backend::automatic, kFrameSize, kFrameSize, samples[t]);
        if (!context) {
            out["turntable_msaa_skipped"] = context.status().message();
            return;
        }
        target.context.emplace(std::move(context).value());
        gl::RendererOptions renderer_options;
        renderer_options.ffd_path = path;
        Result<gl::Renderer> renderer =
            gl::Renderer::create(target.context->get_proc_address(), renderer_options);
        Result<demo::Stage> stage =
            renderer ? demo::Stage::create(*renderer) : Result<demo::Stage>(renderer.status());
        Result<std::unique_ptr<demo::Scene>> scene =
            stage ? demo::create_scene(*renderer, options)
                  : Result<std::unique_ptr<demo::Scene>>(stage.status());
        Result<lattice::AabbF> framing =
            scene ? demo::animation_bounds(**scene, 36) : Result<lattice::AabbF>(scene.status());
        if (!framing) {
            out["turntable_msaa_skipped"] = framing.status().message();
            return;
        }
        target.renderer.emplace(std::move(renderer).value());
        target.stage.emplace(std::move(stage).value());
        target.scene = std::move(scene).value();
        target.framing = *framing;
    }
    out["turntable_msaa_samples"] = targets[0].context->samples();
    constexpr int kFrames = 36;
    const double step = targets[0].scene->duration() / kFrames;
    for (int frame = -1; frame < kFrames; ++frame) {
        for (int k = 0; k < 2; ++k) {
            TurntableTarget& target = targets[(frame + k + 2) % 2];  // alternate who goes first
            if (!target.context->make_current().ok()) {
                out["turntable_msaa_skipped"] = "make_current failed";
                return;
            }
            const double start = now_seconds();
            Status status = target.scene->update(std::max(frame, 0) * step, frame > 0 ? step : 0.0);
            demo::Orbit orbit;
            orbit.yaw += 6.2831853f * static_cast<float>(std::max(frame, 0)) / kFrames;
            target.context->bind_framebuffer();
            if (status)
                status = target.stage->draw(*target.renderer, *target.scene, target.framing, orbit,
                                            1.0f, {});
            const demo::Image image = target.context->read_pixels();
            if (!status || image.rgba.empty()) {
                out["turntable_msaa_skipped"] = "frame: " + status.message();
                return;
            }
            if (frame >= 0) target.frames.push_back((now_seconds() - start) * 1e3);
        }
    }
    std::vector<double> ratios;
    for (int f = 0; f < kFrames; ++f)
        ratios.push_back(targets[0].frames[f] / targets[1].frames[f]);
    out["turntable_frame_ms_msaa"] = median(targets[0].frames);
    out["turntable_frame_ms_no_msaa"] = median(targets[1].frames);
    out["msaa_cost_ratio"] = median(ratios);
}

}  // namespace

void run_gpu_suite(Json& out) {
    Result<offscreen::Context> context =
        offscreen::Context::create(offscreen::Backend::automatic, kFrameSize, kFrameSize, 0);
    if (!context) {
        out["skipped"] = "no GL context: " + context.status().message();
        return;
    }
    const double check_start = now_seconds();
    Result<gl::Renderer> created = gl::Renderer::create(context->get_proc_address());
    if (!created) {
        out["skipped"] = "no renderer: " + created.status().message();
        return;
    }
    const double check_seconds = now_seconds() - check_start;
    gl::Renderer& renderer = *created;
    const gl::PathCheck& check = *renderer.path_check();
    const gl::FfdPath default_path = renderer.ffd_path();

    const demo::BendingCylinder scene =
        demo::make_bending_cylinder(kRings, kSegments, kLattice, kJoints);
    gl::MeshLayout layout;
    layout.lattice = kLattice;
    layout.joint_count = kJoints;
    Result<gl::MeshBuffers> mesh = renderer.create_mesh(layout);
    Result<gl::DeformerBuffers> deformer = renderer.create_deformer(kLattice, kJoints);
    if (!mesh || !deformer) {
        out["skipped"] = "set-up failed: " + (mesh ? deformer.status() : mesh.status()).message();
        return;
    }
    gl::VertexStreams streams = scene.streams();
    streams.uvs = {};
    const auto vertex_count = static_cast<std::uint32_t>(scene.positions.size());
    const gl::VertexRange all{0, vertex_count};
    const gl::IndexRange triangles{0, static_cast<std::uint32_t>(scene.indices.size())};
    Status status = mesh->upload_vertices(streams, std::span(&all, 1));
    if (status) status = mesh->upload_indices(scene.indices, std::span(&triangles, 1));
    if (status) status = mesh->set_draw_ranges(gl::Deformation::lattice, std::span(&triangles, 1));
    if (status) status = deformer->set_control_points(demo::bent_control_points(kLattice, 0.8f));
    if (status) status = deformer->set_skinning_matrices(scene.skinning_matrices);
    if (!status) {
        out["skipped"] = "set-up failed: " + status.message();
        return;
    }

    struct Variant {
        const char* key;
        gl::Deformation deformation;
        gl::FfdPath path;
        bool normals;
        std::vector<double> ms;
        std::string used;  // the storage the pass read its control points from
    };
    std::vector<Variant> variants = {
        {"ffd_uniform_ms", gl::Deformation::lattice, gl::FfdPath::uniform, true, {}, {}},
        {"ffd_tex_ms", gl::Deformation::lattice, gl::FfdPath::texture, true, {}, {}},
        {"ffd_buffer_ms", gl::Deformation::lattice, gl::FfdPath::buffer, true, {}, {}},
        {"lbs_ms", gl::Deformation::direct, default_path, true, {}, {}},
        {"passthrough_ms", gl::Deformation::none, default_path, true, {}, {}},
        {"ffd_uniform_pos_ms", gl::Deformation::lattice, gl::FfdPath::uniform, false, {}, {}},
        {"ffd_tex_pos_ms", gl::Deformation::lattice, gl::FfdPath::texture, false, {}, {}},
        {"ffd_buffer_pos_ms", gl::Deformation::lattice, gl::FfdPath::buffer, false, {}, {}},
        {"lbs_pos_ms", gl::Deformation::direct, default_path, false, {}, {}},
        {"passthrough_pos_ms", gl::Deformation::none, default_path, false, {}, {}},
    };
    // Deform once: the same vertices written once into a vertex buffer (compute where GL 4.3,
    // else transform feedback), each later pass then reading them as a static mesh does.
    Result<gl::DeformedVertices> deformed = renderer.create_deformed(*mesh);
    if (!deformed) {
        out["skipped"] = "set-up failed: " + deformed.status().message();
        return;
    }
    std::vector<double> deform_once;
    for (int round = -1; round < kRounds; ++round) {  // round -1 builds the programs
        for (Variant& v : variants) {
            renderer.set_ffd_path(v.path);
            const bool lattice = v.deformation == gl::Deformation::lattice;
            v.used = lattice ? gl::to_string(renderer.ffd_path_for(*deformer)) : "none";
            const double start = now_seconds();
            status = renderer.run_vertex_stage(*mesh, &*deformer, v.deformation, all, v.normals);
            const double ms = (now_seconds() - start) * 1e3;
            if (!status) {
                out["skipped"] = std::string(v.key) + ": " + status.message();
                return;
            }
            if (round >= 0) v.ms.push_back(ms);
        }
        renderer.set_ffd_path(default_path);
        const double start = now_seconds();
        status = renderer.deform(*mesh, &*deformer, gl::Deformation::lattice, all, *deformed);
        renderer.gl().Finish();
        if (!status) {
            out["skipped"] = "deform once: " + status.message();
            return;
        }
        if (round >= 0) deform_once.push_back((now_seconds() - start) * 1e3);
    }
    renderer.set_ffd_path(default_path);

    // Whole frames with the default path; the lattice moves every frame.
    const glm::vec3 center(2.0f, 4.0f, 0.0f);
    gl::Camera camera;
    camera.view = glm::lookAt(center + glm::vec3(9.0f, 3.0f, 9.0f), center, glm::vec3(0, 1, 0));
    camera.projection = glm::perspective(0.9f, 1.0f, 0.5f, 60.0f);
    const gl::GlFunctions& gl = context->gl();
    std::vector<double> frames;
    for (int frame = -1; frame < kRounds; ++frame) {
        const double start = now_seconds();
        status = deformer->set_control_points(
            demo::bent_control_points(kLattice, 0.8f + 0.05f * static_cast<float>(frame + 1)));
        context->bind_framebuffer();
        gl.ClearColor(0.1f, 0.1f, 0.12f, 1.0f);
        gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (status) status = renderer.draw(*mesh, &*deformer, camera);
        gl.Finish();
        if (!status) {
            out["skipped"] = "frame: " + status.message();
            return;
        }
        if (frame >= 0) frames.push_back((now_seconds() - start) * 1e3);
    }

    // The default asset, as the turntable draws it.
    Result<demo::Stage> stage = demo::Stage::create(renderer);
    Result<std::unique_ptr<demo::Scene>> default_asset =
        stage ? demo::create_scene(renderer, {})
              : Result<std::unique_ptr<demo::Scene>>(stage.status());
    Result<lattice::AabbF> framing = default_asset ? demo::animation_bounds(**default_asset, 36)
                                                   : Result<lattice::AabbF>(default_asset.status());
    if (!framing) {
        out["skipped"] = "default asset: " + framing.status().message();
        return;
    }
    demo::Scene& character = **default_asset;
    std::vector<double> walker_updates, walker_draws;
    const double step = character.duration() / 36;
    for (int frame = -1; frame < 36; ++frame) {
        const double start = now_seconds();
        status = character.update(std::max(frame, 0) * step, frame > 0 ? step : 0.0);
        const double updated = now_seconds();
        demo::Orbit orbit;
        orbit.yaw += 6.2831853f * static_cast<float>(std::max(frame, 0)) / 36.0f;
        context->bind_framebuffer();
        if (status) status = stage->draw(renderer, character, *framing, orbit, 1.0f, {});
        gl.Finish();
        if (!status) {
            out["skipped"] = "default asset frame: " + status.message();
            return;
        }
        if (frame >= 0) {
            walker_updates.push_back((updated - start) * 1e3);
            walker_draws.push_back((now_seconds() - updated) * 1e3);
        }
    }
    std::vector<double> walker_frames;
    for (std::size_t i = 0; i < walker_updates.size(); ++i)
        walker_frames.push_back(walker_updates[i] + walker_draws[i]);
    const demo::SceneStats walker_stats = character.stats();

    Json medians = Json::object();
    for (Variant& v : variants)
        medians[v.key] = median(v.ms);
    const char* default_key = default_path == gl::FfdPath::uniform   ? "ffd_uniform"
                              : default_path == gl::FfdPath::texture ? "ffd_tex"
                                                                     : "ffd_buffer";
    out["gl"] = renderer.gl_description();
    out["backend"] = context->description();
    out["vertices"] = vertex_count;
    out["triangles"] = scene.indices.size() / 3;
    out["lattice"] = format("%dx%dx%d", kLattice.nx, kLattice.ny, kLattice.nz);
    out["joints"] = kJoints;
    out["rounds"] = kRounds;
    for (const char* key :
         {"ffd_uniform_ms", "ffd_tex_ms", "ffd_buffer_ms", "lbs_ms", "passthrough_ms"}) {
        out[key] = medians[key];
    }
    out["default_ffd_path"] = gl::to_string(default_path);
    // The ratios are medians of the per-round ratios: both programs of a round ran back to back,
    // so a slow spell of this (shared, two-core) machine weighs on both alike.
    const auto round_ratio = [&](const std::string& ffd_key, const char* lbs_key) {
        const auto find = [&](const std::string& key) -> const Variant& {
            return *std::find_if(variants.begin(), variants.end(),
                                 [&](const Variant& v) { return key == v.key; });
        };
        const Variant& ffd = find(ffd_key);
        const Variant& lbs = find(lbs_key);
        std::vector<double> ratios;
        for (std::size_t r = 0; r < ffd.ms.size(); ++r)
            ratios.push_back(ffd.ms[r] / lbs.ms[r]);
        return median(ratios);
    };
    out["ffd_lbs_ratio"] = round_ratio(std::string(default_key) + "_ms", "lbs_ms");
    for (const char* key : {"ffd_uniform_pos_ms", "ffd_tex_pos_ms", "ffd_buffer_pos_ms",
                            "lbs_pos_ms", "passthrough_pos_ms"}) {
        out[key] = medians[key];
    }
    out["ffd_lbs_pos_ratio"] = round_ratio(std::string(default_key) + "_pos_ms", "lbs_pos_ms");
    out["frame_ms"] = median(frames);
    out["default_asset"] = character.description();
    out["walker_frame_ms"] = median(walker_frames);
    out["walker_update_ms"] = median(walker_updates);
    out["walker_draw_ms"] = median(walker_draws);
    out["walker_triangles_last_frame"] = {{"ffd", walker_stats.lattice_triangles},
                                          {"blend", walker_stats.blend_triangles},
                                          {"lbs", walker_stats.direct_triangles}};
    // Deform once against the vertex-stage FFD (the default path, normals): a pass drawing the
    // deformed vertices reads positions and normals as the pass-through program does, so
    // N passes cost deform_once + N * passthrough against N * ffd.
    const double ffd_ms = medians[std::string(default_key) + "_ms"].get<double>();
    const std::uint32_t vertex_total = vertex_count;
    const double pass_ms = medians["passthrough_ms"].get<double>();
    out["deform_once_method"] = gl::to_string(renderer.deform_method());
    out["deform_once_ms"] = median(deform_once);
    out["deform_once_ns_per_vertex"] = median(deform_once) * 1e6 / vertex_total;
    out["ffd_vertex_stage_ns_per_vertex"] = ffd_ms * 1e6 / vertex_total;
    out["pass_from_deformed_ms"] = pass_ms;
    out["break_even_passes"] = median(deform_once) / std::max(ffd_ms - pass_ms, 1e-9);
    Json paths = Json::object();
    for (const Variant& v : variants)
        paths[v.key] = v.used;
    out["variant_paths"] = std::move(paths);
    measure_instancing(renderer, out);
    Json detail = Json::object();
    out["draw_calls_per_frame"] = draw_calls_per_frame(renderer, detail);
    out["draw_calls_detail"] = std::move(detail);
    if (stage) measure_turntable(*context, renderer, *stage, out);
    out["texture_position_error"] = check.texture_position_error;
    out["texture_normal_error"] = check.texture_normal_error;
    out["buffer_position_error"] = check.buffer_position_error;
    out["path_check_tolerance"] = check.tolerance;
    out["path_check_ms"] = {{"uniform", check.milliseconds[0]},
                            {"texture", check.milliseconds[1]},
                            {"buffer", check.milliseconds[2]},
                            {"total_with_compiles", check_seconds * 1e3}};
    measure_msaa(default_path, out);
    (void)context->make_current();  // for the renderer's and the context's destruction
}

}  // namespace latticeskin::bench
