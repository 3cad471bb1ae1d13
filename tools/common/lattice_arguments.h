// The lattice options latticeskin-inspect --mode lattice and latticeskin-bake share:
//   --lattice-resolution NX,NY,NZ   control points per axis
//   --cell-size S                   target cell edge, fraction of the bounding-box diagonal
//   --lattice-file FILE             a lattice + LTT file prepared offline
//   --bones K                       bones per control point (default 8)
//   --direct-threshold T            fitted error above which a vertex is skinned directly
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "latticeskin/character/character.h"

namespace latticeskin::tools {

struct LatticeArguments {
    character::CharacterOptions options;
    std::string lattice_file;  // empty: fit a box
};

inline constexpr const char* lattice_usage =
    "[--lattice-resolution NX,NY,NZ | --cell-size S | --lattice-file FILE] [--bones K] "
    "[--direct-threshold T]";

// If `arg` is one of the options above, takes its value from next() (nullptr when none is
// left) and returns true, with `error` set when the value is bad; otherwise returns false.
bool parse_lattice_option(std::string_view arg, const std::function<const char*()>& next,
                          LatticeArguments& out, std::string& error);

// The character asset these arguments ask for.
Result<character::CharacterAsset> build_character(std::shared_ptr<const anim::Model> model,
                                                  const LatticeArguments& arguments,
                                                  const LogSink& log = {});

}  // namespace latticeskin::tools
