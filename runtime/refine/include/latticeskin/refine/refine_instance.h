// The per-instance side of adaptive refinement (paper §5): a forest of triangle trees over a
// shared RefineMesh, updated once per frame from the instance's control points, and the
// renderable result (vertex and index arrays with dirty ranges).
//
// Forest (§5.2). Every root is an input triangle; a split node has four children (midpoint
// subdivision, Fig. 5) and keeps its own triangle, so a split can be undone. A node links to
// the node of its own level across each edge; neighbours differ by at most one level (a split
// first forces the coarser neighbour), so a leaf's edge carries at most one midpoint.
// Each edge midpoint is created once, when the first of its two triangles splits, and shared
// by both sides; it is parameterised in the lattice then: in an affine rest lattice (a box)
// its parameters are the mean of its ends' (rest positions are an affine function of the
// parameters there), otherwise Newton warm-started from the ends' parameters. On a UV or
// normal seam each side gets its own output vertex with its own attributes, at the same rest
// position with the same embedding, so the two deform to bitwise equal positions.
//
// Boundary triangles (§5.1). A leaf whose neighbours split puts their midpoints on its edges:
//  - split: one midpoint halves it (Fig. 6a), two cut it in three (Fig. 6c, the quadrilateral
//    cut along its shorter rest diagonal), three in four (the midpoint pattern);
//  - resubdivide: one midpoint halves it; with two or three the leaf is split itself (Fig. 6b),
//    which adds midpoints to its other neighbours and may cascade (Fig. 7). The cascade ends:
//    each step is a split of a leaf at a level its neighbours already reached. Where such a
//    split is refused (budget, a triangle that must not be refined), the leaf falls back to the
//    split pattern. A node merges only together with enough of its neighbours that it would
//    not be split again at once (the merge set of a level is pruned to a fixed point).
// Either way the output is conforming: no cracks, no T-junctions.
//
// Criterion (§5.3). For a node with rest centroid c (parameterised once) and vertices x_i:
// err = |Eq1(c) - (Eq1(x0)+Eq1(x1)+Eq1(x2))/3|. A leaf splits when err > threshold * diagonal
// (and its level is below max_depth and the budget allows); a split node whose children are
// leaves merges again when its own err <= threshold * hysteresis * diagonal, and balance allows.
// Triangles with a corner outside the lattice are never refined (their vertices stay at rest,
// so the deformation is not continuous across them); nor is any split whose new midpoint or
// centroid would fall outside, so every refined vertex is inside.
//
// Per-frame work (what update() does, in order):
//  1. compares the control points with the previous frame's: a cell none of whose 64 points
//     moved, with no moved cell next to it, is not looked at (O(control points));
//  2. for moved cells of an affine rest lattice, bounds the criterion: the second derivatives
//     of Eq. 1 in a cell are convex combinations of the control points' second differences
//     (along an axis) and mixed differences (across two), so K = the largest row sum of their
//     largest norms bounds every second directional derivative there, and a triangle whose
//     vertex parameters p_i have spread S = sum |p_i - mean|^2 has err <= K S / 6 (Taylor
//     with integral remainder about the mean, whose linear terms cancel; the rest centroid's
//     parameter is the mean). K vanishes for any affine motion, so rigid parts cost nothing.
//     The same seminorm of the frame's displacement, accumulated per cell over frames, bounds
//     how far each node's criterion has moved since it was last evaluated exactly (the
//     criterion is linear in the control points): err lies in [e0 - slack, e0 + slack];
//  3. visits the lists of nodes (by their centroid's cell; nodes wider than a cell in one more
//     list, bounded with the largest K) near moved cells, and, in a frame that moves, those
//     with refinement the budget refused; a list without split nodes whose largest spread passes
//     the bound is skipped. Only the frontier is decided: leaves that may still split and split
//     nodes whose children are leaves (a deeper one is queued when its children merge; leaves at
//     max_depth are in no list). Eq. 1 is evaluated only where the interval of step 2 straddles the
//     threshold; deformed vertex positions are cached until their cell moves;
//  4. merges, deepest level first (a return to rest undoes every level in one update), then
//     splits, each new child decided at once (a bend reaches its depth in one update).
// For non-affine rest lattices step 2's bounds do not apply and every frontier node near a
// moved cell is evaluated exactly (use_bounds = false does the same in any lattice).
//
// No allocation after create(): every pool is sized from the triangle budget (about 300 bytes
// per budgeted triangle).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/status.h"
#include "latticeskin/refine/refine_mesh.h"
#include "latticeskin/refine/refine_vertex.h"

