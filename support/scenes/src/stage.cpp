#include "latticeskin/demo/stage.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "latticeskin/gl/functions.h"

namespace latticeskin::demo {

namespace {

constexpr float kFieldOfView = 0.7f;  // vertical, radians
constexpr int kFloorSegments = 64;

glm::vec3 eye_direction(const Orbit& orbit) {
    return {std::cos(orbit.pitch) * std::sin(orbit.yaw), std::sin(orbit.pitch),
            std::cos(orbit.pitch) * std::cos(orbit.yaw)};
}

}  // namespace

gl::Camera orbit_camera(const lattice::AabbF& bounds, const Orbit& orbit, float aspect) {
    const glm::vec3 center = 0.5f * (bounds.min + bounds.max);
    const glm::vec3 extent = bounds.max - bounds.min;
    // The bounds as an upright cylinder (radius from x and z, so any yaw fits). The nearest
    // distance at which both of its rims, seen in perspective from the orbit's direction, stay
    // inside 90% of the view (the near rim looks larger than the far one, more so the taller and
    // nearer the cylinder is), found by bisection: the fit only improves with distance.
    const float radius = std::max(0.5f * std::hypot(extent.x, extent.z), 1e-6f);
    const float half_height = std::max(0.5f * extent.y, 1e-6f);
    const float tan_y = std::tan(0.5f * kFieldOfView);
    const float tan_x = tan_y * aspect;
    const glm::vec3 back = eye_direction(orbit);
    const glm::vec3 side = glm::normalize(glm::cross(glm::vec3(0, 1, 0), back));
    const glm::vec3 up = glm::cross(back, side);
    const auto fits = [&](float distance) {
        for (int k = 0; k < 32; ++k) {
            const float angle = 6.2831853f * float(k) / 32.0f;
            for (const float y : {-half_height, half_height}) {
                const glm::vec3 p(radius * std::cos(angle), y, radius * std::sin(angle));
                const float depth = distance - glm::dot(p, back);
                if (depth <= 0.0f || std::abs(glm::dot(p, side)) > 0.9f * tan_x * depth ||
                    std::abs(glm::dot(p, up)) > 0.9f * tan_y * depth) {
                    return false;
                }
            }
        }
        return true;
    };
    float near_enough = 0.0f, far_enough = 2.0f * std::max(radius, half_height) / tan_y;
    while (!fits(far_enough))
        far_enough *= 2.0f;
    for (int step = 0; step < 30; ++step) {
        const float middle = 0.5f * (near_enough + far_enough);
        (fits(middle) ? far_enough : near_enough) = middle;
    }
    const float distance = orbit.zoom * far_enough;
    const float size = std::max(radius, half_height);
    gl::Camera camera;
    camera.view = glm::lookAt(center + distance * back, center, glm::vec3(0, 1, 0));
    camera.projection =
        glm::perspective(kFieldOfView, aspect, std::max(distance - 3.0f * size, 0.02f * distance),
                         distance + 4.0f * size);
    return camera;
}

glm::vec3 key_light(const Orbit& orbit) {
    const glm::vec3 back = eye_direction(orbit);  // from the target toward the eye
    const glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), back));
    return glm::normalize(-0.4f * right + 0.55f * glm::vec3(0, 1, 0) + 0.75f * back);
}

Result<Stage> Stage::create(gl::Renderer& renderer) {
    // A unit disc in the x-z plane, as a fan around its centre.
    Vector<glm::vec3> positions{glm::vec3(0.0f)};
    for (int s = 0; s < kFloorSegments; ++s) {
        const float angle = 6.2831853f * static_cast<float>(s) / kFloorSegments;
        positions.emplace_back(std::cos(angle), 0.0f, std::sin(angle));
    }
    const Vector<glm::vec3> normals(positions.size(), glm::vec3(0, 1, 0));
    Vector<std::uint32_t> indices;
    for (std::uint32_t s = 0; s < kFloorSegments; ++s)
        indices.insert(indices.end(), {0u, 1u + (s + 1) % kFloorSegments, 1u + s});
    Result<gl::MeshBuffers> floor = renderer.create_mesh({});
    if (!floor) return floor.status();
    gl::VertexStreams streams;
    streams.positions = positions;
    streams.normals = normals;
    const gl::VertexRange vertices{0, static_cast<std::uint32_t>(positions.size())};
    const gl::IndexRange triangles{0, static_cast<std::uint32_t>(indices.size())};
    LATTICESKIN_RETURN_IF_ERROR(floor->upload_vertices(streams, std::span(&vertices, 1)));
    LATTICESKIN_RETURN_IF_ERROR(floor->upload_indices(indices, std::span(&triangles, 1)));
    LATTICESKIN_RETURN_IF_ERROR(
        floor->set_draw_ranges(gl::Deformation::none, std::span(&triangles, 1)));
    return Stage(std::move(floor).value());
}

Status Stage::draw(gl::Renderer& renderer, Scene& scene, const lattice::AabbF& framing,
                   const Orbit& orbit, float aspect, const SceneDraw& options,
                   const Backdrop& backdrop) {
    const gl::GlFunctions& gl = renderer.gl();
    const glm::vec4& background = backdrop.background;
    gl.ClearColor(background.r, background.g, background.b, background.a);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const gl::Camera camera = orbit_camera(framing, orbit, aspect);
    SceneDraw lit = options;
    lit.light_direction = key_light(orbit);
    if (!backdrop.ground) return scene.draw(renderer, camera, lit);
    const glm::vec3 extent = framing.max - framing.min;
    const float radius = 0.6f * std::max(extent.x, extent.z);
    const glm::vec3 center = 0.5f * (framing.min + framing.max);
    gl::DrawOptions floor;
    // Just below the lowest point, so feet on the ground do not fight it for depth.
    floor.model =
        glm::scale(glm::translate(glm::mat4(1.0f),
                                  glm::vec3(center.x, framing.min.y - 0.002f * radius, center.z)),
                   glm::vec3(radius, 1.0f, radius));
    floor.base_color = glm::vec4(0.0946f, 0.1065f, 0.1329f, 1.0f);  // sRGB (0.34, 0.36, 0.40)
    floor.light_direction = lit.light_direction;
    LATTICESKIN_RETURN_IF_ERROR(renderer.draw(floor_, nullptr, gl::Camera(camera), floor));
    return scene.draw(renderer, camera, lit);
}

}  // namespace latticeskin::demo
