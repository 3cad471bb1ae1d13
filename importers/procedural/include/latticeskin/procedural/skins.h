// A model's skinned mesh split into parts on several skins over one skeleton, as exporters make
// characters whose parts (body, clothes, hair) are skinned separately: the test suite's and the
// benchmark's multi-skin characters (one lattice per skeleton, character.h).
#pragma once

#include <cstdint>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/status.h"

namespace latticeskin::procedural {

// How split_skins binds the parts.
enum class PartSkins : std::uint8_t {
    // Every part on the mesh's own skin.
    shared,
    // Part k > 0 on a skin of its own: the mesh's skin with its joints in another order
    // (reversed, then rotated by k), the part's influences renumbered to match.
    permuted,
    // Part k > 0 on a skin of its own over the same joints, each inverse bind matrix followed by
    // a translation by k * 0.25 along x, and the part's rest positions moved back by it: the
    // same motion from another bind space.
    rebound,
    // Part k > 0 on a skin of its own over a copy of the skeleton (joints appended, same rest
    // transforms, which no clip animates): a skeleton disjoint from the others.
    own_skeleton,
};

// The model with the mesh of its first skinned mesh instance (one primitive, no morph targets)
// split into `parts` meshes of consecutive triangles, each with the vertices its triangles use
// (in order of first use), each drawn by its own mesh instance at that instance's joint and
// bound as `skins` says. Every part's vertex skins to where the mesh's vertex did (own_skeleton:
// while the copy is at rest). Part 0 takes the mesh's place, the others are appended; their mesh
// instances follow the mesh's. Errors (invalid_argument): no skinned mesh instance, a mesh with
// several primitives or morph targets, `parts` 0 or more than its triangles.
Result<anim::Model> split_skins(const anim::Model& model, std::uint32_t parts, PartSkins skins);

}  // namespace latticeskin::procedural
