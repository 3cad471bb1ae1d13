// The GL module's entry point: one Renderer per GL context draws MeshBuffers deformed by
// DeformerBuffers with the FFD, skinning, blend and pass-through programs built from the
// embedded shaders (shaders/), and reads deformed vertices back with transform feedback.
//
// An engine that draws with its own shaders needs only the buffers: it builds its programs on
// the shader contract (shader_contract.h), binds a MeshBuffers' vertex array and a deformer
// (bind_deformer) and draws the mesh's draw ranges itself; samples/engine_draw does so.
//
// GL state. Every call that issues GL commands, bind_deformer and bind_batch excepted, saves,
// and restores before returning, the state it changes: the current program, vertex array,
// GL_ARRAY_BUFFER, GL_COPY_WRITE_BUFFER, GL_PIXEL_UNPACK_BUFFER, GL_TRANSFORM_FEEDBACK_BUFFER and
// GL_UNIFORM_BUFFER bindings (generic, and indexed at first_uniform_binding and the next), the
// active texture unit and the 2-D, 3-D and buffer texture bindings of first_texture_unit and
// the next four, the pixel unpack parameters, depth test/function/mask, face culling (enable,
// mode, front face), polygon mode and offset (fill and line), GL_RASTERIZER_DISCARD and
// blending (enable, functions and equations). It draws into the caller's framebuffer and
// viewport with the caller's stencil, scissor and colour mask, which it never touches. Draws
// enable the depth test (GL_LESS, depth writes on, off for AlphaMode::blend) and set blending
// as DrawOptions::alpha_mode says (off but for blend).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/deformed_vertices.h"
#include "latticeskin/gl/deformer_buffers.h"
#include "latticeskin/gl/instance_batch.h"
#include "latticeskin/gl/mesh_buffers.h"
#include "latticeskin/gl/texture.h"

