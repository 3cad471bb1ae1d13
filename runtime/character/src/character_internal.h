// What the character's source files and its builders (offline/src/character_builder.cpp,
// bake_writer.cpp) share beyond the public header.
#pragma once

#include <optional>

#include "latticeskin/character/character.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::character {

// Whether two inverse bind matrices of one joint bind it the same way: every entry equal within
// 1e-5 of the larger matrix's largest entry (skins exported from one skeleton may round them
// differently).
bool same_bind(const glm::mat4& a, const glm::mat4& b);

// What the set-up computes per lattice-bound primitive, and a bake file stores; the rest of a
// LatticePrimitive is derived from it and the model (CharacterAssetAccess::finish).
struct StoredPrimitive {
    std::uint32_t mesh = 0;
    std::uint32_t primitive = 0;
    std::uint32_t skin = 0;
    std::uint32_t skeleton_lattice = 0;  // the one serving `skin`
    Vector<lattice::Embedding> embeddings;
    Vector<float> direct_weight;
    Vector<glm::vec3> normals;  // lattice_normals() of the primitive
    // Built (offline) or assembled (bake) from refine_input(); always set before finish().
    std::optional<refine::RefineMesh> refine_mesh;
    RefinementPeaks refine_peaks;  // recorded by the set-up, stored in bakes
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
    static Vector<SkeletonLattice>& skeleton_lattices(CharacterAsset& asset) {
        return asset.skeleton_lattices_;
    }
    // The joints and joint maps of a skeleton lattice serving `skins` (ascending, each in the
    // model; SkeletonLattice). Fails, naming the skins and the joint, when two of them share a
    // joint with different inverse bind matrices (same_bind), or when the joints overflow the
    // 16-bit joint indices of influences.
    static Status lattice_joints(const anim::Model& model, std::span<const std::uint32_t> skins,
                                 Vector<LatticeJoint>& joints,
                                 Vector<Vector<std::uint32_t>>& joint_maps);
    // Per vertex: the primitive's normals, or area-weighted face normals when it has none.
    static Vector<glm::vec3> lattice_normals(const anim::Primitive& primitive);
    // What a stored primitive's refinement mesh is made of: the primitive's rest positions, UVs
    // and indices, the stored embeddings and normals, and `refinable` (filled here: no triangle
    // touching a vertex with a direct weight above zero refines). Views: primitive, stored and
    // refinable must outlive the input.
    static refine::RefineMeshInput refine_input(const anim::Primitive& primitive,
                                                const StoredPrimitive& stored,
                                                Vector<std::uint8_t>& refinable);
    // Derives every LatticePrimitive from the stored data, and the reference-path bounds and
    // instance map; the data must be consistent with the model (checked by the caller).
    static Status finish(CharacterAsset& asset, Vector<StoredPrimitive> stored);
};

}  // namespace latticeskin::character
