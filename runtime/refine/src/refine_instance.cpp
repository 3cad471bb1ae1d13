#include "latticeskin/refine/refine_instance.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>

#include "cell_bounds.h"
#include "latticeskin/lattice/embed.h"
#include "latticeskin/lattice/evaluate.h"

namespace latticeskin::refine {

const char* to_string(BoundaryPolicy policy) {
    switch (policy) {
        case BoundaryPolicy::split: return "split";
        case BoundaryPolicy::resubdivide: return "resubdivide";
    }
    return "unknown";
}

namespace detail {

namespace {

constexpr std::uint32_t none = 0xFFFFFFFFu;
// A neighbour link across a mesh boundary (or an edge that must never carry a midpoint).
constexpr std::uint32_t boundary = 0xFFFFFFFEu;
constexpr bool is_node(std::uint32_t link) {
    return link < boundary;
}

enum NodeFlags : std::uint8_t {
    queued_refine = 1,
    queued_closure = 2,
    queued_merge = 4,
    no_split = 8,        // a root that must not refine, or a split whose new points fell outside
    merge_set = 16,      // chosen to merge in this round of its level
    has_reference = 32,  // reference_error and reference_motion hold an exact evaluation
    exact_now = 64,      // err_low == err_high: Eq. 1 was evaluated in this frame
};

enum class SplitKind { criterion, forced, closure };

struct Node {
    std::array<std::uint32_t, 3> v;    // output vertices; edge e runs v[e] -> v[(e+1)%3]
    std::array<std::uint32_t, 3> nbr;  // same-level node across edge e, none (coarser), boundary
    // This side's output vertex at edge e's midpoint, while the midpoint exists (this node or
    // its neighbour across e is split).
    std::array<std::uint32_t, 3> mid;
    std::array<std::uint32_t, 4> tri;  // emitted triangle slots
    lattice::Embedding centroid;
    std::uint32_t parent;
    std::uint32_t children;  // first of four consecutive nodes, none for a leaf
    std::uint32_t list;      // cell list (a cell, or the large list), none when not listed
    std::uint32_t list_prev, list_next;
    std::uint32_t next_merge;  // link of the per-level merge candidate lists
    std::uint32_t err_frame;   // frame of err_low and err_high
    float err_low, err_high;   // the criterion lies in [err_low, err_high] this frame
    float spread;
    // The criterion at its last exact evaluation, and its list's accumulated motion bound then.
    float reference_error;
    double reference_motion;
    std::array<std::uint8_t, 3> nbr_edge;
    std::uint8_t level;
    std::uint8_t tri_count;
    std::uint8_t flags;
};

// A preallocated stack of ids.
struct Stack {
    std::vector<std::uint32_t> items;
    std::uint32_t size = 0;

    void reserve(std::size_t capacity) { items.assign(capacity, none); }
    bool empty() const { return size == 0; }
    void push(std::uint32_t id) {
        assert(size < items.size());
        items[size++] = id;
    }
    std::uint32_t pop() { return items[--size]; }
    std::size_t bytes() const { return items.capacity() * sizeof(std::uint32_t); }
};

glm::dvec3 global_parameter(const lattice::LatticeDims& dims, const lattice::Embedding& e) {
    return glm::dvec3(dims.cell_coords(e.cell)) + glm::dvec3(e.stu);
}

template <class T>
std::size_t bytes_of(const std::vector<T>& v) {
    return v.capacity() * sizeof(T);
}

}  // namespace

struct RefineState {
    const RefineMesh* mesh = nullptr;
    const lattice::Lattice* lattice = nullptr;
    lattice::LatticeDims dims;
    RefineOptions options;
    float threshold = 0.0f;        // split above
    float merge_threshold = 0.0f;  // merge below
    bool affine_rest = false;      // parameters of new points in closed form
    bool bounded = false;          // decisions from the cell and motion bounds where they suffice
    std::uint32_t root_count = 0;
    std::uint32_t large_list = 0;  // index of the list of nodes wider than a cell

    std::vector<Node> nodes;  // roots, then blocks of four children
    Stack free_blocks;
    std::array<std::uint32_t, max_refine_depth + 1> level_counts{};

    std::vector<RefineVertex> vertices;
    std::vector<std::uint32_t> vertex_geo;  // per output vertex: its geometric vertex
    Stack free_vertices;
    std::uint32_t vertex_extent = 0;
    std::uint32_t live_vertices = 0;

    std::vector<glm::vec3> geo_rest;
    std::vector<lattice::Embedding> geo_embedding;
    std::vector<glm::vec3> geo_deformed;
    std::vector<std::uint32_t> geo_stamp;  // frame of geo_deformed (0: never)
    Stack free_geo;

    std::vector<std::uint32_t> indices;
    std::vector<std::uint32_t> triangle_owner;  // node * 4 + slot within the node
    std::uint32_t triangle_count = 0;

    std::vector<std::uint32_t> list_head;
    std::vector<std::uint32_t> list_splits;  // split nodes in the list
    std::vector<float> list_spread;          // at least the largest spread in the list
    // Sum over frames of the motion bound (K of the frame's displacement, over the list's
    // neighbourhood): a node's criterion changed by at most (now - then) * spread / 6.
    std::vector<double> list_motion;
    std::vector<std::uint8_t> list_pending;  // refinement the budget refused: look again

    std::vector<glm::vec3> previous, displacement;
    bool has_previous = false;
    std::vector<std::uint8_t> point_moved, window_a, window_b;
    std::vector<std::uint8_t> cell_moved, near_moved, cell_scratch;
    std::vector<std::uint32_t> last_moved;  // per cell: frame its control points last changed
    CellBounds bounds;                      // of the control points: bounds the criterion
    CellBounds motion_bounds;               // of the last frame's displacement: bounds its change
    // Per list (the large list last), a bound on the control points' K over its neighbourhood:
    // exact (bounds) every exact_bound_period moving frames, and in between the last exact
    // value plus every displacement's K since (K is a seminorm), which halves the passes.
    std::vector<float> curvature_bound;
    std::uint32_t frames_since_exact_bound = 0;
    static constexpr std::uint32_t exact_bound_period = 8;

    Stack refine_stack, closure_stack, merge_round, prune_list;
    std::array<std::uint32_t, max_refine_depth + 1> merge_heads{};

    std::vector<std::uint64_t> vertex_dirty, triangle_dirty;  // one bit per block
    std::vector<IndexRange> vertex_ranges, index_ranges;
    std::uint32_t vertex_range_count = 0, index_range_count = 0;

    RefineStats stats;
    RefineCapacity capacity;
    std::uint32_t frame = 0;
    std::span<const glm::vec3> control_points;
    bool budget_hit = false;

