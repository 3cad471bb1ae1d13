// Drawing: image parity between the FFD shader and CPU-deformed geometry, the cage and the
// wireframe overlay, and the GL state contract.
#include <doctest/doctest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "gl_test_support.h"

using namespace latticeskin;
using namespace latticeskin::test;

namespace {

constexpr gl::LatticeShape kShape{6, 7, 6};

// An ellipsoid defined in the lattice's parameter space, embedded exactly (cell = floor,
// (s,t,u) = fraction), with its rest and deformed geometry from the CPU reference.
struct Surface {
    EmbeddedVertices vertices;
    std::vector<std::uint32_t> indices;
};

Surface make_surface(const TestLattice& lattice, int rings, int segments) {
    Surface surface;
    EmbeddedVertices& v = surface.vertices;
    const glm::dvec3 cells(lattice.shape.nx - 3, lattice.shape.ny - 3, lattice.shape.nz - 3);
    const glm::dvec3 center = cells / 2.0;
    const glm::dvec3 radius = cells * 0.42;
    for (int r = 0; r <= rings; ++r) {
        const double theta = M_PI * r / rings;
        for (int s = 0; s < segments; ++s) {
            const double phi = 2 * M_PI * s / segments;
            const glm::dvec3 direction(std::sin(theta) * std::cos(phi), std::cos(theta),
                                       std::sin(theta) * std::sin(phi));
            const glm::dvec3 g = center + radius * direction;
            const glm::dvec3 cell = glm::min(glm::floor(g), cells - 1.0);
            const glm::dvec3 stu = g - cell;
            const auto index =
                static_cast<std::uint32_t>(cell.x + cells.x * (cell.y + cells.y * cell.z));
            glm::dmat3 rest_jacobian, jacobian;
            const glm::dvec3 rest =
                evaluate(lattice.shape, lattice.rest, index, stu, &rest_jacobian);
            const glm::dvec3 deformed =
                evaluate(lattice.shape, lattice.deformed, index, stu, &jacobian);
            const glm::dvec3 parameter_normal =
                direction / (radius * radius);  // gradient of the implicit form
            const glm::dvec3 rest_normal =
                glm::normalize(glm::transpose(glm::inverse(rest_jacobian)) * parameter_normal);
            v.positions.push_back(glm::vec3(rest));
            v.normals.push_back(glm::vec3(rest_normal));
            v.cells.push_back(index);
            v.stu.push_back(glm::vec3(stu));
            v.lattice_normals.push_back(glm::vec3(glm::transpose(rest_jacobian) * rest_normal));
            v.expected_positions.push_back(deformed);
            v.expected_normals.push_back(
                glm::normalize(glm::transpose(glm::inverse(jacobian)) * parameter_normal));
        }
    }
    for (int r = 0; r < rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            const auto a = static_cast<std::uint32_t>(r * segments + s);
            const auto b = static_cast<std::uint32_t>(r * segments + (s + 1) % segments);
            const auto c = a + static_cast<std::uint32_t>(segments);
            const auto d = b + static_cast<std::uint32_t>(segments);
            surface.indices.insert(surface.indices.end(), {a, c, b, b, c, d});
        }
    }
    return surface;
}

gl::Camera camera_for(const std::vector<glm::dvec3>& points, float aspect) {
    glm::dvec3 low(1e300), high(-1e300);
    for (const glm::dvec3& p : points) {
        low = glm::min(low, p);
        high = glm::max(high, p);
    }
    const glm::vec3 center((low + high) * 0.5);
    const float radius = static_cast<float>(glm::length(high - low)) * 0.5f;
    gl::Camera camera;
    camera.view = glm::lookAt(center + glm::vec3(0.4f, 0.5f, 1.0f) * (1.5f * radius), center,
                              glm::vec3(0, 1, 0));
    camera.projection = glm::perspective(0.8f, aspect, 0.1f * radius, 10.0f * radius);
    return camera;
}

