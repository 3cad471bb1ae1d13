// Building the Lattice Translation Table (§4.2).
#include <algorithm>
#include <cmath>

#include <glm/matrix.hpp>

#include "lattice_internal.h"

namespace latticeskin::lattice::detail {

namespace {

// The grid extends this fraction of the region's size beyond it, so that points on the
// region's boundary fall inside the grid.
constexpr double grid_padding = 1e-7;
// Cell bounds grow by this fraction of the cell size when listing candidates.
constexpr double candidate_padding = 1e-6;

struct Grid {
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

Grid grid_of(Ltt& table) {
    return {LatticeAccess::dims(table), LatticeAccess::origin(table),
            LatticeAccess::cube_edge(table)};
}

// The cube's test points, centre first: the first one that embeds gives the cube its cell.
std::uint32_t test_cube(const Lattice& lattice, const Grid& grid,
                        std::span<const std::uint32_t> candidates, std::uint32_t cube,
                        std::uint32_t start_cell) {
    static constexpr double offsets[9][3] = {{0.5, 0.5, 0.5}, {0, 0, 0}, {1, 0, 0},
                                             {0, 1, 0},       {1, 1, 0}, {0, 0, 1},
                                             {1, 0, 1},       {0, 1, 1}, {1, 1, 1}};
    const glm::uvec3 c = grid.coords(cube);
    const EmbedOptions options;
    for (const auto& offset : offsets) {
        const glm::dvec3 x = grid.point(c, glm::dvec3(offset[0], offset[1], offset[2]));
        // By the convex-hull property a point outside every candidate's bounds is outside.
        const bool reachable =
            std::any_of(candidates.begin(), candidates.end(), [&](std::uint32_t cell) {
                const Aabb& box = lattice.cell_bounds(cell);
                const double pad = candidate_padding * lattice.cell_size(cell);
                return glm::all(glm::greaterThanEqual(x, box.min - pad)) &&
                       glm::all(glm::lessThanEqual(x, box.max + pad));
            });
        if (!reachable) continue;
        VisitedCells visited;
        EmbedResult result;
        if (walk(lattice, LatticeAccess::to_local(lattice, x), start_cell, glm::dvec3(0.5), options,
                 visited, result)) {
            return result.embedding.cell;
        }
    }
    return outside_cell;
}

}  // namespace

void LatticeAccess::choose_ltt_grid(const Lattice& lattice, const LttOptions& options, Ltt& table) {
    const LatticeDims& dims = lattice.dims();
    const std::uint32_t cell_count = dims.cell_count();
    const double scale = lattice.local_scale_;
    double volume = 0.0;
    for (std::uint32_t cell = 0; cell < cell_count; ++cell) {
        glm::dmat3 jacobian;
        ffd_cell(dims, lattice.local_points_.data(), cell, glm::dvec3(0.5), &jacobian);
        volume += std::abs(glm::determinant(jacobian)) * scale * scale * scale;
    }
    const Aabb& region = lattice.region_bounds();
    const glm::dvec3 extent = region.extent();
    const double largest = std::max({extent.x, extent.y, extent.z});
    double edge = std::cbrt(volume / (double(cell_count) * options.cubes_per_cell));
    if (!(edge > 0.0) || !std::isfinite(edge)) edge = largest / 16.0;
    const double pad = grid_padding * largest;
    const glm::dvec3 span = extent + 2.0 * pad;
    glm::uvec3 grid_dims;
    for (;;) {
        double total = 1.0;
        for (int a = 0; a < 3; ++a) {
            const double n = std::max(1.0, std::ceil(span[a] / edge));
            grid_dims[a] = static_cast<std::uint32_t>(std::min(n, 4294967295.0));
            total *= n;
        }
        if (total <= double(options.max_cubes)) break;
        edge *= 1.1;
    }
    table.dims_ = grid_dims;
    table.origin_ = region.min - pad;
    table.cube_edge_ = edge;
}

Status LatticeAccess::fill_ltt_candidates(const Lattice& lattice, Ltt& table) {
    const Grid grid = grid_of(table);
    const std::uint32_t cube_count = table.cube_count();
    const std::uint32_t cell_count = lattice.cell_count();
    auto cube_range = [&](std::uint32_t cell, glm::uvec3& lo, glm::uvec3& hi) {
        const Aabb& box = lattice.cell_bounds(cell);
        const double pad = candidate_padding * lattice.cell_size(cell);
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
    std::vector<std::uint32_t>& offsets = table.candidate_offsets_;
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
    std::vector<std::uint32_t>& candidates = table.candidates_;
    candidates.assign(offsets[cube_count], 0);
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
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

void LatticeAccess::sweep_ltt(const Lattice& lattice, Ltt& table) {
    const Grid grid = grid_of(table);
    const std::uint32_t cube_count = table.cube_count();
    table.cells_.assign(cube_count, outside_cell);

    // Raster sweep from the cube holding control point (0,0,0), each cube's search starting
    // from the last cell found.
    const glm::dvec3& first = lattice.rest_points()[0];
    const std::uint32_t start_cube =
        grid.index({grid.clamped(first.x, 0), grid.clamped(first.y, 1), grid.clamped(first.z, 2)});
    std::uint32_t guess = 0;
    for (std::uint32_t n = 0; n < cube_count; ++n) {
        const std::uint32_t cube = (start_cube + n) % cube_count;
        const std::span<const std::uint32_t> candidates = table.candidates(cube);
        if (candidates.empty()) continue;
        const std::uint32_t found = test_cube(lattice, grid, candidates, cube, guess);
        if (found == outside_cell) continue;
        table.cells_[cube] = found;
        guess = found;
    }

    // Growing pass: test the empty neighbours of every filled cube starting from its cell,
    // which reaches the parts of concave lattices the sweep's extrapolation could not.
    std::vector<std::uint32_t> queue;
    for (std::uint32_t cube = 0; cube < cube_count; ++cube) {
        if (table.cells_[cube] != outside_cell) queue.push_back(cube);
    }
    std::vector<std::uint32_t> tried_from(cube_count, outside_cell);
    for (std::size_t head = 0; head < queue.size(); ++head) {
        const std::uint32_t cube = queue[head];
        const std::uint32_t cell = table.cells_[cube];
        const glm::ivec3 c(grid.coords(cube));
        for (int dz = -1; dz <= 1; ++dz) {
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dx = -1; dx <= 1; ++dx) {
                    const glm::ivec3 n = c + glm::ivec3(dx, dy, dz);
                    if (glm::any(glm::lessThan(n, glm::ivec3(0))) ||
                        glm::any(glm::greaterThanEqual(glm::uvec3(n), grid.dims))) {
                        continue;
                    }
                    const std::uint32_t neighbour = grid.index(glm::uvec3(n));
                    if (table.cells_[neighbour] != outside_cell || tried_from[neighbour] == cell) {
                        continue;
                    }
                    const std::span<const std::uint32_t> candidates = table.candidates(neighbour);
                    if (candidates.empty()) continue;
                    tried_from[neighbour] = cell;
                    const std::uint32_t found =
                        test_cube(lattice, grid, candidates, neighbour, cell);
                    if (found == outside_cell) continue;
                    table.cells_[neighbour] = found;
                    queue.push_back(neighbour);
                }
            }
        }
    }
}

}  // namespace latticeskin::lattice::detail
