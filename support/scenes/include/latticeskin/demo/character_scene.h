// A character on the GPU through the character layer. Per frame: the instance's animation,
// controller stacks and refinement run on the CPU (CharacterInstance), then
//  - per skin lattice, one DeformerBuffers gets the control points and the skin's joint
//    matrices;
//  - per skinned (lattice-bound) primitive, a LatticeMesh gets the refinement's output through
//    its dirty ranges and draws its triangles with the FFD, blend and LBS programs (see
//    lattice_mesh.h); directly skinned vertices that morph targets displace get their morphed
//    rest data uploaded, since the GPU programs do not morph;
//  - unskinned (node-animated) and morph-only primitives take the reference CPU path
//    (CharacterInstance::deform, i.e. anim::ModelInstance::deform) and are drawn as uploaded
//    with the pass-through program.
// Materials: base colour factor times the base colour texture (decoded once).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "latticeskin/character/character.h"
#include "latticeskin/demo/lattice_mesh.h"
#include "latticeskin/demo/scene.h"

namespace latticeskin::demo {

struct SurfaceMaterial {
    glm::vec4 base_color{1.0f};
    std::int32_t texture = -1;  // into the scene's decoded textures, or -1
};

class CharacterScene final : public Scene {
public:
    // Everything a lattice-bound primitive of a mesh instance draws with.
    struct LatticeDraw {
        std::uint32_t mesh_instance = 0;
        std::uint32_t primitive = 0;
        std::uint32_t lattice_primitive = 0;  // into CharacterAsset::primitives()
        LatticeMesh mesh;
        SurfaceMaterial material;
    };

    // `name` names the model in description(); warnings (textures that do not decode) go to log.
    static Result<std::unique_ptr<CharacterScene>> create(
        gl::Renderer& renderer, std::shared_ptr<const character::CharacterAsset> asset,
        std::string name, const LogSink& log = {});

    ~CharacterScene() override;

    character::CharacterInstance& instance() { return instance_; }
    std::span<const LatticeDraw> lattice_draws() const { return lattice_draws_; }
    gl::DeformerBuffers& deformer(std::uint32_t skin_lattice) { return deformers_[skin_lattice]; }

    // A mass-spring (the soft preset) on top of every skin lattice's stack.
    Status add_jiggle();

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
    struct ReferenceDraw {
        std::uint32_t mesh_instance = 0;
        std::uint32_t primitive = 0;
        gl::MeshBuffers mesh;
        SurfaceMaterial material;
        bool computed_normals = false;  // the primitive has none: area-weighted face normals
        std::vector<glm::vec3> positions, normals;
        std::vector<glm::vec2> uvs;  // TEXCOORD_0, or zeros
    };

    CharacterScene(std::shared_ptr<const character::CharacterAsset> asset, std::string name);
    Status upload();
    Status upload_reference(ReferenceDraw& draw);  // CPU deformation, then all vertices

    std::shared_ptr<const character::CharacterAsset> asset_;
    std::string name_;
    character::CharacterInstance instance_;
    std::uint32_t clip_ = 0;
    bool jiggle_ = false;
    std::vector<gl::DeformerBuffers> deformers_;  // per skin lattice
    std::vector<LatticeDraw> lattice_draws_;
    std::vector<ReferenceDraw> reference_draws_;
    std::vector<gl::Texture2D> textures_;
    // Scratch for the morphed rest data of directly skinned vertices, and for bounds().
    std::vector<glm::vec3> morphed_positions_, morphed_normals_, deformed_;
};

}  // namespace latticeskin::demo
