// The models built into the project's programs: what the turntable and the viewer show with no
// file, and what latticeskin-bake --builtin bakes.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/status.h"

namespace latticeskin::procedural {

enum class BuiltinModel : std::uint8_t {
    default_asset,  // the default asset: body.h's default_body()
    bending_tube,   // creature.h's bending_tube(): one joint bending 0 to 90 degrees and back
};

// "default", "tube"; none for any other name.
std::optional<BuiltinModel> parse_builtin_model(std::string_view name);

// Builds the model, validated.
Result<anim::Model> build_builtin_model(BuiltinModel which);

}  // namespace latticeskin::procedural
