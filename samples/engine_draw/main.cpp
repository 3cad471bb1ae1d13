// latticeskin-engine-draw: what an engine writes to draw latticeskin characters with its own
// renderer. The library only provides buffers and control points (gl::CharacterBuffers, on the
// installed headers); the vertex shaders are this program's own, built on the shader contract
// (gl::contract_sources), and so are the fragment shader, the material (a two-tone ramp with a
// rim, nothing like the library's), the passes (a planar shadow, then colour) and the draws.
// With --deform-once both passes read the vertices Renderer::deform wrote once per frame
// instead of deforming in each pass. The offscreen context and the PNG writer stand in for the
// engine's window (support/, not the library).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <latticeskin/character/character.h>
#include <latticeskin/demo/image.h>
#include <latticeskin/gl/character_buffers.h>
#include <latticeskin/gl/functions.h>
#include <latticeskin/gl/program.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/gl/shader_contract.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offscreen/context.h>
#include <latticeskin/procedural/creature.h>
#include <glm/gtc/matrix_transform.hpp>

using namespace latticeskin;

namespace {

constexpr const char* kUsage =
    "usage: latticeskin-engine-draw [MODEL.gltf|.glb] [--out FILE.png (engine-draw.png)]\n"
    "                               [--size WxH (512x512)] [--time SECONDS (0.4)]\n"
    "                               [--deform-once]\n"
    "With no MODEL: the built-in walker. Draws one frame of its first animation with this\n"
    "program's own shaders and passes.\n";

// The engine's vertex code after the contract's pieces: its own attribute names (at the
// contract's locations), uniforms and outputs. DEFORM_* picks the contract function;
// PRE_DEFORMED reads Renderer::deform's output (position at 0, normal at 1); in the shadow
// pass the result is flattened onto the ground plane along the light.
constexpr const char* kVertexMain = R"glsl(
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec3 in_lattice_normal;
layout(location = 3) in vec2 in_uv;
layout(location = 4) in uint in_cell;
layout(location = 5) in vec3 in_stu;
layout(location = 6) in uvec4 in_joints;
layout(location = 7) in vec4 in_weights;
layout(location = 8) in float in_blend;

uniform mat4 engine_model;
uniform mat4 engine_view_projection;
uniform vec3 engine_light;   // towards the light, world space
uniform float engine_ground;
uniform int engine_shadow;

out vec3 world_normal;

void main() {
    vec3 position;
    vec3 normal;
#if defined(PRE_DEFORMED)
    position = in_position;
    normal = in_normal;
#elif defined(DEFORM_LATTICE)
    position = ls_ffd(in_cell, in_stu, in_position, in_lattice_normal, normal);
#elif defined(DEFORM_DIRECT)
    position = ls_skin(in_joints, in_weights, in_position, in_normal, normal);
#elif defined(DEFORM_BLEND)
    position = ls_blend(in_cell, in_stu, in_position, in_lattice_normal, in_normal, in_joints,
                        in_weights, in_blend, normal);
#else
    position = in_position;
    normal = in_normal;
#endif
    vec4 world = engine_model * vec4(position, 1.0);
    world_normal = normalize(mat3(engine_model) * normal);
    if (engine_shadow != 0) {
        world.xyz -= engine_light * ((world.y - engine_ground) / max(engine_light.y, 0.05));
        world.y = engine_ground;
    }
    gl_Position = engine_view_projection * world;
}
)glsl";

// The engine's own material: a two-tone ramp with a rim, or the shadow's flat dark.
constexpr const char* kFragment = R"glsl(#version 330 core
in vec3 world_normal;
uniform vec3 engine_light;
uniform vec3 engine_eye_direction;
uniform vec4 engine_color;
uniform int engine_shadow;
out vec4 colour;
void main() {
    if (engine_shadow != 0) {
        colour = vec4(0.05, 0.05, 0.07, 1.0);
        return;
    }
    vec3 n = normalize(world_normal) * (gl_FrontFacing ? 1.0 : -1.0);
    float ramp = dot(n, engine_light) > 0.2 ? 1.0 : 0.55;
    float rim = pow(1.0 - max(dot(n, engine_eye_direction), 0.0), 3.0);
    colour = vec4(engine_color.rgb * ramp + vec3(0.35) * rim, 1.0);
}
)glsl";

struct Options {
    std::optional<std::filesystem::path> model;
    std::filesystem::path out = "engine-draw.png";
    int width = 512;
    int height = 512;
    float time = 0.4f;
    bool deform_once = false;
};

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-engine-draw: %s\n", message.c_str());
    return 1;
}

