// The Extended FFD lattice asset (paper §4): an nx×ny×nz grid of rest control points that is a
// non-folding morph of a box, the per-cell data embedding needs, and its Lattice Translation
// Table. Built offline (latticeskin/offline/lattice_builder.h) or loaded (lattice_file.h, or
// inside a bake); immutable and shared by every instance, which deforms its own copy of the
// control points (see evaluate.h and deform.h).
//
// Conventions shared by every layer:
//  - control point (i,j,k) is rest_points()[i + nx*(j + ny*k)];
//  - cell (ci,cj,ck), 0 <= ci < cells().x etc., uses control points ci..ci+3, cj..cj+3, ck..ck+3
//    and has linear index ci + cells().x*(cj + cells().y*ck);
//  - a point's embedding is its cell plus (s,t,u) in [0,1]^3, or outside_cell.
//
// Periodic axes (§4.1's cylinders and spheres, see offline/generators.h): along an axis marked
// periodic the lattice wraps onto itself. Its n control points give n cells, not n-3, and cell c
// uses points c, c+1, c+2, c+3 modulo n, so Eq. 1 runs across the seam between points n-1 and 0
// as anywhere else: position and derivatives are continuous there, and the deformable region
// closes on itself (the morph is then one of a box whose two faces across that axis are
// identified). Every index computation goes through LatticeDims (block_point), never through
// "+ 3" arithmetic of its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::lattice {

namespace detail {
struct LatticeAccess;
}

// The cell index of a point outside the deformable region (deformation leaves it where it is).
inline constexpr std::uint32_t outside_cell = 0xFFFFFFFFu;

// Largest lattice we accept (control points), so that no declared size can allocate gigabytes.
inline constexpr std::size_t max_lattice_points = std::size_t(1) << 20;

template <class T>
struct BasicAabb {
    using Vec = glm::vec<3, T>;
    Vec min{std::numeric_limits<T>::infinity()};
    Vec max{-std::numeric_limits<T>::infinity()};

    bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
    Vec extent() const { return max - min; }
    void extend(const Vec& p) {
        for (int a = 0; a < 3; ++a) {
            if (p[a] < min[a]) min[a] = p[a];
            if (p[a] > max[a]) max[a] = p[a];
        }
    }
    bool contains(const Vec& p) const {
        return p.x >= min.x && p.y >= min.y && p.z >= min.z && p.x <= max.x && p.y <= max.y &&
               p.z <= max.z;
    }
};
using Aabb = BasicAabb<double>;
using AabbF = BasicAabb<float>;

// Bounds of a set of control points. The deformed region always lies inside the convex hull of
// the control points (B-spline weights are non-negative and sum to one), so this is a correct
// per-instance culling bound for the current control points.
Aabb control_point_bounds(std::span<const glm::dvec3> points);
AabbF control_point_bounds(std::span<const glm::vec3> points);

struct LatticeDims {
    std::uint32_t nx = 0, ny = 0, nz = 0;
    // Axes along which the lattice wraps onto itself: bit a set for axis a (1: x, 2: y, 4: z).
    std::uint8_t periodic = 0;

    std::size_t point_count() const { return std::size_t(nx) * ny * nz; }
    std::uint32_t size(int axis) const { return axis == 0 ? nx : axis == 1 ? ny : nz; }
    bool is_periodic(int axis) const { return ((periodic >> axis) & 1u) != 0; }
    // Cells per axis: n-3, or n along a periodic axis; only meaningful for a valid lattice
    // (each axis >= 4).
    glm::uvec3 cells() const {
        return {nx - (is_periodic(0) ? 0 : 3), ny - (is_periodic(1) ? 0 : 3),
                nz - (is_periodic(2) ? 0 : 3)};
    }
    std::uint32_t cell_count() const {
        const glm::uvec3 c = cells();
        return c.x * c.y * c.z;
    }
    std::size_t point_index(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
        return i + std::size_t(nx) * (j + std::size_t(ny) * k);
    }
    std::uint32_t cell_index(const glm::uvec3& c) const {
        const glm::uvec3 n = cells();
        return c.x + n.x * (c.y + n.y * c.z);
    }
    glm::uvec3 cell_coords(std::uint32_t cell) const {
        const glm::uvec3 n = cells();
        return {cell % n.x, (cell / n.x) % n.y, cell / (n.x * n.y)};
    }
    // Grid coordinate i + offset along an axis (0 <= i < size, 0 <= offset <= 3): modulo the
    // size along a periodic axis.
    std::uint32_t wrap(int axis, std::uint32_t i) const {
        const std::uint32_t n = size(axis);
        return is_periodic(axis) && i >= n ? i - n : i;
    }
    // Control point (l,m,n), each 0..3, of the 4x4x4 block of the cell at coordinates c.
    std::size_t block_point(const glm::uvec3& c, std::uint32_t l, std::uint32_t m,
                            std::uint32_t n) const {
        return point_index(wrap(0, c.x + l), wrap(1, c.y + m), wrap(2, c.z + n));
    }
    // Whether the cell's block crosses a periodic seam; otherwise it is the contiguous block
    // cell_base_point(cell) + point_index(l,m,n).
    bool block_wraps(const glm::uvec3& c) const {
        return (is_periodic(0) && c.x + 3 >= nx) || (is_periodic(1) && c.y + 3 >= ny) ||
               (is_periodic(2) && c.z + 3 >= nz);
    }
    // Index of control point (0,0,0) of a cell's block.
    std::size_t cell_base_point(std::uint32_t cell) const {
        const glm::uvec3 c = cell_coords(cell);
        return point_index(c.x, c.y, c.z);
    }
    bool operator==(const LatticeDims&) const = default;
};

