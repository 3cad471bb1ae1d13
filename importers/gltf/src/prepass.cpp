#include "prepass.h"
#include "latticeskin/common/memory.h"

#include <nlohmann/json.hpp>

#include <array>
#include <system_error>

#include "base64.h"

namespace latticeskin::gltf {

namespace {

using Json = nlohmann::json;

constexpr std::array<std::string_view, 1> kSupportedRequiredExtensions = {"KHR_mesh_quantization"};
// The data URI media types tinygltf 2.7.0 decodes.
constexpr std::array<std::string_view, 2> kBufferDataUris = {
    "data:application/octet-stream;base64,", "data:application/gltf-buffer;base64,"};
constexpr std::array<std::string_view, 5> kImageDataUris = {
    "data:image/png;base64,", "data:image/jpeg;base64,", "data:image/bmp;base64,",
    "data:image/gif;base64,", "data:application/octet-stream;base64,"};

int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
}

// A non-negative integer member; `fallback` when absent and not required.
Result<std::uint64_t> unsigned_member(const Json& object, const char* key, const std::string& where,
                                      bool required, std::uint64_t fallback = 0) {
    const auto it = object.find(key);
    if (it == object.end()) {
        if (required) return invalid_data(format("%s: %s is missing", where.c_str(), key));
        return fallback;
    }
    if (!it->is_number_integer() || it->get<std::int64_t>() < 0) {
        return invalid_data(format("%s: %s is not a non-negative integer", where.c_str(), key));
    }
    return it->get<std::uint64_t>();
}

const Json* array_member(const Json& root, const char* key) {
    const auto it = root.find(key);
    return it != root.end() && it->is_array() ? &*it : nullptr;
}

std::string_view data_uri_prefix(std::string_view uri, std::span<const std::string_view> accepted) {
    for (const std::string_view prefix : accepted) {
        if (uri.substr(0, prefix.size()) == prefix) return prefix;
    }
    return {};
}

// An external file named by `uri`: resolvable, present, not too large. Returns its size.
Result<std::uint64_t> check_external_file(const PrepassInput& input, std::string_view uri,
                                          const std::string& where) {
    if (!input.base_dir) {
        return invalid_argument(
            format("%s: external file \"%.*s\" cannot be read: loading from memory "
                   "without a base directory",
                   where.c_str(), int(uri.size()), uri.data()));
    }
    const std::string path = resolve_uri(*input.base_dir, uri);
    std::error_code error;
    const bool exists = std::filesystem::is_regular_file(path, error);
    if (!exists) {
        return io_error(
            format("%s: file \"%.*s\" not found", where.c_str(), int(uri.size()), uri.data()));
    }
    const std::uint64_t size = std::filesystem::file_size(path, error);
    if (error) {
        return io_error(format("%s: file \"%.*s\" cannot be read: %s", where.c_str(),
                               int(uri.size()), uri.data(), error.message().c_str()));
    }
    if (size > input.options->max_file_bytes) {
        return Status(StatusCode::out_of_memory,
                      format("%s: file \"%.*s\" has %llu bytes, more than the limit of %llu",
                             where.c_str(), int(uri.size()), uri.data(), (unsigned long long)size,
                             (unsigned long long)input.options->max_file_bytes));
    }
    return size;
}

Status check_required_extensions(const Json& root) {
    const Json* required = array_member(root, "extensionsRequired");
    if (required == nullptr) return {};
    for (const Json& name : *required) {
        if (!name.is_string()) return invalid_data("extensionsRequired holds a non-string");
        const std::string extension = name.get<std::string>();
        bool supported = false;
        for (const std::string_view known : kSupportedRequiredExtensions)
            supported |= extension == known;
        if (!supported) {
            return unsupported(
                format("extensionsRequired: \"%s\" is not supported", extension.c_str()));
        }
    }
    return {};
}

Status check_version(const Json& root) {
    const auto asset = root.find("asset");
    if (asset == root.end() || !asset->is_object()) return invalid_data("asset is missing");
    const auto version = asset->find("version");
    if (version == asset->end() || !version->is_string())
        return invalid_data("asset.version is missing");
    const std::string text = version->get<std::string>();
    if (text.substr(0, 2) != "2.") {
        return unsupported(format("asset.version \"%s\" is not 2.x", text.c_str()));
    }
    return {};
}

// Checks every buffer's data is there with its declared length; returns those lengths.
Result<Vector<std::uint64_t>> check_buffers(const Json& root, const PrepassInput& input) {
    Vector<std::uint64_t> lengths;
    const Json* buffers = array_member(root, "buffers");
    if (buffers == nullptr) return lengths;
    for (std::size_t i = 0; i < buffers->size(); ++i) {
        const std::string where = format("buffers[%zu]", i);
        const Json& buffer = (*buffers)[i];
        if (!buffer.is_object()) return invalid_data(where + ": not an object");
        const Result<std::uint64_t> length = unsigned_member(buffer, "byteLength", where, true);
        if (!length) return length.status();
        if (*length == 0) return invalid_data(where + ": byteLength is 0");
        lengths.push_back(*length);
        const auto uri_it = buffer.find("uri");
        if (uri_it == buffer.end()) {
            if (!input.glb || i != 0) return invalid_data(where + ": no uri");
            if (*length > input.glb_bin_size) {
                return invalid_data(format(
                    "%s: byteLength %llu exceeds the GLB BIN chunk (%llu bytes)", where.c_str(),
                    (unsigned long long)*length, (unsigned long long)input.glb_bin_size));
            }
            continue;
        }
        if (!uri_it->is_string()) return invalid_data(where + ": uri is not a string");
        const std::string uri = uri_it->get<std::string>();
        if (uri.substr(0, 5) == "data:") {
            const std::string_view prefix = data_uri_prefix(uri, kBufferDataUris);
            if (prefix.empty()) {
                return unsupported(where +
                                   ": data URI is not data:application/octet-stream;base64 or "
                                   "data:application/gltf-buffer;base64");
            }
            const std::uint64_t decoded =
                base64_decoded_size(std::string_view(uri).substr(prefix.size()));
            if (decoded != *length) {
                return invalid_data(format("%s: data URI holds %llu bytes, byteLength says %llu",
                                           where.c_str(), (unsigned long long)decoded,
                                           (unsigned long long)*length));
            }
            continue;
        }
        const Result<std::uint64_t> size = check_external_file(input, uri, where);
        if (!size) return size.status();
        // tinygltf 2.7.0 insists on the exact size.
        if (*size != *length) {
            return invalid_data(format("%s: file \"%s\" holds %llu bytes, byteLength says %llu",
                                       where.c_str(), uri.c_str(), (unsigned long long)*size,
                                       (unsigned long long)*length));
        }
    }
    return lengths;
}

Status check_buffer_views(const Json& root, const Vector<std::uint64_t>& buffer_lengths) {
    const Json* views = array_member(root, "bufferViews");
    if (views == nullptr) return {};
    for (std::size_t i = 0; i < views->size(); ++i) {
        const std::string where = format("bufferViews[%zu]", i);
        const Json& view = (*views)[i];
        if (!view.is_object()) return invalid_data(where + ": not an object");
        const Result<std::uint64_t> buffer = unsigned_member(view, "buffer", where, true);
        if (!buffer) return buffer.status();
        if (*buffer >= buffer_lengths.size()) {
            return invalid_data(format("%s: buffer %llu does not exist (%zu buffers)",
                                       where.c_str(), (unsigned long long)*buffer,
                                       buffer_lengths.size()));
        }
        const Result<std::uint64_t> offset = unsigned_member(view, "byteOffset", where, false);
        if (!offset) return offset.status();
        const Result<std::uint64_t> length = unsigned_member(view, "byteLength", where, true);
        if (!length) return length.status();
        const std::uint64_t available = buffer_lengths[*buffer];
        if (*offset > available || *length > available - *offset) {
            return invalid_data(
                format("%s: byteOffset %llu + byteLength %llu exceeds buffers[%llu] (%llu bytes)",
                       where.c_str(), (unsigned long long)*offset, (unsigned long long)*length,
                       (unsigned long long)*buffer, (unsigned long long)available));
        }
        if (view.contains("byteStride")) {
            const Result<std::uint64_t> stride = unsigned_member(view, "byteStride", where, true);
            if (!stride) return stride.status();
            if (*stride < 4 || *stride > 252 || *stride % 4 != 0) {
                return invalid_data(format("%s: byteStride %llu is not a multiple of 4 in [4, 252]",
                                           where.c_str(), (unsigned long long)*stride));
            }
        }
    }
    return {};
}

Status check_images(const Json& root, const PrepassInput& input) {
    const Json* images = array_member(root, "images");
    if (images == nullptr) return {};
    const Json* views = array_member(root, "bufferViews");
    const std::size_t view_count = views != nullptr ? views->size() : 0;
    for (std::size_t i = 0; i < images->size(); ++i) {
        const std::string where = format("images[%zu]", i);
        const Json& image = (*images)[i];
        if (!image.is_object()) return invalid_data(where + ": not an object");
        const auto uri_it = image.find("uri");
        if (uri_it == image.end()) {
            const Result<std::uint64_t> view = unsigned_member(image, "bufferView", where, true);
            if (!view) return view.status();
            if (*view >= view_count) {
                return invalid_data(format("%s: bufferView %llu does not exist (%zu buffer views)",
                                           where.c_str(), (unsigned long long)*view, view_count));
            }
            continue;
        }
        if (!uri_it->is_string()) return invalid_data(where + ": uri is not a string");
        const std::string uri = uri_it->get<std::string>();
        if (uri.substr(0, 5) == "data:") {
            if (data_uri_prefix(uri, kImageDataUris).empty()) {
                return unsupported(where + ": data URI is not base64 PNG, JPEG, BMP or GIF");
            }
            continue;
        }
        const Result<std::uint64_t> size = check_external_file(input, uri, where);
        if (!size) return size.status();
        if (*size == 0)
            return invalid_data(format("%s: file \"%s\" is empty", where.c_str(), uri.c_str()));
    }
    return {};
}

// tinygltf 2.7.0 requires skins[].inverseBindMatrices, which the spec makes optional (identity
// matrices when absent): gives such skins -1, which the conversion reads as absent.
bool mark_missing_inverse_binds(Json& root) {
    const auto skins = root.find("skins");
    if (skins == root.end() || !skins->is_array()) return false;
    bool modified = false;
    for (Json& skin : *skins) {
        if (skin.is_object() && !skin.contains("inverseBindMatrices")) {
            skin["inverseBindMatrices"] = -1;
            modified = true;
        }
    }
    return modified;
}

// Removes channels without target.node (the spec says to ignore them); returns whether any was.
bool drop_untargeted_channels(Json& root, PrepassOutput& output) {
    const auto animations = root.find("animations");
    if (animations == root.end() || !animations->is_array()) return false;
    bool modified = false;
    for (std::size_t a = 0; a < animations->size(); ++a) {
        Vector<std::uint32_t>& numbers = output.channel_numbers.emplace_back();
        Json& animation = (*animations)[a];
        if (!animation.is_object()) continue;
        const auto channels = animation.find("channels");
        if (channels == animation.end() || !channels->is_array()) continue;
        Json kept = Json::array();
        for (std::size_t c = 0; c < channels->size(); ++c) {
            const Json& channel = (*channels)[c];
            const bool targeted = channel.is_object() && channel.contains("target") &&
                                  channel["target"].is_object() &&
                                  channel["target"].contains("node");
            if (targeted) {
                kept.push_back(channel);
                numbers.push_back(std::uint32_t(c));
            } else {
                output.warnings.push_back(
                    format("animations[%zu].channels[%zu]: no target.node, channel skipped", a, c));
            }
        }
        if (kept.size() != channels->size()) {
            *channels = std::move(kept);
            modified = true;
        }
    }
    return modified;
}

}  // namespace

