// Offline: the volumetric mesh of the FEM controller (fem.h) from an object's surface, and the
// nodes that follow the skeleton. Plain functions over arrays; they allocate their results.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/control/fem.h"

namespace latticeskin::control {

struct TetMesh {
    Vector<glm::dvec3> nodes;
    Vector<Tetrahedron> tetrahedra;  // positively oriented
};

struct VoxelOptions {
    // Cube edge as a fraction of the surface's bounding-box diagonal.
    double cell_size = 0.04;
    // The cube edge grows (by 1.25 at a time) until the mesh has at most this many nodes.
    std::uint32_t max_nodes = 3000;
};

// Tetrahedra filling a closed triangle surface (positions and three indices per triangle):
// the surface's bounding box is divided into an integer number of cubes of about cell_size per
// axis (so every node lies within the bounds), a cube is inside when the surface's generalized
// winding number at its centre exceeds 1/2 (which tolerates small holes, open seams and
// overlapping parts), and every inside cube becomes the 6 tetrahedra of its Freudenthal (Kuhn)
// subdivision, which share their faces with the neighbouring cubes' (the mesh is conforming).
// Nodes are numbered in grid order. Fails on indices out of range, non-finite positions, a
// surface that is flat along an axis, or no cube inside; cost: cubes x triangles.
Result<TetMesh> voxel_tetrahedra(std::span<const glm::vec3> positions,
                                 std::span<const std::uint32_t> indices,
                                 const VoxelOptions& options = {});

// A bone from joint a to joint b (a == b: the joint alone).
struct Segment {
    glm::dvec3 a{0.0};
    glm::dvec3 b{0.0};
};

// The nodes within `radius` of some segment, increasing.
Vector<std::uint32_t> nodes_near_segments(std::span<const glm::dvec3> nodes,
                                          std::span<const Segment> segments, double radius);

// `pinned` plus every node of each part of the mesh (tetrahedra connected through faces) that
// the pinned nodes do not hold in place, i.e. where they are fewer than three non-collinear
// nodes (the part would fall, or spin about them, freely); increasing, without repeats.
Vector<std::uint32_t> anchor_free_parts(const TetMesh& mesh, std::span<const std::uint32_t> pinned);

}  // namespace latticeskin::control
