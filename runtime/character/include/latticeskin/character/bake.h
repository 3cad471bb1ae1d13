// Bake files: everything the set-up (offline::build_character) computes (per skin its lattice with
// its LTT and the control points' bone coefficients; per primitive the vertex embeddings, the
// lattice/direct choice and the lattice normals), so a runtime loads it instead of recomputing.
//
// Format: the framing of latticeskin/common/binary_file.h (magic "LSKBAKE\0", version 2, size,
// FNV-1a checksum), then a payload that records the model's fingerprint (a checksum of the
// glTF's decoded content: geometry, skins, hierarchy, clips) and every CharacterOptions field.
// A bake is stale when either differs from what the caller has; offline::load_or_build then
// rebuilds. Bakes are written offline (latticeskin/offline/bake_writer.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "latticeskin/character/character.h"
#include "latticeskin/common/binary_file.h"

namespace latticeskin::character {

inline constexpr FileMagic bake_file_magic = {'L', 'S', 'K', 'B', 'A', 'K', 'E', '\0'};
inline constexpr std::uint32_t bake_file_version = 2;

// A checksum of everything in a model that the set-up reads.
std::uint64_t model_fingerprint(const anim::Model& model);

// What a bake holds, read without its model (latticeskin-bake --info).
struct BakeSummary {
    std::uint64_t model_fingerprint = 0;
    CharacterOptions options;
    bool lattice_given = false;  // built with a lattice file rather than a fitted box
    struct SkinLatticeSummary {
        std::uint32_t skin = 0;
        lattice::LatticeDims dims;
        std::uint32_t bones_per_point = 0;
        double diagonal = 0.0;
    };
    struct PrimitiveSummary {
        std::uint32_t mesh = 0;
        std::uint32_t primitive = 0;
        std::uint32_t vertices = 0;
        std::uint32_t on_lattice = 0;  // direct weight 0
        std::uint32_t blended = 0;     // between 0 and 1
        std::uint32_t direct = 0;      // direct weight 1
    };
    std::vector<SkinLatticeSummary> skin_lattices;
    std::vector<PrimitiveSummary> primitives;
};
Result<BakeSummary> describe_bake(std::span<const std::uint8_t> bytes, std::string_view name);

// Loads a bake for `model`. Refuses, with a message starting with `name`, a corrupt or
// truncated file, one whose data does not fit the model (indices, counts), and a stale one
// (made from another model).
Result<CharacterAsset> load_bake(std::span<const std::uint8_t> bytes, std::string_view name,
                                 std::shared_ptr<const anim::Model> model);
Result<CharacterAsset> load_bake_file(const std::filesystem::path& path,
                                      std::shared_ptr<const anim::Model> model);

}  // namespace latticeskin::character
