// The paper's Table 1 experiment (§7): a model in a box lattice bent along its y axis by the
// RBF controller of §6.1 on the lattice's corners, refined, with the triangle counts of the
// refined mesh undeformed and deformed and where the added triangles lie along the bend axis.
// The same bend for every model: the 8 corners of a 5 x 8 x 5 box lattice fitted around the
// model (2% of its diagonal of padding) go where control::bend_along_y puts them for a quarter
// turn over the lattice's height, and every other control point follows Eq. 3 (phi(r) = r,
// with the affine term). The models built in code: a 12-triangle cube and a 108-triangle
// bookcase (flat faces, which the bend curves) and a finely tessellated sphere (already fine,
// so it should gain relatively few triangles); latticeskin-table1 runs it on any mesh too.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <glm/vec3.hpp>

#include <latticeskin/common/status.h>
#include <latticeskin/lattice/lattice.h>
#include <latticeskin/refine/refine_instance.h>
#include <latticeskin/refine/refine_mesh.h>
#include "latticeskin/common/memory.h"

#include "latticeskin/scenarios/shapes.h"

namespace latticeskin::scenarios {

inline constexpr lattice::LatticeDims table1_lattice{5, 8, 5};
inline constexpr double table1_angle = 1.5707963267948966;  // radians over the height
inline constexpr std::size_t table1_bins = 10;

struct Table1Row {
    std::string model;
    std::uint32_t undeformed = 0;  // output triangles with the lattice at rest
    std::uint32_t deformed = 0;    // output triangles with the lattice bent
    // Per tenth of the model's rest extent along y, low to high: output triangles whose rest
    // centroid lies there, deformed minus undeformed. The bins sum to deformed - undeformed; a
    // triangle halved across a bin border may move a count to the next bin, so a bin can be
    // slightly negative where almost nothing was added.
    std::array<std::int64_t, table1_bins> added_histogram{};
};

// A bent model and what drawing it needs. The refine mesh points to the lattice and the
// refinement to the mesh (hence the unique_ptrs).
struct Table1Bend {
    Table1Row row;
    std::unique_ptr<lattice::Lattice> lattice;
    std::unique_ptr<refine::RefineMesh> mesh;
    std::unique_ptr<refine::RefineInstance> refinement;  // refined for bent_points
    Vector<glm::vec3> bent_points;                       // the bent lattice's control points
};

// Threshold 3e-4 of the diagonal, depth 2, the split policy; a budget of 0 means 64 x the
// model's triangles.
refine::RefineOptions table1_options();

// Bends one model (rest positions, normals and optional UVs in `mesh`) as above. Fails on a mesh
// the refinement refuses (the message starts with `name`).
Result<Table1Bend> bend_table1_model(const std::string& name, const TriangleMesh& mesh,
                                     const refine::RefineOptions& options = table1_options());

// The cube, the bookcase and the sphere, in that order.
Result<Vector<Table1Row>> run_table1(const refine::RefineOptions& options = table1_options());

// The paper's Table 1.
struct PaperRow {
    const char* model;  // lower case: cube, bookcase, chair, venus
    std::uint32_t undeformed;
    std::uint32_t deformed;
};
std::span<const PaperRow> paper_table1();

}  // namespace latticeskin::scenarios
