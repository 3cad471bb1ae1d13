#include "latticeskin/scenarios/bend.h"

#include <cmath>

#include <glm/geometric.hpp>

#include <latticeskin/offline/generators.h>

namespace latticeskin::scenarios {

glm::dvec3 bend_point(const Bend& bend, const glm::dvec3& p) {
    const double length = bend.end - bend.begin;
    const double a = p[bend.along];
    if (a <= bend.begin || std::abs(bend.angle) < 1e-12 || !(length > 0.0)) return p;
    // Centre of curvature at toward = pivot + radius; a point's distance from it is its radius.
    const double radius = length / bend.angle;
    const double r = radius - (p[bend.toward] - bend.pivot);
    const double phi = bend.angle * (std::fmin(a, bend.end) - bend.begin) / length;
    const double beyond = a > bend.end ? a - bend.end : 0.0;
    glm::dvec3 q = p;
    q[bend.along] = bend.begin + r * std::sin(phi) + beyond * std::cos(phi);
    q[bend.toward] = bend.pivot + radius - r * std::cos(phi) + beyond * std::sin(phi);
    return q;
}

void bend_points(const Bend& bend, std::span<const glm::dvec3> rest, std::span<glm::vec3> out) {
    for (std::size_t i = 0; i < rest.size(); ++i)
        out[i] = glm::vec3(bend_point(bend, rest[i]));
}

Result<lattice::Lattice> fit_box_lattice(const lattice::Aabb& bounds,
                                         const lattice::LatticeDims& dims, double padding) {
    const double margin = padding * glm::length(bounds.extent());
    lattice::Aabb region = bounds;
    region.min -= glm::dvec3(margin);
    region.max += glm::dvec3(margin);
    return offline::make_box_lattice(region, dims);
}

}  // namespace latticeskin::scenarios
