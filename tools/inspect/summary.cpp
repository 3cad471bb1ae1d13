#include "summary.h"

#include <set>

#include "latticeskin/common/status.h"

namespace latticeskin::inspect {

namespace {

std::string quoted_name(std::string_view name) {
    if (name.empty()) return "(unnamed)";
    std::string text(1, '"');
    text += name;
    text += '"';
    return text;
}

std::uint32_t primitive_count(const anim::Primitive& primitive) {
    const std::size_t per = primitive.topology == anim::Topology::triangles ? 3
                            : primitive.topology == anim::Topology::lines   ? 2
                                                                            : 1;
    return std::uint32_t(primitive.indices.size() / per);
}

std::vector<std::string> interpolations(const anim::AnimationClip& clip) {
    std::set<std::string> names;
    for (const anim::Track& track : clip.tracks)
        names.insert(anim::to_string(track.interpolation));
    return {names.begin(), names.end()};
}

std::string joined(const std::vector<std::string>& items) {
    std::string text;
    for (const std::string& item : items)
        text += (text.empty() ? "" : ", ") + item;
    return text.empty() ? "-" : text;
}

}  // namespace

Json summary_json(const std::string& path, const anim::Model& model,
                  const std::vector<std::string>& warnings) {
    const anim::Skeleton& skeleton = model.skeleton;
    Json out = Json::object();
    out["model"] = path;
    Json scenes = Json::array();
    for (const anim::Scene& scene : model.scenes) {
        Json roots = Json::array();
        for (const std::uint32_t root : scene.roots)
            roots.push_back(skeleton.source_nodes[root]);
        scenes.push_back({{"name", scene.name}, {"roots", std::move(roots)}});
    }
    out["defaultScene"] = model.default_scene;
    out["scenes"] = std::move(scenes);
    out["nodes"] = skeleton.joint_count();
    Json meshes = Json::array();
    for (const anim::Mesh& mesh : model.meshes) {
        Json primitives = Json::array();
        for (const anim::Primitive& primitive : mesh.primitives) {
            primitives.push_back({{"topology", anim::to_string(primitive.topology)},
                                  {"drawn", primitive.drawn()},
                                  {"vertices", primitive.vertex_count()},
                                  {"elements", primitive_count(primitive)},
                                  {"influencesPerVertex", primitive.influences.per_vertex},
                                  {"morphTargets", primitive.morph_targets.size()},
                                  {"material", primitive.material}});
        }
        meshes.push_back({{"name", mesh.name}, {"primitives", std::move(primitives)}});
    }
    out["meshes"] = std::move(meshes);
    Json instances = Json::array();
    for (const anim::MeshInstance& instance : model.mesh_instances) {
        instances.push_back({{"node", skeleton.source_nodes[instance.joint]},
                             {"mesh", instance.mesh},
                             {"skin", instance.skin}});
    }
    out["meshInstances"] = std::move(instances);
    Json skins = Json::array();
    for (const anim::Skin& skin : model.skins) {
        skins.push_back(
            {{"name", skin.name},
             {"joints", skin.joint_count()},
             {"skeleton", skin.skeleton_root >= 0
                              ? Json(skeleton.source_nodes[std::size_t(skin.skeleton_root)])
                              : Json(nullptr)}});
    }
    out["skins"] = std::move(skins);
    Json animations = Json::array();
    for (const anim::AnimationClip& clip : model.clips) {
        animations.push_back({{"name", clip.name},
                              {"duration", clip.duration},
                              {"channels", clip.tracks.size()},
                              {"interpolations", interpolations(clip)}});
    }
    out["animations"] = std::move(animations);
    out["materials"] = model.materials.size();
    out["textures"] = model.textures.size();
    out["images"] = model.images.size();
    out["warnings"] = warnings;
    return out;
}

std::string summary_text(const std::string& path, const anim::Model& model,
                         const std::vector<std::string>& warnings) {
    const anim::Skeleton& skeleton = model.skeleton;
    std::string text = "model: " + path + "\n";
    text += format("scenes: %zu (default %d)\n", model.scenes.size(), model.default_scene);
    for (std::size_t s = 0; s < model.scenes.size(); ++s) {
        std::vector<std::string> roots;
        for (const std::uint32_t root : model.scenes[s].roots) {
            roots.push_back(format("%u %s", skeleton.source_nodes[root],
                                   quoted_name(skeleton.names[root]).c_str()));
        }
        text += format("  scene %zu %s: roots %s\n", s, quoted_name(model.scenes[s].name).c_str(),
                       joined(roots).c_str());
    }
    text += format("nodes: %u\n", skeleton.joint_count());
    text += format("meshes: %zu\n", model.meshes.size());
    for (std::size_t m = 0; m < model.meshes.size(); ++m) {
        const anim::Mesh& mesh = model.meshes[m];
        text += format("  mesh %zu %s: %zu primitives, %u morph targets\n", m,
                       quoted_name(mesh.name).c_str(), mesh.primitives.size(),
                       mesh.morph_target_count());
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            const anim::Primitive& primitive = mesh.primitives[p];
            text += format(
                "    primitive %zu: %u vertices, %u %s%s, %u influences per vertex, material %d\n",
                p, primitive.vertex_count(), primitive_count(primitive),
                anim::to_string(primitive.topology), primitive.drawn() ? "" : " (not drawn)",
                primitive.influences.per_vertex, primitive.material);
        }
    }
    text += format("mesh instances: %zu\n", model.mesh_instances.size());
    for (const anim::MeshInstance& instance : model.mesh_instances) {
        text += format("  node %u %s: mesh %u, skin %d\n", skeleton.source_nodes[instance.joint],
                       quoted_name(skeleton.names[instance.joint]).c_str(), instance.mesh,
                       instance.skin);
    }
    text += format("skins: %zu\n", model.skins.size());
    for (std::size_t s = 0; s < model.skins.size(); ++s) {
        const anim::Skin& skin = model.skins[s];
        text += format("  skin %zu %s: %u joints\n", s, quoted_name(skin.name).c_str(),
                       skin.joint_count());
    }
    text += format("animations: %zu\n", model.clips.size());
    for (std::size_t c = 0; c < model.clips.size(); ++c) {
        const anim::AnimationClip& clip = model.clips[c];
        text += format("  animation %zu %s: %g s, %zu channels, %s\n", c,
                       quoted_name(clip.name).c_str(), double(clip.duration), clip.tracks.size(),
                       joined(interpolations(clip)).c_str());
    }
    text += format("materials: %zu, textures: %zu, images: %zu\n", model.materials.size(),
                   model.textures.size(), model.images.size());
    text += format("warnings: %zu\n", warnings.size());
    for (const std::string& warning : warnings)
        text += "  " + warning + "\n";
    return text;
}

}  // namespace latticeskin::inspect
