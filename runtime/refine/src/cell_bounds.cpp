#include "cell_bounds.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace latticeskin::refine::detail {

namespace {

enum Stencil { xx, yy, zz, xy, xz, yz, stencil_count };

// Window of each stencil within a cell's 4x4x4 block: 2 along a second difference's axis,
// 3 along a mixed difference's axes, 4 elsewhere; separable, one axis at a time.
constexpr int window[stencil_count][3] = {{2, 4, 4}, {4, 2, 4}, {4, 4, 2},
                                          {3, 3, 4}, {3, 4, 3}, {4, 3, 3}};
// The rows of K each stencil's maximum adds to: xx to x, xy to x and y, and so on.
constexpr int row_of[stencil_count][2] = {{0, -1}, {1, -1}, {2, -1}, {0, 1}, {0, 2}, {1, 2}};

}  // namespace

template <class T>
void neighbourhood_max(const glm::uvec3& cells, std::span<const T> in, std::span<T> out,
                       std::span<T> scratch) {
    // Three passes, each a maximum over the cell and its two neighbours on one axis:
    // in -> scratch (x), scratch -> out (y), out -> scratch -> out (z). Along y and z whole
    // rows and layers are combined at once, contiguous and branch-free, so they vectorise.
    const std::size_t row = cells.x, layer = std::size_t(cells.x) * cells.y;
    for (std::size_t r = 0; r < std::size_t(cells.y) * cells.z; ++r) {
        const T* const from = in.data() + r * row;
        T* const to = scratch.data() + r * row;
        for (std::size_t i = 0; i < row; ++i) {
            T m = from[i];
            if (i > 0) m = std::max(m, from[i - 1]);
            if (i + 1 < row) m = std::max(m, from[i + 1]);
            to[i] = m;
        }
    }
    // Each of `blocks` blocks (`block` apart) holds `lines` lines of `length` contiguous
    // elements, `stride` apart; each line takes the maximum with its neighbouring lines.
    const auto combine = [](const T* from, T* to, std::size_t lines, std::size_t length,
                            std::size_t stride, std::size_t blocks, std::size_t block) {
        for (std::size_t b = 0; b < blocks; ++b) {
            for (std::size_t l = 0; l < lines; ++l) {
                const T* const centre = from + b * block + l * stride;
                T* const target = to + b * block + l * stride;
                const T* const before = l > 0 ? centre - stride : centre;
                const T* const after = l + 1 < lines ? centre + stride : centre;
                for (std::size_t i = 0; i < length; ++i)
                    target[i] = std::max(centre[i], std::max(before[i], after[i]));
            }
        }
    };
    combine(scratch.data(), out.data(), cells.y, row, row, cells.z, layer);
    std::copy(out.begin(), out.end(), scratch.begin());
    combine(scratch.data(), out.data(), cells.z, layer, layer, 1, 0);
}

template void neighbourhood_max<float>(const glm::uvec3&, std::span<const float>, std::span<float>,
                                       std::span<float>);
template void neighbourhood_max<std::uint8_t>(const glm::uvec3&, std::span<const std::uint8_t>,
                                              std::span<std::uint8_t>, std::span<std::uint8_t>);

CellBounds::CellBounds(const lattice::LatticeDims& largest)
    : largest_(largest),
      plane_(largest.point_count(), 0.0f),
      coordinates_(3 * largest.point_count(), 0.0f),
      rows_(3 * std::size_t(largest.cell_count()), 0.0f),
      k_(largest.cell_count(), 0.0f),
      k_near_(largest.cell_count(), 0.0f),
      scratch_(largest.cell_count(), 0.0f) {}

std::size_t CellBounds::bytes() const {
    return (plane_.capacity() + coordinates_.capacity() + rows_.capacity() + k_.capacity() +
            k_near_.capacity() + scratch_.capacity()) *
           sizeof(float);
}

namespace {

// plane[p] = max(plane[p], plane[p + stride], ..., plane[p + (width-1) stride]) for every p whose
// window stays in the array (the others are never read). In place, by doubling: each pass
// reads only entries ahead of the one it writes, and is elementwise over contiguous memory, so
// the compiler vectorises it.
void window_max(std::span<float> plane, std::size_t stride, int width) {
    for (int covered = 1; covered < width;) {
        const int step = std::min(covered, width - covered);
        const std::size_t offset = stride * std::size_t(step);
        if (plane.size() <= offset) return;
        float* const v = plane.data();
        const std::size_t n = plane.size() - offset;
        for (std::size_t p = 0; p < n; ++p)
            v[p] = std::max(v[p], v[p + offset]);
        covered += step;
    }
}

}  // namespace

