#include "latticeskin/demo/bending_cylinder.h"
#include "latticeskin/common/memory.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace latticeskin::demo {

namespace {

// Rest control point (i, j, k) sits at (i - cx, j - 1, k - cz): the deformable region's
// parameter (x, y, z) in cells maps to rest position (x + 1 - cx, y, z + 1 - cz), so J0 = I.
glm::vec3 rest_offset(const gl::LatticeShape& lattice) {
    return glm::vec3(1.0f - 0.5f * static_cast<float>(lattice.nx - 1), 0.0f,
                     1.0f - 0.5f * static_cast<float>(lattice.nz - 1));
}

}  // namespace

gl::VertexStreams BendingCylinder::streams() const {
    gl::VertexStreams s;
    s.positions = positions;
    s.normals = normals;
    s.uvs = uvs;
    s.cells = cells;
    s.stu = stu;
    s.lattice_normals = lattice_normals;
    s.joints = joints;
    s.weights = weights;
    return s;
}

BendingCylinder make_bending_cylinder(int rings, int segments, const gl::LatticeShape& lattice,
                                      std::uint32_t joint_count) {
    BendingCylinder c;
    c.lattice = lattice;
    const glm::vec3 cells(lattice.nx - 3, lattice.ny - 3, lattice.nz - 3);
    c.height = cells.y;
    const float radius = 0.45f * std::min(cells.x, cells.z);
    const glm::vec3 offset = rest_offset(lattice);
    std::uint32_t seed = 12345;
    const auto random = [&seed] {
        seed = seed * 1664525u + 1013904223u;
        return static_cast<float>(seed >> 8) / 16777216.0f;
    };
    for (int r = 0; r < rings; ++r) {
        const float v = static_cast<float>(r) / static_cast<float>(rings - 1);
        const float y = cells.y * (0.02f + 0.96f * v);
        for (int s = 0; s < segments; ++s) {
            const float angle = 6.2831853f * static_cast<float>(s) / static_cast<float>(segments);
            const glm::vec3 normal(std::cos(angle), 0.0f, std::sin(angle));
            const glm::vec3 g = glm::vec3(0.5f * cells.x, y, 0.5f * cells.z) + radius * normal;
            const glm::vec3 cell = glm::min(glm::floor(g), cells - 1.0f);
            c.positions.push_back(g + offset);
            c.normals.push_back(normal);
            c.lattice_normals.push_back(normal);  // J0 = I
            c.uvs.emplace_back(static_cast<float>(s) / static_cast<float>(segments), v);
            c.cells.push_back(
                static_cast<std::uint32_t>(cell.x + cells.x * (cell.y + cells.y * cell.z)));
            c.stu.push_back(g - cell);
            if (joint_count > 0) {
                glm::u16vec4 joint;
                glm::vec4 weight;
                for (int k = 0; k < 4; ++k) {
                    joint[k] = static_cast<std::uint16_t>(
                        static_cast<std::uint32_t>(random() * static_cast<float>(joint_count)) %
                        joint_count);
                    weight[k] = 0.1f + random();
                }
                c.joints.push_back(joint);
                c.weights.push_back(weight / (weight.x + weight.y + weight.z + weight.w));
            }
        }
    }
    const auto ring = static_cast<std::uint32_t>(segments);
    for (int r = 0; r + 1 < rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            const auto a = static_cast<std::uint32_t>(r * segments + s);
            const auto b = static_cast<std::uint32_t>(r * segments + (s + 1) % segments);
            c.indices.insert(c.indices.end(), {a, a + ring, b, b, a + ring, b + ring});
        }
    }
    for (std::uint32_t j = 0; j < joint_count; ++j) {
        glm::mat4 m = glm::rotate(glm::mat4(1.0f), 0.02f * static_cast<float>(j),
                                  glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f)));
        m[3] =
            glm::vec4(0.01f * static_cast<float>(j), 0.0f, -0.005f * static_cast<float>(j), 1.0f);
        c.skinning_matrices.push_back(m);
    }
    return c;
}

Vector<glm::vec3> bent_control_points(const gl::LatticeShape& lattice, float angle) {
    const glm::vec3 offset = rest_offset(lattice) - glm::vec3(1.0f);
    const float height = static_cast<float>(lattice.ny - 3);
    Vector<glm::vec3> points;
    points.reserve(lattice.control_point_count());
    for (int k = 0; k < lattice.nz; ++k) {
        for (int j = 0; j < lattice.ny; ++j) {
            for (int i = 0; i < lattice.nx; ++i) {
                const glm::vec3 p = glm::vec3(i, j, k) + offset;
                if (std::abs(angle) < 1e-6f) {
                    points.push_back(p);
                    continue;
                }
                // The y axis becomes an arc of radius height / angle about (R, 0, z).
                const float bend_radius = height / angle;
                const float phi = angle * p.y / height;
                points.emplace_back(bend_radius - (bend_radius - p.x) * std::cos(phi),
                                    (bend_radius - p.x) * std::sin(phi), p.z);
            }
        }
    }
    return points;
}

}  // namespace latticeskin::demo
