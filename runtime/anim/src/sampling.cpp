#include "latticeskin/anim/sampling.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "track_value.h"

namespace latticeskin::anim {

std::uint32_t find_key(std::span<const float> times, float time) {
    const auto after = std::upper_bound(times.begin(), times.end(), time);
    return after == times.begin() ? 0u : static_cast<std::uint32_t>(after - times.begin() - 1);
}

std::uint32_t find_key(std::span<const float> times, float time, std::uint32_t hint) {
    const std::uint32_t count = static_cast<std::uint32_t>(times.size());
    std::uint32_t key = std::min(hint, count - 1);
    if (times[key] <= time) {
        // Playing forward: the answer is almost always this key or one of the next few.
        for (int step = 0; step < 4; ++step) {
            if (key + 1 == count || times[key + 1] > time) return key;
            ++key;
        }
        const auto after = std::upper_bound(times.begin() + key, times.end(), time);
        return static_cast<std::uint32_t>(after - times.begin() - 1);
    }
    // Time went back (a loop wrapped, or a seek): the answer is before the hint.
    const auto after = std::upper_bound(times.begin(), times.begin() + key, time);
    return after == times.begin() ? 0u : static_cast<std::uint32_t>(after - times.begin() - 1);
}

namespace {

// D. Eberly, "A Fast and Accurate Algorithm for Computing SLERP" (2011): the slerp
// coefficients sin((1-t) theta)/sin(theta) and sin(t theta)/sin(theta) as truncated series in
// cos(theta) - 1, u_i = 1/(i(2i+1)), v_i = i/(2i+1). The series converges faster the closer the
// keys, so the number of terms follows the smallest cosine (measured in double against the
// trigonometric coefficients over t in [0, 1]):
//   cosine >= 0.9 (keys up to 51 degrees apart): 4 terms, within 4e-8;
//   cosine >= 0.7 (up to 91 degrees): 8 terms, within 4e-9;
//   otherwise 16 terms with the last scaled by 1 + mu, mu = 0.92 (fitted here): within 1.3e-7
//   in float over the whole range (eight terms, as in the paper, drift to 2e-5 as the keys
//   approach 180 degrees apart).
// Keys of a sampled animation are close, so the short series is the usual one. `cosine` is
// |a.b| (rounding may push it a few ulps past 1, which the series tolerates); the caller applies
// the sign to b. Inline and branch-free, so that the batch loop vectorises.
constexpr float kFourTermsFrom = 0.9f;
constexpr float kEightTermsFrom = 0.7f;
constexpr float kSixteenthTermScale = 1.92f;

template <int kTerms>
constexpr float slerp_u(int i) {
    return (kTerms == 16 && i == 16 ? kSixteenthTermScale : 1.0f) / float(i * (2 * i + 1));
}
template <int kTerms>
constexpr float slerp_v(int i) {
    return (kTerms == 16 && i == 16 ? kSixteenthTermScale : 1.0f) * float(i) / float(2 * i + 1);
}

template <int kTerms>
inline void slerp_coefficients(float cosine, float t, float& coefficient_a, float& coefficient_b) {
    const float x_minus_1 = cosine - 1.0f;
    const float d = 1.0f - t;
    const float t2 = t * t;
    const float d2 = d * d;
    float series_t = 1.0f;
    float series_d = 1.0f;
#pragma GCC unroll 16
    for (int i = kTerms; i >= 1; --i) {
        series_t = 1.0f + (slerp_u<kTerms>(i) * t2 - slerp_v<kTerms>(i)) * x_minus_1 * series_t;
        series_d = 1.0f + (slerp_u<kTerms>(i) * d2 - slerp_v<kTerms>(i)) * x_minus_1 * series_d;
    }
    coefficient_a = d * series_d;
    coefficient_b = t * series_t;
}

// Slerps n quaternions in structure-of-arrays form in place (a becomes the result), each by its
// t, with the series the smallest cosine needs.
template <int kTerms>
void slerp_batch(std::size_t n, float* ax, float* ay, float* az, float* aw, const float* bx,
                 const float* by, const float* bz, const float* bw, const float* t) {
    for (std::size_t i = 0; i < n; ++i) {
        const float dot = ax[i] * bx[i] + ay[i] * by[i] + az[i] * bz[i] + aw[i] * bw[i];
        float ca;
        float cb;
        slerp_coefficients<kTerms>(std::abs(dot), t[i], ca, cb);
        cb = dot < 0.0f ? -cb : cb;
        ax[i] = ca * ax[i] + cb * bx[i];
        ay[i] = ca * ay[i] + cb * by[i];
        az[i] = ca * az[i] + cb * bz[i];
        aw[i] = ca * aw[i] + cb * bw[i];
    }
}

void slerp_batch(std::size_t n, float* ax, float* ay, float* az, float* aw, const float* bx,
                 const float* by, const float* bz, const float* bw, const float* t) {
    float smallest = 1.0f;
    for (std::size_t i = 0; i < n; ++i) {
        smallest = std::min(
            smallest, std::abs(ax[i] * bx[i] + ay[i] * by[i] + az[i] * bz[i] + aw[i] * bw[i]));
    }
    if (smallest >= kFourTermsFrom) return slerp_batch<4>(n, ax, ay, az, aw, bx, by, bz, bw, t);
    if (smallest >= kEightTermsFrom) return slerp_batch<8>(n, ax, ay, az, aw, bx, by, bz, bw, t);
    slerp_batch<16>(n, ax, ay, az, aw, bx, by, bz, bw, t);
}

}  // namespace

glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float t) {
    float ax = a.x, ay = a.y, az = a.z, aw = a.w;
    slerp_batch(1, &ax, &ay, &az, &aw, &b.x, &b.y, &b.z, &b.w, &t);
    return glm::quat(aw, ax, ay, az);
}

