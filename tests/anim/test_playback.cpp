// The Animator: wrap modes, speeds, layer handles, cross-fades, additive and masked layers
// through playback, the layer limit, and refused calls that change nothing.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <latticeskin/anim/animator.h>

using namespace latticeskin::anim;
using latticeskin::Result;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// Two joints (a root and a child); clip c holds the root's translation.x = 0, 10, 20 constant
// over 1 s; clip 3 ("ramp") takes it from 0 to 2 over 2 s and the child's from 0 to 4.
std::shared_ptr<const Model> model_with_clips() {
    auto model = std::make_shared<Model>();
    model->skeleton.add_joint("root", -1, Transform{});
    model->skeleton.add_joint("child", 0, Transform{});
    const float constant_times[] = {0.0f, 1.0f};
    for (const float x : {0.0f, 10.0f, 20.0f}) {
        AnimationClip clip;
        const float values[] = {x, 0, 0, x, 0, 0};
        clip.add_track(TrackPath::translation, Interpolation::linear, 0, 3, constant_times, values);
        model->clips.push_back(std::move(clip));
    }
    AnimationClip ramp;
    ramp.name = "ramp";
    const float ramp_times[] = {0.0f, 2.0f};
    const float root_values[] = {0, 0, 0, 2, 0, 0};
    const float child_values[] = {0, 0, 0, 4, 0, 0};
    ramp.add_track(TrackPath::translation, Interpolation::linear, 0, 3, ramp_times, root_values);
    ramp.add_track(TrackPath::translation, Interpolation::linear, 1, 3, ramp_times, child_values);
    model->clips.push_back(std::move(ramp));
    REQUIRE(model->validate().ok());
    return model;
}

Pose evaluated(Animator& animator, const Model& model) {
    Pose pose = make_rest_pose(model);
    REQUIRE(animator.evaluate(pose).ok());
    return pose;
}

float x_of(Animator& animator, const Model& model, std::uint32_t joint = 0) {
    return evaluated(animator, model).locals[joint].translation.x;
}

bool same(const LayerState& a, const LayerState& b) {
    return a.handle == b.handle && a.clip == b.clip && a.time == b.time && a.speed == b.speed &&
           a.wrap == b.wrap && a.mode == b.mode && a.weight == b.weight &&
           a.target_weight == b.target_weight && a.fade_rate == b.fade_rate &&
           a.fading_out == b.fading_out && a.reversed == b.reversed && a.finished == b.finished &&
           a.masked == b.masked;
}

// Everything a refused call must leave as it was: the layers and the pose they give.
struct Snapshot {
    std::vector<LayerState> layers;
    Pose pose;

    Snapshot(Animator& animator, const Model& model)
        : layers(animator.layers().begin(), animator.layers().end()),
          pose(evaluated(animator, model)) {}

    bool unchanged(Animator& animator, const Model& model) const {
        if (animator.layers().size() != layers.size()) return false;
        for (std::size_t i = 0; i < layers.size(); ++i) {
            if (!same(animator.layers()[i], layers[i])) return false;
        }
        const Pose now = evaluated(animator, model);
        for (std::size_t j = 0; j < now.locals.size(); ++j) {
            if (now.locals[j].translation != pose.locals[j].translation ||
                now.locals[j].rotation != pose.locals[j].rotation) {
                return false;
            }
        }
        return true;
    }
};

bool has_event(const Animator& animator, EventType type) {
    for (const Event& event : animator.events()) {
        if (event.type == type) return true;
    }
    return false;
}

std::size_t count_events(const Animator& animator, EventType type) {
    std::size_t count = 0;
    for (const Event& event : animator.events())
        count += event.type == type ? 1 : 0;
    return count;
}

}  // namespace