namespace latticeskin::gl {

struct GlFunctions;

// Same type as in functions.h (kept here so this header needs no GL header).
using GlProc = void (*)();
using GetProcAddress = GlProc (*)(const char* name);

// Where the FFD programs read the control points from.
enum class FfdPath : std::uint8_t {
    uniform,  // std140 uniform block of vec4, 64 reads per vertex: the reference
    texture,  // GL_RGBA32F 3-D texture, 8 trilinear fetches (+24 for the Jacobian)
    buffer,   // GL_RGBA32F buffer texture, the uniform path's 64 reads without its size limit
};
inline constexpr int kFfdPathCount = 3;
const char* to_string(FfdPath path);
std::optional<FfdPath> parse_ffd_path(std::string_view name);  // "uniform", "texture", "buffer"

// The measurement that picks the default path (Renderer::check_paths): a deformed probe
// lattice evaluated by every path through transform feedback, positions and normals.
struct PathCheck {
    // Largest difference from the uniform path (the reference): positions as a fraction of
    // the probe lattice's bounding-box diagonal, unit normals per component.
    double texture_position_error = 0;
    double texture_normal_error = 0;
    double buffer_position_error = 0;
    double buffer_normal_error = 0;
    // A path is eligible when both its errors are at most this (the parity bound the tests
    // hold the GPU to against the CPU). The uniform path is always eligible.
    double tolerance = 1e-5;
    bool texture_eligible = false;
    bool buffer_eligible = false;
    // Fastest of 7 interleaved timings of the probe's vertex stage (positions and normals), ms.
    double milliseconds[kFfdPathCount] = {};
    FfdPath fastest_eligible = FfdPath::uniform;
};

struct RendererOptions {
    std::optional<FfdPath> ffd_path;  // empty: run check_paths() and take its fastest eligible
    // How deform() writes; empty: compute where the context has OpenGL 4.3, else transform
    // feedback. Asking for compute without 4.3 fails create().
    std::optional<DeformMethod> deform_method;
    std::uint32_t first_uniform_binding = 0;  // the renderer uses this binding point and the next
    std::uint32_t first_texture_unit = 0;     // the renderer uses this texture unit and the next 4
};

// Where a program built on the shader contract finds the deformation's inputs: the uniform
// binding points of its blocks and the texture units of its samplers.
struct ContractBindings {
    std::uint32_t control_point_block = 0;  // LatticeskinControlPoints
    std::uint32_t joint_block = 1;          // LatticeskinJoints
    std::uint32_t control_point_unit = 0;   // the buffer, 3-D texture or packed points
    std::uint32_t instance_frame_unit = 1;  // an InstanceBatch's frames
    std::uint32_t instance_joint_unit = 2;  // an InstanceBatch's joint matrices
};

struct Camera {
    glm::mat4 view{1.0f};
    glm::mat4 projection{1.0f};
};

// How a draw's alpha counts (glTF's alphaMode): opaque writes alpha 1; mask discards fragments
// whose alpha is below alpha_cutoff and writes the rest opaque; blend composites
// (source alpha, one minus source alpha) over the framebuffer with depth writes off, so draw
// blended meshes after the opaque ones, farthest first.
enum class AlphaMode : std::uint8_t { opaque, mask, blend };

// Colours are linear; the lit and flat programs write them sRGB-encoded (the closed form of
// IEC 61966-2-1) into the caller's framebuffer, which must be a plain (UNORM) one without
// GL_FRAMEBUFFER_SRGB. The lit colour is base * (0.25 + 0.75 max(n.l, 0)) + emissive, with
// base = base_color * texture(uv set) * vertex colour (where the mesh has COLOR_0) and
// emissive = emissive factor * emissive texture(its uv set) (glTF's emissive.rgb).
struct DrawOptions {
    glm::mat4 model{1.0f};
    glm::vec4 base_color{1.0f};
    const Texture2D* base_color_texture = nullptr;  // sRGB texels (create_texture)
    std::uint32_t base_color_texcoord = 0;  // 0: the uv stream, 1: uv1 (needs MeshLayout::uv1)
    glm::vec3 emissive{0.0f};               // the emissive factor
    const Texture2D* emissive_texture = nullptr;  // sRGB texels (create_texture); none: white
    std::uint32_t emissive_texcoord = 0;          // like base_color_texcoord
    AlphaMode alpha_mode = AlphaMode::opaque;
    float alpha_cutoff = 0.5f;                     // AlphaMode::mask
    glm::vec3 light_direction{0.35f, 0.8f, 0.5f};  // world space, towards the light
    // Front faces are counter-clockwise, clockwise where `model` mirrors (negative determinant).
    bool cull_back_faces = false;
    bool wireframe = false;  // overlay the triangle edges (deformed like the surface)
    glm::vec4 wireframe_color{0.0039f, 0.0039f, 0.0039f, 1.0f};  // sRGB 0.05
};

class Renderer {
public:
    // Loads the entry points of the current context (3.3 or newer, see load_gl_functions),
    // reads its limits and, unless options.ffd_path is set, runs check_paths().
    static Result<Renderer> create(GetProcAddress get_proc_address,
                                   const RendererOptions& options = {});

    Renderer(Renderer&&) noexcept;
    Renderer& operator=(Renderer&&) noexcept;
    ~Renderer();

    const GlFunctions& gl() const;
    const String& gl_description() const;  // GL_VERSION and GL_RENDERER

    // The path the FFD programs use. A lattice larger than the uniform block holds (see
    // uniform_capacity()) is drawn by the fastest other eligible path instead (buffer, then
    // texture, when no check ran); ffd_path_for() says which path a deformer gets.
    FfdPath ffd_path() const;
    void set_ffd_path(FfdPath path);
    FfdPath ffd_path_for(const DeformerBuffers& deformer) const;
    // Control points and joint matrices one uniform block holds: min(GL_MAX_UNIFORM_BLOCK_SIZE,
    // 64 KiB) / 16 and / 64 (4096 and 1024 on llvmpipe and most GPUs).
    std::uint32_t uniform_capacity() const;
    std::uint32_t joint_capacity() const;

    // Measures every path's precision and speed on a probe lattice (about 10-50 ms on
    // llvmpipe, once per context); create() stores the result unless a path was given.
    Result<PathCheck> check_paths();
    const std::optional<PathCheck>& path_check() const;

