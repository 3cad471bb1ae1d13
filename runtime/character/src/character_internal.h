// What the character's source files and the character builder (offline/src/character_builder.cpp)
// share beyond the public header.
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

// The private parts of CharacterAsset, for the set-up (offline::build_character) and load_bake.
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
};

}  // namespace latticeskin::character
