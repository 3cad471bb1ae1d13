// The character set-up (paper §6.2-6.3; what the asset holds: latticeskin/character/character.h):
// fits a lattice per skeleton (skins that share joints and bind them alike share one:
// SkeletonLattice), embeds every vertex, fits the control points' bone coefficients and
// chooses per vertex between the lattice and direct skinning. Offline: one to two seconds for
// the shared sample models; write the result to a bake (bake_writer.h) and load that at run time.
#pragma once

#include <memory>

#include "latticeskin/anim/model.h"
#include "latticeskin/character/character.h"
#include "latticeskin/common/log.h"
#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::offline {

// The box lattice fitted around `bounds` (bind-space vertex bounds) by `options`: the bounds
// grown by the margin (and to at least one target cell on a flat axis), divided into
// options.resolution cells or into cells of about cell_size times the diagonal, grown until the
// lattice has at most max_control_points. Errors: empty or flat bounds, options out of range.
Result<lattice::Lattice> fit_box_lattice(const lattice::Aabb& bounds,
                                         const character::LatticeFitOptions& options);

// The asset of `model` (validated first; the asset shares it). Skins none of whose drawn
// primitives is skinned get no lattice. Errors name the skin or primitive at fault (e.g. a
// skinned primitive without influences); vertices outside the lattice are no error, they follow
// their bones directly, and each primitive that has some gets a warning through `log`.
Result<character::CharacterAsset> build_character(std::shared_ptr<const anim::Model> model,
                                                  const character::CharacterOptions& options = {},
                                                  const LogSink& log = {});

// As build_character, but every skin uses `lattice` (e.g. loaded from a lattice file prepared
// offline) instead of a fitted box; its frame is the skins' bind space. options.lattice is not
// used (the asset records lattice_given()).
Result<character::CharacterAsset> build_character_with_lattice(
    std::shared_ptr<const anim::Model> model, const lattice::Lattice& lattice,
    const character::CharacterOptions& options = {}, const LogSink& log = {});

}  // namespace latticeskin::offline
