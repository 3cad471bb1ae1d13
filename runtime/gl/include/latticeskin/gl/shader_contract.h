// The shader contract: the GLSL functions an engine calls from its own vertex (or compute)
// shader to deform latticeskin's vertices, so that it keeps its own materials, passes and
// fragment stages and takes only buffers and control points from the library.
//
// The pieces are the files of share/latticeskin/shaders/ (installed with the package; the
// CMake package sets LATTICESKIN_SHADER_DIR), compiled into the library too: contract_source()
// returns a file's text. Each piece documents its inputs; in short:
//   lattice.glsl     conventions, the vertex inputs of the embedding, uniform ls_lattice_size
//   ffd_uniform.glsl control points in block LatticeskinControlPoints (std140 vec4[capacity])
//   ffd_buffer.glsl  control points in samplerBuffer ls_control_point_buffer (GL_RGBA32F)
//   ffd_texture.glsl control points in sampler3D ls_control_point_texture (GL_RGBA32F, linear)
//   ffd_packed.glsl  an InstanceBatch's quantised points (samplerBuffers, one per batch)
//   ffd_exact.glsl   Eq. 1 from 64 reads (with the uniform, buffer and packed storage)
//   ffd.glsl         ls_ffd_position(cell, stu, rest_position)
//                    ls_ffd(cell, stu, rest_position, lattice_normal, out normal)
//   skin.glsl        ls_skin_position(joints, weights, position)
//                    ls_skin(joints, weights, position, normal, out normal); block
//                    LatticeskinJoints (std140 mat4[capacity])
//   skin_packed.glsl the same for an InstanceBatch (samplerBuffer ls_instance_joints)
//   blend.glsl       ls_blend_position(cell, stu, rest_position, joints, weights, blend)
//                    ls_blend(cell, stu, rest_position, lattice_normal, normal, joints,
//                             weights, blend, out normal)
//   instances.glsl   ls_select_instance(instance), first in every instanced variant
// The vertex inputs are MeshBuffers' streams (see mesh_buffers.h for their formats; its
// vertex array binds them at the locations the pieces document). Outputs are in model space.
//
// An engine's vertex shader is: its #version (330 core or newer), contract_defines(), the
// pieces contract_sources() lists for the variant, then its own code. After linking it calls
// bind_contract_resources() once, and per draw Renderer::bind_deformer() (or
// Renderer::bind_batch() for the instanced variants). Nothing in the pieces is tied to OpenGL: each
// resource's layout qualifier is a macro (LS_*_LAYOUT) and the loose uniforms can be redirected
// (LS_LATTICE_SIZE, LS_INSTANCE_JOINT_COUNT), so they also compile as Vulkan GLSL (tests/gl checks
// both with glslangValidator).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "latticeskin/common/memory.h"
#include "latticeskin/gl/functions.h"
#include "latticeskin/gl/mesh_buffers.h"
#include "latticeskin/gl/program.h"
#include "latticeskin/gl/renderer.h"

namespace latticeskin::gl {

enum class ContractFile : std::uint8_t {
    instances,
    lattice,
    ffd_uniform,
    ffd_buffer,
    ffd_texture,
    ffd_packed,
    ffd_exact,
    ffd,
    skin,
    skin_packed,
    blend,
};
inline constexpr int kContractFileCount = 11;

const char* contract_file_name(ContractFile file);  // "lattice.glsl", ...
std::string_view contract_source(ContractFile file);

// A deformation program's variant: what it deforms by and where it reads control points.
struct ContractVariant {
    Deformation deformation = Deformation::lattice;
    FfdPath path = FfdPath::uniform;  // ignored by direct skinning and by instanced variants
    bool instanced = false;           // an InstanceBatch's packed storage
};

// The pieces of a variant, in order (empty for Deformation::none).
Vector<ContractFile> contract_files(const ContractVariant& variant);
// The same as named sources for ShaderProgram::build (names are the file names).
Vector<ShaderSource> contract_sources(const ContractVariant& variant);

// "#define LS_CONTROL_POINT_CAPACITY <n>\n#define LS_JOINT_CAPACITY <m>\n", with the sizes the
// renderer's buffers have (Renderer::uniform_capacity() and joint_capacity()).
String contract_defines(const Renderer& renderer);

// The names the pieces declare, for an engine's own lookups.
inline constexpr const char* kControlPointBlock = "LatticeskinControlPoints";
inline constexpr const char* kJointBlock = "LatticeskinJoints";
inline constexpr const char* kControlPointBufferSampler = "ls_control_point_buffer";
inline constexpr const char* kControlPointTextureSampler = "ls_control_point_texture";
inline constexpr const char* kPackedControlPointSampler = "ls_packed_control_points";
inline constexpr const char* kInstanceFrameSampler = "ls_instance_frames";
inline constexpr const char* kInstanceJointSampler = "ls_instance_joints";
inline constexpr const char* kLatticeSizeUniform = "ls_lattice_size";
inline constexpr const char* kInstanceJointCountUniform = "ls_instance_joint_count";

// Points a linked program's contract blocks and samplers at `bindings` (the ones it declares;
// the others are ignored). Changes the current program to `program`.
void bind_contract_resources(const GlFunctions& gl, GLuint program,
                             const ContractBindings& bindings);

}  // namespace latticeskin::gl
