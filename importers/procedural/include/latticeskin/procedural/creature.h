// Skinned, animated models built in code: chains of bones with a tube of skin around each
// chain, and a looping clip that swings every joint sinusoidally. The test suite's closed-form
// cases, the project's default asset (what the turntable renders with no file) and the
// benchmark's generated character are all made here, so none of them needs a file.
#pragma once

#include <cstdint>
#include <string>

#include <glm/vec3.hpp>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::procedural {

// A chain of `bones` joints along a straight line, skinned by a tube.
struct Limb {
    std::string name;
    // The joint of an earlier limb this one hangs from (its first ring blends into it), or -1
    // for a root limb. Joints are numbered limb by limb, bone by bone.
    std::int32_t parent_joint = -1;
    glm::vec3 start{0.0f};         // model space, bind pose
    glm::vec3 direction{0, 1, 0};  // along the chain
    float length = 1.0f;
    std::uint32_t bones = 1;
    float radius_start = 0.1f;
    float radius_end = 0.1f;
    std::uint32_t rings_per_bone = 8;
    std::uint32_t sides = 12;
    // Fraction of a bone over which neighbouring bones' weights blend, around each joint.
    float blend = 0.5f;
    // Motion: joint b >= still_bones of the limb turns about swing_axis by
    // offset + amplitude * sin(2 pi t / period + phase + b * phase_per_bone) radians.
    glm::vec3 swing_axis{0, 0, 1};
    std::uint32_t still_bones = 0;
    float offset = 0.0f;
    float amplitude = 0.0f;
    float phase = 0.0f;
    float phase_per_bone = 0.0f;
};

struct CreatureDesc {
    std::string name = "creature";
    Vector<Limb> limbs;
    std::string clip_name = "swing";
    float period = 2.0f;  // seconds; the clip holds one period and loops cleanly
    std::uint32_t keys_per_period = 25;
    glm::vec4 color{0.8f, 0.55f, 0.35f, 1.0f};
};

// One skin over all joints, one mesh with one primitive (closed tubes: capped ends), one clip.
// Fails when the description is inconsistent (a parent joint not yet defined, zero bones...).
Result<anim::Model> build_creature(const CreatureDesc& desc);

// Two bones along +y from the origin (length 2, radius 0.25, joint at y = 1): bone 1 turns
// about z through (0, 1, 0) by pi/4 (1 - cos(pi t)), 0 to 90 degrees at t = 1 and back at
// t = 2; weights blend over 0.75 < y < 1.25. The closed-form case of the tests.
CreatureDesc bending_tube();

// The default asset: a small two-legged, two-armed walker with a head and a tail (13 bones).
CreatureDesc walker();

// A generated character for the benchmark: a segmented body with pairs of two-bone legs, sized
// to about `vertices` vertices and exactly `joints` joints (at least 7): joints - 4 p spine
// bones and p pairs of two-bone legs, p = (joints - max(3, joints / 3)) / 4.
CreatureDesc centipede(std::uint32_t vertices, std::uint32_t joints);

}  // namespace latticeskin::procedural
