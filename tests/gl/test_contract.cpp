// The shader contract as an engine uses it: every function compiled into a minimal vertex
// shader of this test's own (its own attribute names, outputs and main(); the library's
// programs are not involved), fed from buffers and control-point storage this test builds with
// raw GL in the documented layouts, read back with transform feedback and checked against the
// CPU reference in double precision. Then every variant compiled to SPIR-V for Vulkan (and
// validated as OpenGL GLSL) with glslangValidator.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <latticeskin/gl/program.h>
#include <latticeskin/gl/shader_contract.h>

#include "gl_test_support.h"

using namespace latticeskin;
using namespace latticeskin::test;

namespace {

constexpr gl::LatticeShape kShape{7, 6, 5};
constexpr std::uint32_t kJoints = 24;
constexpr std::uint32_t kVertices = 2000;

// The test's own vertex data: the embedding, a skin and a blend weight per vertex.
struct Inputs {
    EmbeddedVertices vertices;
    std::vector<std::uint32_t> packed_cells;  // the documented cell encoding
    std::vector<glm::u16vec4> joints;
    std::vector<glm::vec4> weights;
    std::vector<float> blend;
    std::vector<glm::mat4> joint_matrices;
};

Inputs make_inputs(const TestLattice& lattice) {
    Inputs in;
    in.vertices = embed_random_vertices(lattice, kVertices, 21, 9);
    std::mt19937 random(4);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const auto cx = static_cast<std::uint32_t>(kShape.nx - 3);
    const auto cy = static_cast<std::uint32_t>(kShape.ny - 3);
    for (std::size_t v = 0; v < kVertices; ++v) {
        const std::uint32_t cell = in.vertices.cells[v];
        in.packed_cells.push_back(cell == gl::kOutsideLattice
                                      ? 0x80000000u
                                      : (cell % cx) | ((cell / cx) % cy) << 10 |
                                            (cell / (cx * cy)) << 20);
        glm::u16vec4 joint;
        glm::vec4 weight;
        for (int k = 0; k < 4; ++k) {
            joint[k] = static_cast<std::uint16_t>(random() % kJoints);
            weight[k] = 0.05f + unit(random);
        }
        in.joints.push_back(joint);
        in.weights.push_back(weight / (weight.x + weight.y + weight.z + weight.w));
        in.blend.push_back(v % 3 == 0 ? 0.0f : v % 3 == 1 ? 1.0f : unit(random));
    }
    for (std::uint32_t j = 0; j < kJoints; ++j) {
        const glm::vec3 axis = glm::normalize(glm::vec3(unit(random), unit(random), 1.0f));
        const float angle = 2.0f * unit(random), c = std::cos(angle), s = std::sin(angle);
        const glm::mat3 k(0, axis.z, -axis.y, -axis.z, 0, axis.x, axis.y, -axis.x, 0);
        glm::mat4 m(glm::mat3(1.0f) + s * k + (1 - c) * k * k);
        m[3] = glm::vec4(unit(random) - 0.5f, unit(random), unit(random) - 0.5f, 1.0f);
        in.joint_matrices.push_back(m);
    }
    return in;
}

// A GL name deleted on scope exit (move-only).
struct Name {
    const gl::GlFunctions* gl;
    GLuint id = 0;
    void (*destroy)(const gl::GlFunctions&, GLuint);
    Name(const gl::GlFunctions* g, GLuint name, void (*d)(const gl::GlFunctions&, GLuint))
        : gl(g), id(name), destroy(d) {}
    Name(Name&& other) noexcept
        : gl(other.gl), id(std::exchange(other.id, 0)), destroy(other.destroy) {}
    Name(const Name&) = delete;
    Name& operator=(const Name&) = delete;
    Name& operator=(Name&&) = delete;
    ~Name() {
        if (id != 0) destroy(*gl, id);
    }
};
Name buffer(const gl::GlFunctions& gl, GLenum target, const void* data, std::size_t bytes) {
    Name name{&gl, 0, [](const gl::GlFunctions& g, GLuint id) { g.DeleteBuffers(1, &id); }};
    gl.GenBuffers(1, &name.id);
    gl.BindBuffer(target, name.id);
    gl.BufferData(target, static_cast<GLsizeiptr>(bytes), data, GL_STATIC_DRAW);
    return name;
}
Name texture(const gl::GlFunctions& gl) {
    Name name{&gl, 0, [](const gl::GlFunctions& g, GLuint id) { g.DeleteTextures(1, &id); }};
    gl.GenTextures(1, &name.id);
    return name;
}

// The user shader's header and main() for a variant: its own inputs at the documented
// locations, its own outputs.
std::string user_main(const gl::ContractVariant& variant) {
    std::string main =
        "layout(location = 0) in vec3 rest_position;\n"
        "layout(location = 1) in vec3 rest_normal;\n"
        "layout(location = 2) in vec3 lattice_normal;\n"
        "layout(location = 4) in uint cell;\n"
        "layout(location = 5) in vec3 stu;\n"
        "layout(location = 6) in uvec4 joints;\n"
        "layout(location = 7) in vec4 weights;\n"
        "layout(location = 8) in float blend;\n"
        "out vec3 deformed_position;\n"
        "out vec3 deformed_normal;\n"
        "void main() {\n";
    if (variant.instanced) main += "    ls_select_instance(gl_InstanceID);\n";
    switch (variant.deformation) {
        case gl::Deformation::lattice:
            main +=
                "    deformed_position = ls_ffd(cell, stu, rest_position, lattice_normal,\n"
                "                               deformed_normal);\n"
                "    deformed_position -= ls_ffd_position(cell, stu, rest_position) * 0.0;\n";
            break;
        case gl::Deformation::direct:
            main +=
                "    deformed_position = ls_skin(joints, weights, rest_position, rest_normal,\n"
                "                                deformed_normal);\n"
                "    deformed_position -= ls_skin_position(joints, weights, rest_position)"
                " * 0.0;\n";
            break;
        default:
            main +=
                "    deformed_position = ls_blend(cell, stu, rest_position, lattice_normal,\n"
                "        rest_normal, joints, weights, blend, deformed_normal);\n"
                "    deformed_position -= ls_blend_position(cell, stu, rest_position, joints,\n"
                "        weights, blend) * 0.0;\n";
            break;
    }
    return main + "    gl_Position = vec4(deformed_position, 1.0);\n}\n";
}

struct Readback {
    std::vector<glm::vec3> positions, normals;  // per instance, then per vertex
};

// The user program run over every vertex (and `instances` instances), both outputs captured.
Readback run_user_shader(GlFixture& f, const gl::ContractVariant& variant, const Inputs& in,
                         int instances = 1) {
    const gl::GlFunctions& gl = f.renderer.gl();
    const latticeskin::String header = "#version 330 core\n" + gl::contract_defines(f.renderer);
    const std::string main = user_main(variant);
    std::vector<gl::ShaderSource> pieces = {{"test header", header}};
    for (const gl::ShaderSource& piece : gl::contract_sources(variant))
        pieces.push_back(piece);
    pieces.push_back({"test main", main});
    const char* const varyings[] = {"deformed_position", "deformed_normal"};
    gl::ProgramSources sources;
    sources.vertex = pieces;
    sources.feedback_varyings = varyings;
    Result<gl::ShaderProgram> program = gl::ShaderProgram::build(gl, "test user", sources);
    REQUIRE_MESSAGE(program.ok(), program.status().message());
    gl::bind_contract_resources(gl, program->id(), {});  // bindings 0/1, units 0/1/2

    GLuint vertex_array = 0;
    gl.GenVertexArrays(1, &vertex_array);
    gl.BindVertexArray(vertex_array);
    std::vector<Name> streams;
    const EmbeddedVertices& v = in.vertices;
    const auto stream = [&](GLuint location, const void* data, std::size_t bytes, GLint components,
                            GLenum type, bool integer) {
        streams.push_back(buffer(gl, GL_ARRAY_BUFFER, data, bytes));
        if (integer) {
            gl.VertexAttribIPointer(location, components, type, 0, nullptr);
        } else {
            gl.VertexAttribPointer(location, components, type, GL_FALSE, 0, nullptr);
        }
        gl.EnableVertexAttribArray(location);
    };
    stream(0, v.positions.data(), kVertices * 12, 3, GL_FLOAT, false);
    stream(1, v.normals.data(), kVertices * 12, 3, GL_FLOAT, false);
    // Outside vertices carry their rest normal in the lattice normal (lattice.glsl).
    std::vector<glm::vec3> lattice_normals = v.lattice_normals;
    for (std::size_t i = 0; i < kVertices; ++i)
        if (v.cells[i] == gl::kOutsideLattice) lattice_normals[i] = v.normals[i];
    stream(2, lattice_normals.data(), kVertices * 12, 3, GL_FLOAT, false);
    stream(4, in.packed_cells.data(), kVertices * 4, 1, GL_UNSIGNED_INT, true);
    stream(5, v.stu.data(), kVertices * 12, 3, GL_FLOAT, false);
    stream(6, in.joints.data(), kVertices * 8, 4, GL_UNSIGNED_SHORT, true);
    stream(7, in.weights.data(), kVertices * 16, 4, GL_FLOAT, false);
    stream(8, in.blend.data(), kVertices * 4, 1, GL_FLOAT, false);
    gl.UseProgram(program->id());
    const GLint size = gl.GetUniformLocation(program->id(), gl::kLatticeSizeUniform);
    if (size >= 0) gl.Uniform3i(size, kShape.nx, kShape.ny, kShape.nz);
    const GLint joint_count = gl.GetUniformLocation(program->id(), gl::kInstanceJointCountUniform);
    if (joint_count >= 0) gl.Uniform1i(joint_count, static_cast<GLint>(kJoints));

    const std::size_t bytes = std::size_t(instances) * kVertices * 24;
    Name feedback = buffer(gl, GL_TRANSFORM_FEEDBACK_BUFFER, nullptr, bytes);
    gl.BindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, feedback.id);
    gl.Enable(GL_RASTERIZER_DISCARD);
    gl.BeginTransformFeedback(GL_POINTS);
    if (instances == 1) {
        gl.DrawArrays(GL_POINTS, 0, kVertices);
    } else {
        const auto draw = reinterpret_cast<PFNGLDRAWARRAYSINSTANCEDPROC>(
            f.context.get_proc_address()("glDrawArraysInstanced"));
        REQUIRE(reinterpret_cast<const void*>(draw) != nullptr);
        draw(GL_POINTS, 0, kVertices, instances);
    }
    gl.EndTransformFeedback();
    gl.Disable(GL_RASTERIZER_DISCARD);
    std::vector<float> floats(bytes / 4);
    gl.GetBufferSubData(GL_TRANSFORM_FEEDBACK_BUFFER, 0, static_cast<GLsizeiptr>(bytes),
                        floats.data());
    Readback out;
    for (std::size_t i = 0; i < floats.size(); i += 6) {
        out.positions.emplace_back(floats[i], floats[i + 1], floats[i + 2]);
        out.normals.emplace_back(floats[i + 3], floats[i + 4], floats[i + 5]);
    }
    gl.BindVertexArray(0);
    gl.DeleteVertexArrays(1, &vertex_array);
    CHECK(gl_error(gl) == GL_NO_ERROR);
    return out;
}

