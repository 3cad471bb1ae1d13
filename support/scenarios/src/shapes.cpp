#include "latticeskin/scenarios/shapes.h"
#include "latticeskin/common/memory.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace latticeskin::scenarios {

namespace {

constexpr double pi = 3.14159265358979323846;

// Two triangles for the quad a, b, c, d (counter-clockwise).
void quad(Vector<std::uint32_t>& indices, std::uint32_t a, std::uint32_t b, std::uint32_t c,
          std::uint32_t d) {
    indices.insert(indices.end(), {a, b, c, a, c, d});
}

}  // namespace

lattice::Aabb TriangleMesh::bounds() const {
    lattice::Aabb box;
    for (const glm::vec3& p : positions)
        box.extend(glm::dvec3(p));
    return box;
}

refine::RefineMeshInput TriangleMesh::input() const {
    refine::RefineMeshInput in;
    in.positions = positions;
    in.normals = normals;
    in.uvs = uvs;
    in.indices = indices;
    return in;
}

void TriangleMesh::append(const TriangleMesh& other) {
    const std::uint32_t base = static_cast<std::uint32_t>(positions.size());
    positions.insert(positions.end(), other.positions.begin(), other.positions.end());
    normals.insert(normals.end(), other.normals.begin(), other.normals.end());
    uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
    for (const std::uint32_t i : other.indices)
        indices.push_back(base + i);
}

TriangleMesh make_box(const glm::dvec3& min, const glm::dvec3& max, const glm::uvec3& segments) {
    TriangleMesh mesh;
    // One function of (axis, grid index) for every coordinate, so faces meeting at an edge
    // compute identical positions there.
    auto coordinate = [&](int axis, std::uint32_t i) {
        if (i == 0) return float(min[axis]);
        if (i == segments[axis]) return float(max[axis]);
        return float(min[axis] + (max[axis] - min[axis]) * double(i) / segments[axis]);
    };
    for (int axis = 0; axis < 3; ++axis) {
        const int b = (axis + 1) % 3, c = (axis + 2) % 3;  // b x c = +axis
        for (int side = 0; side < 2; ++side) {
            const std::uint32_t base = static_cast<std::uint32_t>(mesh.positions.size());
            glm::vec3 normal(0.0f);
            normal[axis] = side == 1 ? 1.0f : -1.0f;
            const std::uint32_t nb = segments[b], nc = segments[c];
            for (std::uint32_t j = 0; j <= nc; ++j) {
                for (std::uint32_t i = 0; i <= nb; ++i) {
                    glm::vec3 p;
                    p[axis] = coordinate(axis, side == 1 ? segments[axis] : 0);
                    p[b] = coordinate(b, i);
                    p[c] = coordinate(c, j);
                    mesh.positions.push_back(p);
                    mesh.normals.push_back(normal);
                    mesh.uvs.emplace_back(float(i) / nb, float(j) / nc);
                }
            }
            for (std::uint32_t j = 0; j < nc; ++j) {
                for (std::uint32_t i = 0; i < nb; ++i) {
                    const std::uint32_t a = base + i + (nb + 1) * j;
                    const std::uint32_t a1 = a + 1, a2 = a + 1 + (nb + 1), a3 = a + (nb + 1);
                    if (side == 1) {
                        quad(mesh.indices, a, a1, a2, a3);
                    } else {
                        quad(mesh.indices, a, a3, a2, a1);
                    }
                }
            }
        }
    }
    return mesh;
}

