// RefineInstance: create(), and one update — which cell lists to look at, which decisions the
// bounds make, which ones the evaluation budget buys, and in which order merges and splits are
// applied (docs/refinement.md).
#include "latticeskin/refine/refine_instance.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "latticeskin/lattice/evaluate.h"
#include "refine_state.h"

namespace latticeskin::refine {

const char* to_string(BoundaryPolicy policy) {
    switch (policy) {
        case BoundaryPolicy::split: return "split";
        case BoundaryPolicy::resubdivide: return "resubdivide";
    }
    return "unknown";
}

const char* to_string(LeafState state) {
    switch (state) {
        case LeafState::below_threshold: return "below threshold";
        case LeafState::max_depth: return "at the maximum depth";
        case LeafState::not_refinable: return "not refinable";
        case LeafState::blocked: return "blocked by a neighbour that may not split";
        case LeafState::refused_budget: return "refused by the budget";
        case LeafState::pending: return "pending";
    }
    return "unknown";
}

Status validate(const RefineSettings& settings) {
    if (!(settings.threshold > 0.0) || !std::isfinite(settings.threshold)) {
        return invalid_argument(format("refine settings: threshold %g must be positive and finite",
                                       settings.threshold));
    }
    if (!(settings.hysteresis > 0.0 && settings.hysteresis <= 1.0)) {
        return invalid_argument(
            format("refine settings: hysteresis %g must lie in (0, 1]", settings.hysteresis));
    }
    if (settings.max_depth > max_refine_depth) {
        return invalid_argument(format("refine settings: max_depth %u exceeds %u",
                                       settings.max_depth, max_refine_depth));
    }
    return {};
}

namespace detail {

namespace {

template <class T>
std::size_t bytes_of(const Vector<T>& v) {
    return v.capacity() * sizeof(T);
}

// What the budgets can need at most. Every live split turns one leaf into four and the output
// has at least one triangle per leaf, so the triangle budget bounds the splits; so does the
// depth (a refinable root holds (4^d - 1) / 3 splits at most). Each split adds three midpoints
// at most, each with one output vertex per side where the edge is a seam (only along seam
// edges of the input: 2^d - 1 midpoints each), and touches at most four roots (itself and its
// neighbours; deeper splits reach only roots a level-0 split touched).
struct WorstCase {
    std::uint64_t splits, touched, vertices;
};

WorstCase worst_case(const RefineMesh& mesh, std::uint64_t triangles, std::uint32_t depth) {
    const std::uint64_t roots = mesh.triangle_count();
    std::uint64_t per_root = 0, per_edge = 0;
    for (std::uint32_t d = 0; d < depth; ++d) {
        per_root = per_root * 4 + 1;
        per_edge = per_edge * 2 + 1;
    }
    const std::uint64_t refinable = mesh.stats().roots_by_state[0];
    const std::uint64_t splits = std::min((triangles - roots) / 3, refinable * per_root);
    const std::uint64_t seam_sides = std::min(3 * splits, mesh.stats().seam_edges * per_edge);
    return {splits, std::min(roots, 4 * splits), 3 * splits + seam_sides};
}

}  // namespace

RefineState::RefineState(const RefineMesh& m, const RefineOptions& o)
    : mesh(&m),
      lattice(&m.lattice()),
      dims(m.lattice().dims()),
      options(o),
      settings(o),
      root_count(m.triangle_count()),
      welded(m.welded_count()),
      bounds(m.lattice().dims(), o.sweep_period) {}

std::size_t RefineState::bytes() const {
    return bytes_of(root_node) + bytes_of(root_reference_error) + bytes_of(root_reference_motion) +
           bytes_of(root_flags) + bytes_of(nodes) + free_touched.bytes() + free_blocks.bytes() +
           bytes_of(added_rest) + bytes_of(added_embedding) + free_geo.bytes() +
           bytes_of(deformed) + bytes_of(stamp) + out.bytes() + bounds.bytes() +
           bytes_of(list_splits) + bytes_of(list_pending) + bytes_of(straddlers) +
           bytes_of(split_candidates) + walk.bytes() + refine_stack.bytes() +
           closure_stack.bytes() + merge_round.bytes() + prune_list.bytes() +
           untouch_stack.bytes() + sizeof(RefineState);
}

void RefineState::apply_settings() {
    const double scale = mesh->diagonal();
    threshold = static_cast<float>(settings.threshold * scale);
    merge_threshold = static_cast<float>(settings.threshold * settings.hysteresis * scale);
}

// ---- the sweep: what the bounds decide, and what they leave ----

namespace {

// The priority of an undecided element: how far past its limit it could be, relative to the
// limit (in [0, 1]: leaves and merges compare alike, and an element no bound holds, the large
// list between its looks, ranks as the largest), times one plus the updates it has waited. So a
// decision that could be past twice its limit ranks with the highest fresh ones after waiting
// once, and none waits for ever, whatever the large list holds.
float straddler_key(float excess, float limit, std::uint8_t waits) {
    const float relative = std::isinf(excess) ? 1.0f : excess / (excess + limit);
    return relative * (1.0f + float(waits));
}

// Candidates stay within what create() reserved (one look's frontier): never an allocation.
void push(Vector<Candidate>& to, const Candidate& candidate) {
    assert(to.size() < to.capacity());
    to.push_back(candidate);
}

}  // namespace

void RefineState::consider_leaf(std::uint32_t element) {
    if (element_level(element) >= settings.max_depth) return;
    const Interval range = interval(element);
    if (range.high <= threshold) {
        ++stats.bounded_nodes;
    } else if (range.low > threshold) {
        ++stats.bounded_nodes;
        push(split_candidates, {element, range.low - threshold});
    } else {
        push(straddlers,
             {element, straddler_key(range.high - threshold, threshold, element_waits(element))});
    }
}

void RefineState::consider_split_node(std::uint32_t id) {
    if (nodes[id].level + 1u > settings.max_depth) {
        push_merge(id);
        return;
    }
    const Interval range = interval(id);
    if (range.high <= merge_threshold) {
        ++stats.bounded_nodes;
        push_merge(id);
    } else if (range.low > merge_threshold) {
        ++stats.bounded_nodes;
    } else {
        push(straddlers,
             {id, straddler_key(merge_threshold - range.low, merge_threshold, nodes[id].waits)});
    }
}

// Decides the list's frontier: leaves that may still split, and split nodes whose children are
// all leaves (only those may merge; a deeper one is queued when its children merge).
void RefineState::sweep(std::uint32_t list) {
    ++stats.visited_lists;
    if (bounded && bounds.bounded(list) && list_splits[list] == 0 &&
        bounds.curvature(list) * mesh->list_spread(list) * (1.0f / 6.0f) <= threshold)
        return;  // only refinement is in question, and no root of the list can need it
    for (const std::uint32_t r : mesh->list_roots(list)) {
        if (root_flags[r] & no_split) continue;
        const std::uint32_t id = root_node[r];
        if (id == none) {
            consider_leaf(root_tag | r);
            continue;
        }
        if (nodes[id].children == none) {
            consider_leaf(id);
            continue;
        }
        // Split nodes only: each node is read once, its leaf children decided from the parent.
        walk.size = 0;
        walk.push(id);
        while (!walk.empty()) {
            const std::uint32_t n = walk.pop();
            bool leaves = true;
            for (std::uint32_t c = nodes[n].children; c < nodes[n].children + 4; ++c) {
                const Node& child = nodes[c];
                if (child.children != none) {
                    leaves = false;
                    walk.push(c);
                } else if (!(child.flags & no_split)) {
                    consider_leaf(c);
                }
            }
            if (leaves) consider_split_node(n);
        }
    }
}

// The budget goes to the straddling decisions of the highest keys (straddler_key: possible
// excess over the limit, weighed by the updates waited); the others wait for a later update in
// their lists.
void RefineState::decide_straddlers() {
    std::size_t chosen = straddlers.size();
    if (chosen > evaluations_left) {
        chosen = evaluations_left;
        std::nth_element(straddlers.begin(), straddlers.begin() + std::ptrdiff_t(chosen),
                         straddlers.end(),
                         [](const Candidate& a, const Candidate& b) { return a.key > b.key; });
        for (std::size_t i = chosen; i < straddlers.size(); ++i) {
            ++stats.deferred_nodes;
            list_pending[element_list(straddlers[i].element)] = 1;
            std::uint8_t& waits = element_waits(straddlers[i].element);
            waits = static_cast<std::uint8_t>(std::min(255, waits + 1));
        }
    }
    // A straddler's interval is the one the sweep found (nothing it depends on changes within
    // an update): only its exact value decides.
    evaluations_left -= static_cast<std::uint32_t>(chosen);
    for (std::size_t i = 0; i < chosen; ++i) {
        const std::uint32_t element = straddlers[i].element;
        const float error = evaluate(element);
        if ((element & root_tag) || nodes[element].children == none) {
            if (error > threshold) push(split_candidates, {element, error - threshold});
        } else if (error <= merge_threshold) {
            push_merge(element);
        }
    }
}

// Merges, deepest level first: a merge may make its parent mergeable in the same update. A
// round's merges may queue more candidates of the same level (resubdivide), hence rounds until
// none is left.
void RefineState::apply_merges() {
    for (int level = int(max_refine_depth) - 1; level >= 0; --level) {
        while (merge_heads[level] != none)
            merge_level(static_cast<std::uint32_t>(level));
    }
    // Merges freed the children of merged nodes: drop split candidates among them.
    std::erase_if(split_candidates, [&](const Candidate& c) {
        return !(c.element & root_tag) && nodes[c.element].root == none;
    });
}

// Splits, largest excess first (a pool that runs out goes to the worst triangles), each new
// child decided at once while the evaluation budget lasts, with the resubdivide policy's
// boundary splits (Fig. 6b, 7) until none is left.
void RefineState::apply_splits() {
    std::sort(split_candidates.begin(), split_candidates.end(),
              [](const Candidate& a, const Candidate& b) { return a.key > b.key; });
    const auto note_refusal = [&](std::uint32_t id) {
        if (!budget_hit) return;
        const Node& n = nodes[id];
        if (n.level == 0) {
            root_flags[n.root] |= refused;
        } else {
            nodes[id].flags |= refused;
        }
        if (list_pending[list_of(n)] == 0) list_pending[list_of(n)] = 2;
    };
    const auto drain = [&] {
        for (;;) {
            if (!closure_stack.empty()) {
                const std::uint32_t id = closure_stack.pop();
                nodes[id].flags &= ~queued_closure;
                if (nodes[id].children != none || mid_count(nodes[id]) < 2) continue;
                budget_hit = false;
                if (!split(id, SplitKind::closure)) note_refusal(id);
            } else if (!refine_stack.empty()) {
                const std::uint32_t id = refine_stack.pop();
                nodes[id].flags &= ~queued_refine;
                if (nodes[id].children != none || (nodes[id].flags & no_split) ||
                    nodes[id].level >= settings.max_depth || above(id, threshold) != 1)
                    continue;
                budget_hit = false;
                if (!split(id, SplitKind::criterion)) note_refusal(id);
            } else {
                return;
            }
        }
    };
    for (const Candidate& candidate : split_candidates) {
        std::uint32_t id = candidate.element;
        if (id & root_tag) {
            id = touch(id & ~root_tag);
            if (id == none) {
                ++stats.refused_budget;
                const std::uint32_t list = element_list(candidate.element);
                if (list_pending[list] == 0) list_pending[list] = 2;
                continue;
            }
        }
        if (nodes[id].children != none) continue;
        budget_hit = false;
        if (!split(id, SplitKind::criterion)) note_refusal(id);
        drain();
    }
    drain();
}

Status RefineState::update(std::span<const glm::vec3> points) {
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
            return invalid_argument(format(
                "refine update: control_points[%zu] (%g, %g, %g) is not finite", i, p.x, p.y, p.z));
        }
    }
    ++frame;
    stats = RefineStats{};
    control_points = points;
    stats.moved_cells = bounds.update(points, frame, bounded);
    const bool any_moved = stats.moved_cells > 0;
    evaluations_left = settings.evaluation_budget == 0 ? std::numeric_limits<std::uint32_t>::max()
                                                       : settings.evaluation_budget;
    straddlers.clear();
    split_candidates.clear();