// The deformer-independent storage of `points` in one path's documented layout, bound where
// ContractBindings{} says (block binding 0, unit 0).
std::vector<Name> bind_storage(const gl::GlFunctions& gl, gl::FfdPath path,
                               const std::vector<glm::vec3>& points, std::uint32_t capacity) {
    std::vector<glm::vec4> texels;
    for (const glm::vec3& p : points)
        texels.emplace_back(p, 0.0f);
    std::vector<Name> names;
    switch (path) {
        case gl::FfdPath::uniform: {
            texels.resize(capacity, glm::vec4(0.0f));  // the whole declared block
            names.push_back(buffer(gl, GL_UNIFORM_BUFFER, texels.data(), texels.size() * 16));
            gl.BindBufferBase(GL_UNIFORM_BUFFER, 0, names.back().id);
            break;
        }
        case gl::FfdPath::buffer: {
            // Rows: per point its xyz and the next three points' (the last one repeated).
            std::vector<float> rows;
            for (std::size_t i = 0; i < points.size(); ++i) {
                for (std::size_t k = 0; k < 4; ++k) {
                    const glm::vec3& p = points[std::min(i + k, points.size() - 1)];
                    rows.insert(rows.end(), {p.x, p.y, p.z});
                }
            }
            names.push_back(buffer(gl, GL_TEXTURE_BUFFER, rows.data(), rows.size() * 4));
            names.push_back(texture(gl));
            gl.ActiveTexture(GL_TEXTURE0);
            gl.BindTexture(GL_TEXTURE_BUFFER, names.back().id);
            gl.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, names.front().id);
            break;
        }
        case gl::FfdPath::texture: {
            names.push_back(texture(gl));
            gl.ActiveTexture(GL_TEXTURE0);
            gl.BindTexture(GL_TEXTURE_3D, names.back().id);
            gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
            gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
            for (const GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
                gl.TexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
            gl.TexImage3D(GL_TEXTURE_3D, 0, GL_RGBA32F, kShape.nx, kShape.ny, kShape.nz, 0, GL_RGBA,
                          GL_FLOAT, texels.data());
            break;
        }
    }
    return names;
}

