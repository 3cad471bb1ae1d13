// The bad-input catalogue: hand-made broken glTF, GLB and lattice files, each refused with
// exactly the code and message listed, naming the file and the element, with no value in the
// Result and at most max_refusal_bytes allocated at once (several declare gigabytes).
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>

#include <latticeskin/lattice/lattice_file.h>
#include <latticeskin/offline/generators.h>

#include "catalogue.h"
#include "peak_memory.h"
#include "raw_gltf.h"

using namespace latticeskin;
using test::BadInput;
using test::Loader;
using test::RawGltf;

namespace {

constexpr int kUnsignedByte = 5121, kUnsignedShort = 5123, kFloat = 5126;
constexpr StatusCode kData = StatusCode::invalid_data;
constexpr StatusCode kMemory = StatusCode::out_of_memory;
constexpr StatusCode kUnsupported = StatusCode::unsupported;

std::uint32_t u32_at(const std::vector<std::uint8_t>& bytes, std::size_t at) {
    std::uint32_t value;
    std::memcpy(&value, bytes.data() + at, 4);
    return value;
}

void put_u32(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint32_t value) {
    std::memcpy(bytes.data() + at, &value, 4);
}

BadInput gltf_entry(std::string defect, const RawGltf& raw, StatusCode code, std::string message) {
    return {std::move(defect), "bad.gltf", raw.gltf(), code, std::move(message)};
}

BadInput text_entry(std::string defect, const std::string& text, StatusCode code,
                    std::string message) {
    return {std::move(defect), "bad.gltf", {text.begin(), text.end()}, code, std::move(message)};
}

// The primitive of test::triangle(), whose POSITION is accessors[0] over bufferViews[0].
nlohmann::json& primitive_of(RawGltf& raw) {
    return raw.json["meshes"][0]["primitives"][0];
}

// test::triangle() skinned by skin 0, whose joints are nodes 1 and 2 (node 2 a child of node 1);
// vertex 1 uses `joint` with `weight`, the others joint 0.
RawGltf skinned(std::uint8_t joint = 1, float weight = 1.0f) {
    RawGltf raw = test::triangle();
    const std::vector<std::uint8_t> joints = {0, 0, 0, 0, joint, 0, 0, 0, 0, 0, 0, 0};
    const std::vector<float> weights = {1, 0, 0, 0, weight, 0, 0, 0, 1, 0, 0, 0};
    primitive_of(raw)["attributes"]["JOINTS_0"] =
        raw.accessor(raw.view(joints), kUnsignedByte, 3, "VEC4");
    primitive_of(raw)["attributes"]["WEIGHTS_0"] =
        raw.accessor(raw.view(weights), kFloat, 3, "VEC4");
    raw.json["nodes"][0]["skin"] = 0;
    raw.json["nodes"].push_back({{"children", {2}}});
    raw.json["nodes"].push_back(nlohmann::json::object());
    raw.json["scenes"][0]["nodes"] = {0, 1};
    raw.json["skins"] = {{{"joints", {1, 2}}}};
    return raw;
}

// A translation channel on node 0 with these key times and x values (accessors 1 and 2).
RawGltf animated(const std::vector<float>& times, const std::vector<float>& xs) {
    RawGltf raw = test::triangle();
    std::vector<float> values;
    for (const float x : xs)
        values.insert(values.end(), {x, 0, 0});
    const int input = raw.accessor(raw.view(times), kFloat, times.size(), "SCALAR");
    const int output = raw.accessor(raw.view(values), kFloat, xs.size(), "VEC3");
    raw.animate(input, output, 0, "translation");
    return raw;
}

std::vector<BadInput> glb_inputs() {
    const std::vector<std::uint8_t> good = test::triangle().glb();
    const std::size_t size = good.size();
    const std::uint32_t json_length = u32_at(good, 12);
    const std::size_t bin_header = 20 + json_length;
    const auto glb = [](std::string defect, std::vector<std::uint8_t> bytes, StatusCode code,
                        std::string message) {
        return BadInput{std::move(defect), "bad.glb", std::move(bytes), code, std::move(message)};
    };
    std::vector<BadInput> entries;

    entries.push_back(glb("truncated GLB", {good.begin(), good.begin() + 40}, kData,
                          format("bad.glb: GLB header declares %zu bytes, the file has 40", size)));
    entries.push_back(glb("GLB header alone", {good.begin(), good.begin() + 12}, kData,
                          "bad.glb: GLB of 12 bytes is too short"));
    std::vector<std::uint8_t> longer = good;
    put_u32(longer, 8, std::uint32_t(size + 8));
    entries.push_back(
        glb("GLB length beyond the file", longer, kData,
            format("bad.glb: GLB header declares %zu bytes, the file has %zu", size + 8, size)));
    std::vector<std::uint8_t> shorter = good;
    put_u32(shorter, 8, 16);
    entries.push_back(glb("GLB length below the header", shorter, kData,
                          format("bad.glb: GLB header declares 16 bytes, the file has %zu", size)));
    std::vector<std::uint8_t> version = good;
    put_u32(version, 4, 1);
    entries.push_back(glb("GLB version 1", version, kUnsupported,
                          "bad.glb: GLB container version 1 (only 2 is supported)"));
    std::vector<std::uint8_t> first_bin = good;
    put_u32(first_bin, 16, 0x004E4942);
    entries.push_back(glb("first chunk of type BIN", first_bin, kData,
                          "bad.glb: GLB: the first chunk has type 0x004E4942, not JSON "
                          "(0x4E4F534A)"));
    std::vector<std::uint8_t> json_past = good;
    put_u32(json_past, 12, 1000000);
    entries.push_back(glb("JSON chunk longer than the file", json_past, kData,
                          format("bad.glb: GLB: JSON chunk of 1000000 bytes exceeds the %zu-byte "
                                 "file",
                                 size)));
    std::vector<std::uint8_t> bin_past = good;
    put_u32(bin_past, bin_header, 1000);
    entries.push_back(
        glb("BIN chunk longer than the file", bin_past, kData,
            format("bad.glb: GLB: BIN chunk of 1000 bytes exceeds the %zu-byte file", size)));
    std::vector<std::uint8_t> unknown_chunk = good;
    put_u32(unknown_chunk, bin_header + 4, 0x584E4942);  // "BINX"
    entries.push_back(glb("BIN chunk of an unknown type", unknown_chunk, kData,
                          "bad.glb: buffers[0]: byteLength 36 exceeds the GLB BIN chunk (0 "
                          "bytes)"));
    std::vector<std::uint8_t> garbage = good;
    garbage[20] = '#';
    entries.push_back(glb("JSON chunk that is not JSON", garbage, kData,
                          "bad.glb: invalid JSON: [json.exception.parse_error.101] parse error at "
                          "line 1, column 1: syntax error while parsing value - invalid literal; "
                          "last read: '#'"));
    return entries;
}

std::vector<BadInput> document_inputs(const std::filesystem::path& folder) {
    std::vector<BadInput> entries;
    const std::string text = "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [";
    entries.push_back(text_entry("truncated JSON", text, kData,
                                 "bad.gltf: invalid JSON: [json.exception.parse_error.101] parse "
                                 "error at line 1, column 41: syntax error while parsing value - "
                                 "unexpected end of input; expected '[', '{', or a literal"));
    entries.push_back(
        text_entry("a JSON array", "[1, 2]", kData, "bad.gltf: the JSON root is not an object"));
    entries.push_back(
        text_entry("an empty file", "", kData, "bad.gltf: not a glTF or GLB file (it is empty)"));
    entries.push_back(text_entry("a PNG file", "\x89PNG\r\n\x1a\n", kData,
                                 "bad.gltf: not a glTF or GLB file (it starts with neither the GLB "
                                 "magic \"glTF\" nor JSON)"));
    entries.push_back(
        text_entry("no asset", "{\"nodes\": []}", kData, "bad.gltf: asset is missing"));
    RawGltf version = test::triangle();
    version.json["asset"]["version"] = "1.0";
    entries.push_back(gltf_entry("glTF 1.0", version, kUnsupported,
                                 "bad.gltf: asset.version \"1.0\" is not 2.x"));
    RawGltf draco = test::triangle();
    draco.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    draco.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    entries.push_back(gltf_entry(
        "an unsupported required extension", draco, kUnsupported,
        "bad.gltf: extensionsRequired: \"KHR_draco_mesh_compression\" is not supported"));

    RawGltf empty_buffer = test::triangle();
    empty_buffer.json["buffers"] = {
        {{"byteLength", 0}, {"uri", "data:application/octet-stream;base64,"}}};
    entries.push_back(gltf_entry("a buffer of 0 bytes", empty_buffer, kData,
                                 "bad.gltf: buffers[0]: byteLength is 0"));
    RawGltf negative = test::triangle();
    negative.json["buffers"] = {
        {{"byteLength", -36},
         {"uri", "data:application/octet-stream;base64," + test::base64(negative.bin)}}};
    entries.push_back(gltf_entry("a negative buffer length", negative, kData,
                                 "bad.gltf: buffers[0]: byteLength is not a non-negative integer"));
    RawGltf short_uri = test::triangle();
    short_uri.json["buffers"] = {
        {{"byteLength", 40},
         {"uri", "data:application/octet-stream;base64," + test::base64(short_uri.bin)}}};
    entries.push_back(gltf_entry("a data URI shorter than byteLength", short_uri, kData,
                                 "bad.gltf: buffers[0]: data URI holds 36 bytes, byteLength says "
                                 "40"));
    RawGltf text_uri = test::triangle();
    text_uri.json["buffers"] = {
        {{"byteLength", 36}, {"uri", "data:text/plain;base64," + test::base64(text_uri.bin)}}};
    entries.push_back(gltf_entry("a buffer data URI of another media type", text_uri, kUnsupported,
                                 "bad.gltf: buffers[0]: data URI is not "
                                 "data:application/octet-stream;base64 or "
                                 "data:application/gltf-buffer;base64"));

    RawGltf missing = test::triangle();
    missing.json["buffers"] = {{{"byteLength", missing.bin.size()}, {"uri", "missing.bin"}}};
    BadInput missing_file = gltf_entry("a missing buffer file", missing, StatusCode::io_error,
                                       "bad.gltf: buffers[0]: file \"missing.bin\" not found");
    missing_file.base_dir = folder;
    entries.push_back(missing_file);
    entries.push_back(gltf_entry("an external buffer read from memory", missing,
                                 StatusCode::invalid_argument,
                                 "bad.gltf: buffers[0]: external file \"missing.bin\" cannot be "
                                 "read: loading from memory without a base directory"));
    std::ofstream(folder / "short.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(missing.bin.data()), 20);
    RawGltf short_file = missing;
    short_file.json["buffers"][0]["uri"] = "short.bin";
    BadInput short_entry =
        gltf_entry("an external buffer file shorter than byteLength", short_file, kData,
                   "bad.gltf: buffers[0]: file \"short.bin\" holds 20 bytes, byteLength says 36");
    short_entry.base_dir = folder;
    entries.push_back(short_entry);

    RawGltf past_buffer = test::triangle();
    past_buffer.json["bufferViews"][0]["byteLength"] = 100;
    entries.push_back(gltf_entry(
        "a buffer view beyond its buffer", past_buffer, kData,
        "bad.gltf: bufferViews[0]: byteOffset 0 + byteLength 100 exceeds buffers[0] (36 bytes)"));
    RawGltf no_buffer = test::triangle();
    no_buffer.json["bufferViews"][0]["buffer"] = 3;
    entries.push_back(gltf_entry("a buffer view of a missing buffer", no_buffer, kData,
                                 "bad.gltf: bufferViews[0]: buffer 3 does not exist (1 buffers)"));
    RawGltf odd_stride = test::triangle();
    odd_stride.json["bufferViews"][0]["byteStride"] = 6;
    entries.push_back(gltf_entry("a byteStride that is not a multiple of 4", odd_stride, kData,
                                 "bad.gltf: bufferViews[0]: byteStride 6 is not a multiple of 4 "
                                 "in [4, 252]"));

    RawGltf image_view = test::triangle();
    image_view.json["images"] = {{{"bufferView", 7}, {"mimeType", "image/png"}}};
    entries.push_back(gltf_entry("an image in a missing buffer view", image_view, kData,
                                 "bad.gltf: images[0]: bufferView 7 does not exist (1 buffer "
                                 "views)"));
    RawGltf image_file = test::triangle();
    image_file.json["images"] = {{{"uri", "missing%20texture.png"}}};
    BadInput image_entry =
        gltf_entry("a missing image file", image_file, StatusCode::io_error,
                   "bad.gltf: images[0]: file \"missing%20texture.png\" not found");
    image_entry.base_dir = folder;
    entries.push_back(image_entry);

    // PNG signature and IHDR for 16384 x 8192 RGBA: only the header is read before refusing.
    std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n',
                                     0,    0,   0,   13,  'I',  'H',  'D',  'R'};
    for (const std::uint32_t extent : {16384u, 8192u}) {
        for (int shift = 24; shift >= 0; shift -= 8)
            png.push_back(std::uint8_t(extent >> shift));
    }
    png.insert(png.end(), {8, 6, 0, 0, 0, 0, 0, 0, 0});
    RawGltf gigapixel = test::triangle();
    gigapixel.json["images"] = {{{"bufferView", gigapixel.view(png)}, {"mimeType", "image/png"}}};
    entries.push_back(gltf_entry("a PNG header declaring 128 megapixels", gigapixel, kMemory,
                                 "bad.gltf: images[0]: 16384 x 8192 pixels exceed the limit of "
                                 "67108864"));
    return entries;
}

std::vector<BadInput> accessor_inputs() {
    const std::string position = "bad.gltf: meshes[0].primitives[0]: attributes.POSITION: ";
    std::vector<BadInput> entries;
    RawGltf past_view = test::triangle();
    past_view.json["accessors"][0]["byteOffset"] = 12;
    entries.push_back(gltf_entry(
        "an accessor beyond its buffer view", past_view, kData,
        position + "accessors[0]: byteOffset 12 + 36 bytes exceeds bufferViews[0] (length 36)"));
    RawGltf narrow = test::triangle();
    narrow.json["bufferViews"][0]["byteStride"] = 8;
    entries.push_back(gltf_entry("a byteStride smaller than the elements", narrow, kData,
                                 position +
                                     "accessors[0]: byteStride 8 of bufferViews[0] is smaller "
                                     "than its 12-byte elements"));
    RawGltf empty = test::triangle();
    empty.json["accessors"][0]["count"] = 0;
    entries.push_back(gltf_entry("an accessor of 0 elements", empty, kData,
                                 position + "accessors[0]: count is 0"));
    // Declared counts far beyond the 36 bytes there are: refused before any allocation.
    RawGltf huge = test::triangle();
    huge.json["accessors"][0]["count"] = 100000000;
    entries.push_back(
        gltf_entry("an accessor of 300 million values", huge, kMemory,
                   position + "accessors[0]: 100000000 x 3 values exceed the limit of 67108864"));
    RawGltf large = test::triangle();
    large.json["accessors"][0]["count"] = 20000000;
    entries.push_back(gltf_entry(
        "an accessor of 60 million values over 36 bytes", large, kData,
        position + "accessors[0]: byteOffset 0 + 240000000 bytes exceeds bufferViews[0] (length "
                   "36)"));
    RawGltf vec2 = test::triangle();
    vec2.json["accessors"][0]["type"] = "VEC2";
    entries.push_back(gltf_entry("VEC2 positions", vec2, kData,
                                 position + "accessors[0]: POSITION must be VEC3, not VEC2"));
    RawGltf normalized = test::triangle();
    normalized.json["accessors"][0]["normalized"] = true;
    entries.push_back(gltf_entry("normalized floats", normalized, kData,
                                 position + "accessors[0]: normalized is set on componentType "
                                            "5126"));
    RawGltf missing = test::triangle();
    primitive_of(missing)["attributes"]["POSITION"] = 9;
    entries.push_back(gltf_entry("an attribute of a missing accessor", missing, kData,
                                 position + "accessors[9] does not exist (1 accessors)"));
    RawGltf no_data = test::triangle();
    no_data.json["accessors"][0].erase("bufferView");
    entries.push_back(gltf_entry("an accessor with neither bufferView nor sparse", no_data,
                                 kUnsupported,
                                 position + "accessors[0]: neither bufferView nor sparse (data "
                                            "from an extension?)"));

    const auto sparse = [](const std::vector<std::uint8_t>& indices) {
        RawGltf raw = test::triangle();
        std::vector<float> values(indices.size() * 3, 1.0f);
        raw.json["accessors"][0]["sparse"] = {
            {"count", indices.size()},
            {"indices", {{"bufferView", raw.view(indices)}, {"componentType", kUnsignedByte}}},
            {"values", {{"bufferView", raw.view(values)}}}};
        return raw;
    };
    entries.push_back(
        gltf_entry("a sparse index beyond the count", sparse({5}), kData,
                   position + "accessors[0]: sparse index 0 is 5, beyond the accessor count"));
    entries.push_back(
        gltf_entry("sparse indices not increasing", sparse({1, 1}), kData,
                   position + "accessors[0]: sparse index 1 is 1, not above the previous one"));

    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float infinity = std::numeric_limits<float>::infinity();
    for (const float bad : {nan, infinity}) {
        RawGltf raw;
        const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, bad, 0};
        raw.mesh_node({{"POSITION", raw.accessor(raw.view(positions), kFloat, 3, "VEC3")}});
        entries.push_back(gltf_entry(std::isnan(bad) ? "a NaN position" : "an infinite position",
                                     raw, kData,
                                     position + "accessors[0]: element 2 component 1 is " +
                                         (std::isnan(bad) ? "NaN" : "infinite")));
    }
    return entries;
}