    // Of the lists this update looks at (one slab's, see frame_bounds.h): those near a moved
    // cell, those with decisions left, and, where motion could have freed a pool, those whose
    // splits a pool refused. (A change of settings makes every list pending.)
    const auto consider = [&](std::uint32_t list) {
        const std::uint8_t pending = list_pending[list];
        if (!(bounds.near_moved(list) || pending == 1 || (pending == 2 && any_moved))) return;
        list_pending[list] = 0;
        sweep(list);
    };
    for (const std::uint32_t list : bounds.current_cells())
        consider(list);
    if (bounds.large_current()) consider(mesh->large_list());
    decide_straddlers();
    apply_merges();
    apply_splits();
    // Roots whose node is plain again (a leaf without midpoints) give it back.
    untouch_plain();

    out.build_ranges();
    stats.triangles = out.triangle_count();
    stats.vertices = out.base_vertices() + out.live_added_vertices();
    stats.live_splits = 0;
    for (const std::uint32_t count : split_counts)
        stats.live_splits += count;
    stats.touched_roots = touched_capacity - free_touched.size;
    stats.added_vertices = out.live_added_vertices();
    for (std::uint32_t level = 0; level < max_refine_depth; ++level) {
        if (split_counts[level] > 0) stats.max_level = level + 1;
    }
    return {};
}

}  // namespace detail