Name bind_joints(const gl::GlFunctions& gl, const std::vector<glm::mat4>& joints,
                 std::uint32_t capacity) {
    std::vector<glm::mat4> block = joints;
    block.resize(capacity, glm::mat4(1.0f));
    Name name = buffer(gl, GL_UNIFORM_BUFFER, block.data(), block.size() * 64);
    gl.BindBufferBase(GL_UNIFORM_BUFFER, 1, name.id);
    return name;
}

struct Expected {
    std::vector<glm::dvec3> positions, normals;
};

Expected expected(const Inputs& in, gl::Deformation deformation) {
    Expected e;
    const EmbeddedVertices& v = in.vertices;
    for (std::size_t i = 0; i < kVertices; ++i) {
        const glm::dvec3 skinned =
            skin_position(in.joint_matrices, in.joints[i], in.weights[i], v.positions[i]);
        const glm::dvec3 skinned_normal =
            skin_normal(in.joint_matrices, in.joints[i], in.weights[i], v.normals[i]);
        const double b = deformation == gl::Deformation::lattice  ? 0.0
                         : deformation == gl::Deformation::direct ? 1.0
                                                                  : double(in.blend[i]);
        e.positions.push_back((1 - b) * v.expected_positions[i] + b * skinned);
        e.normals.push_back(glm::normalize((1 - b) * v.expected_normals[i] + b * skinned_normal));
    }
    return e;
}

