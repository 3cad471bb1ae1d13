#include "frame_bounds.h"

#include <algorithm>
#include <limits>

namespace latticeskin::refine::detail {

namespace {

template <class T>
std::size_t bytes_of(const std::vector<T>& v) {
    return v.capacity() * sizeof(T);
}

}  // namespace

FrameBounds::FrameBounds(const lattice::LatticeDims& dims)
    : dims_(dims),
      previous_(dims.point_count()),
      displacement_(dims.point_count(), glm::vec3(0.0f)),
      point_moved_(dims.point_count(), 0),
      window_a_(std::size_t(dims.nx - 3) * dims.ny * dims.nz, 0),
      window_b_(std::size_t(dims.nx - 3) * (dims.ny - 3) * dims.nz, 0),
      cell_moved_(dims.cell_count(), 0),
      near_moved_(dims.cell_count(), 0),
      cell_scratch_(dims.cell_count(), 0),
      last_moved_(dims.cell_count(), 0),
      changed_(std::size_t(dims.cell_count()) + 1, 0),
      points_bounds_(dims),
      motion_bounds_(dims),
      curvature_(std::size_t(dims.cell_count()) + 1, 0.0f),
      motion_(std::size_t(dims.cell_count()) + 1, 0.0) {
    reset();
}

void FrameBounds::reset() {
    std::fill(previous_.begin(), previous_.end(),
              glm::vec3(std::numeric_limits<float>::quiet_NaN()));
    has_previous_ = false;
    std::fill(last_moved_.begin(), last_moved_.end(), 0u);
    std::fill(changed_.begin(), changed_.end(), 0u);
    std::fill(near_moved_.begin(), near_moved_.end(), std::uint8_t(0));
    std::fill(curvature_.begin(), curvature_.end(), 0.0f);
    std::fill(motion_.begin(), motion_.end(), 0.0);
    since_exact_ = 0;
}

std::size_t FrameBounds::bytes() const {
    return bytes_of(previous_) + bytes_of(displacement_) + bytes_of(point_moved_) +
           bytes_of(window_a_) + bytes_of(window_b_) + bytes_of(cell_moved_) +
           bytes_of(near_moved_) + bytes_of(cell_scratch_) + bytes_of(last_moved_) +
           bytes_of(changed_) + points_bounds_.bytes() + motion_bounds_.bytes() +
           bytes_of(curvature_) + bytes_of(motion_);
}

std::uint32_t FrameBounds::update(std::span<const glm::vec3> points, std::uint32_t frame,
                                  bool bounded) {
    std::size_t moved_points = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const bool moved = points[i] != previous_[i];  // NaN before the first update
        point_moved_[i] = moved;
        moved_points += moved;
        displacement_[i] = points[i] - previous_[i];
        previous_[i] = points[i];
    }
    const std::uint32_t cells = dims_.cell_count();
    if (moved_points == 0) {
        std::fill(near_moved_.begin(), near_moved_.end(), std::uint8_t(0));
        return 0;
    }
    // A skinned character moves every point every update: then every cell moved.
    const bool all_moved = moved_points == points.size();
    if (all_moved) {
        std::fill(cell_moved_.begin(), cell_moved_.end(), std::uint8_t(1));
    } else {
        find_moved_cells();
    }
    std::uint32_t moved_cells = 0;
    for (std::uint32_t c = 0; c < cells; ++c) {
        if (!cell_moved_[c]) continue;
        last_moved_[c] = frame;
        ++moved_cells;
    }
    if (bounded) {
        // Before the first update there is no displacement, and no reference yet.
        if (has_previous_) {
            motion_bounds_.update(displacement_);
            for (std::uint32_t c = 0; c < cells; ++c)
                motion_[c] += motion_bounds_.neighbourhood(c);
            motion_[cells] += motion_bounds_.global();
        }
        if (!has_previous_ || ++since_exact_ == exact_period) {
            since_exact_ = 0;
            points_bounds_.update(points);
            for (std::uint32_t c = 0; c < cells; ++c)
                curvature_[c] = points_bounds_.neighbourhood(c);
            curvature_[cells] = points_bounds_.global();
        } else {
            for (std::uint32_t c = 0; c < cells; ++c)
                curvature_[c] += motion_bounds_.neighbourhood(c);
            curvature_[cells] += motion_bounds_.global();
        }
    }
    if (all_moved) {
        std::fill(near_moved_.begin(), near_moved_.end(), std::uint8_t(1));
    } else {
        neighbourhood_max<std::uint8_t>(dims_.cells(), cell_moved_, near_moved_, cell_scratch_);
    }
    for (std::uint32_t c = 0; c < cells; ++c) {
        if (near_moved_[c]) changed_[c] = frame;
    }
    changed_[cells] = frame;
    has_previous_ = true;
    return moved_cells;
}

// Windows of four along x, then y, then z.
void FrameBounds::find_moved_cells() {
    const std::uint32_t nx = dims_.nx, ny = dims_.ny, nz = dims_.nz;
    const std::uint32_t cx = nx - 3, cy = ny - 3, cz = nz - 3;
    for (std::uint32_t k = 0; k < nz; ++k) {
        for (std::uint32_t j = 0; j < ny; ++j) {
            for (std::uint32_t i = 0; i < cx; ++i) {
                const std::size_t p = dims_.point_index(i, j, k);
                window_a_[i + cx * (j + ny * k)] = point_moved_[p] | point_moved_[p + 1] |
                                                   point_moved_[p + 2] | point_moved_[p + 3];
            }
        }
    }
    for (std::uint32_t k = 0; k < nz; ++k) {
        for (std::uint32_t j = 0; j < cy; ++j) {
            for (std::uint32_t i = 0; i < cx; ++i) {
                const std::size_t q = i + cx * (j + ny * k);
                window_b_[i + cx * (j + cy * k)] = window_a_[q] | window_a_[q + cx] |
                                                   window_a_[q + 2 * cx] | window_a_[q + 3 * cx];
            }
        }
    }
    const std::size_t layer = std::size_t(cx) * cy;
    for (std::uint32_t k = 0; k < cz; ++k) {
        for (std::size_t ij = 0; ij < layer; ++ij) {
            const std::size_t q = ij + layer * k;
            cell_moved_[q] = window_b_[q] | window_b_[q + layer] | window_b_[q + 2 * layer] |
                             window_b_[q + 3 * layer];
        }
    }
}

}  // namespace latticeskin::refine::detail
