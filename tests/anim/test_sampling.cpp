#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <latticeskin/anim/sampling.h>

using namespace latticeskin::anim;

namespace {

// One SamplingJob over a whole pose, checked first.
bool sample_into(const AnimationClip& clip, float time, ClipCursor* cursor, Pose& pose) {
    SamplingJob job;
    job.clip = &clip;
    job.time = time;
    job.cursor = cursor;
    job.locals = pose.locals;
    job.morph_weights = pose.morph_weights;
    return job.validate().ok() && job.run();
}

// One joint and one clip whose tracks the test adds.
struct OneJoint {
    Model model;
    OneJoint() { model.skeleton.add_joint("joint", -1, Transform{}); }
    AnimationClip& clip() {
        if (model.clips.empty()) model.clips.emplace_back();
        return model.clips[0];
    }
    Pose sample(float time) {
        Pose pose = make_rest_pose(model);
        REQUIRE(sample_into(model.clips[0], time, nullptr, pose));
        return pose;
    }
};

glm::quat about_z(float degrees) {
    return glm::angleAxis(glm::radians(degrees), glm::vec3(0, 0, 1));
}

// The rotation a quaternion stands for (q and -q alike).
glm::mat3 rotation_of(const glm::quat& q) {
    return glm::mat3_cast(q);
}

float max_difference(const glm::mat3& a, const glm::mat3& b) {
    float worst = 0.0f;
    for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r)
            worst = std::max(worst, std::abs(a[c][r] - b[c][r]));
    }
    return worst;
}

// Reference slerp in double with trigonometry (the spec's formula).
glm::dquat reference_slerp(glm::dquat a, glm::dquat b, double t) {
    double dot = glm::dot(a, b);
    if (dot < 0) {
        b = -b;
        dot = -dot;
    }
    const double angle = std::acos(std::min(dot, 1.0));
    if (angle < 1e-9) return a;
    return (std::sin((1 - t) * angle) / std::sin(angle)) * a +
           (std::sin(t * angle) / std::sin(angle)) * b;
}

}  // namespace

TEST_CASE("STEP holds key k until the next key time, and clamps outside the keys") {
    OneJoint fixture;
    const float times[] = {0.5f, 1.0f, 2.0f};
    const float values[] = {1, 0, 0, 2, 0, 0, 3, 0, 0};
    fixture.clip().add_track(TrackPath::translation, Interpolation::step, 0, 3, times, values);
    CHECK(fixture.clip().duration == 2.0f);
    CHECK(fixture.sample(-1.0f).locals[0].translation.x == 1.0f);  // before the first key
    CHECK(fixture.sample(0.75f).locals[0].translation.x == 1.0f);
    CHECK(fixture.sample(1.0f).locals[0].translation.x == 2.0f);  // exactly at a key
    CHECK(fixture.sample(1.999f).locals[0].translation.x == 2.0f);
    CHECK(fixture.sample(2.0f).locals[0].translation.x == 3.0f);
    CHECK(fixture.sample(9.0f).locals[0].translation.x == 3.0f);  // after the last key
}

TEST_CASE("LINEAR interpolates translations and scales component-wise") {
    OneJoint fixture;
    const float times[] = {0.0f, 2.0f};
    const float translations[] = {0, 0, 0, 4, 8, -4};
    const float scales[] = {1, 1, 1, 3, 5, 1};
    fixture.clip().add_track(TrackPath::translation, Interpolation::linear, 0, 3, times,
                             translations);
    fixture.clip().add_track(TrackPath::scale, Interpolation::linear, 0, 3, times, scales);
    const Pose pose = fixture.sample(0.5f);  // a quarter of the way
    CHECK(pose.locals[0].translation == glm::vec3(1, 2, -1));
    CHECK(pose.locals[0].scale == glm::vec3(1.5f, 2, 1));
}

TEST_CASE("LINEAR rotations slerp: halfway from identity to 90 degrees about z is 45 degrees") {
    OneJoint fixture;
    const float times[] = {0.0f, 1.0f};
    const glm::quat end = about_z(90);
    const float values[] = {0, 0, 0, 1, end.x, end.y, end.z, end.w};
    fixture.clip().add_track(TrackPath::rotation, Interpolation::linear, 0, 4, times, values);
    const glm::quat q = fixture.sample(0.5f).locals[0].rotation;
    CHECK(std::abs(q.z - std::sin(glm::radians(22.5f))) < 1e-6f);
    CHECK(std::abs(q.w - std::cos(glm::radians(22.5f))) < 1e-6f);
    // A third of the way: 30 degrees (slerp is uniform in angle, nlerp would not be).
    CHECK(max_difference(rotation_of(fixture.sample(1.0f / 3.0f).locals[0].rotation),
                         rotation_of(about_z(30))) < 1e-6f);
}

