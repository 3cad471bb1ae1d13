#include "latticeskin/anim/ik.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "latticeskin/anim/sampling.h"
#include "latticeskin/common/finite.h"

namespace latticeskin::anim {

namespace {

constexpr float kPi = 3.14159265358979f;

bool finite_nonzero(const glm::vec3& v) {
    return is_finite(v) && glm::dot(v, v) > 0.0f;
}

// Whether `ancestor` is a strict ancestor of `joint`, walking up parents that come first.
bool descends(std::span<const std::int32_t> parents, std::uint32_t joint, std::uint32_t ancestor) {
    std::int64_t j = joint;
    while (j > std::int64_t(ancestor)) {
        const std::int32_t parent = parents[std::size_t(j)];
        if (parent >= j) return false;  // not parents-first: no answer
        j = parent;
    }
    return j == std::int64_t(ancestor) && joint != ancestor;
}

// The rotation of a model matrix with uniform scale.
glm::quat rotation_of(const glm::mat4& m) {
    const glm::mat3 axes(glm::normalize(glm::vec3(m[0])), glm::normalize(glm::vec3(m[1])),
                         glm::normalize(glm::vec3(m[2])));
    return glm::normalize(glm::quat_cast(axes));
}

// The shortest rotation taking unit vector a to unit vector b (any half turn when opposite).
glm::quat rotation_between(const glm::vec3& a, const glm::vec3& b) {
    const float c = glm::dot(a, b);
    if (c < -1.0f + 1e-6f) {
        const glm::vec3 other = std::abs(a.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        return glm::angleAxis(kPi, glm::normalize(glm::cross(a, other)));
    }
    const glm::vec3 axis = glm::cross(a, b);
    return glm::normalize(glm::quat(1.0f + c, axis.x, axis.y, axis.z));
}

// The part of v perpendicular to unit axis a.
glm::vec3 across(const glm::vec3& v, const glm::vec3& a) {
    return v - glm::dot(v, a) * a;
}

// The turn about unit axis a that takes v's perpendicular part to w's (0 if either vanishes).
float twist_angle(const glm::vec3& v, const glm::vec3& w, const glm::vec3& a) {
    const glm::vec3 pv = across(v, a);
    const glm::vec3 pw = across(w, a);
    if (glm::dot(pv, pv) < 1e-12f || glm::dot(pw, pw) < 1e-12f) return 0.0f;
    return std::atan2(glm::dot(a, glm::cross(pv, pw)), glm::dot(pv, pw));
}

glm::quat scaled(const glm::quat& q, float weight) {
    if (weight == 1.0f) return q;
    return slerp_shortest(glm::quat(1.0f, 0.0f, 0.0f, 0.0f), q, weight);
}

// A model-space turn q of a joint whose model rotation is r, as the factor its local rotation
// takes on the right.
glm::quat local_correction(const glm::quat& r, const glm::quat& q) {
    return glm::normalize(glm::conjugate(r) * q * r);
}

Status check_weights(float weight, const char* job) {
    if (!(weight >= 0.0f && weight <= 1.0f))
        return invalid_argument(format("%s: weight %g is not within [0, 1]", job, double(weight)));
    return {};
}

}  // namespace

// Two-bone IK.

Status TwoBoneIkJob::validate() const {
    const std::size_t count = model.size();
    if (locals.size() != count || parents.size() != count) {
        return invalid_argument(
            format("two-bone IK job: %zu model matrices, %zu locals, %zu "
                   "parents",
                   count, locals.size(), parents.size()));
    }
    if (start_joint >= count || mid_joint >= count || end_joint >= count) {
        return invalid_argument(format("two-bone IK job: joints %u, %u, %u of %zu", start_joint,
                                       mid_joint, end_joint, count));
    }
    if (!descends(parents, mid_joint, start_joint) || !descends(parents, end_joint, mid_joint)) {
        return invalid_argument(
            format("two-bone IK job: joint %u must descend from %u, and %u "
                   "from %u",
                   mid_joint, start_joint, end_joint, mid_joint));
    }
    if (!is_finite(target) || !is_finite(pole) || !finite_nonzero(mid_axis)) {
        return invalid_argument("two-bone IK job: target or pole not finite, or mid axis zero");
    }
    LATTICESKIN_RETURN_IF_ERROR(check_weights(weight, "two-bone IK job"));
    if (!(soft > 0.0f && soft <= 1.0f)) {
        return invalid_argument(
            format("two-bone IK job: soft %g is not within (0, 1]", double(soft)));
    }
    return {};
}

bool TwoBoneIkJob::run() const {
    const std::size_t count = model.size();
    if (locals.size() != count || start_joint >= count || mid_joint >= count ||
        end_joint >= count || !is_finite(target) || !is_finite(pole) || !finite_nonzero(mid_axis) ||
        !(weight >= 0.0f && weight <= 1.0f) || !(soft > 0.0f && soft <= 1.0f)) {
        return false;
    }
    const glm::vec3 s(model[start_joint][3]);
    const glm::vec3 m(model[mid_joint][3]);
    const glm::vec3 e(model[end_joint][3]);
    const glm::vec3 u = s - m;
    const glm::vec3 v = e - m;
    const float upper = glm::length(u);
    const float lower = glm::length(v);
    const float length = upper + lower;
    const glm::vec3 to_target = target - s;
    const float wanted = glm::length(to_target);
    if (reached != nullptr) *reached = false;
    if (weight == 0.0f) return true;
    if (!(upper > 1e-6f * length) || !(lower > 1e-6f * length) || !(wanted > 1e-6f * length)) {
        return true;  // no chain, or the target on the start joint: nothing to solve
    }

    // The distance to span: softened, then clamped to what the bones can reach.
    float distance = wanted;
    const float soft_from = soft * length;
    if (soft < 1.0f && distance > soft_from) {
        const float room = length - soft_from;
        distance = length - room * std::exp(-(distance - soft_from) / room);
    }
    distance = std::clamp(distance, std::abs(upper - lower), length);

    // The hinge angle phi: turning v about n by phi gives u.v(phi) = A + B cos(phi) + C sin(phi),
    // and |u - v(phi)| = distance needs u.v(phi) = (upper^2 + lower^2 - distance^2) / 2.
    const glm::vec3 n = glm::normalize(glm::mat3(model[mid_joint]) * mid_axis);
    const glm::vec3 v_along = glm::dot(v, n) * n;
    const glm::vec3 v_across = v - v_along;
    const float a_term = glm::dot(u, v_along);
    const float b_term = glm::dot(u, v_across);
    const float c_term = glm::dot(u, glm::cross(n, v_across));
    const float radius = std::sqrt(b_term * b_term + c_term * c_term);
    float phi = 0.0f;
    if (radius > 1e-9f * upper * lower) {
        const float wanted_dot = 0.5f * (upper * upper + lower * lower - distance * distance);
        const float k = std::clamp((wanted_dot - a_term) / radius, -1.0f, 1.0f);
        const float alpha = std::atan2(c_term, b_term);
        const float spread = std::acos(k);
        const float first = std::remainder(alpha + spread, 2.0f * kPi);
        const float second = std::remainder(alpha - spread, 2.0f * kPi);
        const float a1 = std::abs(first);
        const float a2 = std::abs(second);
        phi = a1 < a2 - 1e-6f ? first : (a2 < a1 - 1e-6f ? second : std::max(first, second));
    }
    const glm::quat hinge = glm::angleAxis(phi, n);
    const glm::vec3 end_bent = m + hinge * v;

    // The start joint: swing the bent end onto the line to the target, then turn about that
    // line so that the mid joint is on the pole's side.
    const glm::vec3 direction = to_target / wanted;
    const glm::vec3 end_from_start = end_bent - s;
    const float end_distance = glm::length(end_from_start);
    if (!(end_distance > 1e-6f * length)) return true;
    const glm::quat swing = rotation_between(end_from_start / end_distance, direction);
    const glm::vec3 mid_swung = swing * (m - s);
    const glm::quat twist = glm::angleAxis(twist_angle(mid_swung, pole, direction), direction);
    const glm::quat start_turn = scaled(twist * swing, weight);

    const glm::quat start_rotation = rotation_of(model[start_joint]);
    Transform& start = locals[start_joint];
    Transform& mid = locals[mid_joint];
    mid.rotation =
        glm::normalize(mid.rotation * glm::angleAxis(weight * phi, glm::normalize(mid_axis)));
    start.rotation = glm::normalize(start.rotation * local_correction(start_rotation, start_turn));
    if (reached != nullptr) {
        const glm::vec3 end_final = s + start_turn * (m + glm::angleAxis(weight * phi, n) * v - s);
        *reached = glm::length(end_final - target) <= 1e-4f * length;
    }
    return true;
}

// Aim.

Status AimJob::validate() const {
    const std::size_t count = model.size();
    if (locals.size() != count || parents.size() != count) {
        return invalid_argument(format("aim job: %zu model matrices, %zu locals, %zu parents",
                                       count, locals.size(), parents.size()));
    }
    if (chain.empty() || chain.size() > kMaxAimChain) {
        return invalid_argument(
            format("aim job: a chain of %zu joints (1 to %zu)", chain.size(), kMaxAimChain));
    }
    for (std::size_t i = 0; i < chain.size(); ++i) {
        if (chain[i] >= count) {
            return invalid_argument(
                format("aim job: chain[%zu] is joint %u of %zu", i, chain[i], count));
        }
        if (i > 0 && !descends(parents, chain[i], chain[i - 1])) {
            return invalid_argument(
                format("aim job: chain[%zu] (joint %u) does not descend from "
                       "chain[%zu] (joint %u)",
                       i, chain[i], i - 1, chain[i - 1]));
        }
    }
    if (!is_finite(target) || !finite_nonzero(forward) || !is_finite(up) || !is_finite(offset) ||
        !is_finite(pole)) {
        return invalid_argument("aim job: target, up, offset or pole not finite, or forward zero");
    }
    LATTICESKIN_RETURN_IF_ERROR(check_weights(weight, "aim job"));
    if (!(chain_share > 0.0f && chain_share <= 1.0f)) {
        return invalid_argument(
            format("aim job: chain share %g is not within (0, 1]", double(chain_share)));
    }
    return {};
}

bool AimJob::run() const {
    const std::size_t count = model.size();
    const std::size_t n = chain.size();
    if (locals.size() != count || n == 0 || n > kMaxAimChain || !is_finite(target) ||
        !finite_nonzero(forward) || !is_finite(up) || !is_finite(offset) || !is_finite(pole) ||
        !(weight >= 0.0f && weight <= 1.0f) || !(chain_share > 0.0f && chain_share <= 1.0f)) {
        return false;
    }
    for (const std::uint32_t joint : chain) {
        if (joint >= count) return false;
    }
    if (reached != nullptr) *reached = false;
    if (weight == 0.0f) return true;
    // The chain as it turns: each joint's position and rotation, and the last joint's ray.
    glm::vec3 position[kMaxAimChain];
    glm::quat rotation[kMaxAimChain];
    for (std::size_t i = 0; i < n; ++i) {
        position[i] = glm::vec3(model[chain[i]][3]);
        rotation[i] = rotation_of(model[chain[i]]);
    }
    const glm::mat4& last = model[chain[n - 1]];
    glm::vec3 origin = glm::vec3(last * glm::vec4(offset, 1.0f));
    glm::vec3 ray = glm::normalize(glm::mat3(last) * forward);
    glm::vec3 up_axis = glm::mat3(last) * up;

    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 pivot = position[i];
        const glm::vec3 to_target = target - pivot;
        const float reach = glm::length(to_target);
        if (!(reach > 1e-6f)) break;
        // The point of the ray's line at the target's distance from the pivot, ahead of the
        // line's nearest point, is what must turn onto the target.
        const glm::vec3 from_pivot = origin - pivot;
        const glm::vec3 nearest = from_pivot - glm::dot(from_pivot, ray) * ray;
        const float miss = glm::length(nearest);
        glm::vec3 aimed = ray;
        if (miss < reach) aimed = (nearest + std::sqrt(reach * reach - miss * miss) * ray) / reach;
        const glm::vec3 direction = to_target / reach;
        glm::quat turn = rotation_between(glm::normalize(aimed), direction);
        const bool last_joint = i + 1 == n;
        if (last_joint && glm::dot(pole, pole) > 0.0f && glm::dot(up_axis, up_axis) > 0.0f) {
            turn = glm::angleAxis(twist_angle(turn * up_axis, pole, direction), direction) * turn;
        }
        turn = scaled(turn, (last_joint ? 1.0f : chain_share) * weight);
        Transform& local = locals[chain[i]];
        local.rotation = glm::normalize(local.rotation * local_correction(rotation[i], turn));
        for (std::size_t j = i; j < n; ++j) {
            position[j] = pivot + turn * (position[j] - pivot);
            rotation[j] = glm::normalize(turn * rotation[j]);
        }
        origin = pivot + turn * (origin - pivot);
        ray = turn * ray;
        up_axis = turn * up_axis;
    }
    if (reached != nullptr) {
        const glm::vec3 to_target = target - origin;
        const float along = glm::dot(to_target, ray);
        *reached = along > 0.0f && glm::length(to_target - along * ray) <=
                                       1e-4f * std::max(1.0f, glm::length(to_target));
    }
    return true;
}

}  // namespace latticeskin::anim
