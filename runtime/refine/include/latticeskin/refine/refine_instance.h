// The per-instance side of adaptive refinement (paper §5): a forest of triangle trees over a
// shared RefineMesh, updated once per frame from the instance's control points, and the
// renderable result (vertex and index arrays with dirty ranges). docs/refinement.md describes
// the algorithm; this header states the contract.
//
// What an update does. Leaves whose criterion (§5.3: the distance between the deformed rest
// centroid and the mean of the deformed corners) exceeds settings().threshold times the mesh's
// diagonal are split by midpoint subdivision (Fig. 5), split nodes whose criterion fell below
// threshold * hysteresis merge again, and boundary triangles are cut by the chosen policy
// (§5.1, Fig. 6): the output is always conforming (no cracks, no T-junctions). Settings are a
// level of detail chosen per update (set_settings); options are fixed at create().
//
// Bounded work. Most decisions come from bounds on the criterion that need no Eq. 1
// evaluation (affine rest lattices only; docs/refinement.md). With settings().evaluation_budget
// set, an update evaluates the criterion exactly at most that many times, largest possible
// excess first; the decisions it leaves are taken up by later updates, which keep working on a
// still pose until every decision is made. From any state, a still pose reaches exactly the
// decisions of unbounded updates within converge_frames_bound() updates.
//
// Output. Vertices [0, base_vertex_count()) are the mesh's corners (RefineMesh::corners(),
// shared by every instance and never written); the instance's own vertices (edge midpoints)
// follow. Triangle t < mesh().triangle_count() is always the first triangle of root t's tree, so
// an unrefined root keeps its input triangle at its input position.
//
// Memory. create() allocates every pool from the options' capacities; nothing is allocated
// afterwards. A pool that runs out refuses splits (RefineStats::refused_budget) and never
// fails an update. Threads: an instance is updated by one thread at a time; instances of one
// mesh are independent.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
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

// The level of detail of one update: may change every frame.
struct RefineSettings {
    // Largest accepted centroid error, as a fraction of the mesh's rest bounding-box diagonal.
    double threshold = 1e-3;
    // A refined triangle merges back only once its error falls below threshold * hysteresis:
    // in (0, 1], so a triangle near the threshold does not flicker between levels.
    double hysteresis = 0.5;
    std::uint32_t max_depth = 4;  // <= max_refine_depth; lowering it merges deeper nodes
    // Exact criterion evaluations per update at most; 0: as many as the decisions need.
    std::uint32_t evaluation_budget = 0;
};

// What create() fixes: the pools and the behaviour. The settings are the initial level of
// detail.
struct RefineOptions : RefineSettings {
    // Output triangles at most (>= the mesh's triangle count); 0: 16 x the mesh's triangles.
    std::uint32_t triangle_budget = 0;
    // Live splits, touched roots (split roots and their neighbours, which carry midpoints) and
    // added vertices at most; 0: what the triangle budget can need in the worst case. A
    // character sizes all four from the peaks its set-up recorded.
    std::uint32_t split_budget = 0;
    std::uint32_t touched_budget = 0;
    std::uint32_t vertex_budget = 0;
    BoundaryPolicy boundary = BoundaryPolicy::split;
    // Updates over which every cell list is looked at once (1 .. 64): an update looks at one
    // slab of the lattice's cell layers in turn, so its work is about 1/sweep_period of the
    // lattice's, and a decision waits at most that many updates for its slab.
    std::uint32_t sweep_period = 1;
    // Decide with the cell and motion bounds where they suffice (affine rest lattices only).
    // false evaluates Eq. 1 for every decision: the same results, slower; a reference for the
    // bounds.
    bool use_bounds = true;
};

// Threshold, hysteresis and depth in range.
Status validate(const RefineSettings& settings);
// The settings, and the budgets against `mesh`.
Status validate(const RefineOptions& options, const RefineMesh& mesh);

// A range of elements [begin, end) of the output vertices or of indices().
struct IndexRange {
    std::uint32_t begin = 0;
    std::uint32_t end = 0;
};

// Dirty ranges are tracked in blocks of this many vertices, or triangles (three indices each).
inline constexpr std::uint32_t dirty_block_size = 64;

// What create() allocated, once: nothing grows afterwards.
struct RefineCapacity {
    std::uint32_t triangles = 0;           // the triangle budget
    std::uint32_t splits = 0;              // live splits (blocks of four children)
    std::uint32_t touched_roots = 0;       // roots with a node
    std::uint32_t nodes = 0;               // touched roots + 4 x splits
    std::uint32_t vertices = 0;            // added output vertices (midpoints, one per side)
    std::uint32_t geometric_vertices = 0;  // added welded vertices (midpoints)
    std::size_t bytes = 0;                 // heap memory of the instance
};

