// A small glTF 2.0 writer: turns a Model (typically built in code) into a .gltf with an
// embedded data-URI buffer or into a .glb, so that tests, fuzz seeds and the default asset
// never need tinygltf. Every joint becomes a node (in source node order), with its rest TRS;
// meshes keep all attributes, morph targets and influences (float weights, ceil(n/4)
// JOINTS_n/WEIGHTS_n sets); skins, clips, materials, textures and images are written too.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::gltf {

enum class Container : std::uint8_t {
    gltf_embedded,  // JSON text, buffer as a base64 data URI
    glb,            // binary container, buffer in the BIN chunk
};

// The file's bytes. Refuses a model that fails Model::validate().
Result<Vector<std::uint8_t>> write_model(const anim::Model& model, Container container);

// Writes `path`: .glb as GLB; anything else as .gltf, with the buffer embedded or, when
// `external_buffer` is set, next to it as <stem>.bin.
Status write_model_file(const anim::Model& model, const std::filesystem::path& path,
                        bool external_buffer = false);

}  // namespace latticeskin::gltf
