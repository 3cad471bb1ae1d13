// The LTT's candidate lists (§4.2, from the convex-hull property), which both the LTT build and
// loading a lattice file derive from the cell bounds.
#include "lattice_internal.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::lattice::detail {

Status LatticeAccess::fill_ltt_candidates(const Lattice& lattice, Ltt& table) {
    const LttGrid grid = grid_of(table);
    const std::uint32_t cube_count = table.cube_count();
    const std::uint32_t cell_count = lattice.cell_count();
    auto cube_range = [&](std::uint32_t cell, glm::uvec3& lo, glm::uvec3& hi) {
        const Aabb& box = lattice.cell_bounds(cell);
        const double pad = ltt_candidate_padding * lattice.cell_size(cell);
        for (int a = 0; a < 3; ++a) {
            lo[a] = grid.clamped(box.min[a] - pad, a);
            hi[a] = grid.clamped(box.max[a] + pad, a);
        }
    };
    glm::uvec3 lo, hi;
    std::size_t total = 0;
    for (std::uint32_t cell = 0; cell < cell_count; ++cell) {
        cube_range(cell, lo, hi);
        total += std::size_t(hi.x - lo.x + 1) * (hi.y - lo.y + 1) * (hi.z - lo.z + 1);
    }
    if (total > max_ltt_candidates) {
        return Status(StatusCode::out_of_memory,
                      format("the LTT would list %zu candidate cells (limit %zu): its cubes are "
                             "far smaller than the cells",
                             total, max_ltt_candidates));
    }
    Vector<std::uint32_t>& offsets = table.candidate_offsets_;
    offsets.assign(std::size_t(cube_count) + 1, 0);
    for (std::uint32_t cell = 0; cell < cell_count; ++cell) {
        cube_range(cell, lo, hi);
        for (std::uint32_t z = lo.z; z <= hi.z; ++z) {
            for (std::uint32_t y = lo.y; y <= hi.y; ++y) {
                for (std::uint32_t x = lo.x; x <= hi.x; ++x)
                    ++offsets[grid.index({x, y, z}) + 1];
            }
        }
    }
    for (std::uint32_t cube = 0; cube < cube_count; ++cube)
        offsets[cube + 1] += offsets[cube];
    Vector<std::uint32_t>& candidates = table.candidates_;
    candidates.assign(offsets[cube_count], 0);
    Vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::uint32_t cell = 0; cell < cell_count; ++cell) {
        cube_range(cell, lo, hi);
        for (std::uint32_t z = lo.z; z <= hi.z; ++z) {
            for (std::uint32_t y = lo.y; y <= hi.y; ++y) {
                for (std::uint32_t x = lo.x; x <= hi.x; ++x) {
                    candidates[fill[grid.index({x, y, z})]++] = cell;
                }
            }
        }
    }
    return {};
}

}  // namespace latticeskin::lattice::detail