TEST_CASE("slerp takes the shortest path when the next key is the negated quaternion") {
    OneJoint fixture;
    const float times[] = {0.0f, 1.0f};
    const glm::quat end = -about_z(90);  // the same rotation, other hemisphere
    const float values[] = {0, 0, 0, 1, end.x, end.y, end.z, end.w};
    fixture.clip().add_track(TrackPath::rotation, Interpolation::linear, 0, 4, times, values);
    // The long way would pass through 225 degrees about z at t = 0.5.
    CHECK(max_difference(rotation_of(fixture.sample(0.5f).locals[0].rotation),
                         rotation_of(about_z(45))) < 1e-6f);
    CHECK(max_difference(rotation_of(slerp_shortest(glm::quat(1, 0, 0, 0), end, 0.5f)),
                         rotation_of(about_z(45))) < 1e-6f);
}

TEST_CASE("slerp_shortest matches the trigonometric slerp to float precision") {
    std::mt19937 random(5);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
        const glm::dquat a =
            glm::normalize(glm::dquat(unit(random), unit(random), unit(random), unit(random)));
        const glm::dquat b =
            glm::normalize(glm::dquat(unit(random), unit(random), unit(random), unit(random)));
        const double t = (unit(random) + 1.0) / 2.0;
        const glm::dquat expected = reference_slerp(a, b, t);
        const glm::quat actual = slerp_shortest(glm::quat(a), glm::quat(b), float(t));
        for (int c = 0; c < 4; ++c)
            worst = std::max(worst, std::abs(double(actual[c]) - expected[c]));
    }
    CHECK(worst < 1e-6);
    // Exact at the ends.
    const glm::quat a = glm::normalize(glm::quat(0.3f, 0.4f, -0.5f, 0.6f));
    const glm::quat b = glm::normalize(glm::quat(-0.1f, 0.7f, 0.2f, 0.3f));
    CHECK(slerp_shortest(a, b, 0.0f) == a);
}

TEST_CASE("CUBICSPLINE evaluates glTF's Hermite spline with tangents scaled by the interval") {
    OneJoint fixture;
    // Keys at 0 and 2; x: value 0 -> 1, out-tangent of key 0 = 3, in-tangent of key 1 = -1.
    // At t = 1 (s = 0.5, td = 2): 0.5*0 + 2*(0.125-0.5+0.5)*3 + 0.5*1 + 2*(0.125-0.25)*(-1) = 1.5.
    const float times[] = {0.0f, 2.0f};
    const float values[] = {/*a0*/ 9,  9, 9, /*v0*/ 0, 0, 0, /*b0*/ 3, 0, 0,
                            /*a1*/ -1, 0, 0, /*v1*/ 1, 0, 0, /*b1*/ 9, 9, 9};
    fixture.clip().add_track(TrackPath::translation, Interpolation::cubic_spline, 0, 3, times,
                             values);
    CHECK(std::abs(fixture.sample(1.0f).locals[0].translation.x - 1.5f) < 1e-6f);
    CHECK(fixture.sample(0.0f).locals[0].translation.x == 0.0f);  // the value, not a tangent
    CHECK(fixture.sample(5.0f).locals[0].translation.x == 1.0f);
    // s = 0.25: h00 = 0.84375, h10 = 2*0.140625, h01 = 0.15625, h11 = 2*(-0.046875).
    const float expected = 0.84375f * 0 + 0.28125f * 3 + 0.15625f * 1 + -0.09375f * -1;
    CHECK(std::abs(fixture.sample(0.5f).locals[0].translation.x - expected) < 1e-6f);
}

TEST_CASE("CUBICSPLINE rotations are normalised after evaluation") {
    OneJoint fixture;
    const float times[] = {0.0f, 1.0f};
    const glm::quat end = about_z(120);
    const float values[] = {0, 0, 0, 0, 0,     0,     0,     1,     0, 0, 0, 0,
                            0, 0, 0, 0, end.x, end.y, end.z, end.w, 0, 0, 0, 0};
    fixture.clip().add_track(TrackPath::rotation, Interpolation::cubic_spline, 0, 4, times, values);
    const glm::quat q = fixture.sample(0.5f).locals[0].rotation;
    CHECK(std::abs(glm::length(q) - 1.0f) < 1e-6f);
    // Zero tangents: the Hermite blend of (0,0,0,1) and (0,0,sin60,cos60) with 0.5/0.5, normalised,
    // is the 60-degree rotation.
    CHECK(max_difference(rotation_of(q), rotation_of(about_z(60))) < 1e-6f);
}