    explicit RefineState(const lattice::LatticeDims& d) : dims(d), bounds(d), motion_bounds(d) {}

    // ---- pools ----

    void mark_vertex(std::uint32_t v) {
        vertex_dirty[v / (64 * dirty_block_size)] |= std::uint64_t(1)
                                                     << ((v / dirty_block_size) % 64);
    }
    void mark_triangle(std::uint32_t t) {
        triangle_dirty[t / (64 * dirty_block_size)] |= std::uint64_t(1)
                                                       << ((t / dirty_block_size) % 64);
    }

    std::uint32_t alloc_geo(const glm::vec3& rest, const lattice::Embedding& e) {
        const std::uint32_t g = free_geo.pop();
        geo_rest[g] = rest;
        geo_embedding[g] = e;
        geo_stamp[g] = 0;
        return g;
    }

    std::uint32_t alloc_vertex(const RefineVertex& vertex, std::uint32_t geo) {
        const std::uint32_t v = free_vertices.pop();
        vertices[v] = vertex;
        vertex_geo[v] = geo;
        vertex_extent = std::max(vertex_extent, v + 1);
        ++live_vertices;
        mark_vertex(v);
        return v;
    }

    void free_vertex(std::uint32_t v) {
        free_vertices.push(v);
        --live_vertices;
    }

    // The output vertex at geometric midpoint g of the edge between output vertices a and b:
    // attributes interpolated from that side's corners.
    RefineVertex midpoint_vertex(std::uint32_t a, std::uint32_t b, std::uint32_t g) const {
        const RefineVertex &va = vertices[a], &vb = vertices[b];
        glm::vec3 normal = va.rest_normal + vb.rest_normal;
        const float length = glm::length(normal);
        normal = length > 1e-6f ? normal / length : va.rest_normal;
        return make_refine_vertex(*lattice, geo_embedding[g], geo_rest[g], normal,
                                  0.5f * (va.uv + vb.uv));
    }

    const glm::vec3& rest_of(std::uint32_t v) const { return geo_rest[vertex_geo[v]]; }
    const lattice::Embedding& embedding_of(std::uint32_t v) const {
        return geo_embedding[vertex_geo[v]];
    }

    // Parameterises a new point x, the mean of `points` (an edge's ends, or a triangle's
    // corners), once, when it is created. In an affine rest lattice the rest position is an
    // affine function of the global parameters (cell + (s,t,u)), so x's parameters are the mean
    // of theirs. Otherwise Newton, warm-started from them (§5): their mean when they share a
    // cell, else the first point's cell and parameters. False when x falls outside.
    bool parameterise(const glm::dvec3& x, std::span<const lattice::Embedding> points,
                      lattice::Embedding& out) {
        ++stats.embedded_points;
        if (affine_rest) {
            glm::dvec3 p(0.0);
            for (const lattice::Embedding& e : points)
                p += global_parameter(dims, e) / double(points.size());
            const glm::dvec3 cells(dims.cells());
            const glm::dvec3 cell = glm::clamp(glm::floor(p), glm::dvec3(0.0), cells - 1.0);
            out.cell = dims.cell_index(glm::uvec3(cell));
            out.stu = glm::vec3(glm::clamp(p - cell, 0.0, 1.0));
            return true;
        }
        lattice::EmbeddingD guess{points[0].cell, glm::dvec3(points[0].stu)};
        glm::dvec3 sum(0.0);
        bool shared = true;
        for (const lattice::Embedding& e : points) {
            shared = shared && e.cell == guess.cell;
            sum += glm::dvec3(e.stu);
        }
        if (shared) guess.stu = sum / double(points.size());
        const lattice::EmbedResult result = lattice::embed_point_from(*lattice, x, guess);
        if (result.outcome != lattice::EmbedOutcome::inside) return false;
        out = lattice::to_float(result.embedding);
        return true;
    }

    // ---- cell lists ----

    std::uint32_t list_for(const Node& n) const {
        const glm::dvec3 pc = global_parameter(dims, n.centroid);
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 d = glm::abs(global_parameter(dims, embedding_of(n.v[k])) - pc);
            if (std::max({d.x, d.y, d.z}) > 1.0) return large_list;
        }
        return n.centroid.cell;
    }

    void list_insert(std::uint32_t id) {
        Node& n = nodes[id];
        n.list = list_for(n);
        n.list_prev = none;
        n.list_next = list_head[n.list];
        if (n.list_next != none) nodes[n.list_next].list_prev = id;
        list_head[n.list] = id;
        list_spread[n.list] = std::max(list_spread[n.list], n.spread);
    }

    void list_remove(std::uint32_t id) {
        Node& n = nodes[id];
        if (n.list == none) return;
        if (n.list_prev != none) {
            nodes[n.list_prev].list_next = n.list_next;
        } else {
            list_head[n.list] = n.list_next;
        }
        if (n.list_next != none) nodes[n.list_next].list_prev = n.list_prev;
        n.list = none;
    }

    // ---- emission ----

    bool split_node(std::uint32_t link) const {
        return is_node(link) && nodes[link].children != none;
    }
    bool has_mid(const Node& n, int e) const { return split_node(n.nbr[e]); }
    int mid_count(const Node& n) const { return has_mid(n, 0) + has_mid(n, 1) + has_mid(n, 2); }

    void release_slot(std::uint32_t slot) {
        const std::uint32_t last = --triangle_count;
        if (slot == last) return;
        for (int k = 0; k < 3; ++k)
            indices[3 * slot + k] = indices[3 * last + k];
        const std::uint32_t owner = triangle_owner[last];
        triangle_owner[slot] = owner;
        nodes[owner / 4].tri[owner % 4] = slot;
        mark_triangle(slot);
    }

    // Hands triangle slots from one node to another (as many as `to` can take), so that a split
    // or a merge rewrites its triangles where they were instead of moving others around.
    void adopt_slots(std::uint32_t from, std::uint32_t to, std::uint8_t most) {
        Node &f = nodes[from], &t = nodes[to];
        while (f.tri_count > 0 && t.tri_count < most) {
            const std::uint32_t slot = f.tri[--f.tri_count];
            triangle_owner[slot] = to * 4 + t.tri_count;
            t.tri[t.tri_count++] = slot;
        }
    }

    void release_triangles(std::uint32_t id) {
        Node& n = nodes[id];
        while (n.tri_count > 0) {
            --n.tri_count;
            release_slot(n.tri[n.tri_count]);
        }
    }

