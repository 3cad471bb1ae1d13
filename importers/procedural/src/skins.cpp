#include "latticeskin/procedural/skins.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>

namespace latticeskin::procedural {

namespace {

// The triangles [first, end) of `whole` with the vertices they use, in order of first use.
anim::Primitive part_of(const anim::Primitive& whole, std::size_t first, std::size_t end) {
    anim::Primitive part;
    part.topology = whole.topology;
    part.material = whole.material;
    const std::uint32_t per_vertex = whole.influences.per_vertex;
    part.influences.per_vertex = per_vertex;
    Vector<std::int64_t> index_of(whole.vertex_count(), -1);
    for (std::size_t i = 3 * first; i < 3 * end; ++i) {
        const std::uint32_t v = whole.indices[i];
        if (index_of[v] < 0) {
            index_of[v] = std::int64_t(part.positions.size());
            part.positions.push_back(whole.positions[v]);
            if (!whole.normals.empty()) part.normals.push_back(whole.normals[v]);
            if (!whole.tangents.empty()) part.tangents.push_back(whole.tangents[v]);
            if (!whole.uv0.empty()) part.uv0.push_back(whole.uv0[v]);
            if (!whole.uv1.empty()) part.uv1.push_back(whole.uv1[v]);
            if (!whole.colors.empty()) part.colors.push_back(whole.colors[v]);
            for (std::uint32_t k = 0; k < per_vertex; ++k) {
                part.influences.joints.push_back(whole.influences.joints[v * per_vertex + k]);
                part.influences.weights.push_back(whole.influences.weights[v * per_vertex + k]);
            }
        }
        part.indices.push_back(static_cast<std::uint32_t>(index_of[v]));
    }
    return part;
}

void set_bounds(anim::Primitive& primitive) {
    primitive.bounds_min = primitive.positions[0];
    primitive.bounds_max = primitive.positions[0];
    for (const glm::vec3& p : primitive.positions) {
        primitive.bounds_min = glm::min(primitive.bounds_min, p);
        primitive.bounds_max = glm::max(primitive.bounds_max, p);
    }
}

}  // namespace

Result<anim::Model> split_skins(const anim::Model& source, std::uint32_t parts, PartSkins skins) {
    const auto skinned =
        std::find_if(source.mesh_instances.begin(), source.mesh_instances.end(),
                     [](const anim::MeshInstance& instance) { return instance.skin >= 0; });
    if (skinned == source.mesh_instances.end()) {
        return invalid_argument("split skins: the model has no skinned mesh instance");
    }
    const anim::MeshInstance instance = *skinned;
    const anim::Mesh& mesh = source.meshes[instance.mesh];
    if (mesh.primitives.size() != 1 || mesh.morph_target_count() != 0) {
        return invalid_argument(
            format("split skins: meshes[%u] has %zu primitives and %u morph targets, not one "
                   "and none",
                   instance.mesh, mesh.primitives.size(), mesh.morph_target_count()));
    }
    const anim::Primitive& whole = mesh.primitives[0];
    const std::size_t triangles = whole.indices.size() / 3;
    if (parts == 0 || parts > triangles) {
        return invalid_argument(format("split skins: %u parts of %zu triangles", parts, triangles));
    }
    const anim::Skin& skin = source.skins[std::size_t(instance.skin)];
    const std::uint32_t joints = skin.joint_count();

    anim::Model model = source;
    const auto at = model.mesh_instances.begin() + (skinned - source.mesh_instances.begin());
    Vector<anim::MeshInstance> instances;
    for (std::uint32_t k = 0; k < parts; ++k) {
        anim::Primitive part = part_of(whole, triangles * k / parts, triangles * (k + 1) / parts);
        std::int32_t part_skin = instance.skin;
        if (k > 0 && skins != PartSkins::shared) {
            anim::Skin own = skin;
            own.name = skin.name + "-part" + std::to_string(k).c_str();
            if (skins == PartSkins::permuted) {
                // Joint i of the part's skin is joint order[i] of the mesh's.
                Vector<std::uint32_t> order(joints), renumbered(joints);
                for (std::uint32_t i = 0; i < joints; ++i)
                    order[i] = (joints - 1 - i + k) % joints;
                for (std::uint32_t i = 0; i < joints; ++i) {
                    own.joints[i] = skin.joints[order[i]];
                    own.inverse_bind_matrices[i] = skin.inverse_bind_matrices[order[i]];
                    renumbered[order[i]] = i;
                }
                for (std::uint16_t& joint : part.influences.joints)
                    joint = static_cast<std::uint16_t>(renumbered[joint]);
            } else if (skins == PartSkins::rebound) {
                const glm::vec3 offset(0.25f * float(k), 0.0f, 0.0f);
                for (glm::mat4& inverse_bind : own.inverse_bind_matrices)
                    inverse_bind = inverse_bind * glm::translate(glm::mat4(1.0f), offset);
                for (glm::vec3& p : part.positions)
                    p -= offset;
            } else {
                const std::uint32_t base = model.skeleton.joint_count();
                const anim::Skeleton& skeleton = source.skeleton;
                for (std::uint32_t j = 0; j < skeleton.joint_count(); ++j) {
                    const std::int32_t parent = skeleton.parents[j];
                    model.skeleton.add_joint(
                        (skeleton.names.empty() ? std::string("joint")
                                                : std::string(skeleton.names[j])) +
                            "-copy" + std::to_string(k),
                        parent < 0 ? -1 : parent + std::int32_t(base), skeleton.rest[j]);
                }
                for (std::uint32_t& joint : own.joints)
                    joint += base;
                if (own.skeleton_root >= 0) own.skeleton_root += std::int32_t(base);
            }
            model.skins.push_back(std::move(own));
            part_skin = static_cast<std::int32_t>(model.skins.size() - 1);
        }
        set_bounds(part);
        std::uint32_t part_mesh = instance.mesh;
        if (k == 0) {
            model.meshes[instance.mesh].primitives[0] = std::move(part);
        } else {
            part_mesh = static_cast<std::uint32_t>(model.meshes.size());
            model.meshes.push_back(
                {mesh.name + "-part" + std::to_string(k).c_str(), {std::move(part)}, {}});
        }
        instances.push_back({instance.joint, part_mesh, part_skin, 0});
    }
    model.mesh_instances.erase(at);
    model.mesh_instances.insert(
        model.mesh_instances.begin() + (skinned - source.mesh_instances.begin()), instances.begin(),
        instances.end());
    LATTICESKIN_RETURN_IF_ERROR(model.validate());
    return model;
}

}  // namespace latticeskin::procedural
