// Playback state of one instance: which clips play as layers, at what time, speed and weight,
// how each wraps, whether it blends or adds, and what happened during the last update (events,
// root motion). evaluate() samples every layer and blends them (blending.h). Everything is
// sized when the animator is made: no call allocates afterwards.
//
// Layers. At most max_layers play at once, chosen at construction; a call that would need
// more (add_layer, cross_fade, set_layers) fails and changes nothing: nothing is dropped
// silently. A layer is reached through its LayerHandle, valid until the layer is removed
// (stop, a fade-out reaching zero, a once layer finishing); a stale handle is refused.
//
// Time. A layer's time is its position in its clip, always within [0, duration]; advance(dt)
// moves it by speed * dt (negative speeds play backwards) and wraps it as the layer's WrapMode
// says. Seeking (set_time) jumps without events or root motion.
//
// Events. advance() records, in order, per layer: markers crossed (clip.h), loops and
// ping-pong turns, a once or clamp layer finishing, a fade-out ending. A marker fires when
// playback moves onto or across it, from either side, at any speed, as often as it is crossed
// (several loops in one update cross it several times), never when playback starts on it. On
// a looping clip, times 0 and duration are one instant: a marker at either fires once per wrap.
// At most max_events are kept per update; events_overflowed() says when more happened.
//
// Root motion (enable_root_motion). The joint's horizontal travel and its heading (turn about
// +y) are taken out of the pose, which stays where the clip starts, and reported per update as
// root_motion(), blended over the blend layers by their weights (additive layers move no root):
// continuous across loops and cross-fades, and over one loop of a clip its composition is the
// clip's own displacement.
//
// Errors. Every call taking a time, speed, weight or duration refuses non-finite values (and
// negative ones where they mean nothing: dt, durations, weights), and a refused call changes
// nothing.
//
// Threads: one animator per thread; the model is shared read-only.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/anim/blending.h"
#include "latticeskin/anim/model.h"
#include "latticeskin/anim/pose.h"
#include "latticeskin/anim/sampling.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

enum class WrapMode : std::uint8_t {
    once,       // plays to the end (the start, backwards), reports finished, then is removed
    loop,       // wraps around, reporting looped at each wrap
    ping_pong,  // turns around at either end, reporting looped at each turn
    clamp,      // plays to the end, reports finished once, and holds the last frame
};
const char* to_string(WrapMode wrap);

enum class LayerMode : std::uint8_t {
    blend,     // mixed with the other blend layers by relative weight
    additive,  // its difference to a reference pose, added over the blend (blending.h)
};

struct LayerHandle {
    std::uint32_t slot = ~0u;
    std::uint32_t generation = 0;
    friend bool operator==(const LayerHandle&, const LayerHandle&) = default;
};

// What a layer plays: the description add_layer and set_layers take.
struct ClipLayer {
    std::uint32_t clip = 0;
    float time = 0.0f;   // where it starts; any finite time, placed as a seek places it
    float speed = 1.0f;  // clip seconds per second; negative plays backwards
    WrapMode wrap = WrapMode::loop;
    float weight = 1.0f;  // blend: >= 0 (relative); additive: within [0, 1]
    LayerMode mode = LayerMode::blend;
};

struct LayerState {
    LayerHandle handle;
    std::uint32_t clip = 0;
    float time = 0.0f;  // within [0, duration]
    float speed = 1.0f;
    WrapMode wrap = WrapMode::loop;
    LayerMode mode = LayerMode::blend;
    float weight = 1.0f;         // now
    float target_weight = 1.0f;  // where a fade is heading
    float fade_rate = 0.0f;      // weight per second towards target_weight (0: not fading)
    bool fading_out = false;     // removed, with a faded_out event, when weight reaches 0
    bool reversed = false;       // ping_pong: in the backward half of the cycle
    bool finished = false;       // clamp: reached its end and holds
    bool masked = false;         // has joint weights (set_mask)
};

