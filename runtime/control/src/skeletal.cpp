#include "latticeskin/control/skeletal.h"

#include <cassert>
#include <cmath>

#include "latticeskin/common/cpu.h"

#if LATTICESKIN_X86_KERNELS
#include <immintrin.h>
#endif

namespace latticeskin::control {

Status SkeletalLatticeWeights::validate() const {
    const std::size_t slots = point_count() * bones_per_point;
    if (bones_per_point == 0) return invalid_data("skeletal weights: zero bones per point");
    if (joints.size() != slots || coefficients.size() != slots) {
        return invalid_data(
            format("skeletal weights: %zu joints and %zu coefficients for %zu "
                   "slots (%zu control points x %u bones)",
                   joints.size(), coefficients.size(), slots, point_count(), bones_per_point));
    }
    for (std::size_t s = 0; s < slots; ++s) {
        if (joints[s] >= joint_count) {
            return invalid_data(
                format("skeletal weights: control point %zu: joint %u beyond the "
                       "skin's %u joints",
                       s / bones_per_point, joints[s], joint_count));
        }
        const glm::vec4& a = coefficients[s];
        if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.z) ||
            !std::isfinite(a.w)) {
            return invalid_data(
                format("skeletal weights: control point %zu: non-finite "
                       "coefficient",
                       s / bones_per_point));
        }
    }
    return {};
}

namespace {

// out[i] = sum over point i's bones of matrix * coefficient (xyz). Plain C++.
void skin_points_portable(const SkeletalLatticeWeights& weights,
                          std::span<const glm::mat4> skinning_matrices, std::span<glm::vec3> out) {
    const std::uint32_t bones = weights.bones_per_point;
    const std::uint32_t* joint = weights.joints.data();
    const glm::vec4* a = weights.coefficients.data();
    for (glm::vec3& point : out) {
        glm::vec4 sum(0.0f);
        for (std::uint32_t k = 0; k < bones; ++k, ++joint, ++a) {
            const glm::mat4& m = skinning_matrices[*joint];
            sum += m[0] * a->x + m[1] * a->y + m[2] * a->z + m[3] * a->w;
        }
        point = glm::vec3(sum);
    }
}

#if LATTICESKIN_X86_KERNELS
LATTICESKIN_BEGIN_AVX2_FMA
namespace avx2_fma {

// One bone of the AVX2 kernel: s01 += columns 0|1 * (a.x|a.y), s23 += columns 2|3 * (a.z|a.w).
inline void accumulate_bone(__m256& s01, __m256& s23, const float* m, const glm::vec4& a) {
    const __m256i xy = _mm256_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1);
    const __m256i zw = _mm256_setr_epi32(2, 2, 2, 2, 3, 3, 3, 3);
    const __m256 c = _mm256_castps128_ps256(_mm_loadu_ps(&a.x));
    s01 = _mm256_fmadd_ps(_mm256_loadu_ps(m), _mm256_permutevar8x32_ps(c, xy), s01);
    s23 = _mm256_fmadd_ps(_mm256_loadu_ps(m + 8), _mm256_permutevar8x32_ps(c, zw), s23);
}

// Two matrix columns per 256-bit register: per bone two loads of the matrix, one of the
// coefficient, two lane permutes and two FMAs. Bones alternate between two pairs of sums so
// consecutive FMAs do not wait on each other's latency.
void skin_points(const SkeletalLatticeWeights& weights,
                 std::span<const glm::mat4> skinning_matrices, std::span<glm::vec3> out) {
    const std::uint32_t bones = weights.bones_per_point;
    const std::uint32_t* joint = weights.joints.data();
    const glm::vec4* a = weights.coefficients.data();
    const auto* matrices = reinterpret_cast<const float*>(skinning_matrices.data());
    for (glm::vec3& point : out) {
        __m256 a01 = _mm256_setzero_ps(), a23 = _mm256_setzero_ps();
        __m256 b01 = _mm256_setzero_ps(), b23 = _mm256_setzero_ps();
        std::uint32_t k = 0;
        for (; k + 2 <= bones; k += 2, joint += 2, a += 2) {
            accumulate_bone(a01, a23, matrices + 16 * std::size_t(joint[0]), a[0]);
            accumulate_bone(b01, b23, matrices + 16 * std::size_t(joint[1]), a[1]);
        }
        if (k < bones) accumulate_bone(a01, a23, matrices + 16 * std::size_t(*joint++), *a++);
        const __m256 sum = _mm256_add_ps(_mm256_add_ps(a01, a23), _mm256_add_ps(b01, b23));
        const __m128 p = _mm_add_ps(_mm256_castps256_ps128(sum), _mm256_extractf128_ps(sum, 1));
        alignas(16) float lanes[4];
        _mm_store_ps(lanes, p);
        point = glm::vec3(lanes[0], lanes[1], lanes[2]);
    }
}

}  // namespace avx2_fma
LATTICESKIN_END_AVX2_FMA
#endif

}  // namespace

Status ControlPointSkinningJob::validate() const {
    if (weights == nullptr) return invalid_argument("control point skinning: no weights");
    LATTICESKIN_RETURN_IF_ERROR(weights->validate());
    if (skinning_matrices.size() != weights->joint_count) {
        return invalid_argument(format("control point skinning: %zu matrices for %u joints",
                                       skinning_matrices.size(), weights->joint_count));
    }
    if (out.size() != weights->point_count()) {
        return invalid_argument(
            format("control point skinning: output holds %zu points, the "
                   "lattice has %zu",
                   out.size(), weights->point_count()));
    }
    for (std::size_t j = 0; j < skinning_matrices.size(); ++j) {
        for (int c = 0; c < 4; ++c) {
            const glm::vec4& column = skinning_matrices[j][c];
            if (!std::isfinite(column.x) || !std::isfinite(column.y) || !std::isfinite(column.z) ||
                !std::isfinite(column.w)) {
                return invalid_argument(
                    format("control point skinning: matrix %zu is not finite", j));
            }
        }
    }
    return {};
}

bool ControlPointSkinningJob::run() const {
    if (weights == nullptr || skinning_matrices.size() != weights->joint_count ||
        out.size() != weights->point_count()) {
        return false;
    }
    const std::size_t slots = weights->point_count() * weights->bones_per_point;
    if (weights->joints.size() != slots || weights->coefficients.size() != slots) return false;
#if LATTICESKIN_X86_KERNELS
    if (kernel_variant() == KernelVariant::avx2_fma) {
        avx2_fma::skin_points(*weights, skinning_matrices, out);
        return true;
    }
#endif
    skin_points_portable(*weights, skinning_matrices, out);
    return true;
}

Status SkeletalController::update(const ControlFrame& frame, std::span<glm::vec3> control_points) {
    LATTICESKIN_RETURN_IF_ERROR(check_frame("skeletal", dims(), frame, control_points));
    if (frame.skinning_matrices.size() != weights_->joint_count) {
        return invalid_argument(format("skeletal: %zu joint matrices for a skin of %u joints",
                                       frame.skinning_matrices.size(), weights_->joint_count));
    }
    const ControlPointSkinningJob job{weights_, frame.skinning_matrices, control_points};
    return job.run() ? Status{} : job.validate();
}

}  // namespace latticeskin::control