    // A leaf's triangles: itself, or cut by the midpoints its split neighbours put on its edges
    // (§5.1, Fig. 6a and 6c; three midpoints give the midpoint pattern).
    void emit(std::uint32_t id) {
        Node& n = nodes[id];
        assert(n.children == none);
        std::uint32_t m[3];
        int count = 0, missing = 0, single = 0;
        for (int e = 0; e < 3; ++e) {
            m[e] = has_mid(n, e) ? n.mid[e] : none;
            if (m[e] != none) {
                ++count;
                single = e;
            } else {
                missing = e;
            }
        }
        std::uint32_t t[4][3];
        int triangles = 0;
        auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
            t[triangles][0] = a, t[triangles][1] = b, t[triangles][2] = c;
            ++triangles;
        };
        const auto& v = n.v;
        if (count == 0) {
            add(v[0], v[1], v[2]);
        } else if (count == 1) {
            const int e = single;
            add(v[e], m[e], v[(e + 2) % 3]);
            add(m[e], v[(e + 1) % 3], v[(e + 2) % 3]);
        } else if (count == 2) {
            const int f = missing;
            const std::uint32_t a = v[f], b = v[(f + 1) % 3], c = v[(f + 2) % 3];
            const std::uint32_t m1 = m[(f + 1) % 3], m2 = m[(f + 2) % 3];
            add(m1, c, m2);
            // The quadrilateral a, b, m1, m2, cut along its shorter rest diagonal.
            const glm::vec3 d_bm2 = rest_of(b) - rest_of(m2), d_am1 = rest_of(a) - rest_of(m1);
            if (glm::dot(d_bm2, d_bm2) <= glm::dot(d_am1, d_am1)) {
                add(a, b, m2);
                add(b, m1, m2);
            } else {
                add(a, b, m1);
                add(a, m1, m2);
            }
        } else {
            add(v[0], m[0], m[2]);
            add(m[0], v[1], m[1]);
            add(m[2], m[1], v[2]);
            add(m[0], m[1], m[2]);
        }
        while (n.tri_count > triangles) {
            --n.tri_count;
            release_slot(n.tri[n.tri_count]);
        }
        while (n.tri_count < triangles) {
            const std::uint32_t slot = triangle_count++;
            triangle_owner[slot] = id * 4 + n.tri_count;
            n.tri[n.tri_count++] = slot;
            indices[3 * slot] = none;  // forces the write below
        }
        for (int k = 0; k < triangles; ++k) {
            std::uint32_t* out = &indices[3 * n.tri[k]];
            if (out[0] != t[k][0] || out[1] != t[k][1] || out[2] != t[k][2]) {
                out[0] = t[k][0], out[1] = t[k][1], out[2] = t[k][2];
                mark_triangle(n.tri[k]);
            }
        }
    }

    void emit_leaf_neighbours(const Node& n) {
        for (int e = 0; e < 3; ++e) {
            if (is_node(n.nbr[e]) && nodes[n.nbr[e]].children == none) emit(n.nbr[e]);
        }
    }

    // ---- criterion ----

    const glm::vec3& deformed(std::uint32_t g) {
        const lattice::Embedding& e = geo_embedding[g];
        assert(e.inside());
        if (geo_stamp[g] == 0 || geo_stamp[g] < last_moved[e.cell]) {
            geo_deformed[g] = lattice::evaluate_ffd(dims, control_points, e);
            geo_stamp[g] = frame;
            ++stats.deformed_vertices;
        }
        return geo_deformed[g];
    }

    // Whether the criterion of §5.3 exceeds `limit`. Decided, where possible, without Eq. 1:
    // the cell bound caps it (K spread / 6), and since its last exact evaluation it has moved
    // by at most the list's accumulated motion bound times spread / 6 (the criterion is linear
    // in the control points). Only when that interval straddles the limit is Eq. 1 evaluated.
    bool error_above(std::uint32_t id, float limit) {
        Node& n = nodes[id];
        assert(n.list != none);  // every node that can split or merge is listed
        if (n.err_frame != frame) {
            n.err_frame = frame;
            n.flags &= ~exact_now;
            n.err_low = 0.0f;
            n.err_high = std::numeric_limits<float>::infinity();
            if (bounded) {
                n.err_high = curvature_bound[n.list] * n.spread * (1.0f / 6.0f);
                if (n.flags & has_reference) {
                    const float slack = static_cast<float>(
                        (list_motion[n.list] - n.reference_motion) * n.spread / 6.0);
                    n.err_low = std::max(0.0f, n.reference_error - slack);
                    n.err_high = std::min(n.err_high, n.reference_error + slack);
                }
            }
        }
        if (n.err_low > limit || n.err_high <= limit) {
            if (!(n.flags & exact_now)) ++stats.bounded_nodes;
            return n.err_low > limit;
        }
        ++stats.evaluated_nodes;
        const glm::vec3 c = lattice::evaluate_ffd(dims, control_points, n.centroid);
        const glm::vec3 mean = (deformed(vertex_geo[n.v[0]]) + deformed(vertex_geo[n.v[1]]) +
                                deformed(vertex_geo[n.v[2]])) *
                               (1.0f / 3.0f);
        const float err = glm::length(c - mean);
        n.err_low = n.err_high = err;
        n.flags |= exact_now;
        if (bounded) {
            n.reference_error = err;
            n.reference_motion = list_motion[n.list];
            n.flags |= has_reference;
        }
        return err > limit;
    }

    // ---- split and merge ----

    void push_refine(std::uint32_t id) {
        Node& n = nodes[id];
        if (n.flags & queued_refine) return;
        n.flags |= queued_refine;
        refine_stack.push(id);
    }

    void push_closure(std::uint32_t id) {
        Node& n = nodes[id];
        if (n.flags & queued_closure) return;
        n.flags |= queued_closure;
        closure_stack.push(id);
    }

    void push_merge(std::uint32_t id) {
        Node& n = nodes[id];
        if ((n.flags & queued_merge) || n.children == none) return;
        n.flags |= queued_merge;
        n.next_merge = merge_heads[n.level];
        merge_heads[n.level] = id;
    }

    void init_node(std::uint32_t id, std::uint32_t parent, std::uint8_t level,
                   const std::array<std::uint32_t, 3>& v, const lattice::Embedding& centroid) {
        Node& n = nodes[id];
        n.v = v;
        n.nbr = {none, none, none};
        n.mid = {none, none, none};
        n.centroid = centroid;
        n.parent = parent;
        n.children = none;
        n.list = none;
        n.list_prev = n.list_next = none;
        n.next_merge = none;
        n.err_frame = 0;
        n.err_low = n.err_high = 0.0f;
        n.reference_error = 0.0f;
        n.reference_motion = 0.0;
        n.nbr_edge = {0, 0, 0};
        n.level = level;
        n.tri_count = 0;
        n.flags = 0;
        n.spread = 0.0f;
    }

