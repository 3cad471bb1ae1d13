// A lattice-deformed triangle mesh on the GPU, fed by a refinement (refine::RefineInstance) or
// by a primitive's own vertices: each update copies the output vertices (embedding, rest data,
// lattice normal, uv, and the second uv set and colour where the mesh has them) and triangles
// into a MeshBuffers through their dirty ranges only.
//
// Each triangle is drawn by the program its corners call for (the per-vertex direct weights of
// the mesh's first, "own", vertices; refinement midpoints follow the lattice):
//   every corner on direct skinning (weight 1)  -> Deformation::direct (LBS)
//   some corner with a direct weight above 0    -> Deformation::blend
//   otherwise                                   -> Deformation::lattice (FFD)
// and the index buffer keeps each kind contiguous as triangles come, go and change kind
// (a moved triangle is swapped with a region's end; only rewritten slots are uploaded), so the
// mesh draws at most one range per program: at most 3 draw calls per pass.
// Vertices are stored in slots grouped the same way: the own vertices first, [direct | blend |
// lattice] each in vertex order (own_vertex_slots()), then the midpoints at their own index, so
// each program's vertices are one range too (vertices(), what Renderer::deform writes).
//
// GL: create, update and destroy it with the renderer's context current, before the Renderer.
// update() and set_rest() allocate nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/anim/mesh.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/mesh_buffers.h"
#include "latticeskin/refine/refine_instance.h"
#include "latticeskin/refine/refine_vertex.h"

namespace latticeskin::gl {

class Renderer;

// Direct skinning of the mesh's own vertices (borrowed for create() only).
struct LatticeMeshSkin {
    std::uint32_t joint_count = 0;           // of the skin the influences refer to
    std::span<const float> direct_weight;    // per own vertex: 0 lattice .. 1 direct skinning
    const anim::SkinInfluences* influences;  // the own vertices'; the 4 heaviest are drawn
};

// A second uv set (TEXCOORD_1) and vertex colours (COLOR_0): streams a mesh has only when
// asked, so meshes without them upload and draw nothing more.
struct LatticeMeshStreams {
    bool uv1 = false;
    bool colors = false;
};

// Per vertex of one update's output, the streams LatticeMeshStreams asked for: the base
// vertices' (a refinement's RefineMesh::corner_uv1(), corner_colors()) then the added ones'
// (RefineInstance::added_uv1(), added_colors()). Views, for the update only.
struct LatticeMeshAttributes {
    std::span<const glm::vec2> base_uv1, added_uv1;
    std::span<const glm::vec4> base_colors, added_colors;
};

class LatticeMesh {
public:
    // Room for `vertex_capacity` vertices and `triangle_capacity` triangles (a refinement's
    // RefineCapacity; nothing grows afterwards), `own_vertices` of which come first. `skin`
    // null: every vertex follows the lattice and the mesh has no skin streams. `streams`: the
    // optional streams its updates carry (buffers().layout() says which).
    static Result<LatticeMesh> create(Renderer& renderer, const LatticeShape& lattice,
                                      std::uint32_t own_vertices, std::uint32_t vertex_capacity,
                                      std::uint32_t triangle_capacity,
                                      const LatticeMeshSkin* skin = nullptr,
                                      const LatticeMeshStreams& streams = {});

    LatticeMesh(LatticeMesh&&) noexcept;
    LatticeMesh& operator=(LatticeMesh&&) noexcept;
    ~LatticeMesh();

    // One frame of the source's output, whose vertices are `base` (the own vertices: a
    // refinement's shared corners) then `added` (its own): uploads the dirty vertex and index
    // ranges (everything the first time) and moves the triangles that changed between the
    // programs' ranges. `attributes`: one per vertex of base and added for each stream the mesh
    // has, none for the others. Errors: sizes beyond the capacity, attributes of other sizes,
    // ranges outside the output, indices beyond the vertices; then nothing changes on the GPU.
    Status update(std::span<const refine::RefineVertex> base,
                  std::span<const refine::RefineVertex> added,
                  std::span<const refine::IndexRange> dirty_vertices,
                  std::span<const std::uint32_t> indices,
                  std::span<const refine::IndexRange> dirty_indices,
                  const LatticeMeshAttributes& attributes = {});

    // Overrides the rest position and normal of some own vertices (morph targets applied to
    // directly skinned ones) and uploads them; they hold until an update() rewrites them.
    Status set_rest(std::span<const std::uint32_t> own_vertices,
                    std::span<const glm::vec3> positions, std::span<const glm::vec3> normals);

    const MeshBuffers& buffers() const;
    std::uint32_t vertex_count() const;
    // The slots of the vertices each program deforms (Deformation::none: empty).
    VertexRange vertices(Deformation deformation) const;
    // Per own vertex, its slot; midpoint vertex v (v >= own vertex count) is at slot v.
    std::span<const std::uint32_t> own_vertex_slots() const;
    // Triangles per program and draw ranges (at most one per program).
    std::uint32_t triangles(Deformation deformation) const;
    std::uint32_t draw_calls() const;

    struct Impl;

private:
    explicit LatticeMesh(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
