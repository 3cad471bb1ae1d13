#include "latticeskin/anim/animator.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "latticeskin/anim/local_to_model.h"
#include "latticeskin/common/finite.h"
#include "track_value.h"

namespace latticeskin::anim {

namespace {

constexpr float kTwoPi = 6.28318530717958648f;
const glm::vec3 kUp(0.0f, 1.0f, 0.0f);

bool valid(WrapMode wrap) {
    return wrap == WrapMode::once || wrap == WrapMode::loop || wrap == WrapMode::ping_pong ||
           wrap == WrapMode::clamp;
}

// The clip time of a seek to `time`, and whether ping-pong is then in its backward half.
float place(float time, float duration, WrapMode wrap, bool& reversed) {
    reversed = false;
    if (!(duration > 0.0f)) return 0.0f;
    switch (wrap) {
        case WrapMode::once:
        case WrapMode::clamp: return std::clamp(time, 0.0f, duration);
        case WrapMode::loop: {
            float wrapped = std::fmod(time, duration);
            if (wrapped < 0.0f) wrapped += duration;
            return wrapped < duration ? wrapped : 0.0f;  // -tiny + duration rounds to duration
        }
        case WrapMode::ping_pong: {
            float phase = std::fmod(time, 2.0f * duration);
            if (phase < 0.0f) phase += 2.0f * duration;
            if (phase <= duration) return phase;
            reversed = true;
            return std::max(0.0f, 2.0f * duration - phase);
        }
    }
    return 0.0f;
}

}  // namespace

const char* to_string(WrapMode wrap) {
    switch (wrap) {
        case WrapMode::once: return "once";
        case WrapMode::loop: return "loop";
        case WrapMode::ping_pong: return "ping-pong";
        case WrapMode::clamp: return "clamp";
    }
    return "unknown";
}

const char* to_string(EventType type) {
    switch (type) {
        case EventType::marker: return "marker";
        case EventType::looped: return "looped";
        case EventType::finished: return "finished";
        case EventType::faded_out: return "faded out";
    }
    return "unknown";
}

// Planar frames: a heading h about +y maps (x, z) to (x cos h + z sin h, -x sin h + z cos h).
namespace {

using Frame = detail::PlanarFrame;

Frame compose(const Frame& a, const Frame& b) {
    const float c = std::cos(a.heading);
    const float s = std::sin(a.heading);
    return {a.x + c * b.x + s * b.z, a.z - s * b.x + c * b.z, a.heading + b.heading};
}

Frame inverse(const Frame& a) {
    const float c = std::cos(a.heading);
    const float s = std::sin(a.heading);
    return {-(c * a.x - s * a.z), -(s * a.x + c * a.z), -a.heading};
}

// b seen from a, with the heading change taken the short way round.
Frame relative(const Frame& a, const Frame& b) {
    Frame r = compose(inverse(a), b);
    r.heading = std::remainder(r.heading, kTwoPi);
    return r;
}

Frame power(Frame base, double count) {
    Frame result;
    auto k = static_cast<std::uint64_t>(std::min(count, 9.0e18));
    while (k != 0) {
        if ((k & 1) != 0) result = compose(result, base);
        base = compose(base, base);
        k >>= 1;
    }
    return result;
}

}  // namespace

Animator::Animator(std::shared_ptr<const Model> model, std::uint32_t max_layers,
                   std::uint32_t max_events)
    : model_(std::move(model)) {
    max_layers = std::max(max_layers, 1u);
    rest_pose_ = make_rest_pose(*model_);
    std::size_t key_groups = 0;
    for (const AnimationClip& clip : model_->clips)
        key_groups = std::max(key_groups, clip.layout.key_groups.size());
    slots_.resize(max_layers);
    for (Slot& slot : slots_) {
        slot.cursor = ClipCursor(key_groups);
        slot.pose = rest_pose_;
        slot.reference = rest_pose_;
        slot.mask.assign(model_->skeleton.joint_count(), 1.0f);
    }
    layers_.reserve(max_layers);
    blend_inputs_.resize(max_layers);
    additive_inputs_.resize(max_layers);
    events_.resize(max_events);
    root_clips_.resize(model_->clips.size());
}

Status Animator::check_clip(std::uint32_t clip) const {
    if (clip >= model_->clips.size()) {
        return invalid_argument(
            format("clip %u out of range (the model has %zu)", clip, model_->clips.size()));
    }
    return {};
}

Status Animator::check_layer(const ClipLayer& layer) const {
    LATTICESKIN_RETURN_IF_ERROR(check_clip(layer.clip));
    if (!std::isfinite(layer.time) || !std::isfinite(layer.speed)) {
        return invalid_argument(format("clip %u: time %g and speed %g must be finite", layer.clip,
                                       double(layer.time), double(layer.speed)));
    }
    if (!valid(layer.wrap) ||
        (layer.mode != LayerMode::blend && layer.mode != LayerMode::additive)) {
        return invalid_argument(format("clip %u: unknown wrap or layer mode", layer.clip));
    }
    const bool additive = layer.mode == LayerMode::additive;
    if (!is_finite_non_negative(layer.weight) || (additive && layer.weight > 1.0f)) {
        return invalid_argument(format("clip %u: weight %g is not %s", layer.clip,
                                       double(layer.weight),
                                       additive ? "within [0, 1]" : "finite and >= 0"));
    }
    return {};
}

const LayerState* Animator::layer(LayerHandle handle) const {
    for (const LayerState& state : layers_) {
        if (state.handle == handle) return &state;
    }
    return nullptr;
}

LayerState* Animator::find(LayerHandle handle) {
    return const_cast<LayerState*>(std::as_const(*this).layer(handle));
}

namespace {

Status stale(LayerHandle handle) {
    return invalid_argument(format("layer handle (slot %u, generation %u) is not a playing layer",
                                   handle.slot, handle.generation));
}

}  // namespace

LayerHandle Animator::insert(const ClipLayer& layer, float fade_in) {
    assert(layers_.size() < slots_.size());
    std::uint32_t slot_index = 0;
    while (slots_[slot_index].used)
        ++slot_index;
    Slot& slot = slots_[slot_index];
    slot.used = true;
    ++slot.generation;
    slot.cursor.reset();

    LayerState state;
    state.handle = LayerHandle{slot_index, slot.generation};
    state.clip = layer.clip;
    state.time = place(layer.time, model_->clips[layer.clip].duration, layer.wrap, state.reversed);
    state.speed = layer.speed;
    state.wrap = layer.wrap;
    state.mode = layer.mode;
    state.target_weight = layer.weight;
    // A fade so short that its rate overflows (a denormal duration) happens at once.
    const float rate = fade_in > 0.0f ? layer.weight / fade_in : 0.0f;
    const bool fades = rate != 0.0f && std::isfinite(rate);
    state.weight = fades ? 0.0f : layer.weight;
    state.fade_rate = fades ? rate : 0.0f;
    if (root_motion_on_) slot.frame = root_frame(layer.clip, state.time);
    if (layer.mode == LayerMode::additive) sample_reference(slot, layer.clip, 0.0f);
    layers_.push_back(state);
    return state.handle;
}

void Animator::remove_at(std::size_t index) {
    slots_[layers_[index].handle.slot].used = false;
    layers_.erase(layers_.begin() + std::ptrdiff_t(index));
}

void Animator::stop() {
    while (!layers_.empty())
        remove_at(layers_.size() - 1);
}

Status Animator::play(std::uint32_t clip, WrapMode wrap, float speed, float start_time) {
    const ClipLayer layer{clip, start_time, speed, wrap, 1.0f, LayerMode::blend};
    LATTICESKIN_RETURN_IF_ERROR(check_layer(layer));
    stop();
    insert(layer, 0.0f);
    return {};
}

Status Animator::cross_fade(std::uint32_t clip, float duration, WrapMode wrap, float speed,
                            float start_time) {
    const ClipLayer layer{clip, start_time, speed, wrap, 1.0f, LayerMode::blend};
    LATTICESKIN_RETURN_IF_ERROR(check_layer(layer));
    if (!is_finite_non_negative(duration)) {
        return invalid_argument(
            format("cross_fade: duration %g is not finite and >= 0", double(duration)));
    }
    const bool room = layers_.size() < slots_.size() ||
                      std::any_of(layers_.begin(), layers_.end(), [](const LayerState& layer) {
                          return layer.mode == LayerMode::blend;
                      });
    if (!room || (duration > 0.0f && layers_.size() == slots_.size())) {
        return invalid_argument(
            format("cross_fade: all %zu layers are in use (let fades finish, stop a layer, or "
                   "make the instance with more layers)",
                   slots_.size()));
    }
    if (duration == 0.0f) {
        for (std::size_t i = layers_.size(); i-- > 0;) {
            if (layers_[i].mode == LayerMode::blend) remove_at(i);
        }
        insert(layer, 0.0f);
        return {};
    }
    for (LayerState& state : layers_) {
        if (state.mode != LayerMode::blend) continue;
        state.fading_out = true;
        state.target_weight = 0.0f;
        state.fade_rate = -state.weight / duration;
        if (!std::isfinite(state.fade_rate)) {  // too short a fade for float: at once
            state.weight = 0.0f;
            state.fade_rate = 0.0f;
        }
    }
    insert(layer, duration);
    return {};
}

Result<LayerHandle> Animator::add_layer(const ClipLayer& layer, float fade_in) {
    LATTICESKIN_RETURN_IF_ERROR(check_layer(layer));
    if (!is_finite_non_negative(fade_in)) {
        return invalid_argument(
            format("add_layer: fade-in %g is not finite and >= 0", double(fade_in)));
    }
    if (layers_.size() == slots_.size()) {
        return invalid_argument(format("add_layer: all %zu layers are in use", slots_.size()));
    }
    return insert(layer, fade_in);
}

Status Animator::set_layers(std::span<const ClipLayer> layers) {
    if (layers.size() > slots_.size()) {
        return invalid_argument(
            format("%zu layers, but this animator has room for %zu", layers.size(), slots_.size()));
    }
    for (const ClipLayer& layer : layers)
        LATTICESKIN_RETURN_IF_ERROR(check_layer(layer));
    stop();
    for (const ClipLayer& layer : layers)
        insert(layer, 0.0f);
    return {};
}

Status Animator::stop(LayerHandle handle, float fade_out) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    if (!is_finite_non_negative(fade_out)) {
        return invalid_argument(
            format("stop: fade-out %g is not finite and >= 0", double(fade_out)));
    }
    const float rate = -state->weight / fade_out;
    if (fade_out == 0.0f || !std::isfinite(rate)) {  // at once (also a fade too short for float)
        remove_at(std::size_t(state - layers_.data()));
        return {};
    }
    state->fading_out = true;
    state->target_weight = 0.0f;
    state->fade_rate = rate;
    return {};
}

