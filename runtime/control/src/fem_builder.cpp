#include "latticeskin/control/fem_builder.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "latticeskin/common/finite.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::control {

namespace {

constexpr double four_pi = 12.566370614359172954;
// Largest grid tried: cubes per axis (the winding number costs cubes x triangles).
constexpr std::uint32_t max_cubes_per_axis = 256;

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and Strackee, 1983).
double solid_angle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double numerator = glm::dot(a, glm::cross(b, c));
    const double denominator =
        la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
    return 2.0 * std::atan2(numerator, denominator);
}

struct UnionFind {
    Vector<std::uint32_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    std::uint32_t find(std::uint32_t x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    }
    void join(std::uint32_t a, std::uint32_t b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

double distance_to_segment(const glm::dvec3& p, const Segment& s) {
    const glm::dvec3 d = s.b - s.a;
    const double length2 = glm::dot(d, d);
    const double t = length2 > 0.0 ? std::clamp(glm::dot(p - s.a, d) / length2, 0.0, 1.0) : 0.0;
    return glm::length(p - (s.a + t * d));
}

}  // namespace

Result<TetMesh> voxel_tetrahedra(std::span<const glm::vec3> positions,
                                 std::span<const std::uint32_t> indices,
                                 const VoxelOptions& options) {
    if (!(std::isfinite(options.cell_size) && options.cell_size > 0.0) || options.max_nodes < 8) {
        return invalid_argument(
            format("voxel tetrahedra: cell size %g must be finite and > 0, max nodes %u at least 8",
                   options.cell_size, options.max_nodes));
    }
    if (indices.empty() || indices.size() % 3 != 0) {
        return invalid_argument(
            format("voxel tetrahedra: %zu indices, not a positive multiple of 3", indices.size()));
    }
    lattice::Aabb bounds;
    for (std::size_t i = 0; i < indices.size(); ++i) {
        if (indices[i] >= positions.size()) {
            return invalid_argument(format("voxel tetrahedra: indices[%zu] = %u, %zu positions", i,
                                           indices[i], positions.size()));
        }
        const glm::dvec3 p(positions[indices[i]]);
        if (!is_finite(p))
            return invalid_argument(
                format("voxel tetrahedra: position %u is not finite", indices[i]));
        bounds.extend(p);
    }
    const glm::dvec3 extent = bounds.extent();
    if (!(extent.x > 0.0 && extent.y > 0.0 && extent.z > 0.0)) {
        return invalid_argument(
            format("voxel tetrahedra: the surface is flat (extent %g x %g x %g)", extent.x,
                   extent.y, extent.z));
    }
    const double diagonal = glm::length(extent);

    for (double edge = options.cell_size * diagonal;; edge *= 1.25) {
        glm::uvec3 cubes;
        for (int a = 0; a < 3; ++a)
            cubes[a] = std::clamp<std::uint32_t>(
                static_cast<std::uint32_t>(std::lround(extent[a] / edge)), 1u, max_cubes_per_axis);
        const glm::dvec3 spacing = extent / glm::dvec3(cubes);
        const auto cube_index = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
            return i + cubes.x * (j + cubes.y * k);
        };
        const glm::uvec3 grid = cubes + 1u;
        const auto grid_index = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
            return i + grid.x * (j + grid.y * k);
        };

        // Inside cubes, by the winding number at their centres.
        Vector<std::uint8_t> inside(std::size_t(cubes.x) * cubes.y * cubes.z, 0);
        Vector<std::uint8_t> used(std::size_t(grid.x) * grid.y * grid.z, 0);
        std::size_t node_count = 0;
        for (std::uint32_t k = 0; k < cubes.z; ++k) {
            for (std::uint32_t j = 0; j < cubes.y; ++j) {
                for (std::uint32_t i = 0; i < cubes.x; ++i) {
                    const glm::dvec3 centre = bounds.min + (glm::dvec3(i, j, k) + 0.5) * spacing;
                    double angle = 0.0;
                    for (std::size_t t = 0; t < indices.size(); t += 3) {
                        angle += solid_angle(glm::dvec3(positions[indices[t]]) - centre,
                                             glm::dvec3(positions[indices[t + 1]]) - centre,
                                             glm::dvec3(positions[indices[t + 2]]) - centre);
                    }
                    if (!(std::abs(angle) / four_pi > 0.5)) continue;
                    inside[cube_index(i, j, k)] = 1;
                    for (std::uint32_t c = 0; c < 8; ++c) {
                        std::uint8_t& u =
                            used[grid_index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))];
                        node_count += u == 0;
                        u = 1;
                    }
                }
            }
        }
        if (node_count == 0) {
            return invalid_data(
                format("voxel tetrahedra: no %ux%ux%u cube is inside the surface (is it closed?)",
                       cubes.x, cubes.y, cubes.z));
        }
        const bool coarsest = cubes == glm::uvec3(1u);
        if (node_count > options.max_nodes && !coarsest) continue;

        TetMesh mesh;
        Vector<std::uint32_t> node_of(used.size(), 0);
        for (std::uint32_t k = 0; k < grid.z; ++k) {
            for (std::uint32_t j = 0; j < grid.y; ++j) {
                for (std::uint32_t i = 0; i < grid.x; ++i) {
                    const std::uint32_t g = grid_index(i, j, k);
                    if (!used[g]) continue;
                    node_of[g] = static_cast<std::uint32_t>(mesh.nodes.size());
                    glm::dvec3 p = bounds.min + glm::dvec3(i, j, k) * spacing;
                    if (i == cubes.x) p.x = bounds.max.x;  // exactly on the bounds
                    if (j == cubes.y) p.y = bounds.max.y;
                    if (k == cubes.z) p.z = bounds.max.z;
                    mesh.nodes.push_back(p);
                }
            }
        }
        // Freudenthal: one tetrahedron per order of the axes, walking from corner (0,0,0) to
        // (1,1,1) one axis at a time.
        constexpr int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                      {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        for (std::uint32_t k = 0; k < cubes.z; ++k) {
            for (std::uint32_t j = 0; j < cubes.y; ++j) {
                for (std::uint32_t i = 0; i < cubes.x; ++i) {
                    if (!inside[cube_index(i, j, k)]) continue;
                    for (const auto& order : orders) {
                        glm::uvec3 corner(i, j, k);
                        Tetrahedron t;
                        t[0] = node_of[grid_index(corner.x, corner.y, corner.z)];
                        for (int s = 0; s < 3; ++s) {
                            corner[order[s]] += 1;
                            t[s + 1] = node_of[grid_index(corner.x, corner.y, corner.z)];
                        }
                        const glm::dvec3 x0 = mesh.nodes[t[0]];
                        const double det = glm::determinant(glm::dmat3(
                            mesh.nodes[t[1]] - x0, mesh.nodes[t[2]] - x0, mesh.nodes[t[3]] - x0));
                        if (det < 0.0) std::swap(t[2], t[3]);
                        mesh.tetrahedra.push_back(t);
                    }
                }
            }
        }
        return mesh;
    }
}

