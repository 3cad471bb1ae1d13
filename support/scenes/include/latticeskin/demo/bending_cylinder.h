// The synthetic scene of the gpu benchmark: a tessellated cylinder embedded in
// a box lattice that bends. The cylinder is defined in the lattice's parameter space, so its
// embedding is exact (cell = floor, (s,t,u) = fraction) with no lattice layer needed.
#pragma once

#include <cstdint>

#include <latticeskin/gl/mesh_buffers.h>
#include <glm/glm.hpp>
#include <glm/gtc/type_precision.hpp>
#include "latticeskin/common/memory.h"

namespace latticeskin::demo {

struct BendingCylinder {
    gl::LatticeShape lattice;
    float height = 0;  // of the rest lattice's deformable region, along y
    Vector<glm::vec3> positions, normals, stu, lattice_normals;
    Vector<glm::vec2> uvs;
    Vector<std::uint32_t> cells, indices;
    // With joints: 4 random influences per vertex and joint matrices that turn slowly.
    Vector<glm::u16vec4> joints;
    Vector<glm::vec4> weights;
    Vector<glm::mat4> skinning_matrices;

    gl::VertexStreams streams() const;  // uvs, embedding and (with joints) skin
};

// `rings` x `segments` vertices; the lattice's rest control points form a unit grid centred
// on the y axis, its base at y = 0.
BendingCylinder make_bending_cylinder(int rings, int segments, const gl::LatticeShape& lattice,
                                      std::uint32_t joint_count = 0);

// The lattice bent about the z axis: its y axis becomes an arc of `angle` radians (0: rest).
Vector<glm::vec3> bent_control_points(const gl::LatticeShape& lattice, float angle);

}  // namespace latticeskin::demo
