// Building a lattice (paper §4): validating its control points and computing its Lattice
// Translation Table. Offline: the raster sweep embeds test points of every LTT cube, seconds
// for a large lattice; the runtime loads the result from a lattice file or a bake.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::offline {

struct LttOptions {
    // Cube edge chosen so that an average cell spans about this many cubes (by volume).
    double cubes_per_cell = 8.0;
    // Upper bound on the table size; the cube edge grows until the table fits.
    std::uint32_t max_cubes = 1u << 21;
};

// Validates and builds a lattice from its rest control points (point order as in lattice.h):
// dims (lattice::validate_dims), rest_points.size() == dims.point_count(), every coordinate
// finite, and no folding: the Jacobian determinant of Eq. 1, sampled on a 5x5x5 grid in every
// cell, must keep one sign (the same in every cell) and stay away from zero. Then builds the
// LTT: its grid, the candidate cells of every cube, and the cell the raster sweep and growing
// pass found in each. Errors name the cell or control point at fault; out_of_memory when the
// LTT would list more candidates than the limit. Allocates the lattice; no threads.
Result<lattice::Lattice> build_lattice(lattice::LatticeDims dims, Vector<glm::dvec3> rest_points,
                                       const LttOptions& ltt_options = {});

}  // namespace latticeskin::offline