Status Animator::set_speed(LayerHandle handle, float speed) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    if (!std::isfinite(speed))
        return invalid_argument(format("set_speed: %g is not finite", double(speed)));
    state->speed = speed;
    return {};
}

Status Animator::set_weight(LayerHandle handle, float weight, float fade) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    const bool additive = state->mode == LayerMode::additive;
    if (!is_finite_non_negative(weight) || (additive && weight > 1.0f) ||
        !is_finite_non_negative(fade)) {
        return invalid_argument(format("set_weight: weight %g (%s) over %g s (finite, >= 0)",
                                       double(weight), additive ? "within [0, 1]" : ">= 0",
                                       double(fade)));
    }
    state->fading_out = false;
    state->target_weight = weight;
    const float rate = fade > 0.0f ? (weight - state->weight) / fade : 0.0f;
    if (fade == 0.0f || !std::isfinite(rate)) {  // at once (also a fade too short for float)
        state->weight = weight;
        state->fade_rate = 0.0f;
    } else {
        state->fade_rate = rate;
    }
    return {};
}

Status Animator::set_time(LayerHandle handle, float time) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    if (!std::isfinite(time))
        return invalid_argument(format("set_time: %g is not finite", double(time)));
    state->time = place(time, model_->clips[state->clip].duration, state->wrap, state->reversed);
    state->finished = false;
    if (root_motion_on_) slot_of(*state).frame = root_frame(state->clip, state->time);
    return {};
}

