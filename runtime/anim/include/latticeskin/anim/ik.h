// Inverse kinematics as pose jobs, run between blending and the skinning matrices (a
// PoseHook, instance.h): each reads the model matrices of the pose (LocalToModelJob) and
// corrects joint rotations in its locals so that a chain reaches, or aims at, a target. The
// caller then recomputes the model matrices from the first corrected joint
// (LocalToModelJob::from) before the next job reads them.
//
// Positions and directions are in model space; a joint's own axes are in its local frame (the
// frame of its model matrix). Exact for chains whose model matrices are rotations with a
// uniform positive scale, which is what rigged characters have. Caller-owned spans; no
// allocation; validate() checks everything, run() only what it needs not to read or write out
// of bounds and returns false (changing nothing) when that fails.
#pragma once

#include <cstdint>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/anim/transform.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

// Two-bone IK (an arm, a leg): turns the mid joint about its hinge so that the chain spans the
// distance to the target, then the start joint so that the end joint lands on the target with
// the mid joint on the pole's side of the start-target line.
//  - Reach is clamped: a target beyond the chain's length stretches it straight towards the
//    target; one closer than |upper - lower| folds it as far as it goes.
//  - Soft limit: with soft < 1, beyond soft * length the reached distance approaches the full
//    length smoothly, L - (L - d_s) exp(-(d - d_s) / (L - d_s)) with d_s = soft * L, so the
//    chain never snaps straight.
//  - The hinge turns by the smaller angle that gives the distance (continuity with the pose);
//    a straight chain bends by a positive turn about mid_axis.
//  - weight scales both corrections' angles (0: the pose as it was, 1: the full solve).
struct TwoBoneIkJob {
    std::span<const std::int32_t> parents;  // Skeleton::parents (validate: the chain's ancestry)
    std::span<const glm::mat4> model;       // the pose's model matrices
    std::span<Transform> locals;            // start's and mid's rotations are corrected
    std::uint32_t start_joint = 0;          // shoulder, hip
    std::uint32_t mid_joint = 0;            // elbow, knee: a descendant of start
    std::uint32_t end_joint = 0;            // wrist, ankle: a descendant of mid
    glm::vec3 target{0.0f};
    glm::vec3 pole{0.0f, 0.0f, 1.0f};      // the side the mid joint goes to
    glm::vec3 mid_axis{0.0f, 0.0f, 1.0f};  // the mid joint's hinge, in its local frame
    float weight = 1.0f;                   // [0, 1]
    float soft = 1.0f;                     // (0, 1]; 1: no softening
    bool* reached = nullptr;  // optional: set to whether the end joint lands on the target

    Status validate() const;
    bool run() const;
};

// Aim (look-at) over a chain of up to kMaxAimChain joints, from the one nearest the root to the
// one that carries the aim axes (spine, neck, head): each joint but the last turns by
// chain_share of what would aim the last joint's forward ray at the target from it, and the
// last joint completes the aim, then twists about the line to the target so that its up axis
// lies on the pole's side. The ray starts at `offset` in the last joint's frame (the eyes):
// when the target is nearer than the ray passes by the joint, the ray's direction is aimed
// instead. weight scales every turn (0: the pose as it was).
inline constexpr std::size_t kMaxAimChain = 8;

struct AimJob {
    std::span<const std::int32_t> parents;  // validate: each chain joint an ancestor of the next
    std::span<const glm::mat4> model;
    std::span<Transform> locals;           // the chain joints' rotations are corrected
    std::span<const std::uint32_t> chain;  // 1..kMaxAimChain joints, root-most first
    glm::vec3 target{0.0f};
    glm::vec3 forward{0.0f, 0.0f, 1.0f};  // last joint's frame: what points at the target
    glm::vec3 up{0.0f, 1.0f, 0.0f};       // last joint's frame
    glm::vec3 offset{0.0f};               // last joint's frame: the ray's origin
    glm::vec3 pole{0.0f, 1.0f, 0.0f};     // model space; zero: no twist
    float chain_share = 0.5f;             // (0, 1]
    float weight = 1.0f;                  // [0, 1]
    bool* reached = nullptr;              // optional: whether the ray passes through the target

    Status validate() const;
    bool run() const;
};

}  // namespace latticeskin::anim
