#include "latticeskin/anim/skinning.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "affine.h"
#include "latticeskin/common/cpu.h"

#if LATTICESKIN_X86_KERNELS
#include <immintrin.h>
#endif

namespace latticeskin::anim {

Status SkinningMatricesJob::validate() const {
    if (skin == nullptr) return invalid_argument("skinning matrices job: no skin");
    if (skin->inverse_bind_matrices.size() != skin->joints.size() ||
        out.size() != skin->joints.size()) {
        return invalid_argument(
            format("skinning matrices job: %zu joints, %zu inverse bind "
                   "matrices, %zu outputs",
                   skin->joints.size(), skin->inverse_bind_matrices.size(), out.size()));
    }
    for (std::size_t i = 0; i < skin->joints.size(); ++i) {
        if (skin->joints[i] >= model.size()) {
            return invalid_argument(
                format("skinning matrices job: skin joint %zu is joint %u of "
                       "%zu",
                       i, skin->joints[i], model.size()));
        }
    }
    return {};
}

bool SkinningMatricesJob::run() const {
    if (skin == nullptr || skin->inverse_bind_matrices.size() != skin->joints.size() ||
        out.size() != skin->joints.size()) {
        return false;
    }
    const std::size_t count = skin->joints.size();
    const std::uint32_t* joints = skin->joints.data();
    for (std::size_t i = 0; i < count; ++i) {
        if (joints[i] >= model.size()) return false;
    }
    for (std::size_t i = 0; i < count; ++i)
        detail::affine_multiply(model[joints[i]], skin->inverse_bind_matrices[i], out[i]);
    return true;
}

namespace {

bool sizes_agree(const MorphJob& job) {
    const std::size_t n = job.positions.size();
    if (job.weights.size() != job.targets.size() || job.out_positions.size() != n ||
        job.out_normals.size() != job.normals.size() ||
        (!job.normals.empty() && job.normals.size() != n)) {
        return false;
    }
    for (const MorphTarget& target : job.targets) {
        if ((!target.positions.empty() && target.positions.size() != n) ||
            (!target.normals.empty() && target.normals.size() != n)) {
            return false;
        }
    }
    return true;
}

bool sizes_agree(const SkinningJob& job) {
    const std::size_t n = job.positions.size();
    const std::size_t k = job.influences_per_vertex;
    return k > 0 && job.joints.size() == n * k && job.weights.size() == n * k &&
           job.out_positions.size() == n && job.out_normals.size() == job.normals.size() &&
           (job.normals.empty() || job.normals.size() == n) &&
           (n == 0 || !job.skinning_matrices.empty());
}

}  // namespace

Status MorphJob::validate() const {
    const std::size_t n = positions.size();
    if (weights.size() != targets.size()) {
        return invalid_argument(
            format("morph job: %zu weights for %zu targets", weights.size(), targets.size()));
    }
    if (out_positions.size() != n || out_normals.size() != normals.size() ||
        (!normals.empty() && normals.size() != n)) {
        return invalid_argument(format("morph job: %zu positions, %zu normals, %zu and %zu outputs",
                                       n, normals.size(), out_positions.size(),
                                       out_normals.size()));
    }
    for (std::size_t t = 0; t < targets.size(); ++t) {
        if ((!targets[t].positions.empty() && targets[t].positions.size() != n) ||
            (!targets[t].normals.empty() && targets[t].normals.size() != n)) {
            return invalid_argument(format("morph job: target %zu does not have %zu deltas", t, n));
        }
    }
    return {};
}

bool MorphJob::run() const {
    if (!sizes_agree(*this)) return false;
    std::copy(positions.begin(), positions.end(), out_positions.begin());
    std::copy(normals.begin(), normals.end(), out_normals.begin());
    bool normals_moved = false;
    for (std::size_t t = 0; t < targets.size(); ++t) {
        const float w = weights[t];
        if (w == 0.0f) continue;
        const Vector<glm::vec3>& delta_positions = targets[t].positions;
        for (std::size_t v = 0; v < delta_positions.size(); ++v)
            out_positions[v] += w * delta_positions[v];
        if (out_normals.empty()) continue;
        const Vector<glm::vec3>& delta_normals = targets[t].normals;
        for (std::size_t v = 0; v < delta_normals.size(); ++v)
            out_normals[v] += w * delta_normals[v];
        normals_moved = normals_moved || !delta_normals.empty();
    }
    if (!normals_moved) return true;
    for (glm::vec3& normal : out_normals) {
        const float length = glm::length(normal);
        if (length > 0.0f) normal /= length;
    }
    return true;
}

Status SkinningJob::validate() const {
    const std::size_t n = positions.size();
    const std::size_t k = influences_per_vertex;
    if (k == 0 || joints.size() != n * k || weights.size() != n * k) {
        return invalid_argument(
            format("skinning job: %zu joints and %zu weights for %zu vertices x %zu", joints.size(),
                   weights.size(), n, k));
    }
    if (out_positions.size() != n || out_normals.size() != normals.size() ||
        (!normals.empty() && normals.size() != n)) {
        return invalid_argument(
            format("skinning job: %zu positions, %zu normals, %zu and %zu outputs", n,
                   normals.size(), out_positions.size(), out_normals.size()));
    }
    for (std::size_t i = 0; i < joints.size(); ++i) {
        if (joints[i] >= skinning_matrices.size()) {
            return invalid_argument(format("skinning job: vertex %zu uses joint %u of %zu", i / k,
                                           joints[i], skinning_matrices.size()));
        }
    }
    return {};
}

bool SkinningJob::run_portable() const {
    if (!sizes_agree(*this)) return false;
    const std::size_t n = positions.size();
    const std::uint32_t k_count = influences_per_vertex;
    const bool skin_normals = !normals.empty();
    for (std::size_t v = 0; v < n; ++v) {
        const std::uint16_t* j = joints.data() + v * k_count;
        const float* w = weights.data() + v * k_count;
        glm::vec4 c0(0.0f), c1(0.0f), c2(0.0f), c3(0.0f);  // columns of the blended matrix
        for (std::uint32_t k = 0; k < k_count; ++k) {
            const glm::mat4& m = skinning_matrices[j[k]];
            c0 += w[k] * m[0];
            c1 += w[k] * m[1];
            c2 += w[k] * m[2];
            c3 += w[k] * m[3];
        }
        const glm::vec3 p = positions[v];
        out_positions[v] = glm::vec3(c0 * p.x + c1 * p.y + c2 * p.z + c3);
        if (!skin_normals) continue;
        const glm::vec3 normal = normals[v];
        const glm::vec3 skinned = glm::vec3(c0 * normal.x + c1 * normal.y + c2 * normal.z);
        const float length = glm::length(skinned);
        out_normals[v] = length > 0.0f ? skinned / length : skinned;
    }
    return true;
}

#if LATTICESKIN_X86_KERNELS
LATTICESKIN_BEGIN_AVX2_FMA
namespace avx2_fma {

#define LATTICESKIN_AVX2 __attribute__((always_inline)) inline

// The blended matrix of one vertex as two registers: columns 0|1 and columns 2|3.
struct Blended {
    __m256 c01;
    __m256 c23;
};

template <std::uint32_t kInfluences>
LATTICESKIN_AVX2 Blended blend(const float* matrices, const std::uint16_t* joints,
                               const float* weights, std::uint32_t influences) {
    const std::uint32_t count = kInfluences != 0 ? kInfluences : influences;
    const float* m = matrices + 16 * std::size_t(joints[0]);
    __m256 w = _mm256_broadcast_ss(weights);
    Blended b{_mm256_mul_ps(w, _mm256_loadu_ps(m)), _mm256_mul_ps(w, _mm256_loadu_ps(m + 8))};
    for (std::uint32_t k = 1; k < count; ++k) {
        m = matrices + 16 * std::size_t(joints[k]);
        w = _mm256_broadcast_ss(weights + k);
        b.c01 = _mm256_fmadd_ps(w, _mm256_loadu_ps(m), b.c01);
        b.c23 = _mm256_fmadd_ps(w, _mm256_loadu_ps(m + 8), b.c23);
    }
    return b;
}

// c0 x + c1 y + c2 z + c3 w for w = 1 (a point) or 0 (a direction); lane 3 is garbage-free
// (0 or 1) but unused.
LATTICESKIN_AVX2 __m128 apply(const Blended& b, const float* xyz, __m128 w) {
    const __m256 xy = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_broadcast_ss(xyz)),
                                           _mm_broadcast_ss(xyz + 1), 1);
    const __m256 zw = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_broadcast_ss(xyz + 2)), w, 1);
    const __m256 sum = _mm256_fmadd_ps(xy, b.c01, _mm256_mul_ps(zw, b.c23));
    return _mm_add_ps(_mm256_castps256_ps128(sum), _mm256_extractf128_ps(sum, 1));
}

