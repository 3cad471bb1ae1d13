#include "latticeskin/offline/generators.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "latticeskin/common/finite.h"

namespace latticeskin::offline {

using lattice::Aabb;
using lattice::Lattice;
using lattice::LatticeDims;

namespace {

constexpr double pi = 3.14159265358979323846;

// Control points point(i,j,k) for every grid index; dims as given (periodic axes included).
template <class Point>
Result<Lattice> build_grid(const LatticeDims& dims, const LttOptions& ltt_options, Point point) {
    LATTICESKIN_RETURN_IF_ERROR(lattice::validate_dims(dims));
    Vector<glm::dvec3> points(dims.point_count());
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            for (std::uint32_t i = 0; i < dims.nx; ++i)
                points[dims.point_index(i, j, k)] = point(i, j, k);
        }
    }
    return build_lattice(dims, std::move(points), ltt_options);
}

// Control points g(a,b,c) for grid coordinates (a,b,c) = (i,j,k) / (n-1) of a lattice that
// does not wrap.
template <class Morph>
Result<Lattice> morph_grid(const LatticeDims& dims, const LttOptions& ltt_options, Morph morph) {
    if (dims.periodic != 0) {
        return invalid_argument(
            format("lattice %ux%ux%u: this generator makes no periodic axis (periodic 0x%x)",
                   dims.nx, dims.ny, dims.nz, unsigned(dims.periodic)));
    }
    return build_grid(dims, ltt_options, [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
        return morph(glm::dvec3(double(i) / (dims.nx - 1), double(j) / (dims.ny - 1),
                                double(k) / (dims.nz - 1)));
    });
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

namespace {

// The dims of a wrapping generator: the caller's, with the angle axis y periodic (the caller may
// already have marked it, and nothing else).
Result<LatticeDims> angular_dims(const char* what, LatticeDims dims) {
    if ((dims.periodic & ~2u) != 0) {
        return invalid_argument(
            format("%s lattice %ux%ux%u: only the angle axis (y) wraps, not "
                   "periodic 0x%x",
                   what, dims.nx, dims.ny, dims.nz, unsigned(dims.periodic)));
    }
    dims.periodic = 2;
    LATTICESKIN_RETURN_IF_ERROR(lattice::validate_dims(dims));
    return dims;
}

// The frame of a wrapping lattice: the unit axis and two unit vectors completing a
// right-handed frame (first, second, axis), first from the world axis least aligned with it.
struct AxisFrame {
    glm::dvec3 first, second, axis;
};
AxisFrame axis_frame(const glm::dvec3& direction) {
    AxisFrame f;
    f.axis = direction / std::sqrt(direction.x * direction.x + direction.y * direction.y +
                                   direction.z * direction.z);
    int least = 0;
    for (int a = 1; a < 3; ++a) {
        if (std::abs(f.axis[a]) < std::abs(f.axis[least])) least = a;
    }
    glm::dvec3 w(0.0);
    w[least] = 1.0;
    w -= (w.x * f.axis.x + w.y * f.axis.y + w.z * f.axis.z) * f.axis;
    f.first = w / std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
    f.second = glm::dvec3(f.axis.y * f.first.z - f.axis.z * f.first.y,
                          f.axis.z * f.first.x - f.axis.x * f.first.z,
                          f.axis.x * f.first.y - f.axis.y * f.first.x);
    return f;
}

// A uniform cubic B-spline through points on a circle `spacing` radians apart, at a knot, lies
// on the circle's radius times this: control points at radius r / ring_factor put the knots on
// the circle of radius r.
double ring_factor(double spacing) {
    return (4.0 + 2.0 * std::cos(spacing)) / 6.0;
}

}  // namespace

Result<Lattice> make_cylinder_lattice(const LatticeDims& dims, const CylinderShape& shape,
                                      const LttOptions& ltt_options) {
    Result<LatticeDims> wrapping = angular_dims("cylinder", dims);
    if (!wrapping) return wrapping.status();
    const LatticeDims d = *wrapping;
    const glm::dvec3 axis = shape.top - shape.base;
    const double height = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
    if (!is_finite(shape.base) || !finite_positive(height) || !std::isfinite(height) ||
        !finite_positive(shape.inner_radius) || !(shape.outer_radius > shape.inner_radius) ||
        !std::isfinite(shape.outer_radius)) {
        return invalid_argument(
            format("cylinder lattice: need a finite base and a top apart from it (height %g), and "
                   "0 < inner radius (%g) < outer radius (%g)",
                   height, shape.inner_radius, shape.outer_radius));
    }
    const double radial_spacing = (shape.outer_radius - shape.inner_radius) / (d.nx - 3);
    if (!(shape.inner_radius > radial_spacing)) {
        return invalid_argument(format(
            "cylinder lattice %ux%ux%u: the control ring inside the inner radius %g would reach "
            "the axis (radial spacing %g); make the wall thinner or use more radial points",
            d.nx, d.ny, d.nz, shape.inner_radius, radial_spacing));
    }
    const AxisFrame frame = axis_frame(axis);
    const double angle_spacing = 2.0 * pi / d.ny;
    const double ring = ring_factor(angle_spacing);
    const double height_spacing = height / (d.nz - 3);
    // Point i sits one spacing inside the region's first knot, as for the box: cell c of an
    // axis spans knots c+1..c+2, i.e. radius inner + c*spacing.., angle c*spacing.., height
    // c*spacing...
    return build_grid(d, ltt_options, [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
        const double radius = (shape.inner_radius + (double(i) - 1.0) * radial_spacing) / ring;
        const double angle = (double(j) - 1.0) * angle_spacing;
        return shape.base +
               radius * (std::cos(angle) * frame.first + std::sin(angle) * frame.second) +
               (double(k) - 1.0) * height_spacing * frame.axis;
    });
}

Result<Lattice> make_sphere_lattice(const LatticeDims& dims, const SphereShape& shape,
                                    const LttOptions& ltt_options) {
    Result<LatticeDims> wrapping = angular_dims("sphere", dims);
    if (!wrapping) return wrapping.status();
    const LatticeDims d = *wrapping;
    const glm::dvec3& a = shape.polar_axis;
    const double axis_length = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
    if (!is_finite(shape.center) || !finite_positive(axis_length) || !std::isfinite(axis_length) ||
        !finite_positive(shape.inner_radius) || !(shape.outer_radius > shape.inner_radius) ||
        !std::isfinite(shape.outer_radius) || !finite_positive(shape.polar_cap) ||
        !(shape.polar_cap < 0.5 * pi)) {
        return invalid_argument(format(
            "sphere lattice: need a finite centre, a non-zero polar axis, 0 < inner radius (%g) "
            "< outer radius (%g) and 0 < polar cap %g < pi/2",
            shape.inner_radius, shape.outer_radius, shape.polar_cap));
    }
    const double radial_spacing = (shape.outer_radius - shape.inner_radius) / (d.nx - 3);
    const double latitude_spacing = (pi - 2.0 * shape.polar_cap) / (d.nz - 3);
    if (!(shape.inner_radius > radial_spacing) || !(shape.polar_cap > latitude_spacing)) {
        return invalid_argument(format(
            "sphere lattice %ux%ux%u: the control points beyond the region would reach the "
            "centre or cross a pole: need inner radius %g > radial spacing %g and polar cap %g > "
            "latitude spacing %g (use more points, a thinner shell or a wider cap)",
            d.nx, d.ny, d.nz, shape.inner_radius, radial_spacing, shape.polar_cap,
            latitude_spacing));
    }
    const AxisFrame frame = axis_frame(a);
    const double longitude_spacing = 2.0 * pi / d.ny;
    const double longitude_ring = ring_factor(longitude_spacing);
    const double latitude_ring = ring_factor(latitude_spacing);
    const double lowest = -0.5 * pi + shape.polar_cap;
    // Separable: radius(i) * (cos(lat) ring(lon) / longitude_ring, sin(lat)) / latitude_ring,
    // so that at the knots of both angles Eq. 1 lies on the sphere of its radius.
    return build_grid(d, ltt_options, [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
        const double radius = shape.inner_radius + (double(i) - 1.0) * radial_spacing;
        const double longitude = (double(j) - 1.0) * longitude_spacing;
        const double latitude = lowest + (double(k) - 1.0) * latitude_spacing;
        const glm::dvec3 around =
            (std::cos(longitude) * frame.first + std::sin(longitude) * frame.second) /
            longitude_ring;
        return shape.center + radius / latitude_ring *
                                  (std::cos(latitude) * around + std::sin(latitude) * frame.axis);
    });
}

}  // namespace latticeskin::offline
