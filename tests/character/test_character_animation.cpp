// The animation runtime through the character: the lattice follows a pose hook (IK), the layer
// limit is an error, a refused update changes nothing, events and root motion come through.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>

#include <latticeskin/anim/ik.h>
#include <latticeskin/character/character.h>
#include <latticeskin/control/skeletal.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>

#include "allocation_counter.h"
#include "require_ok.h"

using namespace latticeskin;

namespace {

// A body with a three-bone arm along +x: joints body (0), shoulder (1), elbow (2), wrist (3).
// The body sways a little, so there is a clip.
std::shared_ptr<const anim::Model> arm_model() {
    procedural::CreatureDesc desc;
    desc.name = "arm";
    desc.clip_name = "sway";
    desc.period = 1.0f;
    procedural::Limb body;
    body.name = "body";
    body.start = {0, 0, 0};
    body.direction = {0, 1, 0};
    body.length = 1.0f;
    body.bones = 1;
    body.radius_start = body.radius_end = 0.15f;
    body.swing_axis = {0, 1, 0};
    body.amplitude = 0.1f;
    desc.limbs.push_back(body);
    procedural::Limb arm;
    arm.name = "arm";
    arm.parent_joint = 0;
    arm.start = {0.15f, 0.8f, 0};
    arm.direction = {1, 0, 0};
    arm.length = 1.2f;
    arm.bones = 3;
    arm.radius_start = arm.radius_end = 0.06f;
    arm.rings_per_bone = 6;
    desc.limbs.push_back(arm);
    Result<anim::Model> built = procedural::build_creature(desc);
    REQUIRE_MESSAGE(built.ok(), built.status().message());
    built->clips[0].add_marker(0.5f, "half");
    REQUIRE(built->validate().ok());
    return std::make_shared<const anim::Model>(std::move(built).value());
}

std::shared_ptr<const character::CharacterAsset> asset_of(
    std::shared_ptr<const anim::Model> model) {
    Result<character::CharacterAsset> asset = offline::build_character(std::move(model));
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

// Reaches the wrist for `target` with shoulder and elbow, the elbow bending about z, up.
anim::TwoBoneIkJob reach(anim::ModelInstance& instance, const glm::vec3& target) {
    anim::TwoBoneIkJob ik;
    ik.parents = instance.model().skeleton.parents;
    ik.model = instance.model_matrices();
    ik.locals = instance.pose().locals;
    ik.start_joint = 1;
    ik.mid_joint = 2;
    ik.end_joint = 3;
    ik.target = target;
    ik.pole = {0, 1, 0};
    ik.mid_axis = {0, 0, 1};
    return ik;
}

struct Reach final : anim::PoseHook {
    glm::vec3 target{0.5f, 1.2f, 0.25f};
    bool ran = false;
    void apply(anim::ModelInstance& instance) override {
        ran = reach(instance, target).run();
        instance.update_model_matrices(1);
    }
};

double diagonal_of(const anim::Primitive& primitive) {
    return glm::length(glm::dvec3(primitive.bounds_max) - glm::dvec3(primitive.bounds_min));
}

}  // namespace

TEST_CASE("character animation: an IK-posed arm's control points are the fit of the IK pose") {
    const auto model = arm_model();
    const auto asset = asset_of(model);
    REQUIRE(asset->skeleton_lattices().size() == 1);
    const character::SkeletonLattice& skeleton_lattice = asset->skeleton_lattices()[0];
    const anim::Primitive& primitive = model->meshes[0].primitives[0];
    const double diagonal = diagonal_of(primitive);

    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    Reach hook;
    instance.animation().set_pose_hook(&hook);
    REQUIRE(instance.animation().animator().play(0, anim::WrapMode::loop, 1.0f, 0.3f).ok());
    REQUIRE(instance.evaluate().ok());
    REQUIRE(hook.ran);
    // The wrist is on the target.
    CHECK(glm::length(glm::vec3(instance.animation().model_matrices()[3][3]) - hook.target) <
          1e-5f);

    // Independently: the same clip time and the same job on a plain instance's pose, then the
    // skeletal fit applied to that pose's skinning matrices.
    anim::ModelInstance reference(model);
    REQUIRE(reference.animator().play(0, anim::WrapMode::loop, 1.0f, 0.3f).ok());
    reference.evaluate();
    std::vector<glm::mat4> matrices(skeleton_lattice.joints.size());
    const std::vector<glm::vec3> unposed_points = [&] {
        std::vector<glm::vec3> points(skeleton_lattice.lattice.dims().point_count());
        skeleton_lattice.gather_skinning_matrices(reference, matrices);
        REQUIRE(
            control::ControlPointSkinningJob{&skeleton_lattice.weights, matrices, points}.run());
        return points;
    }();
    anim::TwoBoneIkJob ik = reach(reference, hook.target);
    REQUIRE(ik.validate().ok());
    REQUIRE(ik.run());
    reference.update_matrices();
    std::vector<glm::vec3> expected(skeleton_lattice.lattice.dims().point_count());
    skeleton_lattice.gather_skinning_matrices(reference, matrices);
    REQUIRE(control::ControlPointSkinningJob{&skeleton_lattice.weights, matrices, expected}.run());
    const std::span<const glm::vec3> points = instance.control_points(0);
    REQUIRE(points.size() == expected.size());
    double worst = 0.0;
    double moved = 0.0;
    for (std::size_t c = 0; c < points.size(); ++c) {
        worst = std::max(worst, double(glm::length(points[c] - expected[c])));
        moved = std::max(moved, double(glm::length(points[c] - unposed_points[c])));
    }
    CHECK(worst <= 1e-6 * diagonal);
    CHECK(moved >= 0.1 * diagonal);  // the IK really moved the lattice

    // And the mesh on that lattice is the IK-posed skin, within the character's fidelity bounds.
    std::vector<glm::vec3> ours(primitive.vertex_count()), skinned(primitive.vertex_count());
    REQUIRE(instance.deform(0, 0, ours).ok());
    REQUIRE(reference.deform(0, 0, skinned).ok());
    double sum_sq = 0.0;
    double worst_vertex = 0.0;
    for (std::size_t v = 0; v < ours.size(); ++v) {
        const double error = glm::length(glm::dvec3(ours[v]) - glm::dvec3(skinned[v])) / diagonal;
        sum_sq += error * error;
        worst_vertex = std::max(worst_vertex, error);
    }
    MESSAGE("IK-posed arm: rms " << std::sqrt(sum_sq / double(ours.size())) << ", max "
                                 << worst_vertex);
    CHECK(std::sqrt(sum_sq / double(ours.size())) <= 0.005);
    CHECK(worst_vertex <= 0.03);
}

TEST_CASE("character animation: the layer limit chosen at construction is an error past it") {
    const auto asset = asset_of(arm_model());
    auto instance =
        test::require_ok(character::CharacterInstance::create(asset, {.max_layers = 2}));
    CHECK(instance.animation().animator().max_layers() == 2);
    anim::Animator& animator = instance.animation().animator();
    REQUIRE(animator.play(0).ok());
    REQUIRE(animator.cross_fade(0, 1.0f, anim::WrapMode::loop, 1.0f, 0.5f).ok());
    CHECK_FALSE(animator.cross_fade(0, 1.0f).ok());
    CHECK(animator.layers().size() == 2);
    auto roomy = test::require_ok(character::CharacterInstance::create(asset, {.max_layers = 6}));
    CHECK(roomy.animation().animator().max_layers() == 6);
}

TEST_CASE("character animation: a refused update changes neither time nor control points") {
    const auto asset = asset_of(arm_model());
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    anim::Animator& animator = instance.animation().animator();
    REQUIRE(animator.play(0).ok());
    REQUIRE(instance.update(0.2f).ok());
    const float time = animator.layers()[0].time;
    const std::vector<glm::vec3> points(instance.control_points(0).begin(),
                                        instance.control_points(0).end());
    for (const float bad :
         {-0.1f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
        CAPTURE(bad);
        CHECK_FALSE(instance.update(bad).ok());
        CHECK(animator.layers()[0].time == time);
        CHECK(std::equal(points.begin(), points.end(), instance.control_points(0).begin()));
    }
    // Then it plays on, crossing the clip's marker.
    REQUIRE(instance.update(0.4f).ok());
    REQUIRE(animator.events().size() == 1);
    CHECK(animator.events()[0].type == anim::EventType::marker);
    CHECK(asset->model().clips[0].markers[animator.events()[0].marker].name == "half");
}

TEST_CASE("character animation: a frame allocates nothing with IK, events and layers at work") {
    const auto asset = asset_of(arm_model());
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    Reach hook;
    instance.animation().set_pose_hook(&hook);
    anim::Animator& animator = instance.animation().animator();
    REQUIRE(animator.play(0).ok());
    REQUIRE(animator.enable_root_motion(0).ok());
    const anim::Primitive& primitive = asset->model().meshes[0].primitives[0];
    std::vector<glm::vec3> positions(primitive.vertex_count()), normals(positions.size());
    REQUIRE(instance.update(0.02f).ok());
    const long before = test::allocation_count();
    std::size_t events = 0;
    for (int frame = 0; frame < 120; ++frame) {
        if (frame == 20) REQUIRE(animator.cross_fade(0, 0.3f, anim::WrapMode::ping_pong).ok());
        if (frame == 40) {
            REQUIRE(animator
                        .add_layer(
                            {0, 0.25f, 1.5f, anim::WrapMode::loop, 0.5f, anim::LayerMode::additive},
                            0.2f)
                        .ok());
        }
        hook.target.y = 1.1f + 0.002f * float(frame);
        REQUIRE(instance.update(1.0f / 30.0f).ok());
        events += animator.events().size();
        REQUIRE(instance.deform(0, 0, positions, normals).ok());
        (void)instance.bounds();
    }
    CHECK(test::allocation_count() == before);
    CHECK(events >= 4);
    CHECK(hook.ran);
}