struct Errors {
    double position = 0;  // fraction of the diagonal
    double normal = 0;    // per component of unit normals
};

Errors compare(const Expected& e, const Readback& r, std::size_t first = 0) {
    const double scale = diagonal(e.positions);
    Errors errors;
    for (std::size_t i = 0; i < kVertices; ++i) {
        for (int c = 0; c < 3; ++c) {
            errors.position = std::max(
                errors.position, std::abs(r.positions[first + i][c] - e.positions[i][c]) / scale);
            errors.normal =
                std::max(errors.normal, std::abs(r.normals[first + i][c] - e.normals[i][c]));
        }
    }
    return errors;
}

const char* deformation_name(gl::Deformation deformation) {
    return gl::to_string(deformation);
}

}  // namespace

TEST_CASE("each storage path's contract functions, in a user's own shader, match the CPU") {
    const TestLattice lattice = make_lattice(kShape);
    const Inputs in = make_inputs(lattice);
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const Result<gl::PathCheck> check = f.renderer.check_paths();
    REQUIRE(check.ok());
    const gl::GlFunctions& gl = f.renderer.gl();
    for (int p = 0; p < gl::kFfdPathCount; ++p) {
        const auto path = static_cast<gl::FfdPath>(p);
        // The 3-D texture's precision is its filter's (fp32 on llvmpipe, ~8-bit weights on most
        // GPUs): held to the parity bound where check_paths found it eligible.
        const double bound = path != gl::FfdPath::texture || check->texture_eligible ? 1e-5 : 2e-3;
        const std::vector<Name> storage =
            bind_storage(gl, path, to_float(lattice.deformed), f.renderer.uniform_capacity());
        const Name joints = bind_joints(gl, in.joint_matrices, f.renderer.joint_capacity());
        for (const gl::Deformation deformation :
             {gl::Deformation::lattice, gl::Deformation::direct, gl::Deformation::blend}) {
            if (deformation == gl::Deformation::direct && p > 0) continue;  // reads no lattice
            CAPTURE(gl::to_string(path));
            CAPTURE(deformation_name(deformation));
            const Readback r = run_user_shader(f, {deformation, path, false}, in);
            const Errors errors = compare(expected(in, deformation), r);
            MESSAGE(std::string(gl::to_string(path)), " storage, ",
                    std::string(deformation_name(deformation)), ": position error ",
                    errors.position, " of the diagonal, normal error ", errors.normal);
            CHECK(errors.position <= bound);
            CHECK(errors.normal <= bound);
        }
    }
}

