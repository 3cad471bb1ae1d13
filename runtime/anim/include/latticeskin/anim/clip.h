// Animation clips: keyframe tracks on joint translations, rotations, scales and on morph
// target weights, with glTF's three interpolations, and named markers on the clip's timeline.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include "latticeskin/common/memory.h"

namespace latticeskin::anim {

enum class Interpolation : std::uint8_t { step, linear, cubic_spline };
enum class TrackPath : std::uint8_t { translation, rotation, scale, weights };

const char* to_string(Interpolation interpolation);
const char* to_string(TrackPath path);

// One animated property. Its keys live in the clip's shared pools: times[first_time ..
// first_time + key_count) and values[first_value ...). A value is `width` floats: 3 for
// translation and scale, 4 for rotation (x, y, z, w as glTF stores them, normalised on
// import), the morph target count for weights. Cubic-spline tracks store three values per
// key (in-tangent, value, out-tangent), like glTF.
struct Track {
    TrackPath path = TrackPath::translation;
    Interpolation interpolation = Interpolation::linear;
    // translation/rotation/scale: the joint; weights: the first of `width` entries in
    // Pose::morph_weights (see Model::mesh_instances).
    std::uint32_t target = 0;
    std::uint32_t width = 3;
    std::uint32_t key_count = 0;
    std::uint32_t first_time = 0;
    std::uint32_t first_value = 0;

    std::uint32_t values_per_key() const {
        return interpolation == Interpolation::cubic_spline ? 3 * width : width;
    }
};

// A named instant on the clip's timeline (a footstep, a hit frame): playback reports an event
// each time it crosses one (see animator.h). From the caller (add_marker) or from the glTF
// animation's extras (latticeskin/gltf/import.h).
struct Marker {
    float time = 0.0f;  // seconds, within [0, duration]
    String name;
};

// How sampling walks a clip, derived from the tracks by add_track: tracks on the same key
// times form one key group, whose key interval sampling finds once; LINEAR translations,
// rotations and scales are evaluated by kind in tight loops, everything else (STEP,
// CUBICSPLINE, weights) track by track. Model::validate checks it against the tracks.
struct KeyGroup {
    std::uint32_t first_time = 0;
    std::uint32_t key_count = 0;
};

struct TrackRef {
    std::uint32_t track = 0;  // into AnimationClip::tracks
    std::uint32_t group = 0;  // into TrackLayout::key_groups
    std::uint32_t target = 0;
    std::uint32_t first_value = 0;
};

struct TrackLayout {
    Vector<KeyGroup> key_groups;
    Vector<TrackRef> translations;  // LINEAR
    Vector<TrackRef> rotations;     // LINEAR
    Vector<TrackRef> scales;        // LINEAR
    Vector<TrackRef> others;
    std::uint32_t joint_extent = 0;   // 1 + the largest joint a track targets (0: none)
    std::uint32_t weight_extent = 0;  // 1 + the last morph weight a weights track writes
};

struct AnimationClip {
    String name;
    float duration = 0.0f;  // the latest key time over all tracks
    Vector<Track> tracks;
    Vector<float> times;  // non-decreasing within each track
    Vector<float> values;
    Vector<Marker> markers;  // by time (equal times in the order added)
    TrackLayout layout;

    std::span<const float> track_times(const Track& track) const {
        return {times.data() + track.first_time, track.key_count};
    }
    std::span<const float> track_values(const Track& track) const {
        return {values.data() + track.first_value,
                std::size_t(track.key_count) * track.values_per_key()};
    }

    // Appends a track and its keys to the pools (values as described for Track); sets
    // duration to cover it and extends the layout. Key times equal to the previous track's
    // are shared with it. For building clips in code; the importer uses it too.
    void add_track(TrackPath path, Interpolation interpolation, std::uint32_t target,
                   std::uint32_t width, std::span<const float> key_times,
                   std::span<const float> key_values);

    // Inserts a marker, keeping `markers` ordered by time (Model::validate checks that it is
    // finite and within [0, duration]).
    void add_marker(float time, std::string_view name);
};

}  // namespace latticeskin::anim
