// Turning a parsed tinygltf::Model into anim::Model, one glTF element kind per function.
// Messages name the element ("meshes[0].primitives[1]: ..."); import.cpp prefixes the file.
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gltf/import.h"

namespace latticeskin::gltf {

struct Context {
    const tinygltf::Model& gltf;
    const ImportOptions& options;
    std::string file;  // for messages
    // Per animation, the source index of each channel tinygltf kept (the pre-pass drops some).
    Vector<Vector<std::uint32_t>> channel_numbers;
    // Values decoded so far, against ImportOptions::max_total_values (the accessor decoder
    // counts them, and convert_nodes each instance's morph weights; conversion is otherwise
    // read-only, hence mutable).
    mutable std::uint64_t decoded_values = 0;

    void warn(std::string_view message) const;
};

// Where a primitive's largest joint index was found, to check it against every skin that
// deforms the primitive once nodes are known.
struct JointUse {
    std::uint32_t max_joint = 0;
    std::uint32_t set = 0;  // the JOINTS_n holding it
    std::uint32_t vertex = 0;
};

// images, textures (with their samplers) and materials
Status convert_materials(const Context& context, anim::Model& model);
// meshes; joint_uses[mesh][primitive] is filled for primitives with influences
Status convert_meshes(const Context& context, anim::Model& model,
                      Vector<Vector<JointUse>>& joint_uses);
// the node hierarchy (skeleton), skins, mesh instances and scenes; needs the meshes
Status convert_nodes(const Context& context, anim::Model& model,
                     const Vector<Vector<JointUse>>& joint_uses);
// animations; needs the nodes
Status convert_animations(const Context& context, anim::Model& model);

}  // namespace latticeskin::gltf