    Result<MeshBuffers> create_mesh(const MeshLayout& layout);
    Result<DeformedVertices> create_deformed(const MeshBuffers& mesh);
    // Room for `capacity` instances of meshes embedded in `lattice` and skinned by
    // `joint_count` joints (the skin's; 0 for none).
    Result<InstanceBatch> create_batch(const LatticeShape& lattice, std::uint32_t joint_count,
                                       std::uint32_t capacity);
    Result<DeformerBuffers> create_deformer(const LatticeShape& lattice,
                                            std::uint32_t joint_capacity);
    // RGBA8 texels, sRGB-encoded colour (as glTF's colour textures are), row by row from the
    // texture's v = 0 row; sampled as GL_SRGB8_ALPHA8, so the shaders read linear colour.
    Result<Texture2D> create_texture(int width, int height, std::span<const std::uint8_t> rgba);

    // Draws every non-empty range of the mesh with its program (lit). `deformer` may be null
    // when the mesh has only Deformation::none ranges.
    Status draw(const MeshBuffers& mesh, DeformerBuffers* deformer, const Camera& camera,
                const DrawOptions& options = {});

    // For an engine's own program built on the shader contract (current, linked, its resources
    // pointed at `bindings` by bind_contract_resources): uploads what `path` reads of the
    // deformer's control points and joint matrices if they changed since their last upload,
    // binds them at `bindings` and sets the program's ls_lattice_size. `path` is usually
    // ffd_path_for(deformer); the variant's program must read that storage. Leaves bound: the
    // uniform buffers (generic and indexed) at the two block bindings, the textures at
    // control_point_unit and that unit active; resets the pixel unpack state to GL's defaults
    // when it uploads the 3-D texture. Errors: set_control_points was never called, a lattice
    // that `path` cannot hold.
    Status bind_deformer(DeformerBuffers& deformer, FfdPath path, std::uint32_t program,
                         const ContractBindings& bindings);

    // The same for an InstanceBatch and a program built on the contract's instanced variants:
    // uploads the instances set since the last upload, binds the packed points, frames and joint
    // matrices at bindings' control_point_unit, instance_frame_unit and instance_joint_unit,
    // and sets the program's ls_lattice_size and ls_instance_joint_count. Leaves bound: those
    // units' buffer textures, the last of them active.
    Status bind_batch(InstanceBatch& batch, std::uint32_t program,
                      const ContractBindings& bindings);

    // Every draw range of the mesh (lattice, blend and direct kinds), each in one instanced
    // call over the batch's count() instances, lit; options.model applies to all. The mesh's
    // embedding and skin must match the batch's lattice and joint count.
    Status draw_instances(const MeshBuffers& mesh, InstanceBatch& batch, const Camera& camera,
                          const DrawOptions& options = {});

    // Deform once: vertices `range` (slots) of the mesh deformed by one program, positions and
    // normals, into the same slots of `out` (made for this mesh), by deform_method(). The mesh's
    // vertex slots per program (e.g. LatticeMesh::vertices) make one call each. Growing the
    // mesh's buffers grows `out` and discards what it held: deform every range each frame.
    // Nothing is waited for; the GL orders the draws that read `out` after it.
    Status deform(const MeshBuffers& mesh, DeformerBuffers* deformer, Deformation deformation,
                  VertexRange range, DeformedVertices& out);
    DeformMethod deform_method() const;
    // Every draw range of the mesh from `deformed`, with the pass-through program (lit; the
    // wireframe as in draw()), one call per run of adjacent ranges.
    Status draw_deformed(const MeshBuffers& mesh, const DeformedVertices& deformed,
                         const Camera& camera, const DrawOptions& options = {});

    // The lattice cage: every lattice edge between neighbouring control points.
    Status draw_cage(DeformerBuffers& deformer, const Camera& camera, const glm::mat4& model,
                     const glm::vec4& color);

    // Transform feedback readback: vertices [range.first, range.first + range.count) deformed
    // by one program, in model space. `normals` empty: the positions-only program.
    Status deform_vertices(const MeshBuffers& mesh, DeformerBuffers* deformer,
                           Deformation deformation, VertexRange range,
                           std::span<glm::vec3> positions, std::span<glm::vec3> normals = {});

    // The vertex stage alone, for timing: the same transform feedback pass with the rasterizer
    // discarded, waited for (glFinish), nothing read back.
    Status run_vertex_stage(const MeshBuffers& mesh, DeformerBuffers* deformer,
                            Deformation deformation, VertexRange range, bool with_normals);

    struct Impl;

private:
    explicit Renderer(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