std::optional<int> parse(int argc, char** argv, Options& options) {
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::printf("%s", kUsage);
            return 0;
        }
        if (arg == "--deform-once") {
            options.deform_once = true;
        } else if ((arg == "--out" || arg == "--size" || arg == "--time") && i + 1 < argc) {
            const std::string v = argv[++i];
            if (arg == "--out") {
                options.out = v;
            } else if (arg == "--time") {
                options.time = std::strtof(v.c_str(), nullptr);
            } else if (std::sscanf(v.c_str(), "%dx%d", &options.width, &options.height) != 2 ||
                       options.width < 16 || options.height < 16 || options.width > 8192 ||
                       options.height > 8192) {
                std::fprintf(stderr, "--size: '%s' is not WxH with 16..8192 each\n%s", v.c_str(),
                             kUsage);
                return 2;
            }
        } else if (!arg.empty() && arg[0] != '-' && !options.model) {
            options.model = arg;
        } else {
            std::fprintf(stderr, "unknown argument '%s'\n%s", arg.c_str(), kUsage);
            return 2;
        }
    }
    return std::nullopt;
}

// The engine's program for one way of deforming (the contract's variant), or for vertices
// already deformed (variant empty).
struct EngineProgram {
    gl::ShaderProgram program;
    GLint model, view_projection, light, ground, eye, color, shadow;
};

Result<EngineProgram> build(const gl::Renderer& renderer, gl::Deformation deformation,
                            bool pre_deformed) {
    const gl::ContractVariant variant{deformation, renderer.ffd_path(), false};
    const char* define = pre_deformed                              ? "#define PRE_DEFORMED\n"
                         : deformation == gl::Deformation::lattice ? "#define DEFORM_LATTICE\n"
                         : deformation == gl::Deformation::direct  ? "#define DEFORM_DIRECT\n"
                         : deformation == gl::Deformation::blend   ? "#define DEFORM_BLEND\n"
                                                                   : "";
    const std::string header =
        "#version 330 core\n" + std::string(gl::contract_defines(renderer)) + define;
    std::vector<gl::ShaderSource> vertex = {{"engine header", header}};
    if (!pre_deformed) {
        for (const gl::ShaderSource& piece : gl::contract_sources(variant))
            vertex.push_back(piece);
    }
    vertex.push_back({"engine main", kVertexMain});
    const gl::ShaderSource fragment[] = {{"engine material", kFragment}};
    gl::ProgramSources sources;
    sources.vertex = vertex;
    sources.fragment = fragment;
    Result<gl::ShaderProgram> program = gl::ShaderProgram::build(
        renderer.gl(), format("engine %s", gl::to_string(deformation)), sources);
    if (!program) return program.status();
    // Once after linking: the contract's blocks and samplers at the engine's bindings.
    gl::bind_contract_resources(renderer.gl(), program->id(), {});
    const auto at = [&](const char* name) { return program->uniform(name); };
    const GLint model = at("engine_model"), view_projection = at("engine_view_projection"),
                light = at("engine_light"), ground = at("engine_ground"),
                eye = at("engine_eye_direction"), color = at("engine_color"),
                shadow = at("engine_shadow");
    return EngineProgram{
        std::move(program).value(), model, view_projection, light, ground, eye, color, shadow};
}

}  // namespace

