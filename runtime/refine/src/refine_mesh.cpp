// The runtime side of RefineMesh: checking and completing what its build decided (welding,
// adjacency, states, centroid embeddings), for the build itself and for bake loading.
#include "latticeskin/refine/refine_mesh.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <glm/geometric.hpp>

#include "latticeskin/common/finite.h"
#include "latticeskin/lattice/evaluate.h"
#include "refine_mesh_access.h"

namespace latticeskin::refine {

namespace {

// A mapped corner (or centroid) must land within this fraction of its cell's size of its
// position (float parameters are good to about 1e-7 of a cell).
constexpr double embedding_tolerance = 1e-4;
// The rest lattice counts as affine when no second or mixed difference of its points exceeds
// this fraction of the control points' extent.
constexpr double affine_tolerance = 1e-9;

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

// Whether `e` is outside, or inside with a cell of the lattice and parameters in [0,1]^3.
bool valid_embedding(const lattice::Lattice& lattice, const lattice::Embedding& e) {
    return !e.inside() || (e.cell < lattice.cell_count() && is_finite(e.stu) &&
                           glm::all(glm::greaterThanEqual(e.stu, glm::vec3(0.0f))) &&
                           glm::all(glm::lessThanEqual(e.stu, glm::vec3(1.0f))));
}

// How far the rest lattice maps `e` from `x`, relative to e's cell size.
double embedding_miss(const lattice::Lattice& lattice, const lattice::Embedding& e,
                      const glm::dvec3& x) {
    const lattice::EmbeddingD ed{e.cell, glm::dvec3(e.stu)};
    return glm::length(lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), ed) - x) /
           lattice.cell_size(e.cell);
}

// May the build turn a triangle whose corners say `from` into `to`?
bool state_follows(RootState from, RootState to) {
    if (to == from) return true;
    if (to == RootState::non_manifold) {
        return from == RootState::refinable || from == RootState::disabled;
    }
    return from == RootState::refinable && to == RootState::outside;
}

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

