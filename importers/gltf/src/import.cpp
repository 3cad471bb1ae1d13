#include "latticeskin/gltf/import.h"
#include "latticeskin/common/memory.h"

#include <stb_image.h>
#include <tiny_gltf.h>

#include <fstream>
#include <new>
#include <system_error>

#include "convert.h"
#include "glb.h"
#include "prepass.h"

namespace latticeskin::gltf {

void Context::warn(std::string_view message) const {
    options.log.warn(file + ": " + std::string(message));
}

namespace {

// tinygltf's image callback: keep the encoded bytes and read only the header, so that a
// declared size is checked (convert_materials) before any pixel memory exists.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
    image->image.assign(bytes, bytes + size);
    int width = 0;
    int height = 0;
    int channels = 0;
    if (size > 0 && stbi_info_from_memory(bytes, size, &width, &height, &channels) == 1) {
        image->width = width;
        image->height = height;
        image->component = channels;
    } else {
        image->width = image->height = image->component = 0;
    }
    return true;
}

// The first line of a tinygltf message, for a one-line Status.
std::string first_line(const std::string& text) {
    std::string line = text.substr(0, text.find('\n'));
    while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
        line.pop_back();
    return line;
}

void forward_lines(const Context& context, const std::string& text) {
    std::size_t start = 0;
    while (start < text.size()) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        if (end > start) context.warn("tinygltf: " + text.substr(start, end - start));
        start = end + 1;
    }
}

// Whether the bytes can be a glTF document: JSON text starting with an object or an array (after
// an optional UTF-8 byte order mark and whitespace), so that the parser's verdict is about a
// broken glTF, not about a file of another kind.
bool looks_like_json(std::span<const std::uint8_t> bytes) {
    std::size_t at = 0;
    if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) at = 3;
    while (at < bytes.size() &&
           (bytes[at] == ' ' || bytes[at] == '\t' || bytes[at] == '\n' || bytes[at] == '\r'))
        ++at;
    return at < bytes.size() && (bytes[at] == '{' || bytes[at] == '[');
}

Result<anim::Model> import_unchecked(std::span<const std::uint8_t> bytes, const std::string& name,
                                     const std::optional<std::filesystem::path>& base_dir,
                                     const ImportOptions& options) {
    if (bytes.size() > options.max_file_bytes) {
        return Status(StatusCode::out_of_memory,
                      format("%zu bytes, more than the limit of %llu", bytes.size(),
                             (unsigned long long)options.max_file_bytes));
    }
    const bool glb = is_glb(bytes);
    if (bytes.empty()) return invalid_data("not a glTF or GLB file (it is empty)");
    if (!glb && !looks_like_json(bytes)) {
        return invalid_data(
            "not a glTF or GLB file (it starts with neither the GLB magic \"glTF\" nor JSON)");
    }
    PrepassInput input;
    input.base_dir = base_dir;
    input.options = &options;
    input.glb = glb;
    GlbChunks chunks;
    if (glb) {
        Result<GlbChunks> parsed = parse_glb(bytes);
        if (!parsed) return parsed.status();
        chunks = *parsed;
        input.json = chunks.json;
        input.glb_bin_size = chunks.bin.size();
    } else {
        input.json = std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    }
    Result<PrepassOutput> pre = prepass(input);
    if (!pre) return pre.status();

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keep_encoded_image, nullptr);
    tinygltf::Model gltf;
    std::string error;
    std::string warning;
    const std::string base = base_dir ? base_dir->string() : std::string();
    bool loaded = false;
    if (glb) {
        Vector<std::uint8_t> rebuilt;
        std::span<const std::uint8_t> glb_bytes = bytes;
        if (pre->modified) {
            rebuilt = make_glb(pre->json, chunks.bin);
            glb_bytes = rebuilt;
        }
        loaded = loader.LoadBinaryFromMemory(&gltf, &error, &warning, glb_bytes.data(),
                                             static_cast<unsigned int>(glb_bytes.size()), base);
    } else {
        const std::string_view json = pre->modified ? std::string_view(pre->json) : input.json;
        loaded = loader.LoadASCIIFromString(&gltf, &error, &warning, json.data(),
                                            static_cast<unsigned int>(json.size()), base);
    }
    Context context{gltf, options, name, std::move(pre->channel_numbers), 0};
    // tinygltf may return true and still leave an error behind (it then dropped something).
    if (!loaded || !error.empty()) {
        return invalid_data("tinygltf: " +
                            first_line(error.empty() ? std::string("load failed") : error));
    }
    for (const std::string& message : pre->warnings)
        context.warn(message);
    forward_lines(context, warning);

    anim::Model model;
    Vector<Vector<JointUse>> joint_uses;
    LATTICESKIN_RETURN_IF_ERROR(convert_materials(context, model));
    LATTICESKIN_RETURN_IF_ERROR(convert_meshes(context, model, joint_uses));
    LATTICESKIN_RETURN_IF_ERROR(convert_nodes(context, model, joint_uses));
    LATTICESKIN_RETURN_IF_ERROR(convert_animations(context, model));
    Status valid = model.validate();
    if (!valid.ok())
        return valid.with_context("imported model fails validation (a latticeskin bug): ");
    return model;
}

