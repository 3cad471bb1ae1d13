#include "latticeskin/lattice/evaluate.h"

#include <cassert>
#include <type_traits>

#include "lattice_internal.h"
#include "latticeskin/common/cpu.h"

#if LATTICESKIN_X86_KERNELS
#include <immintrin.h>
#endif

namespace latticeskin::lattice {

namespace {

#if LATTICESKIN_X86_KERNELS
LATTICESKIN_BEGIN_AVX2_FMA
namespace avx2_fma {

// Eq. 1 in a cell of a lattice that does not wrap, in float, without the Jacobian (the
// refinement's exact criterion). Each of the block's 16 rows of four control points is 12
// contiguous floats, one 8-lane and one 4-lane register; the rows are summed with their weights
// Bt(t) Bu(u) first and the x weights Bs(s), which every row shares, applied once at the end:
// q = sum over l of Bs_l (sum over m, n of Bt_m Bu_n P[l][m][n]).
glm::vec3 ffd_cell_float(const LatticeDims& dims, const glm::vec3* points, std::uint32_t cell,
                         const glm::vec3& stu) {
    float bs[4], bt[4], bu[4];
    bspline_basis(stu.x, bs);
    bspline_basis(stu.y, bt);
    bspline_basis(stu.z, bu);
    const glm::uvec3 c = dims.cell_coords(cell);
    const float* const block = &points[dims.point_index(c.x, c.y, c.z)].x;
    const std::size_t row = 3 * std::size_t(dims.nx), layer = row * dims.ny;
    __m256 sum8 = _mm256_setzero_ps();
    __m128 sum4 = _mm_setzero_ps();
    for (int n = 0; n < 4; ++n) {
        __m256 layer8 = _mm256_setzero_ps();
        __m128 layer4 = _mm_setzero_ps();
        for (int m = 0; m < 4; ++m) {
            const float* const r = block + std::size_t(n) * layer + std::size_t(m) * row;
            const __m256 weight = _mm256_set1_ps(bt[m]);
            layer8 = _mm256_fmadd_ps(_mm256_loadu_ps(r), weight, layer8);
            layer4 = _mm_fmadd_ps(_mm_loadu_ps(r + 8), _mm256_castps256_ps128(weight), layer4);
        }
        const __m256 weight = _mm256_set1_ps(bu[n]);
        sum8 = _mm256_fmadd_ps(layer8, weight, sum8);
        sum4 = _mm_fmadd_ps(layer4, _mm256_castps256_ps128(weight), sum4);
    }
    // Lanes: sum8 = P0xyz P1xyz P2xy, sum4 = P2z P3xyz (P_l: the weighted sum of column l).
    alignas(32) float lanes[12];
    _mm256_store_ps(lanes, _mm256_mul_ps(sum8, _mm256_setr_ps(bs[0], bs[0], bs[0], bs[1], bs[1],
                                                              bs[1], bs[2], bs[2])));
    _mm_store_ps(lanes + 8, _mm_mul_ps(sum4, _mm_setr_ps(bs[2], bs[3], bs[3], bs[3])));
    return {(lanes[0] + lanes[3]) + (lanes[6] + lanes[9]),
            (lanes[1] + lanes[4]) + (lanes[7] + lanes[10]),
            (lanes[2] + lanes[5]) + (lanes[8] + lanes[11])};
}

}  // namespace avx2_fma
LATTICESKIN_END_AVX2_FMA

// ffd_cell compiled for AVX2+FMA.
template <class T>
LATTICESKIN_AVX2_FMA_CLONE glm::vec<3, T> ffd_cell_avx2_fma(const LatticeDims& dims,
                                                            const glm::vec<3, T>* points,
                                                            std::uint32_t cell,
                                                            const glm::vec<3, T>& stu,
                                                            glm::mat<3, 3, T>* jacobian) {
    return detail::ffd_cell(dims, points, cell, stu, jacobian);
}
#endif

template <class T>
glm::vec<3, T> evaluate(const LatticeDims& dims, std::span<const glm::vec<3, T>> control_points,
                        const BasicEmbedding<T>& e, glm::mat<3, 3, T>* jacobian) {
    assert(control_points.size() == dims.point_count());
    assert(e.cell < dims.cell_count());
#if LATTICESKIN_X86_KERNELS
    if (kernel_variant() == KernelVariant::avx2_fma) {
        if constexpr (std::is_same_v<T, float>) {
            if (jacobian == nullptr && dims.periodic == 0)
                return avx2_fma::ffd_cell_float(dims, control_points.data(), e.cell, e.stu);
        }
        return ffd_cell_avx2_fma(dims, control_points.data(), e.cell, e.stu, jacobian);
    }
#endif
    return detail::ffd_cell(dims, control_points.data(), e.cell, e.stu, jacobian);
}

}  // namespace

glm::vec3 evaluate_ffd(const LatticeDims& dims, std::span<const glm::vec3> control_points,
                       const Embedding& e) {
    return evaluate<float>(dims, control_points, e, nullptr);
}

glm::dvec3 evaluate_ffd(const LatticeDims& dims, std::span<const glm::dvec3> control_points,
                        const EmbeddingD& e) {
    return evaluate<double>(dims, control_points, e, nullptr);
}

glm::vec3 evaluate_ffd_jacobian(const LatticeDims& dims, std::span<const glm::vec3> control_points,
                                const Embedding& e, glm::mat3& jacobian) {
    return evaluate<float>(dims, control_points, e, &jacobian);
}

glm::dvec3 evaluate_ffd_jacobian(const LatticeDims& dims,
                                 std::span<const glm::dvec3> control_points, const EmbeddingD& e,
                                 glm::dmat3& jacobian) {
    return evaluate<double>(dims, control_points, e, &jacobian);
}

}  // namespace latticeskin::lattice
