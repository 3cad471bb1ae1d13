// RefineMesh's private parts, for its build (offline/src/refine_mesh_builder.cpp) and for bake
// loading (runtime/character/src/bake.cpp): both end in assemble(), so a loaded mesh is the mesh
// that was built, and whatever a file claims is checked before an instance relies on it.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include <glm/vec3.hpp>
#include <glm/vector_relational.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"
#include "latticeskin/refine/refine_mesh.h"

namespace latticeskin::refine::detail {

// Cell coordinates plus (s, t, u): a point's parameters on the whole grid.
inline glm::dvec3 global_parameter(const lattice::LatticeDims& dims, const lattice::Embedding& e) {
    return glm::dvec3(dims.cell_coords(e.cell)) + glm::dvec3(e.stu);
}

// Whether parameters lie in the closed cell: a triangle whose corners all do is bounded by that
// cell's own curvature bound (its segments from the centroid to the corners stay inside).
inline bool in_cell(const lattice::LatticeDims& dims, std::uint32_t cell, const glm::dvec3& p) {
    const glm::dvec3 low(dims.cell_coords(cell));
    return glm::all(glm::greaterThanEqual(p, low)) &&
           glm::all(glm::lessThanEqual(p, low + glm::dvec3(1.0)));
}

// A triangle is degenerate when twice its area is at most this fraction of its longest edge
// squared.
inline constexpr double degenerate_area = 1e-9;

struct RefineMeshAccess {
    // Sizes, finite values, indices in range and, when given, embeddings that are valid and map
    // to their positions (within 1e-4 of their cell's size): what the build and assemble()
    // require of the corners and triangles. `name` starts every message.
    static Status validate_input(const lattice::Lattice& lattice, const RefineMeshInput& input,
                                 std::string_view name);

    // A triangle's state from its corners alone: degenerate (welded corners coincide or no
    // area), outside (a corner's welded embedding is outside), disabled (input.refinable says
    // so) or refinable. The build may then make a refinable or disabled triangle non_manifold,
    // and a refinable one outside (its centroid is).
    static RootState corner_state(const RefineMeshInput& input,
                                  std::span<const std::uint32_t> welded_ids,
                                  std::span<const lattice::Embedding> welded_embeddings,
                                  std::size_t triangle);

    // The mesh of `input` (embeddings given) with what the build decided: per corner its welded
    // vertex (corners with bitwise equal positions; ids 0..n-1 all used), per triangle its
    // neighbours across each edge, its state and, when refinable, its rest centroid's embedding
    // (roots' corners and spread are set here, from the input), and the counts of boundary and
    // non-manifold edges. Checks all of it: a welded vertex's corners share one position; links
    // pair up (each names the other, across the same welded edge, between triangles of three
    // distinct welded vertices); states follow corner_state as the build may change it; a
    // refinable triangle's centroid embedding is valid and maps to its rest centroid; unused
    // fields are zero (so a mesh saves to the bytes it was loaded from). Derives the corners
    // (make_refine_vertex, welded corners sharing their group's first embedding), the spreads,
    // the statistics, the diagonal and rest_affine. Messages start with `name`.
    static Result<RefineMesh> assemble(const lattice::Lattice& lattice,
                                       const RefineMeshInput& input,
                                       Vector<std::uint32_t> welded_ids, Vector<RootTriangle> roots,
                                       std::uint32_t boundary_edges,
                                       std::uint32_t non_manifold_edges, std::string_view name);
};

}  // namespace latticeskin::refine::detail
