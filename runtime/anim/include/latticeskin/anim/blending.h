// Blending poses: normal layers mixed by weight, then additive layers applied on top.
//
// Normal layers: per joint, translations and scales by weighted average, rotations by weighted
// sum in one hemisphere, normalised (nlerp). A layer's weight at joint j is weight * mask[j]
// (mask: joint_weights, or 1 everywhere when empty); the weights at a joint are relative, divided
// by their sum, so (1, 1) is an even mix and a masked layer shares its joints with the others;
// a joint no layer weighs takes the rest pose. Morph weights average with the layers' weights.
//
// Additive layers, in order, each the difference between its pose and a reference pose (the
// clip's first frame, say), scaled by w = weight * mask[j]:
//   translation += w (t - t_ref)
//   rotation     = rotation * slerp(identity, conj(q_ref) q, w)   (the delta in the joint's frame)
//   scale       *= mix(1, s / s_ref, w)
//   morph weight += weight (m - m_ref)
// so that a layer of weight 1 over a base equal to its reference gives back its own pose.
#pragma once

#include <span>

#include "latticeskin/anim/transform.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

struct BlendLayer {
    std::span<const Transform> locals;     // one per joint
    std::span<const float> morph_weights;  // the output's count
    float weight = 0.0f;                   // >= 0
    std::span<const float> joint_weights;  // empty, or one per joint in [0, 1]
};

struct AdditiveLayer {
    std::span<const Transform> locals;
    std::span<const Transform> reference;  // what counts as no change
    std::span<const float> morph_weights;
    std::span<const float> reference_morph_weights;
    float weight = 0.0f;  // >= 0 (above 1 exaggerates the difference)
    std::span<const float> joint_weights;
};

// Caller-owned spans; allocates nothing; the outputs may alias no input.
struct BlendingJob {
    std::span<const BlendLayer> layers;
    std::span<const AdditiveLayer> additive_layers;
    std::span<const Transform> rest;  // where no normal layer weighs a joint
    std::span<const float> rest_morph_weights;
    std::span<Transform> locals;  // output: rest.size() joints
    std::span<float> morph_weights;

    // Sizes agree with rest's, weights finite and >= 0, masks finite in [0, 1], reference
    // scales non-zero, no output aliasing an input. O(layers x joints).
    Status validate() const;
    // False, writing nothing, unless every size agrees and every weight is in range (O(layers)
    // checks; masks are trusted).
    bool run() const;
};

}  // namespace latticeskin::anim
