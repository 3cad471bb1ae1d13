#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "accessor.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::gltf {

namespace {

constexpr std::uint32_t kUnassigned = std::numeric_limits<std::uint32_t>::max();

bool all_finite(const std::vector<double>& values) {
    for (const double value : values) {
        if (!std::isfinite(value)) return false;
    }
    return true;
}

Status rest_transform(const tinygltf::Node& node, std::size_t index, anim::Transform& out) {
    const auto check = [&](const std::vector<double>& values, const char* what,
                           std::size_t expected) -> Status {
        if (!values.empty() && values.size() != expected) {
            return invalid_data(format("nodes[%zu]: %s has %zu values, not %zu", index, what,
                                       values.size(), expected));
        }
        if (!all_finite(values))
            return invalid_data(format("nodes[%zu]: %s is not finite", index, what));
        return {};
    };
    LATTICESKIN_RETURN_IF_ERROR(check(node.matrix, "matrix", 16));
    LATTICESKIN_RETURN_IF_ERROR(check(node.translation, "translation", 3));
    LATTICESKIN_RETURN_IF_ERROR(check(node.rotation, "rotation", 4));
    LATTICESKIN_RETURN_IF_ERROR(check(node.scale, "scale", 3));
    if (!node.matrix.empty()) {
        const std::optional<anim::Transform> decomposed =
            anim::decompose(glm::make_mat4(node.matrix.data()));
        if (!decomposed) {
            return invalid_data(format(
                "nodes[%zu]: matrix is not decomposable to TRS (it shears or projects)", index));
        }
        out = *decomposed;
        return {};
    }
    if (!node.translation.empty()) {
        out.translation = glm::vec3(float(node.translation[0]), float(node.translation[1]),
                                    float(node.translation[2]));
    }
    if (!node.rotation.empty()) {
        const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        const double length = std::sqrt(glm::dot(q, q));
        if (!(length > 1e-12))
            return invalid_data(format("nodes[%zu]: rotation has zero length", index));
        out.rotation = glm::quat(q / length);
    }
    if (!node.scale.empty()) {
        out.scale = glm::vec3(float(node.scale[0]), float(node.scale[1]), float(node.scale[2]));
    }
    return {};
}

// Parents from children lists, refusing a node with two parents or a cycle; then a
// parents-first order (depth first from the roots, in node order).
Status hierarchy(const std::vector<tinygltf::Node>& nodes, Vector<std::int32_t>& parents,
                 Vector<std::uint32_t>& order) {
    const std::size_t count = nodes.size();
    parents.assign(count, -1);
    for (std::size_t n = 0; n < count; ++n) {
        for (const int child : nodes[n].children) {
            if (child < 0 || std::size_t(child) >= count) {
                return invalid_data(format(
                    "nodes[%zu].children: node %d does not exist (%zu nodes)", n, child, count));
            }
            if (std::size_t(child) == n)
                return invalid_data(format("nodes[%zu] is its own child", n));
            if (parents[std::size_t(child)] >= 0) {
                return invalid_data(format("nodes[%d] has two parents: nodes[%d] and nodes[%zu]",
                                           child, parents[std::size_t(child)], n));
            }
            parents[std::size_t(child)] = std::int32_t(n);
        }
    }
    order.clear();
    order.reserve(count);
    Vector<std::uint32_t> stack;
    for (std::size_t root = 0; root < count; ++root) {
        if (parents[root] >= 0) continue;
        stack.push_back(std::uint32_t(root));
        while (!stack.empty()) {
            const std::uint32_t node = stack.back();
            stack.pop_back();
            order.push_back(node);
            const std::vector<int>& children = nodes[node].children;
            for (auto it = children.rbegin(); it != children.rend(); ++it)
                stack.push_back(std::uint32_t(*it));
        }
    }
    if (order.size() != count) {
        Vector<bool> reached(count, false);
        for (const std::uint32_t node : order)
            reached[node] = true;
        for (std::size_t n = 0; n < count; ++n) {
            if (!reached[n])
                return invalid_data(
                    format("nodes[%zu]: the node hierarchy has a cycle through it", n));
        }
    }
    return {};
}

// glTF "Joint Hierarchy": a skin's joints MUST have a common root, a node that is an
// ancestor-or-self of every joint (a joint itself or not); `skeleton`, when given, MUST be that
// root or an ancestor of it; and joints are listed once (skin.schema.json: uniqueItems).
// Joints in separate node trees, or a `skeleton` elsewhere, mean the file does not say which
// node carries the skeleton as a whole, so it is refused rather than guessed. (The rule that
// the root belongs to the skinned node's scene is not checked: every node is posed whatever
// the scene, so it changes nothing this runtime computes.)
// Skeleton joints are numbered in depth-first preorder, so the joints with the lowest and the
// highest number span all the others: their common root is every joint's.
Status check_joint_hierarchy(const anim::Skeleton& skeleton, const tinygltf::Skin& source,
                             const anim::Skin& skin, const std::string& where) {
    Vector<std::uint32_t> sorted = skin.joints;
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    const auto position = [&](std::uint32_t joint, std::size_t after = 0) {
        std::size_t j = after;
        while (skin.joints[j] != joint)
            ++j;
        return j;
    };
    if (twice != sorted.end()) {
        const std::size_t first = position(*twice);
        const std::size_t second = position(*twice, first + 1);
        return invalid_data(format("%s.joints[%zu]: nodes[%d] is already joints[%zu]",
                                   where.c_str(), second, source.joints[second], first));
    }
    std::int32_t low = std::int32_t(sorted.front());
    std::int32_t high = std::int32_t(sorted.back());
    while (low != high && low >= 0 && high >= 0) {
        if (high > low)
            high = skeleton.parents[std::size_t(high)];
        else
            low = skeleton.parents[std::size_t(low)];
    }
    if (low < 0 || high < 0) {
        const std::size_t a = position(sorted.front());
        const std::size_t b = position(sorted.back());
        return invalid_data(
            format("%s: joints[%zu] (nodes[%d]) and joints[%zu] (nodes[%d]) are "
                   "in separate node trees: the joints have no common root",
                   where.c_str(), std::min(a, b), source.joints[std::min(a, b)], std::max(a, b),
                   source.joints[std::max(a, b)]));
    }
    if (skin.skeleton_root >= 0) {
        std::int32_t up = low;
        while (up > skin.skeleton_root)
            up = skeleton.parents[std::size_t(up)];
        if (up != skin.skeleton_root) {
            return invalid_data(
                format("%s: skeleton nodes[%d] is neither the joints' common root nodes[%u] nor "
                       "an ancestor of it",
                       where.c_str(), source.skeleton, skeleton.source_nodes[std::size_t(low)]));
        }
    }
    return {};
}

Status convert_skin(const Context& context, std::size_t index, const anim::Skeleton& skeleton,
                    anim::Skin& skin) {
    const Vector<std::uint32_t>& joint_of_node = skeleton.joint_of_node;
    const tinygltf::Skin& source = context.gltf.skins[index];
    const std::string where = format("skins[%zu]", index);
    skin.name = source.name;
    if (source.joints.empty()) return invalid_data(where + ": no joints");
    if (source.joints.size() > 65536) {
        return unsupported(
            format("%s: %zu joints (at most 65536)", where.c_str(), source.joints.size()));
    }
    for (std::size_t j = 0; j < source.joints.size(); ++j) {
        const int node = source.joints[j];
        if (node < 0 || std::size_t(node) >= joint_of_node.size()) {
            return invalid_data(format("%s.joints[%zu]: node %d does not exist (%zu nodes)",
                                       where.c_str(), j, node, joint_of_node.size()));
        }
        skin.joints.push_back(joint_of_node[std::size_t(node)]);
    }
    if (source.skeleton >= 0) {
        if (std::size_t(source.skeleton) >= joint_of_node.size()) {
            return invalid_data(
                format("%s: skeleton node %d does not exist", where.c_str(), source.skeleton));
        }
        skin.skeleton_root = std::int32_t(joint_of_node[std::size_t(source.skeleton)]);
    }
    LATTICESKIN_RETURN_IF_ERROR(check_joint_hierarchy(skeleton, source, skin, where));
    skin.inverse_bind_matrices.assign(source.joints.size(), glm::mat4(1.0f));
    if (source.inverseBindMatrices < 0) return {};
    Unpacked<float> matrices;
    Status status = unpack_accessor(
        context, source.inverseBindMatrices,
        AccessorUse{"inverseBindMatrices", kMat4, ComponentRule::floating}, matrices);
    if (status.ok() && matrices.count < source.joints.size()) {
        status =
            invalid_data(format("accessors[%d]: %u matrices for %zu joints",
                                source.inverseBindMatrices, matrices.count, source.joints.size()));
    }
    if (!status.ok()) return status.with_context(where + ".inverseBindMatrices: ");
    for (std::size_t j = 0; j < source.joints.size(); ++j) {
        const glm::mat4 m = glm::make_mat4(matrices.values.data() + 16 * j);
        const glm::vec4 bottom(m[0][3], m[1][3], m[2][3], m[3][3]);
        if (glm::length(bottom - glm::vec4(0, 0, 0, 1)) > 1e-5f) {
            return invalid_data(format(
                "%s: inverseBindMatrices[%zu] has bottom row (%g, %g, %g, %g), not (0, 0, 0, 1)",
                where.c_str(), j, double(bottom.x), double(bottom.y), double(bottom.z),
                double(bottom.w)));
        }
        const glm::mat3 linear(m);
        const double scale =
            double(glm::length(linear[0])) * glm::length(linear[1]) * glm::length(linear[2]);
        if (!(std::abs(double(glm::determinant(linear))) > 1e-9 * scale) || scale == 0.0) {
            return invalid_data(
                format("%s: inverseBindMatrices[%zu] is not invertible", where.c_str(), j));
        }
        skin.inverse_bind_matrices[j] = m;
    }
    return {};
}

Status convert_instance(const Context& context, std::size_t n,
                        const Vector<Vector<JointUse>>& joint_uses, anim::Model& model) {
    const tinygltf::Node& node = context.gltf.nodes[n];
    if (std::size_t(node.mesh) >= model.meshes.size()) {
        return invalid_data(format("nodes[%zu]: mesh %d does not exist (%zu meshes)", n, node.mesh,
                                   model.meshes.size()));
    }
    const anim::Mesh& mesh = model.meshes[std::size_t(node.mesh)];
    int skin = node.skin;
    if (skin >= 0) {
        if (std::size_t(skin) >= model.skins.size()) {
            return invalid_data(format("nodes[%zu]: skin %d does not exist (%zu skins)", n, skin,
                                       model.skins.size()));
        }
        std::size_t with_influences = 0;
        for (const anim::Primitive& primitive : mesh.primitives)
            with_influences += !primitive.influences.empty();
        if (with_influences == 0) {
            context.warn(
                format("nodes[%zu]: skins[%d] ignored, meshes[%d] has no JOINTS_n/WEIGHTS_n", n,
                       skin, node.mesh));
            skin = -1;
        }
    }
    if (skin >= 0) {
        const std::uint32_t joint_count = model.skins[std::size_t(skin)].joint_count();
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            if (mesh.primitives[p].influences.empty()) {
                return invalid_data(
                    format("nodes[%zu]: skins[%d] deforms meshes[%d].primitives[%zu], which has no "
                           "JOINTS_0/WEIGHTS_0",
                           n, skin, node.mesh, p));
            }
            const JointUse& use = joint_uses[std::size_t(node.mesh)][p];
            if (use.max_joint >= joint_count) {
                return invalid_data(format(
                    "nodes[%zu]: meshes[%d].primitives[%zu].attributes.JOINTS_%u: vertex %u uses "
                    "joint %u, but skins[%d] has %u joints",
                    n, node.mesh, p, use.set, use.vertex, use.max_joint, skin, joint_count));
            }
        }
    }
    if (!node.weights.empty() && node.weights.size() != mesh.morph_target_count()) {
        return invalid_data(format("nodes[%zu]: %zu weights for the %u morph targets of meshes[%d]",
                                   n, node.weights.size(), mesh.morph_target_count(), node.mesh));
    }
    if (!all_finite(node.weights))
        return invalid_data(format("nodes[%zu]: weights are not finite", n));
    // Each instance has its own morph weights (at rest, and in every pose of every instance):
    // they count against the file's budget, or many nodes instancing a mesh with many targets
    // would make a small file ask for gigabytes.
    context.decoded_values += mesh.morph_target_count();
    if (context.decoded_values > context.options.max_total_values) {
        return Status(StatusCode::out_of_memory,
                      format("nodes[%zu]: the file's accessors and morph weights exceed the limit "
                             "of %llu values in all",
                             n, (unsigned long long)context.options.max_total_values));
    }
    const std::uint32_t instance =
        model.add_mesh_instance(model.skeleton.joint_of_node[n], std::uint32_t(node.mesh), skin);
    const std::uint32_t first = model.mesh_instances[instance].first_morph_weight;
    for (std::size_t t = 0; t < node.weights.size(); ++t)
        model.rest_morph_weights[first + t] = float(node.weights[t]);
    return {};
}

}  // namespace

