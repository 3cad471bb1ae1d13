// What the lattice sources and the lattice builder (offline/src/lattice_builder.cpp) share and
// the public headers do not show: the templated Eq. 1 kernel, access to Lattice's private parts,
// and the embedding steps the LTT build reuses.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/lattice/bspline.h"
#include "latticeskin/lattice/embed.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::lattice::detail {

inline constexpr std::size_t max_ltt_candidates = std::size_t(1) << 26;
// Cell bounds grow by this fraction of the cell size when listing LTT candidates (and when the
// LTT build asks whether a point can lie in a cell).
inline constexpr double ltt_candidate_padding = 1e-6;

// Eq. 1 in one cell with the tensor product factored: per (m,n) row, the sum over l with Bs
// (and dBs), then weighted by Bt*Bu. The block's columns and rows are looked up through dims,
// so that a block across a periodic seam reads the points modulo that axis. jacobian may be
// null.
template <class T>
inline glm::vec<3, T> ffd_cell(const LatticeDims& dims, const glm::vec<3, T>* points,
                               std::uint32_t cell, const glm::vec<3, T>& stu,
                               glm::mat<3, 3, T>* jacobian) {
    using Vec = glm::vec<3, T>;
    T bs[4], bt[4], bu[4];
    bspline_basis(stu.x, bs);
    bspline_basis(stu.y, bt);
    bspline_basis(stu.z, bu);
    const glm::uvec3 c = dims.cell_coords(cell);
    std::size_t column[4], row[4][4];
    for (std::uint32_t l = 0; l < 4; ++l)
        column[l] = dims.wrap(0, c.x + l);
    for (std::uint32_t n = 0; n < 4; ++n) {
        for (std::uint32_t m = 0; m < 4; ++m)
            row[n][m] = dims.point_index(0, dims.wrap(1, c.y + m), dims.wrap(2, c.z + n));
    }
    const auto sum_row = [&](const Vec* r, const T* b) {
        return r[column[0]] * b[0] + r[column[1]] * b[1] + r[column[2]] * b[2] +
               r[column[3]] * b[3];
    };
    Vec q(T(0));
    if (jacobian == nullptr) {
        for (int n = 0; n < 4; ++n) {
            for (int m = 0; m < 4; ++m)
                q += sum_row(points + row[n][m], bs) * (bt[m] * bu[n]);
        }
        return q;
    }
    T ds[4], dt[4], du[4];
    bspline_basis_derivative(stu.x, ds);
    bspline_basis_derivative(stu.y, dt);
    bspline_basis_derivative(stu.z, du);
    Vec qs(T(0)), qt(T(0)), qu(T(0));
    for (int n = 0; n < 4; ++n) {
        for (int m = 0; m < 4; ++m) {
            const Vec* r = points + row[n][m];
            const Vec sum = sum_row(r, bs);
            const Vec sum_s = sum_row(r, ds);
            q += sum * (bt[m] * bu[n]);
            qs += sum_s * (bt[m] * bu[n]);
            qt += sum * (dt[m] * bu[n]);
            qu += sum * (bt[m] * du[n]);
        }
    }
    *jacobian = glm::mat<3, 3, T>(qs, qt, qu);
    return q;
}

// A cell of Eq. 1 as a tensor-product cubic Bezier patch: its 64 control points contain the
// cell's image (Bernstein convex-hull property) far more tightly than the B-spline's 64.
struct BezierPatch {
    std::array<glm::dvec3, 64> points;

    glm::dvec3& at(int l, int m, int n) { return points[l + 4 * (m + 4 * n)]; }
    const glm::dvec3& at(int l, int m, int n) const { return points[l + 4 * (m + 4 * n)]; }
    Aabb bounds() const;
};

void bezier_points(const LatticeDims& dims, const glm::dvec3* points, std::uint32_t cell,
                   BezierPatch& patch);

// The private parts of Lattice and Ltt, for building (offline::build_lattice), loading and
// embedding.
struct LatticeAccess {
    static Lattice blank() { return Lattice(); }
    static Ltt& ltt(Lattice& lattice) { return lattice.ltt_; }
    static const Vector<glm::dvec3>& local_points(const Lattice& lattice) {
        return lattice.local_points_;
    }
    static glm::dvec3 to_local(const Lattice& lattice, const glm::dvec3& x) {
        return (x - lattice.local_origin_) / lattice.local_scale_;
    }
    static double local_scale(const Lattice& lattice) { return lattice.local_scale_; }

    // Validates dims and points and computes everything but the LTT (frame, bounds, cell data,
    // orientation): the part offline::build_lattice and load_lattice share.
    static Status init_geometry(Lattice& lattice, const LatticeDims& dims,
                                Vector<glm::dvec3> rest_points);

    // Fills the candidates of table's grid (dims, origin and edge set) from the cell bounds;
    // fails when they would exceed max_ltt_candidates (cubes far smaller than the cells).
    static Status fill_ltt_candidates(const Lattice& lattice, Ltt& table);

    static glm::uvec3& dims(Ltt& table) { return table.dims_; }
    static glm::dvec3& origin(Ltt& table) { return table.origin_; }
    static double& cube_edge(Ltt& table) { return table.cube_edge_; }
    static Vector<std::uint32_t>& cells(Ltt& table) { return table.cells_; }
    static Vector<std::uint32_t>& candidate_offsets(Ltt& table) { return table.candidate_offsets_; }
    static Vector<std::uint32_t>& candidates(Ltt& table) { return table.candidates_; }
};

// An LTT's grid of cubes, for building and checking its cells and candidates.
struct LttGrid {
    glm::uvec3 dims;
    glm::dvec3 origin;
    double edge;

    std::uint32_t index(const glm::uvec3& c) const { return c.x + dims.x * (c.y + dims.y * c.z); }
    glm::uvec3 coords(std::uint32_t cube) const {
        return {cube % dims.x, (cube / dims.x) % dims.y, cube / (dims.x * dims.y)};
    }
    // The cube coordinate of x along one axis, clamped to the grid.
    std::uint32_t clamped(double x, int axis) const {
        const double g = std::floor((x - origin[axis]) / edge);
        if (!(g > 0.0)) return 0;
        return static_cast<std::uint32_t>(std::min(g, double(dims[axis] - 1)));
    }
    glm::dvec3 point(const glm::uvec3& c, const glm::dvec3& offset) const {
        return origin + (glm::dvec3(c) + offset) * edge;
    }
};

inline LttGrid grid_of(Ltt& table) {
    return {LatticeAccess::dims(table), LatticeAccess::origin(table),
            LatticeAccess::cube_edge(table)};
}

// The cells the walk has visited, so that extrapolation never cycles. Extrapolation steps are
// capped below its capacity.
struct VisitedCells {
    static constexpr std::uint32_t capacity = 64;
    std::array<std::uint32_t, capacity> cells{};
    std::uint32_t count = 0;

    bool contains(std::uint32_t cell) const {
        for (std::uint32_t i = 0; i < count; ++i) {
            if (cells[i] == cell) return true;
        }
        return false;
    }
    void add(std::uint32_t cell) {
        if (count < capacity) cells[count++] = cell;
    }
};

// Newton in `cell`, searching one cell beyond its faces, then §4.3 extrapolation from cell to
// cell; xl is in local coordinates. True when a cell holds xl (result's embedding set);
// updates result's counters either way.
bool walk(const Lattice& lattice, const glm::dvec3& xl, std::uint32_t cell, const glm::dvec3& start,
          const EmbedOptions& options, VisitedCells& visited, EmbedResult& result);

}  // namespace latticeskin::lattice::detail
