// Two-bone IK and aim against closed forms: the law of cosines, the pole's plane, the clamp and
// the soft limit, and aims worked out by hand.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/anim/ik.h>
#include <latticeskin/anim/local_to_model.h>
#include <latticeskin/anim/skeleton.h>

using namespace latticeskin::anim;

namespace {

glm::quat about(float degrees, const glm::vec3& axis) {
    return glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
}

bool near(const glm::vec3& a, const glm::vec3& b, float tolerance = 1e-5f) {
    return glm::length(a - b) <= tolerance;
}

// A chain under a `base` joint: start (at the base's origin), mid one unit along the start's x,
// end `lower` along the mid's x; the mid joint bent by `bend` degrees about z.
struct Chain {
    Skeleton skeleton;
    latticeskin::Vector<Transform> locals;
    latticeskin::Vector<glm::mat4> model;

    explicit Chain(const Transform& base, float bend = 0.0f, float lower = 1.0f) {
        skeleton.add_joint("base", -1, base);
        skeleton.add_joint("start", 0, Transform{});
        Transform mid;
        mid.translation = {1, 0, 0};
        mid.rotation = about(bend, {0, 0, 1});
        skeleton.add_joint("mid", 1, mid);
        Transform end;
        end.translation = {lower, 0, 0};
        skeleton.add_joint("end", 2, end);
        locals = skeleton.rest;
        model.resize(locals.size());
        update();
    }
    void update() {
        const LocalToModelJob job{skeleton.parents, locals, model, 0};
        REQUIRE(job.run());
    }
    glm::vec3 at(std::uint32_t joint) const { return glm::vec3(model[joint][3]); }

    TwoBoneIkJob job(const glm::vec3& target, const glm::vec3& pole) {
        TwoBoneIkJob ik;
        ik.parents = skeleton.parents;
        ik.model = model;
        ik.locals = locals;
        ik.start_joint = 1;
        ik.mid_joint = 2;
        ik.end_joint = 3;
        ik.target = target;
        ik.pole = pole;
        ik.mid_axis = {0, 0, 1};
        return ik;
    }
    // Runs the job, then the model matrices from the start joint on.
    bool solve(TwoBoneIkJob ik) {
        if (!ik.validate().ok() || !ik.run()) return false;
        const LocalToModelJob job{skeleton.parents, locals, model, 1};
        return job.run();
    }
};

// Where the mid joint goes by the law of cosines: at angle alpha from the start-target line,
// cos(alpha) = (upper^2 + d^2 - lower^2) / (2 upper d), towards the pole.
glm::vec3 expected_mid(const glm::vec3& start, const glm::vec3& target, const glm::vec3& pole,
                       float upper, float lower, float d) {
    const glm::vec3 along = glm::normalize(target - start);
    const glm::vec3 side = glm::normalize(pole - glm::dot(pole, along) * along);
    const float c = (upper * upper + d * d - lower * lower) / (2 * upper * d);
    return start + upper * (c * along + std::sqrt(1 - c * c) * side);
}

}  // namespace

TEST_CASE("two-bone IK: the end lands on a reachable target, the mid joint on the pole's side") {
    // Under a base moved, turned and scaled uniformly: the solve happens in model space.
    Transform base;
    base.translation = {0.5f, -1.0f, 2.0f};
    base.rotation = about(40, {1, 2, 3});
    base.scale = glm::vec3(1.5f);
    for (const float bend : {0.0f, 60.0f, -30.0f}) {
        CAPTURE(bend);
        Chain chain(base, bend);
        const glm::vec3 start = chain.at(1);
        const float upper = 1.5f;
        const float lower = 1.5f;
        const glm::vec3 target = start + glm::vec3(1.2f, 1.0f, -0.8f);
        const glm::vec3 pole(0.3f, 0.2f, 1.0f);
        bool reached = false;
        TwoBoneIkJob ik = chain.job(target, pole);
        ik.reached = &reached;
        REQUIRE(chain.solve(ik));
        CHECK(reached);
        CHECK(near(chain.at(3), target));
        CHECK(std::abs(glm::length(chain.at(2) - start) - upper) < 1e-5f);
        CHECK(std::abs(glm::length(chain.at(3) - chain.at(2)) - lower) < 1e-5f);
        CHECK(near(chain.at(2),
                   expected_mid(start, target, pole, upper, lower, glm::length(target - start))));
    }
}