gl::MeshBuffers upload_mesh(gl::Renderer& renderer, const Surface& surface, bool lattice) {
    const EmbeddedVertices& v = surface.vertices;
    gl::MeshLayout layout;
    if (lattice) layout.lattice = kShape;
    Result<gl::MeshBuffers> mesh = renderer.create_mesh(layout);
    REQUIRE(mesh.ok());
    const std::vector<glm::vec3> deformed = to_float(v.expected_positions);
    const std::vector<glm::vec3> deformed_normals = to_float(v.expected_normals);
    gl::VertexStreams streams;
    streams.positions = lattice ? std::span<const glm::vec3>(v.positions) : deformed;
    streams.normals = lattice ? std::span<const glm::vec3>(v.normals) : deformed_normals;
    if (lattice) {
        streams.cells = v.cells;
        streams.stu = v.stu;
        streams.lattice_normals = v.lattice_normals;
    }
    const gl::VertexRange all{0, static_cast<std::uint32_t>(v.positions.size())};
    REQUIRE(mesh->upload_vertices(streams, std::span(&all, 1)).ok());
    const gl::IndexRange triangles{0, static_cast<std::uint32_t>(surface.indices.size())};
    REQUIRE(mesh->upload_indices(surface.indices, std::span(&triangles, 1)).ok());
    REQUIRE(mesh->set_draw_ranges(lattice ? gl::Deformation::lattice : gl::Deformation::none,
                                  std::span(&triangles, 1))
                .ok());
    return std::move(mesh).value();
}

demo::Image render(GlFixture& f, const gl::MeshBuffers& mesh, gl::DeformerBuffers* deformer,
                   const gl::Camera& camera, const gl::DrawOptions& options = {}) {
    const gl::GlFunctions& gl = f.context.gl();
    f.context.bind_framebuffer();
    gl.ClearColor(0.1f, 0.1f, 0.15f, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const Status drawn = f.renderer.draw(mesh, deformer, camera, options);
    REQUIRE_MESSAGE(drawn.ok(), drawn.message());
    return f.context.read_pixels();
}

int count_pixels(const demo::Image& image, glm::u8vec3 color) {
    int count = 0;
    for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
        count += image.rgba[i] == color.r && image.rgba[i + 1] == color.g &&
                 image.rgba[i + 2] == color.b;
    }
    return count;
}

}  // namespace

TEST_CASE("the FFD shader's image matches CPU-deformed geometry through the pass-through shader") {
    const TestLattice lattice = make_lattice(kShape);
    const Surface surface = make_surface(lattice, 24, 32);
    const int size = 96;
    for (int p = 0; p < gl::kFfdPathCount; ++p) {
        const auto path = static_cast<gl::FfdPath>(p);
        const std::string path_name = gl::to_string(path);
        CAPTURE(path_name);
        GlFixture f = make_fixture(path, size, size);
        const gl::MeshBuffers ffd = upload_mesh(f.renderer, surface, true);
        const gl::MeshBuffers cpu = upload_mesh(f.renderer, surface, false);
        Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(kShape, 0);
        REQUIRE(deformer.ok());
        REQUIRE(deformer->set_control_points(to_float(lattice.deformed)).ok());
        const gl::Camera camera = camera_for(surface.vertices.expected_positions, 1.0f);
        const demo::Image gpu = render(f, ffd, &*deformer, camera);
        const demo::Image reference = render(f, cpu, nullptr, camera);
        int different = 0, covered = 0, largest = 0;
        for (std::size_t i = 0; i < gpu.rgba.size(); i += 4) {
            int difference = 0;
            for (std::size_t c = 0; c < 3; ++c) {
                difference = std::max(difference,
                                      std::abs(int(gpu.rgba[i + c]) - int(reference.rgba[i + c])));
            }
            different += difference > 1;
            largest = std::max(largest, difference);
            covered += reference.rgba[i] != gpu.rgba[0] || reference.rgba[i + 1] != gpu.rgba[1];
        }
        const double fraction = double(different) / (size * size);
        MESSAGE(path_name, " path: ", different, " of ", size * size,
                " pixels differ by more than 1 (", fraction * 100, "%), largest difference ",
                largest, "; the surface covers ", covered);
        CHECK(covered > size * size / 4);  // the surface fills a good part of the frame
        CHECK(fraction <= 0.005);
        CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
    }
}

