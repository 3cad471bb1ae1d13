#include "latticeskin/anim/sampling.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "affine.h"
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
// keys, so the number of terms follows the smallest cosine of the four slerps computed together
// (measured in double against the trigonometric coefficients over t in [0, 1]):
//   cosine >= 0.9 (keys up to 51 degrees apart): 4 terms, within 4e-8;
//   cosine >= 0.7 (up to 91 degrees): 8 terms, within 4e-9;
//   otherwise 16 terms with the last scaled by 1 + mu, mu = 0.92 (fitted here): within 1.3e-7
//   in float over the whole range (eight terms, as in the paper, drift to 2e-5 as the keys
//   approach 180 degrees apart).
// Keys of a sampled animation are close, so the short series is the usual one. The cosine is
// |a.b| (rounding may push it a few ulps past 1, which the series tolerates) and b takes the
// sign of a.b (the shorter arc). Four slerps at once in SSE registers: no trigonometry, and no
// branch but the choice of series (one at a time, in plain C++, where there is no SSE).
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

#if defined(__SSE2__)
using detail::multiply_add;

// Four quaternions, component by component.
struct Quat4 {
    __m128 x, y, z, w;
};

inline Quat4 load_transposed(const float* q0, const float* q1, const float* q2, const float* q3) {
    __m128 r0 = _mm_loadu_ps(q0), r1 = _mm_loadu_ps(q1), r2 = _mm_loadu_ps(q2);
    __m128 r3 = _mm_loadu_ps(q3);
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    return {r0, r1, r2, r3};
}

// The four results, one quaternion each, to x, y, z, w memory.
inline void store_transposed(Quat4 q, float* q0, float* q1, float* q2, float* q3) {
    _MM_TRANSPOSE4_PS(q.x, q.y, q.z, q.w);
    _mm_storeu_ps(q0, q.x);
    _mm_storeu_ps(q1, q.y);
    _mm_storeu_ps(q2, q.z);
    _mm_storeu_ps(q3, q.w);
}

template <int kTerms>
inline Quat4 slerp4(const Quat4& a, const Quat4& b, __m128 cosine, __m128 t) {
    const __m128 one = _mm_set1_ps(1.0f);
    const __m128 x_minus_1 = _mm_sub_ps(cosine, one);
    const __m128 d = _mm_sub_ps(one, t);
    const __m128 t2 = _mm_mul_ps(t, t);
    const __m128 d2 = _mm_mul_ps(d, d);
    __m128 series_t = one;
    __m128 series_d = one;
#pragma GCC unroll 16
    for (int i = kTerms; i >= 1; --i) {
        const __m128 u = _mm_set1_ps(slerp_u<kTerms>(i));
        const __m128 v = _mm_set1_ps(slerp_v<kTerms>(i));
        const __m128 term_t = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(u, t2), v), x_minus_1);
        const __m128 term_d = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(u, d2), v), x_minus_1);
        series_t = multiply_add(term_t, series_t, one);
        series_d = multiply_add(term_d, series_d, one);
    }
    const __m128 ca = _mm_mul_ps(d, series_d);
    const __m128 cb = _mm_mul_ps(t, series_t);
    return {multiply_add(ca, a.x, _mm_mul_ps(cb, b.x)), multiply_add(ca, a.y, _mm_mul_ps(cb, b.y)),
            multiply_add(ca, a.z, _mm_mul_ps(cb, b.z)), multiply_add(ca, a.w, _mm_mul_ps(cb, b.w))};
}

