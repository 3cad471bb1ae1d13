// What a RefineInstance holds, shared by the files that implement it:
//   forest.cpp          the forest: nodes, links, touching roots, split, merge, emission
//   criterion.cpp       the criterion: intervals from the bounds, exact evaluation, the budget
//   refine_instance.cpp create(), one update (which lists to look at, in which order to decide)
//   frame_bounds.*      what moved and the bounds that follow; emitter.*: the output arrays.
//
// Nodes. An untouched root is a leaf without midpoints on its edges: it needs no node, only its
// decision data (root arrays) and its input triangle at slot root. A root is touched (gets a
// node) when it or a neighbour splits, and untouched again when neither is split. A node's
// links: at level 0 the neighbouring roots' ids (as in the mesh), deeper the same-level node
// across the edge, `none` when the region across is a coarser leaf, `boundary` at a mesh
// boundary. A split node's four children are consecutive.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>

#include <glm/vec3.hpp>

#include "emitter.h"
#include "frame_bounds.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/lattice/lattice.h"
#include "latticeskin/refine/refine_instance.h"
#include "latticeskin/refine/refine_mesh.h"

namespace latticeskin::refine::detail {

inline constexpr std::uint32_t none = 0xFFFFFFFFu;
// A link across a mesh boundary (or an edge that must never carry a midpoint).
inline constexpr std::uint32_t boundary = 0xFFFFFFFEu;
constexpr bool is_link(std::uint32_t link) {
    return link < boundary;
}
// A frontier element is a node id, or an untouched root marked with this bit.
inline constexpr std::uint32_t root_tag = 0x80000000u;

enum NodeFlags : std::uint16_t {
    has_reference = 1,     // the reference error and motion hold an exact evaluation
    no_split = 2,          // a root that must not refine, or a split whose new points fell outside
    queued_refine = 4,     // on the refine stack
    queued_closure = 8,    // on the closure stack
    queued_merge = 16,     // on its level's merge list
    merge_set = 32,        // chosen to merge in this round of its level
    refused = 64,          // its last split was refused by a pool
    queued_untouch = 128,  // level 0: may be plain at the end of the update
    blocked = 256,         // with no_split: balance needs a coarser neighbour that may not split
    within_cell = 512,     // children: its corners lie in its list's cell (RootTriangle's twin)
    mesh_no_split = 1024,  // roots, with no_split: the mesh's state keeps it from refining
};

enum class SplitKind { criterion, forced, closure };

struct Node {
    std::array<std::uint32_t, 3> v;    // output vertices; edge e runs v[e] -> v[(e+1)%3]
    std::array<std::uint32_t, 3> nbr;  // see above
    // This side's output vertex at edge e's midpoint, while the midpoint exists (this node or
    // its neighbour across e is split).
    std::array<std::uint32_t, 3> mid;
    std::array<std::uint32_t, 4> tri;  // emitted triangle slots
    lattice::Embedding centroid;       // children only (a root's is in the mesh)
    std::uint32_t root;                // the tree's root
    std::uint32_t parent;              // none at level 0
    std::uint32_t children;            // first of four consecutive nodes, none for a leaf
    std::uint32_t next_merge;          // link of the per-level merge lists
    float spread;                      // children only
    // Children only (a root's are in the root arrays): the criterion at its last exact
    // evaluation, and its list's motion sum then.
    float reference_error;
    double reference_motion;
    std::array<std::uint8_t, 3> nbr_edge;
    std::uint8_t level;
    std::uint8_t tri_count;
    std::uint8_t waits;  // children only: updates its decision was left for the budget
    std::uint16_t flags;
};
// 112 bytes: the small fields fill the 8 after reference_motion (a node is what a refining
// instance pays per split, four per split plus one per touched root).
static_assert(sizeof(Node) <= 112);

// A decision the sweep could not make from the bounds, or a split it found necessary.
struct Candidate {
    std::uint32_t element;  // node id or root_tag | root
    float key;              // how far past its limit it is, or could be
};

struct RefineState {
    RefineState(const RefineMesh& mesh, const RefineOptions& options);

    const RefineMesh* mesh;
    const lattice::Lattice* lattice;
    lattice::LatticeDims dims;
    RefineOptions options;
    RefineSettings settings;
    float threshold = 0.0f;        // split above (model units)
    float merge_threshold = 0.0f;  // merge at or below
    bool affine_rest = false;      // parameters of new points in closed form
    bool bounded = false;          // decisions from the bounds where they suffice
    std::uint32_t root_count = 0;

    // Per root.
    Vector<std::uint32_t> root_node;  // none while untouched
    Vector<float> root_reference_error;
    Vector<double> root_reference_motion;
    Vector<std::uint16_t> root_flags;  // has_reference, no_split, blocked, refused
    Vector<std::uint8_t> root_waits;

    // Nodes: touched roots in [0, touched_capacity), then blocks of four children.
    Vector<Node> nodes;
    std::uint32_t touched_capacity = 0;
    Stack free_touched, free_blocks;
    std::uint32_t live_nodes = 0;
    std::array<std::uint32_t, max_refine_depth + 1> split_counts{};  // split nodes per level