TEST_CASE("two-bone IK: out of reach the chain points straight at the target") {
    Chain chain(Transform{}, 45.0f);
    const glm::vec3 target(3.0f, 2.0f, -1.0f);
    bool reached = true;
    TwoBoneIkJob ik = chain.job(target, {0, 1, 0});
    ik.reached = &reached;
    REQUIRE(chain.solve(ik));
    CHECK_FALSE(reached);
    const glm::vec3 along = glm::normalize(target);
    CHECK(near(chain.at(2), along));
    CHECK(near(chain.at(3), 2.0f * along));
}

TEST_CASE("two-bone IK: too close, the chain folds as far as |upper - lower|") {
    Chain chain(Transform{}, 90.0f, 0.5f);
    const glm::vec3 target(0.1f, 0.1f, 0.0f);
    REQUIRE(chain.solve(chain.job(target, {0, 1, 0})));
    CHECK(near(chain.at(3), 0.5f * glm::normalize(target)));
    CHECK(std::abs(glm::length(chain.at(2)) - 1.0f) < 1e-5f);
}

TEST_CASE("two-bone IK: the soft limit eases the last stretch of the reach") {
    // soft 0.8 of a chain of 2: from 1.6 on, the reach is 2 - 0.4 exp(-(d - 1.6) / 0.4).
    for (const float d : {1.0f, 1.7f, 2.0f, 3.0f}) {
        CAPTURE(d);
        Chain chain(Transform{}, 50.0f);
        const glm::vec3 along = glm::normalize(glm::vec3(1, 2, 2));
        TwoBoneIkJob ik = chain.job(d * along, {0, 0, 1});
        ik.soft = 0.8f;
        REQUIRE(chain.solve(ik));
        const float reach = d <= 1.6f ? d : 2.0f - 0.4f * std::exp(-(d - 1.6f) / 0.4f);
        CHECK(near(chain.at(3), reach * along));
        CHECK(near(chain.at(2), expected_mid({0, 0, 0}, along, {0, 0, 1}, 1, 1, reach)));
    }
}

TEST_CASE("two-bone IK: weight scales the corrections, 0 leaves the pose") {
    Chain chain(Transform{}, 30.0f);
    const latticeskin::Vector<Transform> before = chain.locals;
    TwoBoneIkJob ik = chain.job({0.5f, 1.2f, 0.3f}, {0, 0, 1});
    ik.weight = 0.0f;
    REQUIRE(chain.solve(ik));
    for (std::size_t j = 0; j < before.size(); ++j)
        CHECK(chain.locals[j].rotation == before[j].rotation);

    // Half the weight: the mid joint turns half the full solve's angle about its hinge.
    Chain full(Transform{}, 30.0f);
    REQUIRE(full.solve(full.job({0.5f, 1.2f, 0.3f}, {0, 0, 1})));
    ik.weight = 0.5f;
    REQUIRE(chain.solve(ik));
    const glm::quat full_turn = glm::inverse(before[2].rotation) * full.locals[2].rotation;
    const glm::quat half_turn = glm::inverse(before[2].rotation) * chain.locals[2].rotation;
    CHECK(std::abs(glm::angle(half_turn) - 0.5f * glm::angle(full_turn)) < 1e-5f);
    CHECK(std::abs(std::abs(glm::axis(half_turn).z) - 1.0f) < 1e-5f);
}

TEST_CASE("aim: a joint's forward axis turns onto the target, its up axis towards the pole") {
    // Joint under a turned parent; forward is its local z, up its local y. Target along (1, 1, 1)
    // from it, pole +y: forward becomes (1, 1, 1) / sqrt 3 and up the part of +y across it.
    Skeleton skeleton;
    Transform parent;
    parent.rotation = about(70, {0, 1, 1});
    parent.translation = {1, 2, 3};
    skeleton.add_joint("parent", -1, parent);
    Transform head;
    head.translation = {0, 1, 0};
    skeleton.add_joint("head", 0, head);
    latticeskin::Vector<Transform> locals = skeleton.rest;
    latticeskin::Vector<glm::mat4> model(2);
    const LocalToModelJob to_model{skeleton.parents, locals, model, 0};
    REQUIRE(to_model.run());
    const glm::vec3 at(model[1][3]);
    const std::uint32_t chain[] = {1};
    AimJob aim;
    aim.parents = skeleton.parents;
    aim.model = model;
    aim.locals = locals;
    aim.chain = chain;
    aim.target = at + glm::vec3(1, 1, 1);
    aim.forward = {0, 0, 1};
    aim.up = {0, 1, 0};
    aim.pole = {0, 1, 0};
    bool reached = false;
    aim.reached = &reached;
    REQUIRE(aim.validate().ok());
    REQUIRE(aim.run());
    CHECK(reached);
    REQUIRE(to_model.run());
    const glm::vec3 forward = glm::normalize(glm::vec3(model[1] * glm::vec4(0, 0, 1, 0)));
    const glm::vec3 up = glm::normalize(glm::vec3(model[1] * glm::vec4(0, 1, 0, 0)));
    const glm::vec3 expected_forward = glm::normalize(glm::vec3(1, 1, 1));
    const glm::vec3 expected_up =
        glm::normalize(glm::vec3(0, 1, 0) - expected_forward.y * expected_forward);
    CHECK(near(forward, expected_forward));
    CHECK(near(up, expected_up));
}

