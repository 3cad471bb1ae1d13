// One track's value at one time, by random access: what root motion samples for a single
// joint without sampling the whole clip. SamplingJob's results, up to the rounding of a slerp
// series chosen for this key pair alone.
#pragma once

#include "latticeskin/anim/clip.h"

namespace latticeskin::anim::detail {

// Writes track.width floats (a rotation as x, y, z, w) of `track` of `clip` at `time`.
void sample_track(const AnimationClip& clip, const Track& track, float time, float* out);

}  // namespace latticeskin::anim::detail
