// The accessor decoder through whole files: strides, normalized integers, KHR_mesh_quantization
// types, sparse accessors, index widths, topology conversion and skin influence sets.
#include <doctest/doctest.h>

#include <cmath>

#include "raw_gltf.h"

using namespace latticeskin;
using test::RawGltf;

namespace {

constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
              kUnsignedInt = 5125, kFloat = 5126;

anim::Primitive first_primitive(const test::Imported& imported) {
    REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
    return imported.model->meshes.at(0).primitives.at(0);
}

void quantized(RawGltf& raw) {
    raw.json["extensionsUsed"] = {"KHR_mesh_quantization"};
    raw.json["extensionsRequired"] = {"KHR_mesh_quantization"};
}

}  // namespace

TEST_CASE("interleaved attributes are read through byteStride") {
    RawGltf raw;
    // position xyz, normal xyz per vertex: stride 24.
    const std::vector<float> interleaved = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1};
    const int view = raw.view(interleaved, 24);
    const int position =
        raw.accessor(view, kFloat, 3, "VEC3", {{"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
    const int normal = raw.accessor(view, kFloat, 3, "VEC3", {{"byteOffset", 12}});
    raw.mesh_node({{"POSITION", position}, {"NORMAL", normal}});
    const anim::Primitive primitive = first_primitive(test::import(raw));
    CHECK(primitive.positions == latticeskin::Vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    CHECK(primitive.normals == latticeskin::Vector<glm::vec3>(3, glm::vec3(0, 0, 1)));
    CHECK(primitive.indices == latticeskin::Vector<std::uint32_t>{0, 1, 2});  // none given: 0..n-1
}

TEST_CASE(
    "KHR_mesh_quantization: normalized unsigned short positions, byte normals, raw byte UVs") {
    RawGltf raw;
    quantized(raw);
    // unsigned short xyz + 2 bytes of padding per vertex (stride 8).
    const std::vector<std::uint16_t> positions = {0,     0, 0, 0,     65535, 0,
                                                  32768, 0, 0, 65535, 65535, 0};
    const std::vector<std::int8_t> normals = {127, 0, 0, 0, -128, 0, 0, 0, 0, -127, 0, 0};
    const std::vector<std::uint8_t> uvs = {2, 3, 0, 255, 7, 1};
    const int p =
        raw.accessor(raw.view(positions, 8), kUnsignedShort, 3, "VEC3",
                     {{"normalized", true}, {"min", {0, 0, 0}}, {"max", {65535, 65535, 65535}}});
    const int n = raw.accessor(raw.view(normals, 4), kByte, 3, "VEC3", {{"normalized", true}});
    const int t = raw.accessor(raw.view(uvs), kUnsignedByte, 3, "VEC2");
    raw.mesh_node({{"POSITION", p}, {"NORMAL", n}, {"TEXCOORD_0", t}});
    const anim::Primitive primitive = first_primitive(test::import(raw));
    CHECK(primitive.positions[0] == glm::vec3(0, 0, 0));
    CHECK(primitive.positions[1] == glm::vec3(1, 0, 32768.0f / 65535.0f));
    CHECK(primitive.positions[2] == glm::vec3(0, 1, 1));
    // max(c / 127, -1): -128 decodes to -1 like -127.
    CHECK(primitive.normals == latticeskin::Vector<glm::vec3>{{1, 0, 0}, {-1, 0, 0}, {0, -1, 0}});
    CHECK(primitive.uv0 == latticeskin::Vector<glm::vec2>{{2, 3}, {0, 255}, {7, 1}});
}

TEST_CASE("signed short positions without normalized keep their integer values") {
    RawGltf raw;
    quantized(raw);
    const std::vector<std::int16_t> positions = {-3, 4, 5, 0, 100, -200, 300, 0, 1, 2, 3, 0};
    const int p = raw.accessor(raw.view(positions, 8), kShort, 3, "VEC3");
    raw.mesh_node({{"POSITION", p}});
    const anim::Primitive primitive = first_primitive(test::import(raw));
    CHECK(primitive.positions ==
          latticeskin::Vector<glm::vec3>{{-3, 4, 5}, {100, -200, 300}, {1, 2, 3}});
}

TEST_CASE("a sparse accessor without bufferView starts from zeros") {
    RawGltf raw;
    const std::vector<std::uint16_t> indices = {1, 2};
    const std::vector<float> values = {1, 0, 0, 0, 1, 0};
    const int index_view = raw.view(indices);
    const int value_view = raw.view(values);
    const int p = raw.accessor(
        -1, kFloat, 3, "VEC3",
        {{"sparse",
          {{"count", 2},
           {"indices", {{"bufferView", index_view}, {"componentType", kUnsignedShort}}},
           {"values", {{"bufferView", value_view}}}}}});
    raw.mesh_node({{"POSITION", p}});
    const anim::Primitive primitive = first_primitive(test::import(raw));
    CHECK(primitive.positions == latticeskin::Vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
}

TEST_CASE("a sparse accessor over a bufferView replaces only its indexed elements") {
    RawGltf raw = test::triangle();
    const std::vector<std::uint8_t> indices = {0, 2};
    const std::vector<float> values = {5, 5, 5, 7, 7, 7};
    const int index_view = raw.view(indices);
    const int value_view = raw.view(values);
    raw.json["accessors"][0]["sparse"] = {
        {"count", 2},
        {"indices", {{"bufferView", index_view}, {"componentType", kUnsignedByte}}},
        {"values", {{"bufferView", value_view}}}};
    const anim::Primitive primitive = first_primitive(test::import(raw));
    CHECK(primitive.positions == latticeskin::Vector<glm::vec3>{{5, 5, 5}, {1, 0, 0}, {7, 7, 7}});
}

TEST_CASE("indices of every width, and strips and fans become triangles") {
    for (const int type : {kUnsignedByte, kUnsignedShort, kUnsignedInt}) {
        RawGltf raw = test::triangle();
        const std::vector<std::uint32_t> wide = {2, 1, 0};
        std::vector<std::uint8_t> bytes;
        for (const std::uint32_t index : wide) {
            const int size = type == kUnsignedByte ? 1 : type == kUnsignedShort ? 2 : 4;
            for (int b = 0; b < size; ++b)
                bytes.push_back(std::uint8_t(index >> (8 * b)));
        }
        raw.json["meshes"][0]["primitives"][0]["indices"] =
            raw.accessor(raw.view(bytes), type, 3, "SCALAR");
        CHECK(first_primitive(test::import(raw)).indices ==
              latticeskin::Vector<std::uint32_t>{2, 1, 0});
    }
    RawGltf raw;
    const std::vector<float> square = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const int p =
        raw.accessor(raw.view(square), kFloat, 4, "VEC3", {{"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
    raw.mesh_node({{"POSITION", p}}, -1, 5);  // TRIANGLE_STRIP 0 1 2 3
    CHECK(first_primitive(test::import(raw)).indices ==
          latticeskin::Vector<std::uint32_t>{0, 1, 2, 1, 3, 2});
    raw.mesh_node({{"POSITION", p}}, -1, 6);  // TRIANGLE_FAN 0 1 2 3
    CHECK(first_primitive(test::import(raw)).indices ==
          latticeskin::Vector<std::uint32_t>{1, 2, 0, 2, 3, 0});
    raw.mesh_node({{"POSITION", p}}, -1, 2);  // LINE_LOOP
    const test::Imported lines = test::import(raw);
    CHECK(first_primitive(lines).indices ==
          latticeskin::Vector<std::uint32_t>{0, 1, 1, 2, 2, 3, 3, 0});
    CHECK(first_primitive(lines).topology == anim::Topology::lines);
    CHECK_FALSE(first_primitive(lines).drawn());
    CHECK(lines.warnings ==
          std::vector<std::string>{"test.gltf: meshes[0].primitives[0]: LINE_LOOP imported but "
                                   "neither refined nor drawn"});
}

namespace {

// Node 0 draws mesh 0 skinned by skin 0, whose joints are nodes 1..8 (children of node 1, their
// common root).
void make_skinned(RawGltf& raw, const nlohmann::json& attributes) {
    raw.json["meshes"][0]["primitives"][0]["attributes"].update(attributes);
    raw.json["nodes"][0]["skin"] = 0;
    raw.json["nodes"].push_back({{"children", {2, 3, 4, 5, 6, 7, 8}}});
    for (int j = 2; j <= 8; ++j)
        raw.json["nodes"].push_back(nlohmann::json::object());
    raw.json["skins"] = {{{"joints", {1, 2, 3, 4, 5, 6, 7, 8}}}};
}

}  // namespace

TEST_CASE("every JOINTS_n/WEIGHTS_n set is kept: zero weights dropped, sorted, renormalised") {
    RawGltf raw = test::triangle();
    const std::vector<std::uint8_t> joints0 = {0, 1, 2, 3, 4, 0, 0, 0, 7, 6, 0, 0};
    const std::vector<float> weights0 = {0.2f, 0.2f, 0, 0, 1, 0, 0, 0, 0.25f, 0.25f, 0, 0};
    const std::vector<std::uint16_t> joints1 = {5, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4};
    const std::vector<float> weights1 = {0.4f, 0, 0, 0, 0, 0, 0, 0, 0.125f, 0.125f, 0.125f, 0.125f};
    make_skinned(raw, {{"JOINTS_0", raw.accessor(raw.view(joints0), kUnsignedByte, 3, "VEC4")},
                       {"WEIGHTS_0", raw.accessor(raw.view(weights0), kFloat, 3, "VEC4")},
                       {"JOINTS_1", raw.accessor(raw.view(joints1), kUnsignedShort, 3, "VEC4")},
                       {"WEIGHTS_1", raw.accessor(raw.view(weights1), kFloat, 3, "VEC4")}});
    const test::Imported imported = test::import(raw);
    const anim::SkinInfluences& influences = first_primitive(imported).influences;
    REQUIRE(influences.per_vertex == 6);  // vertex 2 has six non-zero weights
    // Vertex 0: 0.2, 0.2, 0.4 sum to 0.8 -> 0.5 (joint 5), 0.25 (joint 0), 0.25 (joint 1).
    CHECK(std::vector<std::uint16_t>(influences.joints.begin(), influences.joints.begin() + 3) ==
          std::vector<std::uint16_t>{5, 0, 1});
    CHECK(std::abs(influences.weights[0] - 0.5f) < 1e-7f);
    CHECK(std::abs(influences.weights[1] - 0.25f) < 1e-7f);
    CHECK(influences.weights[3] == 0.0f);  // padding
    // Vertex 1: one influence.
    CHECK(influences.joints[6] == 4);
    CHECK(influences.weights[6] == 1.0f);
    // Vertex 2: 0.25, 0.25 then four of 0.125.
    CHECK(std::vector<std::uint16_t>(influences.joints.begin() + 12, influences.joints.end()) ==
          std::vector<std::uint16_t>{7, 6, 1, 2, 3, 4});
    CHECK(imported.model->mesh_instances[0].skin == 0);
}

TEST_CASE("normalized unsigned byte weights are decoded and renormalised") {
    RawGltf raw = test::triangle();
    const std::vector<std::uint8_t> joints = {0, 1, 0, 0, 2, 0, 0, 0, 3, 4, 5, 0};
    const std::vector<std::uint8_t> weights = {128, 127, 0, 0, 255, 0, 0, 0, 85, 85, 85, 0};
    make_skinned(raw, {{"JOINTS_0", raw.accessor(raw.view(joints), kUnsignedByte, 3, "VEC4")},
                       {"WEIGHTS_0", raw.accessor(raw.view(weights), kUnsignedByte, 3, "VEC4",
                                                  {{"normalized", true}})}});
    const anim::SkinInfluences influences = first_primitive(test::import(raw)).influences;
    REQUIRE(influences.per_vertex == 3);
    CHECK(std::abs(influences.weights[0] - 128.0f / 255.0f) < 1e-7f);
    CHECK(std::abs(influences.weights[1] - 127.0f / 255.0f) < 1e-7f);
    CHECK(influences.weights[3] == 1.0f);
    for (int k = 0; k < 3; ++k)
        CHECK(std::abs(influences.weights[6 + std::size_t(k)] - 1.0f / 3.0f) < 1e-7f);
}

TEST_CASE("normalized short rotation keys are decoded and normalised") {
    RawGltf raw = test::triangle();
    const std::vector<float> times = {0.0f, 1.0f};
    // (0, 0, 0, 1) and about 90 degrees about z, slightly off unit length once decoded.
    const std::vector<std::int16_t> rotations = {0, 0, 0, 32767, 0, 0, 23170, 23170};
    const int input =
        raw.accessor(raw.view(times), kFloat, 2, "SCALAR", {{"min", {0}}, {"max", {1}}});
    const int output = raw.accessor(raw.view(rotations), kShort, 2, "VEC4", {{"normalized", true}});
    raw.animate(input, output, 0, "rotation");
    const test::Imported imported = test::import(raw);
    REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
    const anim::AnimationClip& clip = imported.model->clips.at(0);
    REQUIRE(clip.tracks.size() == 1);
    const std::span<const float> values = clip.track_values(clip.tracks[0]);
    CHECK(values[3] == 1.0f);
    CHECK(std::abs(values[6] - std::sqrt(0.5f)) < 1e-7f);
    CHECK(std::abs(values[7] - std::sqrt(0.5f)) < 1e-7f);
    CHECK(clip.duration == 1.0f);
}

TEST_CASE("sparse morph target deltas and default weights") {
    RawGltf raw = test::triangle();
    const std::vector<std::uint8_t> indices = {1};
    const std::vector<float> delta = {0, 0, 2};
    const int index_view = raw.view(indices);
    const int value_view = raw.view(delta);
    const int target =
        raw.accessor(-1, kFloat, 3, "VEC3",
                     {{"min", {0, 0, 0}},
                      {"max", {0, 0, 2}},
                      {"sparse",
                       {{"count", 1},
                        {"indices", {{"bufferView", index_view}, {"componentType", kUnsignedByte}}},
                        {"values", {{"bufferView", value_view}}}}}});
    raw.json["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", target}}};
    raw.json["meshes"][0]["weights"] = {0.25};
    const test::Imported imported = test::import(raw);
    const anim::Primitive& primitive = first_primitive(imported);
    REQUIRE(primitive.morph_targets.size() == 1);
    CHECK(primitive.morph_targets[0].positions ==
          latticeskin::Vector<glm::vec3>{{0, 0, 0}, {0, 0, 2}, {0, 0, 0}});
    CHECK(primitive.morph_targets[0].normals.empty());
    CHECK(imported.model->rest_morph_weights == latticeskin::Vector<float>{0.25f});
}

TEST_CASE("GLB and embedded .gltf of the same document import identically") {
    RawGltf raw = test::triangle();
    const test::Imported embedded = test::import_bytes(raw.gltf(), "a.gltf");
    const test::Imported binary = test::import_bytes(raw.glb(), "a.glb");
    REQUIRE(embedded.model.ok());
    REQUIRE_MESSAGE(binary.model.ok(), test::error_of(binary));
    CHECK(binary.model->meshes[0].primitives[0].positions ==
          embedded.model->meshes[0].primitives[0].positions);
}