enum class EventType : std::uint8_t {
    marker,     // playback crossed clips[clip].markers[marker]
    looped,     // a loop wrapped or a ping-pong turned
    finished,   // a once or clamp layer reached its end
    faded_out,  // a fade-out reached weight 0 and removed the layer
};
const char* to_string(EventType type);

struct Event {
    EventType type = EventType::marker;
    LayerHandle layer;
    std::uint32_t clip = 0;
    std::uint32_t marker = 0;  // marker events
};

// The root joint's motion over one update, in the character's frame at the update's start
// (y up): apply it as world = world * translate(translation) * rotate_y(heading).
struct RootMotion {
    glm::vec3 translation{0.0f};  // y is 0: vertical motion stays in the pose
    float heading = 0.0f;         // radians about +y
};

namespace detail {
// A position on the ground and a heading about +y, in model space: how root motion sees the
// root joint.
struct PlanarFrame {
    float x = 0.0f;
    float z = 0.0f;
    float heading = 0.0f;
};
}  // namespace detail

class Animator {
public:
    Animator() = default;  // to assign one to; every call needs a model
    // Room for `max_layers` layers (at least 1) and `max_events` events per update.
    explicit Animator(std::shared_ptr<const Model> model, std::uint32_t max_layers = 4,
                      std::uint32_t max_events = 64);

    std::uint32_t max_layers() const { return static_cast<std::uint32_t>(slots_.size()); }
    // The playing layers, in the order they were added (additive layers apply in this order).
    std::span<const LayerState> layers() const { return layers_; }
    // The layer's state, or null when the handle is stale.
    const LayerState* layer(LayerHandle handle) const;

    // Removes every layer: evaluate() gives the rest pose.
    void stop();
    // One blend layer at full weight, replacing every layer (it is layers().back()).
    Status play(std::uint32_t clip, WrapMode wrap = WrapMode::loop, float speed = 1.0f,
                float start_time = 0.0f);
    // Fades `clip` in (to weight 1) and every blend layer out, linearly over `duration`
    // seconds, or replaces the blend layers at once when duration is 0; additive layers play
    // on. The new layer is layers().back(). Needs a free layer (fading layers hold theirs).
    Status cross_fade(std::uint32_t clip, float duration, WrapMode wrap = WrapMode::loop,
                      float speed = 1.0f, float start_time = 0.0f);
    // Adds a layer, fading it in from 0 to its weight over `fade_in` seconds. An additive
    // layer's reference is its clip's frame at time 0 (set_additive_reference changes it).
    Result<LayerHandle> add_layer(const ClipLayer& layer, float fade_in = 0.0f);
    // Replaces every layer with these (at most max_layers).
    Status set_layers(std::span<const ClipLayer> layers);
    // Removes the layer at once, or fades it out over `fade_out` seconds.
    Status stop(LayerHandle handle, float fade_out = 0.0f);

    Status set_speed(LayerHandle handle, float speed);
    // Moves the weight to `weight` linearly over `fade` seconds (at once for 0); cancels a
    // fade-out.
    Status set_weight(LayerHandle handle, float weight, float fade = 0.0f);
    // Seeks the layer: a loop wraps `time` into [0, duration), a ping-pong reflects it into
    // [0, duration] (and plays backwards if it lands in the return half), once and clamp clamp
    // it; a clip of duration 0 stays at 0.
    Status set_time(LayerHandle handle, float time);
    Status set_wrap(LayerHandle handle, WrapMode wrap);
    // Per-joint weights in [0, 1] (one per skeleton joint) that scale the layer's weight, e.g.
    // upper body only; empty removes the mask.
    Status set_mask(LayerHandle handle, std::span<const float> joint_weights);
    // An additive layer's reference: a frame of a clip, or a pose (one local per joint, one
    // weight per morph weight).
    Status set_additive_reference(LayerHandle handle, std::uint32_t clip, float time);
    Status set_additive_reference(LayerHandle handle, std::span<const Transform> locals,
                                  std::span<const float> morph_weights);

