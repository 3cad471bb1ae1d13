#include "plate.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/demo/image.h>
#include <latticeskin/gl/functions.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/offscreen/context.h>
#include <latticeskin/refine/refine_vertex.h>

namespace latticeskin::table1 {

namespace {

constexpr int kPanel = 320;           // pixels, each half of a model's image
constexpr float kFieldOfView = 0.5f;  // vertical, radians
constexpr float kGap = 0.25f;         // between the two halves, fraction of the width
const glm::vec3 kEye = glm::normalize(glm::vec3(0.15f, 0.2f, 1.0f));  // from the front-right

// A static mesh on the GPU, drawn as uploaded.
Result<gl::MeshBuffers> upload(gl::Renderer& renderer, std::span<const glm::vec3> positions,
                               std::span<const glm::vec3> normals,
                               std::span<const std::uint32_t> indices) {
    Result<gl::MeshBuffers> mesh = renderer.create_mesh({});
    if (!mesh) return mesh.status();
    gl::VertexStreams streams;
    streams.positions = positions;
    streams.normals = normals;
    const gl::VertexRange vertices{0, static_cast<std::uint32_t>(positions.size())};
    const gl::IndexRange triangles{0, static_cast<std::uint32_t>(indices.size())};
    LATTICESKIN_RETURN_IF_ERROR(mesh->upload_vertices(streams, std::span(&vertices, 1)));
    LATTICESKIN_RETURN_IF_ERROR(mesh->upload_indices(indices, std::span(&triangles, 1)));
    LATTICESKIN_RETURN_IF_ERROR(
        mesh->set_draw_ranges(gl::Deformation::none, std::span(&triangles, 1)));
    return mesh;
}

lattice::AabbF bounds_of(std::span<const glm::vec3> positions) {
    lattice::AabbF box;
    for (const glm::vec3& p : positions)
        box.extend(p);
    return box;
}

}  // namespace

Result<std::vector<std::filesystem::path>> write_plate(const std::filesystem::path& dir,
                                                       std::span<const PlateModel> models) {
    std::error_code error;
    std::filesystem::create_directories(dir, error);
    if (error) {
        return io_error(
            format("%s: cannot create the folder: %s", dir.c_str(), error.message().c_str()));
    }
    Result<offscreen::Context> context =
        offscreen::Context::create(offscreen::Backend::automatic, 2 * kPanel, kPanel);
    if (!context) return context.status();
    gl::RendererOptions renderer_options;
    renderer_options.ffd_path = gl::FfdPath::uniform;  // nothing is deformed on the GPU
    Result<gl::Renderer> renderer =
        gl::Renderer::create(context->get_proc_address(), renderer_options);
    if (!renderer) return renderer.status();
    const gl::GlFunctions& gl = context->gl();

    std::vector<std::filesystem::path> written;
    std::vector<demo::Image> rows;
    for (const PlateModel& model : models) {
        const scenarios::TriangleMesh& rest = *model.rest;
        const scenarios::Table1Bend& bend = *model.bend;
        // The bent surface: the refinement's output deformed by the bent control points.
        std::vector<glm::vec3> positions(bend.refinement->vertex_count()),
            normals(positions.size());
        LATTICESKIN_RETURN_IF_ERROR(
            refine::deform_output(*bend.refinement, bend.bent_points, positions, normals));
        // Side by side: the bent copy to the right of the rest one.
        const lattice::AabbF rest_box = bounds_of(rest.positions);
        const lattice::AabbF bent_box = bounds_of(positions);
        const float width = std::max(rest_box.extent().x, bent_box.extent().x);
        const glm::vec3 shift(rest_box.max.x + kGap * width - bent_box.min.x, 0.0f, 0.0f);
        lattice::AabbF both = rest_box;
        both.extend(bent_box.min + shift);
        both.extend(bent_box.max + shift);

        Result<gl::MeshBuffers> rest_mesh =
            upload(*renderer, rest.positions, rest.normals, rest.indices);
        if (!rest_mesh) return rest_mesh.status();
        Result<gl::MeshBuffers> bent_mesh =
            upload(*renderer, positions, normals, bend.refinement->indices());
        if (!bent_mesh) return bent_mesh.status();

        // Frame the pair: its half extents fit the view's half angles, with a margin, from
        // in front of its nearest face.
        const glm::vec3 centre = 0.5f * (both.min + both.max);
        const glm::vec3 half = 0.5f * both.extent();
        const float aspect = 2.0f;
        const float tan_v = std::tan(0.5f * kFieldOfView), tan_h = aspect * tan_v;
        const float distance = 1.2f * std::max(half.x / tan_h, half.y / tan_v) + half.z;
        const float radius = glm::length(half);
        gl::Camera camera;
        camera.view = glm::lookAt(centre + distance * kEye, centre, glm::vec3(0.0f, 1.0f, 0.0f));
        camera.projection = glm::perspective(kFieldOfView, aspect,
                                             std::max(0.01f * distance, distance - 2.0f * radius),
                                             distance + 2.0f * radius);

        context->bind_framebuffer();
        gl.ClearColor(1.0f, 1.0f, 1.0f, 1.0f);
        gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        gl::DrawOptions draw;
        draw.base_color = glm::vec4(0.6383f, 0.5705f, 0.448f, 1.0f);  // sRGB (0.82, 0.78, 0.70)
        draw.light_direction = glm::normalize(kEye + glm::vec3(-0.3f, 0.8f, 0.0f));
        draw.wireframe = true;
        LATTICESKIN_RETURN_IF_ERROR(renderer->draw(*rest_mesh, nullptr, camera, draw));
        draw.model = glm::translate(glm::mat4(1.0f), shift);
        LATTICESKIN_RETURN_IF_ERROR(renderer->draw(*bent_mesh, nullptr, camera, draw));
        gl.Finish();
        rows.push_back(context->read_pixels());
        written.push_back(dir / ("plate1-" + bend.row.model + ".png"));
        LATTICESKIN_RETURN_IF_ERROR(demo::write_png(written.back(), rows.back()));
    }
    Result<demo::Image> plate = demo::contact_sheet(rows, 1, 2 * kPanel);
    if (!plate) return plate.status();
    written.push_back(dir / "plate1.png");
    LATTICESKIN_RETURN_IF_ERROR(demo::write_png(written.back(), *plate));
    return written;
}

}  // namespace latticeskin::table1
