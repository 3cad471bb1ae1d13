// The per-cell bound on Eq. 1's non-affinity that lets an update skip whole cells (see
// docs/refinement.md, "Bounds").
//
// Within cell (ci,cj,ck), with P the 4x4x4 control points,
//   d2q/ds2  = sum over l in {0,1}, m, n of (P[l+2]-2P[l+1]+P[l])_mn (1-s or s) Bm(t) Bn(u),
//   d2q/dsdt = sum over l, m in {0,1,2}, n of (dP/ds dP/dt)_lmn N2l(s) N2m(t) Bn(u)
// (N2: the quadratic B-spline basis), convex combinations of second and mixed differences, so
// |d2q/da db| <= M_ab, the largest such difference norm in the cell, and for a unit direction v
// |v^T H v| <= sum_ab |v_a||v_b| M_ab <= max_a sum_b M_ab = K (the largest eigenvalue of a
// non-negative symmetric matrix is at most its largest row sum).
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/cpu.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::refine::detail {

class CellBounds {
public:
    // Room for any lattice of at most `largest`'s points and cells.
    explicit CellBounds(const lattice::LatticeDims& largest);

    // Recomputes K for every cell of a lattice of `dims` whose control points (or a
    // displacement of them) are `points`, then the largest K over each cell's 3x3x3
    // neighbourhood and over all cells. K is a seminorm of the points (zero for any affine
    // image of the grid, K(a + b) <= K(a) + K(b)), so applied to a displacement it bounds how
    // much the criterion can change. Cost: a few passes over the control points (separable
    // window maxima), one stencil at a time; a dispatched kernel (latticeskin/common/cpu.h).
    void update(const lattice::LatticeDims& dims, std::span<const glm::vec3> points);
    void update(std::span<const glm::vec3> points) { update(largest_, points); }

    float cell(std::uint32_t cell) const { return k_[cell]; }
    // The largest K of the cells within one of `cell` on every axis.
    float neighbourhood(std::uint32_t cell) const { return k_near_[cell]; }
    float global() const { return k_global_; }

    std::size_t bytes() const;

private:
    // update()'s work; update() runs the AVX2+FMA variant where kernel_variant() says so.
    void compute(const lattice::LatticeDims& dims, std::span<const glm::vec3> points);
#if LATTICESKIN_X86_KERNELS
    void compute_avx2_fma(const lattice::LatticeDims& dims, std::span<const glm::vec3> points);
#endif

    lattice::LatticeDims largest_;
    // One stencil's squared difference norms, one per control point, then in place their
    // maximum over the window a cell based at the point reads; the points as three planes.
    Vector<float> plane_, coordinates_;
    // The three row sums of the stencils' maxima (three planes, one value per cell), and per
    // cell K and its neighbourhood maximum.
    Vector<float> rows_, k_, k_near_, scratch_;
    float k_global_ = 0.0f;
};

// out = the largest value of `in` within one cell on every axis (a separable 3x3x3 maximum over
// the grid of cells); scratch has the same size.
template <class T>
void neighbourhood_max(const glm::uvec3& cells, std::span<const T> in, std::span<T> out,
                       std::span<T> scratch);

}  // namespace latticeskin::refine::detail