using detail::RefineState;

Status validate(const RefineOptions& options, const RefineMesh& mesh) {
    LATTICESKIN_RETURN_IF_ERROR(validate(static_cast<const RefineSettings&>(options)));
    const std::uint32_t roots = mesh.triangle_count();
    const std::uint64_t budget =
        options.triangle_budget == 0 ? std::uint64_t(roots) * 16 : options.triangle_budget;
    if (budget < roots || budget > max_refine_budget) {
        return invalid_argument(
            format("refine options: triangle budget %llu must lie in [%u, %u] (the mesh's "
                   "triangles, the limit)",
                   static_cast<unsigned long long>(budget), roots, max_refine_budget));
    }
    for (const std::uint32_t b :
         {options.split_budget, options.touched_budget, options.vertex_budget}) {
        if (b > max_refine_budget) {
            return invalid_argument(
                format("refine options: budget %u exceeds %u", b, max_refine_budget));
        }
    }
    return {};
}

RefineCapacity plan_capacity(const RefineMesh& mesh, const RefineOptions& options) {
    // The budgets given, the worst case of the triangle budget where none is.
    const std::uint32_t roots = mesh.triangle_count();
    const std::uint64_t triangles =
        options.triangle_budget == 0 ? std::uint64_t(roots) * 16 : options.triangle_budget;
    const detail::WorstCase worst = detail::worst_case(mesh, triangles, max_refine_depth);
    RefineCapacity cap;
    cap.triangles = static_cast<std::uint32_t>(triangles);
    cap.splits = static_cast<std::uint32_t>(
        options.split_budget != 0 ? std::min<std::uint64_t>(options.split_budget, worst.splits)
                                  : worst.splits);
    cap.touched_roots = options.touched_budget != 0 ? std::min(options.touched_budget, roots)
                                                    : static_cast<std::uint32_t>(worst.touched);
    cap.nodes = cap.touched_roots + 4 * cap.splits;
    cap.vertices = static_cast<std::uint32_t>(options.vertex_budget != 0 ? options.vertex_budget
                                                                         : worst.vertices);
    cap.geometric_vertices = std::min(3 * cap.splits, cap.vertices);
    return cap;
}

