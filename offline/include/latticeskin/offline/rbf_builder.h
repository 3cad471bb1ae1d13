// Building an RBF interpolation (paper §6.1, Eq. 3; what it interpolates:
// latticeskin/control/rbf.h): the dense factorisation (Eigen, full-pivot LU, double precision) of
// the interpolation system, turned into the cardinal weights the runtime applies per frame.
#pragma once

#include <cstdint>
#include <span>

#include "latticeskin/common/status.h"
#include "latticeskin/control/rbf.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::offline {

struct RbfOptions {
    bool affine = true;  // add d_0 + d . x (needs interpolation points that are not coplanar)
};

// interpolation_points: distinct control point indices of `lattice` (empty: its 8 corners),
// read only. Fails on an out-of-range or repeated index, on more than 2048 points or 2^26
// weights (invalid_argument), on fewer than 4 points with the affine term, or on a singular
// system, e.g. coplanar points with the affine term (invalid_data). Allocates one double per
// control point and interpolation point; no threads.
Result<control::RbfInterpolation> build_rbf_interpolation(
    const lattice::Lattice& lattice, std::span<const std::uint32_t> interpolation_points = {},
    const RbfOptions& options = {});

}  // namespace latticeskin::offline
