// A skin: which joints deform a mesh and the inverse bind matrices that bring the mesh's
// rest positions into each joint's space. Skinning matrix i = model(joints[i]) *
// inverse_bind_matrices[i] (see skinning.h).
#pragma once

#include <cstdint>
#include <string>
#include "latticeskin/common/memory.h"

#include <glm/mat4x4.hpp>

namespace latticeskin::anim {

struct Skin {
    String name;
    Vector<std::uint32_t> joints;             // skeleton joint indices
    Vector<glm::mat4> inverse_bind_matrices;  // one per joint (identity when absent)
    std::int32_t skeleton_root = -1;          // the source's `skeleton` joint, or -1

    std::uint32_t joint_count() const { return static_cast<std::uint32_t>(joints.size()); }
};

}  // namespace latticeskin::anim
