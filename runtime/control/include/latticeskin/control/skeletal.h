// Skeletal control of the lattice (paper §6.2, fitted by the DMFFD retargeting of §6.3): each
// control point is skinned by up to K bones with homogeneous 4-vector coefficients,
//
//     P_c = sum_k  M_{j(c,k)} * a_{c,k}        (M: a joint's skinning matrix, a: vec4)
//
// so that deforming the mesh by Eq. 1 with these control points reproduces the glTF's linear
// blend skinning as closely as the lattice allows.
//
// Why this form: the least-squares fit of the control points to the LBS result,
// P = B+ X with X_i = sum_j M_j (w_ij v_i, w_ij), is linear in the joint matrices, so it folds
// once, offline, into a_{c,j} = sum_i (B+)_{ci} w_ij (v_i, 1). The runtime then costs
// control points x K matrix-vector products, independent of the vertex count.
//
// The fit (offline::fit_skeletal_lattice, latticeskin/offline/skeletal_fit.h):
//  1. B is the vertices' Eq. 1 weights (vertices outside the lattice are left out);
//     a smoothness term lambda * |L a|^2 (second differences of the coefficient field along the
//     three lattice axes, across the seam of a periodic one, lambda relative to B's scale) keeps
//     each bone's field smooth and local, which makes pruning cheap; a rigid prior mu * |a - omega
//     (p, 1)|^2 pulls every control point toward being skinned rigidly like the vertices near it
//     (omega: their bone weights, spread over the grid to control points without vertices), so that
//     control points no vertex constrains follow the skeleton instead of swinging wildly (which
//     would ruin the instance bounds and the cage) — it barely moves the fit where vertices are;
//  2. every bone's field is solved with one sparse Cholesky factorisation of
//     B^T B + lambda L^T L + mu I;
//  3. each control point keeps the K bones with the largest weight |a.w|, and each bone's field
//     is solved again restricted to the control points that kept it (a local least-squares
//     refit, better than dropping coefficients);
//  4. the difference between (rest point, 1) and the sum of a control point's kept
//     coefficients goes to its strongest bone, so the bind pose reproduces the rest lattice and
//     any rigid or affine motion of the whole skeleton moves every control point by exactly
//     that motion.
#pragma once

#include <cstdint>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/control/controller.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::control {

// The fit's options (offline; a character asset records the ones it was built with).
struct SkeletalFitOptions {
    std::uint32_t bones_per_point = 8;  // K
    double smoothness = 1e-2;           // lambda, relative to trace(B^T B) / trace(L^T L)
    double rigid_prior = 1e-2;          // mu, relative to trace(B^T B) / control points
};

// Shared, immutable: K (joint, coefficient) slots per control point. Unused slots carry joint 0
// and a zero coefficient, so the runtime loop has no branches.
struct SkeletalLatticeWeights {
    lattice::LatticeDims dims;
    std::uint32_t joint_count = 0;
    std::uint32_t bones_per_point = 0;
    Vector<std::uint32_t> joints;    // point_count * bones_per_point
    Vector<glm::vec4> coefficients;  // point_count * bones_per_point

    std::size_t point_count() const { return dims.point_count(); }
    // Checks sizes, joint indices < joint_count and finite coefficients (e.g. after loading).
    Status validate() const;
};

// Per frame: the control points from the skinning matrices (joint world x inverse bind), one
// per joint of the skin. Inputs are the caller's (weights: a shared asset's); no allocation,
// single thread. Dispatched at run time (latticeskin/common/cpu.h): AVX2+FMA where the CPU has
// it, the build's target otherwise.
struct ControlPointSkinningJob {
    const SkeletalLatticeWeights* weights = nullptr;
    std::span<const glm::mat4> skinning_matrices;  // weights->joint_count
    std::span<glm::vec3> out;                      // weights->point_count()

    // What run() checks, the weights' own validate() (every slot) and finite matrices.
    Status validate() const;
    // False, writing nothing, unless weights is set and every size agrees (O(1) checks); joint
    // indices are trusted, as validate() found them.
    bool run() const;
};

// The skeleton as the bottom of a controller stack: overwrites the control points with
// ControlPointSkinningJob of the frame's joint matrices. Refers to weights it does not own (they
// belong to a shared asset that outlives the instance).
class SkeletalController final : public Controller {
public:
    explicit SkeletalController(const SkeletalLatticeWeights& weights) : weights_(&weights) {}

    const lattice::LatticeDims& dims() const override { return weights_->dims; }
    Status update(const ControlFrame& frame, std::span<glm::vec3> control_points) override;

private:
    const SkeletalLatticeWeights* weights_;
};

}  // namespace latticeskin::control
