// The vertex of refined output, and the CPU path that deforms such vertices.
//
// Each output vertex carries everything a renderer needs to deform it itself: its embedding
// (Eq. 1 at the embedding gives the position), its rest position (kept where the embedding is
// outside the lattice), its attributes, and its normal carried into the lattice's parameter
// space, so that the deformed normal is the FFD Jacobian's cofactor applied to it (the normal
// follows the deformation instead of being rebuilt from flat faces).
#pragma once

#include <span>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::refine {

struct RefineVertex {
    lattice::Embedding embedding;  // outside: the vertex stays at rest_position with rest_normal
    glm::vec3 rest_position{0.0f};
    glm::vec3 rest_normal{0.0f};  // unit, or zero where the input normal was zero
    // s * J0^T * rest_normal, J0 the rest lattice's Jacobian d x / d(s,t,u) at the embedding and
    // s = Lattice::orientation(). For a deformation with Jacobian J, cof(J) * lattice_normal is
    // the deformed normal up to a positive factor (cof(J) = det(J) J^-T maps normals of the
    // parameter space; J0^T / det(J0) takes rest normals there). Zero when outside.
    glm::vec3 lattice_normal{0.0f};
    glm::vec2 uv{0.0f};
};

// A vertex from its rest data: embeds nothing (embedding is given), computes lattice_normal
// from the lattice's rest control points.
RefineVertex make_refine_vertex(const lattice::Lattice& lattice,
                                const lattice::Embedding& embedding, const glm::vec3& rest_position,
                                const glm::vec3& rest_normal, const glm::vec2& uv);

// Unit deformed normal: cof(jacobian) * lattice_normal, normalised (zero stays zero).
glm::vec3 deformed_normal(const glm::mat3& jacobian, const glm::vec3& lattice_normal);

// positions[i] = Eq. 1 at vertices[i].embedding with these control points (rest_position when
// outside); normals[i] = deformed_normal(...) (rest_normal when outside). normals may be empty.
// Checks sizes (positions.size() == vertices.size(), normals empty or the same), the control
// point count and every inside cell index; allocates nothing.
Status deform_vertices(const lattice::LatticeDims& dims, std::span<const glm::vec3> control_points,
                       std::span<const RefineVertex> vertices, std::span<glm::vec3> positions,
                       std::span<glm::vec3> normals);

}  // namespace latticeskin::refine
