// Sampling a clip at a time into a pose, per glTF (appendix C): STEP holds key k, LINEAR
// lerps (rotations by shortest-path slerp), CUBICSPLINE evaluates the Hermite spline
// (rotations normalised afterwards). Before a track's first key it holds the first value,
// after its last key the last value.
#pragma once

#include <cstdint>
#include <span>

#include <glm/gtc/quaternion.hpp>

#include "latticeskin/anim/clip.h"
#include "latticeskin/anim/pose.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::anim {

// Per key group (clip.h) memory of the key found last time, so that sequential playback finds
// the next key in O(1) instead of searching from the start. Any time may be sampled through a
// cursor (jumps fall back to binary search) with results identical to random access; a hint
// left by another clip is only a worse hint.
class ClipCursor {
public:
    ClipCursor() = default;
    // For `clip`: one hint per key group.
    explicit ClipCursor(const AnimationClip& clip) : keys_(clip.layout.key_groups.size(), 0u) {}
    // For any clip with at most `key_groups` key groups (a layer that changes clips).
    explicit ClipCursor(std::size_t key_groups) : keys_(key_groups, 0u) {}

    void reset() { keys_.assign(keys_.size(), 0u); }
    std::span<std::uint32_t> keys() { return keys_; }
    std::size_t size() const { return keys_.size(); }

private:
    Vector<std::uint32_t> keys_;
};

// Writes every track of `clip` at `time` into the pose spans; properties the clip does not
// animate keep their value. Allocates nothing; one job per thread (the cursor is written).
struct SamplingJob {
    const AnimationClip* clip = nullptr;
    float time = 0.0f;  // clip seconds; before the first key a track holds it, after the last too
    ClipCursor* cursor = nullptr;    // optional: sequential playback; null: random access
    std::span<Transform> locals;     // at least clip->layout.joint_extent entries
    std::span<float> morph_weights;  // at least clip->layout.weight_extent entries

    // Everything run() reads: the layout's key groups, values and targets within the clip's
    // pools and the spans, a finite time, a cursor with a hint per key group. O(tracks).
    Status validate() const;
    // False, writing nothing, unless the clip is set, the time finite and the spans and the
    // cursor large enough (O(1) checks). The clip's layout is trusted: Model::validate (which
    // the importer runs) or validate() checks it.
    bool run() const;
};

// The key interval of `time`: the largest k with times[k] <= time, or 0 when time is before
// the first key. `times` must not be empty. The second form starts from `hint`.
std::uint32_t find_key(std::span<const float> times, float time);
std::uint32_t find_key(std::span<const float> times, float time, std::uint32_t hint);

// Spherical interpolation along the shorter arc (b is negated when a·b < 0). Within about
// 2e-7 of the trigonometric formula (Eberly's polynomial slerp, no trigonometric calls);
// exact at t = 0.
glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float t);

}  // namespace latticeskin::anim