TriangleMesh make_uv_sphere(double radius, std::uint32_t segments, std::uint32_t rings) {
    TriangleMesh mesh;
    for (std::uint32_t r = 0; r <= rings; ++r) {
        const double theta = pi * r / rings;
        for (std::uint32_t s = 0; s <= segments; ++s) {
            const double phi = 2.0 * pi * (s % segments) / segments;
            glm::dvec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                         std::cos(theta));
            if (r == 0) n = {0.0, 0.0, 1.0};
            if (r == rings) n = {0.0, 0.0, -1.0};
            mesh.positions.push_back(glm::vec3(radius * n));
            mesh.normals.push_back(glm::vec3(n));
            mesh.uvs.emplace_back(float(s) / segments, float(r) / rings);
        }
    }
    auto at = [&](std::uint32_t r, std::uint32_t s) { return r * (segments + 1) + s; };
    for (std::uint32_t r = 0; r < rings; ++r) {
        for (std::uint32_t s = 0; s < segments; ++s) {
            const std::uint32_t a = at(r, s), b = at(r + 1, s), c = at(r + 1, s + 1),
                                d = at(r, s + 1);
            if (r == 0) {
                mesh.indices.insert(mesh.indices.end(), {a, b, c});
            } else if (r == rings - 1) {
                mesh.indices.insert(mesh.indices.end(), {a, b, d});
            } else {
                quad(mesh.indices, a, b, c, d);
            }
        }
    }
    return mesh;
}

TriangleMesh make_torus(double major_radius, double minor_radius, std::uint32_t segments,
                        std::uint32_t sides) {
    TriangleMesh mesh;
    for (std::uint32_t j = 0; j <= sides; ++j) {
        const double psi = 2.0 * pi * (j % sides) / sides;
        for (std::uint32_t i = 0; i <= segments; ++i) {
            const double phi = 2.0 * pi * (i % segments) / segments;
            const glm::dvec3 n(std::cos(psi) * std::cos(phi), std::cos(psi) * std::sin(phi),
                               std::sin(psi));
            const glm::dvec3 centre(major_radius * std::cos(phi), major_radius * std::sin(phi),
                                    0.0);
            mesh.positions.push_back(glm::vec3(centre + minor_radius * n));
            mesh.normals.push_back(glm::vec3(n));
            mesh.uvs.emplace_back(float(i) / segments, float(j) / sides);
        }
    }
    auto at = [&](std::uint32_t i, std::uint32_t j) { return j * (segments + 1) + i; };
    for (std::uint32_t j = 0; j < sides; ++j) {
        for (std::uint32_t i = 0; i < segments; ++i)
            quad(mesh.indices, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
    }
    return mesh;
}

TriangleMesh make_tube(double radius, double length, std::uint32_t around, std::uint32_t along) {
    TriangleMesh mesh;
    for (std::uint32_t j = 0; j <= along; ++j) {
        const double y = -0.5 * length + length * double(j) / along;
        for (std::uint32_t i = 0; i <= around; ++i) {
            const double phi = 2.0 * pi * (i % around) / around;
            const glm::dvec3 n(std::cos(phi), 0.0, std::sin(phi));
            mesh.positions.push_back(glm::vec3(radius * n.x, y, radius * n.z));
            mesh.normals.push_back(glm::vec3(n));
            mesh.uvs.emplace_back(float(i) / around, float(j) / along);
        }
    }
    auto at = [&](std::uint32_t i, std::uint32_t j) { return j * (around + 1) + i; };
    for (std::uint32_t j = 0; j < along; ++j) {
        for (std::uint32_t i = 0; i < around; ++i)
            quad(mesh.indices, at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
    }
    return mesh;
}

TriangleMesh make_bookcase() {
    const double width = 1.0, height = 2.0, depth = 0.35, board = 0.04;
    TriangleMesh mesh;
    auto box = [&](glm::dvec3 lo, glm::dvec3 hi) { mesh.append(make_box(lo, hi)); };
    box({0.0, 0.0, 0.0}, {board, height, depth});
    box({width - board, 0.0, 0.0}, {width, height, depth});
    box({board, 0.0, 0.0}, {width - board, board, depth});
    box({board, height - board, 0.0}, {width - board, height, depth});
    box({board, board, 0.0}, {width - board, height - board, board});
    for (int shelf = 1; shelf <= 4; ++shelf) {
        const double y = board + shelf * (height - 2.0 * board) / 5.0;
        box({board, y, board}, {width - board, y + board, depth});
    }
    return mesh;
}

}  // namespace latticeskin::scenarios