Result<RefineInstance> RefineInstance::create(const RefineMesh& mesh,
                                              const RefineOptions& options) {
    LATTICESKIN_RETURN_IF_ERROR(validate(options, mesh));
    const std::uint32_t roots = mesh.triangle_count();
    const std::uint64_t triangles =
        options.triangle_budget == 0 ? std::uint64_t(roots) * 16 : options.triangle_budget;
    auto state = new_unique<RefineState>(mesh, options);
    RefineState& s = *state;
    s.options.triangle_budget = static_cast<std::uint32_t>(triangles);
    s.affine_rest = mesh.rest_affine();
    s.bounded = mesh.rest_affine() && options.use_bounds;
    s.apply_settings();

    RefineCapacity& cap = s.capacity;
    cap = plan_capacity(mesh, options);
    const std::uint32_t touched = cap.touched_roots, splits = cap.splits;

    s.touched_capacity = static_cast<std::uint32_t>(touched);
    s.nodes.resize(cap.nodes);
    s.free_touched.reserve(touched);
    s.free_blocks.reserve(splits);
    s.root_node.resize(roots);
    s.root_reference_error.resize(roots);
    s.root_reference_motion.resize(roots);
    s.root_flags.resize(roots);
    for (std::uint32_t r = 0; r < roots; ++r) {
        if (mesh.roots()[r].state != RootState::refinable)
            s.root_flags[r] = detail::no_split | detail::mesh_no_split;
    }
    s.root_waits.resize(roots);
    s.added_rest.resize(cap.geometric_vertices);
    s.added_embedding.resize(cap.geometric_vertices);
    s.free_geo.reserve(cap.geometric_vertices);
    s.deformed.resize(std::size_t(s.welded) + cap.geometric_vertices);
    s.stamp.resize(s.deformed.size());
    s.out.allocate(roots, cap.triangles, mesh.corner_count(), cap.vertices,
                   !mesh.corner_uv1().empty(), !mesh.corner_colors().empty());
    s.list_splits.resize(mesh.list_count());
    s.list_pending.resize(mesh.list_count());
    // The sweep's candidates: at most every frontier element of one look's lists once, so a
    // slab's roots and every node (a sweep period of F needs about 1/F of the roots).
    std::size_t look_roots = 0;
    for (std::uint32_t slab = 0; slab < s.bounds.period(); ++slab) {
        std::size_t slab_roots = slab == 0 ? mesh.list_roots(mesh.large_list()).size() : 0;
        for (const std::uint32_t list : s.bounds.slab_cells(slab))
            slab_roots += mesh.list_roots(list).size();
        look_roots = std::max(look_roots, slab_roots);
    }
    s.straddlers.reserve(look_roots + cap.nodes);
    s.split_candidates.reserve(look_roots + cap.nodes);
    s.walk.reserve(cap.nodes + 4);
    s.refine_stack.reserve(cap.nodes);
    s.closure_stack.reserve(cap.nodes);
    s.merge_round.reserve(cap.nodes);
    s.prune_list.reserve(3 * std::size_t(cap.nodes));
    s.untouch_stack.reserve(touched);
    s.initialise();
    cap.bytes = s.bytes();
    return RefineInstance(std::move(state));
}

