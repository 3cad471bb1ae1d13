// The least-squares fit of a skeletal lattice's coefficients (paper §6.2-6.3; the method and
// why it has this form: latticeskin/control/skeletal.h). Offline: one sparse Cholesky
// factorisation (Eigen) per fit, plus one per bone for the pruned refit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/status.h"
#include "latticeskin/control/skeletal.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::offline {

// Vertex -> bone influences, `per_vertex` (joint, weight) pairs per vertex (the layout of
// anim::SkinInfluences): zero weights are padding; a vertex's weights need not sum to one.
struct InfluenceView {
    std::uint32_t per_vertex = 0;
    std::span<const std::uint16_t> joints;  // vertex_count * per_vertex
    std::span<const float> weights;         // vertex_count * per_vertex

    std::size_t vertex_count() const { return per_vertex == 0 ? 0 : joints.size() / per_vertex; }
};

// Fits the coefficients. rest_positions and embeddings are the skinned vertices in bind space
// (the space the inverse bind matrices map from) and their embeddings in `lattice` (vertices
// outside it are left out); all three inputs have one entry per vertex and are read only.
// Errors: sizes that disagree, an embedding or joint out of range, no vertex inside, options out
// of range (invalid_argument), a system that is not positive definite (not_converged). The
// result has min(bones_per_point, joint_count) slots per control point and passes validate().
Result<control::SkeletalLatticeWeights> fit_skeletal_lattice(
    const lattice::Lattice& lattice, std::span<const glm::dvec3> rest_positions,
    std::span<const lattice::Embedding> embeddings, const InfluenceView& influences,
    std::uint32_t joint_count, const control::SkeletalFitOptions& options = {});

}  // namespace latticeskin::offline
