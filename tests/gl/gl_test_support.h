// What the GL tests share: an offscreen context per test, a non-trivial lattice, and a CPU
// reference in double precision: Eq. 1 and its Jacobian from the lattice layer
// (evaluate_ffd_jacobian), the normal by inverting the deformation's Jacobian (not the shaders'
// cofactor form), and linear blend skinning.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/type_precision.hpp>

#include <latticeskin/gl/functions.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/offscreen/context.h>

namespace latticeskin::test {

// A context and a renderer on it (REQUIREs both); path: the renderer's FFD path.
struct GlFixture {
    offscreen::Context context;
    gl::Renderer renderer;
};
GlFixture make_fixture(gl::FfdPath path, int width = 32, int height = 32);

// GL errors raised since the last call (GL_NO_ERROR when none).
GLenum gl_error(const gl::GlFunctions& gl);

struct TestLattice {
    gl::LatticeShape shape;
    std::vector<glm::dvec3> rest;
    std::vector<glm::dvec3> deformed;
};

// A sheared, unevenly spaced, slightly curved rest lattice (its Jacobian is far from a multiple
// of the identity, so normals need J0) and a bent, twisted deformation of it.
TestLattice make_lattice(gl::LatticeShape shape);

// Eq. 1 at (cell, s, t, u) and its Jacobian d q / d(s, t, u) (columns), by the lattice layer.
glm::dvec3 evaluate(const gl::LatticeShape& shape, const std::vector<glm::dvec3>& points,
                    std::uint32_t cell, const glm::dvec3& stu, glm::dmat3* jacobian = nullptr);

// Vertices embedded at random (cell, s, t, u) with random unit rest normals; every
// `outside_every`-th vertex (0: none) is outside the lattice.
struct EmbeddedVertices {
    std::vector<glm::vec3> positions;  // rest
    std::vector<glm::vec3> normals;    // rest
    std::vector<std::uint32_t> cells;
    std::vector<glm::vec3> stu;
    std::vector<glm::vec3> lattice_normals;      // J0^T n
    std::vector<glm::dvec3> expected_positions;  // deformed, by the reference
    std::vector<glm::dvec3> expected_normals;
};
EmbeddedVertices embed_random_vertices(const TestLattice& lattice, std::uint32_t count,
                                       std::uint32_t seed, std::uint32_t outside_every = 0);

// Reference linear blend skinning (the normal through the blended matrix's upper 3x3).
glm::dvec3 skin_position(const std::vector<glm::mat4>& joints, glm::u16vec4 influences,
                         const glm::vec4& weights, const glm::vec3& position);
glm::dvec3 skin_normal(const std::vector<glm::mat4>& joints, glm::u16vec4 influences,
                       const glm::vec4& weights, const glm::vec3& normal);

std::vector<glm::vec3> to_float(const std::vector<glm::dvec3>& points);
double diagonal(const std::vector<glm::dvec3>& points);  // of their bounding box

}  // namespace latticeskin::test
