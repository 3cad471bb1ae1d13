// Suite "gpu": the GPU deformation's vertex stage against plain linear blend skinning on the
// same 100,000-vertex mesh, in one process (issue: GPU deformation).
//
// The demo scene's cylinder (400 rings x 250 segments) is embedded in an 8x12x8 lattice that
// bends, and skinned to 60 joints with 4 influences per vertex. Each program runs as a
// transform feedback pass over every vertex with the rasterizer discarded (so rasterisation
// does not hide the vertex stage), waited for with glFinish; all programs take turns within
// each round, and each figure is the median over the rounds. The control points are already
// on the GPU in every path's storage, so the passes time evaluation only. frame_ms is a whole
// 512x512 frame (control point upload, clear, lit draw with the default path, glFinish).
// walker_frame_ms is a whole 512x512 frame of the default asset as the turntable renders it
// (demo::Scene and Stage): walker_update_ms on the CPU (animation, skeleton controller,
// refinement, dirty-range uploads) plus walker_draw_ms (clear, floor, the FFD/blend/LBS draws,
// glFinish), medians over one loop of its walk.
#include <algorithm>
#include <string>
#include <vector>

#include <latticeskin/demo/bending_cylinder.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/functions.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/offscreen/context.h>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "bench.h"

namespace latticeskin::bench {

namespace {

constexpr int kRings = 400;
constexpr int kSegments = 250;
constexpr gl::LatticeShape kLattice{8, 12, 8};
constexpr std::uint32_t kJoints = 60;
constexpr int kRounds = 11;
constexpr int kFrameSize = 512;

}  // namespace

void run_gpu_suite(Json& out) {
    Result<offscreen::Context> context =
        offscreen::Context::create(offscreen::Backend::automatic, kFrameSize, kFrameSize);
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
    };
    std::vector<Variant> variants = {
        {"ffd_uniform_ms", gl::Deformation::lattice, gl::FfdPath::uniform, true, {}},
        {"ffd_tex_ms", gl::Deformation::lattice, gl::FfdPath::texture, true, {}},
        {"ffd_buffer_ms", gl::Deformation::lattice, gl::FfdPath::buffer, true, {}},
        {"lbs_ms", gl::Deformation::direct, default_path, true, {}},
        {"passthrough_ms", gl::Deformation::none, default_path, true, {}},
        {"ffd_uniform_pos_ms", gl::Deformation::lattice, gl::FfdPath::uniform, false, {}},
        {"ffd_tex_pos_ms", gl::Deformation::lattice, gl::FfdPath::texture, false, {}},
        {"ffd_buffer_pos_ms", gl::Deformation::lattice, gl::FfdPath::buffer, false, {}},
        {"lbs_pos_ms", gl::Deformation::direct, default_path, false, {}},
        {"passthrough_pos_ms", gl::Deformation::none, default_path, false, {}},
    };
    for (int round = -1; round < kRounds; ++round) {  // round -1 builds the programs
        for (Variant& v : variants) {
            renderer.set_ffd_path(v.path);
            const double start = now_seconds();
            status = renderer.run_vertex_stage(*mesh, &*deformer, v.deformation, all, v.normals);
            const double ms = (now_seconds() - start) * 1e3;
            if (!status) {
                out["skipped"] = std::string(v.key) + ": " + status.message();
                return;
            }
            if (round >= 0) v.ms.push_back(ms);
        }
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
    Result<std::unique_ptr<demo::Scene>> walker =
        stage ? demo::create_scene(renderer, {})
              : Result<std::unique_ptr<demo::Scene>>(stage.status());
    Result<lattice::AabbF> framing =
        walker ? demo::animation_bounds(**walker, 36) : Result<lattice::AabbF>(walker.status());
    if (!framing) {
        out["skipped"] = "walker: " + framing.status().message();
        return;
    }
    demo::Scene& character = **walker;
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
            out["skipped"] = "walker frame: " + status.message();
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
    out["ffd_lbs_ratio"] =
        medians[std::string(default_key) + "_ms"].get<double>() / medians["lbs_ms"].get<double>();
    for (const char* key : {"ffd_uniform_pos_ms", "ffd_tex_pos_ms", "ffd_buffer_pos_ms",
                            "lbs_pos_ms", "passthrough_pos_ms"}) {
        out[key] = medians[key];
    }
    out["ffd_lbs_pos_ratio"] = medians[std::string(default_key) + "_pos_ms"].get<double>() /
                               medians["lbs_pos_ms"].get<double>();
    out["frame_ms"] = median(frames);
    out["walker_frame_ms"] = median(walker_frames);
    out["walker_update_ms"] = median(walker_updates);
    out["walker_draw_ms"] = median(walker_draws);
    out["walker_triangles_last_frame"] = {{"ffd", walker_stats.lattice_triangles},
                                          {"blend", walker_stats.blend_triangles},
                                          {"lbs", walker_stats.direct_triangles}};
    out["texture_position_error"] = check.texture_position_error;
    out["texture_normal_error"] = check.texture_normal_error;
    out["buffer_position_error"] = check.buffer_position_error;
    out["path_check_tolerance"] = check.tolerance;
    out["path_check_ms"] = {{"uniform", check.milliseconds[0]},
                            {"texture", check.milliseconds[1]},
                            {"buffer", check.milliseconds[2]},
                            {"total_with_compiles", check_seconds * 1e3}};
}

}  // namespace latticeskin::bench