// Counters of the last update().
struct RefineStats {
    std::uint32_t moved_cells = 0;        // cells whose control points changed
    std::uint32_t visited_lists = 0;      // cell lists looked at (the large list counts one)
    std::uint32_t bounded_nodes = 0;      // decisions made from the bounds alone
    std::uint32_t evaluated_nodes = 0;    // exact criterion evaluations (Eq. 1 at a centroid)
    std::uint32_t deferred_nodes = 0;     // decisions left for a later update by the budget
    std::uint32_t deformed_vertices = 0;  // cached vertex positions recomputed
    std::uint32_t splits = 0;             // all splits, including the two kinds below
    std::uint32_t forced_splits = 0;      // splits of a coarser neighbour, for balance
    std::uint32_t closure_splits = 0;     // resubdivide policy: boundary triangles split
    std::uint32_t merges = 0;
    std::uint32_t refused_budget = 0;     // splits refused by a pool (triangles, nodes, vertices)
    std::uint32_t refused_embedding = 0;  // a new midpoint or centroid fell outside
    std::uint32_t embedded_points = 0;    // new midpoints and centroids parameterised
    std::uint32_t triangles = 0;          // output triangles after the update
    std::uint32_t vertices = 0;           // output vertices in use after the update
    std::uint32_t live_splits = 0;        // split nodes after the update
    std::uint32_t touched_roots = 0;      // roots with a node after the update
    std::uint32_t added_vertices = 0;     // added vertices in use after the update
    std::uint32_t max_level = 0;          // deepest live node
};

// What create() will allocate for `mesh` with `options` (bytes excepted), without allocating:
// for a renderer that sizes its buffers before an instance exists. Options must be valid.
RefineCapacity plan_capacity(const RefineMesh& mesh, const RefineOptions& options);

// Why a leaf is not split (see leaf_report).
enum class LeafState : std::uint8_t {
    below_threshold,  // its criterion is at most the threshold
    max_depth,        // at settings().max_depth
    not_refinable,    // its root may not refine (RootState), or a new point fell outside
    blocked,          // balance would split a coarser neighbour that may not refine
    refused_budget,   // a pool is full
    pending,          // above the threshold, not decided yet (evaluation budget)
};
const char* to_string(LeafState state);

struct LeafReport {
    std::uint32_t root = 0;
    std::uint32_t level = 0;
    std::uint32_t node = 0;  // stable while the leaf lives (the root's own for an untouched root)
    float error = 0.0f;      // the exact criterion, model units
    LeafState state = LeafState::below_threshold;
};

namespace detail {
struct RefineState;
}

class RefineInstance {
public:
    // Validates the options and allocates every pool; the output starts as the input mesh
    // (its triangles dirty until the first update reports them; the base vertices are the
    // mesh's, never dirty).
    static Result<RefineInstance> create(const RefineMesh& mesh, const RefineOptions& options = {});

    RefineInstance(RefineInstance&&) noexcept;
    RefineInstance& operator=(RefineInstance&&) noexcept;
    ~RefineInstance();

    // The level of detail of the next updates (validated; the current output is kept and
    // adapts to them from the next update).
    Status set_settings(const RefineSettings& settings);
    const RefineSettings& settings() const;

    // One frame: control_points.size() must be the lattice's point count, every value finite.
    // Refines where the criterion now fails, coarsens where it holds again; allocates nothing.
    Status update(std::span<const glm::vec3> control_points);
    // Back to the input mesh at once (every triangle and added vertex dirty): for reusing an
    // instance for another character. Allocates nothing.
    void reset();
    // Whether the output is the input mesh (nothing split, no midpoints).
    bool unrefined() const;

    // Output vertices: base_vertex_count() shared corners, then added_vertices(). Slots no
    // triangle references (freed midpoints) keep stale but valid data, so a renderer may
    // upload and deform every slot.
    std::uint32_t base_vertex_count() const;
    std::span<const RefineVertex> added_vertices() const;
    // Per added vertex, its second uv set and colour where the mesh has them
    // (RefineMesh::corner_uv1(), corner_colors() for the base vertices), else empty: midpoints
    // take the mean of their edge's ends, like RefineVertex::uv.
    std::span<const glm::vec2> added_uv1() const;
    std::span<const glm::vec4> added_colors() const;
    std::uint32_t vertex_count() const;     // base + added
    std::uint32_t vertex_capacity() const;  // the most vertex_count() can reach
    const RefineVertex& vertex(std::uint32_t index) const;
    // Three per output triangle, counter-clockwise like the input.
    std::span<const std::uint32_t> indices() const;
    std::uint32_t triangle_count() const;
    // Elements of the output vertices (added ones only) and of indices() written by the last
    // update() (by create() and reset() as well), in increasing order, within the current
    // extents. A renderer that uploads the corners once and these ranges after each update
    // keeps an exact copy.
    std::span<const IndexRange> dirty_vertex_ranges() const;
    std::span<const IndexRange> dirty_index_ranges() const;

    // Every leaf with its exact criterion at `control_points` and why it is not split: for
    // tests and measurements, not per frame (evaluates Eq. 1 at every leaf; allocates `out`).
    Status leaf_report(std::span<const glm::vec3> control_points, Vector<LeafReport>& out) const;
    // Updates a still pose needs at most, from any state, to reach the decisions of unbounded
    // updates with the current settings.
    std::uint32_t converge_frames_bound() const;

    const RefineStats& stats() const;
    const RefineCapacity& capacity() const;
    const RefineOptions& options() const;
    const RefineMesh& mesh() const;

private:
    explicit RefineInstance(UniquePtr<detail::RefineState> state);
    UniquePtr<detail::RefineState> state_;
};

// The CPU path for a whole output: positions[i] and normals[i] of output vertex i (base and
// added) as deform_vertices computes them; both spans hold vertex_count() entries (normals may
// be empty).
Status deform_output(const RefineInstance& instance, std::span<const glm::vec3> control_points,
                     std::span<glm::vec3> positions, std::span<glm::vec3> normals = {});

}  // namespace latticeskin::refine
