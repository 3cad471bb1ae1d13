// The per-cell bounds behind the per-frame skipping (runtime/refine/src/cell_bounds.h, an
// internal header): the separable window maxima against a brute-force scan of every cell's
// 4x4x4 block and neighbourhood, zero for an affine image of the grid.
#include <algorithm>
#include <cmath>
#include <random>
#include <span>

#include <doctest/doctest.h>

#include <glm/geometric.hpp>

#include "cell_bounds.h"
#include "latticeskin/lattice/evaluate.h"

using namespace latticeskin;
using latticeskin::refine::detail::CellBounds;
using latticeskin::refine::detail::neighbourhood_max;

namespace {

std::vector<glm::vec3> random_points(const lattice::LatticeDims& dims, std::mt19937& rng) {
    std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
    std::vector<glm::vec3> points(dims.point_count());
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            for (std::uint32_t i = 0; i < dims.nx; ++i) {
                points[dims.point_index(i, j, k)] =
                    glm::vec3(i, j, k) + glm::vec3(jitter(rng), jitter(rng), jitter(rng));
            }
        }
    }
    return points;
}

// K of one cell by the definition: the largest norm of each second and mixed difference inside
// the cell's block, then the largest row sum.
float brute_force_k(const lattice::LatticeDims& dims, std::span<const glm::vec3> p,
                    std::uint32_t cell) {
    const glm::uvec3 base = dims.cell_coords(cell);
    const auto at = [&](glm::uvec3 q) { return p[dims.point_index(q.x, q.y, q.z)]; };
    float m[3][3] = {};
    for (std::uint32_t k = 0; k < 4; ++k) {
        for (std::uint32_t j = 0; j < 4; ++j) {
            for (std::uint32_t i = 0; i < 4; ++i) {
                const glm::uvec3 q = base + glm::uvec3(i, j, k);
                for (int a = 0; a < 3; ++a) {
                    glm::uvec3 ea(0), qa = q;
                    ea[a] = 1;
                    qa[a] += 2;
                    if (q[a] - base[a] + 2 < 4) {
                        m[a][a] =
                            std::max(m[a][a], glm::length(at(qa) - 2.0f * at(q + ea) + at(q)));
                    }
                    for (int b = a + 1; b < 3; ++b) {
                        glm::uvec3 eb(0);
                        eb[b] = 1;
                        if (q[a] - base[a] + 1 < 4 && q[b] - base[b] + 1 < 4) {
                            const float d =
                                glm::length(at(q + ea + eb) - at(q + ea) - at(q + eb) + at(q));
                            m[a][b] = m[b][a] = std::max(m[a][b], d);
                        }
                    }
                }
            }
        }
    }
    float k = 0.0f;
    for (int a = 0; a < 3; ++a)
        k = std::max(k, m[a][0] + m[a][1] + m[a][2]);
    return k;
}

// A triangle of corners stu in one cell: its criterion (Eq. 1 at the mean against the mean of
// the deformed corners) and its spread sum |stu_k - mean|^2.
struct TriangleInCell {
    float criterion = 0.0f;
    float spread = 0.0f;
};
TriangleInCell triangle_in_cell(const lattice::LatticeDims& dims, std::span<const glm::vec3> points,
                                std::uint32_t cell, const glm::vec3 (&stu)[3]) {
    const glm::vec3 mean = (stu[0] + stu[1] + stu[2]) / 3.0f;
    glm::vec3 deformed_mean(0.0f);
    TriangleInCell t;
    for (const glm::vec3& q : stu) {
        deformed_mean += lattice::evaluate_ffd(dims, points, {cell, q}) / 3.0f;
        t.spread += glm::dot(q - mean, q - mean);
    }
    t.criterion = glm::length(lattice::evaluate_ffd(dims, points, {cell, mean}) - deformed_mean);
    return t;
}

}  // namespace

TEST_CASE("cell bounds: neighbourhood maxima match a brute-force scan") {
    std::mt19937 rng(7);
    for (const glm::uvec3 cells :
         {glm::uvec3(1, 1, 1), glm::uvec3(5, 4, 3), glm::uvec3(2, 1, 6), glm::uvec3(7, 7, 1)}) {
        const std::size_t n = std::size_t(cells.x) * cells.y * cells.z;
        std::vector<float> in(n), out(n), scratch(n);
        std::vector<std::uint8_t> flags(n), flags_out(n), flags_scratch(n);
        std::uniform_real_distribution<float> value(0.0f, 1.0f);
        for (std::size_t c = 0; c < n; ++c) {
            in[c] = value(rng);
            flags[c] = value(rng) < 0.1f;
        }
        neighbourhood_max<float>(cells, in, out, scratch);
        neighbourhood_max<std::uint8_t>(cells, flags, flags_out, flags_scratch);
        for (std::uint32_t k = 0; k < cells.z; ++k) {
            for (std::uint32_t j = 0; j < cells.y; ++j) {
                for (std::uint32_t i = 0; i < cells.x; ++i) {
                    float expected = 0.0f;
                    std::uint8_t expected_flag = 0;
                    for (int dk = -1; dk <= 1; ++dk) {
                        for (int dj = -1; dj <= 1; ++dj) {
                            for (int di = -1; di <= 1; ++di) {
                                const glm::ivec3 q = glm::ivec3(i + di, j + dj, k + dk);
                                if (glm::any(glm::lessThan(q, glm::ivec3(0))) ||
                                    glm::any(glm::greaterThanEqual(q, glm::ivec3(cells))))
                                    continue;
                                const std::size_t c = q.x + cells.x * (q.y + cells.y * q.z);
                                expected = std::max(expected, in[c]);
                                expected_flag = std::max(expected_flag, flags[c]);
                            }
                        }
                    }
                    const std::size_t c = i + cells.x * (j + cells.y * k);
                    REQUIRE(out[c] == expected);
                    REQUIRE(flags_out[c] == expected_flag);
                }
            }
        }
    }
}

