// glTF materials as the turntable draws them: tiny models written by the project's glTF writer,
// imported and drawn through the scene the turntable uses (demo::create_scene), offscreen, with
// pixels sampled where the closed forms say what they are: the lit colour is base * 1 under a
// light along the normal (plus the emissive factor times its texture), written sRGB-encoded (IEC
// 61966-2-1), blends composite in the framebuffer's 8-bit values. And MSAA: an edge pixel is a mix
// only when multisampled.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/demo/image.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/gltf/writer.h>

#include "gl_test_support.h"

using namespace latticeskin;
using namespace latticeskin::test;

namespace {

constexpr int kSize = 64;
const glm::vec4 kBackground{0.2f, 0.4f, 0.6f, 1.0f};  // cleared as is (no encoding)

// IEC 61966-2-1: linear [0,1] to the 8-bit sRGB value.
double srgb_value(double linear) {
    const double c =
        linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
    return 255.0 * c;
}

struct Pixel {
    int r, g, b, a;
};
Pixel at(const demo::Image& image, int x, int y) {
    const std::uint8_t* p = &image.rgba[std::size_t(y * image.width + x) * 4];
    return {p[0], p[1], p[2], p[3]};
}

// Within `tolerance` of the expected 8-bit values, per channel.
bool near(const Pixel& p, const glm::dvec3& rgb, double tolerance = 1.0) {
    return std::abs(p.r - rgb.r) <= tolerance && std::abs(p.g - rgb.g) <= tolerance &&
           std::abs(p.b - rgb.b) <= tolerance;
}
glm::dvec3 encoded(const glm::vec3& linear) {
    return {srgb_value(linear.r), srgb_value(linear.g), srgb_value(linear.b)};
}
const glm::dvec3 kBackgroundBytes{255.0 * kBackground.r, 255.0 * kBackground.g,
                                  255.0 * kBackground.b};

// An axis-aligned quad at depth z, in x [x0, x1] by y [-1, 1], uv (0,0)..(1,1) across it,
// facing +z (towards the camera) unless `away`.
anim::Primitive quad(float x0, float x1, float z, std::int32_t material, bool away = false) {
    anim::Primitive p;
    p.positions = {{x0, -1, z}, {x1, -1, z}, {x1, 1, z}, {x0, 1, z}};
    p.normals.assign(4, glm::vec3(0, 0, away ? -1.0f : 1.0f));
    p.uv0 = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    p.indices = away ? latticeskin::Vector<std::uint32_t>{0, 2, 1, 0, 3, 2}
                     : latticeskin::Vector<std::uint32_t>{0, 1, 2, 0, 2, 3};
    p.material = material;
    p.bounds_min = {x0, -1, z};
    p.bounds_max = {x1, 1, z};
    return p;
}

// One joint drawing one mesh of these primitives (rigid: no skin).
anim::Model model_of(latticeskin::Vector<anim::Primitive> primitives,
                     latticeskin::Vector<anim::Material> materials) {
    anim::Model model;
    model.skeleton.add_joint("root", -1, anim::Transform{});
    anim::Mesh mesh;
    mesh.name = "quads";
    mesh.primitives = std::move(primitives);
    model.meshes.push_back(std::move(mesh));
    model.materials = std::move(materials);
    model.add_mesh_instance(0, 0, -1);
    model.scenes.push_back(anim::Scene{"scene", {0}});
    model.default_scene = 0;
    return model;
}

anim::Material material(const glm::vec4& factor, anim::AlphaMode mode = anim::AlphaMode::opaque) {
    anim::Material m;
    m.base_color_factor = factor;
    m.alpha_mode = mode;
    return m;
}

// A PNG image (encoded by the project's PNG writer) of `width` x 1 texels.
anim::Image png_image(const std::filesystem::path& folder, int width,
                      const latticeskin::Vector<std::uint8_t>& rgba) {
    const std::filesystem::path path = folder / "texture.png";
    REQUIRE(demo::write_png(path, demo::Image{width, 1, rgba}).ok());
    std::ifstream in(path, std::ios::binary);
    anim::Image image;
    image.mime_type = "image/png";
    image.encoded.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return image;
}

struct Folder {
    std::filesystem::path path;
    Folder() {
        static int counter = 0;
        path = std::filesystem::temp_directory_path() /
               ("latticeskin-materials-" + std::to_string(::getpid()) + "-" +
                std::to_string(counter++));
        std::filesystem::create_directories(path);
    }
    ~Folder() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
};

// Written as .gltf, imported and drawn by the turntable's scene: camera on +z looking down -z
// (orthographic, x and y in [-1, 1] fill the image), the light along +z.
demo::Image render(const anim::Model& model, const Folder& folder) {
    const std::filesystem::path file = folder.path / "model.gltf";
    const Status written = gltf::write_model_file(model, file);
    REQUIRE_MESSAGE(written.ok(), written.message());
    GlFixture f = make_fixture(gl::FfdPath::uniform, kSize, kSize);
    demo::SceneOptions options;
    options.model = file;
    Result<std::unique_ptr<demo::Scene>> scene = demo::create_scene(f.renderer, options);
    REQUIRE_MESSAGE(scene.ok(), scene.status().message());
    const gl::GlFunctions& gl = f.renderer.gl();
    gl.ClearColor(kBackground.r, kBackground.g, kBackground.b, kBackground.a);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl::Camera camera;
    camera.view = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -5));
    camera.projection = glm::ortho(-1.0f, 1.0f, -1.0f, 1.0f, 0.1f, 20.0f);
    demo::SceneDraw draw;
    draw.light_direction = {0, 0, 1};
    const Status drawn = (*scene)->draw(f.renderer, camera, draw);
    REQUIRE_MESSAGE(drawn.ok(), drawn.message());
    demo::Image image = f.context.read_pixels();
    (*scene).reset();  // before the renderer and context
    return image;
}

