// What changed since the last update, and the bounds on the criterion that follow (see
// docs/refinement.md, "Bounds"): per cell whether its control points moved and when they last
// did; per cell list a bound K on the second derivatives of Eq. 1 over the list's neighbourhood
// (the criterion of a triangle of spread S is at most K S / 6), and the sum over updates of the
// same bound applied to each update's displacement (the criterion moves by at most that sum
// times S / 6 between two updates).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "cell_bounds.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::refine::detail {

class FrameBounds {
public:
    explicit FrameBounds(const lattice::LatticeDims& dims);

    // The next update starts from nothing known: every point moves.
    void reset();
    // Compares `points` with the last update's and, when `bounded`, updates the bounds of
    // every list (lists: one per cell, then the large list). Returns the number of cells whose
    // points moved.
    std::uint32_t update(std::span<const glm::vec3> points, std::uint32_t frame, bool bounded);

    bool cell_near_moved(std::uint32_t cell) const { return near_moved_[cell] != 0; }
    // The frame in which a cell's control points last changed (0: never).
    std::uint32_t last_moved(std::uint32_t cell) const { return last_moved_[cell]; }
    // The last frame in which a cell near the list (any cell, for the large list) moved.
    std::uint32_t changed(std::uint32_t list) const { return changed_[list]; }
    float curvature(std::uint32_t list) const { return curvature_[list]; }
    double motion(std::uint32_t list) const { return motion_[list]; }

    std::size_t bytes() const;

private:
    // cell_moved_[c] = whether any point of cell c's 4x4x4 block moved.
    void find_moved_cells();

    lattice::LatticeDims dims_;
    std::vector<glm::vec3> previous_, displacement_;
    bool has_previous_ = false;
    std::vector<std::uint8_t> point_moved_, window_a_, window_b_;
    std::vector<std::uint8_t> cell_moved_, near_moved_, cell_scratch_;
    std::vector<std::uint32_t> last_moved_, changed_;
    CellBounds points_bounds_;  // of the control points
    CellBounds motion_bounds_;  // of the update's displacement
    // Per list (the large list last): K of the control points over its neighbourhood, exact
    // every exact_period moving updates and in between the last exact value plus every
    // displacement's K since (K is a seminorm), which saves one pass per update; and the motion
    // sum.
    std::vector<float> curvature_;
    std::vector<double> motion_;
    std::uint32_t since_exact_ = 0;
    static constexpr std::uint32_t exact_period = 8;
};

}  // namespace latticeskin::refine::detail