RefineInstance::RefineInstance(UniquePtr<detail::RefineState> state) : state_(std::move(state)) {}
RefineInstance::RefineInstance(RefineInstance&&) noexcept = default;
RefineInstance& RefineInstance::operator=(RefineInstance&&) noexcept = default;
RefineInstance::~RefineInstance() = default;

Status RefineInstance::set_settings(const RefineSettings& settings) {
    LATTICESKIN_RETURN_IF_ERROR(validate(settings));
    RefineState& s = *state_;
    const RefineSettings& old = s.settings;
    // Other limits: every list is decided again (each at its slab's next look).
    if (settings.threshold != old.threshold || settings.hysteresis != old.hysteresis ||
        settings.max_depth != old.max_depth) {
        std::fill(s.list_pending.begin(), s.list_pending.end(), std::uint8_t(1));
    }
    s.settings = settings;
    s.apply_settings();
    return {};
}

const RefineSettings& RefineInstance::settings() const {
    return state_->settings;
}

Status RefineInstance::update(std::span<const glm::vec3> control_points) {
    return state_->update(control_points);
}

void RefineInstance::reset() {
    state_->reset_forest();
    state_->out.build_ranges();
}

bool RefineInstance::unrefined() const {
    return state_->live_nodes == 0;
}

std::uint32_t RefineInstance::base_vertex_count() const {
    return state_->out.base_vertices();
}

std::span<const RefineVertex> RefineInstance::added_vertices() const {
    return state_->out.added_vertices();
}

std::span<const glm::vec2> RefineInstance::added_uv1() const {
    return state_->out.added_uv1();
}

std::span<const glm::vec4> RefineInstance::added_colors() const {
    return state_->out.added_colors();
}

std::uint32_t RefineInstance::vertex_count() const {
    return base_vertex_count() + static_cast<std::uint32_t>(added_vertices().size());
}

std::uint32_t RefineInstance::vertex_capacity() const {
    return base_vertex_count() + state_->capacity.vertices;
}

const RefineVertex& RefineInstance::vertex(std::uint32_t index) const {
    return state_->vertex(index);
}

std::span<const std::uint32_t> RefineInstance::indices() const {
    return state_->out.indices();
}

std::uint32_t RefineInstance::triangle_count() const {
    return state_->out.triangle_count();
}

std::span<const IndexRange> RefineInstance::dirty_vertex_ranges() const {
    return state_->out.dirty_vertex_ranges();
}

std::span<const IndexRange> RefineInstance::dirty_index_ranges() const {
    return state_->out.dirty_index_ranges();
}