// Pixel columns at the middle of the left and right halves, on the middle row.
constexpr int kLeft = kSize / 4, kRight = 3 * kSize / 4, kRow = kSize / 2;

}  // namespace

TEST_CASE("vertex colours times the base colour factor, and a linear 0.5 grey reads 188") {
    anim::Primitive coloured = quad(-1, 0, 0, 0);
    const glm::vec4 colour(0.8f, 0.2f, 0.05f, 1.0f);
    coloured.colors.assign(4, colour);
    Folder folder;
    const demo::Image image =
        render(model_of({coloured, quad(0, 1, 0, 1)},
                        {material({0.5f, 1.0f, 1.0f, 1.0f}), material({0.5f, 0.5f, 0.5f, 1.0f})}),
               folder);
    const Pixel left = at(image, kLeft, kRow), right = at(image, kRight, kRow);
    CHECK_MESSAGE(near(left, encoded({0.4f, 0.2f, 0.05f})), left.r, " ", left.g, " ", left.b);
    CHECK(left.a == 255);
    CHECK(std::lround(srgb_value(0.5)) == 188);  // the closed form itself
    CHECK(right.r == 188);
    CHECK(right.g == 188);
    CHECK(right.b == 188);
}

TEST_CASE("an alpha-masked texture: texels below the cutoff show the background") {
    // 8 sRGB texels of one colour; alpha 64 on the left half, 192 on the right.
    latticeskin::Vector<std::uint8_t> texels;
    for (int x = 0; x < 8; ++x)
        texels.insert(texels.end(), {200, 100, 50, std::uint8_t(x < 4 ? 64 : 192)});
    Folder folder;
    for (const anim::AlphaMode mode : {anim::AlphaMode::mask, anim::AlphaMode::opaque}) {
        CAPTURE(anim::to_string(mode));
        anim::Model model = model_of({quad(-1, 1, 0, 0)}, {material(glm::vec4(1.0f), mode)});
        model.materials[0].base_color_texture = 0;
        model.materials[0].alpha_cutoff = 0.5f;
        model.textures.push_back(anim::Texture{0});
        model.images.push_back(png_image(folder.path, 8, texels));
        const demo::Image image = render(model, folder);
        const Pixel left = at(image, kLeft, kRow), right = at(image, kRight, kRow);
        // The texel decoded to linear, lit by 1, encoded again: its own value.
        const glm::dvec3 texel(200, 100, 50);
        CHECK_MESSAGE(near(right, texel), right.r, " ", right.g, " ", right.b);
        CHECK(right.a == 255);
        if (mode == anim::AlphaMode::mask) {
            CHECK_MESSAGE(near(left, kBackgroundBytes), left.r, " ", left.g, " ", left.b);
        } else {  // opaque ignores alpha: the colour, written opaque
            CHECK(near(left, texel));
            CHECK(left.a == 255);
        }
    }
}