TEST_CASE("the cage and the wireframe overlay are drawn") {
    const TestLattice lattice = make_lattice(kShape);
    const Surface surface = make_surface(lattice, 8, 12);
    GlFixture f = make_fixture(gl::FfdPath::texture, 96, 96);
    const gl::MeshBuffers mesh = upload_mesh(f.renderer, surface, true);
    Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(kShape, 0);
    REQUIRE(deformer.ok());
    REQUIRE(deformer->set_control_points(to_float(lattice.deformed)).ok());
    gl::Camera camera = camera_for(lattice.deformed, 1.0f);
    gl::DrawOptions options;
    options.wireframe = true;
    options.wireframe_color = glm::vec4(1, 0, 0, 1);
    const demo::Image plain = render(f, mesh, &*deformer, camera);
    const demo::Image wired = render(f, mesh, &*deformer, camera, options);
    CHECK(count_pixels(plain, {255, 0, 0}) == 0);
    CHECK(count_pixels(wired, {255, 0, 0}) > 100);
    REQUIRE(f.renderer.draw_cage(*deformer, camera, glm::mat4(1.0f), glm::vec4(0, 1, 0, 1)).ok());
    const demo::Image caged = f.context.read_pixels();
    CHECK(count_pixels(caged, {0, 255, 0}) > 100);
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}

