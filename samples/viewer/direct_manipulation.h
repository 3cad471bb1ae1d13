// Direct manipulation in the viewer (paper §6.3): press the right mouse button on the surface
// and drag; DMFFD moves the control points so the point under the cursor follows it, in the
// plane facing the camera, while the animation plays on (manipulation/surface_drag.h does the
// picking and the least-norm solve). Released, the edit stays; Backspace drops every edit.
// --drag X0,Y0,X1,Y1 scripts one for --frames N runs: pressed at (X0,Y0) after the first frame,
// the cursor moving in a straight line to (X1,Y1) at the last (fractions of the window, from its
// top left), then the grabbed point's distance from its target is printed.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <glm/vec2.hpp>

#include <latticeskin/common/status.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/manipulation/surface_drag.h>

struct GLFWwindow;

namespace latticeskin::viewer {

struct ScriptedDrag {
    glm::dvec2 from{0.5};
    glm::dvec2 to{0.5};
};
// "X0,Y0,X1,Y1", each in [0,1].
std::optional<ScriptedDrag> parse_drag(std::string_view text);

class DirectManipulation {
public:
    // For a character scene; other scenes (the RBF bend) have no character to drag: an error.
    static Result<std::unique_ptr<DirectManipulation>> attach(demo::Scene& scene);

    // GLFW's events (right button only), with the camera of the frame on screen.
    Status on_button(GLFWwindow* window, int button, int action, const gl::Camera& camera);
    Status on_cursor(GLFWwindow* window, const gl::Camera& camera);
    void clear() { drag_.clear(); }

    // Frame `frame` (0-based) of a scripted run of `frames`, before its update.
    Status script(const ScriptedDrag& drag, int frame, int frames, GLFWwindow* window,
                  const gl::Camera& camera);
    // One line: what is grabbed, and how far it is from its target (fraction of its cell).
    std::string report() const;

private:
    explicit DirectManipulation(manipulation::SurfaceDrag drag) : drag_(std::move(drag)) {}
    Status press(const glm::dvec2& cursor, const glm::dvec2& window, const gl::Camera& camera);
    manipulation::SurfaceDrag drag_;
    bool pressed_ = false;
};

}  // namespace latticeskin::viewer