std::vector<BadInput> mesh_inputs() {
    const std::string primitive = "bad.gltf: meshes[0].primitives[0]: ";
    std::vector<BadInput> entries;
    const auto indexed = [](const std::vector<std::uint16_t>& indices, int mode = 4) {
        RawGltf raw = test::triangle();
        primitive_of(raw)["indices"] =
            raw.accessor(raw.view(indices), kUnsignedShort, indices.size(), "SCALAR");
        primitive_of(raw)["mode"] = mode;
        return raw;
    };
    entries.push_back(
        gltf_entry("an index beyond the vertex count", indexed({0, 1, 3}), kData,
                   primitive + "indices: accessors[1]: element 2 is 3, beyond the 3 vertices"));
    entries.push_back(gltf_entry("triangles from 4 indices", indexed({0, 1, 2, 0}), kData,
                                 primitive + "4 indices do not make whole triangles"));
    entries.push_back(gltf_entry("a triangle strip of 2 indices", indexed({0, 1}, 5), kData,
                                 primitive + "TRIANGLE_STRIP with 2 indices"));
    entries.push_back(gltf_entry("mode 9", indexed({0, 1, 2}, 9), kData,
                                 primitive + "mode 9 is not a glTF primitive mode"));
    RawGltf two_vertices;
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0};
    two_vertices.mesh_node(
        {{"POSITION", two_vertices.accessor(two_vertices.view(positions), kFloat, 2, "VEC3")}});
    entries.push_back(gltf_entry("a mesh of 0 triangles (2 vertices, no indices)", two_vertices,
                                 kData, primitive + "2 indices do not make whole triangles"));
    RawGltf no_primitives = test::triangle();
    no_primitives.json["meshes"][0]["primitives"] = nlohmann::json::array();
    entries.push_back(gltf_entry("a mesh without primitives", no_primitives, kData,
                                 "bad.gltf: meshes[0]: no primitives"));
    RawGltf no_position = test::triangle();
    primitive_of(no_position)["attributes"] = {{"NORMAL", 0}};
    entries.push_back(gltf_entry("a primitive without POSITION", no_position, kData,
                                 primitive + "no POSITION attribute"));
    RawGltf normals = test::triangle();
    const std::vector<float> two_normals = {0, 0, 1, 0, 0, 1};
    primitive_of(normals)["attributes"]["NORMAL"] =
        normals.accessor(normals.view(two_normals), kFloat, 2, "VEC3");
    entries.push_back(
        gltf_entry("2 normals for 3 vertices", normals, kData,
                   primitive + "attributes.NORMAL: accessors[1]: 2 elements for 3 vertices"));
    RawGltf material = test::triangle();
    primitive_of(material)["material"] = 2;
    entries.push_back(gltf_entry("a missing material", material, kData,
                                 primitive + "material 2 does not exist (0 materials)"));
    RawGltf weights = test::triangle();
    weights.json["meshes"][0]["weights"] = {0.5, 0.5};
    entries.push_back(gltf_entry("mesh weights without morph targets", weights, kData,
                                 "bad.gltf: meshes[0]: 2 weights for 0 morph targets"));
    RawGltf mesh = test::triangle();
    mesh.json["nodes"][0]["mesh"] = 3;
    entries.push_back(gltf_entry("a node of a missing mesh", mesh, kData,
                                 "bad.gltf: nodes[0]: mesh 3 does not exist (1 meshes)"));
    return entries;
}

