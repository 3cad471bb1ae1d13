// Eq. 1 for one point, and its analytic Jacobian, with any set of control points (the rest
// points of a Lattice, or an instance's deformed ones). For many points per frame use
// deform.h, which is several times faster. Dispatched at run time (latticeskin/common/cpu.h):
// AVX2+FMA where the CPU has it, the build's target otherwise.
//
// Preconditions (checked by assert only; the embedding and grouping functions validate data
// once, offline): control_points.size() == dims.point_count(), e.inside() and
// e.cell < dims.cell_count().
#pragma once

#include <span>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/lattice/lattice.h"

namespace latticeskin::lattice {

glm::vec3 evaluate_ffd(const LatticeDims& dims, std::span<const glm::vec3> control_points,
                       const Embedding& e);
glm::dvec3 evaluate_ffd(const LatticeDims& dims, std::span<const glm::dvec3> control_points,
                        const EmbeddingD& e);

// Position and Jacobian d q / d(s,t,u): column 0 is dq/ds, column 1 dq/dt, column 2 dq/du.
glm::vec3 evaluate_ffd_jacobian(const LatticeDims& dims, std::span<const glm::vec3> control_points,
                                const Embedding& e, glm::mat3& jacobian);
glm::dvec3 evaluate_ffd_jacobian(const LatticeDims& dims,
                                 std::span<const glm::dvec3> control_points, const EmbeddingD& e,
                                 glm::dmat3& jacobian);

}  // namespace latticeskin::lattice