int main(int argc, char** argv) {
    Options options;
    if (const std::optional<int> code = parse(argc, argv, options)) return *code;

    Result<offscreen::Context> context =
        offscreen::Context::create(offscreen::Backend::automatic, options.width, options.height);
    if (!context) return fail(context.status().message());
    // The renderer gives buffers, bindings and deform-once; this program never calls its draws.
    Result<gl::Renderer> renderer = gl::Renderer::create(context->get_proc_address());
    if (!renderer) return fail(renderer.status().message());

    Result<anim::Model> model = options.model ? gltf::import_file(*options.model)
                                              : procedural::build_creature(procedural::walker());
    if (!model) return fail(model.status().message());
    Result<character::CharacterAsset> built =
        offline::build_character(std::make_shared<const anim::Model>(std::move(model).value()));
    if (!built) return fail(built.status().message());
    Result<character::CharacterInstance> created = character::CharacterInstance::create(
        std::make_shared<const character::CharacterAsset>(std::move(built).value()));
    if (!created) return fail(created.status().message());
    character::CharacterInstance& instance = *created;
    if (!instance.asset().model().clips.empty()) {
        if (Status played = instance.animation().animator().play(0); !played)
            return fail(played.message());
    }
    if (Status updated = instance.update(options.time); !updated) return fail(updated.message());
    Result<gl::CharacterBuffers> buffers = gl::CharacterBuffers::create(*renderer, instance);
    if (!buffers) return fail(buffers.status().message());

    // One program per way of deforming (and one for pre-deformed vertices).
    std::vector<EngineProgram> programs;
    for (int k = 0; k <= gl::kDeformationCount; ++k) {
        Result<EngineProgram> program =
            build(*renderer, static_cast<gl::Deformation>(k % gl::kDeformationCount),
                  k == gl::kDeformationCount);
        if (!program) return fail(program.status().message());
        programs.push_back(std::move(program).value());
    }
    // Deform once: per lattice-bound primitive, its vertices written once for both passes.
    std::vector<std::optional<gl::DeformedVertices>> deformed(buffers->primitives().size());
    if (options.deform_once) {
        for (std::size_t i = 0; i < deformed.size(); ++i) {
            const gl::CharacterPrimitive& p = buffers->primitives()[i];
            if (p.skeleton_lattice < 0) continue;
            Result<gl::DeformedVertices> out = renderer->create_deformed(*p.mesh);
            if (!out) return fail(out.status().message());
            deformed[i].emplace(std::move(out).value());
            for (const gl::Deformation kind :
                 {gl::Deformation::lattice, gl::Deformation::direct, gl::Deformation::blend}) {
                Status status = renderer->deform(
                    *p.mesh, &buffers->deformer(static_cast<std::uint32_t>(p.skeleton_lattice)),
                    kind, p.vertices[static_cast<int>(kind)], *deformed[i]);
                if (!status) return fail(status.message());
            }
        }
    }

    // The camera and light: framed on the instance's bounds.
    const lattice::AabbF bounds = instance.bounds();
    const glm::vec3 center = 0.5f * (bounds.min + bounds.max);
    const float radius = 0.5f * glm::length(bounds.extent());
    const glm::vec3 eye_direction = glm::normalize(glm::vec3(0.8f, 0.45f, 1.0f));
    const glm::mat4 view_projection =
        glm::perspective(0.7f, float(options.width) / float(options.height), 0.1f * radius,
                         10.0f * radius) *
        glm::lookAt(center + 3.2f * radius * eye_direction, center, glm::vec3(0, 1, 0));
    const glm::vec3 light = glm::normalize(glm::vec3(-0.4f, 1.0f, 0.3f));

    const gl::GlFunctions& gl = renderer->gl();
    context->bind_framebuffer();
    gl.ClearColor(0.78f, 0.8f, 0.84f, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.Enable(GL_DEPTH_TEST);
    std::uint32_t draw_calls = 0;
    for (const bool shadow : {true, false}) {
        for (std::size_t i = 0; i < buffers->primitives().size(); ++i) {
            const gl::CharacterPrimitive& p = buffers->primitives()[i];
            const glm::vec4 color = p.material >= 0
                                        ? instance.asset()
                                              .model()
                                              .materials[static_cast<std::size_t>(p.material)]
                                              .base_color_factor
                                        : glm::vec4(0.8f, 0.6f, 0.4f, 1.0f);
            for (int k = 0; k < gl::kDeformationCount; ++k) {
                const auto kind = static_cast<gl::Deformation>(k);
                const std::span<const gl::IndexRange> ranges = p.mesh->draw_ranges(kind);
                if (ranges.empty()) continue;
                const EngineProgram& program =
                    programs[deformed[i] ? gl::kDeformationCount : std::size_t(k)];
                gl.UseProgram(program.program.id());
                if (!deformed[i] && kind != gl::Deformation::none) {
                    Status bound = renderer->bind_deformer(
                        buffers->deformer(static_cast<std::uint32_t>(p.skeleton_lattice)),
                        renderer->ffd_path(), program.program.id(), {});
                    if (!bound) return fail(bound.message());
                }
                gl.UniformMatrix4fv(program.model, 1, GL_FALSE, &p.node_matrix[0][0]);
                gl.UniformMatrix4fv(program.view_projection, 1, GL_FALSE, &view_projection[0][0]);
                gl.Uniform3f(program.light, light.x, light.y, light.z);
                gl.Uniform1f(program.ground, bounds.min.y);
                gl.Uniform3f(program.eye, eye_direction.x, eye_direction.y, eye_direction.z);
                gl.Uniform4f(program.color, color.r, color.g, color.b, color.a);
                gl.Uniform1i(program.shadow, shadow ? 1 : 0);
                gl.BindVertexArray(deformed[i] ? deformed[i]->vertex_array()
                                               : p.mesh->vertex_array());
                for (const gl::IndexRange& range : ranges) {
                    gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(range.count),
                                    GL_UNSIGNED_INT,
                                    reinterpret_cast<const void*>(std::uintptr_t(range.first) * 4));
                    ++draw_calls;
                }
            }
        }
    }
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    gl.Finish();
    if (Status written = demo::write_png(options.out, context->read_pixels()); !written)
        return fail(written.message());
    std::printf("engine draw: %zu primitive(s), %u draw calls in 2 passes (shadow, colour), %s\n",
                buffers->primitives().size(), draw_calls,
                options.deform_once ? "vertices deformed once (Renderer::deform)"
                                    : "deformed in each pass by the contract");
    std::printf("GL: %s; FFD path: %s; wrote %s\n", renderer->gl_description().c_str(),
                gl::to_string(renderer->ffd_path()), options.out.c_str());
    return 0;
}
