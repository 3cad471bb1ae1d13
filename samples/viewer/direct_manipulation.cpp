#include "direct_manipulation.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include <latticeskin/demo/character_scene.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace latticeskin::viewer {

namespace {

// The ray through a cursor position (window coordinates, origin at the top left).
manipulation::Ray cursor_ray(const glm::dvec2& cursor, const glm::dvec2& window,
                             const gl::Camera& camera) {
    const glm::dvec2 ndc(2.0 * cursor.x / window.x - 1.0, 1.0 - 2.0 * cursor.y / window.y);
    const glm::dmat4 inverse = glm::inverse(glm::dmat4(camera.projection * camera.view));
    glm::dvec4 near = inverse * glm::dvec4(ndc, -1.0, 1.0);
    glm::dvec4 far = inverse * glm::dvec4(ndc, 1.0, 1.0);
    near /= near.w;
    far /= far.w;
    return {glm::dvec3(near), glm::dvec3(far - near)};
}

glm::dvec2 window_size(GLFWwindow* window) {
    int width = 0, height = 0;
    glfwGetWindowSize(window, &width, &height);
    return {std::max(width, 1), std::max(height, 1)};
}

glm::dvec2 cursor_of(GLFWwindow* window) {
    glm::dvec2 cursor;
    glfwGetCursorPos(window, &cursor.x, &cursor.y);
    return cursor;
}

}  // namespace

std::optional<ScriptedDrag> parse_drag(std::string_view text) {
    ScriptedDrag drag;
    char tail = 0;
    const std::string s(text);
    if (std::sscanf(s.c_str(), "%lf,%lf,%lf,%lf%c", &drag.from.x, &drag.from.y, &drag.to.x,
                    &drag.to.y, &tail) != 4) {
        return std::nullopt;
    }
    for (const double v : {drag.from.x, drag.from.y, drag.to.x, drag.to.y}) {
        if (!(v >= 0.0 && v <= 1.0)) return std::nullopt;
    }
    return drag;
}

Result<std::unique_ptr<DirectManipulation>> DirectManipulation::attach(demo::Scene& scene) {
    auto* character = dynamic_cast<demo::CharacterScene*>(&scene);
    if (character == nullptr) {
        return unsupported("direct manipulation needs a character (not the RBF bend scene)");
    }
    Result<manipulation::SurfaceDrag> drag =
        manipulation::SurfaceDrag::attach(character->instance());
    if (!drag) return drag.status();
    return std::unique_ptr<DirectManipulation>(new DirectManipulation(std::move(drag).value()));
}

Status DirectManipulation::press(const glm::dvec2& cursor, const glm::dvec2& window,
                                 const gl::Camera& camera) {
    Result<bool> began = drag_.begin(cursor_ray(cursor, window, camera));
    if (!began) return began.status();
    pressed_ = *began;
    return {};
}

Status DirectManipulation::on_button(GLFWwindow* window, int button, int action,
                                     const gl::Camera& camera) {
    if (button != GLFW_MOUSE_BUTTON_RIGHT) return {};
    if (action == GLFW_PRESS) return press(cursor_of(window), window_size(window), camera);
    if (action == GLFW_RELEASE) {
        drag_.end();
        pressed_ = false;
    }
    return {};
}

Status DirectManipulation::on_cursor(GLFWwindow* window, const gl::Camera& camera) {
    if (!pressed_) return {};
    return drag_.drag_to(cursor_ray(cursor_of(window), window_size(window), camera));
}

Status DirectManipulation::script(const ScriptedDrag& drag, int frame, int frames,
                                  GLFWwindow* window, const gl::Camera& camera) {
    // The first frame's update puts the character in its pose; the press comes after it.
    if (frame == 0) return {};
    const glm::dvec2 size = window_size(window);
    const double t = frames > 2 ? double(frame - 1) / double(frames - 2) : 1.0;
    const glm::dvec2 cursor = size * (drag.from + t * (drag.to - drag.from));
    if (frame == 1) {
        LATTICESKIN_RETURN_IF_ERROR(press(size * drag.from, size, camera));
        if (!pressed_) {
            return invalid_argument(format("--drag: nothing to grab at (%g, %g) of the window",
                                           drag.from.x, drag.from.y));
        }
    }
    return drag_.drag_to(cursor_ray(cursor, size, camera));
}

std::string DirectManipulation::report() const {
    if (!drag_.dragging()) return "drag: nothing grabbed";
    const manipulation::SurfacePick& pick = drag_.grabbed();
    const glm::dvec3 at = drag_.grabbed_position();
    const glm::dvec3 target(drag_.target());
    return format(
        "drag: mesh instance %u, primitive %u, triangle %u; the point at (%.4f, %.4f, %.4f), "
        "%.3g cells from its target",
        pick.mesh_instance, pick.primitive, pick.triangle, at.x, at.y, at.z,
        glm::length(at - target) / drag_.grabbed_cell_size());
}

}  // namespace latticeskin::viewer