    // sum |p_i - mean|^2 of the node's vertex parameters (its vertices must be inside).
    float spread_of(const Node& n) const {
        glm::dvec3 p[3], mean(0.0);
        for (int k = 0; k < 3; ++k) {
            p[k] = global_parameter(dims, embedding_of(n.v[k]));
            mean += p[k] / 3.0;
        }
        double spread = 0.0;
        for (const glm::dvec3& q : p)
            spread += glm::dot(q - mean, q - mean);
        return static_cast<float>(spread);
    }

    void link(std::uint32_t a, int ea, std::uint32_t b, int eb) {
        nodes[a].nbr[ea] = b;
        nodes[a].nbr_edge[ea] = static_cast<std::uint8_t>(eb);
        nodes[b].nbr[eb] = a;
        nodes[b].nbr_edge[eb] = static_cast<std::uint8_t>(ea);
    }

    static bool same_corners(std::uint32_t a0, std::uint32_t a1, std::uint32_t b0,
                             std::uint32_t b1) {
        return (a0 == b1 && a1 == b0) || (a0 == b0 && a1 == b1);
    }

    // Midpoint subdivision of leaf `id` (Fig. 5), after splitting coarser neighbours first so
    // that neighbours stay within one level. False when refused: the node may not refine (flag,
    // depth), a forced neighbour was refused, the budget is spent (budget_hit), or a new point
    // would fall outside the lattice (the node is then flagged for good).
    bool split(std::uint32_t id, SplitKind kind) {
        if (nodes[id].children != none) return true;
        if ((nodes[id].flags & no_split) || nodes[id].level >= options.max_depth) return false;
        for (int e = 0; e < 3; ++e) {
            if (nodes[id].nbr[e] != none) continue;
            // The region across is a coarser leaf: the parent's neighbour.
            const std::uint32_t coarser = nodes[nodes[id].parent].nbr[e];
            assert(is_node(coarser));
            if (!split(coarser, SplitKind::forced)) return false;
            assert(nodes[id].nbr[e] != none);
        }
        Node& n = nodes[id];
        int split_neighbours = 0, boundaries = 0;
        for (int e = 0; e < 3; ++e) {
            if (n.nbr[e] == boundary) {
                ++boundaries;
            } else if (split_node(n.nbr[e])) {
                ++split_neighbours;
            }
        }
        // The leaf's 1 + split_neighbours triangles become four; each unsplit neighbour gains a
        // midpoint, hence a triangle.
        const std::uint32_t added = 6 - 2 * split_neighbours - boundaries;
        if (triangle_count + added > capacity.triangles || free_blocks.empty() ||
            free_geo.size < 3 || free_vertices.size < 6) {
            ++stats.refused_budget;
            budget_hit = true;
            return false;
        }

        // Every new point is embedded before anything changes, so a refusal leaves no trace.
        glm::vec3 x[6];
        lattice::Embedding ex[6];
        bool fresh[3];
        for (int k = 0; k < 3; ++k) {
            x[k] = rest_of(n.v[k]);
            ex[k] = embedding_of(n.v[k]);
        }
        for (int e = 0; e < 3; ++e) {
            fresh[e] = !has_mid(n, e);
            if (!fresh[e]) {
                x[3 + e] = rest_of(n.mid[e]);
                ex[3 + e] = embedding_of(n.mid[e]);
                continue;
            }
            const int a = e, b = (e + 1) % 3;
            const glm::dvec3 midpoint = 0.5 * (glm::dvec3(x[a]) + glm::dvec3(x[b]));
            x[3 + e] = glm::vec3(midpoint);
            const lattice::Embedding ends[2] = {ex[a], ex[b]};
            if (!parameterise(glm::dvec3(x[3 + e]), ends, ex[3 + e])) {
                n.flags |= no_split;
                ++stats.refused_embedding;
                return false;
            }
        }
        // Children (Fig. 5): the corner children 0, 1, 2 at v[0], v[1], v[2], the centre child 3.
        // Point indices: 0..2 the node's vertices, 3 + e the midpoint of edge e.
        static constexpr int child_points[4][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}};
        lattice::Embedding centroids[4];
        for (int c = 0; c < 4; ++c) {
            glm::dvec3 centroid(0.0);
            lattice::Embedding around[3];
            for (int k = 0; k < 3; ++k) {
                centroid += glm::dvec3(x[child_points[c][k]]) / 3.0;
                around[k] = ex[child_points[c][k]];
            }
            if (!parameterise(centroid, around, centroids[c])) {
                n.flags |= no_split;
                ++stats.refused_embedding;
                return false;
            }
        }

