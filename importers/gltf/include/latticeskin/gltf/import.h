// glTF 2.0 import (.gltf with external or data-URI buffers, and .glb) into the runtime's
// asset types. Bad files give a Status naming the file and the element, e.g.
// "model.gltf: meshes[0].primitives[0].indices: accessors[3]: element 7 is 40, beyond the 36
// vertices"; warnings (skipped channels, points and lines that are not drawn, ...) go to
// options.log. Nothing here throws.
//
// Markers (anim::Marker): an animation's "extras" may name instants on its timeline, e.g.
//   "extras": { "markers": [ { "time": 0.35, "name": "left_foot" }, ... ] }
// each with a finite time within [0, the clip's duration] (its latest key time) and a string
// name. A marker that is not so is skipped with a warning naming it (extras belong to the
// application, so they never fail an import); the writer stores markers the same way.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/log.h"
#include "latticeskin/common/status.h"

namespace latticeskin::gltf {

struct ImportOptions {
    LogSink log;
    // Largest .gltf/.glb and largest external buffer or image file read, in bytes.
    std::uint64_t max_file_bytes = std::uint64_t(1) << 30;
    // Largest accessor, in decoded values (count x components), and all accessors of a file
    // together with the morph weights of every mesh instance: a sparse accessor needs no data,
    // and many nodes can instance one mesh with many targets, so a tiny file could otherwise
    // ask for gigabytes. (Accessors with a buffer view must also fit in it, which is checked
    // before anything is allocated.)
    std::uint64_t max_accessor_values = std::uint64_t(1) << 26;
    std::uint64_t max_total_values = std::uint64_t(1) << 28;
    // Largest image, in pixels, from its header (checked before anything is decoded).
    std::uint64_t max_image_pixels = std::uint64_t(1) << 26;
};

// Imports a .gltf or .glb file (told apart by content, not by extension; anything that is
// neither, e.g. an image, is refused as "not a glTF or GLB file"). Messages name the file by its
// file name.
Result<anim::Model> import_file(const std::filesystem::path& path,
                                const ImportOptions& options = {});

// Imports a .gltf or .glb held in memory. `name` names it in messages; external buffers and
// images are looked up in `base_dir` (when empty, a file that needs them is refused).
Result<anim::Model> import_memory(std::span<const std::uint8_t> bytes, std::string_view name,
                                  const std::filesystem::path& base_dir = {},
                                  const ImportOptions& options = {});

}  // namespace latticeskin::gltf
