// The joint hierarchy. Every glTF node is a joint (so node animation and skinning share one
// machinery), stored parents first: parents[j] < j, which lets local-to-model run in one pass.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "latticeskin/anim/transform.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

struct Skeleton {
    Vector<String> names;                 // per joint; empty when the source had none
    Vector<std::int32_t> parents;         // per joint: parent joint (< j) or -1 for a root
    Vector<Transform> rest;               // per joint: local transform as authored
    Vector<std::uint32_t> source_nodes;   // per joint: its node index in the source file
    Vector<std::uint32_t> joint_of_node;  // inverse of source_nodes

    std::uint32_t joint_count() const { return static_cast<std::uint32_t>(parents.size()); }

    // Appends a joint whose source node index is its joint index; returns that index.
    std::uint32_t add_joint(std::string_view name, std::int32_t parent,
                            const Transform& rest_local);

    // The joint whose name is `name` (the first one, if several share it).
    std::optional<std::uint32_t> find(std::string_view name) const;

    // Sizes agree, parents come first, source_nodes is a permutation and joint_of_node its
    // inverse, rest transforms are finite with unit rotations.
    Status validate() const;
};

}  // namespace latticeskin::anim
