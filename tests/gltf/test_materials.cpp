// Material import: COLOR_0 through the one accessor path (types and component types glTF
// allows, normalized integers decoded by glTF's equations), the material fields a viewer shows,
// and clear errors or warnings for malformed material input.
#include <doctest/doctest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "raw_gltf.h"

using namespace latticeskin;
using test::RawGltf;

namespace {

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// The triangle with a COLOR_0 accessor of these bytes.
RawGltf coloured_triangle(const void* data, std::size_t size, int component_type, const char* type,
                          bool normalized) {
    RawGltf raw = test::triangle();
    const int view = raw.view(data, size);
    const int colours = raw.accessor(view, component_type, 3, type, {{"normalized", normalized}});
    raw.json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = colours;
    return raw;
}

// The triangle with material 0 = `material` and one texture (without an image: none is needed).
RawGltf material_triangle(const nlohmann::json& material) {
    RawGltf raw = test::triangle();
    raw.json["textures"] = nlohmann::json::array({nlohmann::json::object()});
    raw.json["materials"] = nlohmann::json::array({material});
    raw.json["meshes"][0]["primitives"][0]["material"] = 0;
    return raw;
}

}  // namespace

TEST_CASE(
    "COLOR_0 as normalized u8 VEC4, normalized u16 VEC3 and float VEC4 decode to linear RGBA") {
    const std::uint8_t u8[12] = {255, 0, 51, 255, 0, 128, 255, 102, 17, 34, 68, 0};
    const test::Imported a = test::import(coloured_triangle(u8, sizeof u8, 5121, "VEC4", true));
    REQUIRE_MESSAGE(a.model.ok(), test::error_of(a));
    const latticeskin::Vector<glm::vec4>& ca = a.model->meshes[0].primitives[0].colors;
    REQUIRE(ca.size() == 3);
    CHECK(ca[0] == glm::vec4(1.0f, 0.0f, 51.0f / 255.0f, 1.0f));
    CHECK(ca[1] == glm::vec4(0.0f, 128.0f / 255.0f, 1.0f, 102.0f / 255.0f));
    CHECK(ca[2] == glm::vec4(17.0f / 255.0f, 34.0f / 255.0f, 68.0f / 255.0f, 0.0f));

    const std::uint16_t u16[9] = {65535, 0, 32768, 1, 2, 3, 13107, 26214, 39321};
    const test::Imported b = test::import(coloured_triangle(u16, sizeof u16, 5123, "VEC3", true));
    REQUIRE_MESSAGE(b.model.ok(), test::error_of(b));
    const latticeskin::Vector<glm::vec4>& cb = b.model->meshes[0].primitives[0].colors;
    REQUIRE(cb.size() == 3);
    CHECK(cb[0] == glm::vec4(1.0f, 0.0f, 32768.0f / 65535.0f, 1.0f));  // VEC3: alpha 1
    CHECK(cb[2] == glm::vec4(0.2f, 0.4f, 0.6f, 1.0f));

    const float f[12] = {0.5f, 0.25f, 0.125f, 1.0f, 0, 0, 0, 0, 1, 1, 1, 0.5f};
    const test::Imported c = test::import(coloured_triangle(f, sizeof f, 5126, "VEC4", false));
    REQUIRE_MESSAGE(c.model.ok(), test::error_of(c));
    CHECK(c.model->meshes[0].primitives[0].colors[0] == glm::vec4(0.5f, 0.25f, 0.125f, 1.0f));
}