TEST_CASE("every renderer call leaves the caller's GL state as it found it") {
    GlFixture f = make_fixture(gl::FfdPath::uniform, 32, 32);
    const gl::GlFunctions& gl = f.context.gl();
    // An engine's state: its own vertex array, buffers and textures bound where the renderer
    // works, unusual pixel-unpack and raster settings.
    GLuint vertex_array = 0, buffers[3] = {}, textures[2] = {};
    gl.GenVertexArrays(1, &vertex_array);
    gl.GenBuffers(3, buffers);
    gl.GenTextures(2, textures);
    gl.BindVertexArray(vertex_array);
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers[0]);
    gl.BindBuffer(GL_COPY_WRITE_BUFFER, buffers[1]);
    gl.BindBuffer(GL_UNIFORM_BUFFER, buffers[2]);
    gl.BufferData(GL_UNIFORM_BUFFER, 256, nullptr, GL_STATIC_DRAW);
    gl.BindBufferRange(GL_UNIFORM_BUFFER, 1, buffers[2], 0, 64);
    gl.BindBufferRange(GL_SHADER_STORAGE_BUFFER, 0, buffers[2], 64, 128);
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_2D, textures[0]);
    gl.BindTexture(GL_TEXTURE_3D, textures[1]);
    gl.ActiveTexture(GL_TEXTURE3);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.PixelStorei(GL_UNPACK_ROW_LENGTH, 7);
    gl.Enable(GL_CULL_FACE);
    gl.CullFace(GL_FRONT);
    gl.FrontFace(GL_CW);
    gl.DepthFunc(GL_GREATER);
    gl.DepthMask(GL_FALSE);
    gl.PolygonOffset(2.0f, 3.0f);
    gl.Enable(GL_POLYGON_OFFSET_FILL);
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_ONE, GL_ZERO, GL_DST_ALPHA, GL_ONE);
    gl.BlendEquationSeparate(GL_FUNC_SUBTRACT, GL_MAX);
    const auto integer = [&](GLenum name) {
        GLint value = 0;
        gl.GetIntegerv(name, &value);
        return value;
    };
    const auto snapshot = [&] {
        std::vector<GLint> state;
        for (const GLenum name : {GL_CURRENT_PROGRAM,
                                  GL_VERTEX_ARRAY_BINDING,
                                  GL_ARRAY_BUFFER_BINDING,
                                  GL_COPY_WRITE_BUFFER_BINDING,
                                  GL_UNIFORM_BUFFER_BINDING,
                                  GL_TRANSFORM_FEEDBACK_BUFFER_BINDING,
                                  GL_PIXEL_UNPACK_BUFFER_BINDING,
                                  GL_ACTIVE_TEXTURE,
                                  GL_UNPACK_ALIGNMENT,
                                  GL_UNPACK_ROW_LENGTH,
                                  GL_CULL_FACE_MODE,
                                  GL_FRONT_FACE,
                                  GL_DEPTH_FUNC,
                                  GL_DEPTH_WRITEMASK,
                                  GL_POLYGON_MODE,
                                  GL_BLEND_SRC_RGB,
                                  GL_BLEND_DST_RGB,
                                  GL_BLEND_SRC_ALPHA,
                                  GL_BLEND_DST_ALPHA,
                                  GL_BLEND_EQUATION_RGB,
                                  GL_BLEND_EQUATION_ALPHA}) {
            state.push_back(integer(name));
        }
        for (const GLenum capability : {GL_DEPTH_TEST, GL_CULL_FACE, GL_RASTERIZER_DISCARD,
                                        GL_POLYGON_OFFSET_FILL, GL_POLYGON_OFFSET_LINE, GL_BLEND}) {
            state.push_back(gl.IsEnabled(capability));
        }
        for (GLuint index = 0; index < 2; ++index) {
            for (const GLenum name :
                 {GL_UNIFORM_BUFFER_BINDING, GL_UNIFORM_BUFFER_START, GL_UNIFORM_BUFFER_SIZE}) {
                GLint value = 0;
                gl.GetIntegeri_v(name, index, &value);
                state.push_back(value);
            }
        }
        GLint storage[4] = {};
        gl.GetIntegerv(GL_SHADER_STORAGE_BUFFER_BINDING, &storage[0]);
        gl.GetIntegeri_v(GL_SHADER_STORAGE_BUFFER_BINDING, 0, &storage[1]);
        gl.GetIntegeri_v(GL_SHADER_STORAGE_BUFFER_START, 0, &storage[2]);
        gl.GetIntegeri_v(GL_SHADER_STORAGE_BUFFER_SIZE, 0, &storage[3]);
        state.insert(state.end(), storage, storage + 4);
        for (GLenum unit = 0; unit < 13; ++unit) {
            gl.ActiveTexture(GL_TEXTURE0 + unit);
            for (const GLenum name :
                 {GL_TEXTURE_BINDING_2D, GL_TEXTURE_BINDING_3D, GL_TEXTURE_BINDING_BUFFER}) {
                state.push_back(integer(name));
            }
        }
        gl.ActiveTexture(GL_TEXTURE3);
        GLfloat offset[2] = {};
        gl.GetFloatv(GL_POLYGON_OFFSET_FACTOR, &offset[0]);
        gl.GetFloatv(GL_POLYGON_OFFSET_UNITS, &offset[1]);
        state.push_back(static_cast<GLint>(offset[0] * 100));
        state.push_back(static_cast<GLint>(offset[1] * 100));
        return state;
    };
    const std::vector<GLint> before = snapshot();
    const auto same = [&] {
        const std::vector<GLint> now = snapshot();
        for (std::size_t i = 0; i < now.size(); ++i) {
            if (now[i] != before[i])
                MESSAGE("state entry ", i, " was ", before[i], ", is ", now[i]);
        }
        return now == before;
    };

    const TestLattice lattice = make_lattice(kShape);
    const Surface surface = make_surface(lattice, 6, 8);
    gl.PixelStorei(GL_UNPACK_ROW_LENGTH, 7);
    const gl::MeshBuffers mesh = upload_mesh(f.renderer, surface, true);
    CHECK(same());
    for (const gl::FfdPath path :
         {gl::FfdPath::uniform, gl::FfdPath::texture, gl::FfdPath::buffer}) {
        f.renderer.set_ffd_path(path);
        Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(kShape, 0);
        REQUIRE(deformer.ok());
        REQUIRE(deformer->set_control_points(to_float(lattice.deformed)).ok());
        const gl::Camera camera = camera_for(lattice.deformed, 1.0f);
        gl::DrawOptions options;
        options.wireframe = true;
        options.cull_back_faces = true;
        REQUIRE(f.renderer.draw(mesh, &*deformer, camera, options).ok());
        CHECK(same());
        options.alpha_mode = gl::AlphaMode::blend;
        REQUIRE(f.renderer.draw(mesh, &*deformer, camera, options).ok());
        CHECK(same());
        options.alpha_mode = gl::AlphaMode::mask;
        REQUIRE(f.renderer.draw_cage(*deformer, camera, glm::mat4(1.0f), glm::vec4(1.0f)).ok());
        CHECK(same());
        std::vector<glm::vec3> positions(mesh.vertex_count());
        REQUIRE(f.renderer
                    .deform_vertices(mesh, &*deformer, gl::Deformation::lattice,
                                     {0, mesh.vertex_count()}, positions)
                    .ok());
        CHECK(same());
    }
    const std::uint8_t texel[4] = {1, 2, 3, 4};
    REQUIRE(f.renderer.create_texture(1, 1, texel).ok());
    CHECK(same());
    // Deform once (compute on this context) and instanced draws.
    REQUIRE(f.renderer.deform_method() == gl::DeformMethod::compute);
    Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(kShape, 0);
    REQUIRE(deformer.ok());
    REQUIRE(deformer->set_control_points(to_float(lattice.deformed)).ok());
    Result<gl::DeformedVertices> deformed = f.renderer.create_deformed(mesh);
    REQUIRE(deformed.ok());
    CHECK(same());
    REQUIRE(
        f.renderer
            .deform(mesh, &*deformer, gl::Deformation::lattice, {0, mesh.vertex_count()}, *deformed)
            .ok());
    CHECK(same());
    const gl::Camera camera = camera_for(lattice.deformed, 1.0f);
    REQUIRE(f.renderer.draw_deformed(mesh, *deformed, camera).ok());
    CHECK(same());
    Result<gl::InstanceBatch> batch = f.renderer.create_batch(kShape, 0, 2);
    REQUIRE(batch.ok());
    CHECK(same());
    for (std::uint32_t k = 0; k < 2; ++k)
        REQUIRE(batch->set_instance(k, to_float(lattice.deformed), {}).ok());
    REQUIRE(batch->set_count(2).ok());
    REQUIRE(f.renderer.draw_instances(mesh, *batch, camera).ok());
    CHECK(same());
    CHECK(gl_error(gl) == GL_NO_ERROR);
    gl.DeleteTextures(2, textures);
    gl.DeleteBuffers(3, buffers);
    gl.DeleteVertexArrays(1, &vertex_array);
}