LATTICESKIN_AVX2 __m128 normalize3(__m128 v) {
    const __m128 length = _mm_sqrt_ps(_mm_dp_ps(v, v, 0x7F));
    const __m128 divided = _mm_div_ps(v, length);
    return _mm_blendv_ps(divided, v, _mm_cmpeq_ps(length, _mm_setzero_ps()));
}

// Stores the xyz of four results as 12 consecutive floats with three full stores.
LATTICESKIN_AVX2 void store_xyz4(float* out, __m128 r0, __m128 r1, __m128 r2, __m128 r3) {
    _mm_storeu_ps(out, _mm_blend_ps(r0, _mm_permute_ps(r1, _MM_SHUFFLE(0, 0, 0, 0)), 0b1000));
    _mm_storeu_ps(out + 4, _mm_shuffle_ps(r1, r2, _MM_SHUFFLE(1, 0, 2, 1)));
    _mm_storeu_ps(out + 8, _mm_blend_ps(_mm_permute_ps(r3, _MM_SHUFFLE(2, 1, 0, 0)),
                                        _mm_permute_ps(r2, _MM_SHUFFLE(2, 2, 2, 2)), 0b0001));
}

LATTICESKIN_AVX2 void store_xyz(float* out, __m128 r) {
    float lanes[4];
    _mm_storeu_ps(lanes, r);
    std::memcpy(out, lanes, 3 * sizeof(float));
}

