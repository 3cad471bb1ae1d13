#include "control_fixtures.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/lattice/bspline.h>
#include <latticeskin/offline/generators.h>

namespace latticeskin::test {

lattice::Lattice box_lattice(const lattice::Aabb& region, const lattice::LatticeDims& dims) {
    Result<lattice::Lattice> made = offline::make_box_lattice(region, dims);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::move(made).value();
}

lattice::Lattice twisted_lattice(const lattice::LatticeDims& dims) {
    Result<lattice::Lattice> made = offline::make_twisted_lattice(dims);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::move(made).value();
}

glm::dvec3 random_vector(std::mt19937_64& rng, double scale) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    return scale * glm::dvec3(unit(rng), unit(rng), unit(rng));
}

glm::dmat3 random_linear_map(std::mt19937_64& rng) {
    // Rotation * diagonal stretch * rotation.
    std::uniform_real_distribution<double> angle(-3.0, 3.0), stretch(0.5, 1.5);
    auto rotation = [&] {
        const glm::dvec3 axis = glm::normalize(random_vector(rng, 1.0) + glm::dvec3(1e-3));
        return glm::dmat3(glm::rotate(glm::dmat4(1.0), angle(rng), axis));
    };
    glm::dmat3 stretching(1.0);
    for (int a = 0; a < 3; ++a)
        stretching[a][a] = stretch(rng);
    return rotation() * stretching * rotation();
}

double lattice_size(const lattice::Lattice& lattice) {
    const glm::dvec3 e = lattice.control_bounds().extent();
    return std::max({e.x, e.y, e.z});
}

latticeskin::Vector<double> weight_matrix(const lattice::LatticeDims& dims,
                                          std::span<const lattice::EmbeddingD> points) {
    const std::size_t n = dims.point_count();
    latticeskin::Vector<double> a(points.size() * n, 0.0);
    for (std::size_t r = 0; r < points.size(); ++r) {
        double b[3][4];
        for (int axis = 0; axis < 3; ++axis)
            lattice::bspline_basis(points[r].stu[axis], b[axis]);
        const glm::uvec3 c = dims.cell_coords(points[r].cell);
        for (std::uint32_t k = 0; k < 4; ++k) {
            for (std::uint32_t j = 0; j < 4; ++j) {
                for (std::uint32_t i = 0; i < 4; ++i)
                    a[r * n + dims.point_index(c.x + i, c.y + j, c.z + k)] +=
                        b[0][i] * b[1][j] * b[2][k];
            }
        }
    }
    return a;
}

}  // namespace latticeskin::test

namespace latticeskin::test {

RigidJointController::RigidJointController(const lattice::Lattice& lattice)
    : dims_(lattice.dims()), rest_(lattice.rest_points_float()) {}

Status RigidJointController::update(const control::ControlFrame& frame,
                                    std::span<glm::vec3> control_points) {
    LATTICESKIN_RETURN_IF_ERROR(control::check_frame("rigid joint", dims_, frame, control_points));
    if (frame.skinning_matrices.empty()) return invalid_argument("rigid joint: no joint matrices");
    const glm::mat4& m = frame.skinning_matrices[0];
    for (std::size_t i = 0; i < rest_.size(); ++i)
        control_points[i] = glm::vec3(m * glm::vec4(rest_[i], 1.0f));
    return {};
}

control::MassSpringController* push_driven_jiggle(control::ControllerStack& stack,
                                                  const lattice::Lattice& lattice) {
    REQUIRE(stack.push(std::make_unique<RigidJointController>(lattice)).ok());
    Result<control::SpringNetwork> network =
        control::SpringNetwork::create(lattice, control::MassSpringParams());
    REQUIRE(network.ok());
    auto jiggle = std::make_unique<control::MassSpringController>(
        std::make_shared<const control::SpringNetwork>(std::move(network).value()));
    control::MassSpringController* jiggle_ptr = jiggle.get();
    REQUIRE(stack.push(std::move(jiggle)).ok());
    return jiggle_ptr;
}

}  // namespace latticeskin::test
