// The renderer's programs: which embedded shader pieces make each variant, built on first use.
#pragma once

#include <cstdint>
#include <string>

#include "latticeskin/gl/program.h"
#include "latticeskin/gl/renderer.h"

namespace latticeskin::gl {

enum class VertexStage : std::uint8_t { passthrough, lattice, direct, blend, cage };
inline constexpr int kVertexStageCount = 5;

// lit: positions, normals and uvs for the lit fragment shader (transform feedback captures
// v_position and v_normal); positions: positions only, one flat colour (captures v_position).
enum class Outputs : std::uint8_t { lit, positions };

struct ProgramKey {
    VertexStage stage;
    FfdPath path;  // ignored by the stages that read no control points, and when instanced
    Outputs outputs;
    bool instanced = false;  // an InstanceBatch's packed storage (lattice, direct and blend)
};

inline bool reads_control_points(VertexStage stage) {
    return stage == VertexStage::lattice || stage == VertexStage::blend ||
           stage == VertexStage::cage;
}

inline constexpr int kProgramSlots = kVertexStageCount * kFfdPathCount * 2 * 2;
int program_slot(const ProgramKey& key);

struct Capacities {
    std::uint32_t control_points = 0;  // LS_CONTROL_POINT_CAPACITY of the uniform block
    std::uint32_t joints = 0;          // LS_JOINT_CAPACITY
};

// contract_defines() for these capacities.
String capacity_defines(const Capacities& capacities);

// A built program and the locations of the uniforms the renderer sets per draw.
struct RendererProgram {
    ShaderProgram program;
    GLint model_view_projection = -1;
    GLint normal_matrix = -1;
    GLint light_direction = -1;
    GLint base_color = -1;
    GLint color = -1;
    GLint base_color_texcoord = -1;
    GLint vertex_colors = -1;
    GLint emissive = -1;
    GLint emissive_texcoord = -1;
    GLint alpha_mode = -1;
    GLint alpha_cutoff = -1;
};

// Builds a variant from the shader contract (shader_contract.h) and the renderer's own main()
// pieces, and binds its blocks and samplers to `bindings` and the base colour and emissive
// textures to `base_color_unit` and `emissive_unit` (changes the current program: call under a
// StateGuard).
Result<RendererProgram> build_program(const GlFunctions& gl, const ProgramKey& key,
                                      const Capacities& capacities,
                                      const ContractBindings& bindings, GLuint base_color_unit,
                                      GLuint emissive_unit);

}  // namespace latticeskin::gl