bool Animator::set_time(float time) {
    if (!std::isfinite(time)) return false;
    for (const LayerState& state : layers_) {
        const Status seeked = set_time(state.handle, time);
        assert(seeked.ok());
        (void)seeked;
    }
    return true;
}

Status Animator::set_wrap(LayerHandle handle, WrapMode wrap) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    if (!valid(wrap)) return invalid_argument("set_wrap: unknown wrap mode");
    state->wrap = wrap;
    state->finished = false;
    const float duration = model_->clips[state->clip].duration;
    if (wrap != WrapMode::ping_pong) state->reversed = false;
    if (wrap == WrapMode::loop && state->time >= duration) state->time = 0.0f;
    if (root_motion_on_) slot_of(*state).frame = root_frame(state->clip, state->time);
    return {};
}

Status Animator::set_mask(LayerHandle handle, std::span<const float> joint_weights) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    const std::size_t joints = model_->skeleton.joint_count();
    if (!joint_weights.empty() && joint_weights.size() != joints) {
        return invalid_argument(
            format("set_mask: %zu joint weights for %zu joints", joint_weights.size(), joints));
    }
    for (std::size_t j = 0; j < joint_weights.size(); ++j) {
        if (!(joint_weights[j] >= 0.0f && joint_weights[j] <= 1.0f)) {
            return invalid_argument(format("set_mask: joint %zu has weight %g, not within [0, 1]",
                                           j, double(joint_weights[j])));
        }
    }
    Slot& slot = slot_of(*state);
    if (joint_weights.empty()) {
        std::fill(slot.mask.begin(), slot.mask.end(), 1.0f);
    } else {
        std::copy(joint_weights.begin(), joint_weights.end(), slot.mask.begin());
    }
    state->masked = !joint_weights.empty();
    return {};
}

