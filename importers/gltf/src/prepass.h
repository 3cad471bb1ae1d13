// A pass over the glTF JSON before tinygltf sees it, for what tinygltf 2.7.0 gets wrong or
// reports badly: animation channels without target.node are removed with a warning (tinygltf
// would drop them silently and leave an error string behind); unsupported required
// extensions, missing or short buffer and image files, bad data URIs and buffer views outside
// their buffers are refused with messages naming the element (tinygltf would read images out
// of bounds for the last one); skins without inverseBindMatrices, which tinygltf refuses, are
// marked so that the conversion uses identity matrices.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gltf/import.h"

namespace latticeskin::gltf {

struct PrepassInput {
    std::string_view json;
    bool glb = false;
    std::uint64_t glb_bin_size = 0;                 // size of the GLB BIN chunk
    std::optional<std::filesystem::path> base_dir;  // where external files are; none: refused
    const ImportOptions* options = nullptr;
};

struct PrepassOutput {
    std::string json;  // the JSON to parse, when `modified`
    bool modified = false;
    Vector<std::string> warnings;
    // Per animation, the original index of each channel kept (for messages).
    Vector<Vector<std::uint32_t>> channel_numbers;
};

Result<PrepassOutput> prepass(const PrepassInput& input);

// Where tinygltf looks for an external uri: percent-decoded, '+' as space, joined to base_dir
// with a '/' (never treated as absolute).
std::string resolve_uri(const std::filesystem::path& base_dir, std::string_view uri);

}  // namespace latticeskin::gltf
