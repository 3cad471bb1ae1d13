// Renderer::Impl, shared by renderer.cpp and path_check.cpp.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "objects.h"
#include "programs.h"

namespace latticeskin::gl {

struct Renderer::Impl {
    GlFunctions gl;
    std::string description;
    RendererOptions options;
    ContractBindings bindings;  // of the renderer's own programs, from the options
    GLuint base_color_unit = 0;
    Capacities capacities;
    GLint max_3d_texture_size = 0;
    GLint max_texture_size = 0;
    std::uint32_t max_texture_buffer_size = 0;
    FfdPath path = FfdPath::uniform;
    std::optional<PathCheck> check;
    std::array<std::unique_ptr<RendererProgram>, kProgramSlots> programs;  // built on first use
    GlTexture white;  // the base colour texture of untextured draws
    GlBuffer feedback;
    std::size_t feedback_capacity = 0;
    std::vector<float> feedback_staging;

    Result<const RendererProgram*> program(const ProgramKey& key);
    bool path_holds(FfdPath candidate, const LatticeShape& lattice) const;
    FfdPath path_for(const LatticeShape& lattice) const;
    Status check_inputs(const char* what, const MeshBuffers::Impl& mesh,
                        const DeformerBuffers* deformer, Deformation deformation) const;
    // Uploads and binds what `deformation` reads, and sets the program's lattice uniforms.
    void bind_inputs(DeformerBuffers* deformer, Deformation deformation,
                     const RendererProgram& program, FfdPath ffd_path);
    // The same at `where`, for `program` (current).
    void bind_storage(DeformerBuffers::Impl& deformer, Deformation deformation, FfdPath ffd_path,
                      GLuint program, const ContractBindings& where);
    // One transform feedback pass over `range`; reads back into positions/normals unless
    // positions is empty, in which case it waits for the pass to finish.
    Status feedback_pass(const MeshBuffers& mesh, DeformerBuffers* deformer,
                         Deformation deformation, VertexRange range, bool with_normals,
                         std::span<glm::vec3> positions, std::span<glm::vec3> normals);
};

}  // namespace latticeskin::gl