Result<anim::Model> import_bytes(std::span<const std::uint8_t> bytes, const std::string& name,
                                 const std::optional<std::filesystem::path>& base_dir,
                                 const ImportOptions& options) {
    // tinygltf and nlohmann_json throw (on bad_alloc at least): nothing may leave this function.
    Result<anim::Model> result = invalid_data("unknown error");
    try {
        result = import_unchecked(bytes, name, base_dir, options);
    } catch (const std::bad_alloc&) {
        result = Status(StatusCode::out_of_memory, "out of memory while importing");
    } catch (const std::exception& exception) {
        result = invalid_data(format("import failed: %s", exception.what()));
    } catch (...) {
        result = invalid_data("import failed with an unknown exception");
    }
    if (!result.ok()) {
        Status status = result.status();
        return status.with_context(name + ": ");
    }
    return result;
}

}  // namespace

Result<anim::Model> import_file(const std::filesystem::path& path, const ImportOptions& options) {
    const std::string name = path.filename().string();
    Vector<std::uint8_t> bytes;
    try {
        std::error_code error;
        const std::uint64_t size = std::filesystem::file_size(path, error);
        if (error)
            return io_error(format("%s: cannot read: %s", name.c_str(), error.message().c_str()));
        if (size > options.max_file_bytes) {
            return Status(
                StatusCode::out_of_memory,
                format("%s: %llu bytes, more than the limit of %llu", name.c_str(),
                       (unsigned long long)size, (unsigned long long)options.max_file_bytes));
        }
        std::ifstream file(path, std::ios::binary);
        bytes.resize(size);
        if (!file || !file.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size))) {
            return io_error(format("%s: cannot read the file", name.c_str()));
        }
    } catch (const std::bad_alloc&) {
        return Status(StatusCode::out_of_memory, name + ": out of memory while reading the file");
    } catch (const std::exception& exception) {
        return io_error(format("%s: cannot read: %s", name.c_str(), exception.what()));
    }
    std::filesystem::path base_dir = path.parent_path();
    if (base_dir.empty()) base_dir = ".";
    return import_bytes(bytes, name, base_dir, options);
}

Result<anim::Model> import_memory(std::span<const std::uint8_t> bytes, std::string_view name,
                                  const std::filesystem::path& base_dir,
                                  const ImportOptions& options) {
    std::optional<std::filesystem::path> base;
    if (!base_dir.empty()) base = base_dir;
    return import_bytes(bytes, std::string(name), base, options);
}

}  // namespace latticeskin::gltf
