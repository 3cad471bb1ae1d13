#include "latticeskin/anim/animator.h"

#include <algorithm>
#include <cmath>

#include "latticeskin/anim/blending.h"

namespace latticeskin::anim {

float wrap_time(float time, float duration, WrapMode mode) {
    if (std::isnan(time) || !(duration > 0.0f)) return 0.0f;
    if (mode == WrapMode::clamp) return std::clamp(time, 0.0f, duration);
    const float wrapped = std::fmod(time, duration);
    return wrapped < 0.0f ? wrapped + duration : wrapped;
}

Animator::Animator(std::shared_ptr<const Model> model, std::uint32_t max_layers)
    : model_(std::move(model)) {
    max_layers = std::max(max_layers, 1u);
    cursors_.reserve(model_->clips.size());
    for (const AnimationClip& clip : model_->clips)
        cursors_.emplace_back(clip);
    layers_.resize(max_layers);
    rest_pose_ = make_rest_pose(*model_);
    layer_poses_.assign(max_layers, rest_pose_);
    blend_inputs_.resize(max_layers);
}

Status Animator::check_clip(std::uint32_t clip) const {
    if (clip >= model_->clips.size()) {
        return invalid_argument(
            format("clip %u out of range (the model has %zu)", clip, model_->clips.size()));
    }
    return {};
}

void Animator::stop() {
    layer_count_ = 0;
}

Status Animator::play(std::uint32_t clip, WrapMode wrap, float speed, float start_time) {
    LATTICESKIN_RETURN_IF_ERROR(check_clip(clip));
    layers_[0] = ClipLayer{clip, start_time, speed, wrap, 1.0f, 0.0f};
    layer_count_ = 1;
    return {};
}

Status Animator::cross_fade(std::uint32_t clip, float duration, WrapMode wrap, float speed,
                            float start_time) {
    LATTICESKIN_RETURN_IF_ERROR(check_clip(clip));
    if (!(duration > 0.0f) || layer_count_ == 0) return play(clip, wrap, speed, start_time);
    for (std::uint32_t i = 0; i < layer_count_; ++i)
        layers_[i].fade_rate = -layers_[i].weight / duration;
    if (layer_count_ == layers_.size()) {
        // Every layer is in use: drop the weakest to make room.
        const auto weakest = std::min_element(
            layers_.begin(), layers_.end(),
            [](const ClipLayer& a, const ClipLayer& b) { return a.weight < b.weight; });
        *weakest = layers_[--layer_count_];
    }
    layers_[layer_count_++] = ClipLayer{clip, start_time, speed, wrap, 0.0f, 1.0f / duration};
    return {};
}

Status Animator::set_layers(std::span<const ClipLayer> layers) {
    if (layers.size() > layers_.size()) {
        return invalid_argument(format("%zu layers, but this animator has room for %zu",
                                       layers.size(), layers_.size()));
    }
    for (const ClipLayer& layer : layers)
        LATTICESKIN_RETURN_IF_ERROR(check_clip(layer.clip));
    std::copy(layers.begin(), layers.end(), layers_.begin());
    layer_count_ = static_cast<std::uint32_t>(layers.size());
    return {};
}

void Animator::set_time(float time) {
    for (std::uint32_t i = 0; i < layer_count_; ++i)
        layers_[i].time = time;
}

void Animator::advance(float dt) {
    std::uint32_t kept = 0;
    for (std::uint32_t i = 0; i < layer_count_; ++i) {
        ClipLayer layer = layers_[i];
        layer.time += layer.speed * dt;
        if (layer.fade_rate != 0.0f) {
            layer.weight += layer.fade_rate * dt;
            if (layer.fade_rate > 0.0f && layer.weight >= 1.0f) {
                layer.weight = 1.0f;
                layer.fade_rate = 0.0f;
            }
            if (layer.fade_rate < 0.0f && layer.weight <= 0.0f) continue;  // faded out
        }
        layers_[kept++] = layer;
    }
    layer_count_ = kept;
}

void Animator::sample_layer(std::uint32_t layer, Pose& out) {
    const ClipLayer& playing = layers_[layer];
    const AnimationClip& clip = model_->clips[playing.clip];
    SamplingJob job;
    job.clip = &clip;
    job.time = wrap_time(playing.time, clip.duration, playing.wrap);
    job.cursor = &cursors_[playing.clip];
    job.locals = out.locals;
    job.morph_weights = out.morph_weights;
    (void)job.run();
}

void Animator::evaluate(Pose& out) {
    if (layer_count_ == 1 && layers_[0].weight > 0.0f) {
        reset_to_rest(*model_, out);
        sample_layer(0, out);
        return;
    }
    std::uint32_t inputs = 0;
    for (std::uint32_t i = 0; i < layer_count_; ++i) {
        if (!(layers_[i].weight > 0.0f)) continue;
        reset_to_rest(*model_, layer_poses_[i]);
        sample_layer(i, layer_poses_[i]);
        blend_inputs_[inputs++] = WeightedPose{&layer_poses_[i], layers_[i].weight};
    }
    blend_poses(std::span<const WeightedPose>(blend_inputs_.data(), inputs), rest_pose_, out);
}

}  // namespace latticeskin::anim