TEST_CASE("playback: loop wraps, speed scales, negative speed plays backwards") {
    const auto model = model_with_clips();
    Animator animator(model);
    REQUIRE(animator.play(3, WrapMode::loop, 2.0f).ok());
    REQUIRE(animator.advance(1.5f).ok());  // 3 s of a 2 s clip: 1 s
    CHECK(animator.layers()[0].time == 1.0f);
    CHECK(std::abs(x_of(animator, *model) - 1.0f) < 1e-6f);
    CHECK(count_events(animator, EventType::looped) == 1);

    REQUIRE(animator.play(3, WrapMode::loop, -1.0f, 0.5f).ok());
    REQUIRE(animator.advance(1.0f).ok());  // backwards from 0.5 s to -0.5 s: 1.5 s
    CHECK(animator.layers()[0].time == 1.5f);
    CHECK(std::abs(x_of(animator, *model) - 1.5f) < 1e-6f);
    CHECK(count_events(animator, EventType::looped) == 1);
    // Seeks: clamped, reflected (3 s of a 2 s ping-pong is 1 s into the way back), wrapped.
    REQUIRE(animator.play(3, WrapMode::clamp, 1.0f, -0.5f).ok());
    CHECK(animator.layers()[0].time == 0.0f);
    REQUIRE(animator.play(3, WrapMode::ping_pong, 1.0f, 3.0f).ok());
    CHECK(animator.layers()[0].time == 1.0f);
    CHECK(animator.layers()[0].reversed);
    REQUIRE(animator.play(3, WrapMode::loop, 1.0f, 5.0f).ok());
    CHECK(animator.layers()[0].time == 1.0f);
    CHECK(animator.play(9).message() == "clip 9 out of range (the model has 4)");
}

TEST_CASE("playback: a clamped clip stops at its duration, says it finished once, and holds") {
    const auto model = model_with_clips();
    Animator animator(model);
    REQUIRE(animator.play(3, WrapMode::clamp).ok());
    REQUIRE(animator.advance(5.0f).ok());
    CHECK(animator.layers()[0].time == 2.0f);  // not 5
    CHECK(animator.layers()[0].finished);
    CHECK(count_events(animator, EventType::finished) == 1);
    CHECK(x_of(animator, *model) == 2.0f);
    REQUIRE(animator.advance(1.0f).ok());
    CHECK(animator.events().empty());
    CHECK(animator.layers()[0].time == 2.0f);
    // Played backwards it leaves the end and finishes again at the start.
    REQUIRE(animator.set_speed(animator.layers()[0].handle, -1.0f).ok());
    REQUIRE(animator.advance(0.5f).ok());
    CHECK(animator.layers()[0].time == 1.5f);
    CHECK_FALSE(animator.layers()[0].finished);
    REQUIRE(animator.advance(3.0f).ok());
    CHECK(animator.layers()[0].time == 0.0f);
    CHECK(count_events(animator, EventType::finished) == 1);
}

TEST_CASE("playback: a once clip plays to its end, finishes and leaves the rest pose") {
    const auto model = model_with_clips();
    Animator animator(model);
    REQUIRE(animator.play(3, WrapMode::once).ok());
    const LayerHandle handle = animator.layers()[0].handle;
    REQUIRE(animator.advance(1.0f).ok());
    CHECK(std::abs(x_of(animator, *model) - 1.0f) < 1e-6f);
    REQUIRE(animator.advance(1.5f).ok());
    CHECK(has_event(animator, EventType::finished));
    CHECK(animator.events()[0].layer == handle);
    CHECK(animator.layers().empty());
    CHECK(animator.layer(handle) == nullptr);
    CHECK(x_of(animator, *model) == 0.0f);
}

TEST_CASE("playback: ping-pong turns at both ends") {
    const auto model = model_with_clips();
    Animator animator(model);
    REQUIRE(animator.play(3, WrapMode::ping_pong).ok());
    REQUIRE(animator.advance(2.5f).ok());  // to the end (2 s) and 0.5 s back
    CHECK(animator.layers()[0].time == 1.5f);
    CHECK(animator.layers()[0].reversed);
    CHECK(count_events(animator, EventType::looped) == 1);
    CHECK(std::abs(x_of(animator, *model) - 1.5f) < 1e-6f);
    REQUIRE(animator.advance(2.0f).ok());  // back to 0 and 0.5 s forward
    CHECK(animator.layers()[0].time == 0.5f);
    CHECK_FALSE(animator.layers()[0].reversed);
    CHECK(count_events(animator, EventType::looped) == 1);
    REQUIRE(animator.advance(8.0f).ok());  // two whole cycles: the same place, four turns
    CHECK(animator.layers()[0].time == 0.5f);
    CHECK(count_events(animator, EventType::looped) == 4);
}