TEST_CASE("weights tracks interpolate every morph target") {
    Model model;
    model.skeleton.add_joint("mesh", -1, Transform{});
    Mesh mesh;
    mesh.default_weights = {0.0f, 0.0f};
    model.meshes.push_back(mesh);
    model.add_mesh_instance(0, 0, -1);
    AnimationClip clip;
    const float times[] = {0.0f, 1.0f};
    const float values[] = {0.0f, 1.0f, 1.0f, 0.0f};
    clip.add_track(TrackPath::weights, Interpolation::linear, 0, 2, times, values);
    Pose pose = make_rest_pose(model);
    REQUIRE(sample_into(clip, 0.25f, nullptr, pose));
    CHECK(pose.morph_weights[0] == 0.25f);
    CHECK(pose.morph_weights[1] == 0.75f);
}

TEST_CASE("find_key returns the interval of a time, with or without a hint") {
    const float times[] = {0.0f, 1.0f, 1.0f, 2.0f, 5.0f};
    CHECK(find_key(times, -1.0f) == 0);
    CHECK(find_key(times, 0.5f) == 0);
    CHECK(find_key(times, 1.0f) == 2);  // equal times: the last of them
    CHECK(find_key(times, 4.0f) == 3);
    CHECK(find_key(times, 7.0f) == 4);
    for (std::uint32_t hint = 0; hint < 5; ++hint) {
        for (const float t : {-1.0f, 0.0f, 0.5f, 1.0f, 1.5f, 2.0f, 4.9f, 5.0f, 8.0f}) {
            CHECK(find_key(times, t, hint) == find_key(times, t));
        }
    }
    const float single[] = {3.0f};
    CHECK(find_key(single, 0.0f, 0) == 0);
    CHECK(find_key(single, 9.0f) == 0);
}

TEST_CASE(
    "sequential sampling through a cursor equals random access, forwards, backwards and jumping") {
    std::mt19937 random(9);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    Model model;
    for (int j = 0; j < 6; ++j)
        model.skeleton.add_joint("j", j - 1, Transform{});
    AnimationClip clip;
    for (std::uint32_t j = 0; j < 6; ++j) {
        // Uneven key times, different per track.
        std::vector<float> times;
        float t = 0.1f * float(j);
        for (int k = 0; k < 20 + int(j); ++k) {
            times.push_back(t);
            t += 0.02f + 0.2f * std::abs(unit(random));
        }
        std::vector<float> translations;
        std::vector<float> rotations;
        std::vector<float> cubic;
        for (std::size_t k = 0; k < times.size(); ++k) {
            for (int c = 0; c < 3; ++c)
                translations.push_back(unit(random));
            const glm::quat q =
                glm::normalize(glm::quat(unit(random), unit(random), unit(random), unit(random)));
            rotations.insert(rotations.end(), {q.x, q.y, q.z, q.w});
            for (int c = 0; c < 9; ++c)
                cubic.push_back(unit(random));
        }
        const Interpolation interpolation =
            j % 2 == 0 ? Interpolation::linear : Interpolation::step;
        clip.add_track(TrackPath::translation, interpolation, j, 3, times, translations);
        clip.add_track(TrackPath::rotation, Interpolation::linear, j, 4, times, rotations);
        clip.add_track(TrackPath::scale, Interpolation::cubic_spline, j, 3, times, cubic);
    }
    ClipCursor cursor(clip);
    Pose sequential = make_rest_pose(model);
    Pose random_access = make_rest_pose(model);
    std::vector<float> schedule;
    for (float t = -0.2f; t < clip.duration + 0.5f; t += 1.0f / 60.0f)
        schedule.push_back(t);  // forwards
    for (float t = clip.duration; t > -0.1f; t -= 0.37f)
        schedule.push_back(t);  // backwards
    for (int i = 0; i < 200; ++i)
        schedule.push_back((unit(random) + 1.0f) * clip.duration * 0.6f);  // jumps
    for (const float t : schedule) {
        REQUIRE(sample_into(clip, t, &cursor, sequential));
        REQUIRE(sample_into(clip, t, nullptr, random_access));
        for (std::size_t j = 0; j < sequential.locals.size(); ++j) {
            REQUIRE(sequential.locals[j].translation == random_access.locals[j].translation);
            REQUIRE(sequential.locals[j].rotation == random_access.locals[j].rotation);
            REQUIRE(sequential.locals[j].scale == random_access.locals[j].scale);
        }
    }
}
