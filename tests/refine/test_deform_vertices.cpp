// The CPU path: Eq. 1 for positions, the FFD Jacobian's cofactor for normals.
#include <cmath>

#include <doctest/doctest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/refine_mesh_builder.h>
#include <latticeskin/refine/refine_vertex.h>

#include "refine_checks.h"

using namespace latticeskin;

TEST_CASE("at rest vertices keep their rest positions and normals, in any rest lattice") {
    const scenarios::TriangleMesh sphere = scenarios::make_uv_sphere(0.4, 12, 6);
    Result<lattice::Lattice> lattice =
        offline::make_bulged_lattice({6, 6, 6}, {glm::dvec3(1.0), 0.5});
    REQUIRE(lattice.ok());
    Result<refine::RefineMesh> mesh =
        offline::build_refine_mesh(*lattice, sphere.input(), "sphere");
    REQUIRE(mesh.ok());
    const auto corners = mesh->corners();
    std::vector<glm::vec3> positions(corners.size()), normals(corners.size());
    REQUIRE(refine::deform_vertices(lattice->dims(), test::rest_points(*lattice), corners,
                                    positions, normals)
                .ok());
    for (std::size_t i = 0; i < corners.size(); ++i) {
        CHECK(glm::length(positions[i] - sphere.positions[i]) < 1e-5f);
        CHECK(glm::length(normals[i] - glm::normalize(sphere.normals[i])) < 1e-5f);
    }
}

TEST_CASE("under an affine map of the control points normals follow A^-T") {
    const scenarios::TriangleMesh torus = scenarios::make_torus(0.6, 0.25, 12, 8);
    const auto rig = test::make_rig(torus, {6, 6, 5});
    const glm::dmat3 a = glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.4, glm::dvec3(0, 1, 1))) *
                         glm::dmat3(2.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.5);
    const glm::dvec3 b(1.0, 2.0, 3.0);
    std::vector<glm::vec3> points;
    for (const glm::dvec3& p : rig->lattice.rest_points())
        points.emplace_back(a * p + b);
    const auto corners = rig->mesh->corners();
    std::vector<glm::vec3> positions(corners.size()), normals(corners.size());
    REQUIRE(refine::deform_vertices(rig->lattice.dims(), points, corners, positions, normals).ok());
    const glm::dmat3 normal_map = glm::transpose(glm::inverse(a));
    for (std::size_t i = 0; i < corners.size(); ++i) {
        const glm::dvec3 expected = a * glm::dvec3(torus.positions[i]) + b;
        CHECK(glm::length(glm::dvec3(positions[i]) - expected) < 1e-5);
        const glm::dvec3 n = glm::normalize(normal_map * glm::dvec3(torus.normals[i]));
        CHECK(glm::length(glm::dvec3(normals[i]) - n) < 1e-5);
    }
    // Sizes and cells are checked.
    std::vector<glm::vec3> short_positions(corners.size() - 1);
    CHECK_FALSE(
        refine::deform_vertices(rig->lattice.dims(), points, corners, short_positions, {}).ok());
    std::vector<refine::RefineVertex> bad(corners.begin(), corners.end());
    bad[3].embedding.cell = rig->lattice.cell_count();
    CHECK_FALSE(refine::deform_vertices(rig->lattice.dims(), points, bad, positions, normals).ok());
    // Without normals, positions only.
    REQUIRE(refine::deform_vertices(rig->lattice.dims(), points, corners, positions, {}).ok());
}