    // Geometric (welded) vertices: [0, welded) the mesh's, then added midpoints.
    std::uint32_t welded = 0;
    Vector<glm::vec3> added_rest;
    Vector<lattice::Embedding> added_embedding;
    Stack free_geo;
    Vector<glm::vec3> deformed;   // per geometric vertex, cached until its cell moves
    Vector<std::uint32_t> stamp;  // frame of deformed (0: never)

    Emitter out;
    FrameBounds bounds;
    Vector<std::uint32_t> list_splits;  // split nodes whose root is in the list
    Vector<std::uint8_t> list_pending;  // decisions left in the list: look again

    // Per update.
    Vector<Candidate> straddlers, split_candidates;
    Stack walk, refine_stack, closure_stack, merge_round, prune_list, untouch_stack;
    std::array<std::uint32_t, max_refine_depth + 1> merge_heads{};
    std::uint32_t evaluations_left = 0;
    bool budget_hit = false;

    RefineStats stats;
    RefineCapacity capacity;
    std::uint32_t frame = 0;
    std::span<const glm::vec3> control_points;

    // ---- geometry (forest.cpp) ----
    std::uint32_t vertex_geo(std::uint32_t v) const {
        return v < out.base_vertices() ? mesh->welded_ids()[v] : out.added_geo(v);
    }
    const glm::vec3& geo_rest(std::uint32_t g) const {
        return g < welded ? mesh->welded_rest()[g] : added_rest[g - welded];
    }
    const lattice::Embedding& geo_embedding(std::uint32_t g) const {
        return g < welded ? mesh->welded_embeddings()[g] : added_embedding[g - welded];
    }
    const RefineVertex& vertex(std::uint32_t v) const {
        return v < out.base_vertices() ? mesh->corners()[v] : out.added(v);
    }
    const glm::vec3& rest_of(std::uint32_t v) const { return geo_rest(vertex_geo(v)); }
    const lattice::Embedding& embedding_of(std::uint32_t v) const {
        return geo_embedding(vertex_geo(v));
    }
    // A new output vertex at the midpoint of output vertices a and b, geometric vertex g.
    std::uint32_t add_midpoint(std::uint32_t a, std::uint32_t b, std::uint32_t g);
    bool parameterise(const glm::dvec3& x, std::span<const lattice::Embedding> points,
                      lattice::Embedding& out_embedding);

    // ---- the forest (forest.cpp) ----
    // The node across edge e (level 0: the neighbouring root's node, none while untouched),
    // none (coarser, or untouched) or boundary.
    std::uint32_t across(const Node& n, int e) const {
        const std::uint32_t link = n.nbr[e];
        if (n.level == 0 && is_link(link)) return root_node[link];
        return link;
    }
    bool split_node(std::uint32_t id) const { return is_link(id) && nodes[id].children != none; }
    bool has_mid(const Node& n, int e) const { return split_node(across(n, e)); }
    int mid_count(const Node& n) const { return has_mid(n, 0) + has_mid(n, 1) + has_mid(n, 2); }
    bool children_are_leaves(const Node& n) const;
    std::uint32_t list_of(const Node& n) const { return mesh->roots()[n.root].list; }

    std::uint32_t touch(std::uint32_t root);  // the root's node, made if needed; none: pool full
    void push_untouch(std::uint32_t id);      // a level-0 node that may have become plain
    void untouch_plain();                     // frees the level-0 leaves without midpoints
    void emit(std::uint32_t id);
    void emit_leaf_neighbours(const Node& n);
    bool split(std::uint32_t id, SplitKind kind);
    bool can_merge(std::uint32_t id) const;
    int staying_split_neighbours(std::uint32_t id) const;
    void merge(std::uint32_t id);
    void merge_level(std::uint32_t level);
    void push_refine(std::uint32_t id);
    void push_closure(std::uint32_t id);
    void push_merge(std::uint32_t id);
    void initialise();
    void reset_forest();
    void forget();
    bool merging_all = false;  // reset_forest(): every split merges, whatever the criterion

    // ---- the criterion (criterion.cpp) ----
    // Where the element's criterion lies this update, from the bounds alone.
    struct Interval {
        float low = 0.0f;
        float high = std::numeric_limits<float>::infinity();
    };
    Interval interval(std::uint32_t element) const;
    float evaluate(std::uint32_t element);  // Eq. 1, and the element's new reference
    // Whether the criterion exceeds `limit`: 1 yes, 0 no, -1 undecided (the bounds do not
    // tell and the evaluation budget is spent; the element's list is marked pending).
    int above(std::uint32_t element, float limit);
    glm::vec3 deformed_geo(std::uint32_t g, bool cached);
    std::uint32_t element_list(std::uint32_t element) const;
    std::uint32_t element_level(std::uint32_t element) const;
    std::uint8_t& element_waits(std::uint32_t element);

    // ---- one update (refine_instance.cpp) ----
    Status update(std::span<const glm::vec3> points);
    void sweep(std::uint32_t list);
    void consider_leaf(std::uint32_t element);
    void consider_split_node(std::uint32_t id);
    void decide_straddlers();
    void apply_merges();
    void apply_splits();
    void apply_settings();
    std::size_t bytes() const;
};

}  // namespace latticeskin::refine::detail
