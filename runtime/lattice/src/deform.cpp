#include "latticeskin/lattice/deform.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "latticeskin/common/cpu.h"

#if LATTICESKIN_X86_KERNELS
#include <immintrin.h>
#endif

namespace latticeskin::lattice {

namespace {

constexpr std::uint32_t lanes = 8;

namespace portable {
#define LATTICESKIN_DEFORM_AVX2_FMA 0
#include "deform_kernel.inl"
#undef LATTICESKIN_DEFORM_AVX2_FMA
}  // namespace portable

#if LATTICESKIN_X86_KERNELS
LATTICESKIN_BEGIN_AVX2_FMA
namespace avx2_fma {
#define LATTICESKIN_DEFORM_AVX2_FMA 1
#include "deform_kernel.inl"
#undef LATTICESKIN_DEFORM_AVX2_FMA
}  // namespace avx2_fma
LATTICESKIN_END_AVX2_FMA
#endif

}  // namespace

Vector<std::uint32_t> cell_order(std::span<const Embedding> embeddings) {
    // Sorted by (cell, index): stable without std::stable_sort's own buffer (which would not
    // come from latticeskin_allocate). outside_cell is the largest cell value, so outside points
    // sort last.
    Vector<std::uint64_t> keys(embeddings.size());
    for (std::size_t i = 0; i < keys.size(); ++i)
        keys[i] = (std::uint64_t(embeddings[i].cell) << 32) | i;
    std::sort(keys.begin(), keys.end());
    Vector<std::uint32_t> order(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i)
        order[i] = static_cast<std::uint32_t>(keys[i]);
    return order;
}

Result<CellGroupedEmbeddings> CellGroupedEmbeddings::create(
    const LatticeDims& dims, std::span<const Embedding> embeddings,
    std::span<const glm::vec3> rest_positions) {
    LATTICESKIN_RETURN_IF_ERROR(validate_dims(dims));
    if (rest_positions.size() != embeddings.size()) {
        return invalid_argument(format("cell groups: %zu embeddings but %zu rest positions",
                                       embeddings.size(), rest_positions.size()));
    }
    // Slot indices are 32-bit, with room for the padding of every run.
    if (embeddings.size() > (std::size_t(1) << 31)) {
        return invalid_argument(
            format("cell groups: %zu points exceed the limit of 2^31", embeddings.size()));
    }
    const std::uint32_t cell_count = dims.cell_count();
    for (std::size_t i = 0; i < embeddings.size(); ++i) {
        const Embedding& e = embeddings[i];
        if (!e.inside()) continue;
        if (e.cell >= cell_count) {
            return invalid_argument(
                format("cell groups: embeddings[%zu]: cell %u out of range (%u cells)", i, e.cell,
                       cell_count));
        }
        for (int a = 0; a < 3; ++a) {
            if (!(e.stu[a] >= 0.0f && e.stu[a] <= 1.0f)) {
                return invalid_argument(
                    format("cell groups: embeddings[%zu]: (s,t,u) = (%g, %g, %g) is not in [0,1]^3",
                           i, double(e.stu.x), double(e.stu.y), double(e.stu.z)));
            }
        }
    }

    CellGroupedEmbeddings groups;
    groups.dims_ = dims;
    groups.point_count_ = embeddings.size();
    const Vector<std::uint32_t> order = cell_order(embeddings);
    std::size_t i = 0;
    while (i < order.size() && embeddings[order[i]].inside()) {
        const std::uint32_t cell = embeddings[order[i]].cell;
        std::size_t end = i;
        while (end < order.size() && embeddings[order[end]].cell == cell)
            ++end;
        const auto begin = static_cast<std::uint32_t>(groups.targets_.size());
        groups.runs_.push_back({cell, begin, static_cast<std::uint32_t>(end - i)});
        for (std::size_t p = i; p < end; ++p) {
            const Embedding& e = embeddings[order[p]];
            groups.s_.push_back(e.stu.x);
            groups.t_.push_back(e.stu.y);
            groups.u_.push_back(e.stu.z);
            groups.targets_.push_back(order[p]);
        }
        // Pad to whole groups of eight with a harmless parameter; those lanes are not stored.
        while (groups.targets_.size() % lanes != 0) {
            groups.s_.push_back(0.5f);
            groups.t_.push_back(0.5f);
            groups.u_.push_back(0.5f);
            groups.targets_.push_back(outside_cell);
        }
        i = end;
    }
    for (; i < order.size(); ++i) {
        groups.outside_points_.push_back(order[i]);
        groups.outside_rest_.push_back(rest_positions[order[i]]);
    }
    return groups;
}

Status FfdDeformJob::validate() const {
    if (embeddings == nullptr) return invalid_argument("ffd deform: no embeddings");
    const LatticeDims& dims = embeddings->dims_;
    if (control_points.size() != dims.point_count()) {
        return invalid_argument(format("ffd deform: %zu control points for a %ux%ux%u lattice",
                                       control_points.size(), dims.nx, dims.ny, dims.nz));
    }
    if (out.size() != embeddings->point_count_) {
        return invalid_argument(format("ffd deform: output holds %zu points, the embeddings %zu",
                                       out.size(), embeddings->point_count_));
    }
    for (std::size_t c = 0; c < control_points.size(); ++c) {
        const glm::vec3& p = control_points[c];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            return invalid_argument(format("ffd deform: control point %zu is not finite", c));
        }
    }
    return {};
}

bool FfdDeformJob::run() const {
    if (embeddings == nullptr) return false;
    const CellGroupedEmbeddings& groups = *embeddings;
    const LatticeDims& dims = groups.dims_;
    if (control_points.size() != dims.point_count() || out.size() != groups.point_count_) {
        return false;
    }
    for (std::size_t i = 0; i < groups.outside_points_.size(); ++i) {
        out[groups.outside_points_[i]] = groups.outside_rest_[i];
    }
#if LATTICESKIN_X86_KERNELS
    if (kernel_variant() == KernelVariant::avx2_fma) {
        avx2_fma::deform_runs(dims, groups.runs_, groups.s_.data(), groups.t_.data(),
                              groups.u_.data(), groups.targets_.data(), control_points, out);
        return true;
    }
#endif
    portable::deform_runs(dims, groups.runs_, groups.s_.data(), groups.t_.data(), groups.u_.data(),
                          groups.targets_.data(), control_points, out);
    return true;
}

}  // namespace latticeskin::lattice
