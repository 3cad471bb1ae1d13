// BlendingJob against hand-computed poses: relative weights, per-joint masks, additive layers.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <latticeskin/anim/blending.h>

using namespace latticeskin::anim;

namespace {

glm::quat about(float degrees, const glm::vec3& axis) {
    return glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
}

// The same rotation (q and -q alike) within 1e-6.
bool same_rotation(const glm::quat& a, const glm::quat& b) {
    return std::abs(std::abs(glm::dot(a, b)) - 1.0f) < 1e-6f;
}

bool near(const glm::vec3& a, const glm::vec3& b, float tolerance = 1e-6f) {
    return glm::length(a - b) <= tolerance;
}

// Poses of `joints` joints and `weights` morph weights, and the job over them.
struct Blend {
    std::vector<Transform> rest;
    std::vector<float> rest_weights;
    std::vector<Transform> out;
    std::vector<float> out_weights;
    std::vector<BlendLayer> layers;
    std::vector<AdditiveLayer> additive;

    Blend(std::size_t joints, std::size_t weights)
        : rest(joints), rest_weights(weights, 0.0f), out(joints), out_weights(weights, -1.0f) {}

    bool run() {
        BlendingJob job;
        job.layers = layers;
        job.additive_layers = additive;
        job.rest = rest;
        job.rest_morph_weights = rest_weights;
        job.locals = out;
        job.morph_weights = out_weights;
        return job.validate().ok() && job.run();
    }
};

}  // namespace

TEST_CASE("blending: translations and scales average, rotations nlerp, weights relative") {
    Blend blend(1, 1);
    std::vector<Transform> a(1), b(1);
    b[0].translation = {4, 8, 0};
    b[0].scale = {3, 1, 1};
    b[0].rotation = about(90, {0, 0, 1});
    const std::vector<float> wa{0.0f}, wb{1.0f};
    blend.layers = {{a, wa, 1.0f, {}}, {b, wb, 3.0f, {}}};  // 0.25 / 0.75
    REQUIRE(blend.run());
    CHECK(blend.out[0].translation == glm::vec3(3, 6, 0));
    CHECK(blend.out[0].scale == glm::vec3(2.5f, 1, 1));
    CHECK(blend.out_weights[0] == 0.75f);
    const glm::quat expected = glm::normalize(0.25f * a[0].rotation + 0.75f * b[0].rotation);
    CHECK(same_rotation(blend.out[0].rotation, expected));

    // The same rotation from the other hemisphere blends to the same result.
    b[0].rotation = -b[0].rotation;
    REQUIRE(blend.run());
    CHECK(same_rotation(blend.out[0].rotation, expected));
}

TEST_CASE("blending: with no positive weight a joint takes the rest pose") {
    Blend blend(1, 1);
    blend.rest[0].translation = {1, 2, 3};
    blend.rest_weights[0] = 0.5f;
    std::vector<Transform> moved(1);
    moved[0].translation = {9, 9, 9};
    const std::vector<float> weights{1.0f};
    blend.layers = {{moved, weights, 0.0f, {}}};
    REQUIRE(blend.run());
    CHECK(blend.out[0].translation == glm::vec3(1, 2, 3));
    CHECK(blend.out_weights[0] == 0.5f);
}

TEST_CASE("blending: a joint mask shares the masked layer's joints with the others") {
    // Three joints; A everywhere at the origin unrotated, B at (4, 0, 0) turned 90 degrees about
    // z, masked (0, 0.5, 1). A fourth joint neither layer weighs takes the rest pose.
    Blend blend(4, 0);
    blend.rest[3].translation = {7, 7, 7};
    std::vector<Transform> a(4), b(4);
    for (Transform& t : b) {
        t.translation = {4, 0, 0};
        t.rotation = about(90, {0, 0, 1});
    }
    const std::vector<float> mask_a{1, 1, 1, 0};
    const std::vector<float> mask_b{0, 0.5f, 1, 0};
    blend.layers = {{a, {}, 1.0f, mask_a}, {b, {}, 1.0f, mask_b}};
    REQUIRE(blend.run());
    // Joint 0: A alone.
    CHECK(blend.out[0].translation == glm::vec3(0, 0, 0));
    CHECK(same_rotation(blend.out[0].rotation, glm::quat(1, 0, 0, 0)));
    // Joint 1: weights 1 and 0.5: (0.5 * 4) / 1.5, and identity + 0.5 q90 normalised.
    CHECK(near(blend.out[1].translation, glm::vec3(4.0f / 3.0f, 0, 0)));
    CHECK(same_rotation(blend.out[1].rotation,
                        glm::normalize(glm::quat(1, 0, 0, 0) + 0.5f * about(90, {0, 0, 1}))));
    // Joint 2: an even mix: halfway, and the nlerp of equal weights is the 45-degree turn.
    CHECK(near(blend.out[2].translation, glm::vec3(2, 0, 0)));
    CHECK(same_rotation(blend.out[2].rotation, about(45, {0, 0, 1})));
    // Joint 3: no weight.
    CHECK(blend.out[3].translation == glm::vec3(7, 7, 7));
}

