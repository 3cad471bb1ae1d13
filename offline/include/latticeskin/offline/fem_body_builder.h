// The FEM body (control/fem.h, paper §6.5) of a lattice's nodes and tetrahedra, with the DMFFD
// solver that retargets them; and that of a character's skeleton lattice, to push on
// top of its skeletal controller (CharacterInstance::controllers): the volume inside the skin's
// bind-pose surface, voxelised into tetrahedra; the nodes near its bones follow the skeleton
// (through the skeletal lattice below the FEM), the rest is elastic, with gravity and damping.
#pragma once

#include <cstdint>

#include "latticeskin/character/character.h"
#include "latticeskin/common/status.h"
#include "latticeskin/control/dmffd.h"
#include "latticeskin/control/fem.h"
#include "latticeskin/control/fem_builder.h"
#include "latticeskin/offline/dmffd_builder.h"

namespace latticeskin::offline {

// control::FemBody::create over `nodes` (in lattice coordinates), with the DMFFD solver over
// their embeddings built with dmffd_options.
Result<control::FemBody> build_fem_body(
    const lattice::Lattice& lattice, std::span<const glm::dvec3> nodes,
    std::span<const control::Tetrahedron> tetrahedra, std::span<const std::uint32_t> pinned,
    const control::FemParams& params = {},
    const DmffdOptions& dmffd_options = {control::fem_retarget_regularization});

struct CharacterFemOptions {
    control::FemParams params;  // the material, gravity (model space) and the step
    // The voxel cubes' edge (of the skin's bind-pose surface, every drawn primitive): the
    // lattice's cell edge (the smallest of its three) divided by this, so that the nodes
    // outnumber the control points they weigh on and the retargeting is a least-squares fit
    // where the surface is, not an under-determined one.
    double cubes_per_cell = 2.0;
    // The cubes grow until the body has at most this many nodes (control::VoxelOptions).
    std::uint32_t max_nodes = 3000;
    // Nodes this close to a bone (the segment from a skin joint's bind position to a child
    // joint's; for a joint without children, through the centroid of the vertices it
    // influences most to twice as far), as a fraction of the skin's bind-pose diagonal, are
    // pinned to the skeleton.
    double pin_radius = 0.05;
};

// The body of skeleton_lattices()[skeleton_lattice]: its drawn primitives' triangles in bind
// space, voxelised; pinned nodes near the bones of its joints, and every part of the volume
// they do not hold (control::anchor_free_parts) pinned whole. Fails when the skeleton lattice
// does not exist, on a surface the voxelisation refuses, or on a node outside the lattice (a
// lattice given to build_with_lattice may not cover the surface).
Result<control::FemBody> build_character_fem_body(const character::CharacterAsset& asset,
                                                  std::uint32_t skeleton_lattice,
                                                  const CharacterFemOptions& options = {});

}  // namespace latticeskin::offline
