// A procedural bend, applied to a lattice's control points: the controller of the Table 1
// experiment ("bending along the y axis"), of the concentration test and of the bench.
#pragma once

#include <span>

#include <glm/vec3.hpp>

#include <latticeskin/common/status.h>
#include <latticeskin/lattice/lattice.h>

namespace latticeskin::scenarios {

// Bends space in the (along, toward) plane about an axis parallel to the third one: points
// with along-coordinate below `begin` stay, those in [begin, end] wrap onto circular arcs
// (the line toward = pivot keeps its length), those beyond `end` follow rigidly. The total
// turn is `angle` radians, toward +toward for a positive angle.
struct Bend {
    int along = 1;
    int toward = 0;
    double angle = 0.0;
    double begin = 0.0;
    double end = 1.0;
    double pivot = 0.0;
};

glm::dvec3 bend_point(const Bend& bend, const glm::dvec3& p);

// out[i] = bend_point(bend, rest[i]) as float.
void bend_points(const Bend& bend, std::span<const glm::dvec3> rest, std::span<glm::vec3> out);

// A box lattice of `dims` around `bounds` grown by `padding` times its diagonal on every side.
Result<lattice::Lattice> fit_box_lattice(const lattice::Aabb& bounds,
                                         const lattice::LatticeDims& dims, double padding);

}  // namespace latticeskin::scenarios
