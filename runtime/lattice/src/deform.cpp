#include "latticeskin/lattice/deform.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace latticeskin::lattice {

namespace {

constexpr std::uint32_t lanes = 8;

// Eight floats, one per point of a group. Two implementations of the same six operations.
#if defined(__AVX2__) && defined(__FMA__)
struct F8 {
    __m256 v;
};
inline F8 load(const float* p) {
    return {_mm256_loadu_ps(p)};
}
inline F8 splat(float x) {
    return {_mm256_set1_ps(x)};
}
inline F8 mul(F8 a, F8 b) {
    return {_mm256_mul_ps(a.v, b.v)};
}
inline F8 sub(F8 a, F8 b) {
    return {_mm256_sub_ps(a.v, b.v)};
}
inline F8 fma(F8 a, F8 b, F8 c) {
    return {_mm256_fmadd_ps(a.v, b.v, c.v)};
}
inline void store(float* p, F8 a) {
    _mm256_storeu_ps(p, a.v);
}
#else
// GCC/Clang vector extensions: the compiler splits the 8 lanes into what the target has (two
// SSE registers on plain x86-64).
typedef float Lanes __attribute__((vector_size(32)));
struct F8 {
    Lanes v;
};
inline F8 load(const float* p) {
    F8 r;
    std::memcpy(&r.v, p, sizeof r.v);
    return r;
}
inline F8 splat(float x) {
    return {Lanes{} + x};
}
inline F8 mul(F8 a, F8 b) {
    return {a.v * b.v};
}
inline F8 sub(F8 a, F8 b) {
    return {a.v - b.v};
}
inline F8 fma(F8 a, F8 b, F8 c) {
    return {a.v * b.v + c.v};
}
inline void store(float* p, F8 a) {
    std::memcpy(p, &a.v, sizeof a.v);
}
#endif

// The uniform cubic B-spline basis (bspline.h) for eight parameters.
inline void basis(F8 s, F8 b[4]) {
    const F8 s2 = mul(s, s), s3 = mul(s2, s), r = sub(splat(1.0f), s);
    b[0] = mul(mul(mul(r, r), r), splat(1.0f / 6.0f));
    b[1] = fma(splat(0.5f), s3, sub(splat(2.0f / 3.0f), s2));
    b[2] = fma(splat(-0.5f), s3, fma(splat(0.5f), s2, fma(splat(0.5f), s, splat(1.0f / 6.0f))));
    b[3] = mul(s3, splat(1.0f / 6.0f));
}

// Eq. 1 for eight points of one cell. block points at the cell's control point (0,0,0) as
// floats; row_j and row_k are the float strides of j and k. For each (m,n) the weight
// Bt[m]*Bu[n] is formed once and the row's four control points are broadcast into twelve
// accumulators (one per l and coordinate); Bs combines them at the end.
inline void evaluate8(const float* block, std::size_t row_j, std::size_t row_k, F8 s, F8 t, F8 u,
                      float* x, float* y, float* z) {
    F8 bs[4], bt[4], bu[4];
    basis(s, bs);
    basis(t, bt);
    basis(u, bu);
    F8 acc[4][3];
    for (auto& per_l : acc) {
        for (F8& a : per_l)
            a = splat(0.0f);
    }
#pragma GCC unroll 4
    for (int n = 0; n < 4; ++n) {
#pragma GCC unroll 4
        for (int m = 0; m < 4; ++m) {
            const F8 w = mul(bt[m], bu[n]);
            const float* row = block + m * row_j + n * row_k;
#pragma GCC unroll 4
            for (int l = 0; l < 4; ++l) {
                acc[l][0] = fma(splat(row[3 * l + 0]), w, acc[l][0]);
                acc[l][1] = fma(splat(row[3 * l + 1]), w, acc[l][1]);
                acc[l][2] = fma(splat(row[3 * l + 2]), w, acc[l][2]);
            }
        }
    }
    float* out[3] = {x, y, z};
    for (int c = 0; c < 3; ++c) {
        F8 q = mul(bs[0], acc[0][c]);
        q = fma(bs[1], acc[1][c], q);
        q = fma(bs[2], acc[2][c], q);
        q = fma(bs[3], acc[3][c], q);
        store(out[c], q);
    }
}

}  // namespace

std::vector<std::uint32_t> cell_order(std::span<const Embedding> embeddings) {
    std::vector<std::uint32_t> order(embeddings.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = static_cast<std::uint32_t>(i);
    // outside_cell is the largest cell value, so outside points sort last.
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return embeddings[a].cell < embeddings[b].cell;
    });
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
    const std::vector<std::uint32_t> order = cell_order(embeddings);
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

Status deform_points(const CellGroupedEmbeddings& groups, std::span<const glm::vec3> control_points,
                     std::span<glm::vec3> out) {
    const LatticeDims& dims = groups.dims_;
    if (control_points.size() != dims.point_count()) {
        return invalid_argument(format("deform_points: %zu control points for a %ux%ux%u lattice",
                                       control_points.size(), dims.nx, dims.ny, dims.nz));
    }
    if (out.size() != groups.point_count_) {
        return invalid_argument(format("deform_points: output holds %zu points, groups have %zu",
                                       out.size(), groups.point_count_));
    }
    const float* points = &control_points.data()->x;
    const std::size_t lattice_row_j = 3 * std::size_t(dims.nx);
    const std::size_t lattice_row_k = lattice_row_j * dims.ny;
    alignas(32) float x[lanes], y[lanes], z[lanes];
    // A block across a periodic seam is not contiguous: its 64 points are gathered here once
    // per run, and evaluate8 reads them as a 4x4x4 grid of its own.
    float gathered[64 * 3];
    for (const CellGroupedEmbeddings::Run& run : groups.runs_) {
        const glm::uvec3 c = dims.cell_coords(run.cell);
        const float* block = points + 3 * dims.point_index(c.x, c.y, c.z);
        std::size_t row_j = lattice_row_j, row_k = lattice_row_k;
        if (dims.block_wraps(c)) {
            for (std::uint32_t n = 0; n < 4; ++n) {
                for (std::uint32_t m = 0; m < 4; ++m) {
                    for (std::uint32_t l = 0; l < 4; ++l) {
                        const glm::vec3& p = control_points[dims.block_point(c, l, m, n)];
                        float* to = gathered + 3 * (l + 4 * (m + 4 * n));
                        to[0] = p.x, to[1] = p.y, to[2] = p.z;
                    }
                }
            }
            block = gathered;
            row_j = 3 * 4;
            row_k = 3 * 16;
        }
        const std::uint32_t end = run.begin + run.count;
        for (std::uint32_t slot = run.begin; slot < end; slot += lanes) {
            evaluate8(block, row_j, row_k, load(&groups.s_[slot]), load(&groups.t_[slot]),
                      load(&groups.u_[slot]), x, y, z);
            const std::uint32_t valid = std::min(lanes, end - slot);
            for (std::uint32_t lane = 0; lane < valid; ++lane) {
                out[groups.targets_[slot + lane]] = glm::vec3(x[lane], y[lane], z[lane]);
            }
        }
    }
    for (std::size_t i = 0; i < groups.outside_points_.size(); ++i) {
        out[groups.outside_points_[i]] = groups.outside_rest_[i];
    }
    return {};
}

}  // namespace latticeskin::lattice
