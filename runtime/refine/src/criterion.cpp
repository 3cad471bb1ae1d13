// The criterion of §5.3 for a frontier element (an untouched root or a node): bounds from the
// cell and motion bounds, exact evaluation, and the evaluation budget.
#include <algorithm>
#include <cassert>

#include <glm/geometric.hpp>

#include "latticeskin/lattice/evaluate.h"
#include "refine_state.h"

namespace latticeskin::refine::detail {

namespace {

struct ElementData {
    std::uint32_t root;
    bool root_level;
    std::uint32_t node;  // none for an untouched root
};

// A triangle in its list's cell is bounded by that cell's K and motion, the others by the
// cell's neighbourhood's.
float curvature(const FrameBounds& bounds, std::uint32_t list, bool within) {
    return within ? bounds.cell_curvature(list) : bounds.curvature(list);
}
double motion(const FrameBounds& bounds, std::uint32_t list, bool within) {
    return within ? bounds.cell_motion(list) : bounds.motion(list);
}

}  // namespace

static ElementData element_data(const RefineState& s, std::uint32_t element) {
    if (element & root_tag) return {element & ~root_tag, true, none};
    const Node& n = s.nodes[element];
    return {n.root, n.level == 0, element};
}

// Whether the element's corners lie in its list's cell (`root` is its root's triangle).
static bool within_cell_of(const RefineState& s, const ElementData& d, const RootTriangle& root) {
    return d.root_level ? root.within_cell : (s.nodes[d.node].flags & within_cell) != 0;
}

std::uint32_t RefineState::element_list(std::uint32_t element) const {
    return mesh->roots()[element_data(*this, element).root].list;
}

std::uint8_t& RefineState::element_waits(std::uint32_t element) {
    const ElementData d = element_data(*this, element);
    return d.root_level ? root_waits[d.root] : nodes[d.node].waits;
}

std::uint32_t RefineState::element_level(std::uint32_t element) const {
    return element & root_tag ? 0 : nodes[element].level;
}

// Cached for vertices of the lists the update looks at (their cells' motion is current);
// others are evaluated afresh.
glm::vec3 RefineState::deformed_geo(std::uint32_t g, bool cached) {
    const lattice::Embedding& e = geo_embedding(g);
    assert(e.inside());
    if (!cached) return lattice::evaluate_ffd(dims, control_points, e);
    if (stamp[g] == 0 || stamp[g] < bounds.last_moved(e.cell)) {
        deformed[g] = lattice::evaluate_ffd(dims, control_points, e);
        stamp[g] = frame;
        ++stats.deformed_vertices;
    }
    return deformed[g];
}

// The criterion lies in [low, high]: high = K spread / 6 from the list's curvature bound (its
// cell's own for a triangle that lies in the cell) and, since its last exact evaluation e0,
// within e0 -/+ (motion now - motion then) spread / 6 (the same cell's or neighbourhood's).
// Without bounds for the list, an evaluation is known while no cell near the list has moved
// since (its reference motion holds the frame it was made in). Of a list this update does not
// look at, nothing is known.
RefineState::Interval RefineState::interval(std::uint32_t element) const {
    const ElementData d = element_data(*this, element);
    const RootTriangle& root = mesh->roots()[d.root];
    if (!bounds.current(root.list)) return {};
    const bool known = (d.root_level ? root_flags[d.root] : nodes[d.node].flags) & has_reference;
    const float reference =
        d.root_level ? root_reference_error[d.root] : nodes[d.node].reference_error;
    const double reference_motion =
        d.root_level ? root_reference_motion[d.root] : nodes[d.node].reference_motion;
    Interval result;
    if (!bounded || !bounds.bounded(root.list)) {
        if (known && reference_motion >= double(bounds.changed(root.list)))
            result.low = result.high = reference;
        return result;
    }
    const float spread = d.root_level ? root.spread : nodes[d.node].spread;
    const bool within = within_cell_of(*this, d, root);
    result.high = curvature(bounds, root.list, within) * spread * (1.0f / 6.0f);
    if (known) {
        const float slack = static_cast<float>(
            (motion(bounds, root.list, within) - reference_motion) * spread / 6.0);
        result.low = std::max(0.0f, reference - slack);
        result.high = std::min(result.high, reference + slack);
    }
    return result;
}

float RefineState::evaluate(std::uint32_t element) {
    const ElementData d = element_data(*this, element);
    const RootTriangle& root = mesh->roots()[d.root];
    const lattice::Embedding& centroid = d.root_level ? root.centroid : nodes[d.node].centroid;
    const bool current = bounds.current(root.list);
    glm::vec3 mean(0.0f);
    for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = d.root_level ? root.corners[k] : nodes[d.node].v[k];
        mean += deformed_geo(vertex_geo(v), current);
    }
    mean *= 1.0f / 3.0f;
    const float error = glm::length(lattice::evaluate_ffd(dims, control_points, centroid) - mean);
    ++stats.evaluated_nodes;
    element_waits(element) = 0;
    if (!current) return error;  // no reference: its list's bounds do not refer to these points
    const bool within = within_cell_of(*this, d, root);
    const double reference_motion =
        bounded && bounds.bounded(root.list) ? motion(bounds, root.list, within) : double(frame);
    if (d.root_level) {
        root_reference_error[d.root] = error;
        root_reference_motion[d.root] = reference_motion;
        root_flags[d.root] |= has_reference;
    } else {
        Node& n = nodes[d.node];
        n.reference_error = error;
        n.reference_motion = reference_motion;
        n.flags |= has_reference;
    }
    return error;
}

int RefineState::above(std::uint32_t element, float limit) {
    // A list of another slab (a balance split's children there, a neighbour a merge unblocked)
    // waits for its own slab's look.
    const std::uint32_t list = element_list(element);
    if (!bounds.current(list)) {
        list_pending[list] = 1;
        return -1;
    }
    const Interval range = interval(element);
    if (range.low > limit || range.high <= limit) {
        // Without bounds, only this update's own evaluation decides: not a bounded decision.
        if (bounded) ++stats.bounded_nodes;
        return range.low > limit ? 1 : 0;
    }
    if (evaluations_left == 0) {
        ++stats.deferred_nodes;
        list_pending[list] = 1;
        return -1;
    }
    --evaluations_left;
    return evaluate(element) > limit ? 1 : 0;
}

}  // namespace latticeskin::refine::detail
