// Lattices, random numbers and reference computations the control tests share.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <latticeskin/lattice/lattice.h>
#include <latticeskin/offline/generators.h>

namespace latticeskin::test {

// REQUIREs that the lattice was made.
lattice::Lattice box_lattice(const lattice::Aabb& region, const lattice::LatticeDims& dims);
lattice::Lattice twisted_lattice(const lattice::LatticeDims& dims);

glm::dvec3 random_vector(std::mt19937_64& rng, double scale);
// A random, well-conditioned linear map (singular values in [0.5, 1.5]) with positive determinant.
glm::dmat3 random_linear_map(std::mt19937_64& rng);

// Largest extent of the lattice's control bounds (the scale of absolute tolerances).
double lattice_size(const lattice::Lattice& lattice);

// Eq. 1 as the dense m x point_count() matrix of B-spline weights, row-major, built from the
// basis directly (independently of the solvers under test).
latticeskin::Vector<double> weight_matrix(const lattice::LatticeDims& dims,
                                          std::span<const lattice::EmbeddingD> points);

}  // namespace latticeskin::test

#include <latticeskin/control/controller.h>
#include <latticeskin/control/mass_spring.h>

namespace latticeskin::test {

// A stand-in for the skeletal controller (the bottom of a stack): places the rest points by the
// frame's first joint matrix, as a single rigid bone would.
class RigidJointController final : public control::Controller {
public:
    explicit RigidJointController(const lattice::Lattice& lattice);
    const lattice::LatticeDims& dims() const override { return dims_; }
    Status update(const control::ControlFrame& frame, std::span<glm::vec3> control_points) override;

private:
    lattice::LatticeDims dims_;
    latticeskin::Vector<glm::vec3> rest_;
};

// Pushes a RigidJointController and, on top of it, a MassSpringController with the default
// parameters onto `stack` (REQUIREs both); returns the mass-spring controller.
control::MassSpringController* push_driven_jiggle(control::ControllerStack& stack,
                                                  const lattice::Lattice& lattice);

}  // namespace latticeskin::test
