#include "refine_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>
#include <unordered_map>

#include <glm/geometric.hpp>

#include <latticeskin/offline/refine_mesh_builder.h>
#include <latticeskin/scenarios/bend.h>

namespace latticeskin::test {

namespace {

using Key = std::tuple<float, float, float>;

Key key_of(const glm::vec3& p) {
    return {p.x, p.y, p.z};
}

}  // namespace

std::vector<refine::RefineVertex> output_vertices(const refine::RefineInstance& instance) {
    std::vector<refine::RefineVertex> vertices(instance.mesh().corners().begin(),
                                               instance.mesh().corners().end());
    vertices.insert(vertices.end(), instance.added_vertices().begin(),
                    instance.added_vertices().end());
    return vertices;
}

Topology check_topology(std::span<const refine::RefineVertex> vertices,
                        std::span<const std::uint32_t> indices) {
    Topology topology;
    topology.triangles = indices.size() / 3;
    // Weld the referenced vertices by rest position.
    std::map<Key, std::uint32_t> ids;
    std::vector<glm::vec3> welded;
    std::vector<std::uint32_t> weld(vertices.size(), 0xFFFFFFFFu);
    for (const std::uint32_t v : indices) {
        if (weld[v] != 0xFFFFFFFFu) continue;
        const auto [it, added] = ids.emplace(key_of(vertices[v].rest_position),
                                             static_cast<std::uint32_t>(welded.size()));
        if (added) welded.push_back(vertices[v].rest_position);
        weld[v] = it->second;
    }
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed, undirected;
    double edge_sum = 0.0;
    for (std::size_t t = 0; t < topology.triangles; ++t) {
        std::uint32_t w[3];
        glm::dvec3 x[3];
        for (int k = 0; k < 3; ++k) {
            w[k] = weld[indices[3 * t + k]];
            x[k] = glm::dvec3(welded[w[k]]);
        }
        topology.area += 0.5 * glm::length(glm::cross(x[1] - x[0], x[2] - x[0]));
        if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) ++topology.degenerate;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = w[k], b = w[(k + 1) % 3];
            ++directed[{a, b}];
            ++undirected[{std::min(a, b), std::max(a, b)}];
            edge_sum += glm::length(x[(k + 1) % 3] - x[k]);
        }
    }
    topology.vertices = welded.size();
    topology.edges = undirected.size();
    for (const auto& [edge, count] : undirected) {
        if (count != 2) ++topology.edges_not_two;
        if (count == 1) topology.boundary.push_back({welded[edge.first], welded[edge.second]});
    }
    for (const auto& [edge, count] : directed) {
        if (count > 1) ++topology.repeated_directed;
    }

    // T-junctions: a uniform grid of the welded vertices, cells about an edge long; each edge
    // looks at the cells its bounding box covers.
    const double h = std::max(edge_sum / std::max<std::size_t>(1, 3 * topology.triangles), 1e-9);
    auto cell = [&](const glm::dvec3& p) { return glm::ivec3(glm::floor(p / h)); };
    auto hash = [](const glm::ivec3& c) {
        return (std::int64_t(c.x) * 73856093) ^ (std::int64_t(c.y) * 19349663) ^
               (std::int64_t(c.z) * 83492791);
    };
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
    for (std::uint32_t v = 0; v < welded.size(); ++v)
        grid[hash(cell(glm::dvec3(welded[v])))].push_back(v);
    for (const auto& [edge, count] : undirected) {
        const glm::dvec3 a(welded[edge.first]), b(welded[edge.second]);
        const glm::dvec3 d = b - a;
        const double length2 = glm::dot(d, d);
        const glm::ivec3 lo = cell(glm::min(a, b)), hi = cell(glm::max(a, b));
        for (int z = lo.z; z <= hi.z; ++z) {
            for (int y = lo.y; y <= hi.y; ++y) {
                for (int x = lo.x; x <= hi.x; ++x) {
                    const auto found = grid.find(hash({x, y, z}));
                    if (found == grid.end()) continue;
                    for (const std::uint32_t v : found->second) {
                        if (v == edge.first || v == edge.second) continue;
                        if (cell(glm::dvec3(welded[v])) != glm::ivec3(x, y, z)) continue;
                        const glm::dvec3 p = glm::dvec3(welded[v]) - a;
                        const double t = glm::dot(p, d) / length2;
                        if (t <= 1e-6 || t >= 1.0 - 1e-6) continue;
                        const glm::dvec3 off = p - t * d;
                        if (glm::dot(off, off) <= 1e-8 * length2) ++topology.t_junctions;
                    }
                }
            }
        }
    }
    return topology;
}