// Four slerps from a to b by t, along the shorter arcs.
inline Quat4 slerp4(const Quat4& a, Quat4 b, __m128 t) {
    const __m128 dot = multiply_add(
        a.x, b.x, multiply_add(a.y, b.y, multiply_add(a.z, b.z, _mm_mul_ps(a.w, b.w))));
    const __m128 sign = _mm_and_ps(dot, _mm_set1_ps(-0.0f));
    b = {_mm_xor_ps(b.x, sign), _mm_xor_ps(b.y, sign), _mm_xor_ps(b.z, sign),
         _mm_xor_ps(b.w, sign)};
    const __m128 cosine = _mm_xor_ps(dot, sign);
    __m128 smallest = _mm_min_ps(cosine, _mm_movehl_ps(cosine, cosine));
    smallest = _mm_min_ss(smallest, _mm_shuffle_ps(smallest, smallest, 1));
    const float least = _mm_cvtss_f32(smallest);
    if (least >= kFourTermsFrom) return slerp4<4>(a, b, cosine, t);
    if (least >= kEightTermsFrom) return slerp4<8>(a, b, cosine, t);
    return slerp4<16>(a, b, cosine, t);
}

}  // namespace

glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float t) {
    const Quat4 qa{_mm_set1_ps(a.x), _mm_set1_ps(a.y), _mm_set1_ps(a.z), _mm_set1_ps(a.w)};
    const Quat4 qb{_mm_set1_ps(b.x), _mm_set1_ps(b.y), _mm_set1_ps(b.z), _mm_set1_ps(b.w)};
    const Quat4 q = slerp4(qa, qb, _mm_set1_ps(t));
    return glm::quat(_mm_cvtss_f32(q.w), _mm_cvtss_f32(q.x), _mm_cvtss_f32(q.y),
                     _mm_cvtss_f32(q.z));
}

#else

// The same series, one slerp at a time (targets without SSE).
template <int kTerms>
glm::quat slerp_series(const glm::quat& a, const glm::quat& b, float cosine, float t) {
    const float x_minus_1 = cosine - 1.0f;
    const float d = 1.0f - t;
    float series_t = 1.0f, series_d = 1.0f;
    for (int i = kTerms; i >= 1; --i) {
        const float u = slerp_u<kTerms>(i), v = slerp_v<kTerms>(i);
        series_t = (u * t * t - v) * x_minus_1 * series_t + 1.0f;
        series_d = (u * d * d - v) * x_minus_1 * series_d + 1.0f;
    }
    const float ca = d * series_d, cb = t * series_t;
    return glm::quat(ca * a.w + cb * b.w, ca * a.x + cb * b.x, ca * a.y + cb * b.y,
                     ca * a.z + cb * b.z);
}

}  // namespace

glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float t) {
    const float dot = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
    const glm::quat shorter = dot < 0.0f ? -b : b;
    const float cosine = std::abs(dot);
    if (cosine >= kFourTermsFrom) return slerp_series<4>(a, shorter, cosine, t);
    if (cosine >= kEightTermsFrom) return slerp_series<8>(a, shorter, cosine, t);
    return slerp_series<16>(a, shorter, cosine, t);
}

#endif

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

// The segments of a clip's key groups at one time, each looked up when a run of tracks on it
// starts (the refs of one kind come in track order, so each key group's refs are one run).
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

// Calls run(first, end, segment) for each run of refs on one key group.
template <class Run>
void for_each_run(std::span<const TrackRef> refs, const Segments& segments, Run&& run) {
    std::size_t first = 0;
    while (first < refs.size()) {
        const std::uint32_t group = refs[first].group;
        std::size_t end = first + 1;
        while (end < refs.size() && refs[end].group == group)
            ++end;
        run(first, end, segments.of(group));
        first = end;
    }
}

#if defined(__SSE2__)
// x, y, z (w = 0) from three floats, and back, touching no fourth float.
inline __m128 load3(const float* p) {
    const __m128 xy = _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(p)));
    return _mm_movelh_ps(xy, _mm_load_ss(p + 2));
}

inline void store3(float* p, __m128 v) {
    _mm_store_sd(reinterpret_cast<double*>(p), _mm_castps_pd(v));
    _mm_store_ss(p + 2, _mm_movehl_ps(v, v));
}