// Inline so that compute_avx2_fma() can inline it: an out-of-line definition could be replaced
// at link time (-fPIC), which keeps the compiler from inlining it.
inline void CellBounds::compute(const lattice::LatticeDims& dims,
                                std::span<const glm::vec3> points) {
    const std::size_t count = dims.point_count();
    const std::uint32_t cells = dims.cell_count();
    const std::size_t sj = dims.nx, sk = std::size_t(dims.nx) * dims.ny;
    // Coordinates as three planes, then each stencil as one flat loop over the points (which
    // the compiler vectorises). A stencil at a point where it leaves the grid wraps into the
    // next row or layer; no cell's window reads such a point (a cell based at (ci,cj,ck) reads
    // a second difference along x only at ci and ci+1 <= nx-3, a mixed one at ci..ci+2 <=
    // nx-2), so those values do not matter.
    float* const coordinate[3] = {coordinates_.data(), coordinates_.data() + count,
                                  coordinates_.data() + 2 * count};
    for (std::size_t p = 0; p < count; ++p) {
        for (int a = 0; a < 3; ++a)
            coordinate[a][p] = points[p][a];
    }
    std::fill_n(rows_.begin(), 3 * std::size_t(cells), 0.0f);
    const glm::uvec3 cell_dims = dims.cells();
    float* const row_plane[3] = {rows_.data(), rows_.data() + cells,
                                 rows_.data() + 2 * std::size_t(cells)};
    // Second differences c[p+2a] - 2c[p+a] + c[p]; mixed ones c[p+a+b] - c[p+a] - c[p+b] + c[p].
    const std::size_t steps[stencil_count][2] = {{1, 0},  {sj, 0}, {sk, 0},
                                                 {1, sj}, {1, sk}, {sj, sk}};
    const std::span<float> plane = std::span<float>(plane_).first(count);
    float* const out = plane.data();
    for (int st = 0; st < stencil_count; ++st) {
        const std::size_t a = steps[st][0], b = steps[st][1];
        const std::size_t reach = b == 0 ? 2 * a : a + b;
        const std::size_t n = count > reach ? count - reach : 0;
        // Each stencil is a sum of shifted planes; the shifts as pointers keep every access a
        // plain unit-stride read, which the vectoriser needs.
        const std::size_t shift[4] = {0, a, b == 0 ? 2 * a : b, b == 0 ? 0 : a + b};
        const float weight[4] = {1.0f, -2.0f, 1.0f, 0.0f};
        const float mixed[4] = {1.0f, -1.0f, -1.0f, 1.0f};
        const float* const w = b == 0 ? weight : mixed;
        for (int axis = 0; axis < 3; ++axis) {
            const float* __restrict const c0 = coordinate[axis] + shift[0];
            const float* __restrict const c1 = coordinate[axis] + shift[1];
            const float* __restrict const c2 = coordinate[axis] + shift[2];
            const float* __restrict const c3 = coordinate[axis] + shift[3];
            const float w0 = w[0], w1 = w[1], w2 = w[2], w3 = w[3];
            if (axis == 0) {
                for (std::size_t p = 0; p < n; ++p) {
                    const float d = w0 * c0[p] + w1 * c1[p] + w2 * c2[p] + w3 * c3[p];
                    out[p] = d * d;
                }
            } else {
                for (std::size_t p = 0; p < n; ++p) {
                    const float d = w0 * c0[p] + w1 * c1[p] + w2 * c2[p] + w3 * c3[p];
                    out[p] += d * d;
                }
            }
        }
        for (std::size_t p = n; p < count; ++p)
            out[p] = 0.0f;
        window_max(plane, 1, window[st][0]);
        window_max(plane, sj, window[st][1]);
        window_max(plane, sk, window[st][2]);
        // The maximum a cell's window holds sits at the cell's base point: a row of cells
        // along x reads a contiguous run of points, and adds to one or two row planes.
        for (std::uint32_t ck = 0; ck < cell_dims.z; ++ck) {
            for (std::uint32_t cj = 0; cj < cell_dims.y; ++cj) {
                const float* __restrict const from = out + dims.point_index(0, cj, ck);
                const std::size_t first = cell_dims.x * (cj + std::size_t(cell_dims.y) * ck);
                for (const int row : row_of[st]) {
                    if (row < 0) continue;
                    float* __restrict const to = row_plane[row] + first;
                    for (std::uint32_t ci = 0; ci < cell_dims.x; ++ci)
                        to[ci] += std::sqrt(from[ci]);
                }
            }
        }
    }
    for (std::uint32_t c = 0; c < cells; ++c)
        k_[c] = std::max({row_plane[0][c], row_plane[1][c], row_plane[2][c]});
    neighbourhood_max<float>(dims.cells(), std::span<const float>(k_).first(cells),
                             std::span<float>(k_near_).first(cells),
                             std::span<float>(scratch_).first(cells));
    k_global_ = cells == 0 ? 0.0f : *std::max_element(k_.begin(), k_.begin() + cells);
}

#if LATTICESKIN_X86_KERNELS
// compute() compiled for AVX2+FMA: its stencil and window loops vectorise eight wide.
LATTICESKIN_AVX2_FMA_CLONE void CellBounds::compute_avx2_fma(const lattice::LatticeDims& dims,
                                                             std::span<const glm::vec3> points) {
    compute(dims, points);
}
#endif

void CellBounds::update(const lattice::LatticeDims& dims, std::span<const glm::vec3> points) {
#if LATTICESKIN_X86_KERNELS
    if (kernel_variant() == KernelVariant::avx2_fma) {
        compute_avx2_fma(dims, points);
        return;
    }
#endif
    compute(dims, points);
}

}  // namespace latticeskin::refine::detail