TEST_CASE("aim: from an offset origin the ray, not the joint's axis, goes through the target") {
    // Pivot at the origin, eyes one unit up, looking along x, target (2, 0, 0): the line of the
    // eyes passes one unit from the pivot, so the joint turns by -asin(1/2) = -30 degrees about
    // z: the eyes go to (0.5, 0.87) and look along (0.87, -0.5) onto the target.
    Skeleton skeleton;
    skeleton.add_joint("neck", -1, Transform{});
    latticeskin::Vector<Transform> locals = skeleton.rest;
    latticeskin::Vector<glm::mat4> model(1, glm::mat4(1.0f));
    const std::uint32_t chain[] = {0};
    AimJob aim;
    aim.parents = skeleton.parents;
    aim.model = model;
    aim.locals = locals;
    aim.chain = chain;
    aim.target = {2, 0, 0};
    aim.forward = {1, 0, 0};
    aim.up = {0, 1, 0};
    aim.offset = {0, 1, 0};
    aim.pole = {0, 1, 0};
    bool reached = false;
    aim.reached = &reached;
    REQUIRE(aim.validate().ok());
    REQUIRE(aim.run());
    CHECK(reached);
    CHECK(std::abs(std::abs(glm::dot(locals[0].rotation, about(-30, {0, 0, 1}))) - 1.0f) < 1e-6f);
}

TEST_CASE("aim: along a chain each joint takes its share and the last completes the aim") {
    // Neck at the origin, head one unit up, eyes along the head's z.
    Skeleton skeleton;
    skeleton.add_joint("neck", -1, Transform{});
    Transform head;
    head.translation = {0, 1, 0};
    skeleton.add_joint("head", 0, head);
    const std::uint32_t chain[] = {0, 1};
    const glm::vec3 target(2.0f, 1.5f, 0.5f);
    const auto solve = [&](float share, latticeskin::Vector<Transform>& locals) {
        locals = skeleton.rest;
        latticeskin::Vector<glm::mat4> model(2);
        const LocalToModelJob to_model{skeleton.parents, locals, model, 0};
        REQUIRE(to_model.run());
        AimJob aim;
        aim.parents = skeleton.parents;
        aim.model = model;
        aim.locals = locals;
        aim.chain = chain;
        aim.target = target;
        aim.pole = {0, 0, 0};  // no twist: the head only completes the swing
        aim.chain_share = share;
        bool reached = false;
        aim.reached = &reached;
        REQUIRE(aim.validate().ok());
        REQUIRE(aim.run());
        CHECK(reached);
        REQUIRE(to_model.run());
        // The head's ray passes through the target.
        const glm::vec3 eyes(model[1][3]);
        const glm::vec3 ray = glm::normalize(glm::vec3(model[1] * glm::vec4(0, 0, 1, 0)));
        const glm::vec3 to_target = target - eyes;
        CHECK(glm::dot(to_target, ray) > 0.0f);
        CHECK(glm::length(to_target - glm::dot(to_target, ray) * ray) < 1e-5f);
    };
    latticeskin::Vector<Transform> all_neck, half, head_turn;
    solve(1.0f, all_neck);
    solve(0.5f, half);
    // With share 1 the neck does everything and the head nothing.
    CHECK(std::abs(std::abs(all_neck[1].rotation.w) - 1.0f) < 1e-6f);
    // With 0.5 the neck turns part of the way and the head the rest.
    const float neck_full = glm::angle(all_neck[0].rotation);
    const float neck_half = glm::angle(half[0].rotation);
    CHECK(neck_half > 0.2f * neck_full);
    CHECK(neck_half < 0.8f * neck_full);
    CHECK(glm::angle(half[1].rotation) > 0.01f);
}