namespace {

// Pixels whose colour differs by more than 1 in some channel, and pixels not background.
struct ImageDifference {
    int different = 0;
    int covered = 0;
};
ImageDifference difference(const demo::Image& a, const demo::Image& b) {
    ImageDifference d;
    for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
        int largest = 0;
        for (std::size_t c = 0; c < 3; ++c)
            largest = std::max(largest, std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])));
        d.different += largest > 1;
        d.covered += b.rgba[i] != b.rgba[0] || b.rgba[i + 1] != b.rgba[1];
    }
    return d;
}

}  // namespace

TEST_CASE("the surface deformed once and drawn as a static mesh is the vertex stage's image") {
    const TestLattice lattice = make_lattice(kShape);
    const Surface surface = make_surface(lattice, 24, 32);
    const int size = 96;
    GlFixture f = make_fixture(gl::FfdPath::buffer, size, size);
    const gl::MeshBuffers mesh = upload_mesh(f.renderer, surface, true);
    Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(kShape, 0);
    REQUIRE(deformer.ok());
    REQUIRE(deformer->set_control_points(to_float(lattice.deformed)).ok());
    Result<gl::DeformedVertices> deformed = f.renderer.create_deformed(mesh);
    REQUIRE(deformed.ok());
    REQUIRE(
        f.renderer
            .deform(mesh, &*deformer, gl::Deformation::lattice, {0, mesh.vertex_count()}, *deformed)
            .ok());
    const gl::Camera camera = camera_for(surface.vertices.expected_positions, 1.0f);
    const demo::Image vertex_stage = render(f, mesh, &*deformer, camera);
    // Two passes from the same deformed vertices, as a depth and a colour pass would.
    for (int pass = 0; pass < 2; ++pass) {
        f.context.bind_framebuffer();
        f.context.gl().ClearColor(0.1f, 0.1f, 0.15f, 1.0f);
        f.context.gl().Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        REQUIRE(f.renderer.draw_deformed(mesh, *deformed, camera).ok());
        const ImageDifference d = difference(f.context.read_pixels(), vertex_stage);
        MESSAGE("pass ", pass, ": ", d.different, " of ", size * size,
                " pixels differ by more than 1; the surface covers ", d.covered);
        CHECK(d.covered > size * size / 4);
        CHECK(d.different <= size * size / 200);
    }
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}

