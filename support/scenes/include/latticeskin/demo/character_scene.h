// A character on the GPU through the character layer. Per frame the instance's animation,
// controller stacks and refinement run on the CPU (CharacterInstance), then
// gl::CharacterBuffers uploads what changed (control points, joint matrices, the refinement's
// dirty ranges, morphed rest data, node matrices) and each primitive is drawn with the
// renderer's programs: lattice-bound ones with the FFD, blend and LBS programs (one draw range
// each at most), rigid ones with the pass-through program and their node matrix.
// Materials: what gl::DrawOptions takes of a glTF material (base colour factor, texture and its
// uv set, COLOR_0, emissive factor and texture, alpha mode and cutoff, double-sided), textures
// decoded once; blended primitives are drawn after the others, farthest centre first.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "latticeskin/character/character.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/demo/scene.h"
#include "latticeskin/gl/character_buffers.h"

namespace latticeskin::demo {

struct SurfaceMaterial {
    glm::vec4 base_color{1.0f};
    std::int32_t texture = -1;  // into the scene's decoded textures, or -1
    std::uint32_t texcoord = 0;
    glm::vec3 emissive{0.0f};
    std::int32_t emissive_texture = -1;  // like texture
    std::uint32_t emissive_texcoord = 0;
    gl::AlphaMode alpha_mode = gl::AlphaMode::opaque;
    float alpha_cutoff = 0.5f;
    bool double_sided = false;
};

// "off", "pixels", "fraction"
std::optional<character::RefinementLod::Mode> parse_refinement_mode(std::string_view name);
const char* to_string(character::RefinementLod::Mode mode);

class CharacterScene final : public Scene {
public:
    // `name` names the model in description(); warnings (textures that do not decode) go to log.
    static Result<std::unique_ptr<CharacterScene>> create(
        gl::Renderer& renderer, std::shared_ptr<const character::CharacterAsset> asset,
        std::string name, const LogSink& log = {});

    ~CharacterScene() override;

    character::CharacterInstance& instance() { return instance_; }
    const gl::CharacterBuffers& buffers() const { return *buffers_; }
    gl::CharacterBuffers& buffers() { return *buffers_; }
    // Per primitive of buffers().primitives().
    std::span<const SurfaceMaterial> materials() const { return materials_; }

    // The level of detail the samples refine at from the next update on: off; the asset's
    // finest threshold as a fraction of each primitive's diagonal; or `pixels` of criterion
    // error on screen, with the pixels per model unit set_view() gives. An asset built without
    // refinement stays off (refinement_mode() says so). Refused for pixels not positive.
    Status set_refinement(character::RefinementLod::Mode mode, double pixels);
    character::RefinementLod::Mode refinement_mode() const {
        return instance_.refinement_lod().mode;
    }
    // The camera the coming frames are seen with, and the viewport's size in pixels: the
    // instance's pixels per model unit at the centre of its current bounds
    // (character::pixels_per_unit, the lattice primitives being drawn in model space), which
    // the pixels mode's threshold is converted with.
    Status set_view(const gl::Camera& camera, const glm::vec2& viewport);

    // A mass-spring (the soft preset) on top of every skeleton lattice's stack.
    Status add_jiggle();
    // An FEM body (offline::build_character_fem_body, default options) on top of every skin
    // lattice's stack.
    Status add_fem();

    std::string description() const override;
    std::uint32_t animation_count() const override;
    std::string animation_name(std::uint32_t animation) const override;
    std::uint32_t animation() const override { return clip_; }
    Status select_animation(std::uint32_t animation) override;
    double duration() const override;
    Status update(double time, double dt) override;
    // Advances the instance's own playback by dt >= 0 seconds (layers, fades and events as the
    // animator plays them, rather than update()'s seek of every layer), then uploads.
    Status advance(double dt);
    void reset() override;
    lattice::AabbF bounds() override;
    SceneStats stats() const override;
    Status draw(gl::Renderer& renderer, const gl::Camera& camera,
                const SceneDraw& options) override;

private:
    CharacterScene(character::CharacterInstance instance, std::string name);
    Status draw_primitive(gl::Renderer& renderer, std::uint32_t primitive, const gl::Camera& camera,
                          const SceneDraw& options);

    std::shared_ptr<const character::CharacterAsset> asset_;
    std::string name_;
    character::CharacterInstance instance_;
    std::uint32_t clip_ = 0;
    bool jiggle_ = false;
    std::string fem_;  // what add_fem() added, for description()
    std::optional<gl::CharacterBuffers> buffers_;
    Vector<SurfaceMaterial> materials_;
    Vector<gl::Texture2D> textures_;
    Vector<std::pair<float, std::uint32_t>> blended_;  // draw()'s sort: distance, primitive
};

}  // namespace latticeskin::demo
