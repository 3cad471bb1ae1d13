// Renderer::Impl, shared by renderer.cpp and path_check.cpp.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "latticeskin/common/memory.h"
#include "objects.h"
#include "programs.h"

namespace latticeskin::gl {

// Where a draw's vertices come from: the mesh's streams deformed in the vertex stage by the
// deformer, or by an InstanceBatch per instance, or already deformed (DeformedVertices).
struct DrawSource {
    const MeshBuffers::Impl& mesh;
    DeformerBuffers* deformer = nullptr;
    InstanceBatch::Impl* batch = nullptr;
    const DeformedVertices::Impl* deformed = nullptr;
};

struct Renderer::Impl {
    GlFunctions gl;
    String description;
    RendererOptions options;
    ContractBindings bindings;  // of the renderer's own programs, from the options
    GLuint base_color_unit = 0;
    GLuint emissive_unit = 0;
    Capacities capacities;
    GLint max_3d_texture_size = 0;
    GLint max_texture_size = 0;
    std::uint32_t max_texture_buffer_size = 0;
    FfdPath path = FfdPath::uniform;
    std::optional<PathCheck> check;
    std::array<UniquePtr<RendererProgram>, kProgramSlots> programs;  // built on first use
    GlTexture white;  // the base colour texture of untextured draws
    std::array<UniquePtr<ShaderProgram>, kDeformationCount * kFfdPathCount>
        compute_programs;  // deform(): per (deformation, path), built on first use
    DeformMethod deform_method = DeformMethod::transform_feedback;
    GlBuffer feedback;
    std::size_t feedback_capacity = 0;
    Vector<float> feedback_staging;
    Vector<IndexRange> draw_runs;  // draw_deformed's merged ranges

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
    Status check_batch(const char* what, const MeshBuffers::Impl& mesh,
                       const InstanceBatch::Impl& batch, Deformation deformation) const;
    // Uploads what changed in the batch and binds it at `where` for `program` (current).
    void bind_batch_storage(InstanceBatch::Impl& batch, GLuint program,
                            const ContractBindings& where);
    Status draw(const char* what, const DrawSource& source, const Camera& camera,
                const DrawOptions& options);
    // One transform feedback pass over `range` into `target` at byte `offset` (the internal
    // feedback buffer when target is 0; then read back into positions/normals unless positions
    // is empty, in which case it waits for the pass to finish).
    Status feedback_pass(const MeshBuffers& mesh, DeformerBuffers* deformer,
                         Deformation deformation, VertexRange range, bool with_normals,
                         std::span<glm::vec3> positions, std::span<glm::vec3> normals,
                         GLuint target = 0, GLintptr offset = 0);
    Status compute_pass(const MeshBuffers::Impl& mesh, DeformerBuffers* deformer,
                        Deformation deformation, VertexRange range, DeformedVertices::Impl& out);
};

}  // namespace latticeskin::gl
