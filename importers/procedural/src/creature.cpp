#include "latticeskin/procedural/creature.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "assemble.h"

namespace latticeskin::procedural {

namespace {

constexpr float kPi = 3.14159265358979f;

// Two unit vectors completing `axis` to an orthonormal frame.
void frame_around(const glm::vec3& axis, glm::vec3& u, glm::vec3& v) {
    const glm::vec3 helper = std::abs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    u = glm::normalize(glm::cross(axis, helper));
    v = glm::cross(axis, u);
}

struct Influence {
    std::uint16_t joint[2];
    float weight[2];
};

// Weights along a limb at distance `along` from its start: the bone it lies on, blended with
// the neighbouring bone (or the parent joint, before the first bone's middle) near joints.
Influence influence_at(const Limb& limb, std::uint32_t first_joint, float along) {
    const float bone_length = limb.length / float(limb.bones);
    const float position = std::clamp(along / bone_length, 0.0f, float(limb.bones) - 1e-6f);
    const auto bone = static_cast<std::uint32_t>(position);
    const float f = position - float(bone);  // 0 at the bone's joint, 1 at the next joint
    const float half = 0.5f * limb.blend;
    const auto joint = static_cast<std::uint16_t>(first_joint + bone);
    Influence result{{joint, joint}, {1.0f, 0.0f}};
    if (f < half && half > 0.0f) {
        const bool has_previous = bone > 0 || limb.parent_joint >= 0;
        if (has_previous) {
            const auto previous = static_cast<std::uint16_t>(
                bone > 0 ? first_joint + bone - 1 : std::uint32_t(limb.parent_joint));
            const float w = 0.5f + 0.5f * f / half;  // 0.5 at the joint, 1 at half
            result = {{joint, previous}, {w, 1.0f - w}};
        }
    } else if (f > 1.0f - half && half > 0.0f && bone + 1 < limb.bones) {
        const float w = 0.5f + 0.5f * (1.0f - f) / half;
        result = {{joint, static_cast<std::uint16_t>(joint + 1)}, {w, 1.0f - w}};
    }
    return result;
}

}  // namespace

Result<anim::Model> build_creature(const CreatureDesc& desc) {
    anim::Model model;
    anim::Primitive primitive;
    primitive.influences.per_vertex = 2;
    anim::Skin skin;
    anim::AnimationClip clip;
    clip.name = desc.clip_name;
    Vector<glm::vec3> joint_positions;
    if (desc.limbs.empty()) return invalid_argument(desc.name + ": no limbs");
    if (desc.keys_per_period < 2 || !(desc.period > 0.0f)) {
        return invalid_argument(desc.name + ": needs a positive period and at least 2 keys");
    }

    Vector<float> key_times(desc.keys_per_period);
    for (std::uint32_t k = 0; k < desc.keys_per_period; ++k) {
        key_times[k] = desc.period * float(k) / float(desc.keys_per_period - 1);
    }

    for (std::size_t l = 0; l < desc.limbs.size(); ++l) {
        const Limb& limb = desc.limbs[l];
        const std::string where = format("%s: limbs[%zu]", desc.name.c_str(), l);
        if (limb.bones == 0 || limb.sides < 3 || limb.rings_per_bone == 0 ||
            !(limb.length > 0.0f) || glm::length(limb.direction) == 0.0f) {
            return invalid_argument(where + ": needs bones, 3+ sides, rings, length, direction");
        }
        if (limb.parent_joint >= std::int32_t(joint_positions.size())) {
            return invalid_argument(where + ": parent joint not defined yet");
        }
        const glm::vec3 axis = glm::normalize(limb.direction);
        const auto first_joint = static_cast<std::uint32_t>(joint_positions.size());
        const float bone_length = limb.length / float(limb.bones);
        for (std::uint32_t b = 0; b < limb.bones; ++b) {
            const glm::vec3 position = limb.start + axis * (bone_length * float(b));
            const std::int32_t parent =
                b == 0 ? limb.parent_joint : std::int32_t(first_joint + b - 1);
            anim::Transform rest;
            rest.translation =
                parent < 0 ? position : position - joint_positions[std::size_t(parent)];
            const std::uint32_t joint =
                model.skeleton.add_joint(format("%s%u", limb.name.c_str(), b), parent, rest);
            joint_positions.push_back(position);
            skin.joints.push_back(joint);
            skin.inverse_bind_matrices.push_back(glm::translate(glm::mat4(1.0f), -position));
            if (b >= limb.still_bones && (limb.amplitude != 0.0f || limb.offset != 0.0f)) {
                Vector<float> rotations;
                for (const float t : key_times) {
                    const float angle =
                        limb.offset +
                        limb.amplitude * std::sin(2.0f * kPi * t / desc.period + limb.phase +
                                                  float(b) * limb.phase_per_bone);
                    const glm::quat q = glm::angleAxis(angle, glm::normalize(limb.swing_axis));
                    rotations.insert(rotations.end(), {q.x, q.y, q.z, q.w});
                }
                clip.add_track(anim::TrackPath::rotation, anim::Interpolation::linear, joint, 4,
                               key_times, rotations);
            }
        }

        // The tube: rings along the limb, then a cap at each end (own vertices, flat normals).
        glm::vec3 u, v;
        frame_around(axis, u, v);
        const std::uint32_t rings = limb.rings_per_bone * limb.bones + 1;
        const auto ring_base = static_cast<std::uint32_t>(primitive.positions.size());
        const auto add_vertex = [&](const glm::vec3& p, const glm::vec3& n, const glm::vec2& uv,
                                    float along) {
            primitive.positions.push_back(p);
            primitive.normals.push_back(n);
            primitive.uv0.push_back(uv);
            const Influence influence = influence_at(limb, first_joint, along);
            primitive.influences.joints.insert(primitive.influences.joints.end(),
                                               {influence.joint[0], influence.joint[1]});
            primitive.influences.weights.insert(primitive.influences.weights.end(),
                                                {influence.weight[0], influence.weight[1]});
        };
        const auto radius_at = [&](float along) {
            return limb.radius_start + (limb.radius_end - limb.radius_start) * along / limb.length;
        };
        for (std::uint32_t r = 0; r < rings; ++r) {
            const float along = limb.length * float(r) / float(rings - 1);
            const float radius = radius_at(along);
            for (std::uint32_t s = 0; s < limb.sides; ++s) {
                const float angle = 2.0f * kPi * float(s) / float(limb.sides);
                const glm::vec3 radial = std::cos(angle) * u + std::sin(angle) * v;
                add_vertex(limb.start + axis * along + radial * radius, radial,
                           {float(s) / float(limb.sides), along / limb.length}, along);
            }
        }
        const auto ring_vertex = [&](std::uint32_t r, std::uint32_t s) {
            return ring_base + r * limb.sides + s % limb.sides;
        };
        for (std::uint32_t r = 0; r + 1 < rings; ++r) {
            for (std::uint32_t s = 0; s < limb.sides; ++s) {
                const std::uint32_t a = ring_vertex(r, s), b = ring_vertex(r, s + 1);
                const std::uint32_t c = ring_vertex(r + 1, s + 1), d = ring_vertex(r + 1, s);
                primitive.indices.insert(primitive.indices.end(), {a, b, c, a, c, d});
            }
        }
        for (const bool far_end : {false, true}) {
            const float along = far_end ? limb.length : 0.0f;
            const glm::vec3 normal = far_end ? axis : -axis;
            const glm::vec3 centre = limb.start + axis * along;
            const auto cap_base = static_cast<std::uint32_t>(primitive.positions.size());
            add_vertex(centre, normal, {0.5f, far_end ? 1.0f : 0.0f}, along);
            for (std::uint32_t s = 0; s < limb.sides; ++s) {
                add_vertex(primitive.positions[ring_vertex(far_end ? rings - 1 : 0, s)], normal,
                           {float(s) / float(limb.sides), far_end ? 1.0f : 0.0f}, along);
            }
            for (std::uint32_t s = 0; s < limb.sides; ++s) {
                const std::uint32_t a = cap_base + 1 + s;
                const std::uint32_t b = cap_base + 1 + (s + 1) % limb.sides;
                // Outward winding: counter-clockwise seen from outside.
                if (far_end) {
                    primitive.indices.insert(primitive.indices.end(), {cap_base, a, b});
                } else {
                    primitive.indices.insert(primitive.indices.end(), {cap_base, b, a});
                }
            }
        }
    }

    LATTICESKIN_RETURN_IF_ERROR(assemble_model(model, std::move(primitive), std::move(skin),
                                               std::move(clip), desc.name, desc.color));
    return model;
}

CreatureDesc bending_tube() {
    CreatureDesc desc;
    desc.name = "bending tube";
    desc.clip_name = "bend";
    Limb tube;
    tube.name = "tube";
    tube.length = 2.0f;
    tube.bones = 2;
    tube.radius_start = tube.radius_end = 0.25f;
    tube.rings_per_bone = 10;
    tube.sides = 16;
    tube.swing_axis = {0, 0, 1};
    tube.still_bones = 1;
    tube.offset = 0.25f * kPi;
    tube.amplitude = 0.25f * kPi;
    tube.phase = -0.5f * kPi;
    desc.limbs.push_back(tube);
    desc.period = 2.0f;
    desc.keys_per_period = 41;
    return desc;
}

CreatureDesc walker() {
    CreatureDesc desc;
    desc.name = "walker";
    desc.clip_name = "walk";
    desc.period = 1.2f;
    const auto limb = [](const char* name, std::int32_t parent, glm::vec3 start, glm::vec3 dir,
                         float length, std::uint32_t bones, float r0, float r1) {
        Limb l;
        l.name = name;
        l.parent_joint = parent;
        l.start = start;
        l.direction = dir;
        l.length = length;
        l.bones = bones;
        l.radius_start = r0;
        l.radius_end = r1;
        l.rings_per_bone = 6;
        l.sides = 14;
        l.swing_axis = {1, 0, 0};
        return l;
    };
    // Joints: body 0-2 (hips, belly, chest), legs 3-4 and 5-6, arms 7-8 and 9-10, tail 11,
    // head 12.
    Limb body = limb("body", -1, {0, 0.9f, 0}, {0, 1, 0}, 0.9f, 3, 0.22f, 0.14f);
    body.swing_axis = {0, 1, 0};
    body.amplitude = 0.12f;
    desc.limbs.push_back(body);
    for (const float side : {-1.0f, 1.0f}) {
        Limb leg = limb(side < 0 ? "left_leg" : "right_leg", 0, {0.11f * side, 0.95f, 0},
                        {0, -1, 0}, 0.9f, 2, 0.09f, 0.06f);
        leg.amplitude = 0.45f;
        leg.phase = side < 0 ? 0.0f : kPi;
        leg.phase_per_bone = -0.8f;
        desc.limbs.push_back(leg);
    }
    for (const float side : {-1.0f, 1.0f}) {
        Limb arm = limb(side < 0 ? "left_arm" : "right_arm", 1, {0.2f * side, 1.55f, 0},
                        {side, -0.35f, 0}, 0.55f, 2, 0.06f, 0.045f);
        arm.amplitude = 0.5f;
        arm.phase = side < 0 ? kPi : 0.0f;
        arm.phase_per_bone = 0.6f;
        desc.limbs.push_back(arm);
    }
    Limb tail = limb("tail", 0, {0, 0.95f, -0.15f}, {0, -0.3f, -1}, 0.5f, 1, 0.05f, 0.02f);
    tail.swing_axis = {0, 1, 0};
    tail.amplitude = 0.6f;
    desc.limbs.push_back(tail);
    Limb head = limb("head", 2, {0, 1.83f, 0}, {0, 1, 0.1f}, 0.26f, 1, 0.12f, 0.1f);
    head.swing_axis = {0, 0, 1};
    head.amplitude = 0.15f;
    head.phase = 0.5f * kPi;
    desc.limbs.push_back(head);
    return desc;
}

CreatureDesc centipede(std::uint32_t vertices, std::uint32_t joints) {
    CreatureDesc desc;
    desc.name = "centipede";
    desc.clip_name = "crawl";
    desc.period = 1.5f;
    const std::uint32_t pairs = (joints - std::max(3u, joints / 3)) / 4;
    const std::uint32_t spine_bones = joints - 4 * pairs;
    const std::uint32_t sides = 16;
    // Each limb has (rings_per_bone * bones + 1) rings plus two caps of sides + 1 vertices.
    const std::uint32_t limbs = 1 + 2 * pairs;
    const std::uint32_t bones = spine_bones + 4 * pairs;
    const double per_ring = sides;
    const double fixed = double(limbs) * (per_ring + 2.0 * (sides + 1));
    const auto rings_per_bone = static_cast<std::uint32_t>(
        std::max(1.0, std::round((double(vertices) - fixed) / (per_ring * double(bones)))));

    Limb spine;
    spine.name = "spine";
    spine.start = {0, 0.3f, -0.5f * float(spine_bones) * 0.2f};
    spine.direction = {0, 0, 1};
    spine.length = 0.2f * float(spine_bones);
    spine.bones = spine_bones;
    spine.radius_start = spine.radius_end = 0.08f;
    spine.rings_per_bone = rings_per_bone;
    spine.sides = sides;
    spine.swing_axis = {0, 1, 0};
    spine.amplitude = 0.08f;
    spine.phase_per_bone = 0.5f;
    desc.limbs.push_back(spine);
    for (std::uint32_t p = 0; p < pairs; ++p) {
        // Legs hang from evenly spread spine joints.
        const std::uint32_t joint = (p * spine_bones) / pairs;
        for (const float side : {-1.0f, 1.0f}) {
            Limb leg;
            leg.name = format("leg%u%c", p, side < 0 ? 'l' : 'r');
            leg.parent_joint = std::int32_t(joint);
            leg.start = spine.start + glm::vec3(0.07f * side, -0.02f, 0.2f * float(joint) + 0.1f);
            leg.direction = {side, -0.8f, 0};
            leg.length = 0.3f;
            leg.bones = 2;
            leg.radius_start = 0.03f;
            leg.radius_end = 0.02f;
            leg.rings_per_bone = rings_per_bone;
            leg.sides = sides;
            leg.swing_axis = {0, 0, 1};
            leg.amplitude = 0.3f;
            leg.phase = float(p) * 0.7f + (side < 0 ? 0.0f : kPi);
            desc.limbs.push_back(leg);
        }
    }
    return desc;
}

}  // namespace latticeskin::procedural
