#include "animation_controls.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/matrix.hpp>

#include <latticeskin/anim/local_to_model.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace latticeskin::viewer {

namespace {

constexpr float kCrossFadeSeconds = 0.4f;
constexpr float kAdditiveFadeSeconds = 0.3f;
constexpr float kAdditiveWeight = 0.7f;

std::string lower(std::string_view name) {
    std::string text(name);
    for (char& c : text)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

// The head and up to two ancestors: the deepest joint named like a head, or else like a neck.
std::vector<std::uint32_t> head_chain(const anim::Skeleton& skeleton) {
    std::optional<std::uint32_t> head;
    for (const char* part : {"head", "neck"}) {
        for (std::uint32_t j = 0; j < skeleton.joint_count(); ++j) {
            if (lower(skeleton.names[j]).find(part) != std::string::npos) head = j;
        }
        if (head) break;
    }
    std::vector<std::uint32_t> chain;
    if (!head) return chain;
    std::int32_t joint = std::int32_t(*head);
    while (joint >= 0 && chain.size() < 3) {
        chain.insert(chain.begin(), std::uint32_t(joint));
        joint = skeleton.parents[std::size_t(joint)];
    }
    return chain;
}

}  // namespace

void AnimationControls::LookAt::apply(anim::ModelInstance& instance) {
    // A head turns up to about 80 degrees: beyond, the look-at fades out by 120 (behind the
    // head the aim would fold the neck back).
    const glm::mat4& head = instance.model_matrices()[chain.back()];
    const glm::vec3 facing = glm::normalize(glm::mat3(head) * forward);
    const glm::vec3 to_target = target - glm::vec3(head[3]);
    const float length = glm::length(to_target);
    const float cosine = length > 0.0f ? glm::dot(facing, to_target) / length : 1.0f;
    const float weight = std::clamp((cosine + 0.5f) / (0.17f + 0.5f), 0.0f, 1.0f);
    applied_weight = weight * weight * (3.0f - 2.0f * weight);
    anim::AimJob aim;
    aim.weight = applied_weight;
    aim.model = instance.model_matrices();
    aim.locals = instance.pose().locals;
    aim.chain = chain;
    aim.target = target;
    aim.forward = forward;
    aim.up = up;
    aim.pole = {0, 1, 0};
    aim.chain_share = 0.3f;
    aim.reached = &reached;
    if (aim.run()) instance.update_model_matrices(chain.front());
}

AnimationControls::AnimationControls(demo::CharacterScene& scene) : scene_(&scene) {
    const anim::Skeleton& skeleton = scene.instance().asset().model().skeleton;
    look_at_.chain = head_chain(skeleton);
    if (look_at_.chain.empty()) return;
    // The head's axes at rest, seen from model space: glTF characters face +z with +y up.
    std::vector<glm::mat4> rest(skeleton.joint_count());
    if (!anim::LocalToModelJob{skeleton.parents, skeleton.rest, rest, 0}.run()) return;
    const glm::mat3 head(rest[look_at_.chain.back()]);
    const glm::mat3 to_local = glm::inverse(head);
    look_at_.forward = glm::normalize(to_local * glm::vec3(0, 0, 1));
    look_at_.up = glm::normalize(to_local * glm::vec3(0, 1, 0));
    look_at_.target = glm::vec3(rest[look_at_.chain.back()][3]) + glm::vec3(0, 0, 1);
}

AnimationControls::~AnimationControls() {
    scene_->instance().animation().set_pose_hook(nullptr);
}

anim::Animator& AnimationControls::animator() {
    return scene_->instance().animation().animator();
}

const anim::Animator& AnimationControls::animator() const {
    return scene_->instance().animation().animator();
}

std::string AnimationControls::clip_name(std::uint32_t clip) const {
    return scene_->animation_name(clip);
}

bool AnimationControls::on_key(int key) {
    switch (key) {
        case GLFW_KEY_N: cross_fade_to_next(); return true;
        case GLFW_KEY_A: toggle_additive(); return true;
        case GLFW_KEY_L:
            if (look_at_.chain.empty()) {
                message_ = "look-at: no joint named like a head or a neck";
                return true;
            }
            look_at_on_ = !look_at_on_;
            scene_->instance().animation().set_pose_hook(look_at_on_ ? &look_at_ : nullptr);
            return true;
        default: return false;
    }
}

void AnimationControls::restart() {
    additive_.reset();
    (void)animator().set_time(0.0f);
}

void AnimationControls::cross_fade_to_next() {
    const std::uint32_t clips = std::uint32_t(scene_->instance().asset().model().clips.size());
    if (clips == 0) {
        message_ = "cross-fade: the model has no clips";
        return;
    }
    std::uint32_t current = 0;
    for (const anim::LayerState& layer : animator().layers()) {
        if (layer.mode == anim::LayerMode::blend) current = layer.clip;
    }
    const std::uint32_t next = (current + 1) % clips;
    const Status faded = animator().cross_fade(next, kCrossFadeSeconds);
    message_ =
        faded ? "cross-fade to " + clip_name(next) : "cross-fade refused: " + faded.message();
}

void AnimationControls::toggle_additive() {
    if (additive_ && animator().layer(*additive_) != nullptr) {
        const Status stopped = animator().stop(*additive_, kAdditiveFadeSeconds);
        message_ = stopped ? "additive layer fading out" : stopped.message();
        additive_.reset();
        return;
    }
    const anim::Model& model = scene_->instance().asset().model();
    if (model.clips.empty()) {
        message_ = "additive: the model has no clips";
        return;
    }
    std::uint32_t base = 0;
    for (const anim::LayerState& layer : animator().layers()) {
        if (layer.mode == anim::LayerMode::blend) base = layer.clip;
    }
    const std::uint32_t clip = (base + 1) % std::uint32_t(model.clips.size());
    const float start = clip == base ? 0.5f * model.clips[clip].duration : 0.0f;
    const anim::ClipLayer layer{
        clip, start, 1.0f, anim::WrapMode::loop, kAdditiveWeight, anim::LayerMode::additive};
    Result<anim::LayerHandle> added = animator().add_layer(layer, kAdditiveFadeSeconds);
    if (!added) {
        message_ = "additive refused: " + added.status().message();
        return;
    }
    additive_ = *added;
    message_ = "additive layer: " + clip_name(clip) + " against its first frame";
}

void AnimationControls::aim_at(const gl::Camera& camera, glm::vec2 cursor) {
    if (look_at_.chain.empty()) return;
    const glm::mat4 to_world = glm::inverse(camera.projection * camera.view);
    const glm::vec4 near = to_world * glm::vec4(cursor, -1.0f, 1.0f);
    const glm::vec4 far = to_world * glm::vec4(cursor, 1.0f, 1.0f);
    const glm::vec3 origin = glm::vec3(near) / near.w;
    const glm::vec3 direction = glm::normalize(glm::vec3(far) / far.w - origin);
    // On the plane through the head facing the camera.
    const glm::vec3 head(scene_->instance().animation().model_matrices()[look_at_.chain.back()][3]);
    const glm::vec3 facing = glm::normalize(glm::vec3(glm::inverse(camera.view)[2]));
    const float along = glm::dot(direction, facing);
    if (std::abs(along) < 1e-6f) return;
    look_at_.target = origin + (glm::dot(head - origin, facing) / along) * direction;
}

Status AnimationControls::advance(double dt) {
    if (dt < 0.0) {
        for (const anim::LayerState& layer : animator().layers()) {
            LATTICESKIN_RETURN_IF_ERROR(
                animator().set_time(layer.handle, layer.time + float(dt) * layer.speed));
        }
        dt = 0.0;
    }
    LATTICESKIN_RETURN_IF_ERROR(scene_->advance(dt));
    const anim::Model& model = scene_->instance().asset().model();
    for (const anim::Event& event : animator().events()) {
        ++events_seen_;
        message_ =
            "event: " + clip_name(event.clip) + " " +
            (event.type == anim::EventType::marker
                 ? "marker " + std::string(model.clips[event.clip].markers[event.marker].name)
                 : std::string(anim::to_string(event.type)));
    }
    return {};
}

std::string AnimationControls::playing() const {
    std::string name = "rest pose";
    for (const anim::LayerState& layer : animator().layers()) {
        if (layer.mode == anim::LayerMode::blend) name = clip_name(layer.clip);
    }
    return name;
}

void AnimationControls::describe(std::vector<Overlay::Line>& lines) const {
    const anim::Model& model = scene_->instance().asset().model();
    const glm::vec4 dim(0.6f, 0.65f, 0.7f, 1.0f);
    const glm::vec4 layer_color(0.55f, 0.85f, 1.0f, 1.0f);
    lines.push_back(
        {format("layers (%zu of %u):", animator().layers().size(), animator().max_layers()), dim});
    if (animator().layers().empty()) lines.push_back({"  none: rest pose", layer_color});
    for (const anim::LayerState& layer : animator().layers()) {
        const std::string state = layer.fading_out         ? " fading out"
                                  : layer.fade_rate > 0.0f ? " fading in"
                                  : layer.fade_rate < 0.0f ? " fading"
                                                           : "";
        lines.push_back({format("  %-16.16s %-8s weight %.2f  time %6.3f / %.3f s  %s%s",
                                clip_name(layer.clip).c_str(),
                                layer.mode == anim::LayerMode::blend ? "blend" : "additive",
                                double(layer.weight), double(layer.time),
                                double(model.clips[layer.clip].duration),
                                anim::to_string(layer.wrap), state.c_str()),
                         layer_color});
    }
    if (look_at_.chain.empty()) {
        lines.push_back({"look-at: no head or neck joint", dim});
    } else {
        const std::string state = !look_at_on_ ? "off"
                                  : look_at_.applied_weight == 0.0f
                                      ? "on, the target is behind the head"
                                      : format("on, weight %.2f%s", double(look_at_.applied_weight),
                                               look_at_.reached ? ", on target" : "");
        lines.push_back({format("look-at (%s, %zu joints): %s",
                                model.skeleton.names[look_at_.chain.back()].c_str(),
                                look_at_.chain.size(), state.c_str()),
                         dim});
    }
    lines.push_back({format("events: %zu so far", events_seen_), dim});
    if (!message_.empty()) lines.push_back({message_, glm::vec4(1.0f, 0.85f, 0.45f, 1.0f)});
}

}  // namespace latticeskin::viewer