namespace {

inline glm::quat load_quat(const float* xyzw) {
    return glm::quat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
}

inline glm::vec3 load_vec3(const float* xyz) {
    return glm::vec3(xyz[0], xyz[1], xyz[2]);
}

// Hermite basis of glTF's cubic spline at segment parameter s, tangents scaled by the
// segment duration: value = h[0] v_k + h[1] b_k + h[2] v_k+1 + h[3] a_k+1.
struct Hermite {
    float h[4];
    Hermite(float s, float duration) {
        const float s2 = s * s;
        const float s3 = s2 * s;
        h[0] = 2.0f * s3 - 3.0f * s2 + 1.0f;
        h[1] = duration * (s3 - 2.0f * s2 + s);
        h[2] = -2.0f * s3 + 3.0f * s2;
        h[3] = duration * (s3 - s2);
    }
    // Component c of the spline between key blocks k and k+1 (in-tangent, value,
    // out-tangent, each `width` floats).
    float operator()(const float* key, const float* next, std::uint32_t width,
                     std::uint32_t c) const {
        return h[0] * key[width + c] + h[1] * key[2 * width + c] + h[2] * next[width + c] +
               h[3] * next[c];
    }
};

// Where `time` falls in a key group: interval `key`; when strictly inside it, next = 1, the
// segment parameter s and the interval's duration; otherwise next = 0 and s = 0, so that
// a + s (b - a) with b = a + next * stride is the held key without a branch.
struct Segment {
    std::uint32_t key = 0;
    std::uint32_t next = 0;
    float s = 0.0f;
    float span = 0.0f;
};

// The key interval of `time`, through the cursor entry `hint` when there is one.
inline std::uint32_t key_of(const float* times, std::uint32_t count, float time,
                            std::uint32_t* hint) {
    if (hint == nullptr) return find_key(std::span<const float>(times, count), time);
    // Most calls stay in the same interval or move to the next: check those first. A hint
    // from another clip may be past the end.
    const std::uint32_t key = std::min(*hint, count - 1);
    if (times[key] <= time) {
        if (key + 1 == count || time < times[key + 1]) return *hint = key;
        if (key + 2 == count || time < times[key + 2]) return *hint = key + 1;
    }
    return *hint = find_key(std::span<const float>(times, count), time, key);
}

inline Segment segment_of(const float* times, std::uint32_t count, float time,
                          std::uint32_t* hint) {
    Segment segment;
    segment.key = key_of(times, count, time, hint);
    if (segment.key + 1 < count && time > times[segment.key]) {
        segment.next = 1;
        segment.span = times[segment.key + 1] - times[segment.key];
        segment.s = (time - times[segment.key]) / segment.span;
    }
    return segment;
}

// The segments of a clip's key groups at one time, each found when first asked for: the refs of
// one kind come in track order, so groups come in runs and one is looked up per run. Held by
// value in the loops below (a pose store could alias a member and force reloads).
class Segments {
public:
    Segments(const AnimationClip& clip, float time, std::uint32_t* cursor)
        : clip_(clip), time_(time), cursor_(cursor) {}

    Segment of(std::uint32_t group) const {
        const KeyGroup& keys = clip_.layout.key_groups[group];
        return segment_of(clip_.times.data() + keys.first_time, keys.key_count, time_,
                          cursor_ != nullptr ? cursor_ + group : nullptr);
    }

private:
    const AnimationClip& clip_;
    float time_;
    std::uint32_t* cursor_;
};

// The current run's segment, as the offsets the loops index with: key * width and next * width.
template <std::uint32_t kWidth>
struct RunSegment {
    std::uint32_t group = ~0u;
    std::size_t key = 0;
    std::size_t next = 0;
    float s = 0.0f;