TEST_CASE("blended quads composite over the opaque ones, the farther first, whatever their order") {
    // Listed nearest first, the opaque one last: the scene must draw the opaque quad, then the
    // far blended one, then the near one.
    const glm::vec3 near_colour(0.9f, 0.1f, 0.3f), far_colour(0.1f, 0.7f, 0.2f),
        opaque_colour(0.25f, 0.25f, 0.6f);
    const double near_alpha = 0.5, far_alpha = 0.75;
    Folder folder;
    const demo::Image image = render(
        model_of({quad(-1, 0.5f, 0.5f, 0), quad(-1, 1, 0.25f, 1), quad(-1, 1, -0.5f, 2)},
                 {material(glm::vec4(near_colour, float(near_alpha)), anim::AlphaMode::blend),
                  material(glm::vec4(far_colour, float(far_alpha)), anim::AlphaMode::blend),
                  material(glm::vec4(opaque_colour, 1.0f))}),
        folder);
    // Each draw writes a * encoded(colour) + (1 - a) * what is there, in 8-bit values.
    const glm::dvec3 opaque = encoded(opaque_colour);
    const glm::dvec3 behind = far_alpha * encoded(far_colour) + (1.0 - far_alpha) * opaque;
    const glm::dvec3 both = near_alpha * encoded(near_colour) + (1.0 - near_alpha) * behind;
    const Pixel left = at(image, kLeft, kRow), right = at(image, kSize - 4, kRow);
    CHECK_MESSAGE(near(left, both, 2.0), left.r, " ", left.g, " ", left.b);
    CHECK_MESSAGE(near(right, behind, 2.0), right.r, " ", right.g, " ", right.b);
    // The other order would give a visibly different colour.
    const glm::dvec3 wrong =
        far_alpha * encoded(far_colour) +
        (1.0 - far_alpha) * (near_alpha * encoded(near_colour) + (1.0 - near_alpha) * opaque);
    CHECK(glm::length(wrong - both) > 10.0);
}

TEST_CASE("a texture whose texCoord is 1 is sampled at TEXCOORD_1") {
    // Left half of the texture red, right half green; TEXCOORD_0 spans it, TEXCOORD_1 holds
    // every vertex at u = 0.875 (green).
    latticeskin::Vector<std::uint8_t> texels;
    for (int x = 0; x < 8; ++x) {
        texels.insert(texels.end(),
                      {std::uint8_t(x < 4 ? 255 : 0), std::uint8_t(x < 4 ? 0 : 255), 0, 255});
    }
    Folder folder;
    for (const std::uint32_t texcoord : {0u, 1u}) {
        CAPTURE(texcoord);
        anim::Primitive p = quad(-1, 1, 0, 0);
        p.uv1.assign(4, glm::vec2(0.875f, 0.5f));
        anim::Model model = model_of({p}, {material(glm::vec4(1.0f))});
        model.materials[0].base_color_texture = 0;
        model.materials[0].base_color_texcoord = texcoord;
        model.textures.push_back(anim::Texture{0});
        model.images.push_back(png_image(folder.path, 8, texels));
        const demo::Image image = render(model, folder);
        const Pixel left = at(image, kLeft, kRow), right = at(image, kRight, kRow);
        CHECK_MESSAGE(near(left, texcoord == 1 ? glm::dvec3(0, 255, 0) : glm::dvec3(255, 0, 0)),
                      left.r, " ", left.g, " ", left.b);
        CHECK(near(right, glm::dvec3(0, 255, 0)));
    }
}