        for (int e = 0; e < 3; ++e) {
            if (!fresh[e]) continue;
            const std::uint32_t g = alloc_geo(x[3 + e], ex[3 + e]);
            const std::uint32_t a = n.v[e], b = n.v[(e + 1) % 3];
            const std::uint32_t mine = alloc_vertex(midpoint_vertex(a, b, g), g);
            n.mid[e] = mine;
            if (!is_node(n.nbr[e])) continue;
            // The neighbour's side: the same vertex unless the edge is a seam.
            Node& other = nodes[n.nbr[e]];
            const int oe = n.nbr_edge[e];
            const std::uint32_t oa = other.v[oe], ob = other.v[(oe + 1) % 3];
            other.mid[oe] =
                same_corners(a, b, oa, ob) ? mine : alloc_vertex(midpoint_vertex(oa, ob, g), g);
        }
        const std::uint32_t base = root_count + 4 * free_blocks.pop();
        const std::uint32_t point_vertex[6] = {n.v[0],   n.v[1],   n.v[2],
                                               n.mid[0], n.mid[1], n.mid[2]};
        const std::uint8_t level = static_cast<std::uint8_t>(n.level + 1);
        for (int c = 0; c < 4; ++c) {
            init_node(base + c, id, level,
                      {point_vertex[child_points[c][0]], point_vertex[child_points[c][1]],
                       point_vertex[child_points[c][2]]},
                      centroids[c]);
            nodes[base + c].spread = spread_of(nodes[base + c]);
        }
        // Inner edges: corner child c's edge (c+1)%3 faces the centre child's edge (c+2)%3.
        for (int c = 0; c < 3; ++c)
            link(base + c, (c + 1) % 3, base + 3, (c + 2) % 3);
        // Outer edges: edge e's first half (from v[e]) is child e's edge e, its second half
        // child (e+1)%3's edge e.
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t first = base + e, second = base + (e + 1) % 3;
            if (n.nbr[e] == boundary) {
                nodes[first].nbr[e] = nodes[second].nbr[e] = boundary;
            } else if (split_node(n.nbr[e])) {
                const Node& other = nodes[n.nbr[e]];
                const int oe = n.nbr_edge[e];
                const std::uint32_t other_first = other.children + oe;
                const std::uint32_t other_second = other.children + (oe + 1) % 3;
                // Match halves by their common end (either orientation of the neighbour).
                const bool opposite = vertex_geo[other.v[oe]] != vertex_geo[n.v[e]];
                link(first, e, opposite ? other_second : other_first, oe);
                link(second, e, opposite ? other_first : other_second, oe);
            }
        }
        n.children = base;
        level_counts[level] += 4;
        ++list_splits[n.list];
        // Nodes at the maximum depth never split, so nothing needs deciding about them: they
        // join no list and no queue.
        const bool decidable = level < options.max_depth;
        for (int c = 0; c < 4 && decidable; ++c)
            list_insert(base + c);

        for (int c = 0; c < 4; ++c)
            adopt_slots(id, base + c, 1);
        for (int c = 0; c < 4; ++c)
            emit(base + c);
        emit_leaf_neighbours(n);

        for (int c = 0; c < 4 && decidable; ++c)
            push_refine(base + c);
        if (options.boundary == BoundaryPolicy::resubdivide) {
            for (int e = 0; e < 3; ++e) {
                const std::uint32_t other = n.nbr[e];
                if (is_node(other) && nodes[other].children == none && mid_count(nodes[other]) >= 2)
                    push_closure(other);
            }
        }
        ++stats.splits;
        if (kind == SplitKind::forced) ++stats.forced_splits;
        if (kind == SplitKind::closure) ++stats.closure_splits;
        return true;
    }

    // Whether merging `id` keeps neighbours within one level: its children are leaves, and so
    // are its neighbours' children along its edges (else they would be two levels finer).
    bool can_merge(std::uint32_t id) const {
        const Node& n = nodes[id];
        if (n.children == none || !children_are_leaves(n)) return false;
        for (int e = 0; e < 3; ++e) {
            if (!split_node(n.nbr[e])) continue;
            const Node& other = nodes[n.nbr[e]];
            const int oe = n.nbr_edge[e];
            if (nodes[other.children + oe].children != none ||
                nodes[other.children + (oe + 1) % 3].children != none)
                return false;
        }
        return true;
    }

    // Split neighbours that are not merging in this round: the midpoints `id` keeps if it merges.
    int staying_split_neighbours(std::uint32_t id) const {
        const Node& n = nodes[id];
        int count = 0;
        for (int e = 0; e < 3; ++e) {
            if (split_node(n.nbr[e]) && !(nodes[n.nbr[e]].flags & merge_set)) ++count;
        }
        return count;
    }

    // One round of merges at one level: the candidates that pass the criterion and balance,
    // and, for resubdivide, without those that would keep two or more midpoints (they would be
    // split again at once); dropping one can disqualify its neighbours, so this runs to a fixed
    // point (neighbours merging together lift each other's midpoints: a band of split
    // triangles merges as a whole).
    void merge_level(std::uint32_t level) {
        merge_round.size = 0;
        while (merge_heads[level] != none) {
            const std::uint32_t id = merge_heads[level];
            merge_heads[level] = nodes[id].next_merge;
            nodes[id].flags &= ~queued_merge;
            if (nodes[id].children == none || !can_merge(id) || error_above(id, merge_threshold))
                continue;
            nodes[id].flags |= merge_set;
            merge_round.push(id);
        }
        if (options.boundary == BoundaryPolicy::resubdivide) {
            // Each drop re-examines its neighbours in the set: at most three entries per drop.
            auto prune = [&](std::uint32_t id) {
                if (!(nodes[id].flags & merge_set) || staying_split_neighbours(id) < 2) return;
                nodes[id].flags &= ~merge_set;
                for (int e = 0; e < 3; ++e) {
                    const std::uint32_t other = nodes[id].nbr[e];
                    if (is_node(other) && (nodes[other].flags & merge_set)) prune_list.push(other);
                }
            };
            prune_list.size = 0;
            for (std::uint32_t i = 0; i < merge_round.size; ++i)
                prune(merge_round.items[i]);
            while (!prune_list.empty())
                prune(prune_list.pop());
        }
        for (std::uint32_t i = 0; i < merge_round.size; ++i) {
            const std::uint32_t id = merge_round.items[i];
            if (!(nodes[id].flags & merge_set)) continue;
            nodes[id].flags &= ~merge_set;
            merge(id);
        }
    }

    void merge(std::uint32_t id) {
        Node& n = nodes[id];
        const std::uint32_t base = n.children;
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t other_id = n.nbr[e];
            if (split_node(other_id)) {
                // The midpoint stays (the neighbour uses it); its children lose their partners.
                const Node& other = nodes[other_id];
                const int oe = n.nbr_edge[e];
                nodes[other.children + oe].nbr[oe] = none;
                nodes[other.children + (oe + 1) % 3].nbr[oe] = none;
                continue;
            }
            const std::uint32_t mine = n.mid[e];
            const std::uint32_t g = vertex_geo[mine];
            if (is_node(other_id)) {
                Node& other = nodes[other_id];
                const int oe = n.nbr_edge[e];
                if (other.mid[oe] != mine) free_vertex(other.mid[oe]);
                other.mid[oe] = none;
            }
            free_vertex(mine);
            free_geo.push(g);
            n.mid[e] = none;
        }
        for (int c = 0; c < 4; ++c) {
            adopt_slots(base + c, id, 4);
            release_triangles(base + c);
            list_remove(base + c);
            nodes[base + c].flags = 0;
        }
        free_blocks.push((base - root_count) / 4);
        n.children = none;
        level_counts[n.level + 1] -= 4;
        --list_splits[n.list];
        emit(id);
        emit_leaf_neighbours(n);
        ++stats.merges;

        // Merges this one may have unblocked: the parent (all its children may be leaves now)
        // and the parent's neighbours (whose neighbour's children may all be leaves now), and,
        // for resubdivide, this node's split neighbours (one midpoint fewer; queued for the
        // next round of this level unless they merge in this one).
        if (n.parent != none) {
            push_merge(n.parent);
            for (int e = 0; e < 3; ++e) {
                if (split_node(nodes[n.parent].nbr[e])) push_merge(nodes[n.parent].nbr[e]);
            }
        }
        if (options.boundary == BoundaryPolicy::resubdivide) {
            for (int e = 0; e < 3; ++e) {
                const std::uint32_t other = n.nbr[e];
                if (split_node(other) && !(nodes[other].flags & merge_set)) push_merge(other);
            }
        }
    }

    // ---- per frame ----

    bool children_are_leaves(const Node& n) const {
        for (int c = 0; c < 4; ++c) {
            if (nodes[n.children + c].children != none) return false;
        }
        return true;
    }

    // Decides the list's frontier: leaves that may still split, and split nodes whose children
    // are all leaves (only those may merge; a deeper one is queued when its children merge).
    void visit(std::uint32_t list) {
        ++stats.visited_lists;
        if (bounded && list_splits[list] == 0) {
            // Only refinement is in question: skip when no node of the list can fail.
            if (curvature_bound[list] * list_spread[list] * (1.0f / 6.0f) <= threshold) return;
        }
        float spread = 0.0f;
        for (std::uint32_t id = list_head[list]; id != none; id = nodes[id].list_next) {
            const Node& n = nodes[id];
            spread = std::max(spread, n.spread);
            if (n.children == none) {
                if ((n.flags & no_split) || n.level >= options.max_depth) continue;
                if (error_above(id, threshold)) push_refine(id);
            } else if (children_are_leaves(n) && !error_above(id, merge_threshold)) {
                push_merge(id);
            }
        }
        list_spread[list] = spread;
    }

    // cell_moved[c] = whether any point of cell c's 4x4x4 block moved: windows of four along x,
    // then y, then z.
    void moved_cells() {
        const std::uint32_t nx = dims.nx, ny = dims.ny, nz = dims.nz;
        const std::uint32_t cx = nx - 3, cy = ny - 3, cz = nz - 3;
        for (std::uint32_t k = 0; k < nz; ++k) {
            for (std::uint32_t j = 0; j < ny; ++j) {
                for (std::uint32_t i = 0; i < cx; ++i) {
                    const std::size_t p = dims.point_index(i, j, k);
                    window_a[i + cx * (j + ny * k)] = point_moved[p] | point_moved[p + 1] |
                                                      point_moved[p + 2] | point_moved[p + 3];
                }
            }
        }
        for (std::uint32_t k = 0; k < nz; ++k) {
            for (std::uint32_t j = 0; j < cy; ++j) {
                for (std::uint32_t i = 0; i < cx; ++i) {
                    const std::size_t q = i + cx * (j + ny * k);
                    window_b[i + cx * (j + cy * k)] = window_a[q] | window_a[q + cx] |
                                                      window_a[q + 2 * cx] | window_a[q + 3 * cx];
                }
            }
        }
        const std::size_t layer = std::size_t(cx) * cy;
        for (std::uint32_t k = 0; k < cz; ++k) {
            for (std::size_t ij = 0; ij < layer; ++ij) {
                const std::size_t q = ij + layer * k;
                cell_moved[q] = window_b[q] | window_b[q + layer] | window_b[q + 2 * layer] |
                                window_b[q + 3 * layer];
            }
        }
    }

    void build_ranges(std::vector<std::uint64_t>& bits, std::uint32_t elements, std::uint32_t unit,
                      std::vector<IndexRange>& out, std::uint32_t& count) {
        count = 0;
        const std::uint32_t blocks = (elements + dirty_block_size - 1) / dirty_block_size;
        for (std::uint32_t b = 0; b < blocks; ++b) {
            if (!(bits[b / 64] >> (b % 64) & 1)) continue;
            const std::uint32_t begin = b * dirty_block_size * unit;
            const std::uint32_t end = std::min((b + 1) * dirty_block_size, elements) * unit;
            if (count > 0 && out[count - 1].end == begin) {
                out[count - 1].end = end;
            } else {
                out[count++] = {begin, end};
            }
        }
        std::fill(bits.begin(), bits.end(), 0);
    }

    Status update(std::span<const glm::vec3> points) {
        if (points.size() != dims.point_count()) {
            return invalid_argument(format("refine update: %zu control points, the lattice has %zu",
                                           points.size(), dims.point_count()));
        }
        // x - x is 0 for a finite x and NaN otherwise: one vectorised sum finds whether any
        // coordinate is not finite, and only then a second loop finds which.
        float non_finite = 0.0f;
        for (const glm::vec3& p : points)
            non_finite += (p.x - p.x) + (p.y - p.y) + (p.z - p.z);
        for (std::size_t i = 0; i < points.size() && non_finite != 0.0f; ++i) {
            const glm::vec3& p = points[i];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
                return invalid_argument(
                    format("refine update: control_points[%zu] (%g, %g, %g) is not finite", i, p.x,
                           p.y, p.z));
            }
        }
        ++frame;
        stats = RefineStats{};
        control_points = points;
        std::size_t moved_points = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const bool moved = points[i] != previous[i];  // NaN before the first update
            point_moved[i] = moved;
            moved_points += moved;
            displacement[i] = points[i] - previous[i];
            previous[i] = points[i];
        }
        const bool any_moved = moved_points > 0;
        // A skinned character moves every point every frame: then every cell moved. On a lattice
        // with a periodic axis the cells' blocks wrap, which moved_cells() and
        // neighbourhood_max() do not model: there any motion counts as moving every cell (the
        // criterion is then evaluated exactly everywhere, as bounds need an affine rest lattice).
        const bool all_moved = moved_points == points.size() || (any_moved && dims.periodic != 0);
        const std::uint32_t cells = dims.cell_count();
        if (any_moved) {
            if (all_moved) {
                std::fill(cell_moved.begin(), cell_moved.end(), std::uint8_t(1));
            } else {
                moved_cells();
            }
            for (std::uint32_t c = 0; c < cells; ++c) {
                if (!cell_moved[c]) continue;
                last_moved[c] = frame;
                ++stats.moved_cells;
            }
            if (bounded) {
                // Before the first update there is no displacement, and no reference yet.
                if (has_previous) {
                    motion_bounds.update(displacement);
                    for (std::uint32_t c = 0; c < cells; ++c)
                        list_motion[c] += motion_bounds.neighbourhood(c);
                    list_motion[large_list] += motion_bounds.global();
                }
                if (!has_previous || ++frames_since_exact_bound == exact_bound_period) {
                    frames_since_exact_bound = 0;
                    bounds.update(points);
                    for (std::uint32_t c = 0; c < cells; ++c)
                        curvature_bound[c] = bounds.neighbourhood(c);
                    curvature_bound[large_list] = bounds.global();
                } else {
                    for (std::uint32_t c = 0; c < cells; ++c)
                        curvature_bound[c] += motion_bounds.neighbourhood(c);
                    curvature_bound[large_list] += motion_bounds.global();
                }
            }
            if (all_moved) {
                std::fill(near_moved.begin(), near_moved.end(), std::uint8_t(1));
            } else {
                neighbourhood_max<std::uint8_t>(dims.cells(), cell_moved, near_moved, cell_scratch);
            }
        }
        has_previous = true;
        // Refinement the budget refused is retried in frames that move (only merges, which
        // need motion, can free the budget; on a still pose a retry would fail again).
        for (std::uint32_t c = 0; c < cells && any_moved; ++c) {
            if (near_moved[c] || list_pending[c]) {
                list_pending[c] = 0;
                visit(c);
            }
        }
        if (any_moved) {
            list_pending[large_list] = 0;
            visit(large_list);
        }

        // Merges, deepest level first: a merge may make its parent mergeable in the same pass.
        // A round's merges may queue more candidates of the same level (resubdivide), hence
        // rounds until none is left.
        for (int level = int(options.max_depth) - 1; level >= 0; --level) {
            while (merge_heads[level] != none)
                merge_level(static_cast<std::uint32_t>(level));
        }
        // Merges freed some queued leaves (their flags were cleared): drop those entries.
        std::uint32_t kept = 0;
        for (std::uint32_t i = 0; i < refine_stack.size; ++i) {
            const std::uint32_t id = refine_stack.items[i];
            if (nodes[id].flags & queued_refine) refine_stack.items[kept++] = id;
        }
        refine_stack.size = kept;

        // Splits, with the resubdivide policy's boundary splits (Fig. 6b, 7) until none is left.
        for (;;) {
            if (!closure_stack.empty()) {
                const std::uint32_t id = closure_stack.pop();
                nodes[id].flags &= ~queued_closure;
                if (nodes[id].children != none || mid_count(nodes[id]) < 2) continue;
                budget_hit = false;
                // A boundary triangle that may not refine is in no list (and is never refused
                // for the budget).
                if (!split(id, SplitKind::closure) && budget_hit && nodes[id].list != none)
                    list_pending[nodes[id].list] = 1;
            } else if (!refine_stack.empty()) {
                const std::uint32_t id = refine_stack.pop();
                nodes[id].flags &= ~queued_refine;
                if (nodes[id].children != none || !error_above(id, threshold)) continue;
                budget_hit = false;
                if (!split(id, SplitKind::criterion) && budget_hit)
                    list_pending[nodes[id].list] = 1;
            } else {
                break;
            }
        }

        build_ranges(vertex_dirty, vertex_extent, 1, vertex_ranges, vertex_range_count);
        build_ranges(triangle_dirty, triangle_count, 3, index_ranges, index_range_count);
        stats.triangles = triangle_count;
        stats.vertices = live_vertices;
        for (std::uint32_t level = 0; level <= max_refine_depth; ++level) {
            if (level_counts[level] > 0) stats.max_level = level;
        }
        return {};
    }

    std::size_t bytes() const {
        const std::size_t vectors =
            bytes_of(nodes) + bytes_of(vertices) + bytes_of(vertex_geo) + bytes_of(geo_rest) +
            bytes_of(geo_embedding) + bytes_of(geo_deformed) + bytes_of(geo_stamp) +
            bytes_of(indices) + bytes_of(triangle_owner) + bytes_of(list_head) +
            bytes_of(list_splits) + bytes_of(list_spread) + bytes_of(list_motion) +
            bytes_of(list_pending) + bytes_of(curvature_bound) + bytes_of(previous) +
            bytes_of(displacement) + bytes_of(point_moved) + bytes_of(window_a) +
            bytes_of(window_b) + bytes_of(cell_moved) + bytes_of(near_moved) +
            bytes_of(cell_scratch) + bytes_of(last_moved) + bytes_of(vertex_dirty) +
            bytes_of(triangle_dirty) + bytes_of(vertex_ranges) + bytes_of(index_ranges);
        const std::size_t stacks = free_blocks.bytes() + free_vertices.bytes() + free_geo.bytes() +
                                   refine_stack.bytes() + closure_stack.bytes() +
                                   merge_round.bytes() + prune_list.bytes();
        return vectors + stacks + bounds.bytes() + motion_bounds.bytes() + sizeof(RefineState);
    }
};

}  // namespace detail

