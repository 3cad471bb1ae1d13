// Hand-written glTF documents for the importer tests: the JSON as nlohmann::json plus one
// binary buffer, so that a test can describe exactly the accessor layout (or the defect) it
// is about, then import it from memory.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <latticeskin/gltf/import.h>

namespace latticeskin::test {

struct RawGltf {
    nlohmann::json json;
    std::vector<std::uint8_t> bin;

    RawGltf();

    // Appends bytes (4-byte aligned) as a new buffer view; returns its index.
    int view(const void* data, std::size_t size, int stride = 0);
    template <class T>
    int view(const std::vector<T>& values, int stride = 0) {
        return view(values.data(), values.size() * sizeof(T), stride);
    }
    // A new accessor; `extra` is merged into it (normalized, byteOffset, sparse, ...).
    int accessor(int view, int component_type, std::size_t count, const char* type,
                 const nlohmann::json& extra = nlohmann::json::object());

    // Animation 0 with one channel on node.path, sampled by input/output accessors.
    void animate(int input, int output, int node, const char* path);

    // One node with mesh 0 whose single primitive has these attributes (and indices >= 0).
    void mesh_node(const nlohmann::json& attributes, int indices = -1, int mode = 4);

    // The file's bytes: .gltf with the buffer as a data URI, or .glb.
    std::vector<std::uint8_t> gltf() const;
    std::vector<std::uint8_t> glb() const;
};

// The three vertices (0,0,0), (1,0,0), (0,1,0) as a float POSITION accessor on one node.
RawGltf triangle();

struct Imported {
    Result<anim::Model> model;
    std::vector<std::string> warnings;
};

// Imports bytes from memory under `name` (messages start with it).
Imported import_bytes(std::span<const std::uint8_t> bytes, const std::string& name = "test.gltf",
                      const std::filesystem::path& base_dir = {}, gltf::ImportOptions options = {});
inline Imported import(const RawGltf& raw, const std::string& name = "test.gltf") {
    return import_bytes(raw.gltf(), name);
}

// The message of a failed import ("" when it succeeded).
std::string error_of(const Imported& imported);

std::string base64(const std::vector<std::uint8_t>& bytes);

// A fresh empty folder under the temporary directory, removed by the destructor.
struct TemporaryFolder {
    std::filesystem::path path;
    TemporaryFolder();
    ~TemporaryFolder();
};

}  // namespace latticeskin::test