TEST_CASE("cell bounds: K per neighbourhood matches its definition, and is zero when affine") {
    std::mt19937 rng(11);
    for (const lattice::LatticeDims dims :
         {lattice::LatticeDims{4, 4, 4}, lattice::LatticeDims{7, 5, 6},
          lattice::LatticeDims{4, 9, 5}}) {
        const std::vector<glm::vec3> points = random_points(dims, rng);
        CellBounds bounds(dims);
        bounds.update(points);
        float global = 0.0f;
        for (std::uint32_t c = 0; c < dims.cell_count(); ++c) {
            const glm::ivec3 at(dims.cell_coords(c));
            float expected = 0.0f;
            for (std::uint32_t n = 0; n < dims.cell_count(); ++n) {
                const glm::ivec3 other(dims.cell_coords(n));
                if (glm::any(glm::greaterThan(glm::abs(other - at), glm::ivec3(1)))) continue;
                expected = std::max(expected, brute_force_k(dims, points, n));
            }
            global = std::max(global, brute_force_k(dims, points, c));
            REQUIRE(bounds.neighbourhood(c) == doctest::Approx(expected).epsilon(1e-5));
        }
        CHECK(bounds.global() == doctest::Approx(global).epsilon(1e-5));

        // An affine image of the grid: every difference vanishes (up to rounding).
        std::vector<glm::vec3> affine(points.size());
        for (std::uint32_t k = 0; k < dims.nz; ++k) {
            for (std::uint32_t j = 0; j < dims.ny; ++j) {
                for (std::uint32_t i = 0; i < dims.nx; ++i) {
                    const glm::vec3 q(i, j, k);
                    affine[dims.point_index(i, j, k)] =
                        glm::vec3(2.0f * q.x + 0.5f * q.y, q.y - q.z, 3.0f * q.z + q.x) +
                        glm::vec3(1, 2, 3);
                }
            }
        }
        bounds.update(affine);
        CHECK(bounds.global() < 1e-4f);
        // And the planes left by the previous update do not leak into this one.
        bounds.update(points);
        CHECK(bounds.global() == doctest::Approx(global).epsilon(1e-5));
    }
}

TEST_CASE("cell bounds: a triangle inside a cell has a criterion of at most its cell's K S / 6") {
    // The bound behind the refinement's skipping, checked against Eq. 1 itself: the distance
    // between the deformed centroid and the mean of the deformed corners, for triangles whose
    // corners (and so whose centroid) lie in one cell, of any size and shape.
    std::mt19937 rng(5);
    const lattice::LatticeDims dims{6, 5, 7};
    std::vector<glm::vec3> points = random_points(dims, rng);
    // A strong bend as well, so that the cells' K differ.
    for (glm::vec3& p : points)
        p += glm::vec3(0.2f * p.y * p.y, 0.0f, 0.1f * p.x * p.z);
    CellBounds bounds(dims);
    bounds.update(points);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::uniform_int_distribution<std::uint32_t> any_cell(0, dims.cell_count() - 1);
    double closest = 0.0;  // the largest criterion over its bound
    for (int trial = 0; trial < 4000; ++trial) {
        const std::uint32_t cell = any_cell(rng);
        const float size = trial % 2 == 0 ? 1.0f : 0.1f;  // whole-cell and small triangles
        glm::vec3 stu[3];
        for (glm::vec3& q : stu) {
            const glm::vec3 corner(unit(rng), unit(rng), unit(rng));
            q = size * corner + (1.0f - size) * glm::vec3(0.5f);
        }
        const TriangleInCell t = triangle_in_cell(dims, points, cell, stu);
        const float bound = bounds.cell(cell) * t.spread / 6.0f;
        REQUIRE(t.criterion <= bound * (1.0f + 1e-4f) + 1e-6f);
        REQUIRE(bounds.cell(cell) <= bounds.neighbourhood(cell));
        closest = std::max(closest, double(t.criterion) / double(bound));
    }
    MESSAGE("largest criterion over its cell bound: " << closest);

    // The bound is tight: on a lattice bent by x + a x^2 (which Eq. 1 reproduces up to a
    // constant), corners spread along x alone reach it exactly.
    const float a = 0.05f;
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            for (std::uint32_t i = 0; i < dims.nx; ++i)
                points[dims.point_index(i, j, k)] = glm::vec3(i + a * float(i * i), j, k);
        }
    }
    bounds.update(points);
    for (std::uint32_t cell = 0; cell < dims.cell_count(); ++cell) {
        CAPTURE(cell);
        REQUIRE(bounds.cell(cell) == doctest::Approx(2.0f * a).epsilon(1e-4));
        const glm::vec3 stu[3] = {{0.1f, 0.5f, 0.5f}, {0.9f, 0.5f, 0.5f}, {0.7f, 0.5f, 0.5f}};
        const TriangleInCell t = triangle_in_cell(dims, points, cell, stu);
        CHECK(t.criterion == doctest::Approx(bounds.cell(cell) * t.spread / 6.0f).epsilon(1e-3));
    }
}