std::string resolve_uri(const std::filesystem::path& base_dir, std::string_view uri) {
    std::string decoded;
    for (std::size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+') {
            decoded += ' ';
        } else if (uri[i] == '%' && i + 2 < uri.size()) {
            decoded += char(hex_value(uri[i + 1]) << 4 | hex_value(uri[i + 2]));
            i += 2;
        } else {
            decoded += uri[i];
        }
    }
    const std::string base = base_dir.string();
    if (base.empty()) return decoded;
    return base.back() == '/' ? base + decoded : base + "/" + decoded;
}

Result<PrepassOutput> prepass(const PrepassInput& input) {
    Json root;
    try {
        root = Json::parse(input.json.begin(), input.json.end());
    } catch (const Json::exception& error) {
        // Syntax errors, and numbers beyond double (out_of_range.406: "1e999").
        return invalid_data(format("invalid JSON: %s", error.what()));
    }
    if (!root.is_object()) return invalid_data("the JSON root is not an object");
    LATTICESKIN_RETURN_IF_ERROR(check_version(root));
    LATTICESKIN_RETURN_IF_ERROR(check_required_extensions(root));
    const Result<Vector<std::uint64_t>> buffer_lengths = check_buffers(root, input);
    if (!buffer_lengths) return buffer_lengths.status();
    LATTICESKIN_RETURN_IF_ERROR(check_buffer_views(root, *buffer_lengths));
    LATTICESKIN_RETURN_IF_ERROR(check_images(root, input));

    PrepassOutput output;
    output.modified = drop_untargeted_channels(root, output);
    output.modified = mark_missing_inverse_binds(root) || output.modified;
    if (output.modified) output.json = root.dump();
    return output;
}

}  // namespace latticeskin::gltf