TEST_CASE("the packed instance storage, in a user's instanced shader, is within its stated bound") {
    const TestLattice lattice = make_lattice(kShape);
    const Inputs in = make_inputs(lattice);
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const gl::GlFunctions& gl = f.renderer.gl();
    // Two instances: the lattice as it is, and moved by (3, -2, 1) with its skin likewise.
    const int instances = 2;
    const glm::vec3 offset(3.0f, -2.0f, 1.0f);
    const std::size_t n = lattice.deformed.size();
    std::vector<std::uint16_t> quantised;
    std::vector<glm::vec4> frames, joint_rows;
    std::vector<glm::dvec3> bounds;  // per instance, the stated error bound per axis
    for (int k = 0; k < instances; ++k) {
        glm::vec3 low(1e30f), high(-1e30f);
        for (const glm::dvec3& p : lattice.deformed) {
            low = glm::min(low, glm::vec3(p) + float(k) * offset);
            high = glm::max(high, glm::vec3(p) + float(k) * offset);
        }
        const glm::vec3 scale = high - low;
        frames.emplace_back(low, 0.0f);
        frames.emplace_back(scale, 0.0f);
        bounds.push_back(glm::dvec3(scale) / 131070.0);
        for (const glm::dvec3& p : lattice.deformed) {
            const glm::vec3 unit = (glm::vec3(p) + float(k) * offset - low) / scale;
            for (int c = 0; c < 3; ++c)
                quantised.push_back(static_cast<std::uint16_t>(std::lround(unit[c] * 65535.0f)));
            quantised.push_back(0);
        }
        for (glm::mat4 m : in.joint_matrices) {
            m[3] += glm::vec4(float(k) * offset, 0.0f);
            const glm::mat4 rows = glm::transpose(m);
            joint_rows.insert(joint_rows.end(), {rows[0], rows[1], rows[2]});
        }
    }
    REQUIRE(quantised.size() == std::size_t(instances) * n * 4);
    const Name points = buffer(gl, GL_TEXTURE_BUFFER, quantised.data(), quantised.size() * 2);
    const Name frame_buffer = buffer(gl, GL_TEXTURE_BUFFER, frames.data(), frames.size() * 16);
    const Name joint_buffer =
        buffer(gl, GL_TEXTURE_BUFFER, joint_rows.data(), joint_rows.size() * 16);
    const Name textures[3] = {texture(gl), texture(gl), texture(gl)};
    const GLuint sources[3] = {points.id, frame_buffer.id, joint_buffer.id};
    const GLenum formats[3] = {GL_RGBA16, GL_RGBA32F, GL_RGBA32F};
    for (int unit = 0; unit < 3; ++unit) {
        gl.ActiveTexture(GL_TEXTURE0 + unit);
        gl.BindTexture(GL_TEXTURE_BUFFER, textures[unit].id);
        gl.TexBuffer(GL_TEXTURE_BUFFER, formats[unit], sources[unit]);
    }
    for (const gl::Deformation deformation :
         {gl::Deformation::lattice, gl::Deformation::direct, gl::Deformation::blend}) {
        CAPTURE(deformation_name(deformation));
        const Readback r =
            run_user_shader(f, {deformation, gl::FfdPath::uniform, true}, in, instances);
        const Expected base = expected(in, deformation);
        for (int k = 0; k < instances; ++k) {
            double position_error = 0, normal_error = 0, allowed = 0;
            for (std::size_t i = 0; i < kVertices; ++i) {
                const double b = deformation == gl::Deformation::lattice  ? 0.0
                                 : deformation == gl::Deformation::direct ? 1.0
                                                                          : double(in.blend[i]);
                // The offset moves what deforms; a vertex outside the lattice keeps its rest
                // position in the lattice part.
                const bool inside = in.vertices.cells[i] != gl::kOutsideLattice;
                const glm::dvec3 target =
                    base.positions[i] + double(k) * (inside ? 1.0 : b) * glm::dvec3(offset);
                const glm::dvec3 difference =
                    glm::abs(glm::dvec3(r.positions[std::size_t(k) * kVertices + i]) - target);
                // The quantisation bound applies to the lattice part, weighted by (1 - b).
                const glm::dvec3 limit = (1.0 - b) * bounds[std::size_t(k)] + glm::dvec3(1e-5);
                for (int c = 0; c < 3; ++c) {
                    position_error = std::max(position_error, difference[c]);
                    allowed = std::max(allowed, limit[c]);
                    CHECK(difference[c] <= limit[c]);
                }
                for (int c = 0; c < 3; ++c) {
                    normal_error =
                        std::max(normal_error,
                                 std::abs(double(r.normals[std::size_t(k) * kVertices + i][c]) -
                                          base.normals[i][c]));
                }
            }
            MESSAGE(std::string(deformation_name(deformation)), ", instance ", k,
                    ": largest position error ", position_error, " (bound ", allowed,
                    "), normal error ", normal_error);
            CHECK(normal_error <= 1e-3);
        }
    }
}

