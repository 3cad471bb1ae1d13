// A lattice-deformed triangle mesh on the GPU, fed by the refinement layer: each frame the
// output vertices (embedding, rest data, lattice normal, uv) and triangles are copied into the
// renderer's vertex streams and index buffer through their dirty ranges only, and the triangles
// are partitioned by the program that draws them (llvmpipe pays for both sides of a branch, so
// each kind has its own program and its own index ranges):
//   every corner on direct skinning (direct weight 1)  -> Deformation::direct (LBS)
//   some corner with a direct weight above 0           -> Deformation::blend
//   otherwise                                          -> Deformation::lattice (FFD)
// The partition keeps the refinement's triangle order (so its dirty index ranges stay valid) and
// gives each kind the runs of consecutive triangles of that kind. It is redone only in frames
// whose indices changed, reclassifying only the changed triangles.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/gtc/type_precision.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/anim/mesh.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/renderer.h"
#include "latticeskin/refine/refine_instance.h"
#include "latticeskin/refine/refine_vertex.h"

namespace latticeskin::demo {

// Direct skinning of a mesh's first vertices (a primitive's own, which a refinement outputs
// first, in order). Later vertices (refinement midpoints) follow the lattice.
struct DirectSkin {
    std::uint32_t joint_count = 0;     // of the skin the joint indices refer to
    std::vector<float> direct_weight;  // per vertex: 0 lattice .. 1 direct skinning
    std::vector<glm::u16vec4> joints;  // the 4 heaviest influences (the GPU programs read 4)
    std::vector<glm::vec4> weights;    // renormalised to sum 1
};

// The 4 heaviest of each vertex's influences, renormalised (influences keep every JOINTS_n set,
// sorted by decreasing weight, so these are the first four).
void four_heaviest(const anim::SkinInfluences& influences, std::uint32_t vertex_count,
                   std::vector<glm::u16vec4>& joints, std::vector<glm::vec4>& weights);

struct TriangleCounts {
    std::uint32_t lattice = 0;
    std::uint32_t blend = 0;
    std::uint32_t direct = 0;
    std::uint32_t draw_ranges = 0;  // index ranges over all kinds (one draw call each)
};

// Made with the context current; destroy it with the context current, before the Renderer.
class LatticeMesh {
public:
    // Room for `vertex_capacity` vertices and `triangle_capacity` triangles (a refinement's
    // RefineCapacity: nothing grows afterwards). `skin` empty: every triangle follows the
    // lattice and the mesh has no skin streams.
    static Result<LatticeMesh> create(gl::Renderer& renderer, const gl::LatticeShape& lattice,
                                      std::uint32_t vertex_capacity,
                                      std::uint32_t triangle_capacity,
                                      std::shared_ptr<const DirectSkin> skin = nullptr);

    // One frame of the source's output, whose vertices are `base` then `added` (a refinement's
    // shared corners and its own vertices): uploads the dirty vertex and index ranges
    // (everything the first time) and re-partitions the triangles when any index changed.
    Status update(std::span<const refine::RefineVertex> base,
                  std::span<const refine::RefineVertex> added,
                  std::span<const latticeskin::refine::IndexRange> dirty_vertices,
                  std::span<const std::uint32_t> indices,
                  std::span<const latticeskin::refine::IndexRange> dirty_indices);

    // Overrides the rest position and normal of some of the skinned first vertices (morph
    // targets applied to directly skinned vertices) and uploads them; they hold until a later
    // update() rewrites those vertices, so call it after every update().
    Status set_rest(std::span<const std::uint32_t> vertices, std::span<const glm::vec3> positions,
                    std::span<const glm::vec3> normals);

    const gl::MeshBuffers& buffers() const { return buffers_; }
    const TriangleCounts& counts() const { return counts_; }
    std::uint32_t vertex_count() const { return vertex_count_; }

private:
    LatticeMesh(gl::MeshBuffers buffers, std::shared_ptr<const DirectSkin> skin,
                std::uint32_t vertex_capacity, std::uint32_t triangle_capacity);
    gl::VertexStreams streams(std::uint32_t count) const;
    std::uint8_t classify(std::span<const std::uint32_t> indices, std::uint32_t triangle) const;
    Status partition();

    gl::MeshBuffers buffers_;
    std::shared_ptr<const DirectSkin> skin_;
    std::uint32_t vertex_count_ = 0;
    std::uint32_t triangle_count_ = 0;
    bool uploaded_ = false;
    // The vertex streams as uploaded, [0, capacity).
    std::vector<glm::vec3> positions_, normals_, stu_, lattice_normals_;
    std::vector<glm::vec2> uvs_;
    std::vector<std::uint32_t> cells_;
    std::vector<glm::u16vec4> joints_;
    std::vector<glm::vec4> weights_;
    std::vector<float> blend_;
    std::vector<std::uint8_t> kinds_;  // per triangle: the Deformation that draws it
    // Scratch, sized once.
    std::vector<gl::VertexRange> vertex_ranges_;
    std::vector<gl::IndexRange> index_ranges_;
    std::vector<gl::IndexRange> draw_ranges_[3];  // lattice, direct, blend runs
    TriangleCounts counts_;
};

}  // namespace latticeskin::demo