TEST_CASE("a COLOR_0 of a type or component type glTF forbids is refused, naming the attribute") {
    const std::uint8_t bytes[12] = {};
    // Signed bytes, unnormalized bytes, and a VEC2.
    const std::string signed_bytes =
        test::error_of(test::import(coloured_triangle(bytes, sizeof bytes, 5120, "VEC4", true)));
    CHECK(contains(signed_bytes, "attributes.COLOR_0: "));
    CHECK(contains(signed_bytes, "must be float, or unsigned byte or short normalized"));
    const std::string raw_bytes =
        test::error_of(test::import(coloured_triangle(bytes, sizeof bytes, 5121, "VEC4", false)));
    CHECK(contains(raw_bytes, "attributes.COLOR_0: "));
    CHECK(contains(raw_bytes, "componentType 5121"));
    const float f[6] = {};
    const std::string vec2 =
        test::error_of(test::import(coloured_triangle(f, sizeof f, 5126, "VEC2", false)));
    CHECK(contains(vec2, "attributes.COLOR_0: "));
    CHECK(contains(vec2, "VEC2"));
}

TEST_CASE("material fields: alpha mode and cutoff, double-sided, emissive, texture uv sets") {
    const test::Imported imported =
        test::import(material_triangle({{"pbrMetallicRoughness",
                                         {{"baseColorFactor", {0.5, 0.25, 1.0, 0.75}},
                                          {"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}}},
                                        {"emissiveFactor", {0.1, 0.2, 0.3}},
                                        {"emissiveTexture", {{"index", 0}}},
                                        {"alphaMode", "MASK"},
                                        {"alphaCutoff", 0.25},
                                        {"doubleSided", true}}));
    REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
    const anim::Material& m = imported.model->materials[0];
    CHECK(m.base_color_factor == glm::vec4(0.5f, 0.25f, 1.0f, 0.75f));
    CHECK(m.base_color_texture == 0);
    CHECK(m.base_color_texcoord == 1);
    CHECK(m.emissive_factor == glm::vec3(0.1f, 0.2f, 0.3f));
    CHECK(m.emissive_texture == 0);
    CHECK(m.alpha_mode == anim::AlphaMode::mask);
    CHECK(m.alpha_cutoff == 0.25f);
    CHECK(m.double_sided);

    // glTF's defaults.
    const test::Imported plain = test::import(material_triangle(nlohmann::json::object()));
    REQUIRE_MESSAGE(plain.model.ok(), test::error_of(plain));
    const anim::Material& d = plain.model->materials[0];
    CHECK(d.alpha_mode == anim::AlphaMode::opaque);
    CHECK(d.alpha_cutoff == 0.5f);
    CHECK_FALSE(d.double_sided);
    CHECK(d.emissive_factor == glm::vec3(0.0f));
    CHECK(d.base_color_texture == -1);
}

TEST_CASE("malformed materials get an error naming the material, or a warning glTF allows") {
    CHECK(test::error_of(test::import(material_triangle({{"alphaCutoff", -0.5}}))) ==
          "test.gltf: materials[0]: alphaCutoff -0.5 is not a number >= 0");
    CHECK(test::error_of(test::import(material_triangle({{"alphaMode", "GLASS"}}))) ==
          "test.gltf: materials[0]: alphaMode \"GLASS\" is not OPAQUE, MASK or BLEND");
    CHECK(test::error_of(test::import(material_triangle(
              {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 3}}}}}}))) ==
          "test.gltf: materials[0]: baseColorTexture 3 does not exist (1 textures)");
    CHECK(test::error_of(test::import(material_triangle({{"emissiveTexture", {{"index", 1}}}}))) ==
          "test.gltf: materials[0]: emissiveTexture 1 does not exist (1 textures)");
    CHECK(contains(test::error_of(test::import(material_triangle({{"emissiveFactor", {1, 0}}}))),
                   "emissiveFactor"));

    // A texture coordinate set beyond TEXCOORD_1: drawn with TEXCOORD_0, said so.
    const test::Imported high = test::import(material_triangle(
        {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 2}}}}}}));
    REQUIRE_MESSAGE(high.model.ok(), test::error_of(high));
    CHECK(high.model->materials[0].base_color_texcoord == 0);
    bool warned = false;
    for (const std::string& warning : high.warnings)
        warned |= contains(warning, "materials[0]: baseColorTexture reads TEXCOORD_2");
    CHECK(warned);
}
