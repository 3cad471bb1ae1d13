#include "latticeskin/refine/refine_mesh.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <glm/geometric.hpp>

#include "latticeskin/lattice/embed.h"
#include "latticeskin/lattice/evaluate.h"

namespace latticeskin::refine {

namespace {

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool finite(const glm::vec2& v) {
    return std::isfinite(v.x) && std::isfinite(v.y);
}

// A mapped corner must land within this fraction of its cell's size of its position (float
// parameters are good to about 1e-7 of a cell).
constexpr double embedding_tolerance = 1e-4;
// A triangle is degenerate when twice its area is at most this fraction of its longest edge
// squared.
constexpr double degenerate_area = 1e-9;
// The rest lattice counts as affine when no second or mixed difference of its points exceeds
// this fraction of the control points' extent.
constexpr double affine_tolerance = 1e-9;

glm::dvec3 global_parameter(const lattice::LatticeDims& dims, const lattice::Embedding& e) {
    return glm::dvec3(dims.cell_coords(e.cell)) + glm::dvec3(e.stu);
}

bool rest_lattice_affine(const lattice::Lattice& lattice) {
    const lattice::LatticeDims& d = lattice.dims();
    // A lattice that wraps onto itself is never an affine image of the grid.
    if (d.periodic != 0) return false;
    const std::span<const glm::dvec3> p = lattice.rest_points();
    const glm::dvec3 extent = lattice.control_bounds().extent();
    const double tolerance = affine_tolerance * std::max({extent.x, extent.y, extent.z});
    const std::size_t step[3] = {1, d.nx, std::size_t(d.nx) * d.ny};
    const std::uint32_t n[3] = {d.nx, d.ny, d.nz};
    for (std::uint32_t k = 0; k < d.nz; ++k) {
        for (std::uint32_t j = 0; j < d.ny; ++j) {
            for (std::uint32_t i = 0; i < d.nx; ++i) {
                const std::uint32_t at[3] = {i, j, k};
                const std::size_t q = d.point_index(i, j, k);
                for (int a = 0; a < 3; ++a) {
                    if (at[a] + 2 < n[a] &&
                        glm::length(p[q + 2 * step[a]] - 2.0 * p[q + step[a]] + p[q]) > tolerance)
                        return false;
                    const int b = (a + 1) % 3;
                    if (at[a] + 1 < n[a] && at[b] + 1 < n[b] &&
                        glm::length(p[q + step[a] + step[b]] - p[q + step[a]] - p[q + step[b]] +
                                    p[q]) > tolerance)
                        return false;
                }
            }
        }
    }
    return true;
}

struct EdgeRecord {
    std::uint32_t low, high;  // welded ends, low < high
    std::uint32_t triangle;
    std::uint8_t edge;
};

}  // namespace

const char* to_string(RootState state) {
    switch (state) {
        case RootState::refinable: return "refinable";
        case RootState::disabled: return "disabled";
        case RootState::outside: return "outside";
        case RootState::degenerate: return "degenerate";
        case RootState::non_manifold: return "non-manifold";
    }
    return "unknown";
}

Result<RefineMesh> RefineMesh::create(const lattice::Lattice& lattice, const RefineMeshInput& in,
                                      std::string_view name_view) {
    const std::string name(name_view);
    const std::size_t corner_count = in.positions.size();
    const std::size_t index_count = in.indices.size();
    const std::uint32_t cell_count = lattice.cell_count();
    if (corner_count == 0 || index_count == 0) {
        return invalid_argument(format("%s: no corners or no triangles", name.c_str()));
    }
    if (corner_count > max_refine_elements || index_count / 3 > max_refine_elements) {
        return invalid_argument(format("%s: %zu corners, %zu triangles exceed the limit of %zu",
                                       name.c_str(), corner_count, index_count / 3,
                                       max_refine_elements));
    }
    if (index_count % 3 != 0) {
        return invalid_argument(
            format("%s: %zu indices is not a multiple of 3", name.c_str(), index_count));
    }
    const std::size_t triangle_count = index_count / 3;
    auto size_error = [&](const char* what, std::size_t size, std::size_t expected) {
        return invalid_argument(
            format("%s: %zu %s, expected %zu", name.c_str(), size, what, expected));
    };
    if (in.normals.size() != corner_count)
        return size_error("normals", in.normals.size(), corner_count);
    if (!in.uvs.empty() && in.uvs.size() != corner_count)
        return size_error("uvs", in.uvs.size(), corner_count);
    if (!in.embeddings.empty() && in.embeddings.size() != corner_count)
        return size_error("embeddings", in.embeddings.size(), corner_count);
    if (!in.refinable.empty() && in.refinable.size() != triangle_count)
        return size_error("refinable flags", in.refinable.size(), triangle_count);
    for (std::size_t i = 0; i < corner_count; ++i) {
        const char* bad = !finite(in.positions[i])                ? "positions"
                          : !finite(in.normals[i])                ? "normals"
                          : !in.uvs.empty() && !finite(in.uvs[i]) ? "uvs"
                                                                  : nullptr;
        if (bad != nullptr) {
            return invalid_argument(format("%s: %s[%zu] is not finite", name.c_str(), bad, i));
        }
    }
    for (std::size_t i = 0; i < index_count; ++i) {
        if (in.indices[i] >= corner_count) {
            return invalid_argument(format("%s: indices[%zu] = %u out of range (%zu corners)",
                                           name.c_str(), i, in.indices[i], corner_count));
        }
    }

    // Embeddings: given (and checked against the positions) or computed here.
    std::vector<lattice::Embedding> embeddings(corner_count);
    if (in.embeddings.empty()) {
        Result<lattice::EmbedStats> embedded =
            lattice::embed_points(lattice, in.positions, embeddings);
        if (!embedded) {
            Status status = embedded.status();
            return status.with_context(name + ": positions");
        }
    } else {
        for (std::size_t i = 0; i < corner_count; ++i) {
            const lattice::Embedding& e = in.embeddings[i];
            embeddings[i] = e;
            if (!e.inside()) continue;
            if (e.cell >= cell_count || !finite(e.stu) ||
                !glm::all(glm::greaterThanEqual(e.stu, glm::vec3(0.0f))) ||
                !glm::all(glm::lessThanEqual(e.stu, glm::vec3(1.0f)))) {
                return invalid_argument(
                    format("%s: embeddings[%zu]: cell %u, (%g, %g, %g) is not a valid embedding "
                           "(%u cells, parameters in [0,1])",
                           name.c_str(), i, e.cell, e.stu.x, e.stu.y, e.stu.z, cell_count));
            }
            const lattice::EmbeddingD ed{e.cell, glm::dvec3(e.stu)};
            const double miss =
                glm::length(lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), ed) -
                            glm::dvec3(in.positions[i]));
            if (!(miss <= embedding_tolerance * lattice.cell_size(e.cell))) {
                return invalid_argument(
                    format("%s: embeddings[%zu] maps to a point %g away from positions[%zu] "
                           "(cell size %g)",
                           name.c_str(), i, miss, i, lattice.cell_size(e.cell)));
            }
        }
    }

    RefineMesh mesh;
    mesh.lattice_ = &lattice;
    mesh.rest_affine_ = rest_lattice_affine(lattice);
    RefineMeshStats& stats = mesh.stats_;
    stats.triangles = static_cast<std::uint32_t>(triangle_count);
    stats.corners = static_cast<std::uint32_t>(corner_count);

    // Weld: sort the corners by position; equal positions become one vertex, whose embedding is
    // that of its first corner.
    std::vector<std::uint32_t> order(corner_count);
    std::iota(order.begin(), order.end(), 0u);
    auto less = [&](std::uint32_t a, std::uint32_t b) {
        const glm::vec3 &p = in.positions[a], &q = in.positions[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        if (p.z != q.z) return p.z < q.z;
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    mesh.welded_ids_.resize(corner_count);
    for (std::size_t r = 0; r < corner_count; ++r) {
        const std::uint32_t c = order[r];
        if (r == 0 || in.positions[c] != in.positions[order[r - 1]]) {
            mesh.welded_rest_.push_back(in.positions[c]);
            mesh.welded_embeddings_.push_back(embeddings[c]);  // the group's smallest index
        }
        mesh.welded_ids_[c] = static_cast<std::uint32_t>(mesh.welded_rest_.size() - 1);
    }
    stats.welded_vertices = static_cast<std::uint32_t>(mesh.welded_rest_.size());

    mesh.corners_.resize(corner_count);
    lattice::Aabb bounds;
    for (std::size_t i = 0; i < corner_count; ++i) {
        const lattice::Embedding& e = mesh.welded_embeddings_[mesh.welded_ids_[i]];
        const float length = glm::length(in.normals[i]);
        const glm::vec3 normal = length > 0.0f ? in.normals[i] / length : glm::vec3(0.0f);
        const glm::vec2 uv = in.uvs.empty() ? glm::vec2(0.0f) : in.uvs[i];
        mesh.corners_[i] = make_refine_vertex(lattice, e, in.positions[i], normal, uv);
        bounds.extend(glm::dvec3(in.positions[i]));
        if (!e.inside()) ++stats.outside_corners;
    }
    mesh.diagonal_ = glm::length(bounds.extent());

    // Roots, their states, and the welded edges of the triangles that take part in adjacency.
    mesh.roots_.resize(triangle_count);
    std::vector<EdgeRecord> edges;
    edges.reserve(index_count);
    for (std::size_t t = 0; t < triangle_count; ++t) {
        RootTriangle& root = mesh.roots_[t];
        std::uint32_t w[3];
        glm::dvec3 x[3];
        bool inside = true;
        for (int k = 0; k < 3; ++k) {
            root.corners[k] = in.indices[3 * t + k];
            w[k] = mesh.welded_ids_[root.corners[k]];
            x[k] = glm::dvec3(in.positions[root.corners[k]]);
            inside = inside && mesh.corners_[root.corners[k]].embedding.inside();
        }
        const bool welded_apart = w[0] != w[1] && w[1] != w[2] && w[2] != w[0];
        const double longest =
            std::max({glm::dot(x[1] - x[0], x[1] - x[0]), glm::dot(x[2] - x[1], x[2] - x[1]),
                      glm::dot(x[0] - x[2], x[0] - x[2])});
        const double area2 = glm::length(glm::cross(x[1] - x[0], x[2] - x[0]));
        if (!welded_apart || area2 <= degenerate_area * longest) {
            root.state = RootState::degenerate;
        } else if (!inside) {
            root.state = RootState::outside;
        } else if (!in.refinable.empty() && in.refinable[t] == 0) {
            root.state = RootState::disabled;
        }
        if (!welded_apart) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = w[k], b = w[(k + 1) % 3];
            edges.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(t),
                             static_cast<std::uint8_t>(k)});
        }
    }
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
            ++stats.boundary_edges;
        } else if (count == 2) {
            const EdgeRecord &p = edges[first], &q = edges[first + 1];
            RootTriangle &a = mesh.roots_[p.triangle], &b = mesh.roots_[q.triangle];
            a.neighbours[p.edge] = q.triangle;
            a.neighbour_edges[p.edge] = q.edge;
            b.neighbours[q.edge] = p.triangle;
            b.neighbour_edges[q.edge] = p.edge;
            ++stats.interior_edges;
            const std::uint32_t a0 = a.corners[p.edge], a1 = a.corners[(p.edge + 1) % 3];
            const std::uint32_t b0 = b.corners[q.edge], b1 = b.corners[(q.edge + 1) % 3];
            if (!((a0 == b1 && a1 == b0) || (a0 == b0 && a1 == b1))) ++stats.seam_edges;
        } else {
            // Refining any triangle here would leave a T-junction on the others: none of them
            // refines, so no midpoint ever appears on this edge.
            ++stats.non_manifold_edges;
            for (std::size_t r = first; r < last; ++r) {
                RootTriangle& root = mesh.roots_[edges[r].triangle];
                if (root.state == RootState::refinable || root.state == RootState::disabled)
                    root.state = RootState::non_manifold;
            }
        }
        first = last;
    }

    // Rest centroids, embedded once (§5.3), and spreads, for the triangles that may refine.
    const lattice::LatticeDims& dims = lattice.dims();
    for (RootTriangle& root : mesh.roots_) {
        if (root.state != RootState::refinable) continue;
        glm::dvec3 centroid(0.0), p[3], mean(0.0);
        for (int k = 0; k < 3; ++k) {
            centroid += glm::dvec3(in.positions[root.corners[k]]) / 3.0;
            p[k] = global_parameter(dims, mesh.corners_[root.corners[k]].embedding);
            mean += p[k] / 3.0;
        }
        const lattice::EmbedResult embedded = lattice::embed_point(lattice, centroid);
        if (embedded.outcome != lattice::EmbedOutcome::inside) {
            root.state = RootState::outside;
            continue;
        }
        root.centroid = lattice::to_float(embedded.embedding);
        double spread = 0.0;
        for (const glm::dvec3& q : p)
            spread += glm::dot(q - mean, q - mean);
        root.spread = static_cast<float>(spread);
    }
    for (const RootTriangle& root : mesh.roots_)
        ++stats.roots_by_state[static_cast<std::size_t>(root.state)];

    // Cell lists: a root whose corners all lie within one cell of its centroid's cell (in
    // parameter space, on every axis) is bounded by that cell's neighbourhood; the rest go to
    // the large list, bounded by the whole lattice.
    const std::uint32_t large = cell_count;
    mesh.list_first_.assign(std::size_t(cell_count) + 2, 0);
    mesh.list_spread_.assign(std::size_t(cell_count) + 1, 0.0f);
    for (RootTriangle& root : mesh.roots_) {
        if (root.state != RootState::refinable) continue;
        const glm::dvec3 pc = global_parameter(dims, root.centroid);
        root.list = root.centroid.cell;
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 d =
                glm::abs(global_parameter(dims, mesh.corners_[root.corners[k]].embedding) - pc);
            if (std::max({d.x, d.y, d.z}) > 1.0) root.list = large;
        }
        ++mesh.list_first_[root.list + 1];
        mesh.list_spread_[root.list] = std::max(mesh.list_spread_[root.list], root.spread);
    }
    std::partial_sum(mesh.list_first_.begin(), mesh.list_first_.end(), mesh.list_first_.begin());
    mesh.list_roots_.resize(mesh.list_first_.back());
    std::vector<std::uint32_t> fill(mesh.list_first_.begin(), mesh.list_first_.end() - 1);
    for (std::uint32_t t = 0; t < triangle_count; ++t) {
        const RootTriangle& root = mesh.roots_[t];
        if (root.state == RootState::refinable) mesh.list_roots_[fill[root.list]++] = t;
    }
    return mesh;
}

}  // namespace latticeskin::refine