TEST_CASE("blending: an additive layer adds its weighted difference to the reference") {
    // Base: (1, 0, 0), 30 degrees about z, unit scale, morph weight 0.2. Additive: reference
    // (0, 1, 0), 20 degrees about y, scale 2; pose (0, 3, 0), ref * 90 degrees about x, scale
    // (4, 2, 1): the difference is (0, 2, 0), 90 degrees about x in the joint's frame, scale
    // ratio (2, 1, 0.5), morph weight 0.9 - 0.4.
    Blend blend(1, 1);
    std::vector<Transform> base(1), reference(1), pose(1);
    base[0].translation = {1, 0, 0};
    base[0].rotation = about(30, {0, 0, 1});
    reference[0].translation = {0, 1, 0};
    reference[0].rotation = about(20, {0, 1, 0});
    reference[0].scale = {2, 2, 2};
    pose[0].translation = {0, 3, 0};
    pose[0].rotation = reference[0].rotation * about(90, {1, 0, 0});
    pose[0].scale = {4, 2, 1};
    const std::vector<float> base_weights{0.2f}, pose_weights{0.9f}, reference_weights{0.4f};
    blend.layers = {{base, base_weights, 1.0f, {}}};

    blend.additive = {{pose, reference, pose_weights, reference_weights, 0.5f, {}}};
    REQUIRE(blend.run());
    CHECK(near(blend.out[0].translation, glm::vec3(1, 1, 0)));
    CHECK(same_rotation(blend.out[0].rotation, about(30, {0, 0, 1}) * about(45, {1, 0, 0})));
    CHECK(near(blend.out[0].scale, glm::vec3(1.5f, 1.0f, 0.75f)));
    CHECK(std::abs(blend.out_weights[0] - 0.45f) < 1e-6f);

    blend.additive[0].weight = 1.0f;
    REQUIRE(blend.run());
    CHECK(near(blend.out[0].translation, glm::vec3(1, 2, 0)));
    CHECK(same_rotation(blend.out[0].rotation, about(30, {0, 0, 1}) * about(90, {1, 0, 0})));
    CHECK(near(blend.out[0].scale, glm::vec3(2.0f, 1.0f, 0.5f)));

    // Over a base equal to its reference, weight 1 gives back the additive pose itself.
    blend.layers = {{reference, reference_weights, 1.0f, {}}};
    REQUIRE(blend.run());
    CHECK(near(blend.out[0].translation, pose[0].translation));
    CHECK(same_rotation(blend.out[0].rotation, pose[0].rotation));
    CHECK(near(blend.out[0].scale, pose[0].scale, 1e-5f));
    CHECK(std::abs(blend.out_weights[0] - 0.9f) < 1e-6f);
}

TEST_CASE("blending: additive layers apply in order, each masked per joint") {
    Blend blend(2, 0);
    std::vector<Transform> base(2), identity(2), first(2), second(2);
    for (std::size_t j = 0; j < 2; ++j) {
        first[j].rotation = about(90, {1, 0, 0});
        first[j].translation = {1, 0, 0};
        second[j].rotation = about(90, {0, 1, 0});
    }
    const std::vector<float> mask{0, 1};
    blend.layers = {{base, {}, 1.0f, {}}};
    blend.additive = {{first, identity, {}, {}, 1.0f, mask}, {second, identity, {}, {}, 1.0f, {}}};
    REQUIRE(blend.run());
    // Joint 0: the first layer is masked off, the second applies.
    CHECK(near(blend.out[0].translation, glm::vec3(0, 0, 0)));
    CHECK(same_rotation(blend.out[0].rotation, about(90, {0, 1, 0})));
    // Joint 1: x then y, in the joint's frame: Rx(90) * Ry(90), not Ry(90) * Rx(90).
    CHECK(near(blend.out[1].translation, glm::vec3(1, 0, 0)));
    CHECK(same_rotation(blend.out[1].rotation, about(90, {1, 0, 0}) * about(90, {0, 1, 0})));
    CHECK_FALSE(same_rotation(blend.out[1].rotation, about(90, {0, 1, 0}) * about(90, {1, 0, 0})));
    // Half a mask on the additive layer halves its difference at that joint.
    const std::vector<float> half{0.5f, 0.0f};
    blend.additive = {{first, identity, {}, {}, 1.0f, half}};
    REQUIRE(blend.run());
    CHECK(near(blend.out[0].translation, glm::vec3(0.5f, 0, 0)));
    CHECK(same_rotation(blend.out[0].rotation, about(45, {1, 0, 0})));
    CHECK(same_rotation(blend.out[1].rotation, glm::quat(1, 0, 0, 0)));
}