using detail::RefineState;

Status validate(const RefineOptions& options) {
    if (!(options.threshold > 0.0) || !std::isfinite(options.threshold)) {
        return invalid_argument(
            format("refine options: threshold %g must be positive and finite", options.threshold));
    }
    if (!(options.hysteresis > 0.0 && options.hysteresis <= 1.0)) {
        return invalid_argument(
            format("refine options: hysteresis %g must lie in (0, 1]", options.hysteresis));
    }
    if (options.max_depth > max_refine_depth) {
        return invalid_argument(
            format("refine options: max_depth %u exceeds %u", options.max_depth, max_refine_depth));
    }
    return {};
}

Result<RefineInstance> RefineInstance::create(const RefineMesh& mesh,
                                              const RefineOptions& options) {
    LATTICESKIN_RETURN_IF_ERROR(validate(options));
    const std::uint32_t roots = mesh.triangle_count();
    const std::uint64_t budget =
        options.triangle_budget == 0 ? std::uint64_t(roots) * 16 : options.triangle_budget;
    if (budget < roots || budget > max_refine_budget) {
        return invalid_argument(
            format("refine options: triangle budget %llu must lie in [%u, %u] (the mesh's "
                   "triangles, the limit)",
                   static_cast<unsigned long long>(budget), roots, max_refine_budget));
    }

    const lattice::Lattice& lattice = mesh.lattice();
    auto state = std::make_unique<RefineState>(lattice.dims());
    RefineState& s = *state;
    s.mesh = &mesh;
    s.lattice = &lattice;
    s.options = options;
    s.options.triangle_budget = static_cast<std::uint32_t>(budget);
    const double threshold = options.threshold * mesh.diagonal();
    s.threshold = static_cast<float>(threshold);
    s.merge_threshold = static_cast<float>(threshold * options.hysteresis);
    s.affine_rest = mesh.rest_affine();
    s.bounded = mesh.rest_affine() && options.use_bounds;
    s.root_count = roots;
    const std::uint32_t cells = lattice.cell_count();
    s.large_list = cells;

    // Capacities. Every live split turns one leaf into four, so the budget bounds the splits;
    // so does the depth (a refinable root holds (4^d - 1) / 3 splits at most). Each split adds
    // three midpoints at most, each with one output vertex per side where the edge is a seam
    // (only along seam edges of the input: 2^d - 1 midpoints each).
    std::uint64_t refinable = mesh.stats().roots_by_state[0];
    std::uint64_t per_root = 0, per_edge = 0;
    for (std::uint32_t d = 0; d < options.max_depth; ++d) {
        per_root = per_root * 4 + 1;
        per_edge = per_edge * 2 + 1;
    }
    const std::uint64_t splits = std::min((budget - roots) / 3, refinable * per_root);
    const std::uint64_t seam_sides = std::min(3 * splits, mesh.stats().seam_edges * per_edge);
    RefineCapacity& cap = s.capacity;
    cap.triangles = static_cast<std::uint32_t>(budget);
    cap.nodes = static_cast<std::uint32_t>(roots + 4 * splits);
    cap.vertices = static_cast<std::uint32_t>(mesh.corner_count() + 3 * splits + seam_sides);
    cap.geometric_vertices = static_cast<std::uint32_t>(mesh.welded_count() + 3 * splits);

    s.nodes.resize(cap.nodes);
    s.free_blocks.reserve(splits);
    for (std::uint64_t b = splits; b-- > 0;)
        s.free_blocks.push(static_cast<std::uint32_t>(b));

    const std::uint32_t corners = mesh.corner_count();
    s.vertices.resize(cap.vertices);
    s.vertex_geo.resize(cap.vertices);
    std::copy(mesh.corners().begin(), mesh.corners().end(), s.vertices.begin());
    std::copy(mesh.welded_ids().begin(), mesh.welded_ids().end(), s.vertex_geo.begin());
    s.free_vertices.reserve(cap.vertices - corners);
    for (std::uint32_t v = cap.vertices; v-- > corners;)
        s.free_vertices.push(v);
    s.vertex_extent = corners;
    s.live_vertices = corners;

    const std::uint32_t welded = mesh.welded_count();
    s.geo_rest.resize(cap.geometric_vertices);
    s.geo_embedding.resize(cap.geometric_vertices);
    s.geo_deformed.resize(cap.geometric_vertices);
    s.geo_stamp.assign(cap.geometric_vertices, 0);
    std::copy(mesh.welded_rest().begin(), mesh.welded_rest().end(), s.geo_rest.begin());
    std::copy(mesh.welded_embeddings().begin(), mesh.welded_embeddings().end(),
              s.geo_embedding.begin());
    s.free_geo.reserve(cap.geometric_vertices - welded);
    for (std::uint32_t g = cap.geometric_vertices; g-- > welded;)
        s.free_geo.push(g);

    s.indices.assign(std::size_t(3) * cap.triangles, 0);
    s.triangle_owner.assign(cap.triangles, 0);
    s.list_head.assign(cells + 1, detail::none);
    s.list_splits.assign(cells + 1, 0);
    s.list_spread.assign(cells + 1, 0.0f);
    s.list_pending.assign(cells + 1, 0);
    s.list_motion.assign(cells + 1, 0.0);
    s.curvature_bound.assign(cells + 1, 0.0f);

    const lattice::LatticeDims& dims = lattice.dims();
    s.previous.assign(dims.point_count(), glm::vec3(std::numeric_limits<float>::quiet_NaN()));
    s.displacement.assign(dims.point_count(), glm::vec3(0.0f));
    s.point_moved.assign(dims.point_count(), 0);
    s.window_a.assign(std::size_t(dims.nx - 3) * dims.ny * dims.nz, 0);
    s.window_b.assign(std::size_t(dims.nx - 3) * (dims.ny - 3) * dims.nz, 0);
    s.cell_moved.assign(cells, 0);
    s.near_moved.assign(cells, 0);
    s.cell_scratch.assign(cells, 0);
    s.last_moved.assign(cells, 0);
    s.refine_stack.reserve(cap.nodes);
    s.closure_stack.reserve(cap.nodes);
    s.merge_round.reserve(cap.nodes);
    s.prune_list.reserve(3 * std::size_t(cap.nodes));
    s.merge_heads.fill(detail::none);

    const auto block_words = [](std::uint32_t elements) {
        const std::uint32_t blocks = (elements + dirty_block_size - 1) / dirty_block_size;
        return std::size_t(blocks / 64 + 1);
    };
    s.vertex_dirty.assign(block_words(cap.vertices), 0);
    s.triangle_dirty.assign(block_words(cap.triangles), 0);
    s.vertex_ranges.resize(cap.vertices / dirty_block_size / 2 + 2);
    s.index_ranges.resize(cap.triangles / dirty_block_size / 2 + 2);

    // The forest's roots, listed by cell when they may refine; each emits itself.
    const std::span<const RootTriangle> root_data = mesh.roots();
    for (std::uint32_t t = 0; t < roots; ++t) {
        const RootTriangle& r = root_data[t];
        s.init_node(t, detail::none, 0, r.corners, r.centroid);
        detail::Node& n = s.nodes[t];
        n.spread = r.spread;
        for (int e = 0; e < 3; ++e) {
            n.nbr[e] = r.neighbours[e] == no_neighbour ? detail::boundary : r.neighbours[e];
            n.nbr_edge[e] = r.neighbour_edges[e];
        }
        // A neighbour that may not refine never puts a midpoint on this edge (it splits only
        // as a leaf with midpoints, never itself), but its edge may carry ours.
        if (r.state != RootState::refinable) {
            n.flags = detail::no_split;
        } else if (options.max_depth > 0) {
            s.list_insert(t);
        }
        s.triangle_owner[t] = t * 4;
        n.tri[0] = t;
        n.tri_count = 1;
        for (int k = 0; k < 3; ++k)
            s.indices[3 * t + k] = r.corners[k];
    }
    s.triangle_count = roots;
    s.level_counts[0] = roots;
    for (std::uint32_t v = 0; v < corners; ++v)
        s.mark_vertex(v);
    for (std::uint32_t t = 0; t < roots; ++t)
        s.mark_triangle(t);
    cap.bytes = s.bytes();
    return RefineInstance(std::move(state));
}

