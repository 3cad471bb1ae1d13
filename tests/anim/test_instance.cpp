#include <doctest/doctest.h>

#include <cmath>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/anim/ik.h>
#include <latticeskin/anim/instance.h>
#include <latticeskin/anim/local_to_model.h>

#include "allocation_counter.h"

using namespace latticeskin::anim;

namespace {

// A root joint at the origin and a child one unit up, a skinned quad mesh with a morph target
// on the root and a rigid copy on the child, and two clips bending the child.
std::shared_ptr<const Model> bending_model() {
    auto model = std::make_shared<Model>();
    model->skeleton.add_joint("root", -1, Transform{});
    Transform up;
    up.translation = {0, 1, 0};
    model->skeleton.add_joint("child", 0, up);

    Primitive primitive;
    primitive.positions = {{1, 0, 0}, {1, 2, 0}, {1, 1, 0}, {0, 1, 0}};
    primitive.normals = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 1}};
    primitive.indices = {0, 1, 2, 0, 2, 3};
    primitive.influences.per_vertex = 2;
    primitive.influences.joints = {0, 0, 1, 0, 0, 1, 0, 1};
    primitive.influences.weights = {1, 0, 1, 0, 0.5f, 0.5f, 0.5f, 0.5f};
    MorphTarget target;
    target.positions = {{0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    primitive.morph_targets.push_back(target);
    Mesh mesh;
    mesh.primitives.push_back(primitive);
    mesh.default_weights = {0.5f};
    model->meshes.push_back(mesh);

    Skin skin;
    skin.joints = {0, 1};
    skin.inverse_bind_matrices = {glm::mat4(1.0f),
                                  glm::translate(glm::mat4(1.0f), glm::vec3(0, -1, 0))};
    model->skins.push_back(skin);
    model->add_mesh_instance(0, 0, 0);
    model->add_mesh_instance(1, 0, -1);

    for (const float degrees : {90.0f, -45.0f}) {
        AnimationClip clip;
        const float times[] = {0.0f, 1.0f};
        const glm::quat end = glm::angleAxis(glm::radians(degrees), glm::vec3(0, 0, 1));
        const float rotations[] = {0, 0, 0, 1, end.x, end.y, end.z, end.w};
        clip.add_track(TrackPath::rotation, Interpolation::linear, 1, 4, times, rotations);
        const float weights[] = {0.0f, 1.0f};
        clip.add_track(TrackPath::weights, Interpolation::linear, 0, 1, times, weights);
        clip.add_marker(0.0f, "start");
        clip.add_marker(0.5f, "middle");
        model->clips.push_back(std::move(clip));
    }
    REQUIRE(model->validate().ok());
    return model;
}

}  // namespace

// Turns the child joint to look at a target: an aim pose job run between blending and the
// skinning matrices.
struct LookAt final : PoseHook {
    glm::vec3 target{2, 1, 0};
    std::uint32_t chain[1] = {1};
    int runs = 0;
    void apply(ModelInstance& instance) override {
        AimJob aim;
        aim.model = instance.model_matrices();
        aim.locals = instance.pose().locals;
        aim.chain = chain;
        aim.target = target;
        aim.forward = {0, 1, 0};
        aim.up = {1, 0, 0};
        aim.pole = {0, 0, 0};
        if (aim.run()) ++runs;
        instance.update_model_matrices(chain[0]);
    }
};

TEST_CASE("local_to_model multiplies down the hierarchy") {
    Skeleton skeleton;
    Transform a;
    a.translation = {1, 0, 0};
    a.rotation = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
    Transform b;
    b.translation = {2, 0, 0};
    b.scale = {3, 3, 3};
    skeleton.add_joint("a", -1, a);
    skeleton.add_joint("b", 0, b);
    std::vector<glm::mat4> model(2);
    const LocalToModelJob job{skeleton.parents, skeleton.rest, model, 0};
    REQUIRE(job.validate().ok());
    REQUIRE(job.run());
    // b's origin: a's origin (1,0,0) plus a's rotation of (2,0,0) = (0,2,0).
    const glm::vec3 origin(model[1][3]);
    CHECK(glm::length(origin - glm::vec3(1, 2, 0)) < 1e-6f);
    // b's x axis: rotated to +y and scaled by 3.
    CHECK(glm::length(glm::vec3(model[1][0]) - glm::vec3(0, 3, 0)) < 1e-6f);
}

TEST_CASE("ModelInstance deforms skinned and rigid instances in closed form") {
    const auto model = bending_model();
    ModelInstance instance(model);
    REQUIRE(instance.animator()
                .play(0, WrapMode::clamp, 1.0f, 1.0f)
                .ok());  // the end: 90 degrees, weight 1
    instance.evaluate();
    std::vector<glm::vec3> positions(4), normals(4);
    REQUIRE(instance.deform(0, 0, positions, normals).ok());
    // Vertex 0 follows the root, plus the morph delta (0,0,1). Vertex 1 follows the child,
    // turned 90 degrees about its origin (0,1,0): (1,2,0) - (0,1,0) = (1,1,0) turns to (-1,1,0),
    // plus (0,1,0) gives (-1,2,0).
    CHECK(glm::length(positions[0] - glm::vec3(1, 0, 1)) < 1e-6f);
    CHECK(glm::length(positions[1] - glm::vec3(-1, 2, 0)) < 1e-6f);
    // Vertex 2 at (1,1,0), half and half: (1,1,0) and (0,1,0)+R(1,0,0) = (0,2,0).
    CHECK(glm::length(positions[2] - glm::vec3(0.5f, 1.5f, 0)) < 1e-6f);
    CHECK(glm::length(normals[1] - glm::vec3(0, 1, 0)) < 1e-6f);

    // The rigid instance on the child: the child's model matrix applied to the morphed mesh.
    REQUIRE(instance.deform(1, 0, positions, normals).ok());
    // Its own morph weight stays at the mesh default 0.5: (1,0,0.5) rotated, moved up.
    CHECK(glm::length(positions[0] - glm::vec3(0, 2, 0.5f)) < 1e-6f);
    CHECK(glm::length(normals[0] - glm::vec3(0, 1, 0)) < 1e-6f);

    CHECK(instance.deform(2, 0, positions).message() == "mesh instance 2 out of range");
    std::vector<glm::vec3> short_buffer(3);
    CHECK(instance.deform(0, 0, short_buffer).message() ==
          "deform: 3 positions and 0 normals for 4 vertices (with normals)");
}

