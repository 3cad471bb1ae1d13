#include "latticeskin/lattice/lattice.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <glm/mat3x3.hpp>

#include "lattice_internal.h"

namespace latticeskin::lattice {

namespace {

// Folding check: the Jacobian determinant is sampled on this many points per axis and cell.
constexpr int fold_samples = 5;
// A sampled determinant below this fraction of cell_size^3 counts as degenerate.
constexpr double degenerate_determinant = 1e-10;

template <class T>
BasicAabb<T> bounds_of(std::span<const glm::vec<3, T>> points) {
    BasicAabb<T> box;
    for (const auto& p : points)
        box.extend(p);
    return box;
}

std::string cell_name(const LatticeDims& dims, std::uint32_t cell) {
    const glm::uvec3 c = dims.cell_coords(cell);
    return format("cell %u (%u,%u,%u)", cell, c.x, c.y, c.z);
}

}  // namespace

namespace detail {

void bezier_points(const LatticeDims& dims, const glm::dvec3* points, std::uint32_t cell,
                   BezierPatch& patch) {
    // Uniform cubic B-spline segment -> Bezier points, applied along l, then m, then n.
    static constexpr double convert[4][4] = {{1.0 / 6, 4.0 / 6, 1.0 / 6, 0.0},
                                             {0.0, 4.0 / 6, 2.0 / 6, 0.0},
                                             {0.0, 2.0 / 6, 4.0 / 6, 0.0},
                                             {0.0, 1.0 / 6, 4.0 / 6, 1.0 / 6}};
    const glm::uvec3 c = dims.cell_coords(cell);
    BezierPatch block;
    for (int n = 0; n < 4; ++n) {
        for (int m = 0; m < 4; ++m) {
            for (int l = 0; l < 4; ++l)
                block.at(l, m, n) = points[dims.block_point(c, l, m, n)];
        }
    }
    for (int axis = 0; axis < 3; ++axis) {
        for (int n = 0; n < 4; ++n) {
            for (int m = 0; m < 4; ++m) {
                for (int l = 0; l < 4; ++l) {
                    const int row = axis == 0 ? l : axis == 1 ? m : n;
                    glm::dvec3 sum(0.0);
                    for (int k = 0; k < 4; ++k) {
                        const glm::dvec3& p = axis == 0   ? block.at(k, m, n)
                                              : axis == 1 ? block.at(l, k, n)
                                                          : block.at(l, m, k);
                        sum += convert[row][k] * p;
                    }
                    patch.at(l, m, n) = sum;
                }
            }
        }
        block = patch;
    }
}

Aabb BezierPatch::bounds() const {
    Aabb box;
    for (const glm::dvec3& p : points)
        box.extend(p);
    return box;
}

}  // namespace detail

Aabb control_point_bounds(std::span<const glm::dvec3> points) {
    return bounds_of(points);
}
AabbF control_point_bounds(std::span<const glm::vec3> points) {
    return bounds_of(points);
}

Status validate_dims(const LatticeDims& dims) {
    if (dims.nx < 4 || dims.ny < 4 || dims.nz < 4) {
        return invalid_argument(
            format("lattice %ux%ux%u: every axis needs at least 4 control points", dims.nx, dims.ny,
                   dims.nz));
    }
    if ((dims.periodic & ~7u) != 0) {
        return invalid_argument(format("lattice %ux%ux%u: periodic axes 0x%x name an axis beyond z",
                                       dims.nx, dims.ny, dims.nz, unsigned(dims.periodic)));
    }
    if (dims.point_count() > max_lattice_points) {
        return Status(StatusCode::out_of_memory,
                      format("lattice %ux%ux%u: %zu control points exceed the limit of %zu",
                             dims.nx, dims.ny, dims.nz, dims.point_count(), max_lattice_points));
    }
    return {};
}

std::uint32_t Ltt::cube_at(const glm::dvec3& x) const {
    glm::uvec3 c;
    for (int a = 0; a < 3; ++a) {
        const double g = (x[a] - origin_[a]) / cube_edge_;
        // Written so that NaN fails too.
        if (!(g >= 0.0 && g <= double(dims_[a]))) return outside_cell;
        c[a] = std::min(static_cast<std::uint32_t>(g), dims_[a] - 1);
    }
    return c.x + dims_.x * (c.y + dims_.y * c.z);
}

std::uint32_t Ltt::filled_cube_count() const {
    return static_cast<std::uint32_t>(std::count_if(
        cells_.begin(), cells_.end(), [](std::uint32_t c) { return c != outside_cell; }));
}

Vector<glm::vec3> Lattice::rest_points_float() const {
    return Vector<glm::vec3>(rest_points_.begin(), rest_points_.end());
}

namespace detail {

Status LatticeAccess::init_geometry(Lattice& lattice, const LatticeDims& dims,
                                    Vector<glm::dvec3> rest_points) {
    LATTICESKIN_RETURN_IF_ERROR(validate_dims(dims));
    if (rest_points.size() != dims.point_count()) {
        return invalid_argument(format("lattice %ux%ux%u needs %zu control points, got %zu",
                                       dims.nx, dims.ny, dims.nz, dims.point_count(),
                                       rest_points.size()));
    }
    for (std::size_t i = 0; i < rest_points.size(); ++i) {
        const glm::dvec3& p = rest_points[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            return invalid_argument(format("control point %zu (%zu,%zu,%zu) is not finite", i,
                                           i % dims.nx, (i / dims.nx) % dims.ny,
                                           i / (std::size_t(dims.nx) * dims.ny)));
        }
    }
    lattice.dims_ = dims;
    lattice.rest_points_ = std::move(rest_points);
    lattice.control_bounds_ =
        control_point_bounds(std::span<const glm::dvec3>(lattice.rest_points_));

    const glm::dvec3 extent = lattice.control_bounds_.extent();
    const double largest = std::max({extent.x, extent.y, extent.z});
    if (!(largest > 0.0) || !std::isfinite(largest)) {
        return invalid_argument(
            format("lattice %ux%ux%u: control point extent %g is not a positive finite number",
                   dims.nx, dims.ny, dims.nz, largest));
    }
    const glm::uvec3 cells = dims.cells();
    const double cells_across = double(std::max({cells.x, cells.y, cells.z}));
    lattice.local_origin_ = 0.5 * (lattice.control_bounds_.min + lattice.control_bounds_.max);
    lattice.local_scale_ =
        std::ldexp(1.0, static_cast<int>(std::lround(std::log2(largest / cells_across))));
    lattice.local_points_.resize(lattice.rest_points_.size());
    for (std::size_t i = 0; i < lattice.rest_points_.size(); ++i) {
        lattice.local_points_[i] =
            (lattice.rest_points_[i] - lattice.local_origin_) / lattice.local_scale_;
    }

    const std::uint32_t cell_count = dims.cell_count();
    lattice.cell_bounds_.resize(cell_count);
    lattice.cell_size_.resize(cell_count);
    lattice.region_bounds_ = Aabb{};
    for (std::uint32_t cell = 0; cell < cell_count; ++cell) {
        detail::BezierPatch patch;
        detail::bezier_points(dims, lattice.rest_points_.data(), cell, patch);
        const Aabb box = patch.bounds();
        lattice.cell_bounds_[cell] = box;
        const glm::dvec3 e = box.extent();
        lattice.cell_size_[cell] = std::max({e.x, e.y, e.z});
        lattice.region_bounds_.extend(box.min);
        lattice.region_bounds_.extend(box.max);
    }

    // Folding: one sign of det J per cell, the same in every cell, never near zero.
    int orientation = 0;
    for (std::uint32_t cell = 0; cell < cell_count; ++cell) {
        const double h = lattice.cell_size_[cell] / lattice.local_scale_;
        const double tiny = degenerate_determinant * h * h * h;
        double lowest = INFINITY, highest = -INFINITY;
        glm::dvec3 lowest_at(0.0), highest_at(0.0);
        for (int a = 0; a < fold_samples; ++a) {
            for (int b = 0; b < fold_samples; ++b) {
                for (int c = 0; c < fold_samples; ++c) {
                    const glm::dvec3 stu = glm::dvec3(a, b, c) / double(fold_samples - 1);
                    glm::dmat3 jacobian;
                    ffd_cell(dims, lattice.local_points_.data(), cell, stu, &jacobian);
                    const double det = glm::determinant(jacobian);
                    if (det < lowest) lowest = det, lowest_at = stu;
                    if (det > highest) highest = det, highest_at = stu;
                }
            }
        }
        const double scale3 = std::pow(lattice.local_scale_, 3.0);
        if (lowest < -tiny && highest > tiny) {
            return invalid_argument(
                format("%s: the lattice folds: Jacobian determinant changes sign, %g at "
                       "(s,t,u)=(%g,%g,%g) "
                       "and %g at (%g,%g,%g)",
                       cell_name(dims, cell).c_str(), lowest * scale3, lowest_at.x, lowest_at.y,
                       lowest_at.z, highest * scale3, highest_at.x, highest_at.y, highest_at.z));
        }
        const bool positive = lowest > tiny;
        if (!positive && !(highest < -tiny)) {
            const bool low_is_small = std::abs(lowest) <= std::abs(highest);
            const glm::dvec3 at = low_is_small ? lowest_at : highest_at;
            return invalid_argument(format(
                "%s: the lattice is degenerate: Jacobian determinant %g at (s,t,u)=(%g,%g,%g)",
                cell_name(dims, cell).c_str(), (low_is_small ? lowest : highest) * scale3, at.x,
                at.y, at.z));
        }
        const int sign = positive ? 1 : -1;
        if (orientation == 0) orientation = sign;
        if (sign != orientation) {
            return invalid_argument(
                format("%s: the lattice folds: Jacobian determinant is %s here but %s in cell 0",
                       cell_name(dims, cell).c_str(), sign > 0 ? "positive" : "negative",
                       orientation > 0 ? "positive" : "negative"));
        }
    }
    lattice.orientation_ = orientation;
    return {};
}

}  // namespace detail

}  // namespace latticeskin::lattice
