// Lattice generators (offline, through build_lattice): each one a non-folding morph of a regular
// grid. The box, bent, bulged, twisted and star lattices do not wrap; the cylinder and the sphere
// (§4.1) wrap onto themselves around their axis (their y axis is periodic, see lattice.h). The
// bent, bulged, twisted and star generators describe where the whole control grid goes: grid point
// (i,j,k) has grid coordinates (a,b,c) = (i/(nx-1), j/(ny-1), k/(nz-1)) in [0,1]^3, and the
// deformable region is the image of the inner cells, slightly inside the shape's outline. The box,
// the cylinder and the sphere are given by their deformable region instead: the control points
// extend one spacing beyond it on every axis that does not wrap.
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
// them on an axis where the mesh is flat: every extent must be positive). dims must not be
// periodic.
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

// Wrapping lattices. A tensor-product lattice cannot close over an axis or a pole without
// folding: control points that meet on the axis make the Jacobian vanish there, and points
// beyond it turn the morph inside out. So both wrap only in angle (grid y, periodic, ny cells
// all the way round, the seam at angle 0 where Eq. 1 is as smooth as anywhere) and leave out
// what a wrap would fold:
//  - the cylinder is a thick tube: its region is inner_radius..outer_radius from the axis, so
//    points nearer the axis than inner_radius are outside (they keep their rest position). Put
//    it around a limb with inner_radius below the limb's thinnest cross-section (a surface
//    mesh has nothing near its axis);
//  - the sphere is a shell with its polar caps left out: its region spans latitudes within
//    polar_cap of neither pole, so points in the two cones around the polar axis are outside.
//    Aim the polar axis where the mesh has no moving surface (e.g. through a head's neck), or
//    cover the caps with another lattice.
// Radius (grid x) and height or latitude (grid z) do not wrap: the control points extend one
// spacing beyond the region there, so the innermost control ring must stay off the axis
// (inner_radius > (outer - inner) / (nx - 3)) and the outermost latitude off the poles
// (polar_cap > (pi - 2 polar_cap) / (nz - 3)); otherwise the generator refuses.
// The control rings sit at radius r / ((4 + 2 cos(2 pi / ny)) / 6), which puts Eq. 1 at
// exactly radius r at each angle knot (j * 2 pi / ny); between knots a B-spline is no circle
// and its radius dips between them by a relative 2.8e-2 for ny = 4, 4.1e-3 for 6, 1.2e-3 for 8,
// 6.4e-5 for 16 (below 6 / ny^4 from ny = 6 on, tending to 4 / ny^4).
// The sphere does the same in latitude. Cell (ci, cj, ck) spans radius inner + ci*(radial
// spacing), angle cj * 2 pi / ny and height (or latitude) ck*(spacing) to one spacing more.
// ny >= 4, and every axis >= 4 as for any lattice.

// Angle 0 lies along the world axis least aligned with base->top, made perpendicular to it;
// (radius, angle, height) is a right-handed frame.
struct CylinderShape {
    glm::dvec3 base{0.0, 0.0, 0.0};
    glm::dvec3 top{0.0, 0.0, 1.0};
    double inner_radius = 0.5;
    double outer_radius = 1.0;
};
Result<lattice::Lattice> make_cylinder_lattice(const lattice::LatticeDims& dims,
                                               const CylinderShape& shape = {},
                                               const LttOptions& ltt_options = {});

// Latitude from -(pi/2 - polar_cap) (towards -polar_axis) to +(pi/2 - polar_cap); longitude 0
// as a cylinder's angle 0 about polar_axis.
struct SphereShape {
    glm::dvec3 center{0.0, 0.0, 0.0};
    glm::dvec3 polar_axis{0.0, 0.0, 1.0};
    double inner_radius = 0.5;
    double outer_radius = 1.0;
    double polar_cap = 0.5;  // radians of latitude left out at each pole
};
Result<lattice::Lattice> make_sphere_lattice(const lattice::LatticeDims& dims,
                                             const SphereShape& shape = {},
                                             const LttOptions& ltt_options = {});

}  // namespace latticeskin::offline