// Checks dims alone: at least 4 control points per axis (periodic ones too), at most
// max_lattice_points in all, periodic only on axes 0..2.
Status validate_dims(const LatticeDims& dims);

// An embedding: the runtime stores float, the offline tools compute in double.
template <class T>
struct BasicEmbedding {
    std::uint32_t cell = outside_cell;
    glm::vec<3, T> stu{T(0)};

    bool inside() const { return cell != outside_cell; }
};
using Embedding = BasicEmbedding<float>;
using EmbeddingD = BasicEmbedding<double>;

inline Embedding to_float(const EmbeddingD& e) {
    return {e.cell, glm::vec3(e.stu)};
}

// The Lattice Translation Table (§4.2): an axis-aligned grid of equal cubes over the bounds of
// the deformable region (its cube size chosen by offline::LttOptions). Each cube stores one cell
// found inside it by the raster sweep and the growing pass (outside_cell where none was found) and,
// from the convex-hull property, every cell whose image can reach the cube (the candidates the
// embedding falls back to).
class Ltt {
public:
    const glm::uvec3& dims() const { return dims_; }
    std::uint32_t cube_count() const { return dims_.x * dims_.y * dims_.z; }
    const glm::dvec3& origin() const { return origin_; }
    double cube_edge() const { return cube_edge_; }

    // The cube containing x (lattice coordinates), or outside_cell when x is off the grid.
    std::uint32_t cube_at(const glm::dvec3& x) const;
    // For cube < cube_count(): the cell stored for it (outside_cell: the sweep found none).
    std::uint32_t cell(std::uint32_t cube) const { return cells_[cube]; }
    // Cells whose image may intersect the cube; empty: the cube lies outside the region.
    std::span<const std::uint32_t> candidates(std::uint32_t cube) const {
        return {candidates_.data() + candidate_offsets_[cube],
                candidates_.data() + candidate_offsets_[cube + 1]};
    }
    // Number of cubes the sweep and growing pass gave a cell.
    std::uint32_t filled_cube_count() const;
    std::size_t candidate_count() const { return candidates_.size(); }

    bool operator==(const Ltt&) const = default;

private:
    friend struct detail::LatticeAccess;
    glm::uvec3 dims_{0};
    glm::dvec3 origin_{0.0};
    double cube_edge_ = 0.0;
    Vector<std::uint32_t> cells_;
    Vector<std::uint32_t> candidate_offsets_;  // cube_count()+1 entries
    Vector<std::uint32_t> candidates_;
};

class Lattice {
public:
    const LatticeDims& dims() const { return dims_; }
    std::uint32_t cell_count() const { return dims_.cell_count(); }
    std::span<const glm::dvec3> rest_points() const { return rest_points_; }
    // The rest control points as float, the starting state of an instance's control points.
    Vector<glm::vec3> rest_points_float() const;

    // Bounds of all control points.
    const Aabb& control_bounds() const { return control_bounds_; }
    // Bounds of the deformable region (union of cell_bounds; tight, see below).
    const Aabb& region_bounds() const { return region_bounds_; }
    // Bounds of one cell's image: the bounding box of the cell's 64 Bezier control points, which
    // contain the image (Bernstein convex-hull property) and are much tighter than the 64
    // B-spline control points.
    const Aabb& cell_bounds(std::uint32_t cell) const { return cell_bounds_[cell]; }
    // A cell's size: the largest edge of cell_bounds. Embedding tolerances are relative to it.
    double cell_size(std::uint32_t cell) const { return cell_size_[cell]; }
    // +1 when the lattice is a right-handed morph of the box (det of the Jacobian > 0), else -1.
    int orientation() const { return orientation_; }

    const Ltt& ltt() const { return ltt_; }

private:
    friend struct detail::LatticeAccess;
    Lattice() = default;

    LatticeDims dims_;
    Vector<glm::dvec3> rest_points_;
    // Embedding works in a local frame, (p - local_origin_) / local_scale_ with local_scale_ a
    // power of two near the cell size, so that Newton's tolerances mean the same at any scale
    // and offset.
    Vector<glm::dvec3> local_points_;
    glm::dvec3 local_origin_{0.0};
    double local_scale_ = 1.0;
    Aabb control_bounds_;
    Aabb region_bounds_;
    Vector<Aabb> cell_bounds_;
    Vector<double> cell_size_;
    int orientation_ = 1;
    Ltt ltt_;
};

}  // namespace latticeskin::lattice
