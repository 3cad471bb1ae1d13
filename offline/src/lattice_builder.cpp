// Building a lattice and its Lattice Translation Table (§4.2).
#include "latticeskin/offline/lattice_builder.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <glm/matrix.hpp>

#include "lattice_internal.h"

namespace latticeskin::offline {

namespace {

using lattice::Aabb;
using lattice::EmbedOptions;
using lattice::EmbedResult;
using lattice::Lattice;
using lattice::LatticeDims;
using lattice::Ltt;
using lattice::outside_cell;
using lattice::detail::LatticeAccess;
using lattice::detail::LttGrid;

// The grid extends this fraction of the region's size beyond it, so that points on the
// region's boundary fall inside the grid.
constexpr double grid_padding = 1e-7;

// The cube's test points, centre first: the first one that embeds gives the cube its cell.
std::uint32_t test_cube(const Lattice& lattice, const LttGrid& grid,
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
                const double pad = lattice::detail::ltt_candidate_padding * lattice.cell_size(cell);
                return glm::all(glm::greaterThanEqual(x, box.min - pad)) &&
                       glm::all(glm::lessThanEqual(x, box.max + pad));
            });
        if (!reachable) continue;
        lattice::detail::VisitedCells visited;
        EmbedResult result;
        if (lattice::detail::walk(lattice, LatticeAccess::to_local(lattice, x), start_cell,
                                  glm::dvec3(0.5), options, visited, result)) {
            return result.embedding.cell;
        }
    }
    return outside_cell;
}

// The LTT grid (dims, origin, edge) for this lattice.
void choose_ltt_grid(const Lattice& lattice, const LttOptions& options, Ltt& table) {
    const LatticeDims& dims = lattice.dims();
    const std::uint32_t cell_count = dims.cell_count();
    const double scale = LatticeAccess::local_scale(lattice);
    const glm::dvec3* points = LatticeAccess::local_points(lattice).data();
    double volume = 0.0;
    for (std::uint32_t cell = 0; cell < cell_count; ++cell) {
        glm::dmat3 jacobian;
        lattice::detail::ffd_cell(dims, points, cell, glm::dvec3(0.5), &jacobian);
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
    LatticeAccess::dims(table) = grid_dims;
    LatticeAccess::origin(table) = region.min - pad;
    LatticeAccess::cube_edge(table) = edge;
}

// Raster sweep and growing pass over table's grid (candidates already filled).
void sweep_ltt(const Lattice& lattice, Ltt& table) {
    const LttGrid grid = lattice::detail::grid_of(table);
    const std::uint32_t cube_count = table.cube_count();
    Vector<std::uint32_t>& cells = LatticeAccess::cells(table);
    cells.assign(cube_count, outside_cell);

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
        cells[cube] = found;
        guess = found;
    }

    // Growing pass: test the empty neighbours of every filled cube starting from its cell,
    // which reaches the parts of concave lattices the sweep's extrapolation could not.
    Vector<std::uint32_t> queue;
    for (std::uint32_t cube = 0; cube < cube_count; ++cube) {
        if (cells[cube] != outside_cell) queue.push_back(cube);
    }
    Vector<std::uint32_t> tried_from(cube_count, outside_cell);
    for (std::size_t head = 0; head < queue.size(); ++head) {
        const std::uint32_t cube = queue[head];
        const std::uint32_t cell = cells[cube];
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
                    if (cells[neighbour] != outside_cell || tried_from[neighbour] == cell) {
                        continue;
                    }
                    const std::span<const std::uint32_t> candidates = table.candidates(neighbour);
                    if (candidates.empty()) continue;
                    tried_from[neighbour] = cell;
                    const std::uint32_t found =
                        test_cube(lattice, grid, candidates, neighbour, cell);
                    if (found == outside_cell) continue;
                    cells[neighbour] = found;
                    queue.push_back(neighbour);
                }
            }
        }
    }
}

}  // namespace

Result<Lattice> build_lattice(LatticeDims dims, Vector<glm::dvec3> rest_points,
                              const LttOptions& ltt_options) {
    Lattice lattice = LatticeAccess::blank();
    LATTICESKIN_RETURN_IF_ERROR(
        LatticeAccess::init_geometry(lattice, dims, std::move(rest_points)));
    if (!(ltt_options.cubes_per_cell > 0.0) || ltt_options.max_cubes == 0) {
        return invalid_argument("LttOptions: cubes_per_cell and max_cubes must be positive");
    }
    Ltt& table = LatticeAccess::ltt(lattice);
    choose_ltt_grid(lattice, ltt_options, table);
    LATTICESKIN_RETURN_IF_ERROR(LatticeAccess::fill_ltt_candidates(lattice, table));
    sweep_ltt(lattice, table);
    return lattice;
}

}  // namespace latticeskin::offline
