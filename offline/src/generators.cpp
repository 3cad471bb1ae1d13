#include "latticeskin/offline/generators.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace latticeskin::offline {

using lattice::Aabb;
using lattice::Lattice;
using lattice::LatticeDims;

namespace {

constexpr double pi = 3.14159265358979323846;

// Control points g(a,b,c) for grid coordinates (a,b,c) = (i,j,k) / (n-1).
template <class Morph>
Result<Lattice> morph_grid(const LatticeDims& dims, const LttOptions& ltt_options, Morph morph) {
    LATTICESKIN_RETURN_IF_ERROR(lattice::validate_dims(dims));
    std::vector<glm::dvec3> points(dims.point_count());
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            for (std::uint32_t i = 0; i < dims.nx; ++i) {
                const glm::dvec3 abc(double(i) / (dims.nx - 1), double(j) / (dims.ny - 1),
                                     double(k) / (dims.nz - 1));
                points[dims.point_index(i, j, k)] = morph(abc);
            }
        }
    }
    return build_lattice(dims, std::move(points), ltt_options);
}

bool finite_positive(double x) {
    return std::isfinite(x) && x > 0.0;
}

}  // namespace

Result<Lattice> make_box_lattice(const Aabb& region, const LatticeDims& dims,
                                 const LttOptions& ltt_options) {
    LATTICESKIN_RETURN_IF_ERROR(lattice::validate_dims(dims));
    const glm::dvec3 extent = region.extent();
    for (int a = 0; a < 3; ++a) {
        if (!finite_positive(extent[a]) || !std::isfinite(region.min[a])) {
            return invalid_argument(format(
                "box lattice: region [%g, %g] x [%g, %g] x [%g, %g] needs a positive finite extent "
                "on every axis",
                region.min.x, region.max.x, region.min.y, region.max.y, region.min.z,
                region.max.z));
        }
    }
    // Cell c covers control-grid coordinates c+1 .. c+2, so point i sits at min + (i-1)*spacing.
    const glm::dvec3 spacing = extent / glm::dvec3(dims.cells());
    return morph_grid(dims, ltt_options, [&](const glm::dvec3& abc) {
        const glm::dvec3 index = abc * glm::dvec3(dims.nx - 1, dims.ny - 1, dims.nz - 1);
        return region.min + (index - 1.0) * spacing;
    });
}

Result<Lattice> make_bent_lattice(const LatticeDims& dims, const BentShape& shape,
                                  const LttOptions& ltt_options) {
    if (!finite_positive(shape.inner_radius) || !(shape.outer_radius > shape.inner_radius) ||
        !std::isfinite(shape.outer_radius) || !finite_positive(shape.height) ||
        !finite_positive(shape.angle) || shape.angle >= 2.0 * pi) {
        return invalid_argument(format(
            "bent lattice: need 0 < inner radius (%g) < outer radius (%g), height %g > 0 and "
            "0 < angle %g < 2 pi",
            shape.inner_radius, shape.outer_radius, shape.height, shape.angle));
    }
    return morph_grid(dims, ltt_options, [&](const glm::dvec3& abc) {
        const double r = shape.inner_radius + abc.x * (shape.outer_radius - shape.inner_radius);
        const double theta = abc.y * shape.angle;
        return glm::dvec3(r * std::cos(theta), r * std::sin(theta), abc.z * shape.height);
    });
}

Result<Lattice> make_bulged_lattice(const LatticeDims& dims, const BulgedShape& shape,
                                    const LttOptions& ltt_options) {
    if (!finite_positive(shape.half_size.x) || !finite_positive(shape.half_size.y) ||
        !finite_positive(shape.half_size.z) || !(shape.bulge >= 0.0 && shape.bulge <= 1.0)) {
        return invalid_argument(
            format("bulged lattice: half sizes (%g, %g, %g) must be positive, bulge %g in [0,1]",
                   shape.half_size.x, shape.half_size.y, shape.half_size.z, shape.bulge));
    }
    return morph_grid(dims, ltt_options, [&](const glm::dvec3& abc) {
        const glm::dvec3 p = 2.0 * abc - 1.0;
        const double box_norm = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
        const double length = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
        const double factor =
            length > 0.0 ? 1.0 - shape.bulge + shape.bulge * box_norm / length : 1.0;
        return shape.half_size * p * factor;
    });
}

Result<Lattice> make_twisted_lattice(const LatticeDims& dims, const TwistedShape& shape,
                                     const LttOptions& ltt_options) {
    if (!finite_positive(shape.size.x) || !finite_positive(shape.size.y) ||
        !finite_positive(shape.size.z) || !std::isfinite(shape.twist)) {
        return invalid_argument(
            format("twisted lattice: sizes (%g, %g, %g) must be positive, "
                   "twist %g finite",
                   shape.size.x, shape.size.y, shape.size.z, shape.twist));
    }
    return morph_grid(dims, ltt_options, [&](const glm::dvec3& abc) {
        const double x = (abc.x - 0.5) * shape.size.x, y = (abc.y - 0.5) * shape.size.y;
        const double phi = abc.z * shape.twist, c = std::cos(phi), s = std::sin(phi);
        return glm::dvec3(c * x - s * y, s * x + c * y, abc.z * shape.size.z);
    });
}

Result<Lattice> make_star_lattice(const LatticeDims& dims, const StarShape& shape,
                                  const LttOptions& ltt_options) {
    if (shape.arms < 2 || !finite_positive(shape.inner_radius) ||
        !(shape.outer_radius >= shape.inner_radius) || !std::isfinite(shape.outer_radius) ||
        !finite_positive(shape.height)) {
        return invalid_argument(format(
            "star lattice: need at least 2 arms (%u), 0 < inner radius (%g) <= outer radius (%g), "
            "height %g > 0",
            shape.arms, shape.inner_radius, shape.outer_radius, shape.height));
    }
    const double mid = 0.5 * (shape.outer_radius + shape.inner_radius);
    const double amplitude = 0.5 * (shape.outer_radius - shape.inner_radius);
    return morph_grid(dims, ltt_options, [&](const glm::dvec3& abc) {
        const double x = 2.0 * abc.x - 1.0, y = 2.0 * abc.y - 1.0;
        const double ring = std::max(std::abs(x), std::abs(y));
        if (ring == 0.0) return glm::dvec3(0.0, 0.0, abc.z * shape.height);
        // Arc length along the square ring, in eighths of its perimeter, from the +x axis.
        double sigma;
        if (x >= ring && y > -ring) {
            sigma = y / ring;  // right side
        } else if (y >= ring) {
            sigma = 2.0 - x / ring;  // top
        } else if (x <= -ring) {
            sigma = 4.0 - y / ring;  // left
        } else {
            sigma = 6.0 + x / ring;  // bottom
        }
        const double theta = sigma * (pi / 4.0);
        const double r = ring * (mid + amplitude * std::cos(double(shape.arms) * theta));
        return glm::dvec3(r * std::cos(theta), r * std::sin(theta), abc.z * shape.height);
    });
}

}  // namespace latticeskin::offline
