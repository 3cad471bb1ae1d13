#include "latticeskin/lattice/evaluate.h"

#include <cassert>

#include "lattice_internal.h"
#include "latticeskin/common/cpu.h"

namespace latticeskin::lattice {

namespace {

#if LATTICESKIN_X86_KERNELS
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
    if (kernel_variant() == KernelVariant::avx2_fma)
        return ffd_cell_avx2_fma(dims, control_points.data(), e.cell, e.stu, jacobian);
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
