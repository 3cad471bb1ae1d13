// A CharacterInstance on the GPU: per drawn primitive a MeshBuffers, per skeleton lattice a
// DeformerBuffers, kept current by one update() per frame. The engine draws the primitives
// (Renderer::draw, or its own programs on the shader contract) with their node matrices.
//
// Lattice-bound (skinned) primitives: a LatticeMesh (lattice_mesh.h) each, fed the
// refinement's output when refinement is on (else the primitive's own vertices, uploaded
// once): at most one draw range per program (FFD, blend, LBS), so at most 3 draw calls per
// primitive and pass. Directly skinned vertices that morph targets displace get their morphed
// rest data (CPU morph, GPU skinning).
// Rigid primitives (unskinned mesh instances, node-animated): their rest vertices uploaded
// once (morphed on the CPU only in frames whose morph weights changed), one Deformation::none
// range, drawn with node_matrix (the joint's model matrix): 1 draw call per pass.
// Both kinds carry the primitive's COLOR_0 and TEXCOORD_1 streams where it has them (refinement
// midpoints take the mean of their edge's ends, like TEXCOORD_0); mesh->layout() says which.
//
// GL: create, update and destroy it with the renderer's context current, before the Renderer.
// update() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/mat4x4.hpp>

#include "latticeskin/character/character.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/deformer_buffers.h"
#include "latticeskin/gl/lattice_mesh.h"
#include "latticeskin/gl/mesh_buffers.h"

namespace latticeskin::gl {

class Renderer;

struct CharacterPrimitive {
    std::uint32_t mesh_instance = 0;
    std::uint32_t primitive = 0;
    std::int32_t material = -1;          // anim::Primitive::material
    std::int32_t skeleton_lattice = -1;  // its deformer; -1: a rigid primitive
    // Lattice-bound: the index into CharacterAsset::primitives(); -1 for rigid ones.
    std::int32_t lattice_primitive = -1;
    // Model-space transform to draw with: the joint's model matrix for rigid primitives (this
    // frame's), the identity for lattice-bound ones (their deformation is in model space).
    glm::mat4 node_matrix{1.0f};
    const MeshBuffers* mesh = nullptr;  // owned by the CharacterBuffers
    // The vertex slots each program deforms (lattice-bound: LatticeMesh::vertices; rigid: all
    // in Deformation::none), for Renderer::deform.
    VertexRange vertices[kDeformationCount];
};

class CharacterBuffers {
public:
    // Buffers for every drawn primitive of the instance's asset, sized for its refinement's
    // capacity, with the instance's current frame uploaded. Errors: a primitive or skin that the
    // renderer cannot hold (joints beyond its capacity, a lattice no storage fits).
    static Result<CharacterBuffers> create(Renderer& renderer,
                                           const character::CharacterInstance& instance);

    CharacterBuffers(CharacterBuffers&&) noexcept;
    CharacterBuffers& operator=(CharacterBuffers&&) noexcept;
    ~CharacterBuffers();

    // One frame, after the instance's update: control points and joint matrices, the
    // refinement's dirty vertex and index ranges, morphed rest data, node matrices. `instance`
    // must be of the asset the buffers were made for.
    Status update(const character::CharacterInstance& instance);

    std::span<const CharacterPrimitive> primitives() const;
    DeformerBuffers& deformer(std::uint32_t skeleton_lattice);
    const DeformerBuffers& deformer(std::uint32_t skeleton_lattice) const;

    // Draw calls one pass of every primitive takes: its non-empty draw ranges (at most one per
    // program by construction).
    std::uint32_t draw_calls() const;

    // The LatticeMesh of a lattice-bound primitive (`primitive` indexes primitives()), null for
    // rigid ones.
    const LatticeMesh* lattice_mesh(std::uint32_t primitive) const;

    struct Impl;

private:
    explicit CharacterBuffers(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
