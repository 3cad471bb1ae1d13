// One model of latticeskin-turntable: its frames, contact sheets and report.json in its output
// folder, with the GL objects every model of a batch shares.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <latticeskin/character/refinement.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/offscreen/context.h>

namespace latticeskin::turntable {

using Json = nlohmann::ordered_json;

enum class CameraMotion : std::uint8_t { orbit, fixed };

struct RenderOptions {
    demo::SceneOptions scene;  // model and log are set per model
    bool all_clips = false;    // --anim all
    int frames = 36;           // per clip
    int width = 512;
    int height = 512;
    bool cage = false;
    bool wireframe = false;
    // --panels: every frame drawn three times, side by side: shaded, with the lattice cage,
    // with the wireframe (the refinement shows where joints bend); the frame is 3 x width wide.
    bool panels = false;
    // The levels of detail each clip is rendered at (--refine), one pass each, and the
    // threshold in pixels of the pixels mode (a character's; the RBF bend refines at Table 1's
    // settings). Each pass settles the refinement at its first frame before rendering it.
    std::vector<character::RefinementLod::Mode> refine{character::RefinementLod::Mode::pixels};
    double refine_pixels = 1.0;
    double start_time = 0.0;  // --time: the first frame's playback time, seconds
    CameraMotion camera = CameraMotion::orbit;
    float elevation = 0.22f;  // radians above the horizon
    demo::Backdrop backdrop;
    bool animated_webp = false;  // --animated webp: each clip's frames as one animated WebP
    // --compare: the earlier output folder matching this model's (its frames by the same name).
    std::optional<std::filesystem::path> compare;
    int tolerance = 0;                     // per channel, 0..255
    std::uint64_t max_changed_pixels = 0;  // per frame
};

// What every model of a run draws with: the offscreen context, the renderer, the stage.
struct Gpu {
    offscreen::Context& context;
    gl::Renderer& renderer;
    demo::Stage& stage;
    std::optional<gl::FfdPath> forced_path;  // --ffd-path, for the log
};

struct ModelOutcome {
    bool failed = false;
    std::string error;                 // when failed
    std::uint64_t past_tolerance = 0;  // frames over --max-changed-pixels (with --compare)
};

// Prepares `out` (created, or emptied of an earlier run's output; refused when it holds files
// the turntable did not write), renders `model` (none: the default asset) into it and writes
// out/report.json, the failed ones included whenever the folder could be prepared. Prints the
// scene summary on stdout, warnings and progress on stderr.
ModelOutcome render_model(const std::optional<std::filesystem::path>& model,
                          const std::filesystem::path& out, const RenderOptions& options, Gpu& gpu);

}  // namespace latticeskin::turntable
