// The character asset options latticeskin-bake and latticeskin-inspect --mode lattice share,
// one flag per CharacterOptions field (defaults in parentheses):
//   lattice     --lattice-resolution NX,NY,NZ  control points per axis (from --cell-size)
//               --cell-size S             target cell edge, fraction of the diagonal (0.045)
//               --max-control-points N    the cell size grows until the lattice fits (4096)
//               --margin M                space around the vertices, fraction of the diagonal
//                                         (0.02)
//               --lattice-file FILE       a lattice + LTT file prepared offline instead
//   skeletal    --bones K                 bones per control point (8)
//               --smoothness L            coefficient-field smoothness (0.01)
//               --rigid-prior MU          pull toward rigid skinning (0.01)
//   vertices    --direct-threshold T      fitted error above which a vertex is skinned directly
//                                         (0.02)
//               --samples-per-clip N      poses sampled per clip to measure that error (48)
//   refinement  --no-refinement, --refine-threshold T (0.003), --refine-hysteresis H (0.5),
//               --refine-depth D (4), --refine-budget N (0: from the factor),
//               --refine-budget-factor F (4), --refine-boundary split|resubdivide (split),
//               --refine-exact (decide without the motion bounds)
// Values are range-checked by the set-up (character::validate), which names the option.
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
    bool given = false;        // some option above was on the command line
};

inline constexpr const char* lattice_usage =
    "[--lattice-resolution NX,NY,NZ | --cell-size S | --lattice-file FILE] "
    "[--max-control-points N] [--margin M] [--bones K] [--smoothness L] [--rigid-prior MU] "
    "[--direct-threshold T] [--samples-per-clip N] [--no-refinement] [--refine-threshold T] "
    "[--refine-hysteresis H] [--refine-depth D] [--refine-budget N] [--refine-budget-factor F] "
    "[--refine-boundary split|resubdivide] [--refine-exact]";

// If `arg` is one of the options above, takes its value from next() (nullptr when none is
// left) and returns true, with `error` set when the value is bad; otherwise returns false.
bool parse_lattice_option(std::string_view arg, const std::function<const char*()>& next,
                          LatticeArguments& out, std::string& error);

// The character asset these arguments ask for.
Result<character::CharacterAsset> build_character(std::shared_ptr<const anim::Model> model,
                                                  const LatticeArguments& arguments,
                                                  const LogSink& log = {});

}  // namespace latticeskin::tools