Vector<std::uint32_t> nodes_near_segments(std::span<const glm::dvec3> nodes,
                                          std::span<const Segment> segments, double radius) {
    Vector<std::uint32_t> near;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        for (const Segment& s : segments) {
            if (distance_to_segment(nodes[i], s) <= radius) {
                near.push_back(static_cast<std::uint32_t>(i));
                break;
            }
        }
    }
    return near;
}

Vector<std::uint32_t> anchor_free_parts(const TetMesh& mesh,
                                        std::span<const std::uint32_t> pinned) {
    const std::size_t m = mesh.tetrahedra.size();
    // Parts: tetrahedra joined through shared faces (sorted node triples).
    struct Face {
        std::array<std::uint32_t, 3> nodes;
        std::uint32_t tetrahedron;
    };
    Vector<Face> faces;
    faces.reserve(4 * m);
    for (std::uint32_t e = 0; e < m; ++e) {
        const Tetrahedron& t = mesh.tetrahedra[e];
        for (int skip = 0; skip < 4; ++skip) {
            Face f{{}, e};
            int k = 0;
            for (int a = 0; a < 4; ++a)
                if (a != skip) f.nodes[k++] = t[a];
            std::sort(f.nodes.begin(), f.nodes.end());
            faces.push_back(f);
        }
    }
    std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) {
        return a.nodes != b.nodes ? a.nodes < b.nodes : a.tetrahedron < b.tetrahedron;
    });
    UnionFind parts(m);
    for (std::size_t f = 1; f < faces.size(); ++f) {
        if (faces[f].nodes == faces[f - 1].nodes)
            parts.join(faces[f].tetrahedron, faces[f - 1].tetrahedron);
    }

    const std::size_t n = mesh.nodes.size();
    Vector<std::uint8_t> is_pinned(n, 0);
    for (const std::uint32_t p : pinned)
        if (p < n) is_pinned[p] = 1;
    // Each part's pinned nodes, gathered through its tetrahedra.
    Vector<Vector<std::uint32_t>> part_pins(m), part_nodes(m);
    for (std::uint32_t e = 0; e < m; ++e) {
        const std::uint32_t root = parts.find(e);
        for (const std::uint32_t node : mesh.tetrahedra[e]) {
            part_nodes[root].push_back(node);
            if (is_pinned[node]) part_pins[root].push_back(node);
        }
    }
    for (std::uint32_t root = 0; root < m; ++root) {
        if (part_nodes[root].empty()) continue;
        const Vector<std::uint32_t>& pins = part_pins[root];
        bool held = false;
        if (!pins.empty()) {
            // Three non-collinear pins: the farthest from the first, then the farthest from
            // their line.
            const glm::dvec3 p0 = mesh.nodes[pins[0]];
            glm::dvec3 p1 = p0;
            for (const std::uint32_t p : pins)
                if (glm::length(mesh.nodes[p] - p0) > glm::length(p1 - p0)) p1 = mesh.nodes[p];
            const double span = glm::length(p1 - p0);
            for (const std::uint32_t p : pins) {
                if (glm::length(glm::cross(p1 - p0, mesh.nodes[p] - p0)) > 1e-6 * span * span) {
                    held = true;
                    break;
                }
            }
        }
        if (held) continue;
        for (const std::uint32_t node : part_nodes[root])
            is_pinned[node] = 1;
    }
    Vector<std::uint32_t> out;
    for (std::uint32_t i = 0; i < n; ++i)
        if (is_pinned[i]) out.push_back(i);
    return out;
}

}  // namespace latticeskin::control
