// The twisted limb (§4.1: "cylinders ... more complex than a rectangular parallelepiped"): a
// tube of the proportions of a forearm, its axis tilted from the world axes as a limb in a bind
// pose is, twisted about that axis by an angle growing linearly along it. Two lattices with the
// same control-point budget follow it:
//  - a cylinder lattice around the tube (offline/generators.h), its layers across the tube's
//    axis, radius 0.75..1.25 of the tube's;
//  - the best box lattice within that budget: around the tube's bounds with the character
//    layer's margin, the resolution (every one with at most as many control points) that
//    follows the pointwise twist most closely.
// and two controllers move their control points:
//  - pointwise: every control point goes where the twist takes it (as Table 1's procedural bend
//    does);
//  - retargeted: DMFFD fits the control points to the twisted surface samples (§6.3, the
//    least-squares retargeting of a mesh-space controller).
// The measure is over samples of the tube's surface (96 around x 97 along): the largest distance
// of Eq. 1's image from the analytic twist, and the roundness of the cross-sections (the largest
// spread of the deformed samples' distances from the axis within one cross-section), both as
// fractions of the tube's radius. The bench's effd suite reports them (see README, Benchmarks).
#pragma once

#include <cstddef>
#include <string>

#include <glm/vec3.hpp>

#include <latticeskin/common/status.h>
#include <latticeskin/lattice/lattice.h>
#include "latticeskin/common/memory.h"

namespace latticeskin::scenarios {

struct TwistedTube {
    double radius = 0.25;
    double length = 2.0;
    double twist = 1.5707963267948966;  // radians, from the base to the far end
    glm::dvec3 axis{0.70710678118654752, 0.0, 0.70710678118654752};  // unit, from the origin
};

// Rotates p about the tube's axis (through the origin) by twist * (along / length), along = p's
// coordinate on the axis: a smooth map of all space.
glm::dvec3 twist_point(const TwistedTube& tube, const glm::dvec3& p);

// Points of the tube's surface: `around` per cross-section, `along` + 1 cross-sections from end
// to end, cross-section after cross-section.
Vector<glm::dvec3> tube_surface(const TwistedTube& tube, std::size_t around, std::size_t along);

// The cylinder lattice around the tube: radii 0.75 and 1.25 of its radius, from end to end.
Result<lattice::Lattice> tube_cylinder_lattice(const TwistedTube& tube,
                                               const lattice::LatticeDims& dims);
// The best box around the tube's bounds with at most max_control_points (see above); a few
// hundred resolutions are tried, each on 600 samples.
Result<lattice::Lattice> tube_box_lattice(const TwistedTube& tube, std::size_t max_control_points);

struct TwistFit {
    std::string lattice;  // "NXxNYxNZ"
    std::size_t control_points = 0;
    double max_deviation = 0.0;  // pointwise controller, fraction of the radius
    double roundness = 0.0;      // pointwise controller, fraction of the radius
    double retarget_max_deviation = 0.0;
    double retarget_roundness = 0.0;
};

// Both controllers on `lattice` over the surface samples. Fails when a sample is outside it.
Result<TwistFit> measure_twist(const lattice::Lattice& lattice, const TwistedTube& tube);

}  // namespace latticeskin::scenarios