void Animator::sample_reference(Slot& slot, std::uint32_t clip, float time) {
    reset_to_rest(*model_, slot.reference);
    SamplingJob job;
    job.clip = &model_->clips[clip];
    job.time = time;
    job.locals = slot.reference.locals;
    job.morph_weights = slot.reference.morph_weights;
    const bool sampled = job.run();
    assert(sampled);
    (void)sampled;
    if (root_motion_on_) hold_root_in_place(clip, root_frame(clip, time), slot.reference);
    slot.reference_clip = std::int32_t(clip);
    slot.reference_time = time;
}

Status Animator::set_additive_reference(LayerHandle handle, std::uint32_t clip, float time) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    if (state->mode != LayerMode::additive)
        return invalid_argument("set_additive_reference: the layer is not additive");
    LATTICESKIN_RETURN_IF_ERROR(check_clip(clip));
    if (!std::isfinite(time))
        return invalid_argument(format("set_additive_reference: time %g", double(time)));
    sample_reference(slot_of(*state), clip,
                     std::clamp(time, 0.0f, std::max(model_->clips[clip].duration, 0.0f)));
    return {};
}

Status Animator::set_additive_reference(LayerHandle handle, std::span<const Transform> locals,
                                        std::span<const float> morph_weights) {
    LayerState* state = find(handle);
    if (state == nullptr) return stale(handle);
    if (state->mode != LayerMode::additive)
        return invalid_argument("set_additive_reference: the layer is not additive");
    if (locals.size() != rest_pose_.locals.size() ||
        morph_weights.size() != rest_pose_.morph_weights.size()) {
        return invalid_argument(
            format("set_additive_reference: %zu locals and %zu morph weights "
                   "for %zu joints and %zu weights",
                   locals.size(), morph_weights.size(), rest_pose_.locals.size(),
                   rest_pose_.morph_weights.size()));
    }
    for (std::size_t j = 0; j < locals.size(); ++j) {
        const Transform& t = locals[j];
        const float norm = glm::length(t.rotation);
        bool ok = std::isfinite(norm) && std::abs(norm - 1.0f) <= 1e-3f;
        for (int c = 0; c < 3; ++c) {
            ok = ok && std::isfinite(t.translation[c]) && std::isfinite(t.scale[c]) &&
                 t.scale[c] != 0.0f;
        }
        if (!ok) {
            return invalid_argument(
                format("set_additive_reference: joint %zu is not finite, its "
                       "rotation not unit or a scale zero",
                       j));
        }
    }
    for (const float w : morph_weights) {
        if (!std::isfinite(w))
            return invalid_argument("set_additive_reference: a morph weight is not finite");
    }
    Slot& slot = slot_of(*state);
    std::copy(locals.begin(), locals.end(), slot.reference.locals.begin());
    std::copy(morph_weights.begin(), morph_weights.end(), slot.reference.morph_weights.begin());
    slot.reference_clip = -1;
    return {};
}