// LINEAR vec3 tracks (translations or scales, by `field`) lerped straight into the pose.
void sample_linear_vec3(const AnimationClip& clip, std::span<const TrackRef> refs,
                        const Segments& segments, glm::vec3 Transform::*field, Transform* locals) {
    const float* values = clip.values.data();
    for_each_run(refs, segments, [&](std::size_t first, std::size_t end, const Segment& segment) {
        const std::size_t key = std::size_t(segment.key) * 3;
        const std::size_t next = std::size_t(segment.next) * 3;
        const __m128 s = _mm_set1_ps(segment.s);
        for (std::size_t r = first; r < end; ++r) {
            const float* a = values + refs[r].first_value + key;
            const __m128 from = load3(a);
            const __m128 to = load3(a + next);
            store3(&(locals[refs[r].target].*field).x, multiply_add(s, _mm_sub_ps(to, from), from));
        }
    });
}

// LINEAR rotations, four tracks at a time (a run's last block repeats its last track).
void sample_linear_rotations(const AnimationClip& clip, std::span<const TrackRef> refs,
                             const Segments& segments, Transform* locals) {
    const float* values = clip.values.data();
    for_each_run(refs, segments, [&](std::size_t first, std::size_t end, const Segment& segment) {
        const std::size_t key = std::size_t(segment.key) * 4;
        const std::size_t next = std::size_t(segment.next) * 4;
        const __m128 s = _mm_set1_ps(segment.s);
        for (std::size_t r = first; r < end; r += 4) {
            const TrackRef& r0 = refs[r];
            const TrackRef& r1 = refs[std::min(r + 1, end - 1)];
            const TrackRef& r2 = refs[std::min(r + 2, end - 1)];
            const TrackRef& r3 = refs[std::min(r + 3, end - 1)];
            const float* a0 = values + r0.first_value + key;
            const float* a1 = values + r1.first_value + key;
            const float* a2 = values + r2.first_value + key;
            const float* a3 = values + r3.first_value + key;
            const Quat4 q = slerp4(load_transposed(a0, a1, a2, a3),
                                   load_transposed(a0 + next, a1 + next, a2 + next, a3 + next), s);
            store_transposed(q, &locals[r0.target].rotation.x, &locals[r1.target].rotation.x,
                             &locals[r2.target].rotation.x, &locals[r3.target].rotation.x);
        }
    });
}

#else

// LINEAR vec3 tracks (translations or scales, by `field`) lerped straight into the pose.
void sample_linear_vec3(const AnimationClip& clip, std::span<const TrackRef> refs,
                        const Segments& segments, glm::vec3 Transform::*field, Transform* locals) {
    const float* values = clip.values.data();
    for_each_run(refs, segments, [&](std::size_t first, std::size_t end, const Segment& segment) {
        const std::size_t key = std::size_t(segment.key) * 3;
        const std::size_t next = std::size_t(segment.next) * 3;
        for (std::size_t r = first; r < end; ++r) {
            const float* a = values + refs[r].first_value + key;
            const glm::vec3 from = load_vec3(a), to = load_vec3(a + next);
            locals[refs[r].target].*field = from + segment.s * (to - from);
        }
    });
}

// LINEAR rotations, one track at a time.
void sample_linear_rotations(const AnimationClip& clip, std::span<const TrackRef> refs,
                             const Segments& segments, Transform* locals) {
    const float* values = clip.values.data();
    for_each_run(refs, segments, [&](std::size_t first, std::size_t end, const Segment& segment) {
        const std::size_t key = std::size_t(segment.key) * 4;
        const std::size_t next = std::size_t(segment.next) * 4;
        for (std::size_t r = first; r < end; ++r) {
            const float* a = values + refs[r].first_value + key;
            locals[refs[r].target].rotation =
                slerp_shortest(load_quat(a), load_quat(a + next), segment.s);
        }
    });
}

#endif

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
