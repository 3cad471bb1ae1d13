// The asset bundle one glTF file becomes: skeleton, meshes, skins, clips, materials and
// images, immutable once built and shared (std::shared_ptr<const Model>) by any number of
// ModelInstances on any threads.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "latticeskin/anim/clip.h"
#include "latticeskin/anim/mesh.h"
#include "latticeskin/anim/skeleton.h"
#include "latticeskin/anim/skin.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

// A joint (node) that draws a mesh, optionally skinned. A skinned instance ignores its own
// joint's transform (glTF rule): its vertices go to model space through the skin only.
struct MeshInstance {
    std::uint32_t joint = 0;
    std::uint32_t mesh = 0;
    std::int32_t skin = -1;
    // Its morph weights are Pose::morph_weights[first_morph_weight ..
    // first_morph_weight + meshes[mesh].morph_target_count()).
    std::uint32_t first_morph_weight = 0;
};

struct Scene {
    String name;
    Vector<std::uint32_t> roots;  // joints
};

struct Model {
    Skeleton skeleton;
    Vector<Mesh> meshes;
    Vector<Skin> skins;
    Vector<AnimationClip> clips;
    Vector<MeshInstance> mesh_instances;  // in source node order
    Vector<float> rest_morph_weights;     // every instance's weights before animation
    Vector<Material> materials;
    Vector<Texture> textures;
    Vector<Image> images;
    Vector<Scene> scenes;
    std::int32_t default_scene = -1;

    // Index of the first clip called `name`.
    std::optional<std::uint32_t> find_clip(std::string_view name) const;

    // Appends a mesh instance and its rest morph weights (the mesh's defaults); for building
    // models in code.
    std::uint32_t add_mesh_instance(std::uint32_t joint, std::uint32_t mesh, std::int32_t skin);

    // Every index in range and every size consistent, all data finite, weights normalised:
    // what the runtime relies on. The importer guarantees it; call it on models built in code.
    // Messages name the element, e.g. "meshes[0].primitives[1]: 12 normals for 24 vertices".
    Status validate() const;
};

}  // namespace latticeskin::anim