TEST_CASE("non-finite colours or uv1 and draw options a mesh cannot honour are refused") {
    GlFixture f = make_fixture(gl::FfdPath::uniform, 8, 8);
    gl::MeshLayout layout;
    layout.colors = true;
    layout.uv1 = true;
    Result<gl::MeshBuffers> mesh = f.renderer.create_mesh(layout);
    REQUIRE(mesh.ok());
    const latticeskin::Vector<glm::vec3> positions(3, glm::vec3(0.0f)),
        normals(3, glm::vec3(0, 0, 1));
    latticeskin::Vector<glm::vec4> colours(3, glm::vec4(1.0f));
    latticeskin::Vector<glm::vec2> uv1(3, glm::vec2(0.0f));
    gl::VertexStreams streams;
    streams.positions = positions;
    streams.normals = normals;
    streams.colors = colours;
    streams.uv1 = uv1;
    const gl::VertexRange all{0, 3};
    CHECK(mesh->upload_vertices(streams, std::span(&all, 1)).ok());
    colours[1].g = std::nanf("");
    CHECK(mesh->upload_vertices(streams, std::span(&all, 1)).message() ==
          "GL: upload_vertices: vertex 1: colour is not finite");
    colours[1].g = 1.0f;
    uv1[2].x = INFINITY;
    CHECK(mesh->upload_vertices(streams, std::span(&all, 1)).message() ==
          "GL: upload_vertices: vertex 2: uv1 is not finite");
    streams.colors = {};
    CHECK(mesh->upload_vertices(streams, std::span(&all, 1)).message() ==
          "GL: upload_vertices: stream colors has 0 elements, the mesh's layout needs 3");

    // Draw options a mesh cannot honour.
    Result<gl::MeshBuffers> plain = f.renderer.create_mesh({});
    REQUIRE(plain.ok());
    gl::DrawOptions options;
    options.base_color_texcoord = 1;
    CHECK(f.renderer.draw(*plain, nullptr, gl::Camera{}, options).message() ==
          "GL: draw: base_color_texcoord 1 needs a mesh with that uv set (uv1: no)");
    options.base_color_texcoord = 0;
    options.emissive_texcoord = 1;
    CHECK(f.renderer.draw(*plain, nullptr, gl::Camera{}, options).message() ==
          "GL: draw: emissive_texcoord 1 needs a mesh with that uv set (uv1: no)");
    options.emissive_texcoord = 0;
    options.alpha_mode = gl::AlphaMode::mask;
    options.alpha_cutoff = -0.25f;
    CHECK(f.renderer.draw(*plain, nullptr, gl::Camera{}, options).message() ==
          "GL: draw: alpha cutoff -0.25 is not >= 0");
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}

TEST_CASE("a single-sided material culls the back face (a mirroring node turns the winding)") {
    Folder folder;
    for (const bool double_sided : {false, true}) {
        CAPTURE(double_sided);
        anim::Material m = material({0.6f, 0.3f, 0.1f, 1.0f});
        m.double_sided = double_sided;
        const demo::Image image = render(model_of({quad(-1, 1, 0, 0, /*away=*/true)}, {m}), folder);
        const Pixel p = at(image, kLeft, kRow);
        CHECK_MESSAGE(near(p, double_sided ? encoded({0.6f, 0.3f, 0.1f}) : kBackgroundBytes), p.r,
                      " ", p.g, " ", p.b);
    }
    // A node that mirrors (scale x by -1) turns the winding (glTF): its facing quad stays
    // front-facing, drawn and lit, though single-sided.
    anim::Model mirrored = model_of({quad(-1, 1, 0, 0)}, {material({0.6f, 0.3f, 0.1f, 1.0f})});
    anim::Transform mirror;
    mirror.scale = {-1.0f, 1.0f, 1.0f};
    mirrored.skeleton = anim::Skeleton{};
    mirrored.skeleton.add_joint("mirror", -1, mirror);
    const Pixel p = at(render(mirrored, folder), kLeft, kRow);
    CHECK_MESSAGE(near(p, encoded({0.6f, 0.3f, 0.1f})), p.r, " ", p.g, " ", p.b);
}

TEST_CASE("the emissive factor adds to the lit colour") {
    anim::Material m = material({0.2f, 0.1f, 0.0f, 1.0f});
    m.emissive_factor = {0.1f, 0.3f, 0.25f};
    Folder folder;
    const demo::Image image = render(model_of({quad(-1, 1, 0, 0)}, {m}), folder);
    const Pixel p = at(image, kLeft, kRow);
    CHECK_MESSAGE(near(p, encoded({0.3f, 0.4f, 0.25f})), p.r, " ", p.g, " ", p.b);
}

