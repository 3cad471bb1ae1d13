#include "latticeskin/refine/refine_vertex.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "latticeskin/lattice/evaluate.h"

namespace latticeskin::refine {

RefineVertex make_refine_vertex(const lattice::Lattice& lattice,
                                const lattice::Embedding& embedding, const glm::vec3& rest_position,
                                const glm::vec3& rest_normal, const glm::vec2& uv) {
    RefineVertex v;
    v.embedding = embedding;
    v.rest_position = rest_position;
    v.rest_normal = rest_normal;
    v.uv = uv;
    if (embedding.inside()) {
        glm::dmat3 j0;
        const lattice::EmbeddingD e{embedding.cell, glm::dvec3(embedding.stu)};
        lattice::evaluate_ffd_jacobian(lattice.dims(), lattice.rest_points(), e, j0);
        v.lattice_normal = glm::vec3(double(lattice.orientation()) *
                                     (glm::transpose(j0) * glm::dvec3(rest_normal)));
    }
    return v;
}

glm::vec3 deformed_normal(const glm::mat3& j, const glm::vec3& n) {
    // cof(J) n with J's columns a, b, c: (b x c) n.x + (c x a) n.y + (a x b) n.z.
    const glm::vec3 m =
        glm::cross(j[1], j[2]) * n.x + glm::cross(j[2], j[0]) * n.y + glm::cross(j[0], j[1]) * n.z;
    const float length = glm::length(m);
    return length > 0.0f ? m / length : glm::vec3(0.0f);
}

Status deform_vertices(const lattice::LatticeDims& dims, std::span<const glm::vec3> control_points,
                       std::span<const RefineVertex> vertices, std::span<glm::vec3> positions,
                       std::span<glm::vec3> normals) {
    if (control_points.size() != dims.point_count()) {
        return invalid_argument(format("deform_vertices: %zu control points, the lattice has %zu",
                                       control_points.size(), dims.point_count()));
    }
    if (positions.size() != vertices.size() ||
        (!normals.empty() && normals.size() != vertices.size())) {
        return invalid_argument(
            format("deform_vertices: %zu vertices but %zu positions and %zu normals",
                   vertices.size(), positions.size(), normals.size()));
    }
    const std::uint32_t cells = dims.cell_count();
    for (std::size_t i = 0; i < vertices.size(); ++i) {
        const RefineVertex& v = vertices[i];
        if (!v.embedding.inside()) {
            positions[i] = v.rest_position;
            if (!normals.empty()) normals[i] = v.rest_normal;
            continue;
        }
        if (v.embedding.cell >= cells) {
            return invalid_argument(
                format("deform_vertices: vertices[%zu]: cell %u out of range (%u cells)", i,
                       v.embedding.cell, cells));
        }
        if (normals.empty()) {
            positions[i] = lattice::evaluate_ffd(dims, control_points, v.embedding);
            continue;
        }
        glm::mat3 j;
        positions[i] = lattice::evaluate_ffd_jacobian(dims, control_points, v.embedding, j);
        normals[i] = deformed_normal(j, v.lattice_normal);
    }
    return {};
}

}  // namespace latticeskin::refine
