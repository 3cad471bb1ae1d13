#include "assemble.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <numeric>

namespace latticeskin::procedural {

Status assemble_model(anim::Model& model, anim::Primitive primitive, anim::Skin skin,
                      anim::AnimationClip clip, const std::string& name, const glm::vec4& color) {
    anim::SkinInfluences& influences = primitive.influences;
    const std::uint32_t k = influences.per_vertex;
    Vector<std::uint32_t> order(k);
    Vector<std::uint16_t> joints(k);
    Vector<float> weights(k);
    for (std::size_t n = 0; k > 1 && n < influences.weights.size(); n += k) {
        std::iota(order.begin(), order.end(), 0u);
        std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            return influences.weights[n + a] > influences.weights[n + b];
        });
        for (std::uint32_t i = 0; i < k; ++i) {
            joints[i] = influences.joints[n + order[i]];
            weights[i] = influences.weights[n + order[i]];
        }
        std::copy(joints.begin(), joints.end(), influences.joints.begin() + std::ptrdiff_t(n));
        std::copy(weights.begin(), weights.end(), influences.weights.begin() + std::ptrdiff_t(n));
    }
    glm::vec3 low(1e30f), high(-1e30f);
    for (const glm::vec3& p : primitive.positions) {
        low = glm::min(low, p);
        high = glm::max(high, p);
    }
    primitive.bounds_min = low;
    primitive.bounds_max = high;
    primitive.material = 0;

    anim::Material material;
    material.name = name;
    material.base_color_factor = color;
    model.materials.push_back(material);
    anim::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(std::move(primitive));
    model.meshes.push_back(std::move(mesh));
    skin.skeleton_root = 0;
    skin.name = name;
    model.skins.push_back(std::move(skin));
    // The mesh hangs from a node of its own, outside the skeleton, as exporters write it.
    const std::uint32_t mesh_node = model.skeleton.add_joint(name, -1, anim::Transform{});
    model.add_mesh_instance(mesh_node, 0, 0);
    if (!clip.tracks.empty()) model.clips.push_back(std::move(clip));
    Vector<std::uint32_t> roots;
    for (std::uint32_t j = 0; j < model.skeleton.joint_count(); ++j) {
        if (model.skeleton.parents[j] < 0) roots.push_back(j);
    }
    model.scenes.push_back(anim::Scene{String(name), roots});
    model.default_scene = 0;
    return model.validate();
}

}  // namespace latticeskin::procedural