// Root motion.

Status Animator::enable_root_motion(std::uint32_t joint, bool heading) {
    const Skeleton& skeleton = model_->skeleton;
    if (joint >= skeleton.joint_count()) {
        return invalid_argument(
            format("enable_root_motion: joint %u of %u", joint, skeleton.joint_count()));
    }
    glm::mat4 parent(1.0f);
    if (skeleton.parents[joint] >= 0) {
        Vector<glm::mat4> rest(skeleton.joint_count());
        LocalToModelJob job{skeleton.parents, skeleton.rest, rest, 0};
        if (!job.run()) return invalid_argument("enable_root_motion: the skeleton is invalid");
        parent = rest[std::size_t(skeleton.parents[joint])];
    }
    const float scale = glm::length(glm::vec3(parent[0]));
    bool similarity = scale > 0.0f;
    for (int a = 0; a < 3 && similarity; ++a) {
        similarity = std::abs(glm::length(glm::vec3(parent[a])) - scale) <= 1e-3f * scale &&
                     std::abs(glm::dot(glm::vec3(parent[a]), glm::vec3(parent[(a + 1) % 3]))) <=
                         1e-3f * scale * scale;
    }
    if (!similarity) {
        return invalid_argument(
            format("enable_root_motion: joint %u's parent shears or scales "
                   "unevenly at rest",
                   joint));
    }
    root_joint_ = joint;
    root_heading_ = heading;
    root_parent_ = parent;
    root_parent_inverse_ = glm::inverse(parent);
    root_parent_rotation_ = glm::normalize(glm::quat_cast(glm::mat3(parent) / scale));
    for (std::uint32_t c = 0; c < model_->clips.size(); ++c) {
        const AnimationClip& clip = model_->clips[c];
        RootClip& root = root_clips_[c];
        root = RootClip{};
        for (std::size_t t = 0; t < clip.tracks.size(); ++t) {
            if (clip.tracks[t].target != joint) continue;
            if (clip.tracks[t].path == TrackPath::translation) root.translation_track = int(t);
            if (clip.tracks[t].path == TrackPath::rotation) root.rotation_track = int(t);
        }
    }
    root_motion_on_ = true;
    for (std::uint32_t c = 0; c < model_->clips.size(); ++c) {
        root_clips_[c].start = root_frame(c, 0.0f);
        root_clips_[c].end = root_frame(c, model_->clips[c].duration);
    }
    for (const LayerState& state : layers_) {
        Slot& slot = slot_of(state);
        slot.frame = root_frame(state.clip, state.time);
        if (slot.reference_clip >= 0)
            sample_reference(slot, std::uint32_t(slot.reference_clip), slot.reference_time);
    }
    return {};
}

void Animator::disable_root_motion() {
    root_motion_on_ = false;
    root_motion_ = RootMotion{};
    for (const LayerState& state : layers_) {
        Slot& slot = slot_of(state);
        if (slot.reference_clip >= 0)
            sample_reference(slot, std::uint32_t(slot.reference_clip), slot.reference_time);
    }
}