TEST_CASE("an emissive texture times the emissive factor adds to the lit colour, at its uv set") {
    // A black base colour leaves the emissive term alone: factor * decoded texel, encoded. The
    // texture's left half is one colour, its right half another; TEXCOORD_1 holds every vertex
    // at u = 0.875 (the right half).
    const glm::ivec3 left_texel(200, 100, 50), right_texel(20, 180, 240);
    latticeskin::Vector<std::uint8_t> texels;
    for (int x = 0; x < 8; ++x) {
        const glm::ivec3 t = x < 4 ? left_texel : right_texel;
        texels.insert(texels.end(), {std::uint8_t(t.r), std::uint8_t(t.g), std::uint8_t(t.b), 255});
    }
    const glm::vec3 factor(0.5f, 1.0f, 0.25f);
    const auto emitted = [&](const glm::ivec3& texel) {
        glm::vec3 linear;
        for (int c = 0; c < 3; ++c) {
            const double e = texel[c] / 255.0;
            linear[c] =
                float(factor[c] * (e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4)));
        }
        return encoded(linear);
    };
    Folder folder;
    for (const std::uint32_t texcoord : {0u, 1u}) {
        CAPTURE(texcoord);
        anim::Primitive p = quad(-1, 1, 0, 0);
        p.uv1.assign(4, glm::vec2(0.875f, 0.5f));
        anim::Model model = model_of({p}, {material({0.0f, 0.0f, 0.0f, 1.0f})});
        model.materials[0].emissive_factor = factor;
        model.materials[0].emissive_texture = 0;
        model.materials[0].emissive_texcoord = texcoord;
        model.textures.push_back(anim::Texture{0});
        model.images.push_back(png_image(folder.path, 8, texels));
        const demo::Image image = render(model, folder);
        const Pixel left = at(image, kLeft, kRow), right = at(image, kRight, kRow);
        const glm::dvec3 expected_left = emitted(texcoord == 1 ? right_texel : left_texel);
        CHECK_MESSAGE(near(left, expected_left, 1.5), left.r, " ", left.g, " ", left.b, " for ",
                      expected_left.r, " ", expected_left.g, " ", expected_left.b);
        CHECK_MESSAGE(near(right, emitted(right_texel), 1.5), right.r, " ", right.g, " ", right.b);
    }
    // The two halves' expectations are far apart: the test tells them apart.
    CHECK(glm::length(emitted(left_texel) - emitted(right_texel)) > 50.0);
}

TEST_CASE("with MSAA a rotated triangle's edge pixels are mixes, without none is") {
    int mixed[2] = {};
    int samples[2] = {};
    for (const int requested : {4, 0}) {
        Result<offscreen::Context> context =
            offscreen::Context::create(offscreen::Backend::osmesa, kSize, kSize, requested);
        REQUIRE_MESSAGE(context.ok(), context.status().message());
        gl::RendererOptions options;
        options.ffd_path = gl::FfdPath::uniform;
        Result<gl::Renderer> renderer = gl::Renderer::create(context->get_proc_address(), options);
        REQUIRE_MESSAGE(renderer.ok(), renderer.status().message());
        Result<gl::MeshBuffers> mesh = renderer->create_mesh({});
        REQUIRE(mesh.ok());
        // A triangle turned 20 degrees: no edge follows the pixel grid.
        latticeskin::Vector<glm::vec3> positions;
        for (int k = 0; k < 3; ++k) {
            const float angle = 0.349f + 2.0944f * float(k);
            positions.emplace_back(0.8f * std::cos(angle), 0.8f * std::sin(angle), 0.0f);
        }
        const latticeskin::Vector<glm::vec3> normals(3, glm::vec3(0, 0, 1));
        const latticeskin::Vector<std::uint32_t> indices = {0, 1, 2};
        gl::VertexStreams streams;
        streams.positions = positions;
        streams.normals = normals;
        const gl::VertexRange vertices{0, 3};
        const gl::IndexRange triangles{0, 3};
        REQUIRE(mesh->upload_vertices(streams, std::span(&vertices, 1)).ok());
        REQUIRE(mesh->upload_indices(indices, std::span(&triangles, 1)).ok());
        REQUIRE(mesh->set_draw_ranges(gl::Deformation::none, std::span(&triangles, 1)).ok());
        const gl::GlFunctions& gl = renderer->gl();
        gl.ClearColor(0, 0, 0, 1);
        gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        gl::DrawOptions draw;
        draw.light_direction = {0, 0, 1};
        REQUIRE(renderer->draw(*mesh, nullptr, gl::Camera{}, draw).ok());
        const demo::Image image = context->read_pixels();
        const int i = requested == 0 ? 1 : 0;
        samples[i] = context->samples();
        int white = 0;
        for (std::size_t p = 0; p < image.rgba.size(); p += 4) {
            mixed[i] += image.rgba[p] != 0 && image.rgba[p] != 255;
            white += image.rgba[p] == 255;
        }
        CHECK(white > 0);
    }
    CHECK(samples[0] == 4);  // llvmpipe has 4x MSAA
    CHECK(samples[1] == 1);
    CHECK(mixed[0] > 20);  // along ~3 x 0.7 x 64 pixels of edge
    CHECK(mixed[1] == 0);
}
