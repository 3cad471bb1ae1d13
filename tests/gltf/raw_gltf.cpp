#include "raw_gltf.h"

#include <unistd.h>
#include <atomic>

namespace latticeskin::test {

RawGltf::RawGltf() {
    json = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}};
}

int RawGltf::view(const void* data, std::size_t size, int stride) {
    bin.resize((bin.size() + 3) & ~std::size_t(3), 0);
    nlohmann::json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (stride != 0) view["byteStride"] = stride;
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    bin.insert(bin.end(), bytes, bytes + size);
    json["bufferViews"].push_back(view);
    return int(json["bufferViews"].size() - 1);
}

int RawGltf::accessor(int view, int component_type, std::size_t count, const char* type,
                      const nlohmann::json& extra) {
    nlohmann::json accessor = {{"componentType", component_type}, {"count", count}, {"type", type}};
    if (view >= 0) accessor["bufferView"] = view;
    accessor.update(extra);
    json["accessors"].push_back(accessor);
    return int(json["accessors"].size() - 1);
}

void RawGltf::animate(int input, int output, int node, const char* path) {
    nlohmann::json channel = {{"sampler", 0}, {"target", {{"node", node}, {"path", path}}}};
    nlohmann::json sampler = {{"input", input}, {"output", output}};
    nlohmann::json animation = {{"channels", nlohmann::json::array({channel})},
                                {"samplers", nlohmann::json::array({sampler})}};
    json["animations"] = nlohmann::json::array({animation});
}

void RawGltf::mesh_node(const nlohmann::json& attributes, int indices, int mode) {
    nlohmann::json primitive = {{"attributes", attributes}, {"mode", mode}};
    if (indices >= 0) primitive["indices"] = indices;
    json["meshes"] = {{{"primitives", {primitive}}}};
    json["nodes"] = {{{"mesh", 0}}};
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
    static const char alphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::uint32_t a = bytes[i];
        const std::uint32_t b = i + 1 < bytes.size() ? bytes[i + 1] : 0;
        const std::uint32_t c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
        const std::uint32_t group = a << 16 | b << 8 | c;
        out += alphabet[group >> 18 & 63];
        out += alphabet[group >> 12 & 63];
        out += i + 1 < bytes.size() ? alphabet[group >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? alphabet[group & 63] : '=';
    }
    return out;
}

std::vector<std::uint8_t> RawGltf::gltf() const {
    nlohmann::json document = json;
    if (!bin.empty() && !document.contains("buffers")) {
        document["buffers"] = {{{"byteLength", bin.size()},
                                {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
    }
    const std::string text = document.dump();
    return {text.begin(), text.end()};
}

std::vector<std::uint8_t> RawGltf::glb() const {
    nlohmann::json document = json;
    if (!bin.empty() && !document.contains("buffers"))
        document["buffers"] = {{{"byteLength", bin.size()}}};
    std::string text = document.dump();
    text.resize((text.size() + 3) & ~std::size_t(3), ' ');
    std::vector<std::uint8_t> padded_bin = bin;
    padded_bin.resize((bin.size() + 3) & ~std::size_t(3), 0);
    std::vector<std::uint8_t> out;
    const auto put = [&out](std::uint32_t value) {
        const auto* bytes = reinterpret_cast<const std::uint8_t*>(&value);
        out.insert(out.end(), bytes, bytes + 4);
    };
    put(0x46546C67);
    put(2);
    put(std::uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + padded_bin.size())));
    put(std::uint32_t(text.size()));
    put(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    if (!bin.empty()) {
        put(std::uint32_t(padded_bin.size()));
        put(0x004E4942);
        out.insert(out.end(), padded_bin.begin(), padded_bin.end());
    }
    return out;
}

RawGltf triangle() {
    RawGltf raw;
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const int view = raw.view(positions);
    const int accessor =
        raw.accessor(view, 5126, 3, "VEC3", {{"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
    raw.mesh_node({{"POSITION", accessor}});
    return raw;
}

namespace {

void collect(void* user, LogLevel, std::string_view message) {
    static_cast<std::vector<std::string>*>(user)->emplace_back(message);
}

}  // namespace

Imported import_bytes(std::span<const std::uint8_t> bytes, const std::string& name,
                      const std::filesystem::path& base_dir, gltf::ImportOptions options) {
    Imported imported{invalid_data("not imported"), {}};
    options.log = LogSink{collect, &imported.warnings};
    imported.model = gltf::import_memory(bytes, name, base_dir, options);
    return imported;
}

std::string error_of(const Imported& imported) {
    return imported.model.ok() ? std::string() : imported.model.status().message();
}

TemporaryFolder::TemporaryFolder() {
    static std::atomic<int> counter{0};
    path = std::filesystem::temp_directory_path() /
           ("latticeskin-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::create_directories(path);
}

TemporaryFolder::~TemporaryFolder() {
    std::error_code error;
    std::filesystem::remove_all(path, error);
}

}  // namespace latticeskin::test
