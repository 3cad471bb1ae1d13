// The forest: touching roots, midpoint subdivision (split, Fig. 5), its reversal (merge), and
// the triangles each leaf emits (§5.1, Fig. 6).
#include <algorithm>
#include <cassert>

#include <glm/geometric.hpp>

#include "latticeskin/lattice/embed.h"
#include "refine_mesh_access.h"
#include "refine_state.h"

namespace latticeskin::refine::detail {

namespace {

bool same_corners(std::uint32_t a0, std::uint32_t a1, std::uint32_t b0, std::uint32_t b1) {
    return (a0 == b1 && a1 == b0) || (a0 == b0 && a1 == b1);
}

}  // namespace

// ---- geometry ----

std::uint32_t RefineState::add_midpoint(std::uint32_t a, std::uint32_t b, std::uint32_t g) {
    const RefineVertex &va = vertex(a), &vb = vertex(b);
    glm::vec3 normal = va.rest_normal + vb.rest_normal;
    const float length = glm::length(normal);
    normal = length > 1e-6f ? normal / length : va.rest_normal;
    const std::uint32_t v = out.alloc_vertex(
        make_refine_vertex(*lattice, geo_embedding(g), geo_rest(g), normal, 0.5f * (va.uv + vb.uv)),
        g);
    const std::uint32_t base = out.base_vertices();
    if (const std::span<const glm::vec2> uv1 = mesh->corner_uv1(); !uv1.empty()) {
        out.added_uv1(v) = 0.5f * ((a < base ? uv1[a] : out.added_uv1(a)) +
                                   (b < base ? uv1[b] : out.added_uv1(b)));
    }
    if (const std::span<const glm::vec4> colors = mesh->corner_colors(); !colors.empty()) {
        out.added_color(v) = 0.5f * ((a < base ? colors[a] : out.added_color(a)) +
                                     (b < base ? colors[b] : out.added_color(b)));
    }
    return v;
}

// Parameterises a new point x, the mean of `points` (an edge's ends, or a triangle's corners),
// once, when it is created. In an affine rest lattice the rest position is an affine function
// of the global parameters (cell + (s,t,u)), so x's parameters are the mean of theirs.
// Otherwise Newton, warm-started from them (§5): their mean when they share a cell, else the
// first point's cell and parameters. False when x falls outside.
bool RefineState::parameterise(const glm::dvec3& x, std::span<const lattice::Embedding> points,
                               lattice::Embedding& result) {
    ++stats.embedded_points;
    if (affine_rest) {
        glm::dvec3 p(0.0);
        for (const lattice::Embedding& e : points)
            p += global_parameter(dims, e) / double(points.size());
        const glm::dvec3 cells(dims.cells());
        const glm::dvec3 cell = glm::clamp(glm::floor(p), glm::dvec3(0.0), cells - 1.0);
        result.cell = dims.cell_index(glm::uvec3(cell));
        result.stu = glm::vec3(glm::clamp(p - cell, 0.0, 1.0));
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
    const lattice::EmbedResult embedded = lattice::embed_point_from(*lattice, x, guess);
    if (embedded.outcome != lattice::EmbedOutcome::inside) return false;
    result = lattice::to_float(embedded.embedding);
    return true;
}

// ---- nodes ----

bool RefineState::children_are_leaves(const Node& n) const {
    for (int c = 0; c < 4; ++c) {
        if (nodes[n.children + c].children != none) return false;
    }
    return true;
}

std::uint32_t RefineState::touch(std::uint32_t root) {
    if (root_node[root] != none) return root_node[root];
    if (free_touched.empty()) return none;
    const std::uint32_t id = free_touched.pop();
    const RootTriangle& r = mesh->roots()[root];
    Node& n = nodes[id];
    n.v = r.corners;
    for (int e = 0; e < 3; ++e) {
        n.nbr[e] = r.neighbours[e] == no_neighbour ? boundary : r.neighbours[e];
        n.nbr_edge[e] = r.neighbour_edges[e];
    }
    n.mid = {none, none, none};
    n.tri = {root, none, none, none};
    n.tri_count = 1;
    n.centroid = r.centroid;
    n.root = root;
    n.parent = none;
    n.children = none;
    n.next_merge = none;
    n.spread = r.spread;
    n.reference_error = 0.0f;
    n.reference_motion = 0.0;
    n.level = 0;
    n.flags = 0;
    n.waits = 0;
    root_node[root] = id;
    ++live_nodes;
    push_untouch(id);  // if nothing splits next to it after all
    return id;
}

void RefineState::push_untouch(std::uint32_t id) {
    Node& n = nodes[id];
    if (n.level != 0 || (n.flags & queued_untouch)) return;
    n.flags |= queued_untouch;
    untouch_stack.push(id);
}

void RefineState::untouch_plain() {
    while (!untouch_stack.empty()) {
        const std::uint32_t id = untouch_stack.pop();
        Node& n = nodes[id];
        n.flags &= ~queued_untouch;
        if (n.root == none || n.children != none || n.flags != 0) continue;
        if (n.mid[0] != none || n.mid[1] != none || n.mid[2] != none) continue;
        assert(n.tri_count == 1 && n.tri[0] == n.root);
        root_node[n.root] = none;
        n.root = none;
        free_touched.push(id);
        --live_nodes;
    }
}

// ---- emission ----

// A leaf's triangles: itself, or cut by the midpoints its split neighbours put on its edges
// (§5.1, Fig. 6a and 6c; three midpoints give the midpoint pattern).
void RefineState::emit(std::uint32_t id) {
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
    // The first slot stays (a root's own slot at level 0 never moves); others come and go.
    while (n.tri_count > triangles) {
        const std::uint32_t slot = n.tri[--n.tri_count];
        const std::uint32_t moved = out.release(slot);
        if (moved != none) nodes[moved / 4].tri[moved % 4] = slot;
    }
    while (n.tri_count < triangles) {
        n.tri[n.tri_count] = out.add(id * 4 + n.tri_count);
        ++n.tri_count;
    }
    for (int k = 0; k < triangles; ++k)
        out.write(n.tri[k], t[k][0], t[k][1], t[k][2]);
}

void RefineState::emit_leaf_neighbours(const Node& n) {
    for (int e = 0; e < 3; ++e) {
        const std::uint32_t other = across(n, e);
        if (is_link(other) && nodes[other].children == none) emit(other);
    }
}

// ---- queues ----

void RefineState::push_refine(std::uint32_t id) {
    Node& n = nodes[id];
    if (n.flags & queued_refine) return;
    n.flags |= queued_refine;
    refine_stack.push(id);
}

void RefineState::push_closure(std::uint32_t id) {
    Node& n = nodes[id];
    if (n.flags & queued_closure) return;
    n.flags |= queued_closure;
    closure_stack.push(id);
}

void RefineState::push_merge(std::uint32_t id) {
    Node& n = nodes[id];
    if ((n.flags & queued_merge) || n.children == none) return;
    n.flags |= queued_merge;
    n.next_merge = merge_heads[n.level];
    merge_heads[n.level] = id;
}

// ---- split ----

// Midpoint subdivision of leaf `id` (Fig. 5), after splitting coarser neighbours first so that
// neighbours stay within one level. False when refused: the node may not refine (flag, depth),
// a forced neighbour was refused, a pool is spent (budget_hit), or a new point would fall
// outside the lattice (the node is then flagged for good).
bool RefineState::split(std::uint32_t id, SplitKind kind) {
    if (nodes[id].children != none) return true;
    {
        const Node& n = nodes[id];
        const std::uint16_t flags = n.level == 0 ? root_flags[n.root] : n.flags;
        if ((flags & no_split) || n.level >= settings.max_depth) return false;
    }
    for (int e = 0; e < 3; ++e) {
        if (nodes[id].nbr[e] != none) continue;
        // The region across is a coarser leaf: the parent's neighbour.
        const Node& parent = nodes[nodes[id].parent];
        const std::uint32_t coarser = parent.level == 0 ? touch(parent.nbr[e]) : parent.nbr[e];
        if (coarser == none) {
            ++stats.refused_budget;
            budget_hit = true;
            return false;
        }
        if (!split(coarser, SplitKind::forced)) {
            // Unless a pool ran out, the neighbour will never split, nor will this node.
            if (!budget_hit) nodes[id].flags |= no_split | blocked;
            return false;
        }
        assert(nodes[id].nbr[e] != none);
    }
    // At level 0 the neighbours get this node's midpoints: they need nodes.
    if (nodes[id].level == 0) {
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t link = nodes[id].nbr[e];
            if (is_link(link) && touch(link) == none) {
                ++stats.refused_budget;
                budget_hit = true;
                return false;
            }
        }
    }
    Node& n = nodes[id];
    int split_neighbours = 0, boundaries = 0;
    for (int e = 0; e < 3; ++e) {
        if (n.nbr[e] == boundary) {
            ++boundaries;
        } else if (has_mid(n, e)) {
            ++split_neighbours;
        }
    }
    // The leaf's 1 + split_neighbours triangles become four; each unsplit neighbour gains a
    // midpoint, hence a triangle.
    const std::uint32_t added = 6 - 2 * split_neighbours - boundaries;
    const std::uint32_t new_points = 3 - split_neighbours;
    if (out.triangle_count() + added > out.triangle_capacity() || free_blocks.empty() ||
        free_geo.size < new_points || out.free_vertices() < 2 * new_points) {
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
    const auto refuse_embedding = [&] {
        if (n.level == 0) {
            root_flags[n.root] |= no_split;
        } else {
            n.flags |= no_split;
        }
        ++stats.refused_embedding;
        return false;
    };
    for (int e = 0; e < 3; ++e) {
        fresh[e] = !has_mid(n, e);
        if (!fresh[e]) {
            x[3 + e] = rest_of(n.mid[e]);
            ex[3 + e] = embedding_of(n.mid[e]);
            continue;
        }
        const int a = e, b = (e + 1) % 3;
        x[3 + e] = glm::vec3(0.5 * (glm::dvec3(x[a]) + glm::dvec3(x[b])));
        const lattice::Embedding ends[2] = {ex[a], ex[b]};
        if (!parameterise(glm::dvec3(x[3 + e]), ends, ex[3 + e])) return refuse_embedding();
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
        if (!parameterise(centroid, around, centroids[c])) return refuse_embedding();
    }

    for (int e = 0; e < 3; ++e) {
        if (!fresh[e]) continue;
        const std::uint32_t g = free_geo.pop();
        added_rest[g - welded] = x[3 + e];
        added_embedding[g - welded] = ex[3 + e];
        stamp[g] = 0;
        const std::uint32_t a = n.v[e], b = n.v[(e + 1) % 3];
        const std::uint32_t mine = add_midpoint(a, b, g);
        n.mid[e] = mine;
        const std::uint32_t other_id = across(n, e);
        if (!is_link(other_id)) continue;
        // The neighbour's side: the same vertex unless the edge is a seam.
        Node& other = nodes[other_id];
        const int oe = n.nbr_edge[e];
        const std::uint32_t oa = other.v[oe], ob = other.v[(oe + 1) % 3];
        other.mid[oe] = same_corners(a, b, oa, ob) ? mine : add_midpoint(oa, ob, g);
    }
    const std::uint32_t base = touched_capacity + 4 * free_blocks.pop();
    const std::uint32_t point_vertex[6] = {n.v[0], n.v[1], n.v[2], n.mid[0], n.mid[1], n.mid[2]};
    const std::uint8_t level = static_cast<std::uint8_t>(n.level + 1);
    const std::uint32_t list = list_of(n);
    for (int c = 0; c < 4; ++c) {
        Node& child = nodes[base + c];
        child.v = {point_vertex[child_points[c][0]], point_vertex[child_points[c][1]],
                   point_vertex[child_points[c][2]]};
        child.nbr = {none, none, none};
        child.nbr_edge = {0, 0, 0};
        child.mid = {none, none, none};
        child.tri_count = 0;
        child.centroid = centroids[c];
        child.root = n.root;
        child.parent = id;
        child.children = none;
        child.next_merge = none;
        child.reference_error = 0.0f;
        child.reference_motion = 0.0;
        child.level = level;
        child.flags = 0;
        child.waits = 0;
        // sum |p_i - mean|^2 of the child's vertex parameters; whether they lie in its list's
        // cell.
        glm::dvec3 p[3], mean(0.0);
        bool within = list != mesh->large_list();
        for (int k = 0; k < 3; ++k) {
            p[k] = global_parameter(dims, ex[child_points[c][k]]);
            mean += p[k] / 3.0;
            within = within && in_cell(dims, list, p[k]);
        }
        if (within) child.flags |= within_cell;
        double spread = 0.0;
        for (const glm::dvec3& q : p)
            spread += glm::dot(q - mean, q - mean);
        child.spread = static_cast<float>(spread);
    }
    live_nodes += 4;
    // Inner edges: corner child c's edge (c+1)%3 faces the centre child's edge (c+2)%3.
    const auto link = [&](std::uint32_t a, int ea, std::uint32_t b, int eb) {
        nodes[a].nbr[ea] = b;
        nodes[a].nbr_edge[ea] = static_cast<std::uint8_t>(eb);
        nodes[b].nbr[eb] = a;
        nodes[b].nbr_edge[eb] = static_cast<std::uint8_t>(ea);
    };
    for (int c = 0; c < 3; ++c)
        link(base + c, (c + 1) % 3, base + 3, (c + 2) % 3);
    // Outer edges: edge e's first half (from v[e]) is child e's edge e, its second half
    // child (e+1)%3's edge e.
    for (int e = 0; e < 3; ++e) {
        const std::uint32_t first = base + e, second = base + (e + 1) % 3;
        const std::uint32_t other_id = across(n, e);
        if (n.nbr[e] == boundary) {
            nodes[first].nbr[e] = nodes[second].nbr[e] = boundary;
        } else if (split_node(other_id)) {
            const Node& other = nodes[other_id];
            const int oe = n.nbr_edge[e];
            const std::uint32_t other_first = other.children + oe;
            const std::uint32_t other_second = other.children + (oe + 1) % 3;
            // Match halves by their common end (either orientation of the neighbour).
            const bool opposite = vertex_geo(other.v[oe]) != vertex_geo(n.v[e]);
            link(first, e, opposite ? other_second : other_first, oe);
            link(second, e, opposite ? other_first : other_second, oe);
        }
    }
    n.children = base;
    ++split_counts[n.level];
    ++list_splits[list_of(n)];

    // The node's slots go to its children, its first (a root's own slot at level 0) to child 0,
    // so that a split rewrites its triangles where they were.
    for (int c = 0; c < 4 && c < n.tri_count; ++c) {
        Node& child = nodes[base + c];
        child.tri[0] = n.tri[c];
        child.tri_count = 1;
        if (n.tri[c] >= out.base_triangles()) out.set_owner(n.tri[c], (base + c) * 4);
    }
    n.tri_count = 0;
    for (int c = 0; c < 4; ++c)
        emit(base + c);
    emit_leaf_neighbours(n);

    if (level < settings.max_depth) {
        for (int c = 0; c < 4; ++c)
            push_refine(base + c);
    }
    if (options.boundary == BoundaryPolicy::resubdivide) {
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t other = across(n, e);
            if (is_link(other) && nodes[other].children == none && mid_count(nodes[other]) >= 2)
                push_closure(other);
        }
    }
    ++stats.splits;
    if (kind == SplitKind::forced) ++stats.forced_splits;
    if (kind == SplitKind::closure) ++stats.closure_splits;
    return true;
}

// ---- merge ----

// Whether merging `id` keeps neighbours within one level: its children are leaves, and so are
// its neighbours' children along its edges (else they would be two levels finer).
bool RefineState::can_merge(std::uint32_t id) const {
    const Node& n = nodes[id];
    if (n.children == none || !children_are_leaves(n)) return false;
    for (int e = 0; e < 3; ++e) {
        const std::uint32_t other_id = across(n, e);
        if (!split_node(other_id)) continue;
        const Node& other = nodes[other_id];
        const int oe = n.nbr_edge[e];
        if (nodes[other.children + oe].children != none ||
            nodes[other.children + (oe + 1) % 3].children != none)
            return false;
    }
    return true;
}

// Split neighbours that are not merging in this round: the midpoints `id` keeps if it merges.
int RefineState::staying_split_neighbours(std::uint32_t id) const {
    const Node& n = nodes[id];
    int count = 0;
    for (int e = 0; e < 3; ++e) {
        const std::uint32_t other = across(n, e);
        if (split_node(other) && !(nodes[other].flags & merge_set)) ++count;
    }
    return count;
}

// One round of merges at one level: the candidates that pass the criterion (or lie deeper than
// the settings allow) and balance, and, for resubdivide, without those that would keep two or
// more midpoints (they would be split again at once); dropping one can disqualify its
// neighbours, so this runs to a fixed point (neighbours merging together lift each other's
// midpoints: a band of split triangles merges as a whole).
void RefineState::merge_level(std::uint32_t level) {
    merge_round.size = 0;
    const bool too_deep = merging_all || level + 1 > settings.max_depth;
    while (merge_heads[level] != none) {
        const std::uint32_t id = merge_heads[level];
        merge_heads[level] = nodes[id].next_merge;
        nodes[id].flags &= ~queued_merge;
        if (nodes[id].children == none || !can_merge(id)) continue;
        if (!too_deep && above(id, merge_threshold) != 0) continue;
        nodes[id].flags |= merge_set;
        merge_round.push(id);
    }
    if (options.boundary == BoundaryPolicy::resubdivide && !merging_all) {
        // Each drop re-examines its neighbours in the set: at most three entries per drop.
        auto prune = [&](std::uint32_t id) {
            if (!(nodes[id].flags & merge_set) || staying_split_neighbours(id) < 2) return;
            nodes[id].flags &= ~merge_set;
            for (int e = 0; e < 3; ++e) {
                const std::uint32_t other = across(nodes[id], e);
                if (is_link(other) && (nodes[other].flags & merge_set)) prune_list.push(other);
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

void RefineState::merge(std::uint32_t id) {
    Node& n = nodes[id];
    const std::uint32_t base = n.children;
    for (int e = 0; e < 3; ++e) {
        const std::uint32_t other_id = across(n, e);
        if (split_node(other_id)) {
            // The midpoint stays (the neighbour uses it); its children lose their partners.
            const Node& other = nodes[other_id];
            const int oe = n.nbr_edge[e];
            nodes[other.children + oe].nbr[oe] = none;
            nodes[other.children + (oe + 1) % 3].nbr[oe] = none;
            continue;
        }
        const std::uint32_t mine = n.mid[e];
        const std::uint32_t g = vertex_geo(mine);
        if (is_link(other_id)) {
            Node& other = nodes[other_id];
            const int oe = n.nbr_edge[e];
            if (other.mid[oe] != mine) out.free_vertex(other.mid[oe]);
            other.mid[oe] = none;
        }
        out.free_vertex(mine);
        free_geo.push(g);
        n.mid[e] = none;
    }
    // The children's first slots come back to the node, child 0's (the node's first) first; the
    // rest are released.
    for (int c = 0; c < 4; ++c) {
        const std::uint32_t slot = nodes[base + c].tri[0];
        n.tri[c] = slot;
        if (slot >= out.base_triangles()) out.set_owner(slot, id * 4 + c);
    }
    n.tri_count = 4;
    for (int c = 0; c < 4; ++c) {
        Node& child = nodes[base + c];
        while (child.tri_count > 1) {
            const std::uint32_t slot = child.tri[--child.tri_count];
            const std::uint32_t moved = out.release(slot);
            if (moved != none) nodes[moved / 4].tri[moved % 4] = slot;
        }
        child.tri_count = 0;
        child.flags = 0;
        child.root = none;
    }
    free_blocks.push((base - touched_capacity) / 4);
    live_nodes -= 4;
    n.children = none;
    --split_counts[n.level];
    --list_splits[list_of(n)];
    emit(id);
    emit_leaf_neighbours(n);
    ++stats.merges;
    if (n.level == 0) {
        push_untouch(id);
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t other = across(n, e);
            if (is_link(other)) push_untouch(other);
        }
    }

    // Merges this one may have unblocked: the parent (all its children may be leaves now) and
    // the parent's neighbours (whose neighbour's children may all be leaves now), and, for
    // resubdivide, this node's split neighbours (one midpoint fewer; queued for the next round
    // of this level unless they merge in this one).
    if (n.parent != none) {
        push_merge(n.parent);
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t other = across(nodes[n.parent], e);
            if (split_node(other)) push_merge(other);
        }
    }
    if (options.boundary == BoundaryPolicy::resubdivide) {
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t other = across(n, e);
            if (split_node(other) && !(nodes[other].flags & merge_set)) push_merge(other);
        }
    }
}

// ---- reset ----

// Every pool full, every root untouched with its input triangle: what create() starts from.
void RefineState::initialise() {
    free_touched.size = 0;
    for (std::uint32_t id = touched_capacity; id-- > 0;)
        free_touched.push(id);
    const std::uint32_t blocks = static_cast<std::uint32_t>(free_blocks.items.size());
    free_blocks.size = 0;
    for (std::uint32_t b = blocks; b-- > 0;)
        free_blocks.push(b);
    for (Node& n : nodes) {
        n.root = none;
        n.flags = 0;
        n.children = none;
    }
    const std::uint32_t geo_capacity = static_cast<std::uint32_t>(added_rest.size());
    free_geo.size = 0;
    for (std::uint32_t g = geo_capacity; g-- > 0;)
        free_geo.push(welded + g);
    std::fill(root_node.begin(), root_node.end(), none);
    out.reset();
    const std::span<const RootTriangle> roots = mesh->roots();
    for (std::uint32_t t = 0; t < root_count; ++t)
        out.write(t, roots[t].corners[0], roots[t].corners[1], roots[t].corners[2]);
    merge_heads.fill(none);
    forget();
}

// Back to the input in time proportional to what is refined: every split merges (deepest
// first, whatever the criterion), every touched root is given back.
void RefineState::reset_forest() {
    merging_all = true;
    for (std::uint32_t id = 0; id < touched_capacity; ++id) {
        if (nodes[id].root == none) continue;
        walk.size = 0;
        walk.push(id);
        while (!walk.empty()) {
            const std::uint32_t n = walk.pop();
            if (nodes[n].children == none) continue;
            if (children_are_leaves(nodes[n])) push_merge(n);
            for (int c = 0; c < 4; ++c)
                walk.push(nodes[n].children + c);
        }
        push_untouch(id);
    }
    for (int level = int(max_refine_depth) - 1; level >= 0; --level) {
        while (merge_heads[level] != none)
            merge_level(static_cast<std::uint32_t>(level));
    }
    merging_all = false;
    // Flags of the roots' nodes (queued_untouch aside) are clear once nothing is queued.
    untouch_plain();
    out.mark_all_triangles();
    forget();
}

// What the decisions knew: references, refusals, pending lists, the bounds' history.
void RefineState::forget() {
    // Only the mesh's states keep a root from refining; a refused embedding is tried again.
    // (Without has_reference, a root's reference values are never read.) One pass over the
    // flags, which vectorises, rather than over the mesh's roots.
    for (std::uint16_t& flags : root_flags)
        flags = (flags & mesh_no_split) ? std::uint16_t(no_split | mesh_no_split) : 0;
    std::fill(root_waits.begin(), root_waits.end(), std::uint8_t(0));
    // The first look at each slab after this sees every cell move (bounds.reset()), and frames
    // only grow, so every cached deformed position is refreshed before it is used.
    std::fill(list_pending.begin(), list_pending.end(), std::uint8_t(1));
    bounds.reset();
}

}  // namespace latticeskin::refine::detail