namespace detail {

Status RefineMeshAccess::validate_input(const lattice::Lattice& lattice, const RefineMeshInput& in,
                                        std::string_view name_view) {
    const String name(name_view);  // for the messages' %s
    const std::size_t corner_count = in.positions.size();
    const std::size_t index_count = in.indices.size();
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
    if (!in.uv1.empty() && in.uv1.size() != corner_count)
        return size_error("uv1 coordinates", in.uv1.size(), corner_count);
    if (!in.colors.empty() && in.colors.size() != corner_count)
        return size_error("colors", in.colors.size(), corner_count);
    if (!in.embeddings.empty() && in.embeddings.size() != corner_count)
        return size_error("embeddings", in.embeddings.size(), corner_count);
    if (!in.refinable.empty() && in.refinable.size() != triangle_count)
        return size_error("refinable flags", in.refinable.size(), triangle_count);
    for (std::size_t i = 0; i < corner_count; ++i) {
        const char* bad = !is_finite(in.positions[i])                      ? "positions"
                          : !is_finite(in.normals[i])                      ? "normals"
                          : !in.uvs.empty() && !is_finite(in.uvs[i])       ? "uvs"
                          : !in.uv1.empty() && !is_finite(in.uv1[i])       ? "uv1"
                          : !in.colors.empty() && !is_finite(in.colors[i]) ? "colors"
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
    for (std::size_t i = 0; i < in.embeddings.size(); ++i) {
        const lattice::Embedding& e = in.embeddings[i];
        if (!valid_embedding(lattice, e)) {
            return invalid_argument(
                format("%s: embeddings[%zu]: cell %u, (%g, %g, %g) is not a valid embedding "
                       "(%u cells, parameters in [0,1])",
                       name.c_str(), i, e.cell, e.stu.x, e.stu.y, e.stu.z, lattice.cell_count()));
        }
        if (!e.inside()) continue;
        const double miss = embedding_miss(lattice, e, glm::dvec3(in.positions[i]));
        if (!(miss <= embedding_tolerance)) {
            return invalid_argument(format(
                "%s: embeddings[%zu] maps to a point %g away from positions[%zu] "
                "(cell size %g)",
                name.c_str(), i, miss * lattice.cell_size(e.cell), i, lattice.cell_size(e.cell)));
        }
    }
    return {};
}

RootState RefineMeshAccess::corner_state(const RefineMeshInput& input,
                                         std::span<const std::uint32_t> welded_ids,
                                         std::span<const lattice::Embedding> welded_embeddings,
                                         std::size_t t) {
    std::uint32_t w[3];
    glm::dvec3 x[3];
    bool inside = true;
    for (int k = 0; k < 3; ++k) {
        const std::uint32_t corner = input.indices[3 * t + k];
        w[k] = welded_ids[corner];
        x[k] = glm::dvec3(input.positions[corner]);
        inside = inside && welded_embeddings[w[k]].inside();
    }
    const bool welded_apart = w[0] != w[1] && w[1] != w[2] && w[2] != w[0];
    const double longest =
        std::max({glm::dot(x[1] - x[0], x[1] - x[0]), glm::dot(x[2] - x[1], x[2] - x[1]),
                  glm::dot(x[0] - x[2], x[0] - x[2])});
    const double area2 = glm::length(glm::cross(x[1] - x[0], x[2] - x[0]));
    if (!welded_apart || area2 <= degenerate_area * longest) return RootState::degenerate;
    if (!inside) return RootState::outside;
    if (!input.refinable.empty() && input.refinable[t] == 0) return RootState::disabled;
    return RootState::refinable;
}

Result<RefineMesh> RefineMeshAccess::assemble(
    const lattice::Lattice& lattice, const RefineMeshInput& in, Vector<std::uint32_t> welded_ids,
    Vector<RootTriangle> roots, std::uint32_t boundary_edges, std::uint32_t non_manifold_edges,
    std::string_view name_view) {
    LATTICESKIN_RETURN_IF_ERROR(validate_input(lattice, in, name_view));
    const String name(name_view);  // for the messages' %s
    const std::size_t corner_count = in.positions.size();
    const std::size_t triangle_count = in.indices.size() / 3;
    if (in.embeddings.empty()) {
        return invalid_argument(format("%s: no embeddings to assemble with", name.c_str()));
    }
    if (welded_ids.size() != corner_count || roots.size() != triangle_count) {
        return invalid_data(
            format("%s: %zu welded ids and %zu roots for %zu corners and %zu "
                   "triangles",
                   name.c_str(), welded_ids.size(), roots.size(), corner_count, triangle_count));
    }

    RefineMesh mesh;
    mesh.lattice_ = &lattice;
    mesh.rest_affine_ = rest_lattice_affine(lattice);
    RefineMeshStats& stats = mesh.stats_;
    stats.triangles = static_cast<std::uint32_t>(triangle_count);
    stats.corners = static_cast<std::uint32_t>(corner_count);
    stats.boundary_edges = boundary_edges;
    stats.non_manifold_edges = non_manifold_edges;
    if (std::uint64_t(boundary_edges) + non_manifold_edges > 3 * std::uint64_t(triangle_count)) {
        return invalid_data(format("%s: %u boundary and %u non-manifold edges for %zu triangles",
                                   name.c_str(), boundary_edges, non_manifold_edges,
                                   triangle_count));
    }

    // Welded vertices: each takes the position and embedding of its first corner; every corner
    // of it must be at that position.
    const std::uint32_t welded_count =
        *std::max_element(welded_ids.begin(), welded_ids.end()) + std::uint32_t(1);
    if (welded_count == 0 || welded_count > corner_count) {
        return invalid_data(format("%s: welded vertex ids reach %u for %zu corners", name.c_str(),
                                   welded_count - 1, corner_count));
    }
    Vector<std::uint8_t> seen(welded_count, 0);
    mesh.welded_rest_.resize(welded_count);
    mesh.welded_embeddings_.resize(welded_count);
    for (std::size_t c = 0; c < corner_count; ++c) {
        const std::uint32_t w = welded_ids[c];
        if (!seen[w]) {
            seen[w] = 1;
            mesh.welded_rest_[w] = in.positions[c];
            mesh.welded_embeddings_[w] = in.embeddings[c];
        } else if (in.positions[c] != mesh.welded_rest_[w]) {
            return invalid_data(format("%s: corner %zu is welded to vertex %u at another position",
                                       name.c_str(), c, w));
        }
    }
    if (std::find(seen.begin(), seen.end(), std::uint8_t(0)) != seen.end()) {
        return invalid_data(
            format("%s: a welded vertex id below %u has no corner", name.c_str(), welded_count));
    }
    mesh.welded_ids_ = std::move(welded_ids);
    stats.welded_vertices = welded_count;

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
    mesh.corner_uv1_.assign(in.uv1.begin(), in.uv1.end());
    mesh.corner_colors_.assign(in.colors.begin(), in.colors.end());

    const lattice::LatticeDims& dims = lattice.dims();
    const auto welded_edge = [&](const RootTriangle& root, int e) {
        const std::uint32_t a = mesh.welded_ids_[root.corners[e]];
        const std::uint32_t b = mesh.welded_ids_[root.corners[(e + 1) % 3]];
        return std::pair(std::min(a, b), std::max(a, b));
    };
    const auto welded_apart = [&](const RootTriangle& root) {
        const std::uint32_t a = mesh.welded_ids_[root.corners[0]];
        const std::uint32_t b = mesh.welded_ids_[root.corners[1]];
        const std::uint32_t c = mesh.welded_ids_[root.corners[2]];
        return a != b && b != c && c != a;
    };
    for (std::size_t t = 0; t < triangle_count; ++t) {
        RootTriangle& root = roots[t];
        for (int k = 0; k < 3; ++k)
            root.corners[k] = in.indices[3 * t + k];
        root.spread = 0.0f;
        const auto state_index = static_cast<std::size_t>(root.state);
        if (state_index >= stats.roots_by_state.size()) {
            return invalid_data(
                format("%s: roots[%zu]: state %zu out of range", name.c_str(), t, state_index));
        }
        ++stats.roots_by_state[state_index];
        const RootState from = corner_state(in, mesh.welded_ids_, mesh.welded_embeddings_, t);
        if (!state_follows(from, root.state)) {
            return invalid_data(format("%s: roots[%zu] is %s, but its corners make it %s",
                                       name.c_str(), t, to_string(root.state), to_string(from)));
        }
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t n = root.neighbours[e];
            if (n == no_neighbour) {
                if (root.neighbour_edges[e] != 0) {
                    return invalid_data(
                        format("%s: roots[%zu]: edge %d has no neighbour but "
                               "names its edge %u",
                               name.c_str(), t, e, root.neighbour_edges[e]));
                }
                continue;
            }
            const std::uint8_t ne = root.neighbour_edges[e];
            // Only triangles with three distinct welded corners take part in adjacency.
            if (n >= triangle_count || n == t || ne > 2 || !welded_apart(root) ||
                roots[n].neighbours[ne] != t || roots[n].neighbour_edges[ne] != e) {
                return invalid_data(
                    format("%s: roots[%zu]: edge %d's neighbour %u (its edge %u) "
                           "does not link back",
                           name.c_str(), t, e, n, ne));
            }
            if (n < t) continue;  // the pair was checked from its lower triangle
            RootTriangle other = roots[n];
            for (int k = 0; k < 3; ++k)
                other.corners[k] = in.indices[3 * n + k];
            if (welded_edge(root, e) != welded_edge(other, ne)) {
                return invalid_data(
                    format("%s: roots[%zu] and roots[%u] are linked across "
                           "different edges",
                           name.c_str(), t, n));
            }
            ++stats.interior_edges;
            const std::uint32_t a0 = root.corners[e], a1 = root.corners[(e + 1) % 3];
            const std::uint32_t b0 = other.corners[ne], b1 = other.corners[(ne + 1) % 3];
            if (!((a0 == b1 && a1 == b0) || (a0 == b0 && a1 == b1))) ++stats.seam_edges;
        }
        if (root.state != RootState::refinable) {
            if (root.centroid.cell != lattice::outside_cell ||
                root.centroid.stu != glm::vec3(0.0f)) {
                return invalid_data(format("%s: roots[%zu] is %s but has a centroid embedding",
                                           name.c_str(), t, to_string(root.state)));
            }
            continue;
        }
        // Rest centroid: embedded by the build, and it must map there.
        glm::dvec3 centroid(0.0), p[3], mean(0.0);
        for (int k = 0; k < 3; ++k) {
            centroid += glm::dvec3(in.positions[root.corners[k]]) / 3.0;
            p[k] = global_parameter(dims, mesh.corners_[root.corners[k]].embedding);
            mean += p[k] / 3.0;
        }
        if (!root.centroid.inside() || !valid_embedding(lattice, root.centroid) ||
            !(embedding_miss(lattice, root.centroid, centroid) <= embedding_tolerance)) {
            return invalid_data(
                format("%s: roots[%zu]: the centroid embedding (cell %u) is "
                       "invalid or does not map to the rest centroid",
                       name.c_str(), t, root.centroid.cell));
        }
        double spread = 0.0;
        for (const glm::dvec3& q : p)
            spread += glm::dot(q - mean, q - mean);
        root.spread = static_cast<float>(spread);
    }
    mesh.roots_ = std::move(roots);

    // Cell lists: a root whose corners all lie within one cell of its centroid's cell (in
    // parameter space, on every axis) is bounded by that cell's neighbourhood, or by the cell
    // alone when its corners lie in it; the rest go to the large list, bounded by the whole
    // lattice.
    const std::uint32_t cell_count = dims.cell_count();
    const std::uint32_t large = cell_count;
    mesh.list_first_.assign(std::size_t(cell_count) + 2, 0);
    mesh.list_spread_.assign(std::size_t(cell_count) + 1, 0.0f);
    for (RootTriangle& root : mesh.roots_) {
        if (root.state != RootState::refinable) continue;
        const glm::dvec3 pc = global_parameter(dims, root.centroid);
        root.list = root.centroid.cell;
        root.within_cell = true;
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 p = global_parameter(dims, mesh.corners_[root.corners[k]].embedding);
            const glm::dvec3 d = glm::abs(p - pc);
            if (std::max({d.x, d.y, d.z}) > 1.0) root.list = large;
            root.within_cell = root.within_cell && in_cell(dims, root.centroid.cell, p);
        }
        root.within_cell = root.within_cell && root.list != large;
        ++mesh.list_first_[root.list + 1];
        mesh.list_spread_[root.list] = std::max(mesh.list_spread_[root.list], root.spread);
    }
    std::partial_sum(mesh.list_first_.begin(), mesh.list_first_.end(), mesh.list_first_.begin());
    mesh.list_roots_.resize(mesh.list_first_.back());
    Vector<std::uint32_t> fill(mesh.list_first_.begin(), mesh.list_first_.end() - 1);
    for (std::uint32_t t = 0; t < triangle_count; ++t) {
        const RootTriangle& root = mesh.roots_[t];
        if (root.state == RootState::refinable) mesh.list_roots_[fill[root.list]++] = t;
    }
    return mesh;
}

}  // namespace detail

}  // namespace latticeskin::refine