std::vector<BadInput> skin_inputs() {
    const std::string primitive = "bad.gltf: meshes[0].primitives[0]: ";
    std::vector<BadInput> entries;
    entries.push_back(gltf_entry("a joint index beyond the skin's joints", skinned(5), kData,
                                 "bad.gltf: nodes[0]: meshes[0].primitives[0].attributes.JOINTS_0: "
                                 "vertex 1 uses joint 5, but skins[0] has 2 joints"));
    entries.push_back(
        gltf_entry("weights all zero", skinned(1, 0.0f), kData,
                   primitive + "attributes.WEIGHTS_0: vertex 1 has only zero weights"));
    entries.push_back(gltf_entry("a negative weight", skinned(1, -0.5f), kData,
                                 primitive + "attributes.WEIGHTS_0: vertex 1 has negative weight "
                                             "-0.5"));
    entries.push_back(gltf_entry("a NaN weight",
                                 skinned(1, std::numeric_limits<float>::quiet_NaN()), kData,
                                 primitive + "attributes.WEIGHTS_0: accessors[2]: element 1 "
                                             "component 0 is NaN"));
    RawGltf unmatched = skinned();
    primitive_of(unmatched)["attributes"].erase("WEIGHTS_0");
    entries.push_back(gltf_entry("JOINTS_0 without WEIGHTS_0", unmatched, kData,
                                 primitive + "attributes.JOINTS_0 has no matching WEIGHTS_0"));
    RawGltf float_joints = skinned();
    float_joints.json["accessors"][1]["componentType"] = kFloat;
    entries.push_back(gltf_entry("float joint indices", float_joints, kData,
                                 primitive + "attributes.JOINTS_0: accessors[1]: JOINTS_0 must be "
                                             "unsigned integers, not componentType 5126"));

    RawGltf missing_joint = skinned();
    missing_joint.json["skins"][0]["joints"] = {1, 7};
    entries.push_back(gltf_entry("a joint node that does not exist", missing_joint, kData,
                                 "bad.gltf: skins[0].joints[1]: node 7 does not exist (3 nodes)"));
    RawGltf no_joints = skinned();
    no_joints.json["skins"][0]["joints"] = nlohmann::json::array();
    entries.push_back(
        gltf_entry("a skin without joints", no_joints, kData, "bad.gltf: skins[0]: no joints"));
    RawGltf separate = skinned();
    separate.json["nodes"][1].erase("children");
    separate.json["scenes"][0]["nodes"] = {0, 1, 2};
    entries.push_back(
        gltf_entry("joints in separate node trees", separate, kData,
                   "bad.gltf: skins[0]: joints[0] (nodes[1]) and joints[1] (nodes[2]) "
                   "are in separate node trees: the joints have no common root"));
    RawGltf below = skinned();
    below.json["skins"][0]["skeleton"] = 2;
    entries.push_back(gltf_entry("a skeleton below the joints' common root", below, kData,
                                 "bad.gltf: skins[0]: skeleton nodes[2] is neither the joints' "
                                 "common root nodes[1] nor an ancestor of it"));
    RawGltf elsewhere = skinned();
    elsewhere.json["skins"][0]["skeleton"] = 0;
    entries.push_back(gltf_entry("a skeleton in another node tree", elsewhere, kData,
                                 "bad.gltf: skins[0]: skeleton nodes[0] is neither the joints' "
                                 "common root nodes[1] nor an ancestor of it"));
    RawGltf twice = skinned();
    twice.json["skins"][0]["joints"] = {1, 2, 1};
    entries.push_back(gltf_entry("a joint listed twice", twice, kData,
                                 "bad.gltf: skins[0].joints[2]: nodes[1] is already joints[0]"));

    const auto with_matrices = [](std::vector<float> matrices, const char* type = "MAT4") {
        RawGltf raw = skinned();
        const std::size_t count = matrices.size() / (type[3] == '4' ? 16 : 9);
        raw.json["skins"][0]["inverseBindMatrices"] =
            raw.accessor(raw.view(matrices), kFloat, count, type);
        return raw;
    };
    std::vector<float> identities(32, 0.0f);
    for (std::size_t m = 0; m < 2; ++m) {
        for (std::size_t i = 0; i < 4; ++i)
            identities[16 * m + 5 * i] = 1.0f;
    }
    std::vector<float> singular = identities;
    for (int i = 0; i < 3; ++i)
        singular[std::size_t(16 + i * 5)] = 0.0f;  // second: zero 3x3
    entries.push_back(gltf_entry("a non-invertible inverse bind matrix", with_matrices(singular),
                                 kData,
                                 "bad.gltf: skins[0]: inverseBindMatrices[1] is not invertible"));
    std::vector<float> projective = identities;
    projective[16 + 3] = 0.5f;  // column 0, row 3
    entries.push_back(gltf_entry("an inverse bind matrix with a projective row",
                                 with_matrices(projective), kData,
                                 "bad.gltf: skins[0]: inverseBindMatrices[1] has bottom row (0.5, "
                                 "0, 0, 1), not (0, 0, 0, 1)"));
    entries.push_back(gltf_entry("one inverse bind matrix for two joints",
                                 with_matrices({identities.begin(), identities.begin() + 16}),
                                 kData,
                                 "bad.gltf: skins[0].inverseBindMatrices: accessors[3]: 1 "
                                 "matrices for 2 joints"));
    entries.push_back(gltf_entry("MAT3 inverse bind matrices",
                                 with_matrices(std::vector<float>(18, 1.0f), "MAT3"), kData,
                                 "bad.gltf: skins[0].inverseBindMatrices: accessors[3]: "
                                 "inverseBindMatrices must be MAT4, not MAT3"));
    RawGltf missing_skin = skinned();
    missing_skin.json["nodes"][0]["skin"] = 4;
    entries.push_back(gltf_entry("a node of a missing skin", missing_skin, kData,
                                 "bad.gltf: nodes[0]: skin 4 does not exist (1 skins)"));
    return entries;
}