TEST_CASE("a pose hook runs between blending and the skinning matrices") {
    const auto model = bending_model();
    ModelInstance instance(model);
    LookAt look_at;
    instance.set_pose_hook(&look_at);
    REQUIRE(instance.animator().play(0, WrapMode::clamp).ok());  // t = 0: the rest pose
    instance.evaluate();
    CHECK(look_at.runs == 1);
    // The child's y axis now points from its origin (0, 1, 0) at the target (2, 1, 0): a turn
    // of -90 degrees about z, which the skinned vertex on the child follows: (1, 2, 0) is
    // (1, 1, 0) from the child, turned to (1, -1, 0), so at (1, 0, 0).
    const glm::mat4& child = instance.model_matrices()[1];
    CHECK(glm::length(glm::normalize(glm::vec3(child[1])) - glm::vec3(1, 0, 0)) < 1e-5f);
    std::vector<glm::vec3> positions(4);
    REQUIRE(instance.deform(0, 0, positions).ok());
    CHECK(glm::length(positions[1] - glm::vec3(1, 0, 0)) < 1e-5f);
    instance.set_pose_hook(nullptr);
    instance.evaluate();
    CHECK(look_at.runs == 1);
    CHECK(instance.update(-0.1f).message() == "advance: dt -0.1 is not finite and >= 0");
}

TEST_CASE("a frame allocates nothing once the instance exists, events and IK included") {
    const auto model = bending_model();
    ModelInstance instance(model, 4);
    LookAt look_at;
    instance.set_pose_hook(&look_at);
    std::vector<glm::vec3> positions(4), normals(4);
    REQUIRE(instance.animator().play(0).ok());
    REQUIRE(instance.animator().enable_root_motion(0).ok());
    REQUIRE(instance.update(0.0f).ok());
    REQUIRE(instance.deform(0, 0, positions, normals).ok());

    const long before = latticeskin::test::allocation_count();
    std::size_t events = 0;
    for (int frame = 0; frame < 240; ++frame) {
        if (frame == 30) REQUIRE(instance.animator().cross_fade(1, 0.5f).ok());
        if (frame == 90) {
            const ClipLayer layers[] = {{0, 0, 1, WrapMode::loop, 1, LayerMode::blend},
                                        {1, 0, 1, WrapMode::ping_pong, 2, LayerMode::blend},
                                        {0, 0.5f, 1, WrapMode::loop, 0.5f, LayerMode::additive}};
            REQUIRE(instance.animator().set_layers(layers).ok());
            const float mask[] = {0.0f, 1.0f};
            REQUIRE(
                instance.animator().set_mask(instance.animator().layers()[1].handle, mask).ok());
        }
        if (frame == 150) {
            const LayerHandle handle = instance.animator().layers()[2].handle;
            REQUIRE(instance.animator().set_additive_reference(handle, 1, 0.25f).ok());
            REQUIRE(instance.animator().set_speed(handle, -2.0f).ok());
        }
        look_at.target.z = 0.01f * float(frame);
        REQUIRE(instance.update(1.0f / 30.0f).ok());
        events += instance.animator().events().size();
        REQUIRE(instance.deform(0, 0, positions, normals).ok());
        REQUIRE(instance.deform(1, 0, positions, normals).ok());
    }
    CHECK(latticeskin::test::allocation_count() == before);
    CHECK(events > 20);
    CHECK(look_at.runs == 241);
}

TEST_CASE("Model::validate names the inconsistent element") {
    auto model = std::make_shared<Model>(*bending_model());
    model->meshes[0].primitives[0].indices.push_back(7);
    model->meshes[0].primitives[0].indices.push_back(0);
    model->meshes[0].primitives[0].indices.push_back(0);
    CHECK(model->validate().message() ==
          "meshes[0].primitives[0]: index 6 is 7, beyond the 4 vertices");
    model = std::make_shared<Model>(*bending_model());
    model->skins[0].joints[1] = 5;
    CHECK(model->validate().message() ==
          "skins[0]: joint 1 is 5 of 2, or its inverse bind matrix is not finite");
    model = std::make_shared<Model>(*bending_model());
    model->meshes[0].primitives[0].influences.weights[0] = 0.5f;
    CHECK(model->validate().message() ==
          "meshes[0].primitives[0]: vertex 0 has influence weights summing to 0.5");
    model = std::make_shared<Model>(*bending_model());
    model->skeleton.parents[0] = 1;
    CHECK(model->validate().message() ==
          "skeleton: joint 0 has parent 1, which does not come before it");
}