TEST_CASE("playback: cross_fade blends linearly over its duration, then leaves the new clip") {
    const auto model = model_with_clips();
    Animator animator(model);
    REQUIRE(animator.play(0).ok());              // x = 0
    REQUIRE(animator.cross_fade(1, 1.0f).ok());  // to x = 10 over 1 s
    CHECK(x_of(animator, *model) == 0.0f);
    REQUIRE(animator.advance(0.25f).ok());
    CHECK(std::abs(x_of(animator, *model) - 2.5f) < 1e-5f);
    REQUIRE(animator.advance(0.5f).ok());
    CHECK(std::abs(x_of(animator, *model) - 7.5f) < 1e-5f);
    REQUIRE(animator.advance(0.5f).ok());
    CHECK(x_of(animator, *model) == 10.0f);
    CHECK(count_events(animator, EventType::faded_out) == 1);
    REQUIRE(animator.layers().size() == 1);
    CHECK(animator.layers()[0].clip == 1);

    // A cross-fade during a cross-fade fades everything playing out together.
    REQUIRE(animator.cross_fade(2, 1.0f).ok());  // 10 -> 20
    REQUIRE(animator.advance(0.5f).ok());
    REQUIRE(animator.cross_fade(0, 1.0f).ok());  // (15) -> 0
    REQUIRE(animator.advance(0.5f).ok());
    // Weights now: clip 1: 0.25, clip 2: 0.25, clip 0: 0.5 -> x = 2.5 + 5 + 0.
    CHECK(std::abs(x_of(animator, *model) - 7.5f) < 1e-5f);
}

TEST_CASE("playback: set_layers blends N clips with their weights") {
    const auto model = model_with_clips();
    Animator animator(model, 3);
    const ClipLayer layers[] = {{0, 0, 1, WrapMode::loop, 1, LayerMode::blend},
                                {1, 0, 1, WrapMode::loop, 1, LayerMode::blend},
                                {2, 0, 1, WrapMode::loop, 2, LayerMode::blend}};
    REQUIRE(animator.set_layers(layers).ok());
    CHECK(std::abs(x_of(animator, *model) - (0 * 0.25f + 10 * 0.25f + 20 * 0.5f)) < 1e-5f);
    animator.stop();
    CHECK(x_of(animator, *model) == 0.0f);
}

TEST_CASE("playback: handles change one layer's speed, weight, time and wrap in place") {
    const auto model = model_with_clips();
    Animator animator(model, 3);
    Result<LayerHandle> ramp = animator.add_layer({3, 0.0f, 1.0f, WrapMode::loop, 1.0f});
    Result<LayerHandle> ten = animator.add_layer({1, 0.0f, 1.0f, WrapMode::loop, 1.0f});
    REQUIRE(ramp.ok());
    REQUIRE(ten.ok());
    REQUIRE(animator.set_speed(*ramp, 2.0f).ok());
    REQUIRE(animator.advance(0.25f).ok());
    CHECK(animator.layer(*ramp)->time == 0.5f);
    CHECK(animator.layer(*ten)->time == 0.25f);
    // Weight 3 : 1 -> x = 0.75 * 0.5 + 0.25 * 10.
    REQUIRE(animator.set_weight(*ramp, 3.0f).ok());
    CHECK(std::abs(x_of(animator, *model) - (0.75f * 0.5f + 2.5f)) < 1e-5f);
    // A weight fade: 3 -> 1 over 1 s is 2 after half of it.
    REQUIRE(animator.set_weight(*ramp, 1.0f, 1.0f).ok());
    REQUIRE(animator.advance(0.5f).ok());
    CHECK(std::abs(animator.layer(*ramp)->weight - 2.0f) < 1e-6f);
    REQUIRE(animator.set_time(*ramp, 1.5f).ok());
    CHECK(animator.layer(*ramp)->time == 1.5f);
    REQUIRE(animator.set_wrap(*ramp, WrapMode::clamp).ok());
    REQUIRE(animator.advance(1.0f).ok());
    CHECK(animator.layer(*ramp)->time == 2.0f);
    CHECK(animator.layer(*ramp)->finished);
    // A removed layer's handle is refused, also once its slot plays another layer.
    REQUIRE(animator.stop(*ramp).ok());
    CHECK_FALSE(animator.set_speed(*ramp, 1.0f).ok());
    Result<LayerHandle> again = animator.add_layer({2, 0.0f, 1.0f, WrapMode::loop, 1.0f});
    REQUIRE(again.ok());
    CHECK(again->slot == ramp->slot);
    CHECK_FALSE(animator.set_speed(*ramp, 1.0f).ok());
    CHECK(animator.set_speed(*again, 1.0f).ok());
    // stop with a fade: removed with a faded_out event when its weight reaches zero.
    REQUIRE(animator.stop(*ten, 0.5f).ok());
    REQUIRE(animator.advance(0.25f).ok());
    CHECK(animator.layer(*ten) != nullptr);
    REQUIRE(animator.advance(0.25f).ok());
    CHECK(animator.layer(*ten) == nullptr);
    CHECK(has_event(animator, EventType::faded_out));
}

