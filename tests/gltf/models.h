// Models built in code for the writer and importer tests.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include <latticeskin/anim/model.h>

namespace latticeskin::test {

// Closed-form skinning: joint "root" at the origin and "elbow" one unit up (nodes 0, 1); node 2
// draws a three-vertex mesh skinned by both, and has a translation of (5, 0, 0) that skinning
// must ignore. Vertex 0 (1,0,0) follows the root, vertex 1 (1,2,0) the elbow, vertex 2 (1,1,0)
// half each; all normals (1,0,0). Clip "bend" turns the elbow from 0 to 90 degrees about z
// between t = 0 and t = 1 (LINEAR).
anim::Model bending_arm();

// Where bending_arm's vertices and normals are with the elbow at `degrees`.
struct ArmPose {
    latticeskin::Vector<glm::vec3> positions;
    latticeskin::Vector<glm::vec3> normals;
};
ArmPose bending_arm_at(float degrees);

// A model using every feature the writer writes: two meshes (one with two primitives, morph
// targets, six influences per vertex, colours, tangents, two UV sets; one rigid with lines),
// a skin, STEP, LINEAR and CUBICSPLINE tracks on every path including weights, a material
// with a texture and a 2x1 PNG, and a scene.
anim::Model everything_model();

// The 2x1 RGBA PNG everything_model() holds: red, then green.
latticeskin::Vector<std::uint8_t> two_pixel_png();

}  // namespace latticeskin::test