Status convert_nodes(const Context& context, anim::Model& model,
                     const Vector<Vector<JointUse>>& joint_uses) {
    const tinygltf::Model& gltf = context.gltf;
    const std::size_t count = gltf.nodes.size();
    Vector<std::int32_t> parents;
    Vector<std::uint32_t> order;
    LATTICESKIN_RETURN_IF_ERROR(hierarchy(gltf.nodes, parents, order));

    anim::Skeleton& skeleton = model.skeleton;
    skeleton.joint_of_node.assign(count, kUnassigned);
    for (std::uint32_t joint = 0; joint < order.size(); ++joint)
        skeleton.joint_of_node[order[joint]] = joint;
    for (std::uint32_t joint = 0; joint < order.size(); ++joint) {
        const std::uint32_t node = order[joint];
        anim::Transform rest;
        LATTICESKIN_RETURN_IF_ERROR(rest_transform(gltf.nodes[node], node, rest));
        skeleton.names.emplace_back(gltf.nodes[node].name);
        skeleton.parents.push_back(
            parents[node] < 0 ? -1
                              : std::int32_t(skeleton.joint_of_node[std::size_t(parents[node])]));
        skeleton.rest.push_back(rest);
        skeleton.source_nodes.push_back(node);
    }

    for (std::size_t s = 0; s < gltf.skins.size(); ++s) {
        anim::Skin skin;
        LATTICESKIN_RETURN_IF_ERROR(convert_skin(context, s, skeleton, skin));
        model.skins.push_back(std::move(skin));
    }
    for (std::size_t n = 0; n < count; ++n) {
        if (gltf.nodes[n].mesh >= 0)
            LATTICESKIN_RETURN_IF_ERROR(convert_instance(context, n, joint_uses, model));
    }

    for (std::size_t s = 0; s < gltf.scenes.size(); ++s) {
        anim::Scene scene;
        scene.name = gltf.scenes[s].name;
        for (const int node : gltf.scenes[s].nodes) {
            if (node < 0 || std::size_t(node) >= count) {
                return invalid_data(
                    format("scenes[%zu]: node %d does not exist (%zu nodes)", s, node, count));
            }
            if (parents[std::size_t(node)] >= 0) {
                context.warn(format("scenes[%zu]: nodes[%d] is not a root node", s, node));
            }
            scene.roots.push_back(skeleton.joint_of_node[std::size_t(node)]);
        }
        model.scenes.push_back(std::move(scene));
    }
    if (gltf.defaultScene >= std::int64_t(gltf.scenes.size())) {
        return invalid_data(
            format("scene %d does not exist (%zu scenes)", gltf.defaultScene, gltf.scenes.size()));
    }
    model.default_scene = std::max(gltf.defaultScene, -1);
    return {};
}

}  // namespace latticeskin::gltf
