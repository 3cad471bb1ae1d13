#include "frame_bounds.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <limits>

namespace latticeskin::refine::detail {

namespace {

template <class T>
std::size_t bytes_of(const Vector<T>& v) {
    return v.capacity() * sizeof(T);
}

// The cell layers of slab s of `slabs`, and the halo of one layer either side.
struct SlabLayers {
    std::uint32_t first, end, halo_first, halo_end;
};

SlabLayers slab_layers(std::uint32_t layers, std::uint32_t slabs, std::uint32_t s) {
    SlabLayers l;
    l.first = s * layers / slabs;
    l.end = (s + 1) * layers / slabs;
    l.halo_first = l.first > 0 ? l.first - 1 : 0;
    l.halo_end = std::min(layers, l.end + 1);
    return l;
}

// The axis with the most cells.
int slab_axis(const lattice::LatticeDims& dims) {
    const glm::uvec3 cells = dims.cells();
    return cells.z >= cells.x && cells.z >= cells.y ? 2 : cells.y >= cells.x ? 1 : 0;
}

// A lattice that wraps is swept whole: its cells' blocks wrap, which slabs and the moved-cell
// windows do not model.
std::uint32_t slab_count(const lattice::LatticeDims& dims, std::uint32_t period) {
    if (dims.periodic != 0) return 1;
    return std::clamp(period, 1u, dims.cells()[slab_axis(dims)]);
}

lattice::LatticeDims slab_dims(const lattice::LatticeDims& dims, int axis, const SlabLayers& l) {
    if (dims.periodic != 0) return dims;
    glm::uvec3 n(dims.nx, dims.ny, dims.nz);
    n[axis] = l.halo_end - l.halo_first + 3;
    return {n.x, n.y, n.z};
}

// The largest slab's sub-lattice.
lattice::LatticeDims largest_slab(const lattice::LatticeDims& dims, std::uint32_t period) {
    const int axis = slab_axis(dims);
    const std::uint32_t slabs = slab_count(dims, period);
    lattice::LatticeDims largest{dims.nx, dims.ny, dims.nz};
    std::size_t points = 0;
    for (std::uint32_t s = 0; s < slabs; ++s) {
        const lattice::LatticeDims sub =
            slab_dims(dims, axis, slab_layers(dims.cells()[axis], slabs, s));
        if (sub.point_count() > points) {
            points = sub.point_count();
            largest = sub;
        }
    }
    return largest;
}

}  // namespace

FrameBounds::FrameBounds(const lattice::LatticeDims& dims, std::uint32_t period)
    : dims_(dims),
      axis_(slab_axis(dims)),
      large_(dims.cell_count()),
      cell_bounds_(largest_slab(dims, period)),
      near_moved_(dims.cell_count(), 0),
      last_moved_(dims.cell_count(), 0),
      changed_(std::size_t(dims.cell_count()) + 1, 0),
      curvature_(std::size_t(dims.cell_count()) + 1, 0.0f),
      cell_curvature_(curvature_.size(), 0.0f),
      motion_(curvature_.size(), 0.0),
      cell_motion_(curvature_.size(), 0.0) {
    const std::uint32_t slabs = slab_count(dims, period);
    cell_slab_.resize(dims.cell_count());
    for (std::uint32_t s = 0; s < slabs; ++s) {
        const SlabLayers l = slab_layers(dims.cells()[axis_], slabs, s);
        Slab& slab = slabs_.emplace_back();
        slab.first_layer = l.first;
        slab.end_layer = l.end;
        slab.halo_first = l.halo_first;
        slab.halo_end = l.halo_end;
        slab.sub = slab_dims(dims, axis_, l);
        slab.snapshot.resize(slab.sub.point_count());
        // Sub-lattice order is the global order within the slab, so its own cells come out in
        // increasing global index.
        for (std::uint32_t c = 0; c < slab.sub.cell_count(); ++c) {
            const std::uint32_t layer = slab.sub.cell_coords(c)[axis_] + slab.halo_first;
            const std::uint32_t global =
                dims.cell_index(global_coords(slab, slab.sub.cell_coords(c)));
            const bool own = layer >= l.first && layer < l.end;
            slab.sub_cells.push_back(own ? global : global | halo_cell);
            if (!own) continue;
            slab.cells.push_back(global);
            cell_slab_[global] = static_cast<std::uint8_t>(s);
        }
    }
    const lattice::LatticeDims largest = largest_slab(dims, period);
    point_moved_.resize(largest.point_count());
    displacement_.resize(largest.point_count());
    window_a_.resize(std::size_t(largest.nx - 3) * largest.ny * largest.nz);
    window_b_.resize(std::size_t(largest.nx - 3) * (largest.ny - 3) * largest.nz);
    cell_moved_.resize(largest.cell_count());
    near_sub_.resize(largest.cell_count());
    cell_scratch_.resize(largest.cell_count());
    reset();
}

void FrameBounds::reset() {
    for (Slab& slab : slabs_) {
        slab.has_snapshot = false;
        slab.since_exact = 0;
    }
    std::fill(last_moved_.begin(), last_moved_.end(), 0u);
    std::fill(changed_.begin(), changed_.end(), 0u);
    std::fill(near_moved_.begin(), near_moved_.end(), std::uint8_t(0));
    std::fill(curvature_.begin(), curvature_.end(), 0.0f);
    std::fill(cell_curvature_.begin(), cell_curvature_.end(), 0.0f);
    std::fill(motion_.begin(), motion_.end(), 0.0);
    std::fill(cell_motion_.begin(), cell_motion_.end(), 0.0);
    large_moved_ = false;
}

std::size_t FrameBounds::bytes() const {
    std::size_t bytes = bytes_of(slabs_) + bytes_of(cell_slab_) + bytes_of(point_moved_) +
                        bytes_of(window_a_) + bytes_of(window_b_) + bytes_of(cell_moved_) +
                        bytes_of(near_sub_) + bytes_of(cell_scratch_) + bytes_of(displacement_) +
                        cell_bounds_.bytes() + bytes_of(near_moved_) + bytes_of(last_moved_) +
                        bytes_of(changed_) + bytes_of(curvature_) + bytes_of(cell_curvature_) +
                        bytes_of(motion_) + bytes_of(cell_motion_);
    for (const Slab& slab : slabs_)
        bytes += bytes_of(slab.snapshot) + bytes_of(slab.cells) + bytes_of(slab.sub_cells);
    return bytes;
}

std::uint32_t FrameBounds::update(std::span<const glm::vec3> points, std::uint32_t frame,
                                  bool bounded) {
    const std::uint32_t s = next_;
    next_ = (next_ + 1) % period();
    current_ = s;
    look(slabs_[s], points, frame, bounded);
    large_current_ = s == 0;
    if (large_current_) {
        large_near_moved_ = large_moved_;
        large_moved_ = false;
    }
    return moved_cells_;
}

void FrameBounds::look(Slab& slab, std::span<const glm::vec3> points, std::uint32_t frame,
                       bool bounded) {
    const lattice::LatticeDims& sub = slab.sub;
    const std::size_t count = sub.point_count();
    moved_cells_ = 0;
    // The slab's points in sub-lattice order, compared with its snapshot, which then holds them.
    // Slabs cut whole layers, so each x row of the sub-lattice is a contiguous run of points.
    std::size_t moved_points = 0;
    const glm::vec3 unknown(std::numeric_limits<float>::quiet_NaN());
    for (std::uint32_t k = 0; k < sub.nz; ++k) {
        for (std::uint32_t j = 0; j < sub.ny; ++j) {
            const glm::uvec3 g = global_coords(slab, {0, j, k});
            const glm::vec3* const row = points.data() + dims_.point_index(g.x, g.y, g.z);
            const std::size_t first = sub.point_index(0, j, k);
            for (std::uint32_t i = 0; i < sub.nx; ++i) {
                const std::size_t p = first + i;
                const glm::vec3 now = row[i];
                const glm::vec3 before = slab.has_snapshot ? slab.snapshot[p] : unknown;
                const bool moved = now != before;
                point_moved_[p] = moved;
                moved_points += moved;
                displacement_[p] = now - before;
                slab.snapshot[p] = now;
            }
        }
    }
    const bool had_snapshot = slab.has_snapshot;
    slab.has_snapshot = true;
    const std::uint32_t cells = sub.cell_count();
    const std::span<const std::uint32_t> sub_cells = slab.sub_cells;
    if (moved_points == 0) {
        for (const std::uint32_t c : slab.cells)
            near_moved_[c] = 0;
        return;
    }
    large_moved_ = true;
    changed_[large_] = frame;
    // A skinned character moves every point every update: then every cell moved. On a lattice
    // that wraps any motion counts as moving every cell (the criterion is then evaluated exactly
    // everywhere, as bounds need an affine rest lattice).
    const bool all_moved = moved_points == count || dims_.periodic != 0;
    if (all_moved) {
        std::fill_n(cell_moved_.begin(), cells, std::uint8_t(1));
    } else {
        find_moved_cells(sub);
    }
    for (std::uint32_t c = 0; c < cells; ++c) {
        if (!cell_moved_[c]) continue;
        last_moved_[sub_cells[c] & ~halo_cell] = frame;
        moved_cells_ += (sub_cells[c] & halo_cell) == 0;
    }
    if (bounded) {
        const bool whole = slabs_.size() == 1;
        if (had_snapshot) {
            cell_bounds_.update(sub, std::span<const glm::vec3>(displacement_).first(count));
            for (std::uint32_t c = 0; c < cells; ++c) {
                const std::uint32_t g = sub_cells[c];
                if (g & halo_cell) continue;
                motion_[g] += cell_bounds_.neighbourhood(c);
                cell_motion_[g] += cell_bounds_.cell(c);
            }
            if (whole) motion_[large_] += cell_bounds_.global();
        }
        if (!had_snapshot || ++slab.since_exact == exact_period) {
            slab.since_exact = 0;
            cell_bounds_.update(sub, slab.snapshot);
            for (std::uint32_t c = 0; c < cells; ++c) {
                const std::uint32_t g = sub_cells[c];
                if (g & halo_cell) continue;
                curvature_[g] = cell_bounds_.neighbourhood(c);
                cell_curvature_[g] = cell_bounds_.cell(c);
            }
            if (whole) curvature_[large_] = cell_bounds_.global();
        } else {
            for (std::uint32_t c = 0; c < cells; ++c) {
                const std::uint32_t g = sub_cells[c];
                if (g & halo_cell) continue;
                curvature_[g] += cell_bounds_.neighbourhood(c);
                cell_curvature_[g] += cell_bounds_.cell(c);
            }
            if (whole) curvature_[large_] += cell_bounds_.global();
        }
    }
    if (all_moved) {
        std::fill_n(near_sub_.begin(), cells, std::uint8_t(1));
    } else {
        neighbourhood_max<std::uint8_t>(sub.cells(),
                                        std::span<const std::uint8_t>(cell_moved_).first(cells),
                                        std::span<std::uint8_t>(near_sub_).first(cells),
                                        std::span<std::uint8_t>(cell_scratch_).first(cells));
    }
    for (std::uint32_t c = 0; c < cells; ++c) {
        const std::uint32_t g = sub_cells[c];
        if (g & halo_cell) continue;
        near_moved_[g] = near_sub_[c];
        if (near_sub_[c]) changed_[g] = frame;
    }
}

// cell_moved_[c] = whether any point of sub-lattice cell c's 4x4x4 block moved: windows of four
// along x, then y, then z.
void FrameBounds::find_moved_cells(const lattice::LatticeDims& sub) {
    const std::uint32_t nx = sub.nx, ny = sub.ny, nz = sub.nz;
    const std::uint32_t cx = nx - 3, cy = ny - 3, cz = nz - 3;
    for (std::uint32_t k = 0; k < nz; ++k) {
        for (std::uint32_t j = 0; j < ny; ++j) {
            for (std::uint32_t i = 0; i < cx; ++i) {
                const std::size_t p = sub.point_index(i, j, k);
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
