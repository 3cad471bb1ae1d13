// The kernel of deform_points: Eq. 1 for runs of cell-grouped points, eight at a time. Written
// once, compiled twice: deform.cpp includes it in namespace portable (the build's target) and
// in namespace avx2_fma between LATTICESKIN_BEGIN_AVX2_FMA and LATTICESKIN_END_AVX2_FMA, with
// LATTICESKIN_DEFORM_AVX2_FMA saying which. No include guard: it is meant to be included twice.
// It includes nothing itself (headers included inside the AVX2 region would be compiled for it).

// Eight floats, one per point of a group: eight-wide AVX intrinsics, or a GCC/Clang vector that
// the compiler maps onto what the target has (two SSE or NEON registers). Operands by
// reference: a 32-byte vector passed by value has a different ABI with and without AVX.
#if LATTICESKIN_DEFORM_AVX2_FMA
struct F8 {
    __m256 v;
};
inline F8 load(const float* p) {
    return {_mm256_loadu_ps(p)};
}
inline F8 splat(float x) {
    return {_mm256_set1_ps(x)};
}
inline F8 mul(const F8& a, const F8& b) {
    return {_mm256_mul_ps(a.v, b.v)};
}
inline F8 sub(const F8& a, const F8& b) {
    return {_mm256_sub_ps(a.v, b.v)};
}
inline F8 fma(const F8& a, const F8& b, const F8& c) {
    return {_mm256_fmadd_ps(a.v, b.v, c.v)};
}
inline void store(float* p, const F8& a) {
    _mm256_storeu_ps(p, a.v);
}
#else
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
inline F8 mul(const F8& a, const F8& b) {
    return {a.v * b.v};
}
inline F8 sub(const F8& a, const F8& b) {
    return {a.v - b.v};
}
inline F8 fma(const F8& a, const F8& b, const F8& c) {
    return {a.v * b.v + c.v};
}
inline void store(float* p, const F8& a) {
    std::memcpy(p, &a.v, sizeof a.v);
}
#endif

// The uniform cubic B-spline basis (bspline.h) for eight parameters.
inline void basis(const F8& s, F8 b[4]) {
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
inline void evaluate8(const float* block, std::size_t row_j, std::size_t row_k, const F8& s,
                      const F8& t, const F8& u, float* x, float* y, float* z) {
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

// Eq. 1 for every run of cell-grouped points (CellGroupedEmbeddings' arrays; Runs is its
// private run list).
template <class Runs>
inline void deform_runs(const LatticeDims& dims, const Runs& runs, const float* s, const float* t,
                        const float* u, const std::uint32_t* targets,
                        std::span<const glm::vec3> control_points, std::span<glm::vec3> out) {
    const float* points = &control_points.data()->x;
    const std::size_t lattice_row_j = 3 * std::size_t(dims.nx);
    const std::size_t lattice_row_k = lattice_row_j * dims.ny;
    alignas(32) float x[lanes], y[lanes], z[lanes];
    // A block across a periodic seam is not contiguous: its 64 points are gathered here once
    // per run, and evaluate8 reads them as a 4x4x4 grid of its own.
    float gathered[64 * 3];
    for (const auto& run : runs) {
        const glm::uvec3 c = dims.cell_coords(run.cell);
        const float* block = points + 3 * dims.cell_base_point(run.cell);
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
            evaluate8(block, row_j, row_k, load(s + slot), load(t + slot), load(u + slot), x, y, z);
            const std::uint32_t valid = std::min(lanes, end - slot);
            for (std::uint32_t lane = 0; lane < valid; ++lane)
                out[targets[slot + lane]] = glm::vec3(x[lane], y[lane], z[lane]);
        }
    }
}
