// Writing bakes (format: latticeskin/character/bake.h), and load_or_build, which uses a bake
// when it matches and builds otherwise.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "latticeskin/anim/model.h"
#include "latticeskin/character/character.h"
#include "latticeskin/common/log.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::offline {

// The bake of `asset`, whole (its model included), in memory; save_bake_file writes it to
// `path` (errors name it). character::load_bake of the result gives an asset that saves back
// to the same bytes. Allocates the bytes (about the asset's size); no threads.
Vector<std::uint8_t> save_bake(const character::CharacterAsset& asset);
Status save_bake_file(const character::CharacterAsset& asset, const std::filesystem::path& path);

// What load_or_build does with `bake` when it had to build: leave the file alone, or write the
// new asset's bake there (creating or replacing it).
enum class BakeWrite : std::uint8_t { never, when_rebuilt };

// The asset of `model` with `options`: loaded from `bake` when it exists, is intact, holds this
// very model (every field compared) and was built with these options by build_character;
// otherwise built, after a warning through `log` saying why (none when the file does not
// exist), and with BakeWrite::when_rebuilt its bake written to `bake` (a failure to write is a
// warning, the built asset is still returned; success is logged at info level). Errors: those of
// build_character.
Result<character::CharacterAsset> load_or_build(std::shared_ptr<const anim::Model> model,
                                                const character::CharacterOptions& options,
                                                const std::filesystem::path& bake,
                                                BakeWrite write = BakeWrite::never,
                                                const LogSink& log = {});

}  // namespace latticeskin::offline
