// What the viewer does with a character's animation runtime, so a person can see each feature
// on a model: cross-fade to the next clip (N), an additive layer on and off (A: the next clip,
// or the same one half a loop on, against its first frame), a look-at whose target follows the
// mouse (L: an aim pose job on the head's chain, found by joint name), and the lines of the
// overlay (clips, times, weights, events, look-at). Playback runs on the animator's own clock,
// so fades and events play as in an engine. Owned by the viewer; keeps a pointer to the scene.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <latticeskin/anim/ik.h>
#include <latticeskin/anim/instance.h>
#include <latticeskin/demo/character_scene.h>
#include <latticeskin/gl/renderer.h>

#include "overlay.h"

namespace latticeskin::viewer {

class AnimationControls {
public:
    explicit AnimationControls(demo::CharacterScene& scene);
    ~AnimationControls();
    AnimationControls(const AnimationControls&) = delete;
    AnimationControls& operator=(const AnimationControls&) = delete;

    // N, A, L; false for other keys.
    bool on_key(int glfw_key);
    // The scene's animation was replaced (tab): playback restarts at 0, the additive layer is
    // gone.
    void restart();
    // Moves the look-at target under the cursor, at the head's depth: `cursor` in [-1, 1]
    // (x right, y up) on the view of `camera`.
    void aim_at(const gl::Camera& camera, glm::vec2 cursor);
    // dt >= 0 plays on; a negative dt (a step back) seeks every layer back, with no events.
    Status advance(double dt);

    // The clip the newest blend layer plays, for the window title.
    std::string playing() const;
    void describe(std::vector<Overlay::Line>& lines) const;

private:
    struct LookAt final : anim::PoseHook {
        std::vector<std::uint32_t> chain;  // root-most first, the head last
        glm::vec3 forward{0, 0, 1};        // the head's frame: glTF's +z front, at rest
        glm::vec3 up{0, 1, 0};
        glm::vec3 target{0.0f};
        float applied_weight = 0.0f;  // faded as the target goes behind the head
        bool reached = false;
        void apply(anim::ModelInstance& instance) override;
    };

    anim::Animator& animator();
    const anim::Animator& animator() const;
    std::string clip_name(std::uint32_t clip) const;
    void cross_fade_to_next();
    void toggle_additive();

    demo::CharacterScene* scene_;
    LookAt look_at_;
    bool look_at_on_ = false;
    std::optional<anim::LayerHandle> additive_;
    std::string message_;  // the last refusal or event, for the overlay
    std::size_t events_seen_ = 0;
};

}  // namespace latticeskin::viewer