scenarios::TriangleMesh mixed_mesh() {
    scenarios::TriangleMesh m;
    auto corner = [&](glm::vec3 p) {
        m.positions.push_back(p);
        m.normals.emplace_back(0.0f, 0.0f, 1.0f);
        m.uvs.emplace_back(p.x, p.y);
        return static_cast<std::uint32_t>(m.positions.size() - 1);
    };
    const std::uint32_t c = corner({0.5f, 0.5f, 0.0f}), a = corner({0.0f, 0.0f, 0.0f}),
                        b = corner({1.0f, 0.0f, 0.0f}), d = corner({1.0f, 1.0f, 0.0f}),
                        e = corner({0.0f, 1.0f, 0.0f});
    const std::uint32_t repeated = corner({0.0f, 0.0f, 0.0f}), h = corner({0.5f, 1.0f, 0.0f});
    const std::uint32_t f = corner({0.5f, 0.0f, 0.5f}), x = corner({3.0f, 0.5f, 0.0f});
    const std::uint32_t g = corner({0.5f, 0.0f, -0.5f});
    m.indices = {a, b, c, b, d, c, d, e, c, e, a, c, a, repeated,
                 b, e, h, d, a, b, f, b, x, d, b, a, g};
    return m;
}

double rest_area(const scenarios::TriangleMesh& mesh) {
    double area = 0.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]);
        const glm::dvec3 b(mesh.positions[mesh.indices[3 * t + 1]]);
        const glm::dvec3 c(mesh.positions[mesh.indices[3 * t + 2]]);
        area += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    return area;
}

std::vector<glm::vec3> rest_points(const lattice::Lattice& lattice) {
    std::vector<glm::vec3> points;
    for (const glm::dvec3& p : lattice.rest_points())
        points.emplace_back(p);
    return points;
}

std::vector<glm::vec3> random_smooth_deformation(std::mt19937_64& rng,
                                                 const lattice::Lattice& lattice,
                                                 double amplitude) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0), phase(0.0, 6.283185307179586);
    const lattice::Aabb& box = lattice.control_bounds();
    const double diagonal = glm::length(box.extent());
    struct Wave {
        glm::dvec3 direction, amplitude;
        double phase;
    };
    Wave waves[3];
    for (Wave& w : waves) {
        glm::dvec3 k(unit(rng), unit(rng), unit(rng));
        w.direction = k * (6.283185307179586 / diagonal);
        w.amplitude = glm::dvec3(unit(rng), unit(rng), unit(rng)) * (amplitude * diagonal);
        w.phase = phase(rng);
    }
    std::vector<glm::vec3> points;
    for (const glm::dvec3& p : lattice.rest_points()) {
        glm::dvec3 q = p;
        for (const Wave& w : waves)
            q += w.amplitude * std::sin(glm::dot(w.direction, p) + w.phase);
        points.emplace_back(q);
    }
    return points;
}

std::unique_ptr<Rig> make_rig(const scenarios::TriangleMesh& mesh, const lattice::LatticeDims& dims,
                              double padding) {
    Result<lattice::Lattice> lattice = scenarios::fit_box_lattice(mesh.bounds(), dims, padding);
    if (!lattice) {
        std::fprintf(stderr, "make_rig: %s\n", lattice.status().message().c_str());
        std::abort();
    }
    auto rig = std::unique_ptr<Rig>(new Rig{std::move(*lattice), std::nullopt});
    Result<refine::RefineMesh> refine = offline::build_refine_mesh(rig->lattice, mesh.input());
    if (!refine) {
        std::fprintf(stderr, "make_rig: %s\n", refine.status().message().c_str());
        std::abort();
    }
    rig->mesh.emplace(std::move(*refine));
    return rig;
}

}  // namespace latticeskin::test