TEST_CASE("one instanced draw of a batch draws what one draw per instance draws") {
    const TestLattice lattice = make_lattice(kShape);
    const Surface surface = make_surface(lattice, 16, 24);
    const int size = 128;
    GlFixture f = make_fixture(gl::FfdPath::buffer, size, size);
    const gl::MeshBuffers mesh = upload_mesh(f.renderer, surface, true);
    const int instances = 3;
    Result<gl::InstanceBatch> batch = f.renderer.create_batch(kShape, 0, instances);
    REQUIRE(batch.ok());
    CHECK(batch->upload_bytes_per_instance() == kShape.control_point_count() * 8 + 32);
    std::vector<std::vector<glm::vec3>> points;
    std::vector<glm::dvec3> everything;
    for (int k = 0; k < instances; ++k) {
        // Side by side, each bent a little further.
        std::vector<glm::vec3> p = to_float(lattice.deformed);
        for (glm::vec3& q : p) {
            q.x += 9.0f * float(k);
            q.y += 0.05f * float(k) * q.x;
        }
        for (const glm::vec3& q : p)
            everything.push_back(glm::dvec3(q));
        REQUIRE(batch->set_instance(static_cast<std::uint32_t>(k), p, {}).ok());
        points.push_back(std::move(p));
    }
    CHECK_FALSE(batch->set_count(instances + 1).ok());
    REQUIRE(batch->set_count(instances).ok());
    const gl::Camera camera = camera_for(everything, 1.0f);
    f.context.bind_framebuffer();
    f.context.gl().ClearColor(0.1f, 0.1f, 0.15f, 1.0f);
    f.context.gl().Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const Status drawn = f.renderer.draw_instances(mesh, *batch, camera);
    REQUIRE_MESSAGE(drawn.ok(), drawn.message());
    const demo::Image instanced = f.context.read_pixels();
    f.context.bind_framebuffer();
    f.context.gl().Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(kShape, 0);
    REQUIRE(deformer.ok());
    for (int k = 0; k < instances; ++k) {
        REQUIRE(deformer->set_control_points(points[std::size_t(k)]).ok());
        REQUIRE(f.renderer.draw(mesh, &*deformer, camera).ok());
    }
    const demo::Image separate = f.context.read_pixels();
    const ImageDifference d = difference(instanced, separate);
    MESSAGE(d.different, " of ", size * size,
            " pixels differ by more than 1 (quantised control points); the instances cover ",
            d.covered, "; error bound of instance 2: ", batch->error_bound(2).x);
    CHECK(d.covered > size * size / 50);
    CHECK(d.different <= size * size / 100);
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}
