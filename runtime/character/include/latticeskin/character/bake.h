// Bake files: a character asset, whole — the model it plays (skeleton, clips, meshes with their
// rest data, influences and morph targets, skins, materials and images) and everything the
// set-up (offline::build_character) computed: per skeleton lattice its skins, its lattice with
// its LTT and the control points' bone coefficients; per primitive the vertex embeddings, the
// lattice/direct choice and the refinement mesh's welding, adjacency and centroid embeddings,
// and its refinement's peaks.
// A game loads a bake with load_bake alone: no glTF, no JSON, no Eigen. Bakes are written
// offline (latticeskin/offline/bake_writer.h), which is also where load_or_build lives.
//
// Format (version 4; version 3, one lattice per skin, is refused): the framing of
// latticeskin/common/binary_file.h (magic "LSKBAKE\0", version, payload size, FNV-1a checksum),
// then the payload, little-endian; an array is a u32 count and its elements back to back, a
// string a u32 byte count and its bytes:
//   options    every CharacterOptions field and whether the lattice was given (not fitted)
//   model      skeleton (names, parents, rest transforms as 10 floats, source nodes, joint of
//              node), meshes (name, default weights, primitives: topology, material, bounds,
//              positions, normals, tangents, uv0, uv1, colors, indices, morph targets,
//              influences), skins, clips (name, duration, tracks, key pools, markers), mesh
//              instances, rest morph weights, materials (base colour, emissive, alpha mode and
//              cutoff, double-sided), textures, images (with their encoded bytes), scenes,
//              default scene — every field of anim::Model, in its declaration order
//   lattices   per skeleton lattice: its skins (ascending), bind-pose diagonal, a lattice file
//              (lattice_file.h), bones per point, joint count, (joint, vec4 coefficient) per
//              slot; its joints and joint maps are derived from its skins
//   primitives per lattice primitive: mesh, primitive, skin, per vertex the embedding
//              (cells, then (s,t,u)) and direct weight; its refinement mesh's welded vertex per
//              corner, per root the neighbours and their edges, the state and the centroid's
//              embedding, the boundary and non-manifold edge counts, and the refinement
//              peaks the set-up recorded (RefinementPeaks: what instances are sized by)
// What the runtime derives from these (compacted direct parts, cell-grouped embeddings, lattice
// normals, refinement corners and statistics, bounds) is not stored, so loading cannot meet a
// copy that disagrees, and a loaded bake saves back to the bytes it was loaded from.
//
// Loading copies: the asset's arrays are owning Vectors, so every array is copied out of the
// bytes (one memcpy per array on a little-endian machine) rather than viewed in place, and the
// bytes need not outlive the asset or be aligned.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "latticeskin/character/character.h"
#include "latticeskin/common/binary_file.h"

namespace latticeskin::character {

inline constexpr FileMagic bake_file_magic = {'L', 'S', 'K', 'B', 'A', 'K', 'E', '\0'};
inline constexpr std::uint32_t bake_file_version = 4;
// Largest bake load_bake_file reads; anything larger is not a bake.
inline constexpr std::uint64_t max_bake_bytes = std::uint64_t(1) << 31;

// The asset in `bytes` (read only; not referenced afterwards). Refuses, with a message starting
// with `name` and naming the element (e.g. "hero.bake: model: meshes[0].primitives[1]: ...",
// "hero.bake: primitive 2: vertex 17: invalid embedding or weight"), a file that is truncated,
// corrupt, of another version or kind, or whose parts disagree: the model must pass
// anim::Model::validate, every index and count must fit the model and lattice, every embedding
// must map to its vertex, and the refinement mesh must be one its build could have made.
// Allocates the asset (about the size of the bytes); no threads.
Result<CharacterAsset> load_bake(std::span<const std::uint8_t> bytes, std::string_view name);
// load_bake of a file's bytes; `path` names it in messages. I/O errors are io_error.
Result<CharacterAsset> load_bake_file(const std::filesystem::path& path);

// Whether the file at `path` starts with a bake's magic: what programs that take "a glTF, GLB
// or bake file" use to tell them apart. False when it cannot be read.
bool is_bake_file(const std::filesystem::path& path);

}  // namespace latticeskin::character
