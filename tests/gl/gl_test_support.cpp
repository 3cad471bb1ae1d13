#include "gl_test_support.h"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <latticeskin/lattice/evaluate.h>

namespace latticeskin::test {

GlFixture make_fixture(gl::FfdPath path, int width, int height) {
    Result<offscreen::Context> context =
        offscreen::Context::create(offscreen::Backend::osmesa, width, height);
    REQUIRE_MESSAGE(context.ok(), context.status().message());
    gl::RendererOptions options;
    options.ffd_path = path;
    Result<gl::Renderer> renderer = gl::Renderer::create(context->get_proc_address(), options);
    REQUIRE_MESSAGE(renderer.ok(), renderer.status().message());
    return {std::move(context).value(), std::move(renderer).value()};
}

GLenum gl_error(const gl::GlFunctions& gl) {
    GLenum first = GL_NO_ERROR;
    for (GLenum error = gl.GetError(); error != GL_NO_ERROR; error = gl.GetError()) {
        if (first == GL_NO_ERROR) first = error;
    }
    return first;
}

TestLattice make_lattice(gl::LatticeShape shape) {
    TestLattice lattice;
    lattice.shape = shape;
    for (int k = 0; k < shape.nz; ++k) {
        for (int j = 0; j < shape.ny; ++j) {
            for (int i = 0; i < shape.nx; ++i) {
                const double x = i, y = j, z = k;
                const glm::dvec3 rest(1.1 * x + 0.35 * y + 0.05 * std::sin(y + z),
                                      0.6 * y + 0.1 * z, 1.4 * z + 0.2 * x + 0.04 * std::cos(x));
                lattice.rest.push_back(rest);
                // Bend about the z axis by an angle growing with y, plus a twist about y.
                const double bend = 0.08 * rest.y;
                const double twist = 0.05 * rest.y;
                glm::dvec3 p(rest.x * std::cos(bend) - rest.y * std::sin(bend),
                             rest.x * std::sin(bend) + rest.y * std::cos(bend), rest.z);
                p = glm::dvec3(p.x * std::cos(twist) + p.z * std::sin(twist), p.y,
                               -p.x * std::sin(twist) + p.z * std::cos(twist));
                lattice.deformed.push_back(
                    p + glm::dvec3(0.1 * std::sin(1.3 * z), 0.0, 0.08 * std::cos(0.9 * y)));
            }
        }
    }
    return lattice;
}

glm::dvec3 evaluate(const gl::LatticeShape& shape, const std::vector<glm::dvec3>& points,
                    std::uint32_t cell, const glm::dvec3& stu, glm::dmat3* jacobian) {
    const lattice::LatticeDims dims{static_cast<std::uint32_t>(shape.nx),
                                    static_cast<std::uint32_t>(shape.ny),
                                    static_cast<std::uint32_t>(shape.nz)};
    const lattice::EmbeddingD embedding{cell, stu};
    if (jacobian == nullptr) return lattice::evaluate_ffd(dims, points, embedding);
    return lattice::evaluate_ffd_jacobian(dims, points, embedding, *jacobian);
}

EmbeddedVertices embed_random_vertices(const TestLattice& lattice, std::uint32_t count,
                                       std::uint32_t seed, std::uint32_t outside_every) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uniform_int_distribution<std::uint32_t> cell(0, lattice.shape.cell_count() - 1);
    EmbeddedVertices v;
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint32_t c = cell(random);
        // Include the cell faces exactly, where neighbouring cells meet.
        const glm::dvec3 stu(i % 17 == 0 ? 0.0 : unit(random), i % 19 == 0 ? 1.0 : unit(random),
                             unit(random));
        glm::dmat3 rest_jacobian, jacobian;
        const glm::dvec3 rest = evaluate(lattice.shape, lattice.rest, c, stu, &rest_jacobian);
        const glm::dvec3 deformed = evaluate(lattice.shape, lattice.deformed, c, stu, &jacobian);
        const glm::dvec3 normal =
            glm::normalize(glm::dvec3(unit(random), unit(random), unit(random)) - 0.5);
        const bool outside = outside_every != 0 && i % outside_every == outside_every - 1;
        v.positions.push_back(glm::vec3(rest));
        v.normals.push_back(glm::vec3(normal));
        v.cells.push_back(outside ? gl::kOutsideLattice : c);
        v.stu.push_back(glm::vec3(stu));
        v.lattice_normals.push_back(glm::vec3(glm::transpose(rest_jacobian) * normal));
        // The deformation's Jacobian is J J0^-1; normals transform by its inverse transpose.
        const glm::dmat3 deformation = jacobian * glm::inverse(rest_jacobian);
        v.expected_positions.push_back(outside ? glm::dvec3(v.positions.back()) : deformed);
        v.expected_normals.push_back(
            outside ? glm::dvec3(v.normals.back())
                    : glm::normalize(glm::transpose(glm::inverse(deformation)) * normal));
    }
    return v;
}

namespace {

glm::dmat4 blended(const std::vector<glm::mat4>& joints, glm::u16vec4 influences,
                   const glm::vec4& weights) {
    glm::dmat4 m(0.0);
    for (int i = 0; i < 4; ++i)
        m += double(weights[i]) * glm::dmat4(joints[influences[i]]);
    return m;
}

}  // namespace

glm::dvec3 skin_position(const std::vector<glm::mat4>& joints, glm::u16vec4 influences,
                         const glm::vec4& weights, const glm::vec3& position) {
    return glm::dvec3(blended(joints, influences, weights) * glm::dvec4(glm::dvec3(position), 1.0));
}

glm::dvec3 skin_normal(const std::vector<glm::mat4>& joints, glm::u16vec4 influences,
                       const glm::vec4& weights, const glm::vec3& normal) {
    return glm::normalize(glm::dmat3(blended(joints, influences, weights)) * glm::dvec3(normal));
}

std::vector<glm::vec3> to_float(const std::vector<glm::dvec3>& points) {
    return std::vector<glm::vec3>(points.begin(), points.end());
}

double diagonal(const std::vector<glm::dvec3>& points) {
    glm::dvec3 low(1e300), high(-1e300);
    for (const glm::dvec3& p : points) {
        low = glm::min(low, p);
        high = glm::max(high, p);
    }
    return glm::length(high - low);
}

}  // namespace latticeskin::test