namespace latticeskin::refine {

enum class BoundaryPolicy : std::uint8_t { split, resubdivide };
const char* to_string(BoundaryPolicy policy);

// Deepest level a node may have (levels are stored in a byte; 4^12 triangles per root is far
// beyond any budget).
inline constexpr std::uint32_t max_refine_depth = 12;
// Largest triangle budget: node ids times four (triangle owners) must fit 32 bits.
inline constexpr std::uint32_t max_refine_budget = 1u << 29;

struct RefineOptions {
    // Largest accepted centroid error, as a fraction of the mesh's rest bounding-box diagonal.
    double threshold = 1e-3;
    // A refined triangle merges back only once its error falls below threshold * hysteresis:
    // in (0, 1], so a triangle near the threshold does not flicker between levels.
    double hysteresis = 0.5;
    std::uint32_t max_depth = 4;  // <= max_refine_depth
    // Output triangles at most (>= the mesh's triangle count); 0: 16 x the mesh's triangles.
    std::uint32_t triangle_budget = 0;
    BoundaryPolicy boundary = BoundaryPolicy::split;
    // Decide with the cell and motion bounds where they suffice (affine rest lattices only).
    // false evaluates Eq. 1 for every decision: the same results, slower; a reference for the
    // bounds.
    bool use_bounds = true;
};

// Threshold, hysteresis and depth in range (the budget is checked against a mesh by create()).
Status validate(const RefineOptions& options);

// A range of elements [begin, end) of vertices() or indices().
struct IndexRange {
    std::uint32_t begin = 0;
    std::uint32_t end = 0;
};

// Dirty ranges are tracked in blocks of this many vertices, or triangles (three indices each).
inline constexpr std::uint32_t dirty_block_size = 64;

// What create() allocated, once: nothing grows afterwards.
struct RefineCapacity {
    std::uint32_t triangles = 0;           // the budget
    std::uint32_t nodes = 0;               // roots + 4 per possible split
    std::uint32_t vertices = 0;            // output vertices: corners + midpoints per side
    std::uint32_t geometric_vertices = 0;  // welded vertices + midpoints
    std::size_t bytes = 0;                 // heap memory of the instance
};

// Counters of the last update().
struct RefineStats {
    std::uint32_t moved_cells = 0;        // cells whose control points changed
    std::uint32_t visited_lists = 0;      // cell lists looked at (the large list counts one)
    std::uint32_t bounded_nodes = 0;      // decisions made from the bounds alone
    std::uint32_t evaluated_nodes = 0;    // exact criterion evaluations (Eq. 1 at a centroid)
    std::uint32_t deformed_vertices = 0;  // cached vertex positions recomputed
    std::uint32_t splits = 0;             // all splits, including the two kinds below
    std::uint32_t forced_splits = 0;      // splits of a coarser neighbour, for balance
    std::uint32_t closure_splits = 0;     // resubdivide policy: boundary triangles split
    std::uint32_t merges = 0;
    std::uint32_t refused_budget = 0;     // splits refused by the triangle budget
    std::uint32_t refused_embedding = 0;  // a new midpoint or centroid fell outside
    std::uint32_t embedded_points = 0;    // Newton solves (new midpoints and centroids)
    std::uint32_t triangles = 0;          // output triangles after the update
    std::uint32_t vertices = 0;           // output vertices in use after the update
    std::uint32_t max_level = 0;          // deepest live node
};

namespace detail {
struct RefineState;
}

class RefineInstance {
public:
    // Validates the options and allocates every pool; the output starts as the input mesh
    // (all of it dirty until the first update reports it).
    static Result<RefineInstance> create(const RefineMesh& mesh, const RefineOptions& options = {});

    RefineInstance(RefineInstance&&) noexcept;
    RefineInstance& operator=(RefineInstance&&) noexcept;
    ~RefineInstance();

    // One frame: control_points.size() must be the lattice's point count, every value finite.
    // Refines where the criterion now fails, coarsens where it holds again; allocates nothing.
    Status update(std::span<const glm::vec3> control_points);

    // Output vertices, [0, extent): slots no triangle references (freed midpoints) keep stale
    // but valid data, so a renderer may upload and deform the whole span.
    std::span<const RefineVertex> vertices() const;
    // Three per output triangle, counter-clockwise like the input.
    std::span<const std::uint32_t> indices() const;
    std::uint32_t triangle_count() const;
    // Elements of vertices() and of indices() written by the last update() (by create() as
    // well, for the first), in increasing order, within the current spans. A renderer that
    // uploads these ranges after each update keeps an exact copy.
    std::span<const IndexRange> dirty_vertex_ranges() const;
    std::span<const IndexRange> dirty_index_ranges() const;

    const RefineStats& stats() const;
    const RefineCapacity& capacity() const;
    const RefineOptions& options() const;
    const RefineMesh& mesh() const;

private:
    explicit RefineInstance(std::unique_ptr<detail::RefineState> state);
    std::unique_ptr<detail::RefineState> state_;
};

}  // namespace latticeskin::refine