template <std::uint32_t kInfluences, bool kNormals>
void skin_influences(const SkinningJob& job) {
    const std::size_t n = job.positions.size();
    const std::uint32_t k = job.influences_per_vertex;
    const float* matrices = &job.skinning_matrices[0][0][0];
    const std::uint16_t* joints = job.joints.data();
    const float* weights = job.weights.data();
    const float* in = &job.positions[0].x;
    const float* in_normals = kNormals ? &job.normals[0].x : nullptr;
    float* out = &job.out_positions[0].x;
    float* out_normals = kNormals ? &job.out_normals[0].x : nullptr;
    const __m128 one = _mm_set1_ps(1.0f);
    const __m128 zero = _mm_setzero_ps();

    std::size_t v = 0;
    for (; v + 4 <= n; v += 4) {
        __m128 p[4];
        __m128 q[4];
        for (int i = 0; i < 4; ++i) {
            const std::size_t at = (v + std::size_t(i)) * k;
            const Blended b = blend<kInfluences>(matrices, joints + at, weights + at, k);
            p[i] = apply(b, in + 3 * (v + std::size_t(i)), one);
            if constexpr (kNormals)
                q[i] = normalize3(apply(b, in_normals + 3 * (v + std::size_t(i)), zero));
        }
        store_xyz4(out + 3 * v, p[0], p[1], p[2], p[3]);
        if constexpr (kNormals) store_xyz4(out_normals + 3 * v, q[0], q[1], q[2], q[3]);
    }
    for (; v < n; ++v) {
        const Blended b = blend<kInfluences>(matrices, joints + v * k, weights + v * k, k);
        const __m128 p = apply(b, in + 3 * v, one);
        if constexpr (kNormals) {
            store_xyz(out_normals + 3 * v, normalize3(apply(b, in_normals + 3 * v, zero)));
        }
        store_xyz(out + 3 * v, p);
    }
}

#undef LATTICESKIN_AVX2

template <bool kNormals>
void skin(const SkinningJob& job) {
    switch (job.influences_per_vertex) {
        case 1: return skin_influences<1, kNormals>(job);
        case 2: return skin_influences<2, kNormals>(job);
        case 3: return skin_influences<3, kNormals>(job);
        case 4: return skin_influences<4, kNormals>(job);
        default: return skin_influences<0, kNormals>(job);
    }
}

}  // namespace avx2_fma
LATTICESKIN_END_AVX2_FMA
#endif

bool SkinningJob::run() const {
    if (!sizes_agree(*this)) return false;
    if (positions.empty()) return true;
#if LATTICESKIN_X86_KERNELS
    if (kernel_variant() == KernelVariant::avx2_fma) {
        if (normals.empty()) {
            avx2_fma::skin<false>(*this);
        } else {
            avx2_fma::skin<true>(*this);
        }
        return true;
    }
#endif
    return run_portable();
}

MorphedVertices morph_primitive(const Primitive& primitive, std::span<const float> weights,
                                bool with_normals, std::span<glm::vec3> scratch_positions,
                                std::span<glm::vec3> scratch_normals) {
    MorphedVertices source{primitive.positions, {}};
    if (with_normals) source.normals = primitive.normals;
    if (primitive.morph_targets.empty()) return source;
    const std::size_t n = primitive.vertex_count();
    MorphJob morph;
    morph.targets = primitive.morph_targets;
    morph.weights = weights;
    morph.positions = primitive.positions;
    morph.out_positions = scratch_positions.first(n);
    if (with_normals) {
        morph.normals = primitive.normals;
        morph.out_normals = scratch_normals.first(n);
    }
    const bool morphed = morph.run();
    assert(morphed);
    (void)morphed;
    return {morph.out_positions, morph.out_normals};
}

void skin_primitive(const Primitive& primitive, const MorphedVertices& source,
                    std::span<const glm::mat4> skinning_matrices,
                    std::span<glm::vec3> out_positions, std::span<glm::vec3> out_normals) {
    SkinningJob skinning;
    skinning.skinning_matrices = skinning_matrices;
    skinning.influences_per_vertex = primitive.influences.per_vertex;
    skinning.joints = primitive.influences.joints;
    skinning.weights = primitive.influences.weights;
    skinning.positions = source.positions;
    skinning.normals = source.normals;
    skinning.out_positions = out_positions;
    skinning.out_normals = out_normals;
    const bool skinned = skinning.run();
    assert(skinned);
    (void)skinned;
}

}  // namespace latticeskin::anim