std::vector<BadInput> hierarchy_inputs() {
    std::vector<BadInput> entries;
    RawGltf cycle = test::triangle();
    cycle.json["nodes"] = {{{"mesh", 0}}, {{"children", {2}}}, {{"children", {1}}}};
    entries.push_back(gltf_entry("a node cycle", cycle, kData,
                                 "bad.gltf: nodes[1]: the node hierarchy has a cycle through it"));
    RawGltf two_parents = test::triangle();
    two_parents.json["nodes"] = {{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}};
    entries.push_back(gltf_entry("a node with two parents", two_parents, kData,
                                 "bad.gltf: nodes[2] has two parents: nodes[0] and nodes[1]"));
    RawGltf own_child = test::triangle();
    own_child.json["nodes"][0]["children"] = {0};
    entries.push_back(gltf_entry("a node that is its own child", own_child, kData,
                                 "bad.gltf: nodes[0] is its own child"));
    RawGltf missing_child = test::triangle();
    missing_child.json["nodes"][0]["children"] = {5};
    entries.push_back(gltf_entry("a child that does not exist", missing_child, kData,
                                 "bad.gltf: nodes[0].children: node 5 does not exist (1 nodes)"));
    RawGltf shear = test::triangle();
    shear.json["nodes"][0]["matrix"] = {1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    entries.push_back(gltf_entry("a node matrix that shears", shear, kData,
                                 "bad.gltf: nodes[0]: matrix is not decomposable to TRS (it "
                                 "shears or projects)"));
    RawGltf zero_rotation = test::triangle();
    zero_rotation.json["nodes"][0]["rotation"] = {0, 0, 0, 0};
    entries.push_back(gltf_entry("a zero rotation", zero_rotation, kData,
                                 "bad.gltf: nodes[0]: rotation has zero length"));
    const std::vector<std::uint8_t> triangle = test::triangle().gltf();
    std::string infinite(triangle.begin(), triangle.end());
    infinite.replace(infinite.find("{\"mesh\":0}"), 10, "{\"mesh\":0,\"translation\":[1e999,0,0]}");
    entries.push_back(text_entry("a translation beyond double (1e999)", infinite, kData,
                                 "bad.gltf: invalid JSON: [json.exception.out_of_range.406] number "
                                 "overflow parsing '1e999'"));
    RawGltf scene_node = test::triangle();
    scene_node.json["scenes"][0]["nodes"] = {4};
    entries.push_back(gltf_entry("a scene of a missing node", scene_node, kData,
                                 "bad.gltf: scenes[0]: node 4 does not exist (1 nodes)"));
    RawGltf scene = test::triangle();
    scene.json["scene"] = 3;
    entries.push_back(gltf_entry("a missing default scene", scene, kData,
                                 "bad.gltf: scene 3 does not exist (1 scenes)"));
    return entries;
}

std::vector<BadInput> animation_inputs() {
    const std::string channel = "bad.gltf: animations[0].channels[0]: ";
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<BadInput> entries;
    entries.push_back(gltf_entry("decreasing keyframe times", animated({0, 1, 0.5f}, {0, 1, 2}),
                                 kData,
                                 channel + "samplers[0].input: accessors[1]: key 2 at time 0.5 "
                                           "comes before key 1 at 1"));
    entries.push_back(gltf_entry("a NaN keyframe value", animated({0, 1}, {0, nan}), kData,
                                 channel + "samplers[0].output: accessors[2]: element 1 "
                                           "component 0 is NaN"));
    entries.push_back(gltf_entry("an infinite keyframe time",
                                 animated({0, std::numeric_limits<float>::infinity()}, {0, 1}),
                                 kData,
                                 channel + "samplers[0].input: accessors[1]: element 1 "
                                           "component 0 is infinite"));
    entries.push_back(gltf_entry("2 keys, 3 values", animated({0, 1}, {0, 1, 2}), kData,
                                 channel + "samplers[0].output: accessors[2]: 9 values for 2 keys "
                                           "of 3 (one value per key)"));
    RawGltf cubic = animated({0}, {0, 1, 2});
    cubic.json["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE";
    entries.push_back(gltf_entry("a CUBICSPLINE of one key", cubic, kData,
                                 channel + "samplers[0].input: accessors[1]: CUBICSPLINE needs at "
                                           "least 2 keys, not 1"));
    RawGltf smooth = animated({0, 1}, {0, 1});
    smooth.json["animations"][0]["samplers"][0]["interpolation"] = "SMOOTH";
    entries.push_back(gltf_entry("an unknown interpolation", smooth, kData,
                                 channel + "samplers[0].interpolation \"SMOOTH\" is not LINEAR, "
                                           "STEP or CUBICSPLINE"));
    RawGltf sampler = animated({0, 1}, {0, 1});
    sampler.json["animations"][0]["channels"][0]["sampler"] = 3;
    entries.push_back(gltf_entry("a channel of a missing sampler", sampler, kData,
                                 channel + "sampler 3 does not exist (1 samplers)"));
    RawGltf node = animated({0, 1}, {0, 1});
    node.json["animations"][0]["channels"][0]["target"]["node"] = 9;
    entries.push_back(gltf_entry("a channel on a missing node", node, kData,
                                 channel + "target node 9 does not exist (1 nodes)"));
    RawGltf twice = animated({0, 1}, {0, 1});
    twice.json["animations"][0]["channels"].push_back(twice.json["animations"][0]["channels"][0]);
    entries.push_back(gltf_entry("a property animated twice", twice, kData,
                                 "bad.gltf: animations[0].channels[1]: nodes[0].translation is "
                                 "already animated by channels[0]"));
    RawGltf weights = animated({0, 1}, {0, 1});
    weights.json["animations"][0]["channels"][0]["target"]["path"] = "weights";
    entries.push_back(gltf_entry("weights animated on a node without morph targets", weights, kData,
                                 channel + "animates the weights of nodes[0], which has no morph "
                                           "targets"));
    RawGltf rotation = test::triangle();
    const std::vector<float> times = {0, 1};
    const std::vector<float> quaternions = {0, 0, 0, 1, 0, 0, 0, 0};
    const int key_times = rotation.accessor(rotation.view(times), kFloat, 2, "SCALAR");
    const int keys = rotation.accessor(rotation.view(quaternions), kFloat, 2, "VEC4");
    rotation.animate(key_times, keys, 0, "rotation");
    entries.push_back(gltf_entry("a zero rotation key", rotation, kData,
                                 channel + "samplers[0].output: accessors[2]: rotation key 1 has "
                                           "zero length"));
    RawGltf byte_times = test::triangle();
    const std::vector<std::uint8_t> ticks = {0, 1, 2, 3};
    const std::vector<float> xs(12, 0.0f);
    const int tick_times = byte_times.accessor(byte_times.view(ticks), kUnsignedByte, 4, "SCALAR");
    const int translations = byte_times.accessor(byte_times.view(xs), kFloat, 4, "VEC3");
    byte_times.animate(tick_times, translations, 0, "translation");
    entries.push_back(gltf_entry("integer key times", byte_times, kData,
                                 channel + "samplers[0].input: accessors[1]: input must have float "
                                           "components, not componentType 5121"));
    return entries;
}

// Limits on what a small file may make the importer allocate, lowered so that the files stay
// small: sparse accessors need no data, and nodes instancing a mesh multiply its morph weights.
std::vector<BadInput> limit_inputs() {
    gltf::ImportOptions options;
    options.max_accessor_values = 1000;
    options.max_total_values = 5000;
    const auto limited = [&options](std::string defect, const RawGltf& raw, std::string message) {
        BadInput entry = gltf_entry(std::move(defect), raw, kMemory, std::move(message));
        entry.options = options;
        return entry;
    };
    std::vector<BadInput> entries;
    RawGltf raw = test::triangle();
    const std::vector<std::uint8_t> indices = {0};
    const std::vector<float> values = {1, 1, 1};
    const nlohmann::json sparse = {
        {"count", 1},
        {"indices", {{"bufferView", raw.view(indices)}, {"componentType", kUnsignedByte}}},
        {"values", {{"bufferView", raw.view(values)}}}};
    RawGltf one = raw;
    one.mesh_node({{"POSITION", one.accessor(-1, kFloat, 334, "VEC3", {{"sparse", sparse}})}});
    entries.push_back(limited("a sparse accessor over the per-accessor limit", one,
                              "bad.gltf: meshes[0].primitives[0]: attributes.POSITION: "
                              "accessors[1]: 334 x 3 values exceed the limit of 1000"));
    RawGltf many = raw;
    nlohmann::json primitives = nlohmann::json::array();
    for (int i = 0; i < 8; ++i) {
        const int accessor = many.accessor(-1, kFloat, 333, "VEC3", {{"sparse", sparse}});
        primitives.push_back({{"attributes", {{"POSITION", accessor}}}, {"mode", 0}});
    }
    many.json["meshes"][0]["primitives"] = primitives;
    // 999 values each: the sixth brings the total past 5000.
    entries.push_back(limited("sparse accessors over the per-file limit", many,
                              "bad.gltf: meshes[0].primitives[5]: attributes.POSITION: "
                              "accessors[6]: the file's accessors exceed the limit of 5000 values "
                              "in all"));
    // 100 morph targets (900 values decoded with the positions' 9), then 100 weights for each
    // node instancing the mesh: nodes[40] brings the total to 5009.
    RawGltf morphs = test::triangle();
    primitive_of(morphs)["targets"] = nlohmann::json::array();
    for (int t = 0; t < 100; ++t)
        primitive_of(morphs)["targets"].push_back({{"POSITION", 0}});
    for (int n = 1; n < 200; ++n)
        morphs.json["nodes"].push_back({{"mesh", 0}});
    entries.push_back(limited("200 nodes instancing a mesh of 100 morph targets", morphs,
                              "bad.gltf: nodes[40]: the file's accessors and morph weights "
                              "exceed the limit of 5000 values in all"));
    return entries;
}

// ----- lattice files

constexpr std::size_t header_size = 32;
constexpr std::size_t points_at = header_size + 56;

// FNV-1a 64 as the format defines it, to forge files whose checksum is right.
std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size) {
    std::uint64_t hash = 14695981039346656037ull;
    for (std::size_t i = 0; i < size; ++i) {
        hash ^= data[i];
        hash *= 1099511628211ull;
    }
    return hash;
}

void reseal(std::vector<std::uint8_t>& bytes) {
    const std::uint64_t hash = fnv1a(bytes.data() + header_size, bytes.size() - header_size);
    std::memcpy(bytes.data() + 24, &hash, 8);
}

void put_f64(std::vector<std::uint8_t>& bytes, std::size_t at, double value) {
    std::memcpy(bytes.data() + at, &value, 8);
}

double f64_at(const std::vector<std::uint8_t>& bytes, std::size_t at) {
    double value;
    std::memcpy(&value, bytes.data() + at, 8);
    return value;
}

std::vector<BadInput> lattice_inputs() {
    // A 4x4x4 box over [0,1]^3 (one cell), and a twisted 6x7x8 lattice.
    const Result<lattice::Lattice> box =
        offline::make_box_lattice(lattice::Aabb{{0, 0, 0}, {1, 1, 1}}, {4, 4, 4});
    const Result<lattice::Lattice> twisted = offline::make_twisted_lattice({6, 7, 8});
    REQUIRE(box.ok());
    REQUIRE(twisted.ok());
    const Vector<std::uint8_t> cube_file = lattice::save_lattice(*box);
    const Vector<std::uint8_t> good_file = lattice::save_lattice(*twisted);
    const std::vector<std::uint8_t> cube(cube_file.begin(), cube_file.end());
    const std::vector<std::uint8_t> good(good_file.begin(), good_file.end());
    const std::size_t payload = good.size() - header_size;
    const auto lattice = [](std::string defect, std::vector<std::uint8_t> bytes, StatusCode code,
                            std::string message) {
        BadInput entry{std::move(defect), "bad.lattice", std::move(bytes), code,
                       std::move(message)};
        entry.loader = Loader::lattice;
        return entry;
    };
    std::vector<BadInput> entries;

    entries.push_back(lattice("a lattice file cut short", {good.begin(), good.end() - 100}, kData,
                              format("bad.lattice: truncated: the header declares %zu payload "
                                     "bytes, %zu present",
                                     payload, payload - 100)));
    entries.push_back(lattice("a lattice file of 20 bytes", {good.begin(), good.begin() + 20},
                              kData,
                              "bad.lattice: truncated: 20 bytes, shorter than the 32-byte header"));
    std::vector<std::uint8_t> magic = good;
    magic[0] = 'X';
    entries.push_back(lattice("a lattice file with a bad magic", magic, kData,
                              "bad.lattice: not a latticeskin lattice file (bad magic)"));
    std::vector<std::uint8_t> version = good;
    put_u32(version, 8, 3);
    entries.push_back(lattice("a lattice file of version 3", version, kUnsupported,
                              "bad.lattice: unsupported lattice file version 3 (this build reads "
                              "versions 1 to 2)"));
    std::vector<std::uint8_t> reserved = good;
    put_u32(reserved, 12, 7);
    entries.push_back(lattice("a lattice file with a reserved field set", reserved, kData,
                              "bad.lattice: reserved header field is 7, not 0"));
    std::vector<std::uint8_t> longer = good;
    longer.push_back(0);
    entries.push_back(lattice("a lattice file with a byte after the payload", longer, kData,
                              "bad.lattice: 1 unexpected bytes after the payload"));
    std::vector<std::uint8_t> flipped = good;
    flipped[header_size + 100] ^= 0x10;
    entries.push_back(lattice(
        "a corrupted lattice file (one bit flipped)", flipped, kData,
        format("bad.lattice: checksum mismatch: the payload hashes to %016llx, the header says "
               "%016llx (corrupted file)",
               (unsigned long long)fnv1a(flipped.data() + header_size, payload),
               (unsigned long long)fnv1a(good.data() + header_size, payload))));

    const auto forged = [&good](std::size_t at, std::uint32_t value) {
        std::vector<std::uint8_t> bytes = good;
        put_u32(bytes, at, value);
        reseal(bytes);
        return bytes;
    };
    entries.push_back(lattice("a lattice smaller than 4 per axis", forged(header_size, 3), kData,
                              "bad.lattice: lattice 3x7x8: every axis needs at least 4 control "
                              "points"));
    std::vector<std::uint8_t> huge = good;
    for (int a = 0; a < 3; ++a)
        put_u32(huge, header_size + 4 * std::size_t(a), 1000);
    reseal(huge);
    entries.push_back(lattice("a billion control points declared in a few kilobytes", huge, kMemory,
                              "bad.lattice: lattice 1000x1000x1000: 1000000000 control points "
                              "exceed the limit of 1048576"));
    std::vector<std::uint8_t> cubes = good;
    put_u32(cubes, header_size + 12, 0x10000);
    put_u32(cubes, header_size + 16, 0x10000);
    put_u32(cubes, header_size + 20, 1);
    reseal(cubes);
    entries.push_back(lattice("an LTT of 4 billion cubes declared", cubes, kData,
                              "bad.lattice: LTT of 65536x65536x1 cubes is empty or larger than "
                              "16777216 cubes"));
    const std::uint32_t grid = u32_at(good, header_size + 12) * u32_at(good, header_size + 16) *
                               u32_at(good, header_size + 20);
    entries.push_back(lattice("dimensions that do not fill the payload", forged(header_size, 7),
                              kData,
                              format("bad.lattice: a 7x7x8 lattice with %u LTT cubes needs %zu "
                                     "payload bytes, the file has %zu",
                                     grid, 56 + 7 * 7 * 8 * 24 + std::size_t(grid) * 4, payload)));
    entries.push_back(lattice("an LTT cell the lattice does not have",
                              forged(good.size() - 4, 5000), kData,
                              format("bad.lattice: LTT cube %u holds cell 5000, which cannot "
                                     "reach that cube",
                                     grid - 1)));
    std::vector<std::uint8_t> nan = good;
    put_f64(nan, points_at + 8, std::numeric_limits<double>::quiet_NaN());
    reseal(nan);
    entries.push_back(lattice("a NaN control point", nan, kData,
                              "bad.lattice: control point 0 (0,0,0) is not finite"));
    std::vector<std::uint8_t> edge = good;
    put_f64(edge, header_size + 48, 0.0);
    reseal(edge);
    const glm::dvec3 origin = twisted->ltt().origin();
    entries.push_back(lattice("an LTT cube edge of 0", edge, kData,
                              format("bad.lattice: LTT origin (%g, %g, %g) or cube edge 0 is not "
                                     "finite and positive",
                                     origin.x, origin.y, origin.z)));
    std::vector<std::uint8_t> shifted = good;
    put_f64(shifted, header_size + 24, f64_at(good, header_size + 24) + 0.5);
    reseal(shifted);
    entries.push_back(lattice("an LTT grid beside the lattice", shifted, kData,
                              "bad.lattice: the LTT grid does not cover the lattice's deformable "
                              "region"));

    // Control point (1,1,1) of the one-cell box pushed past (2,2,2): the cell turns inside out.
    std::vector<std::uint8_t> folded = cube;
    const std::size_t inner = points_at + 24 * (1 + 4 * (1 + 4 * 1));
    for (int a = 0; a < 3; ++a)
        put_f64(folded, inner + 8 * std::size_t(a), 3.0);
    reseal(folded);
    entries.push_back(lattice("a folding lattice", folded, kData,
                              "bad.lattice: cell 0 (0,0,0): the lattice folds: Jacobian "
                              "determinant changes sign, ..."));
    // Every control point in the plane z = 0: no volume anywhere.
    std::vector<std::uint8_t> flat = cube;
    for (std::size_t p = 0; p < 64; ++p)
        put_f64(flat, points_at + 24 * p + 16, 0.0);
    reseal(flat);
    entries.push_back(lattice("a flat lattice", flat, kData,
                              "bad.lattice: cell 0 (0,0,0): the lattice is degenerate: Jacobian "
                              "determinant 0 at ..."));
    return entries;
}

std::vector<BadInput> all_inputs(const std::filesystem::path& folder) {
    std::vector<BadInput> all;
    for (std::vector<BadInput> group :
         {glb_inputs(), document_inputs(folder), accessor_inputs(), mesh_inputs(), skin_inputs(),
          hierarchy_inputs(), animation_inputs(), limit_inputs(), lattice_inputs()}) {
        all.insert(all.end(), group.begin(), group.end());
    }
    return all;
}

}  // namespace

