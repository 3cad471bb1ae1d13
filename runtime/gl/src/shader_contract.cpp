#include "latticeskin/gl/shader_contract.h"
#include "latticeskin/common/memory.h"

#include "programs.h"
#include "shader_sources.h"

namespace latticeskin::gl {

namespace src = shader_sources;

const char* contract_file_name(ContractFile file) {
    switch (file) {
        case ContractFile::instances: return "instances.glsl";
        case ContractFile::lattice: return "lattice.glsl";
        case ContractFile::ffd_uniform: return "ffd_uniform.glsl";
        case ContractFile::ffd_buffer: return "ffd_buffer.glsl";
        case ContractFile::ffd_texture: return "ffd_texture.glsl";
        case ContractFile::ffd_packed: return "ffd_packed.glsl";
        case ContractFile::ffd_exact: return "ffd_exact.glsl";
        case ContractFile::ffd: return "ffd.glsl";
        case ContractFile::skin: return "skin.glsl";
        case ContractFile::skin_packed: return "skin_packed.glsl";
        case ContractFile::blend: return "blend.glsl";
    }
    return "?";
}

std::string_view contract_source(ContractFile file) {
    switch (file) {
        case ContractFile::instances: return src::instances_glsl;
        case ContractFile::lattice: return src::lattice_glsl;
        case ContractFile::ffd_uniform: return src::ffd_uniform_glsl;
        case ContractFile::ffd_buffer: return src::ffd_buffer_glsl;
        case ContractFile::ffd_texture: return src::ffd_texture_glsl;
        case ContractFile::ffd_packed: return src::ffd_packed_glsl;
        case ContractFile::ffd_exact: return src::ffd_exact_glsl;
        case ContractFile::ffd: return src::ffd_glsl;
        case ContractFile::skin: return src::skin_glsl;
        case ContractFile::skin_packed: return src::skin_packed_glsl;
        case ContractFile::blend: return src::blend_glsl;
    }
    return {};
}

Vector<ContractFile> contract_files(const ContractVariant& variant) {
    const bool lattice =
        variant.deformation == Deformation::lattice || variant.deformation == Deformation::blend;
    const bool skin =
        variant.deformation == Deformation::direct || variant.deformation == Deformation::blend;
    Vector<ContractFile> files;
    if (!lattice && !skin) return files;
    if (variant.instanced) files.push_back(ContractFile::instances);
    if (lattice) {
        files.push_back(ContractFile::lattice);
        if (variant.instanced) {
            files.push_back(ContractFile::ffd_packed);
        } else {
            switch (variant.path) {
                case FfdPath::uniform: files.push_back(ContractFile::ffd_uniform); break;
                case FfdPath::texture: files.push_back(ContractFile::ffd_texture); break;
                case FfdPath::buffer: files.push_back(ContractFile::ffd_buffer); break;
            }
        }
        if (variant.instanced || variant.path != FfdPath::texture)
            files.push_back(ContractFile::ffd_exact);
        files.push_back(ContractFile::ffd);
    }
    if (skin) files.push_back(variant.instanced ? ContractFile::skin_packed : ContractFile::skin);
    if (variant.deformation == Deformation::blend) files.push_back(ContractFile::blend);
    return files;
}

Vector<ShaderSource> contract_sources(const ContractVariant& variant) {
    Vector<ShaderSource> sources;
    for (const ContractFile file : contract_files(variant))
        sources.push_back({contract_file_name(file), contract_source(file)});
    return sources;
}

String capacity_defines(const Capacities& capacities) {
    return format_text("#define LS_CONTROL_POINT_CAPACITY %u\n#define LS_JOINT_CAPACITY %u\n",
                       capacities.control_points, capacities.joints);
}

String contract_defines(const Renderer& renderer) {
    return capacity_defines({renderer.uniform_capacity(), renderer.joint_capacity()});
}

void bind_contract_resources(const GlFunctions& gl, GLuint program,
                             const ContractBindings& bindings) {
    gl.UseProgram(program);
    const struct {
        const char* name;
        std::uint32_t unit;
    } samplers[] = {
        {kControlPointBufferSampler, bindings.control_point_unit},
        {kControlPointTextureSampler, bindings.control_point_unit},
        {kPackedControlPointSampler, bindings.control_point_unit},
        {kInstanceFrameSampler, bindings.instance_frame_unit},
        {kInstanceJointSampler, bindings.instance_joint_unit},
    };
    for (const auto& sampler : samplers) {
        const GLint location = gl.GetUniformLocation(program, sampler.name);
        if (location >= 0) gl.Uniform1i(location, static_cast<GLint>(sampler.unit));
    }
    const GLuint points = gl.GetUniformBlockIndex(program, kControlPointBlock);
    if (points != GL_INVALID_INDEX)
        gl.UniformBlockBinding(program, points, bindings.control_point_block);
    const GLuint joints = gl.GetUniformBlockIndex(program, kJointBlock);
    if (joints != GL_INVALID_INDEX) gl.UniformBlockBinding(program, joints, bindings.joint_block);
}

}  // namespace latticeskin::gl