Animator::PlanarFrame Animator::root_frame(std::uint32_t clip_index, float time) const {
    const AnimationClip& clip = model_->clips[clip_index];
    const RootClip& root = root_clips_[clip_index];
    Transform local = model_->skeleton.rest[root_joint_];
    if (root.translation_track >= 0) {
        detail::sample_track(clip, clip.tracks[std::size_t(root.translation_track)], time,
                             &local.translation.x);
    }
    if (root.rotation_track >= 0) {
        float q[4];
        detail::sample_track(clip, clip.tracks[std::size_t(root.rotation_track)], time, q);
        local.rotation = glm::quat(q[3], q[0], q[1], q[2]);
    }
    const glm::vec4 position = root_parent_ * glm::vec4(local.translation, 1.0f);
    const glm::quat rotation = root_parent_rotation_ * local.rotation;
    const float heading = root_heading_ ? 2.0f * std::atan2(rotation.y, rotation.w) : 0.0f;
    return {position.x, position.z, heading};
}

void Animator::hold_root_in_place(std::uint32_t clip, const PlanarFrame& frame, Pose& pose) const {
    const Frame moved = compose(root_clips_[clip].start, inverse(frame));
    if (moved.x == 0.0f && moved.z == 0.0f && moved.heading == 0.0f) return;
    const glm::quat turn = glm::angleAxis(moved.heading, kUp);
    const glm::mat4 planar =
        glm::translate(glm::mat4(1.0f), glm::vec3(moved.x, 0.0f, moved.z)) * glm::mat4_cast(turn);
    // The planar move in model space, seen from the root's parent.
    const glm::mat4 in_parent = root_parent_inverse_ * planar * root_parent_;
    Transform& local = pose.locals[root_joint_];
    local.translation = glm::vec3(in_parent * glm::vec4(local.translation, 1.0f));
    local.rotation = glm::normalize(glm::conjugate(root_parent_rotation_) * turn *
                                    root_parent_rotation_ * local.rotation);
}

// Advancing.

void Animator::emit(EventType type, const LayerState& state, std::uint32_t marker) {
    if (event_count_ == events_.size()) {
        events_overflowed_ = true;
        return;
    }
    events_[event_count_++] = Event{type, state.handle, state.clip, marker};
}

void Animator::emit_markers(const LayerState& state, float from, float to, bool wrapping) {
    const AnimationClip& clip = model_->clips[state.clip];
    const Vector<Marker>& markers = clip.markers;
    if (markers.empty() || from == to) return;
    const auto before = [](const Marker& m, float t) { return m.time < t; };
    const auto after = [](float t, const Marker& m) { return t < m.time; };
    const auto index = [&](auto it) { return std::uint32_t(it - markers.begin()); };
    if (to > from) {  // (from, to], ascending; a loop's wrap also reaches the markers at 0
        const auto first = std::upper_bound(markers.begin(), markers.end(), from, after);
        const auto last = std::upper_bound(first, markers.end(), to, after);
        for (auto it = first; it != last; ++it)
            emit(EventType::marker, state, index(it));
        if (wrapping) {
            const auto zero_end = std::upper_bound(markers.begin(), markers.end(), 0.0f, after);
            for (auto it = markers.begin(); it != zero_end; ++it)
                emit(EventType::marker, state, index(it));
        }
        return;
    }
    // [to, from), descending; a loop's wrap also reaches the markers at the duration.
    const auto first = std::lower_bound(markers.begin(), markers.end(), to, before);
    const auto last = std::lower_bound(first, markers.end(), from, before);
    for (auto it = last; it != first;) {
        --it;
        emit(EventType::marker, state, index(it));
    }
    if (wrapping) {
        const auto end_first =
            std::lower_bound(markers.begin(), markers.end(), clip.duration, before);
        for (auto it = markers.end(); it != end_first;) {
            --it;
            emit(EventType::marker, state, index(it));
        }
    }
}

