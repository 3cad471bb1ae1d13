// What the turntable and the viewer animate and draw, on the GPU path: a character (a glTF
// model, a bake, or the embedded default asset) through the character layer, optionally with a
// mass-spring jiggle or an FEM body on its skeleton, or the RBF bend of the refinement
// experiment's Table 1. A scene owns GL objects: create, update and destroy it with its context
// current, before the Renderer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "latticeskin/common/log.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/renderer.h"
#include "latticeskin/lattice/lattice.h"
#include "latticeskin/procedural/builtin.h"

namespace latticeskin::demo {

struct SceneDraw {
    bool cage = false;       // the lattice cages
    bool wireframe = false;  // triangle edges over the surface (refinement shows)
    glm::vec3 light_direction{0.35f, 0.8f, 0.5f};  // world space, towards the light
};

// What the last update() left to draw.
struct SceneStats {
    std::uint32_t vertices = 0;
    std::uint32_t lattice_triangles = 0;  // FFD program
    std::uint32_t blend_triangles = 0;    // blend program (a corner on direct skinning)
    std::uint32_t direct_triangles = 0;   // LBS program (every corner on direct skinning)
    std::uint32_t rigid_triangles = 0;    // node-animated, pass-through program
    std::uint32_t draw_calls = 0;         // for the surfaces, per pass
    // CPU seconds the update spent refining (a character's refinement stage,
    // CharacterInstance::refinement_time(), or the RBF bend's refinement updates).
    double refinement_seconds = 0.0;

    std::uint32_t triangles() const {
        return lattice_triangles + blend_triangles + direct_triangles + rigid_triangles;
    }
};

class Scene {
public:
    virtual ~Scene() = default;

    // One line: what the scene holds (model, primitives, lattices, controllers).
    virtual std::string description() const = 0;

    // The animations it can play (at least one; a still model has one of duration 0) and the
    // one playing.
    virtual std::uint32_t animation_count() const = 0;
    virtual std::string animation_name(std::uint32_t animation) const = 0;
    virtual std::uint32_t animation() const = 0;
    virtual Status select_animation(std::uint32_t animation) = 0;
    // One loop of the playing animation, seconds (0 for a still model).
    virtual double duration() const = 0;

    // The state at playback time `time` (looping), controllers stepping by `dt` >= 0 seconds;
    // uploads what changed to the GPU.
    virtual Status update(double time, double dt) = 0;
    // Controllers start over (a mass-spring at rest on the layers below) at the next update.
    virtual void reset() = 0;

    // Bounds of what the last update() deformed (world space), from the CPU path: for framing.
    virtual lattice::AabbF bounds() = 0;
    virtual SceneStats stats() const = 0;

    // Draws into the bound framebuffer (depth test on; the caller clears).
    virtual Status draw(gl::Renderer& renderer, const gl::Camera& camera,
                        const SceneDraw& options) = 0;
};

enum class SceneController : std::uint8_t {
    skeleton,  // the skin drives the lattice (the character layer's default stack)
    jiggle,    // a mass-spring layered on the skeleton: secondary motion
    fem,       // a co-rotational FEM of the body on the skeleton, retargeted through DMFFD
    rbf_bend,  // no model: the cube and bookcase of Table 1 bent by an RBF on the corners
};
const char* to_string(SceneController controller);
// "rbf-bend", "jiggle", "fem"
std::optional<SceneController> parse_controller(std::string_view name);

struct SceneOptions {
    // A glTF or GLB file, or a bake (character/bake.h; told apart by its magic); none: the
    // built-in model `builtin` (the default: procedural/body.h's default_body()).
    std::optional<std::filesystem::path> model;
    procedural::BuiltinModel builtin = procedural::BuiltinModel::default_asset;
    std::optional<std::string> animation;  // a clip's name or index; none: the first
    SceneController controller = SceneController::skeleton;
    LogSink log;  // importer and set-up warnings
};

// Imports (or builds) the model and sets up its character, or loads the bake, then its GPU
// buffers, and selects the animation; errors carry the importer's, set-up's or loader's message.
Result<std::unique_ptr<Scene>> create_scene(gl::Renderer& renderer, const SceneOptions& options);

// The RBF bend scene alone (what create_scene gives for SceneController::rbf_bend).
Result<std::unique_ptr<Scene>> create_bend_scene(gl::Renderer& renderer);

// The union of bounds() over `samples` updates evenly spread over one loop of the playing
// animation (dt = loop / samples), then reset(): a camera framed by it fits every frame.
Result<lattice::AabbF> animation_bounds(Scene& scene, std::uint32_t samples);

}  // namespace latticeskin::demo
