// A skinned character whose surface is made in code: the zero set of a smooth union of tapered
// capsules (torso, head, limbs), polygonised by marching tetrahedra into one closed, manifold,
// consistently wound mesh with outward normals, coarsened by edge collapses and relaxed onto the
// surface, skinned by its bones with smooth weights, and a looping clip. Unlike the tubes of
// creature.h, its limbs grow out of the torso without seams and every joint bends a continuous
// surface: the project's default asset (what the turntable renders with no file), coarse enough
// that the refinement visibly subdivides the joints as they bend.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::procedural {

// One piece of flesh: the points within radius(s) of the segment a..b, the radius going
// linearly from radius_a to radius_b along it (a capsule, tapered).
struct BodyPart {
    glm::vec3 a{0.0f};
    glm::vec3 b{0.0f, 1.0f, 0.0f};
    float radius_a = 0.1f;
    float radius_b = 0.1f;
};

// One joint of the skeleton and the segment its skin weights measure distances to.
struct BodyBone {
    std::string name;
    std::int32_t parent = -1;  // an earlier bone, or -1 for the root
    glm::vec3 head{0.0f};      // the joint, model space, bind pose
    glm::vec3 tail{0.0f, 0.1f, 0.0f};
    // Motion: the joint turns about swing_axis (its bind frame, the model's axes) by
    // offset + amplitude * sin(2 pi t / period + phase) radians.
    glm::vec3 swing_axis{1.0f, 0.0f, 0.0f};
    float offset = 0.0f;
    float amplitude = 0.0f;
    float phase = 0.0f;
};

struct ImplicitBodyDesc {
    std::string name = "body";
    Vector<BodyPart> parts;
    // The smooth union's blend distance (polynomial smooth minimum): parts closer than this
    // merge with a fillet; 0 is the plain union.
    float smoothing = 0.05f;
    // Edge of the polygonisation grid's cells: the mesh has about 4 vertices per cell-sized
    // square of surface, and features thinner than about two cells may be lost.
    float cell = 0.03f;
    // Edge collapses then coarsen the mesh to about this many edges around each part, edges
    // as long across as around (0: no collapses, marching tetrahedra's mesh as it is)...
    float segments_around = 8.0f;
    // ... but no longer than this where parts are thick (the torso's and head's silhouettes).
    float longest_edge = 0.06f;
    // Umbrella smoothing steps, each followed by a projection back onto the surface: they
    // even out marching tetrahedra's slivers without moving the surface.
    std::uint32_t relax_iterations = 3;
    Vector<BodyBone> bones;  // at least one
    std::string clip_name = "walk";
    float period = 1.2f;  // seconds; the clip holds one period and loops cleanly
    std::uint32_t keys_per_period = 25;
    glm::vec4 color{0.85f, 0.6f, 0.45f, 1.0f};
};

// The signed field whose zero set is the body's surface: negative inside, about the distance
// to the surface near it (exact for one untapered part), smooth where parts merge.
float implicit_body_field(std::span<const BodyPart> parts, float smoothing, const glm::vec3& p);

// One skin over all bones, one mesh with one primitive (a closed genus-0 surface when the
// parts form a tree that the grid resolves), one clip (none when nothing moves). Weights: up to
// 4 bones per vertex, falling off as the inverse fourth power of the distance to each bone's
// segment, among the bones the vertex sees through the body's inside (so a thigh does not pull
// the other thigh), normalised, heaviest first. Deterministic: in one build, the same description
// gives the same bytes. Fails naming the element when the description is inconsistent (no parts or
// bones, a parent not defined earlier, a non-positive radius, cell or longest edge, a non-finite
// value) or its surface is empty or would need more than 2^21 grid points. Allocates what it
// returns and its working grid (a few MB); no shared state, so any thread may call it.
Result<anim::Model> build_implicit_body(const ImplicitBodyDesc& desc);

// The default asset: a rounded figure 1.8 units tall (y up, facing +z, A-posed) with hips,
// chest, head, two arms (upper arm, forearm) and two legs (thigh, shin, foot): 13 bones, walking
// in place with arm swing: hips and shoulders swing, knees and elbows bend. 882 vertices (1,760
// triangles) from a 0.03 grid.
ImplicitBodyDesc default_body();

}  // namespace latticeskin::procedural