    void update(const Segments& segments, std::uint32_t ref_group) {
        if (ref_group == group) return;
        const Segment segment = segments.of(ref_group);
        group = ref_group;
        key = std::size_t(segment.key) * kWidth;
        next = std::size_t(segment.next) * kWidth;
        s = segment.s;
    }
};

// LINEAR vec3 tracks (translations or scales, by `field`) lerped straight into the pose.
void sample_linear_vec3(const AnimationClip& clip, std::span<const TrackRef> refs,
                        const Segments& segments, glm::vec3 Transform::*field, Transform* locals) {
    const float* values = clip.values.data();
    RunSegment<3> run;
    for (const TrackRef& ref : refs) {
        run.update(segments, ref.group);
        const float* a = values + ref.first_value + run.key;
        const float* b = a + run.next;
        const float s = run.s;
        glm::vec3& out = locals[ref.target].*field;
        out.x = a[0] + s * (b[0] - a[0]);
        out.y = a[1] + s * (b[1] - a[1]);
        out.z = a[2] + s * (b[2] - a[2]);
    }
}

// LINEAR rotations, slerped in structure-of-arrays batches so that the compiler vectorises the
// polynomial across tracks.
void sample_linear_rotations(const AnimationClip& clip, std::span<const TrackRef> refs,
                             const Segments& segments, Transform* locals) {
    constexpr std::size_t kBatch = 32;
    const float* values = clip.values.data();
    float ax[kBatch], ay[kBatch], az[kBatch], aw[kBatch];
    float bx[kBatch], by[kBatch], bz[kBatch], bw[kBatch];
    float t[kBatch];
    RunSegment<4> run;
    for (std::size_t first = 0; first < refs.size(); first += kBatch) {
        const std::size_t n = std::min(kBatch, refs.size() - first);
        for (std::size_t i = 0; i < n; ++i) {
            const TrackRef& ref = refs[first + i];
            run.update(segments, ref.group);
            const float* a = values + ref.first_value + run.key;
            const float* b = a + run.next;
            ax[i] = a[0], ay[i] = a[1], az[i] = a[2], aw[i] = a[3];
            bx[i] = b[0], by[i] = b[1], bz[i] = b[2], bw[i] = b[3];
            t[i] = run.s;
        }
        slerp_batch(n, ax, ay, az, aw, bx, by, bz, bw, t);
        for (std::size_t i = 0; i < n; ++i)
            locals[refs[first + i].target].rotation = glm::quat(aw[i], ax[i], ay[i], az[i]);
    }
}

// One STEP, CUBICSPLINE or weights track of width `width` at `segment`, into out.
void evaluate_track(const Track& track, const float* values, const Segment& segment, float* out) {
    const std::uint32_t width = track.width;
    const bool cubic = track.interpolation == Interpolation::cubic_spline;
    const std::uint32_t stride = cubic ? 3 * width : width;
    const float* current = values + std::size_t(segment.key) * stride;
    if (segment.next == 0 || track.interpolation == Interpolation::step) {
        const float* value = cubic ? current + width : current;
        std::copy(value, value + width, out);
        return;
    }
    const float* next = current + stride;
    if (!cubic) {  // LINEAR weights
        for (std::uint32_t c = 0; c < width; ++c)
            out[c] = current[c] + segment.s * (next[c] - current[c]);
        return;
    }
    const Hermite hermite(segment.s, segment.span);
    for (std::uint32_t c = 0; c < width; ++c)
        out[c] = hermite(current, next, width, c);
    if (track.path != TrackPath::rotation) return;
    const float norm =
        std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
    for (std::uint32_t c = 0; c < 4; ++c)
        out[c] = norm > 1e-12f ? out[c] / norm : current[width + c];
}

void sample_others(const AnimationClip& clip, const Segments& segments, Transform* locals,
                   float* morph_weights) {
    const float* values = clip.values.data();
    for (const TrackRef& ref : clip.layout.others) {
        const Track& track = clip.tracks[ref.track];
        const Segment segment = segments.of(ref.group);
        if (track.path == TrackPath::weights) {
            evaluate_track(track, values + ref.first_value, segment, morph_weights + ref.target);
            continue;
        }
        float out[4];
        evaluate_track(track, values + ref.first_value, segment, out);
        Transform& local = locals[ref.target];
        switch (track.path) {
            case TrackPath::translation: local.translation = load_vec3(out); break;
            case TrackPath::rotation: local.rotation = load_quat(out); break;
            case TrackPath::scale: local.scale = load_vec3(out); break;
            case TrackPath::weights: break;
        }
    }
}

}  // namespace

