#include "dump.h"

#include <set>

#include "latticeskin/anim/instance.h"
#include "latticeskin/common/version.h"

namespace latticeskin::inspect {

namespace {

Json name_or_null(std::string_view name) {
    return name.empty() ? Json(nullptr) : Json(name);
}

Json matrix_json(const glm::mat4& matrix) {
    Json values = Json::array();
    for (int column = 0; column < 4; ++column) {
        for (int row = 0; row < 4; ++row)
            values.push_back(double(matrix[column][row]));
    }
    return values;
}

}  // namespace

Result<Json> dump(std::shared_ptr<const anim::Model> model, const DumpRequest& request,
                  Deformer& deformer) {
    anim::ModelInstance instance(model, 1);
    const anim::Skeleton& skeleton = model->skeleton;
    const bool animated = request.clip >= 0;
    const anim::AnimationClip* clip = animated ? &model->clips[std::size_t(request.clip)] : nullptr;

    Json out = Json::object();
    out["model"] = request.model_path;
    out["anim"] = request.clip;
    out["animName"] = animated ? name_or_null(clip->name) : Json(nullptr);
    out["duration"] = animated ? double(clip->duration) : 0.0;
    out["loop"] = "clamp";
    out["normalizedQuats"] = true;
    out["latticeskin"] = LATTICESKIN_VERSION_STRING;
    out["mode"] = request.mode;
    out["warnings"] = request.warnings;

    // Every skin joint once, in skin order.
    std::vector<std::uint32_t> skin_joints;
    std::set<std::uint32_t> listed;
    for (const anim::Skin& skin : model->skins) {
        for (const std::uint32_t joint : skin.joints) {
            if (listed.insert(joint).second) skin_joints.push_back(joint);
        }
    }

    Json times = Json::array();
    std::vector<glm::vec3> positions;
    for (const double t : request.times) {
        if (animated) {
            LATTICESKIN_RETURN_IF_ERROR(instance.animator().play(
                std::uint32_t(request.clip), anim::WrapMode::clamp, 1.0f, float(t)));
        } else {
            instance.animator().stop();
        }
        instance.evaluate();
        const std::span<const glm::mat4> matrices = instance.model_matrices();

        Json meshes = Json::array();
        for (std::uint32_t i = 0; i < model->mesh_instances.size(); ++i) {
            const anim::MeshInstance& mesh_instance = model->mesh_instances[i];
            const anim::Mesh& mesh = model->meshes[mesh_instance.mesh];
            for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
                positions.resize(mesh.primitives[p].vertex_count());
                LATTICESKIN_RETURN_IF_ERROR(deformer.deform(instance, i, p, positions));
                Json flat = Json::array();
                for (const glm::vec3& position : positions) {
                    flat.push_back(double(position.x));
                    flat.push_back(double(position.y));
                    flat.push_back(double(position.z));
                }
                meshes.push_back({{"name", name_or_null(mesh.name)},
                                  {"mesh", mesh_instance.mesh},
                                  {"node", skeleton.source_nodes[mesh_instance.joint]},
                                  {"primitive", p},
                                  {"skinned", mesh_instance.skin >= 0},
                                  {"count", positions.size()},
                                  {"positions", std::move(flat)}});
            }
        }
        Json joints = Json::array();
        for (const std::uint32_t joint : skin_joints) {
            joints.push_back({{"name", name_or_null(skeleton.names[joint])},
                              {"node", skeleton.source_nodes[joint]},
                              {"matrix", matrix_json(matrices[joint])}});
        }
        Json nodes = Json::array();
        for (std::uint32_t node = 0; node < skeleton.joint_count(); ++node) {
            const std::uint32_t joint = skeleton.joint_of_node[node];
            nodes.push_back({{"name", name_or_null(skeleton.names[joint])},
                             {"node", node},
                             {"matrix", matrix_json(matrices[joint])}});
        }
        times.push_back({{"t", t},
                         {"meshes", std::move(meshes)},
                         {"joints", std::move(joints)},
                         {"nodes", std::move(nodes)}});
    }
    out["times"] = std::move(times);
    return out;
}

}  // namespace latticeskin::inspect
