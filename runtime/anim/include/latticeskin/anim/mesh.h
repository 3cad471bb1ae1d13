// Mesh assets: primitives with their rest geometry, morph targets and skin influences, plus
// the materials, textures and (still encoded) images they reference.
#pragma once

#include <cstdint>
#include <string>
#include "latticeskin/common/memory.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace latticeskin::anim {

// Triangle strips and fans are converted to triangles, line strips and loops to lines.
// Only triangles are drawn (and refined); points and lines are kept for completeness.
enum class Topology : std::uint8_t { triangles, lines, points };

const char* to_string(Topology topology);

// Deltas added to the rest attributes, scaled by the target's weight. An empty array means
// the target does not displace that attribute.
struct MorphTarget {
    Vector<glm::vec3> positions;
    Vector<glm::vec3> normals;
};

// Linear-blend-skinning influences: `per_vertex` (joint, weight) pairs per vertex, indices
// into the skin's joint list. Every JOINTS_n/WEIGHTS_n set of the source is kept; per vertex
// the pairs are sorted by decreasing weight, zero weights are dropped and the remaining ones
// sum to 1. A vertex with fewer influences than `per_vertex` is padded with (0, 0.0f).
struct SkinInfluences {
    std::uint32_t per_vertex = 0;
    Vector<std::uint16_t> joints;  // vertex_count * per_vertex
    Vector<float> weights;         // vertex_count * per_vertex

    bool empty() const { return per_vertex == 0; }
};

struct Primitive {
    Topology topology = Topology::triangles;
    Vector<glm::vec3> positions;    // defines the vertex count
    Vector<glm::vec3> normals;      // unit length, or empty (the renderer shades flat)
    Vector<glm::vec4> tangents;     // xyz unit, w = ±1, or empty
    Vector<glm::vec2> uv0;          // or empty
    Vector<glm::vec2> uv1;          // or empty
    Vector<glm::vec4> colors;       // linear RGBA, or empty
    Vector<std::uint32_t> indices;  // 3 per triangle, 2 per line, 1 per point; never empty
    std::int32_t material = -1;     // into Model::materials, or -1 for the default
    Vector<MorphTarget> morph_targets;
    SkinInfluences influences;
    glm::vec3 bounds_min{0.0f};  // of the rest positions
    glm::vec3 bounds_max{0.0f};

    std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(positions.size()); }
    bool drawn() const { return topology == Topology::triangles; }
};

struct Mesh {
    String name;
    Vector<Primitive> primitives;   // all with the same number of morph targets
    Vector<float> default_weights;  // one per morph target (zeros when the source had none)

    std::uint32_t morph_target_count() const {
        return static_cast<std::uint32_t>(default_weights.size());
    }
};

// glTF's alphaMode: OPAQUE ignores alpha, MASK keeps fragments whose alpha is at least the
// cutoff (opaque), BLEND composites them over what lies behind.
enum class AlphaMode : std::uint8_t { opaque, mask, blend };
const char* to_string(AlphaMode mode);

// What a viewer shows of a glTF metallic-roughness material: colours are linear (the sRGB
// colour textures are decoded by the renderer). Texture coordinates name TEXCOORD_n (0 or 1 are
// drawn).
struct Material {
    String name;
    glm::vec4 base_color_factor{1.0f};
    std::int32_t base_color_texture = -1;   // into Model::textures, or -1
    std::uint32_t base_color_texcoord = 0;  // which UV set the texture reads
    glm::vec3 emissive_factor{0.0f};
    std::int32_t emissive_texture = -1;  // into Model::textures, or -1
    std::uint32_t emissive_texcoord = 0;
    AlphaMode alpha_mode = AlphaMode::opaque;
    float alpha_cutoff = 0.5f;  // MASK only; finite and >= 0
    bool double_sided = false;  // false: back faces are culled
};

enum class TextureWrap : std::uint16_t { repeat, clamp_to_edge, mirrored_repeat };
enum class TextureFilter : std::uint16_t {
    unspecified,
    nearest,
    linear,
    nearest_mipmap_nearest,
    linear_mipmap_nearest,
    nearest_mipmap_linear,
    linear_mipmap_linear
};

struct Texture {
    std::int32_t image = -1;  // into Model::images, or -1 when an extension provides it
    TextureWrap wrap_s = TextureWrap::repeat;
    TextureWrap wrap_t = TextureWrap::repeat;
    TextureFilter mag_filter = TextureFilter::unspecified;
    TextureFilter min_filter = TextureFilter::unspecified;
};

// An image as stored in the file (PNG, JPEG, ...). Its header was read and bounded on
// import; pixels are decoded on demand (latticeskin/gltf/image_decode.h), so loading a model
// for animation never decodes textures.
struct Image {
    String name;
    String mime_type;         // may be empty when the source gave none
    String uri;               // the external file it came from, for messages; empty if embedded
    std::uint32_t width = 0;  // from the header; 0 when the format is not recognised
    std::uint32_t height = 0;
    std::uint32_t channels = 0;
    Vector<std::uint8_t> encoded;
};

}  // namespace latticeskin::anim