void Animator::advance_time(LayerState& state, float dt, PlanarFrame& motion_out) {
    const float duration = model_->clips[state.clip].duration;
    // Finite speed times finite dt can still overflow: the largest float is as many cycles as
    // anything beyond it (whole cycles are skipped below).
    const float delta =
        std::clamp(state.speed * dt * (state.reversed ? -1.0f : 1.0f),
                   -std::numeric_limits<float>::max(), std::numeric_limits<float>::max());
    Frame motion;
    if (delta == 0.0f) {
        motion_out = PlanarFrame{};
        return;
    }
    const bool ends = state.wrap == WrapMode::once || state.wrap == WrapMode::clamp;
    if (!(duration > 0.0f)) {
        if (ends && !state.finished) emit(EventType::finished, state);
        state.finished = ends;
        motion_out = PlanarFrame{};
        return;
    }
    Slot& slot = slot_of(state);
    const RootClip* root = root_motion_on_ ? &root_clips_[state.clip] : nullptr;
    Frame frame = slot.frame;
    float time = state.time;
    float remaining = std::abs(delta);
    float direction = delta > 0.0f ? 1.0f : -1.0f;
    // A loop's 0 and duration are one instant, whose events fired on arrival: leaving it, take
    // the label on the side it leaves from.
    if (state.wrap == WrapMode::loop && time == (direction > 0.0f ? duration : 0.0f)) {
        time = direction > 0.0f ? 0.0f : duration;
        if (root != nullptr) frame = direction > 0.0f ? root->start : root->end;
    }
    for (;;) {
        const float boundary = direction > 0.0f ? duration : 0.0f;
        const float distance = direction > 0.0f ? duration - time : time;
        if (remaining < distance) {
            const float reached = std::clamp(time + direction * remaining, 0.0f, duration);
            emit_markers(state, time, reached, false);
            if (root != nullptr) {
                const Frame next = root_frame(state.clip, reached);
                motion = compose(motion, relative(frame, next));
                frame = next;
            }
            if (reached != time) state.finished = false;
            time = reached;
            break;
        }
        if (ends && state.finished) break;  // holding at the end it reached before
        emit_markers(state, time, boundary, state.wrap == WrapMode::loop);
        if (root != nullptr) {
            const Frame at_boundary = direction > 0.0f ? root->end : root->start;
            motion = compose(motion, relative(frame, at_boundary));
            frame = at_boundary;
        }
        remaining -= distance;
        time = boundary;
        if (ends) {
            emit(EventType::finished, state);
            state.finished = true;
            break;
        }
        emit(EventType::looped, state);
        if (state.wrap == WrapMode::loop) {
            time = direction > 0.0f ? 0.0f : duration;
            if (root != nullptr) frame = direction > 0.0f ? root->start : root->end;
        } else {
            state.reversed = !state.reversed;
            direction = -direction;
        }
        // With no room left for events, whole cycles are skipped in one step: a loop moves the
        // root by the clip's displacement per cycle, a ping-pong cycle comes back to where it was.
        const float cycle = state.wrap == WrapMode::loop ? duration : 2.0f * duration;
        if (event_count_ == events_.size() && remaining >= cycle) {
            const double cycles = std::floor(double(remaining) / double(cycle));
            events_overflowed_ = true;
            remaining = std::fmod(remaining, cycle);
            if (root != nullptr && state.wrap == WrapMode::loop) {
                const Frame per_loop = direction > 0.0f ? relative(root->start, root->end)
                                                        : relative(root->end, root->start);
                motion = compose(motion, power(per_loop, cycles));
            }
        }
    }
    state.time = time;
    if (root != nullptr) slot.frame = frame;
    motion_out = motion;
}

