// What the character's source files share beyond the public header.
#pragma once

#include "latticeskin/character/character.h"

namespace latticeskin::character {

// What the set-up computes per lattice-bound primitive, and a bake file stores; the rest of a
// LatticePrimitive is derived from it and the model (CharacterAssetAccess::finish).
struct StoredPrimitive {
    std::uint32_t mesh = 0;
    std::uint32_t primitive = 0;
    std::uint32_t skin_lattice = 0;
    std::vector<lattice::Embedding> embeddings;
    std::vector<float> direct_weight;
};

struct CharacterAssetAccess {
    static CharacterAsset blank(std::shared_ptr<const anim::Model> model,
                                const CharacterOptions& options, bool lattice_given) {
        CharacterAsset asset;
        asset.model_ = std::move(model);
        asset.options_ = options;
        asset.lattice_given_ = lattice_given;
        return asset;
    }
    static std::vector<SkinLattice>& skin_lattices(CharacterAsset& asset) {
        return asset.skin_lattices_;
    }
    // Derives every LatticePrimitive from the stored data, and the reference-path bounds and
    // instance map; the data must be consistent with the model (checked by the caller).
    static Status finish(CharacterAsset& asset, std::vector<StoredPrimitive> stored);
    // The set-up behind CharacterAsset::build and build_with_lattice (shared_lattice may be
    // null: fit a box per skin).
    static Result<CharacterAsset> build(std::shared_ptr<const anim::Model> model,
                                        const lattice::Lattice* shared_lattice,
                                        const CharacterOptions& options, const LogSink& log);
};

}  // namespace latticeskin::character
