#include "deformer.h"

#include <string>

namespace latticeskin::inspect {

namespace {

// The reference CPU path: morph targets, then linear blend skinning or the node's matrix.
class LinearBlendSkinning final : public Deformer {
public:
    Status deform(anim::ModelInstance& instance, std::uint32_t mesh_instance,
                  std::uint32_t primitive, std::span<glm::vec3> positions) override {
        return instance.deform(mesh_instance, primitive, positions);
    }
};

// The skeletal lattice's CPU path (no refinement, so vertices correspond one to one), posed
// like the dump's instance.
class SkeletalLattice final : public Deformer {
public:
    explicit SkeletalLattice(character::CharacterInstance character)
        : character_(std::move(character)) {}

    Status deform(anim::ModelInstance& instance, std::uint32_t mesh_instance,
                  std::uint32_t primitive, std::span<glm::vec3> positions) override {
        character_.animation().pose() = instance.pose();
        character_.animation().update_matrices();
        LATTICESKIN_RETURN_IF_ERROR(character_.update_from_matrices());
        return character_.deform(mesh_instance, primitive, positions);
    }

private:
    character::CharacterInstance character_;
};

}  // namespace

const char* deformer_modes() {
    return "lbs|lattice";
}

bool is_deformer_mode(std::string_view mode) {
    return mode == "lbs" || mode == "lattice";
}

Result<std::unique_ptr<Deformer>> make_deformer(
    std::string_view mode, std::shared_ptr<const anim::Model> model,
    const tools::LatticeArguments& lattice,
    std::shared_ptr<const character::CharacterAsset> baked) {
    if (mode == "lbs") return std::unique_ptr<Deformer>(std::make_unique<LinearBlendSkinning>());
    if (mode == "lattice") {
        if (!baked) {
            Result<character::CharacterAsset> asset = tools::build_character(model, lattice);
            if (!asset) return asset.status();
            baked = std::make_shared<const character::CharacterAsset>(std::move(asset).value());
        }
        Result<character::CharacterInstance> character =
            character::CharacterInstance::create(std::move(baked));
        if (!character) return character.status();
        return std::unique_ptr<Deformer>(
            std::make_unique<SkeletalLattice>(std::move(character).value()));
    }
    return invalid_argument(format("--mode %s is not supported (supported: %s)",
                                   std::string(mode).c_str(), deformer_modes()));
}

}  // namespace latticeskin::inspect
