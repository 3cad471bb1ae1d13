// Root motion: the root joint's ground travel and heading come out of the pose and are reported
// per update, continuous across loops and cross-fades; over one loop their composition is the
// clip's own displacement.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/anim/animator.h>
#include <latticeskin/anim/local_to_model.h>

using namespace latticeskin::anim;

namespace {

constexpr float kHalfPi = 1.57079632679f;

// A root ("hips", joint `hips` under an optional parent) and a child. Clips over 1 s, looping:
// 0 "walk": hips x 0 -> 1 at height 0.9; 1 "run": x 0 -> 3; 2 "turn": x 0 -> 2 while turning
// 0 -> 90 degrees about `up` (the hips' parent frame's up axis).
struct Walker {
    std::shared_ptr<const Model> model;
    std::uint32_t hips = 0;
};

Walker walker(bool z_up_parent) {
    auto model = std::make_shared<Model>();
    Walker w;
    glm::vec3 forward(1, 0, 0);
    glm::vec3 height(0, 0.9f, 0);
    glm::vec3 up(0, 1, 0);
    if (z_up_parent) {
        // Like an exporter's Z-up armature: turned -90 degrees about x and scaled by 2, so local
        // (x, y, z) is model (2x, 2z, -2y): the hips walk along local y, up is local z.
        Transform armature;
        armature.rotation = glm::angleAxis(-kHalfPi, glm::vec3(1, 0, 0));
        armature.scale = glm::vec3(2.0f);
        model->skeleton.add_joint("armature", -1, armature);
        w.hips = 1;
        forward = {0, 1, 0};
        height = {0, 0, 0.45f};
        up = {0, 0, 1};
    }
    Transform rest;
    rest.translation = height;
    model->skeleton.add_joint("hips", z_up_parent ? 0 : -1, rest);
    model->skeleton.add_joint("spine", std::int32_t(w.hips), Transform{});
    const float times[] = {0.0f, 1.0f};
    for (const float distance : {1.0f, 3.0f, 2.0f}) {
        AnimationClip clip;
        const glm::vec3 end = height + distance * forward;
        const float translations[] = {height.x, height.y, height.z, end.x, end.y, end.z};
        clip.add_track(TrackPath::translation, Interpolation::linear, w.hips, 3, times,
                       translations);
        if (distance == 2.0f) {
            const glm::quat turned = glm::angleAxis(kHalfPi, up);
            const float rotations[] = {0, 0, 0, 1, turned.x, turned.y, turned.z, turned.w};
            clip.add_track(TrackPath::rotation, Interpolation::linear, w.hips, 4, times, rotations);
        }
        model->clips.push_back(std::move(clip));
    }
    REQUIRE(model->validate().ok());
    w.model = model;
    return w;
}

// The caller's side: world = world * translate(motion) * rotate_y(heading).
glm::mat4 moved(const glm::mat4& world, const RootMotion& motion) {
    return world * glm::translate(glm::mat4(1.0f), motion.translation) *
           glm::rotate(glm::mat4(1.0f), motion.heading, glm::vec3(0, 1, 0));
}

// The world transform of a planar frame (x, z, heading).
glm::mat4 frame(float x, float z, float heading) {
    return moved(glm::mat4(1.0f), RootMotion{glm::vec3(x, 0, z), heading});
}

float max_difference(const glm::mat4& a, const glm::mat4& b) {
    float worst = 0.0f;
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r)
            worst = std::max(worst, std::abs(a[c][r] - b[c][r]));
    }
    return worst;
}

// Composes the root motion of advancing `animator` by `steps`.
glm::mat4 travel(Animator& animator, const std::vector<float>& steps) {
    glm::mat4 world(1.0f);
    for (const float dt : steps) {
        REQUIRE(animator.advance(dt).ok());
        world = moved(world, animator.root_motion());
    }
    return world;
}

// Random steps summing to `total` seconds.
std::vector<float> random_steps(float total, unsigned seed) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> dt(0.001f, 0.09f);
    std::vector<float> steps;
    double sum = 0.0;
    while (sum < total) {
        const float t = std::min(dt(random), float(total - sum));
        steps.push_back(t);
        sum += t;
    }
    return steps;
}

std::vector<glm::mat4> model_matrices(const Model& model, const Pose& pose) {
    std::vector<glm::mat4> matrices(model.skeleton.joint_count());
    const LocalToModelJob job{model.skeleton.parents, pose.locals, matrices, 0};
    REQUIRE(job.run());
    return matrices;
}

}  // namespace

TEST_CASE("root motion: over one loop it composes to the clip's displacement, any steps") {
    for (const bool z_up : {false, true}) {
        CAPTURE(z_up);
        const Walker w = walker(z_up);
        const float scale = z_up ? 2.0f : 1.0f;
        // Walk: 1 along the hips' forward; turn: 2 forward while turning a quarter.
        const glm::mat4 walk_loop = z_up ? frame(0, -2, 0) : frame(1, 0, 0);
        const glm::mat4 turn_loop = z_up ? frame(0, -4, kHalfPi) : frame(2, 0, kHalfPi);
        for (const unsigned seed : {1u, 2u, 3u}) {
            Animator animator(w.model);
            REQUIRE(animator.enable_root_motion(w.hips).ok());
            REQUIRE(animator.play(0).ok());
            CHECK(max_difference(travel(animator, random_steps(1.0f, seed)), walk_loop) <
                  1e-4f * scale);
            REQUIRE(animator.play(2).ok());
            CHECK(max_difference(travel(animator, random_steps(1.0f, seed)), turn_loop) < 1e-4f);
            // A second loop starts where the first ended: the displacement twice.
            CHECK(max_difference(travel(animator, random_steps(2.0f, seed)),
                                 turn_loop * turn_loop) < 2e-4f * scale);
        }
    }
}

