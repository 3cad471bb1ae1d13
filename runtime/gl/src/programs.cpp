#include "programs.h"
#include "latticeskin/common/memory.h"

#include <string>

#include "latticeskin/gl/shader_contract.h"
#include "shader_sources.h"

namespace latticeskin::gl {

namespace {

namespace src = shader_sources;

const char* stage_name(VertexStage stage) {
    switch (stage) {
        case VertexStage::passthrough: return "passthrough";
        case VertexStage::lattice: return "ffd";
        case VertexStage::direct: return "lbs";
        case VertexStage::blend: return "blend";
        case VertexStage::cage: return "cage";
    }
    return "?";
}

// The contract's deformation for a stage (the cage reads the lattice's storage alone).
Deformation deformation_of(VertexStage stage) {
    switch (stage) {
        case VertexStage::lattice:
        case VertexStage::cage: return Deformation::lattice;
        case VertexStage::direct: return Deformation::direct;
        case VertexStage::blend: return Deformation::blend;
        case VertexStage::passthrough: return Deformation::none;
    }
    return Deformation::none;
}

ShaderSource main_piece(VertexStage stage) {
    switch (stage) {
        case VertexStage::passthrough: return {"passthrough.vert", src::passthrough_vert};
        case VertexStage::lattice: return {"ffd.vert", src::ffd_vert};
        case VertexStage::direct: return {"lbs.vert", src::lbs_vert};
        case VertexStage::blend: return {"blend.vert", src::blend_vert};
        case VertexStage::cage: return {"cage.vert", src::cage_vert};
    }
    return {};
}

}  // namespace

int program_slot(const ProgramKey& key) {
    const bool instanced = key.instanced && key.stage != VertexStage::passthrough;
    const int path = reads_control_points(key.stage) && !instanced ? static_cast<int>(key.path) : 0;
    return ((static_cast<int>(key.stage) * kFfdPathCount + path) * 2 +
            static_cast<int>(key.outputs)) *
               2 +
           static_cast<int>(instanced);
}

Result<RendererProgram> build_program(const GlFunctions& gl, const ProgramKey& key,
                                      const Capacities& capacities,
                                      const ContractBindings& bindings, GLuint base_color_unit,
                                      GLuint emissive_unit) {
    const bool lit = key.outputs == Outputs::lit && key.stage != VertexStage::cage;
    const bool instanced = key.instanced && key.stage != VertexStage::passthrough;
    String header = "#version 330 core\n";
    header += capacity_defines(capacities);
    header += lit ? "#define WITH_NORMALS\n" : "";
    header += instanced ? "#define LS_INSTANCED\n" : "";
    Vector<ShaderSource> vertex = {{"header", header}};
    const Vector<ShaderSource> contract =
        contract_sources({deformation_of(key.stage), key.path, instanced});
    vertex.insert(vertex.end(), contract.begin(), contract.end());
    vertex.push_back(main_piece(key.stage));
    const ShaderSource fragment[] = {
        {"header", "#version 330 core\n"},
        {"srgb.glsl", src::srgb_glsl},
        lit ? ShaderSource{"lit.frag", src::lit_frag} : ShaderSource{"flat.frag", src::flat_frag}};
    const char* const lit_varyings[] = {"v_position", "v_normal"};
    const char* const position_varyings[] = {"v_position"};
    ProgramSources sources;
    sources.vertex = vertex;
    sources.fragment = fragment;
    sources.feedback_varyings = lit ? std::span<const char* const>(lit_varyings)
                                    : std::span<const char* const>(position_varyings);
    const bool path_named = reads_control_points(key.stage) && !instanced;
    const String label = format_text("%s%s%s%s%s", stage_name(key.stage), path_named ? " " : "",
                                     path_named ? to_string(key.path) : "",
                                     instanced ? " instanced" : "", lit ? " lit" : " positions");
    Result<ShaderProgram> built = ShaderProgram::build(gl, label, sources);
    if (!built) return built.status();

    RendererProgram program{std::move(built).value()};
    program.model_view_projection = program.program.uniform("u_model_view_projection");
    program.normal_matrix = program.program.uniform("u_normal_matrix");
    program.light_direction = program.program.uniform("u_light_direction");
    program.base_color = program.program.uniform("u_base_color");
    program.color = program.program.uniform("u_color");
    program.base_color_texcoord = program.program.uniform("u_base_color_texcoord");
    program.vertex_colors = program.program.uniform("u_vertex_colors");
    program.emissive = program.program.uniform("u_emissive");
    program.emissive_texcoord = program.program.uniform("u_emissive_texcoord");
    program.alpha_mode = program.program.uniform("u_alpha_mode");
    program.alpha_cutoff = program.program.uniform("u_alpha_cutoff");
    bind_contract_resources(gl, program.program.id(), bindings);
    const GLint base_texture = program.program.uniform("u_base_color_texture");
    if (base_texture >= 0) gl.Uniform1i(base_texture, static_cast<GLint>(base_color_unit));
    const GLint emissive_texture = program.program.uniform("u_emissive_texture");
    if (emissive_texture >= 0) gl.Uniform1i(emissive_texture, static_cast<GLint>(emissive_unit));
    return program;
}

}  // namespace latticeskin::gl