TEST_CASE("playback: past the layer limit a call fails with the limit and drops nothing") {
    const auto model = model_with_clips();
    Animator animator(model, 2);
    REQUIRE(animator.play(0).ok());
    REQUIRE(animator.cross_fade(1, 1.0f).ok());
    REQUIRE(animator.advance(0.5f).ok());
    const Snapshot before(animator, *model);
    CHECK(animator.cross_fade(2, 1.0f).message() ==
          "cross_fade: all 2 layers are in use (let fades finish, stop a layer, or make the "
          "instance with more layers)");
    CHECK(animator.add_layer({2}).status().message() == "add_layer: all 2 layers are in use");
    const ClipLayer three[3] = {};
    CHECK(animator.set_layers(three).message() == "3 layers, but this animator has room for 2");
    CHECK(before.unchanged(animator, *model));
    // Once the fade is over, a layer is free again.
    REQUIRE(animator.advance(0.5f).ok());
    CHECK(animator.cross_fade(2, 1.0f).ok());

    // An immediate cross-fade frees the blend layers first; with additive layers only, there is
    // no room.
    Animator one(model, 1);
    REQUIRE(one.add_layer({3, 0.0f, 1.0f, WrapMode::loop, 0.5f, LayerMode::additive}).ok());
    const Snapshot additive_only(one, *model);
    CHECK_FALSE(one.cross_fade(0, 0.0f).ok());
    CHECK(additive_only.unchanged(one, *model));
    REQUIRE(one.play(0).ok());
    CHECK(one.cross_fade(1, 0.0f).ok());
    CHECK(one.layers()[0].clip == 1);
}

TEST_CASE("playback: an additive layer adds its clip's change since its first frame") {
    const auto model = model_with_clips();
    Animator animator(model, 2);
    REQUIRE(animator.play(1).ok());  // x = 10
    // The ramp, additive: at 0.5 s it is 0.5 past its first frame (0); weight 0.5 adds 0.25.
    Result<LayerHandle> additive =
        animator.add_layer({3, 0.5f, 1.0f, WrapMode::loop, 0.5f, LayerMode::additive});
    REQUIRE(additive.ok());
    CHECK(std::abs(x_of(animator, *model) - 10.25f) < 1e-5f);
    // Against the frame at 2 s (x = 2) instead: 0.5 * (0.5 - 2).
    REQUIRE(animator.set_additive_reference(*additive, 3, 2.0f).ok());
    CHECK(std::abs(x_of(animator, *model) - 9.25f) < 1e-5f);
    // Against a given pose: the rest pose (x = 0).
    const Pose rest = make_rest_pose(*model);
    REQUIRE(animator.set_additive_reference(*additive, rest.locals, rest.morph_weights).ok());
    CHECK(std::abs(x_of(animator, *model) - 10.25f) < 1e-5f);
    // A cross-fade leaves additive layers playing.
    REQUIRE(animator.cross_fade(0, 0.0f).ok());
    CHECK(animator.layers().size() == 2);
    CHECK(std::abs(x_of(animator, *model) - 0.25f) < 1e-5f);
}

