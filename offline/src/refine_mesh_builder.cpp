// Building a refinement mesh: welding, adjacency, states and centroid embeddings; the runtime's
// RefineMeshAccess::assemble checks the result and derives the rest.
#include "latticeskin/offline/refine_mesh_builder.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "latticeskin/lattice/embed.h"
#include "refine_mesh_access.h"

namespace latticeskin::offline {

namespace {

using refine::RootState;
using refine::RootTriangle;
using refine::detail::RefineMeshAccess;

struct EdgeRecord {
    std::uint32_t low, high;  // welded ends, low < high
    std::uint32_t triangle;
    std::uint8_t edge;
};

}  // namespace

Result<refine::RefineMesh> build_refine_mesh(const lattice::Lattice& lattice,
                                             const refine::RefineMeshInput& input,
                                             std::string_view name_view) {
    LATTICESKIN_RETURN_IF_ERROR(RefineMeshAccess::validate_input(lattice, input, name_view));
    const std::string name(name_view);
    const std::size_t corner_count = input.positions.size();
    const std::size_t index_count = input.indices.size();
    const std::size_t triangle_count = index_count / 3;

    // Embeddings: given, or computed here.
    Vector<lattice::Embedding> embeddings(input.embeddings.begin(), input.embeddings.end());
    if (embeddings.empty()) {
        embeddings.resize(corner_count);
        Result<lattice::EmbedStats> embedded =
            lattice::embed_points(lattice, input.positions, embeddings);
        if (!embedded) {
            Status status = embedded.status();
            return status.with_context(name + ": positions");
        }
    }
    refine::RefineMeshInput in = input;
    in.embeddings = embeddings;

    // Weld: sort the corners by position; equal positions become one vertex, whose embedding is
    // that of its first corner.
    Vector<std::uint32_t> order(corner_count);
    std::iota(order.begin(), order.end(), 0u);
    auto less = [&](std::uint32_t a, std::uint32_t b) {
        const glm::vec3 &p = in.positions[a], &q = in.positions[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        if (p.z != q.z) return p.z < q.z;
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    Vector<std::uint32_t> welded_ids(corner_count);
    Vector<lattice::Embedding> welded_embeddings;
    for (std::size_t r = 0; r < corner_count; ++r) {
        const std::uint32_t c = order[r];
        if (r == 0 || in.positions[c] != in.positions[order[r - 1]]) {
            welded_embeddings.push_back(embeddings[c]);  // the group's smallest index
        }
        welded_ids[c] = static_cast<std::uint32_t>(welded_embeddings.size() - 1);
    }

    // Roots, their states, and the welded edges of the triangles that take part in adjacency.
    Vector<RootTriangle> roots(triangle_count);
    Vector<EdgeRecord> edges;
    edges.reserve(index_count);
    for (std::size_t t = 0; t < triangle_count; ++t) {
        RootTriangle& root = roots[t];
        root.state = RefineMeshAccess::corner_state(in, welded_ids, welded_embeddings, t);
        std::uint32_t w[3];
        for (int k = 0; k < 3; ++k) {
            root.corners[k] = in.indices[3 * t + k];
            w[k] = welded_ids[root.corners[k]];
        }
        if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = w[k], b = w[(k + 1) % 3];
            edges.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(t),
                             static_cast<std::uint8_t>(k)});
        }
    }
    std::uint32_t boundary_edges = 0, non_manifold_edges = 0;
    std::sort(edges.begin(), edges.end(), [](const EdgeRecord& a, const EdgeRecord& b) {
        if (a.low != b.low) return a.low < b.low;
        if (a.high != b.high) return a.high < b.high;
        return a.triangle < b.triangle;
    });
    for (std::size_t first = 0; first < edges.size();) {
        std::size_t last = first + 1;
        while (last < edges.size() && edges[last].low == edges[first].low &&
               edges[last].high == edges[first].high)
            ++last;
        const std::size_t count = last - first;
        if (count == 1) {
            ++boundary_edges;
        } else if (count == 2) {
            const EdgeRecord &p = edges[first], &q = edges[first + 1];
            RootTriangle &a = roots[p.triangle], &b = roots[q.triangle];
            a.neighbours[p.edge] = q.triangle;
            a.neighbour_edges[p.edge] = q.edge;
            b.neighbours[q.edge] = p.triangle;
            b.neighbour_edges[q.edge] = p.edge;
        } else {
            // Refining any triangle here would leave a T-junction on the others: none of them
            // refines, so no midpoint ever appears on this edge.
            ++non_manifold_edges;
            for (std::size_t r = first; r < last; ++r) {
                RootTriangle& root = roots[edges[r].triangle];
                if (root.state == RootState::refinable || root.state == RootState::disabled)
                    root.state = RootState::non_manifold;
            }
        }
        first = last;
    }

    // Rest centroids, embedded once (§5.3), for the triangles that may refine.
    for (RootTriangle& root : roots) {
        if (root.state != RootState::refinable) continue;
        glm::dvec3 centroid(0.0);
        for (int k = 0; k < 3; ++k)
            centroid += glm::dvec3(in.positions[root.corners[k]]) / 3.0;
        const lattice::EmbedResult embedded = lattice::embed_point(lattice, centroid);
        if (embedded.outcome != lattice::EmbedOutcome::inside) {
            root.state = RootState::outside;
            continue;
        }
        root.centroid = lattice::to_float(embedded.embedding);
    }
    return RefineMeshAccess::assemble(lattice, in, std::move(welded_ids), std::move(roots),
                                      boundary_edges, non_manifold_edges, name);
}

}  // namespace latticeskin::offline