TEST_CASE("every contract variant compiles to SPIR-V for Vulkan and validates as OpenGL GLSL") {
    const std::string tool = LATTICESKIN_GLSLANG_VALIDATOR;
    const bool found = !tool.empty() && std::filesystem::exists(tool);
    REQUIRE_MESSAGE(found,
                    "glslangValidator not found (Debian glslang-tools; scripts/install-deps)");
    const std::filesystem::path folder = std::filesystem::temp_directory_path() /
                                         ("latticeskin-contract-" + std::to_string(getpid()));
    std::filesystem::create_directories(folder);
    int variants = 0;
    for (const bool instanced : {false, true}) {
        for (const gl::Deformation deformation :
             {gl::Deformation::lattice, gl::Deformation::direct, gl::Deformation::blend}) {
            for (int p = 0; p < (instanced ? 1 : gl::kFfdPathCount); ++p) {
                const gl::ContractVariant variant{deformation, static_cast<gl::FfdPath>(p),
                                                  instanced};
                if (!instanced && deformation == gl::Deformation::direct && p > 0) continue;
                std::string pieces;
                for (const gl::ContractFile file : gl::contract_files(variant))
                    pieces += gl::contract_source(file);
                const std::string capacities =
                    "#define LS_CONTROL_POINT_CAPACITY 4096\n#define LS_JOINT_CAPACITY 1024\n";
                // Vulkan: every resource in a set and binding, the loose uniforms in a push
                // constant block, outputs at locations.
                const std::string vulkan =
                    "#version 450\n" + capacities +
                    "layout(push_constant) uniform Push { ivec4 lattice_size; int joints; } pc;\n"
                    "#define LS_LATTICE_SIZE pc.lattice_size.xyz\n"
                    "#define LS_INSTANCE_JOINT_COUNT pc.joints\n"
                    "#define LS_CONTROL_POINTS_LAYOUT layout(std140, set = 0, binding = 0)\n"
                    "#define LS_JOINTS_LAYOUT layout(std140, set = 0, binding = 1)\n"
                    "#define LS_CONTROL_POINT_BUFFER_LAYOUT layout(set = 0, binding = 2)\n"
                    "#define LS_CONTROL_POINT_TEXTURE_LAYOUT layout(set = 0, binding = 3)\n"
                    "#define LS_PACKED_CONTROL_POINTS_LAYOUT layout(set = 0, binding = 4)\n"
                    "#define LS_INSTANCE_FRAMES_LAYOUT layout(set = 0, binding = 5)\n"
                    "#define LS_INSTANCE_JOINTS_LAYOUT layout(set = 0, binding = 6)\n" +
                    pieces +
                    "layout(location = 0) in vec3 rest_position;\n"
                    "layout(location = 1) in vec3 rest_normal;\n"
                    "layout(location = 2) in vec3 lattice_normal;\n"
                    "layout(location = 4) in uint cell;\n"
                    "layout(location = 5) in vec3 stu;\n"
                    "layout(location = 6) in uvec4 joints;\n"
                    "layout(location = 7) in vec4 weights;\n"
                    "layout(location = 8) in float blend;\n"
                    "layout(location = 0) out vec3 normal_out;\n"
                    "void main() {\n" +
                    (instanced ? "    ls_select_instance(gl_InstanceIndex);\n" : "") +
                    (deformation == gl::Deformation::lattice
                         ? "    vec3 p = ls_ffd(cell, stu, rest_position, lattice_normal, "
                           "normal_out);\n"
                     : deformation == gl::Deformation::direct
                         ? "    vec3 p = ls_skin(joints, weights, rest_position, "
                           "rest_normal, normal_out);\n"
                         : "    vec3 p = ls_blend(cell, stu, rest_position, "
                           "lattice_normal, rest_normal, joints, weights, blend, "
                           "normal_out);\n") +
                    "    gl_Position = vec4(p, 1.0);\n}\n";
                // OpenGL: the contract as an engine pastes it, with its default declarations.
                const std::string opengl =
                    "#version 330 core\n" + capacities + pieces + user_main(variant);
                const std::string name =
                    format("%s_%s%s", gl::to_string(deformation), gl::to_string(variant.path),
                           instanced ? "_instanced" : "");
                for (const bool for_vulkan : {true, false}) {
                    const std::filesystem::path source =
                        folder / (name + (for_vulkan ? "_vk.vert" : "_gl.vert"));
                    std::ofstream(source) << (for_vulkan ? vulkan : opengl);
                    const std::filesystem::path spirv = folder / (name + ".spv");
                    const std::filesystem::path log = folder / (name + ".log");
                    const std::string command =
                        tool + (for_vulkan ? " -V -o " + spirv.string() : "") + " " +
                        source.string() + " > " + log.string() + " 2>&1";
                    const int status = std::system(command.c_str());
                    std::ifstream file(log);
                    const std::string output(std::istreambuf_iterator<char>(file), {});
                    CAPTURE(name);
                    CAPTURE(for_vulkan);
                    const bool compiled = WIFEXITED(status) && WEXITSTATUS(status) == 0;
                    CHECK_MESSAGE(compiled, output);
                    if (for_vulkan) CHECK(std::filesystem::file_size(spirv) > 0);
                }
                ++variants;
            }
        }
    }
    CHECK(variants == 3 + 1 + 3 + 3);  // lattice and blend per path, direct, instanced
    std::filesystem::remove_all(folder);
}
