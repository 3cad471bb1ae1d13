// Local-to-model: each joint's matrix in model space (the glTF scene's root space),
// model[j] = model[parent[j]] * local[j], in one pass thanks to the parents-first order.
#pragma once

#include <cstdint>
#include <span>

#include <glm/mat4x4.hpp>

#include "latticeskin/anim/transform.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

// Caller-owned spans; allocates nothing.
struct LocalToModelJob {
    std::span<const std::int32_t> parents;  // Skeleton::parents: parents[j] < j, or -1
    std::span<const Transform> locals;      // one per joint
    std::span<glm::mat4> model;             // output, one per joint
    // Joints before `from` keep the matrices `model` holds: after a pose job changed joint
    // `from`'s local (and maybe its descendants'), only the joints from it on are recomputed.
    std::uint32_t from = 0;

    // Sizes agree, parents come first, `from` is at most the joint count, every local is
    // finite with a unit rotation (within 1e-3).
    Status validate() const;
    // False unless the sizes agree and from <= the joint count; a joint whose parent does not
    // come before it stops the pass there (false, the joints before it written).
    bool run() const;
};

}  // namespace latticeskin::anim
