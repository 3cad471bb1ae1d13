// Writing bakes (format: latticeskin/character/bake.h), and load_or_build, which uses a bake
// when it matches and builds otherwise.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "latticeskin/anim/model.h"
#include "latticeskin/character/character.h"
#include "latticeskin/common/log.h"
#include "latticeskin/common/status.h"

namespace latticeskin::offline {

// The bake of `asset`, whole, in memory; save_bake_file writes it to `path` (errors name it).
std::vector<std::uint8_t> save_bake(const character::CharacterAsset& asset);
Status save_bake_file(const character::CharacterAsset& asset, const std::filesystem::path& path);

// Loads `bake` when it exists, is intact and matches the model and options; otherwise builds
// the asset (build_character), after a warning through `log` saying why.
Result<character::CharacterAsset> load_or_build(std::shared_ptr<const anim::Model> model,
                                                const character::CharacterOptions& options,
                                                const std::filesystem::path& bake,
                                                const LogSink& log = {});

}  // namespace latticeskin::offline