RefineInstance::RefineInstance(std::unique_ptr<detail::RefineState> state)
    : state_(std::move(state)) {}
RefineInstance::RefineInstance(RefineInstance&&) noexcept = default;
RefineInstance& RefineInstance::operator=(RefineInstance&&) noexcept = default;
RefineInstance::~RefineInstance() = default;

Status RefineInstance::update(std::span<const glm::vec3> control_points) {
    return state_->update(control_points);
}

std::span<const RefineVertex> RefineInstance::vertices() const {
    return {state_->vertices.data(), state_->vertex_extent};
}

std::span<const std::uint32_t> RefineInstance::indices() const {
    return {state_->indices.data(), std::size_t(3) * state_->triangle_count};
}

std::uint32_t RefineInstance::triangle_count() const {
    return state_->triangle_count;
}

std::span<const IndexRange> RefineInstance::dirty_vertex_ranges() const {
    return {state_->vertex_ranges.data(), state_->vertex_range_count};
}

std::span<const IndexRange> RefineInstance::dirty_index_ranges() const {
    return {state_->index_ranges.data(), state_->index_range_count};
}

const RefineStats& RefineInstance::stats() const {
    return state_->stats;
}

const RefineCapacity& RefineInstance::capacity() const {
    return state_->capacity;
}

const RefineOptions& RefineInstance::options() const {
    return state_->options;
}

const RefineMesh& RefineInstance::mesh() const {
    return *state_->mesh;
}

}  // namespace latticeskin::refine