TEST_CASE("playback: a masked layer plays on its joints only") {
    const auto model = model_with_clips();
    Animator animator(model, 2);
    REQUIRE(animator.play(3, WrapMode::loop, 1.0f, 1.0f).ok());  // root 1, child 2
    Result<LayerHandle> upper =
        animator.add_layer({3, 2.0f, 1.0f, WrapMode::clamp, 1.0f});  // root 2, child 4
    REQUIRE(upper.ok());
    const float child_only[] = {0.0f, 1.0f};
    REQUIRE(animator.set_mask(*upper, child_only).ok());
    CHECK(animator.layer(*upper)->masked);
    const Pose pose = evaluated(animator, *model);
    CHECK(std::abs(pose.locals[0].translation.x - 1.0f) < 1e-6f);  // the base alone
    CHECK(std::abs(pose.locals[1].translation.x - 3.0f) < 1e-6f);  // (2 + 4) / 2
    REQUIRE(animator.set_mask(*upper, {}).ok());
    CHECK(std::abs(x_of(animator, *model) - 1.5f) < 1e-6f);
}

TEST_CASE("playback: a refused call changes nothing: non-finite and negative inputs") {
    const auto model = model_with_clips();
    Animator animator(model, 3);
    REQUIRE(animator.play(3, WrapMode::loop, 1.0f, 0.5f).ok());
    Result<LayerHandle> additive =
        animator.add_layer({3, 0.0f, 1.0f, WrapMode::loop, 0.5f, LayerMode::additive});
    REQUIRE(additive.ok());
    const LayerHandle base = animator.layers()[0].handle;
    REQUIRE(animator.advance(0.25f).ok());
    const Snapshot before(animator, *model);
    const auto refused = [&](const latticeskin::Status& status) {
        CHECK_FALSE(status.ok());
        CHECK(before.unchanged(animator, *model));
    };
    for (const float bad : {kNaN, kInf, -kInf}) {
        CAPTURE(bad);
        refused(animator.play(0, WrapMode::loop, bad));
        refused(animator.play(0, WrapMode::loop, 1.0f, bad));
        refused(animator.cross_fade(0, bad));
        refused(animator.cross_fade(0, 1.0f, WrapMode::loop, bad));
        refused(animator.cross_fade(0, 1.0f, WrapMode::loop, 1.0f, bad));
        refused(animator.add_layer({0, bad}).status());
        refused(animator.add_layer({0, 0.0f, bad}).status());
        refused(animator.add_layer({0, 0.0f, 1.0f, WrapMode::loop, bad}).status());
        refused(animator.add_layer({0}, bad).status());
        const ClipLayer layers[] = {{0}, {1, bad}};
        refused(animator.set_layers(layers));
        refused(animator.stop(base, bad));
        refused(animator.set_speed(base, bad));
        refused(animator.set_weight(base, bad));
        refused(animator.set_weight(base, 1.0f, bad));
        refused(animator.set_time(base, bad));
        CHECK_FALSE(animator.set_time(bad));
        CHECK(before.unchanged(animator, *model));
        const float mask[] = {1.0f, bad};
        refused(animator.set_mask(base, mask));
        refused(animator.set_additive_reference(*additive, 3, bad));
        Pose reference = make_rest_pose(*model);
        reference.locals[1].translation.y = bad;
        refused(
            animator.set_additive_reference(*additive, reference.locals, reference.morph_weights));
        refused(animator.advance(bad));
    }
    // Negative where it means nothing; weights out of range.
    refused(animator.advance(-0.1f));
    refused(animator.cross_fade(0, -1.0f));
    refused(animator.add_layer({0}, -1.0f).status());
    refused(animator.add_layer({0, 0.0f, 1.0f, WrapMode::loop, -1.0f}).status());
    refused(
        animator.add_layer({0, 0.0f, 1.0f, WrapMode::loop, 1.5f, LayerMode::additive}).status());
    refused(animator.stop(base, -1.0f));
    refused(animator.set_weight(base, -1.0f));
    refused(animator.set_weight(base, 1.0f, -1.0f));
    refused(animator.set_weight(*additive, 1.5f));
    const float over_one[] = {1.0f, 1.5f};
    refused(animator.set_mask(base, over_one));
    const float too_few[] = {1.0f};
    refused(animator.set_mask(base, too_few));
    refused(animator.set_additive_reference(base, 3, 0.0f));  // not additive
    // A stale handle.
    LayerHandle stale = base;
    stale.generation += 7;
    refused(animator.set_speed(stale, 1.0f));
    // What is meaningful stays accepted: negative speeds and times.
    CHECK(animator.set_speed(base, -1.0f).ok());
    CHECK(animator.set_time(base, -0.25f).ok());
    CHECK(animator.layer(base)->time == 1.75f);
}