TEST_CASE("the catalogue: GLB containers") {
    CHECK(test::check_catalogue(glb_inputs()) == 10);
}

TEST_CASE("the catalogue: documents, buffers, buffer views and images") {
    test::TemporaryFolder folder;
    test::check_catalogue(document_inputs(folder.path));
}

TEST_CASE("the catalogue: accessors") {
    test::check_catalogue(accessor_inputs());
}

TEST_CASE("the catalogue: meshes and primitives") {
    test::check_catalogue(mesh_inputs());
}

TEST_CASE("the catalogue: skins, joints and weights") {
    test::check_catalogue(skin_inputs());
}

TEST_CASE("the catalogue: the node hierarchy and scenes") {
    test::check_catalogue(hierarchy_inputs());
}

TEST_CASE("the catalogue: animations") {
    test::check_catalogue(animation_inputs());
}

TEST_CASE("the catalogue: what a small file may make the importer allocate") {
    test::check_catalogue(limit_inputs());
}

TEST_CASE("the catalogue: lattice files") {
    test::check_catalogue(lattice_inputs());
}

TEST_CASE("the catalogue holds over 40 distinct inputs, each with its own message") {
    test::TemporaryFolder folder;
    const std::vector<BadInput> all = all_inputs(folder.path);
    MESSAGE(all.size() << " bad inputs");
    CHECK(all.size() >= 40);
    std::set<std::string> defects, messages;
    for (const BadInput& entry : all) {
        CHECK_MESSAGE(defects.insert(entry.defect).second, entry.defect);
        CHECK_MESSAGE(messages.insert(entry.message).second, entry.message);
        CHECK(entry.bytes.size() < 64 * 1024);
    }
}

TEST_CASE("the files the catalogue breaks load when intact") {
    for (const RawGltf& raw : {test::triangle(), skinned(), animated({0, 1}, {0, 1})}) {
        for (const std::vector<std::uint8_t>& bytes : {raw.gltf(), raw.glb()}) {
            const test::Imported imported = test::import_bytes(bytes, "good");
            CHECK_MESSAGE(imported.model.ok(), test::error_of(imported));
            CHECK(imported.warnings.empty());
        }
    }
    const Result<lattice::Lattice> box =
        offline::make_box_lattice(lattice::Aabb{{0, 0, 0}, {1, 1, 1}}, {4, 4, 4});
    const Result<lattice::Lattice> twisted = offline::make_twisted_lattice({6, 7, 8});
    REQUIRE(box.ok());
    REQUIRE(twisted.ok());
    CHECK(lattice::load_lattice(lattice::save_lattice(*box), "good").ok());
    CHECK(lattice::load_lattice(lattice::save_lattice(*twisted), "good").ok());
}