TEST_CASE("root motion: continuous across the loop's wrap, and the pose walks in place") {
    for (const bool z_up : {false, true}) {
        CAPTURE(z_up);
        const Walker w = walker(z_up);
        Animator animator(w.model);
        REQUIRE(animator.enable_root_motion(w.hips).ok());
        REQUIRE(animator.play(2).ok());
        const float dt = 1.0f / 60.0f;
        const float step = (z_up ? 4.0f : 2.0f) * dt;
        Pose pose = make_rest_pose(*w.model);
        for (int frame_index = 0; frame_index < 150; ++frame_index) {  // 2.5 loops
            REQUIRE(animator.advance(dt).ok());
            const RootMotion& motion = animator.root_motion();
            CAPTURE(frame_index);
            // Every update, wrap or not, moves the same: straight ahead (in the frame it starts
            // in) and a quarter turn per second.
            CHECK(std::abs(glm::length(motion.translation) - step) < 1e-5f);
            CHECK(std::abs(motion.heading - kHalfPi * dt) < 1e-5f);
            CHECK(motion.translation.y == 0.0f);
            // In place: the hips stay where the clip starts, facing where it starts.
            REQUIRE(animator.evaluate(pose).ok());
            const glm::mat4 hips = model_matrices(*w.model, pose)[w.hips];
            CHECK(glm::length(glm::vec3(hips[3]) - glm::vec3(0, 0.9f, 0)) < 1e-5f);
            const glm::vec3 facing = glm::normalize(glm::vec3(hips * glm::vec4(1, 0, 0, 0)));
            CHECK(glm::length(facing - glm::vec3(1, 0, 0)) < 1e-5f);
        }
    }
}

TEST_CASE("root motion: a cross-fade moves the speed smoothly from one clip's to the other's") {
    const Walker w = walker(false);
    Animator animator(w.model);
    REQUIRE(animator.enable_root_motion(w.hips).ok());
    REQUIRE(animator.play(0, WrapMode::loop, 1.0f, 0.6f).ok());  // 1 m/s
    const float dt = 1.0f / 60.0f;
    float previous = 1.0f;
    for (int frame_index = 0; frame_index < 120; ++frame_index) {
        if (frame_index == 30) REQUIRE(animator.cross_fade(1, 0.5f, WrapMode::loop).ok());
        REQUIRE(animator.advance(dt).ok());
        const float speed = glm::length(animator.root_motion().translation) / dt;
        CAPTURE(frame_index);
        // Weights move by dt / 0.5 per update, the speed by at most (3 - 1) times that.
        CHECK(speed >= previous - 1e-3f);
        CHECK(speed - previous <= 2.0f * dt / 0.5f + 1e-3f);
        previous = speed;
    }
    CHECK(std::abs(previous - 3.0f) < 1e-3f);
}

TEST_CASE("root motion: an update spanning loops, with or without room for its events") {
    const Walker w = walker(false);
    Animator stepped(w.model);
    Animator leaped(w.model);
    Animator silent(w.model, 1, 0);  // no room for events: whole loops are skipped at once
    for (Animator* animator : {&stepped, &leaped, &silent}) {
        REQUIRE(animator->enable_root_motion(w.hips).ok());
        REQUIRE(animator->play(2, WrapMode::loop, 1.0f, 0.25f).ok());
    }
    const glm::mat4 expected = travel(stepped, random_steps(3.5f, 9));
    CHECK(max_difference(travel(leaped, {3.5f}), expected) < 1e-4f);
    CHECK(max_difference(travel(silent, {3.5f}), expected) < 1e-4f);
    CHECK(silent.events_overflowed());
    CHECK(std::abs(silent.layers()[0].time - stepped.layers()[0].time) < 1e-5f);
}

TEST_CASE("root motion: refused for a joint out of range; switching it off restores the pose") {
    const Walker w = walker(false);
    Animator animator(w.model);
    CHECK(animator.enable_root_motion(7).message() == "enable_root_motion: joint 7 of 2");
    REQUIRE(animator.play(0, WrapMode::loop, 1.0f, 0.5f).ok());
    REQUIRE(animator.enable_root_motion(w.hips, false).ok());
    Pose pose = make_rest_pose(*w.model);
    REQUIRE(animator.evaluate(pose).ok());
    CHECK(std::abs(pose.locals[w.hips].translation.x) < 1e-6f);
    animator.disable_root_motion();
    REQUIRE(animator.evaluate(pose).ok());
    CHECK(std::abs(pose.locals[w.hips].translation.x - 0.5f) < 1e-6f);
    REQUIRE(animator.advance(0.1f).ok());
    CHECK(animator.root_motion().translation == glm::vec3(0.0f));
}