    // Seeks every layer to `time`. Returns false, changing nothing, for a non-finite time (a
    // bool, not a Status, while callers that cannot check one remain).
    bool set_time(float time);

    // Takes the root motion of `joint` out of the pose from now on (heading too, unless
    // `heading` is false). The joint's ancestors are taken at their rest pose, and its rest
    // model matrix must be a rotation with uniform scale.
    Status enable_root_motion(std::uint32_t joint, bool heading = true);
    void disable_root_motion();

    // Advances every layer by dt >= 0 seconds: times, fades, events, root motion, and drops
    // the layers that finished or faded out.
    Status advance(float dt);
    // What the last advance() did.
    std::span<const Event> events() const { return {events_.data(), event_count_}; }
    bool events_overflowed() const { return events_overflowed_; }
    const RootMotion& root_motion() const { return root_motion_; }

    // The blended pose at the current times; `out` has the model's sizes (make_rest_pose).
    Status evaluate(Pose& out);

private:
    using PlanarFrame = detail::PlanarFrame;
    struct RootClip {  // per clip, while root motion is on
        std::int32_t translation_track = -1;
        std::int32_t rotation_track = -1;
        PlanarFrame start;  // at time 0
        PlanarFrame end;    // at the duration
    };
    struct Slot {  // per layer slot
        std::uint32_t generation = 0;
        bool used = false;
        ClipCursor cursor;
        Pose pose;  // sampled scratch
        Vector<float> mask;
        Pose reference;                    // additive
        std::int32_t reference_clip = -1;  // the reference is a clip's frame (-1: a given pose)
        float reference_time = 0.0f;
        PlanarFrame frame;  // the root at the layer's time
    };

    Status check_clip(std::uint32_t clip) const;
    Status check_layer(const ClipLayer& layer) const;
    LayerState* find(LayerHandle handle);
    Slot& slot_of(const LayerState& state) { return slots_[state.handle.slot]; }
    LayerHandle insert(const ClipLayer& layer, float fade_in);
    void remove_at(std::size_t index);
    void emit(EventType type, const LayerState& state, std::uint32_t marker = 0);
    void sample_reference(Slot& slot, std::uint32_t clip, float time);
    void sample_layer(const LayerState& state, Pose& out);
    // Root motion: the frame of `clip` at `time`, and the pose's root moved to the clip's start.
    PlanarFrame root_frame(std::uint32_t clip, float time) const;
    void hold_root_in_place(std::uint32_t clip, const PlanarFrame& frame, Pose& pose) const;
    // Moves a layer by its speed over dt: events, and its root motion into `motion`.
    void advance_time(LayerState& state, float dt, PlanarFrame& motion);
    void emit_markers(const LayerState& state, float from, float to, bool wrapping);

    std::shared_ptr<const Model> model_;
    Pose rest_pose_;
    Vector<Slot> slots_;
    Vector<LayerState> layers_;  // capacity max_layers
    Vector<BlendLayer> blend_inputs_;
    Vector<AdditiveLayer> additive_inputs_;
    Vector<Event> events_;  // max_events entries, the first event_count_ recorded
    std::uint32_t event_count_ = 0;
    bool events_overflowed_ = false;
    Vector<PlanarFrame> layer_motion_;  // per layer of the update
    Vector<float> start_weights_;

    bool root_motion_on_ = false;
    bool root_heading_ = true;
    std::uint32_t root_joint_ = 0;
    glm::mat4 root_parent_{1.0f};  // the root joint's parent at rest, model space
    glm::mat4 root_parent_inverse_{1.0f};
    glm::quat root_parent_rotation_{1.0f, 0.0f, 0.0f, 0.0f};
    Vector<RootClip> root_clips_;  // per clip
    RootMotion root_motion_;
};

}  // namespace latticeskin::anim
