// How the samples present a scene: an orbit camera framed on the scene's bounds, a key light
// over the camera's shoulder, a floor disc under the model and a dark background.
#pragma once

#include "latticeskin/common/status.h"
#include "latticeskin/demo/scene.h"
#include "latticeskin/gl/renderer.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::demo {

struct Orbit {
    float yaw = 0.6f;     // radians about +y; 0 puts the eye on the +z side
    float pitch = 0.22f;  // radians above the horizon
    float zoom = 1.0f;    // distance multiplier (below 1: closer)
};

// A perspective camera looking at the bounds' centre from the orbit, far enough that the
// bounds fit the view at any yaw (so a turntable does not pump), for a width / height aspect.
gl::Camera orbit_camera(const lattice::AabbF& bounds, const Orbit& orbit, float aspect);

// Towards the key light (world space): above the camera and to its left, so the lit side faces
// the viewer whatever the yaw.
glm::vec3 key_light(const Orbit& orbit);

// What the stage draws around the scene.
struct Backdrop {
    glm::vec4 background{0.13f, 0.14f, 0.17f, 1.0f};  // the clear colour; alpha 0: transparent
    bool ground = true;                               // the floor disc under the framing
};

// Made with the context current; destroy it with the context current, before the Renderer.
class Stage {
public:
    static Result<Stage> create(gl::Renderer& renderer);

    // Clears the bound framebuffer to the backdrop's background (the caller sets the
    // viewport), then draws the floor under `framing` (unless the backdrop has none) and the
    // scene, seen from the orbit.
    Status draw(gl::Renderer& renderer, Scene& scene, const lattice::AabbF& framing,
                const Orbit& orbit, float aspect, const SceneDraw& options,
                const Backdrop& backdrop = {});

private:
    explicit Stage(gl::MeshBuffers floor) : floor_(std::move(floor)) {}
    gl::MeshBuffers floor_;
};

}  // namespace latticeskin::demo