void detail::sample_track(const AnimationClip& clip, const Track& track, float time, float* out) {
    const Segment segment =
        segment_of(clip.times.data() + track.first_time, track.key_count, time, nullptr);
    const float* values = clip.values.data() + track.first_value;
    if (track.interpolation != Interpolation::linear || track.path == TrackPath::weights) {
        evaluate_track(track, values, segment, out);
        return;
    }
    const float* a = values + std::size_t(segment.key) * track.width;
    const float* b = a + std::size_t(segment.next) * track.width;
    if (track.path == TrackPath::rotation) {
        const glm::quat q = slerp_shortest(load_quat(a), load_quat(b), segment.s);
        out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
        return;
    }
    for (std::uint32_t c = 0; c < 3; ++c)
        out[c] = a[c] + segment.s * (b[c] - a[c]);
}

Status SamplingJob::validate() const {
    if (clip == nullptr) return invalid_argument("sampling job: no clip");
    if (!std::isfinite(time))
        return invalid_argument(format("sampling job: time %g is not finite", double(time)));
    const TrackLayout& layout = clip->layout;
    if (locals.size() < layout.joint_extent || morph_weights.size() < layout.weight_extent) {
        return invalid_argument(
            format("sampling job: %zu locals and %zu morph weights, the clip writes %u and %u",
                   locals.size(), morph_weights.size(), layout.joint_extent, layout.weight_extent));
    }
    if (cursor != nullptr && cursor->size() < layout.key_groups.size()) {
        return invalid_argument(format("sampling job: the cursor has %zu hints for %zu key groups",
                                       cursor->size(), layout.key_groups.size()));
    }
    for (std::size_t g = 0; g < layout.key_groups.size(); ++g) {
        const KeyGroup& group = layout.key_groups[g];
        if (group.key_count == 0 ||
            std::uint64_t(group.first_time) + group.key_count > clip->times.size()) {
            return invalid_argument(
                format("sampling job: key group %zu has no keys or runs past the times", g));
        }
    }
    const auto check = [&](std::span<const TrackRef> refs, std::uint32_t width,
                           const char* kind) -> Status {
        for (const TrackRef& ref : refs) {
            if (ref.group >= layout.key_groups.size() || ref.track >= clip->tracks.size()) {
                return invalid_argument(format("sampling job: a %s refers to group %u, track %u",
                                               kind, ref.group, ref.track));
            }
            const Track& track = clip->tracks[ref.track];
            const std::uint32_t w = width != 0 ? width : track.values_per_key();
            const std::uint64_t end = std::uint64_t(ref.first_value) +
                                      std::uint64_t(layout.key_groups[ref.group].key_count) * w;
            const bool weights = width == 0 && track.path == TrackPath::weights;
            const std::uint64_t extent =
                weights ? std::uint64_t(ref.target) + track.width : ref.target + 1ull;
            if (end > clip->values.size() ||
                extent > (weights ? layout.weight_extent : layout.joint_extent) ||
                (width == 0 && track.width != (track.path == TrackPath::rotation  ? 4u
                                               : track.path == TrackPath::weights ? track.width
                                                                                  : 3u))) {
                return invalid_argument(
                    format("sampling job: tracks[%u] (%s) reads past the values or writes past "
                           "the layout's extents",
                           ref.track, kind));
            }
        }
        return {};
    };
    LATTICESKIN_RETURN_IF_ERROR(check(layout.translations, 3, "translation"));
    LATTICESKIN_RETURN_IF_ERROR(check(layout.rotations, 4, "rotation"));
    LATTICESKIN_RETURN_IF_ERROR(check(layout.scales, 3, "scale"));
    return check(layout.others, 0, "track");
}

bool SamplingJob::run() const {
    if (clip == nullptr || !std::isfinite(time)) return false;
    const TrackLayout& layout = clip->layout;
    if (locals.size() < layout.joint_extent || morph_weights.size() < layout.weight_extent ||
        (cursor != nullptr && cursor->size() < layout.key_groups.size())) {
        return false;
    }
    const Segments segments(*clip, time, cursor != nullptr ? cursor->keys().data() : nullptr);
    Transform* out = locals.data();
    sample_linear_vec3(*clip, layout.translations, segments, &Transform::translation, out);
    sample_linear_rotations(*clip, layout.rotations, segments, out);
    sample_linear_vec3(*clip, layout.scales, segments, &Transform::scale, out);
    sample_others(*clip, segments, out, morph_weights.data());
    return true;
}

}  // namespace latticeskin::anim