Status Animator::advance(float dt) {
    if (!is_finite_non_negative(dt))
        return invalid_argument(format("advance: dt %g is not finite and >= 0", double(dt)));
    event_count_ = 0;
    events_overflowed_ = false;
    root_motion_ = RootMotion{};
    Frame blended;
    float total_weight = 0.0f;
    for (LayerState& state : layers_) {
        const float start_weight = state.weight;
        PlanarFrame motion;
        advance_time(state, dt, motion);
        if (state.fade_rate != 0.0f) {
            state.weight += state.fade_rate * dt;
            if ((state.fade_rate > 0.0f && state.weight >= state.target_weight) ||
                (state.fade_rate < 0.0f && state.weight <= state.target_weight)) {
                state.weight = state.target_weight;
                state.fade_rate = 0.0f;
            }
        }
        if (state.fading_out && state.weight <= 0.0f) emit(EventType::faded_out, state);
        if (root_motion_on_ && state.mode == LayerMode::blend) {
            const float mask = state.masked ? slot_of(state).mask[root_joint_] : 1.0f;
            const float w = 0.5f * (start_weight + state.weight) * mask;
            blended.x += w * motion.x;
            blended.z += w * motion.z;
            blended.heading += w * motion.heading;
            total_weight += w;
        }
    }
    for (std::size_t i = layers_.size(); i-- > 0;) {
        const LayerState& state = layers_[i];
        if ((state.fading_out && state.weight <= 0.0f) ||
            (state.wrap == WrapMode::once && state.finished)) {
            remove_at(i);
        }
    }
    if (total_weight > 0.0f) {
        root_motion_.translation =
            glm::vec3(blended.x / total_weight, 0.0f, blended.z / total_weight);
        root_motion_.heading = blended.heading / total_weight;
    }
    return {};
}

// Evaluating.

void Animator::sample_layer(const LayerState& state, Pose& out) {
    Slot& slot = slot_of(state);
    SamplingJob job;
    job.clip = &model_->clips[state.clip];
    job.time = state.time;
    job.cursor = &slot.cursor;
    job.locals = out.locals;
    job.morph_weights = out.morph_weights;
    const bool sampled = job.run();
    assert(sampled);
    (void)sampled;
    if (root_motion_on_) hold_root_in_place(state.clip, slot.frame, out);
}

Status Animator::evaluate(Pose& out) {
    if (out.locals.size() != rest_pose_.locals.size() ||
        out.morph_weights.size() != rest_pose_.morph_weights.size()) {
        return invalid_argument(
            format("evaluate: a pose of %zu joints and %zu morph weights for "
                   "a model of %zu and %zu",
                   out.locals.size(), out.morph_weights.size(), rest_pose_.locals.size(),
                   rest_pose_.morph_weights.size()));
    }
    if (layers_.size() == 1 && layers_[0].mode == LayerMode::blend && !layers_[0].masked &&
        layers_[0].weight > 0.0f) {
        reset_to_rest(*model_, out);
        sample_layer(layers_[0], out);
        return {};
    }
    std::size_t blends = 0;
    std::size_t additives = 0;
    for (const LayerState& state : layers_) {
        if (!(state.weight > 0.0f)) continue;
        Slot& slot = slot_of(state);
        reset_to_rest(*model_, slot.pose);
        sample_layer(state, slot.pose);
        const std::span<const float> mask =
            state.masked ? std::span<const float>(slot.mask) : std::span<const float>();
        if (state.mode == LayerMode::blend) {
            blend_inputs_[blends++] =
                BlendLayer{slot.pose.locals, slot.pose.morph_weights, state.weight, mask};
        } else {
            additive_inputs_[additives++] = AdditiveLayer{slot.pose.locals,
                                                          slot.reference.locals,
                                                          slot.pose.morph_weights,
                                                          slot.reference.morph_weights,
                                                          state.weight,
                                                          mask};
        }
    }
    BlendingJob job;
    job.layers = std::span<const BlendLayer>(blend_inputs_.data(), blends);
    job.additive_layers = std::span<const AdditiveLayer>(additive_inputs_.data(), additives);
    job.rest = rest_pose_.locals;
    job.rest_morph_weights = rest_pose_.morph_weights;
    job.locals = out.locals;
    job.morph_weights = out.morph_weights;
    const bool blended = job.run();
    assert(blended);
    (void)blended;
    return {};
}

}  // namespace latticeskin::anim
