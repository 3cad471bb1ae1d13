// Building a refinement mesh (paper §5; what it holds: latticeskin/refine/refine_mesh.h): the
// corners welded by rest position, the edge adjacency of the triangles (the forest's roots),
// each triangle's state, and its rest centroid embedded once in the lattice (Newton per
// triangle, the costly part). Offline; a bake stores the result.
#pragma once

#include <string_view>

#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"
#include "latticeskin/refine/refine_mesh.h"

namespace latticeskin::offline {

// Validates the input (sizes, finite values, indices in range, embeddings that map to their
// positions), embeds the corners if no embeddings are given (an undecided corner is
// not_converged), welds, builds the adjacency and embeds every triangle's rest centroid.
// `name` starts every error message. The mesh points to `lattice`, which must outlive it; the
// input is read only. Allocates the mesh; no threads.
Result<refine::RefineMesh> build_refine_mesh(const lattice::Lattice& lattice,
                                             const refine::RefineMeshInput& input,
                                             std::string_view name = "mesh");

}  // namespace latticeskin::offline