std::uint32_t RefineInstance::converge_frames_bound() const {
    const RefineState& s = *state_;
    // On a still pose an element evaluated once stays decided (its bounds collapse onto the
    // value), so the budget buys every decision the frontier can need within this many looks
    // at the lists that hold them, plus one to apply the last of them.
    const std::uint32_t budget = s.settings.evaluation_budget;
    const std::uint64_t elements =
        std::uint64_t(s.mesh->stats().roots_by_state[0]) + s.capacity.nodes;
    const std::uint64_t looks = (budget == 0 ? 0 : (elements + budget - 1) / budget) + 1;
    // With slabs a list is looked at every period-th update, and a decision that waits for
    // another slab's (a balance split's children there, a merge band across slabs) costs a
    // pass over the slabs per level.
    const std::uint64_t period = s.bounds.period();
    const std::uint64_t updates = period == 1 ? looks : period * (looks + s.settings.max_depth + 1);
    return static_cast<std::uint32_t>(
        std::min<std::uint64_t>(updates, std::numeric_limits<std::uint32_t>::max()));
}

Status RefineInstance::leaf_report(std::span<const glm::vec3> control_points,
                                   Vector<LeafReport>& out) const {
    const RefineState& s = *state_;
    if (control_points.size() != s.dims.point_count()) {
        return invalid_argument(format("leaf report: %zu control points, the lattice has %zu",
                                       control_points.size(), s.dims.point_count()));
    }
    const auto deformed = [&](std::uint32_t v) {
        const lattice::Embedding& e = s.embedding_of(v);
        return e.inside() ? lattice::evaluate_ffd(s.dims, control_points, e) : s.rest_of(v);
    };
    const auto report = [&](std::uint32_t root, std::uint32_t level, std::uint32_t node,
                            const lattice::Embedding& c, const std::array<std::uint32_t, 3>& v,
                            std::uint16_t flags, bool refinable) {
        LeafReport r;
        r.root = root;
        r.level = level;
        r.node = node;
        if (refinable) {
            const glm::vec3 mean = (deformed(v[0]) + deformed(v[1]) + deformed(v[2])) / 3.0f;
            r.error = glm::length(lattice::evaluate_ffd(s.dims, control_points, c) - mean);
        }
        if (flags & detail::blocked) {
            r.state = LeafState::blocked;
        } else if (!refinable || (flags & detail::no_split)) {
            r.state = LeafState::not_refinable;
        } else if (r.error <= s.threshold) {
            r.state = LeafState::below_threshold;
        } else if (level >= s.settings.max_depth) {
            r.state = LeafState::max_depth;
        } else if (flags & detail::refused) {
            r.state = LeafState::refused_budget;
        } else {
            r.state = LeafState::pending;
        }
        out.push_back(r);
    };
    out.clear();
    const std::span<const RootTriangle> roots = s.mesh->roots();
    for (std::uint32_t t = 0; t < s.root_count; ++t) {
        const RootTriangle& root = roots[t];
        const bool refinable = root.state == RootState::refinable;
        const std::uint32_t id = s.root_node[t];
        if (id == detail::none) {
            report(t, 0, detail::root_tag | t, root.centroid, root.corners, s.root_flags[t],
                   refinable);
            continue;
        }
        Vector<std::uint32_t> stack{id};
        while (!stack.empty()) {
            const std::uint32_t n = stack.back();
            stack.pop_back();
            const detail::Node& node = s.nodes[n];
            if (node.children != detail::none) {
                for (int c = 0; c < 4; ++c)
                    stack.push_back(node.children + c);
                continue;
            }
            const std::uint16_t flags = node.level == 0 ? s.root_flags[t] : node.flags;
            report(t, node.level, node.level == 0 ? (detail::root_tag | t) : n,
                   node.level == 0 ? root.centroid : node.centroid, node.v, flags, refinable);
        }
    }
    return {};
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

Status deform_output(const RefineInstance& instance, std::span<const glm::vec3> control_points,
                     std::span<glm::vec3> positions, std::span<glm::vec3> normals) {
    const std::size_t count = instance.vertex_count();
    if (positions.size() != count || (!normals.empty() && normals.size() != count)) {
        return invalid_argument(
            format("deform_output: %zu output vertices but %zu positions and "
                   "%zu normals",
                   count, positions.size(), normals.size()));
    }
    const std::uint32_t base = instance.base_vertex_count();
    const lattice::LatticeDims& dims = instance.mesh().lattice().dims();
    const auto first_normals = normals.empty() ? normals : normals.first(base);
    const auto rest_normals = normals.empty() ? normals : normals.subspan(base);
    LATTICESKIN_RETURN_IF_ERROR(deform_vertices(dims, control_points, instance.mesh().corners(),
                                                positions.first(base), first_normals));
    return deform_vertices(dims, control_points, instance.added_vertices(), positions.subspan(base),
                           rest_normals);
}

}  // namespace latticeskin::refine
