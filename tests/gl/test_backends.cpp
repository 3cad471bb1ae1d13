// The offscreen backends: EGL without a display next to OSMesa in one process.
#include <doctest/doctest.h>

#include <latticeskin/demo/image.h>

#include "gl_test_support.h"
#include "test_support.h"

using namespace latticeskin;
using namespace latticeskin::test;

namespace {

// Draws one lit triangle through the renderer and returns the frame.
demo::Image draw_triangle(offscreen::Context& context) {
    REQUIRE(context.make_current().ok());
    gl::RendererOptions options;
    options.ffd_path = gl::FfdPath::uniform;
    Result<gl::Renderer> renderer = gl::Renderer::create(context.get_proc_address(), options);
    REQUIRE_MESSAGE(renderer.ok(), renderer.status().message());
    Result<gl::MeshBuffers> mesh = renderer->create_mesh({});
    REQUIRE(mesh.ok());
    const latticeskin::Vector<glm::vec3> positions = {
        {-0.8f, -0.8f, 0.0f}, {0.8f, -0.8f, 0.0f}, {0.0f, 0.8f, 0.0f}};
    const latticeskin::Vector<glm::vec3> normals(3, glm::vec3(0, 0, 1));
    gl::VertexStreams streams;
    streams.positions = positions;
    streams.normals = normals;
    const gl::VertexRange all{0, 3};
    REQUIRE(mesh->upload_vertices(streams, std::span(&all, 1)).ok());
    const latticeskin::Vector<std::uint32_t> indices = {0, 1, 2};
    const gl::IndexRange triangle{0, 3};
    REQUIRE(mesh->upload_indices(indices, std::span(&triangle, 1)).ok());
    REQUIRE(mesh->set_draw_ranges(gl::Deformation::none, std::span(&triangle, 1)).ok());
    context.bind_framebuffer();
    context.gl().ClearColor(0, 0, 0, 1);
    context.gl().Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl::DrawOptions draw;
    draw.base_color = glm::vec4(1.0f, 0.5f, 0.25f, 1.0f);
    draw.light_direction = glm::vec3(0, 0, 1);
    REQUIRE(renderer->draw(*mesh, nullptr, gl::Camera{}, draw).ok());
    CHECK(gl_error(context.gl()) == GL_NO_ERROR);
    return context.read_pixels();
}

// The triangle's apex is at the top: rows come back top row first.
void check_triangle(const demo::Image& image) {
    const auto pixel = [&](int x, int y) {
        return image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4];
    };
    CHECK(pixel(image.width / 2, image.height / 2) == 255);      // lit, full red
    CHECK(pixel(image.width / 2, image.height * 3 / 4) == 255);  // near the base
    CHECK(pixel(image.width / 8, image.height / 8) == 0);        // beside the apex: background
}

}  // namespace

TEST_CASE("OSMesa renders through the renderer, rows top first") {
    Result<offscreen::Context> context =
        offscreen::Context::create(offscreen::Backend::osmesa, 48, 48);
    REQUIRE_MESSAGE(context.ok(), context.status().message());
    CHECK(context->backend() == offscreen::Backend::osmesa);
    check_triangle(draw_triangle(*context));
}

TEST_CASE("EGL without a display renders the same frame as OSMesa, in the same process") {
    Result<offscreen::Context> egl = offscreen::Context::create(offscreen::Backend::egl, 48, 48);
    if (!egl) {
        report_skipped(
            ("EGL without a display is unavailable here: " + egl.status().message()).c_str());
        return;
    }
    MESSAGE(egl->description());
    const demo::Image from_egl = draw_triangle(*egl);
    check_triangle(from_egl);
    // An OSMesa context while the EGL one exists, then back to EGL.
    Result<offscreen::Context> osmesa =
        offscreen::Context::create(offscreen::Backend::osmesa, 48, 48);
    REQUIRE(osmesa.ok());
    const demo::Image from_osmesa = draw_triangle(*osmesa);
    CHECK(from_osmesa.rgba == from_egl.rgba);
    check_triangle(draw_triangle(*egl));
}

TEST_CASE("the automatic backend gives a working 3.3 context") {
    Result<offscreen::Context> context =
        offscreen::Context::create(offscreen::Backend::automatic, 16, 16);
    REQUIRE_MESSAGE(context.ok(), context.status().message());
    CHECK(context->backend() != offscreen::Backend::automatic);
}

TEST_CASE("PNG files and contact sheets") {
    demo::Image frame{4, 2, latticeskin::Vector<std::uint8_t>(4 * 2 * 4, 0)};
    for (std::size_t i = 0; i < frame.rgba.size(); i += 4)
        frame.rgba[i] = static_cast<std::uint8_t>(i * 8);
    const latticeskin::Vector<demo::Image> frames(5, frame);
    Result<demo::Image> sheet = demo::contact_sheet(frames, 3, 2);
    REQUIRE(sheet.ok());
    CHECK(sheet->width == 3 * 2);   // 3 columns, each frame halved to 2x1
    CHECK(sheet->height == 2 * 1);  // 2 rows
    // Tile 0's left pixel averages frame pixels (0,0), (1,0), (0,1), (1,1): red 0, 32, 128, 160.
    CHECK(sheet->rgba[0] == 80);
    // The sixth tile has no frame: opaque dark grey.
    const std::size_t empty = (1 * 6 + 2 * 2) * 4;  // row 1, column 2
    CHECK(sheet->rgba[empty] == 32);
    CHECK(sheet->rgba[empty + 3] == 255);
    CHECK(demo::write_png("/nonexistent-folder/frame.png", frame).code() == StatusCode::io_error);
}
