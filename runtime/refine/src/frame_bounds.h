// What changed, and the bounds on the criterion that follow (docs/refinement.md, "Bounds"):
// per cell whether its control points moved and when they last did; per cell list a bound K on
// the second derivatives of Eq. 1 over the list's neighbourhood (a triangle of spread S has a
// criterion of at most K S / 6), and the sum over looks of the same bound applied to the
// displacement since the previous look (the criterion moves by at most that sum times S / 6);
// both also over the list's own cell alone, for the triangles that lie in it.
//
// Slabs. With a sweep period F > 1 the lattice's cell layers along its longest axis (the one
// with the most cells, where the halo below costs least) are cut into F slabs and an update
// looks at one of them, in turn: it compares that slab's points (with a halo of one
// cell layer either side, so every list of the slab sees its whole neighbourhood) against the
// slab's own snapshot from its previous look, and bounds the slab's cells from the points and
// that displacement. So a look costs about 1/F of the lattice, and a list's bounds and
// references always refer to the control points of its slab's looks. The large list (triangles
// wider than a cell) is bounded by the whole lattice, which only a period of 1 looks at; with
// F > 1 it is decided by exact evaluation.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "cell_bounds.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::refine::detail {

class FrameBounds {
public:
    FrameBounds(const lattice::LatticeDims& dims, std::uint32_t period);

    // The next looks start from nothing known: every point moves.
    void reset();
    // Looks at the next slab in turn: compares its points with its snapshot and, when
    // `bounded`, updates the bounds of its lists (with a period of 1, also the large list's).
    // Returns the number of its cells whose points moved.
    std::uint32_t update(std::span<const glm::vec3> points, std::uint32_t frame, bool bounded);

    std::uint32_t period() const { return static_cast<std::uint32_t>(slabs_.size()); }
    // The lists the last update looked at: its slab's cells and, when large_current(), the large
    // list.
    std::span<const std::uint32_t> current_cells() const { return slabs_[current_].cells; }
    // The cells of slab s (< period()); slab 0's looks also take the large list.
    std::span<const std::uint32_t> slab_cells(std::uint32_t s) const { return slabs_[s].cells; }
    bool large_current() const { return large_current_; }
    bool current(std::uint32_t list) const {
        return list == large_ ? large_current_ : cell_slab_[list] == current_;
    }
    // Bounds exist for the list (current, and not the large list with a period above 1).
    bool bounded(std::uint32_t list) const {
        return current(list) && (list != large_ || slabs_.size() == 1);
    }

    // Whether a cell near the list moved since the list's last look (for the large list: any
    // cell, since the large list's last look).
    bool near_moved(std::uint32_t list) const {
        return list == large_ ? large_near_moved_ : near_moved_[list] != 0;
    }
    // The frame in which a cell's control points were last seen to change (0: never).
    std::uint32_t last_moved(std::uint32_t cell) const { return last_moved_[cell]; }
    // The last frame in which a cell near the list (any cell, for the large list) moved.
    std::uint32_t changed(std::uint32_t list) const { return changed_[list]; }
    float curvature(std::uint32_t list) const { return curvature_[list]; }
    double motion(std::uint32_t list) const { return motion_[list]; }
    // The same over the list's own cell only (cell lists): what bounds a triangle whose corners
    // lie in that cell.
    float cell_curvature(std::uint32_t list) const { return cell_curvature_[list]; }
    double cell_motion(std::uint32_t list) const { return cell_motion_[list]; }

    std::size_t bytes() const;

private:
    struct Slab {
        std::uint32_t first_layer = 0, end_layer = 0;  // its cell layers along the axis
        std::uint32_t halo_first = 0, halo_end = 0;    // with the halo
        lattice::LatticeDims sub;     // its points: layers [halo_first, halo_end + 3)
        Vector<std::uint32_t> cells;  // its own cells (global indices)
        // Per sub-lattice cell its global index, with halo_cell set for the halo's.
        Vector<std::uint32_t> sub_cells;
        Vector<glm::vec3> snapshot;  // its points, in sub-lattice order
        bool has_snapshot = false;
        std::uint32_t since_exact = 0;
    };
    // The global index of sub-lattice point (or cell) coordinates of a slab.
    glm::uvec3 global_coords(const Slab& slab, glm::uvec3 sub) const {
        sub[axis_] += slab.halo_first;
        return sub;
    }
    void look(Slab& slab, std::span<const glm::vec3> points, std::uint32_t frame, bool bounded);
    void find_moved_cells(const lattice::LatticeDims& sub);

    static constexpr std::uint32_t halo_cell = 0x80000000u;
    lattice::LatticeDims dims_;
    int axis_ = 2;  // the slabs' axis
    std::uint32_t large_ = 0;
    Vector<Slab> slabs_;
    Vector<std::uint8_t> cell_slab_;  // per cell
    std::uint32_t next_ = 0, current_ = 0;
    bool large_current_ = false;
    bool large_moved_ = false;       // since the large list's last look
    bool large_near_moved_ = false;  // at its current look
    std::uint32_t moved_cells_ = 0;
    // Scratch for a slab's sub-lattice: point and cell flags, windows, the displacement.
    Vector<std::uint8_t> point_moved_, window_a_, window_b_, cell_moved_, near_sub_, cell_scratch_;
    Vector<glm::vec3> displacement_;
    CellBounds cell_bounds_;
    // Per cell (and list: the large list last).
    Vector<std::uint8_t> near_moved_;
    Vector<std::uint32_t> last_moved_, changed_;
    // Per list: K of the control points over its neighbourhood, exact every exact_period looks
    // that move and in between the last exact value plus every displacement's K since (K is a
    // seminorm), which saves one pass per look; and the motion sum.
    Vector<float> curvature_, cell_curvature_;
    Vector<double> motion_, cell_motion_;
    static constexpr std::uint32_t exact_period = 8;
};

}  // namespace latticeskin::refine::detail
