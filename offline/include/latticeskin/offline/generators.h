// Lattice generators (offline, through build_lattice): each one a non-folding morph of a regular
// grid, none wrapping onto itself.
// All but the box describe where the whole control grid goes: grid point (i,j,k) has grid
// coordinates (a,b,c) = (i/(nx-1), j/(ny-1), k/(nz-1)) in [0,1]^3, and the deformable region is
// the image of the inner cells, slightly inside the shape's outline.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"
#include "latticeskin/offline/lattice_builder.h"

namespace latticeskin::offline {

// A box whose deformable region is exactly `region`, divided into (nx-3)(ny-3)(nz-3) equal
// cells; the control points extend one spacing beyond every face. Its embedding is the affine
// map x -> (x - region.min) / spacing. This is the lattice to fit around a mesh's bounds (pad
// them on an axis where the mesh is flat: every extent must be positive).
Result<lattice::Lattice> make_box_lattice(const lattice::Aabb& region,
                                          const lattice::LatticeDims& dims,
                                          const LttOptions& ltt_options = {});

// A quarter-cylinder shell: radius from a, angle from b, height from c.
struct BentShape {
    double inner_radius = 1.0;
    double outer_radius = 2.0;
    double height = 1.0;
    double angle = 1.5707963267948966;  // pi/2
};
Result<lattice::Lattice> make_bent_lattice(const lattice::LatticeDims& dims,
                                           const BentShape& shape = {},
                                           const LttOptions& ltt_options = {});

// A box [-half_size, half_size] blended toward a sphere: p * (1 - bulge + bulge |p|inf/|p|2)
// in box coordinates p in [-1,1]^3 (0: the box, 1: concentric spheres).
struct BulgedShape {
    glm::dvec3 half_size{1.0};
    double bulge = 0.5;
};
Result<lattice::Lattice> make_bulged_lattice(const lattice::LatticeDims& dims,
                                             const BulgedShape& shape = {},
                                             const LttOptions& ltt_options = {});

// A box of `size` centred on the z axis (z from 0 to size.z), rotated about z by twist * c.
struct TwistedShape {
    glm::dvec3 size{1.0, 1.0, 2.0};
    double twist = 1.5707963267948966;  // radians over the whole height
};
Result<lattice::Lattice> make_twisted_lattice(const lattice::LatticeDims& dims,
                                              const TwistedShape& shape = {},
                                              const LttOptions& ltt_options = {});

// A concave extruded star: the grid's (a,b) square, as concentric square rings, goes to
// concentric stars r(theta) = mid + amp cos(arms theta) (angle proportional to arc length along
// each ring); c gives the height.
struct StarShape {
    std::uint32_t arms = 5;
    double outer_radius = 1.0;
    double inner_radius = 0.5;
    double height = 0.5;
};
Result<lattice::Lattice> make_star_lattice(const lattice::LatticeDims& dims,
                                           const StarShape& shape = {},
                                           const LttOptions& ltt_options = {});

}  // namespace latticeskin::offline
