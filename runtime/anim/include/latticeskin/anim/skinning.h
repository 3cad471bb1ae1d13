// Skinning: the per-skin matrices, and the reference CPU path that deforms vertices with them
// (morph targets first, then linear blend skinning). It is the fallback when no GPU path is
// available and the baseline other deformers are compared against.
#pragma once

#include <cstdint>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/anim/mesh.h"
#include "latticeskin/anim/skin.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

// out[i] = model[skin.joints[i]] * skin.inverse_bind_matrices[i]: takes a rest-pose vertex in
// the mesh's bind space to model space.
struct SkinningMatricesJob {
    const Skin* skin = nullptr;
    std::span<const glm::mat4> model;  // per skeleton joint (LocalToModelJob)
    std::span<glm::mat4> out;          // skin->joint_count() entries

    // The skin is set, has an inverse bind matrix per joint, its joints index `model`, and out
    // has one entry per joint.
    Status validate() const;
    // False, writing nothing, unless all of that holds (O(joints) compares, next to a matrix
    // product per joint).
    bool run() const;
};

// positions = rest + sum_t weights[t] * targets[t].positions (normals likewise, renormalised).
// Targets with a zero weight cost nothing.
struct MorphJob {
    std::span<const MorphTarget> targets;
    std::span<const float> weights;        // one per target
    std::span<const glm::vec3> positions;  // rest
    std::span<const glm::vec3> normals;    // rest, or empty to skip normals
    std::span<glm::vec3> out_positions;    // may alias nothing above
    std::span<glm::vec3> out_normals;      // normals.size() entries

    // Sizes agree, every target has no deltas or one per vertex.
    Status validate() const;
    // False, writing nothing, unless those sizes agree (O(targets) checks).
    bool run() const;
};

// Linear blend skinning of all influences: p' = (sum_k w_k M[j_k]) p, n' = normalize of the
// blended matrix's linear part times n (exact for rotations and uniform scales, the usual
// approximation otherwise). Matrices must be affine; their bottom row is not read.
struct SkinningJob {
    std::span<const glm::mat4> skinning_matrices;
    std::uint32_t influences_per_vertex = 0;
    std::span<const std::uint16_t> joints;  // vertex count * influences_per_vertex
    std::span<const float> weights;         // vertex count * influences_per_vertex
    std::span<const glm::vec3> positions;
    std::span<const glm::vec3> normals;  // or empty to skip normals
    std::span<glm::vec3> out_positions;  // may be positions itself (in place)
    std::span<glm::vec3> out_normals;    // normals.size() entries; may be normals itself

    // Sizes agree and every joint index is below skinning_matrices.size() (reads every index: call
    // it when binding buffers, not every frame).
    Status validate() const;
    // AVX2+FMA when kernel_variant() is avx2_fma (latticeskin/common/cpu.h), otherwise
    // run_portable(). Both return false, writing nothing, unless the sizes agree (O(1) checks);
    // joint indices are trusted, as validate() found them.
    bool run() const;
    // Plain C++, the reference the SIMD path is tested against.
    bool run_portable() const;
};

// The two steps of the reference path for a whole primitive, shared by every caller that
// deforms a primitive (or a subset of one held as a Primitive) this way.
struct MorphedVertices {
    std::span<const glm::vec3> positions;
    std::span<const glm::vec3> normals;  // empty when normals were not asked for
};

// The primitive's rest vertices, or, when it has morph targets, those morphed by `weights` into
// the scratch spans (vertex_count() entries each; normals only when with_normals).
MorphedVertices morph_primitive(const Primitive& primitive, std::span<const float> weights,
                                bool with_normals, std::span<glm::vec3> scratch_positions,
                                std::span<glm::vec3> scratch_normals);

// Linear blend skinning of those vertices with the primitive's own influences; out_normals is
// empty exactly when source.normals is.
void skin_primitive(const Primitive& primitive, const MorphedVertices& source,
                    std::span<const glm::mat4> skinning_matrices,
                    std::span<glm::vec3> out_positions, std::span<glm::vec3> out_normals);

}  // namespace latticeskin::anim
