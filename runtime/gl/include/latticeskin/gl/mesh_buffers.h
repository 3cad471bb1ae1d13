// A mesh on the GPU: generic vertex streams (rest data and embeddings), an index buffer, and
// the index ranges each deformation program draws. Uploads take dirty ranges, so the
// refinement layer's per-frame output can be sent incrementally.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/gtc/type_precision.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/deformer_buffers.h"

namespace latticeskin::gl {

namespace detail {
struct Access;  // the renderer's way in (src/objects.h)
}

// Which vertex program draws a range of triangles. Each has its own program (llvmpipe pays for
// both sides of a branch, so a uniform `if` would not skip the FFD's cost).
enum class Deformation : std::uint8_t {
    lattice,  // Eq. 1 from the embedding (FFD)
    direct,   // linear blend skinning from the joints
    blend,    // both, mixed per vertex by the blend stream
    none,     // positions and normals as uploaded (e.g. deformed on the CPU)
};
inline constexpr int kDeformationCount = 4;
const char* to_string(Deformation deformation);

// The embedding's "outside" cell: deformation leaves such a vertex where it is.
inline constexpr std::uint32_t kOutsideLattice = 0xFFFFFFFFu;

// The vertex streams of a mesh, by the attribute location the contract's pieces read them at
// (and MeshBuffers' vertex array binds them to). Formats as uploaded:
//   position, normal, lattice_normal, stu   3 x GL_FLOAT
//   uv, uv1                                2 x GL_FLOAT
//   color                                  4 x GL_FLOAT (linear RGBA)
//   cell                                   1 x GL_UNSIGNED_INT (integer attribute: packed cell)
//   joints                                 4 x GL_UNSIGNED_SHORT (integer attribute)
//   weights                                4 x GL_FLOAT
//   blend                                  1 x GL_FLOAT
// tightly packed, one buffer per stream (MeshBuffers::stream_buffer), vertex v at v * size.
enum VertexAttribute : std::uint32_t {
    kAttributePosition = 0,
    kAttributeNormal = 1,
    kAttributeLatticeNormal = 2,
    kAttributeUv = 3,
    kAttributeCell = 4,
    kAttributeStu = 5,
    kAttributeJoints = 6,
    kAttributeWeights = 7,
    kAttributeBlend = 8,
    kAttributeColor = 9,
    kAttributeUv1 = 10,
};
inline constexpr int kAttributeCount = 11;

struct StreamFormat {
    std::int32_t components = 0;
    std::uint32_t type = 0;   // GL_FLOAT, GL_UNSIGNED_INT or GL_UNSIGNED_SHORT
    bool integer = false;     // glVertexAttribIPointer
    std::uint32_t bytes = 0;  // per vertex
};
StreamFormat stream_format(VertexAttribute attribute);

struct VertexRange {
    std::uint32_t first = 0;
    std::uint32_t count = 0;
};

struct IndexRange {
    std::uint32_t first = 0;  // in indices
    std::uint32_t count = 0;  // a multiple of 3 (triangles)
};

// One upload's vertex data. Every stream the mesh's layout declares spans all vertices (the same
// length, which sets the vertex count); the others are empty.
struct VertexStreams {
    std::span<const glm::vec3> positions;  // rest positions (always)
    std::span<const glm::vec3> normals;    // rest normals (always)
    std::span<const glm::vec2> uvs;        // MeshLayout::uvs (TEXCOORD_0)
    std::span<const glm::vec2> uv1;        // MeshLayout::uv1 (TEXCOORD_1)
    std::span<const glm::vec4> colors;     // MeshLayout::colors (COLOR_0, linear RGBA)
    // The embedding (MeshLayout::lattice): cell index or kOutsideLattice, (s,t,u) in [0,1]^3,
    // and the rest normal as a covector of lattice parameter space, J0^T n, where
    // J0 = d(rest position)/d(s,t,u) at the embedding (the rest lattice's Jacobian, which the
    // embedding's Newton iteration ends with). The shader carries it to the deformed normal as
    // cof(J) J0^T n. Ignored for outside vertices.
    std::span<const std::uint32_t> cells;
    std::span<const glm::vec3> stu;
    std::span<const glm::vec3> lattice_normals;
    std::span<const glm::u16vec4> joints;  // MeshLayout::joint_count > 0: 4 influences
    std::span<const glm::vec4> weights;
    std::span<const float> blend;  // MeshLayout::blend: 0 = lattice .. 1 = direct skinning
};

struct MeshLayout {
    LatticeShape lattice;           // the lattice the embeddings refer to; zero: no embedding
    std::uint32_t joint_count = 0;  // joints the skin streams refer to; 0: no skin streams
    bool uvs = false;
    bool uv1 = false;
    bool colors = false;  // the lit programs multiply the base colour by it
    bool blend = false;   // a blend stream (needs both the embedding and the skin)
};

// Made by Renderer::create_mesh; owns GL objects, so destroy it with its context current and
// before the Renderer. Uploads leave the GL state as they found it (they write through
// GL_COPY_WRITE_BUFFER and restore its binding). Upload the vertices before the indices that
// refer to them; vertices beyond the previous count must be in the dirty ranges.
class MeshBuffers {
public:
    MeshBuffers(MeshBuffers&&) noexcept;
    MeshBuffers& operator=(MeshBuffers&&) noexcept;
    ~MeshBuffers();

    // Validates, then uploads the dirty vertex ranges of every stream (all of them when the
    // vertex count outgrows the buffers). Nothing is uploaded when any value is invalid: the
    // error names the vertex and the stream (non-finite values, cell or joint index out of
    // range, (s,t,u) outside [0,1] by more than 1e-5, blend outside [0,1]).
    Status upload_vertices(const VertexStreams& streams, std::span<const VertexRange> dirty);

    // The same for the index buffer (32-bit indices below the vertex count).
    Status upload_indices(std::span<const std::uint32_t> indices,
                          std::span<const IndexRange> dirty);

    // The triangles each program draws (replaces that kind's ranges; checked against the index
    // count when drawn).
    Status set_draw_ranges(Deformation deformation, std::span<const IndexRange> ranges);

    const MeshLayout& layout() const;
    std::uint32_t vertex_count() const;
    std::uint32_t index_count() const;
    std::span<const IndexRange> draw_ranges(Deformation deformation) const;

    // For an engine's own draws: GL names, valid while this object lives (uploads that grow the
    // buffers reallocate their storage, never their names). The vertex array binds every
    // stream of the layout at its VertexAttribute location and the index buffer (32-bit
    // indices); stream_buffer is 0 for a stream the layout lacks.
    std::uint32_t vertex_array() const;
    std::uint32_t index_buffer() const;
    std::uint32_t stream_buffer(VertexAttribute attribute) const;

    struct Impl;

private:
    friend struct detail::Access;
    explicit MeshBuffers(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
