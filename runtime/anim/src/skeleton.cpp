#include "latticeskin/anim/skeleton.h"

#include <cmath>

#include "latticeskin/common/finite.h"

namespace latticeskin::anim {

std::uint32_t Skeleton::add_joint(std::string_view name, std::int32_t parent,
                                  const Transform& rest_local) {
    const std::uint32_t joint = joint_count();
    names.emplace_back(name);
    parents.push_back(parent);
    rest.push_back(rest_local);
    source_nodes.push_back(joint);
    joint_of_node.push_back(joint);
    return joint;
}

std::optional<std::uint32_t> Skeleton::find(std::string_view name) const {
    for (std::uint32_t joint = 0; joint < joint_count(); ++joint) {
        if (names[joint] == name) return joint;
    }
    return std::nullopt;
}

namespace {}  // namespace

Status Skeleton::validate() const {
    const std::size_t count = parents.size();
    if (names.size() != count || rest.size() != count || source_nodes.size() != count ||
        joint_of_node.size() != count) {
        return invalid_data(
            format("skeleton: %zu parents but %zu names, %zu rest transforms, %zu source nodes and "
                   "%zu node entries",
                   count, names.size(), rest.size(), source_nodes.size(), joint_of_node.size()));
    }
    for (std::size_t joint = 0; joint < count; ++joint) {
        const std::int32_t parent = parents[joint];
        if (parent < -1 || parent >= std::int32_t(joint)) {
            return invalid_data(format(
                "skeleton: joint %zu has parent %d, which does not come before it", joint, parent));
        }
        const std::uint32_t node = source_nodes[joint];
        if (node >= count || joint_of_node[node] != joint) {
            return invalid_data(
                format("skeleton: joint %zu has source node %u, which does not map back to it",
                       joint, node));
        }
        const Transform& local = rest[joint];
        const glm::quat& q = local.rotation;
        const float norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
        if (!is_finite(local.translation) || !is_finite(local.scale) || !std::isfinite(norm) ||
            std::abs(norm - 1.0f) > 1e-3f) {
            return invalid_data(format(
                "skeleton: joint %zu has a non-finite rest transform or a rotation of length %g",
                joint, double(norm)));
        }
    }
    return {};
}

}  // namespace latticeskin::anim
