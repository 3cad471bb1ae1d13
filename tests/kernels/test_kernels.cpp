// The dispatched kernels (latticeskin/common/cpu.h) against their definitions computed here in
// double: Eq. 1 as the triple sum over a cell's 64 control points (FfdDeformJob,
// evaluate_ffd and its Jacobian), linear blend skinning (SkinningJob) and control-point
// skinning (skin_control_points). ctest runs this program twice, with the variant this CPU gets
// and with LATTICESKIN_KERNELS=portable; scripts/test --portable runs it under an emulated CPU
// without AVX2 (and on aarch64), where LATTICESKIN_EXPECT_KERNELS pins the variant it must see.
#include <doctest/doctest.h>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include <latticeskin/anim/skinning.h>
#include <latticeskin/anim/transform.h>
#include <latticeskin/common/cpu.h>
#include <latticeskin/control/skeletal.h>
#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/evaluate.h>

using namespace latticeskin;

namespace {

// What CPUID and XGETBV say, read here without the compiler's helpers: AVX2, FMA, and the OS
// saving the SSE and AVX state.
bool cpuid_has_avx2_fma() {
#if defined(__x86_64__) || defined(__i386__)
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
    const bool fma = (c & (1u << 12)) != 0;
    const bool osxsave = (c & (1u << 27)) != 0;
    if (!fma || !osxsave) return false;
    unsigned xcr0 = 0, xcr0_high = 0;
    __asm__ volatile("xgetbv" : "=a"(xcr0), "=d"(xcr0_high) : "c"(0));
    if ((xcr0 & 6u) != 6u) return false;
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
    return (b & (1u << 5)) != 0;
#else
    return false;
#endif
}

// The uniform cubic B-spline basis and its derivative, from their definition.
void basis(double s, double b[4], double db[4]) {
    const double r = 1.0 - s;
    b[0] = r * r * r / 6.0;
    b[1] = (3.0 * s * s * s - 6.0 * s * s + 4.0) / 6.0;
    b[2] = (-3.0 * s * s * s + 3.0 * s * s + 3.0 * s + 1.0) / 6.0;
    b[3] = s * s * s / 6.0;
    db[0] = -0.5 * r * r;
    db[1] = 1.5 * s * s - 2.0 * s;
    db[2] = -1.5 * s * s + s + 0.5;
    db[3] = 0.5 * s * s;
}

// Eq. 1 and its Jacobian (columns d/ds, d/dt, d/du) as the triple sum.
glm::dvec3 eq1(const lattice::LatticeDims& dims, const std::vector<glm::vec3>& points,
               const lattice::Embedding& e, glm::dmat3* jacobian = nullptr) {
    double bs[4], bt[4], bu[4], ds[4], dt[4], du[4];
    basis(e.stu.x, bs, ds);
    basis(e.stu.y, bt, dt);
    basis(e.stu.z, bu, du);
    const glm::uvec3 c = dims.cell_coords(e.cell);
    glm::dvec3 q(0.0), qs(0.0), qt(0.0), qu(0.0);
    for (int n = 0; n < 4; ++n) {
        for (int m = 0; m < 4; ++m) {
            for (int l = 0; l < 4; ++l) {
                const glm::dvec3 p(points[dims.point_index(c.x + l, c.y + m, c.z + n)]);
                q += bs[l] * bt[m] * bu[n] * p;
                qs += ds[l] * bt[m] * bu[n] * p;
                qt += bs[l] * dt[m] * bu[n] * p;
                qu += bs[l] * bt[m] * du[n] * p;
            }
        }
    }
    if (jacobian != nullptr) *jacobian = glm::dmat3(qs, qt, qu);
    return q;
}

struct RandomLattice {
    lattice::LatticeDims dims{7, 6, 5};
    std::vector<glm::vec3> points;
};

// A grid of spacing 1 with every control point moved by up to 0.4, so no two cells agree.
RandomLattice random_lattice(std::mt19937& random) {
    std::uniform_real_distribution<float> jitter(-0.4f, 0.4f);
    RandomLattice out;
    for (std::uint32_t k = 0; k < out.dims.nz; ++k) {
        for (std::uint32_t j = 0; j < out.dims.ny; ++j) {
            for (std::uint32_t i = 0; i < out.dims.nx; ++i) {
                out.points.push_back(glm::vec3(float(i), float(j), float(k)) +
                                     glm::vec3(jitter(random), jitter(random), jitter(random)));
            }
        }
    }
    return out;
}

}  // namespace

TEST_CASE("the kernels run the variant this CPU supports, or portable when asked") {
    const char* forced = std::getenv("LATTICESKIN_KERNELS");
    const bool portable_asked = forced != nullptr && std::strcmp(forced, "portable") == 0;
    const KernelVariant expected =
        !portable_asked && LATTICESKIN_X86_KERNELS && cpuid_has_avx2_fma()
            ? KernelVariant::avx2_fma
            : KernelVariant::portable;
    MESSAGE("kernel variant: " << std::string(to_string(kernel_variant())));
    CHECK(kernel_variant() == expected);
    if (const char* pinned = std::getenv("LATTICESKIN_EXPECT_KERNELS"))
        CHECK(std::string(to_string(kernel_variant())) == pinned);
    CHECK(std::string(to_string(KernelVariant::portable)) == "portable");
    CHECK(std::string(to_string(KernelVariant::avx2_fma)) == "avx2_fma");
}

TEST_CASE("FfdDeformJob is Eq. 1 in every cell, for runs of every length, outside points at rest") {
    std::mt19937 random(15);
    const RandomLattice grid = random_lattice(random);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    // Cell c holds c % 11 points (0 to 10: empty runs, partial and full groups of 8, runs
    // longer than one group), shuffled, with every seventh point outside.
    std::vector<lattice::Embedding> embeddings;
    for (std::uint32_t cell = 0; cell < grid.dims.cell_count(); ++cell) {
        for (std::uint32_t p = 0; p < cell % 11; ++p)
            embeddings.push_back({cell, {unit(random), unit(random), unit(random)}});
    }
    for (std::size_t i = 0; i < embeddings.size(); i += 7)
        embeddings[i].cell = lattice::outside_cell;
    std::shuffle(embeddings.begin(), embeddings.end(), random);
    std::vector<glm::vec3> rest(embeddings.size());
    for (std::size_t i = 0; i < rest.size(); ++i)
        rest[i] = glm::vec3(float(i), -1.0f, 2.0f);
    Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(grid.dims, embeddings, rest);
    REQUIRE(groups.ok());
    std::vector<glm::vec3> out(embeddings.size(), glm::vec3(NAN));
    REQUIRE(lattice::FfdDeformJob{&*groups, grid.points, out}.run());
    double worst = 0.0;
    for (std::size_t i = 0; i < embeddings.size(); ++i) {
        if (!embeddings[i].inside()) {
            CHECK(out[i] == rest[i]);
            continue;
        }
        worst = std::max(
            worst, glm::length(glm::dvec3(out[i]) - eq1(grid.dims, grid.points, embeddings[i])));
    }
    CHECK(worst < 2e-5);  // float rounding of coordinates up to ~7
}

TEST_CASE("evaluate_ffd and its Jacobian are Eq. 1 and its derivative, in float and double") {
    std::mt19937 random(16);
    const RandomLattice grid = random_lattice(random);
    std::vector<glm::dvec3> points_d(grid.points.begin(), grid.points.end());
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    double worst_f = 0.0, worst_d = 0.0, worst_jf = 0.0, worst_jd = 0.0;
    for (int i = 0; i < 2000; ++i) {
        const lattice::Embedding e{std::uint32_t(random() % grid.dims.cell_count()),
                                   {unit(random), unit(random), unit(random)}};
        const lattice::EmbeddingD ed{e.cell, glm::dvec3(e.stu)};
        glm::dmat3 expected_jacobian;
        const glm::dvec3 expected = eq1(grid.dims, grid.points, e, &expected_jacobian);
        worst_f = std::max(
            worst_f,
            glm::length(glm::dvec3(lattice::evaluate_ffd(grid.dims, grid.points, e)) - expected));
        worst_d = std::max(worst_d,
                           glm::length(lattice::evaluate_ffd(grid.dims, points_d, ed) - expected));
        glm::mat3 jf;
        glm::dmat3 jd;
        const glm::vec3 qf = lattice::evaluate_ffd_jacobian(grid.dims, grid.points, e, jf);
        const glm::dvec3 qd = lattice::evaluate_ffd_jacobian(grid.dims, points_d, ed, jd);
        worst_f = std::max(worst_f, glm::length(glm::dvec3(qf) - expected));
        worst_d = std::max(worst_d, glm::length(qd - expected));
        for (int c = 0; c < 3; ++c) {
            worst_jf = std::max(worst_jf, glm::length(glm::dvec3(jf[c]) - expected_jacobian[c]));
            worst_jd = std::max(worst_jd, glm::length(jd[c] - expected_jacobian[c]));
        }
    }
    CHECK(worst_f < 2e-5);
    CHECK(worst_d < 1e-12);
    CHECK(worst_jf < 2e-5);
    CHECK(worst_jd < 1e-12);
}

TEST_CASE(
    "SkinningJob::run is linear blend skinning for 1 to 6 influences, with and without normals") {
    std::mt19937 random(17);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    std::vector<glm::mat4> matrices(9);
    for (glm::mat4& m : matrices) {
        anim::Transform t;
        t.translation = {unit(random), unit(random), unit(random)};
        t.rotation =
            glm::normalize(glm::quat(unit(random), unit(random), unit(random), unit(random)));
        t.scale = glm::vec3(1.0f) + 0.3f * glm::vec3(unit(random), unit(random), unit(random));
        m = anim::to_matrix(t);
    }
    for (std::uint32_t k = 1; k <= 6; ++k) {
        for (const bool with_normals : {false, true}) {
            const std::size_t n = 37;  // whole groups of 4 and a tail of 1
            std::vector<glm::vec3> positions(n), normals(n), out(n), out_normals(n);
            std::vector<std::uint16_t> joints(n * k);
            std::vector<float> weights(n * k);
            for (std::size_t v = 0; v < n; ++v) {
                positions[v] = {unit(random), unit(random), unit(random)};
                normals[v] = glm::normalize(glm::vec3(unit(random), unit(random), 1.5f));
                for (std::uint32_t i = 0; i < k; ++i) {
                    joints[v * k + i] = std::uint16_t(random() % matrices.size());
                    weights[v * k + i] = 0.1f + std::abs(unit(random));  // sums need not be 1
                }
            }
            anim::SkinningJob job;
            job.skinning_matrices = matrices;
            job.influences_per_vertex = k;
            job.joints = joints;
            job.weights = weights;
            job.positions = positions;
            job.out_positions = out;
            if (with_normals) {
                job.normals = normals;
                job.out_normals = out_normals;
            }
            REQUIRE(job.validate().ok());
            job.run();
            double worst = 0.0, worst_normal = 0.0;
            for (std::size_t v = 0; v < n; ++v) {
                glm::dmat4 blended(0.0);
                for (std::uint32_t i = 0; i < k; ++i)
                    blended += double(weights[v * k + i]) * glm::dmat4(matrices[joints[v * k + i]]);
                const glm::dvec3 p(blended * glm::dvec4(glm::dvec3(positions[v]), 1.0));
                worst = std::max(worst, glm::length(glm::dvec3(out[v]) - p));
                if (!with_normals) continue;
                const glm::dvec3 q =
                    glm::normalize(glm::dvec3(blended * glm::dvec4(glm::dvec3(normals[v]), 0.0)));
                worst_normal = std::max(worst_normal, glm::length(glm::dvec3(out_normals[v]) - q));
            }
            INFO("influences " << k << (with_normals ? ", normals" : ""));
            CHECK(worst < 1e-5);
            CHECK(worst_normal < 1e-5);
        }
    }
}

TEST_CASE("skin_control_points sums matrix x coefficient over 1 to 9 bones per point") {
    std::mt19937 random(18);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    std::vector<glm::mat4> matrices(13);
    for (glm::mat4& m : matrices) {
        for (int c = 0; c < 4; ++c)
            m[c] = glm::vec4(unit(random), unit(random), unit(random), c == 3 ? 1.0f : 0.0f);
    }
    for (std::uint32_t bones = 1; bones <= 9; ++bones) {
        control::SkeletalLatticeWeights weights;
        weights.dims = {4, 5, 4};
        weights.joint_count = std::uint32_t(matrices.size());
        weights.bones_per_point = bones;
        for (std::size_t i = 0; i < weights.point_count() * bones; ++i) {
            weights.joints.push_back(std::uint32_t(random() % matrices.size()));
            weights.coefficients.push_back(
                {unit(random), unit(random), unit(random), 0.5f * (unit(random) + 1.0f)});
        }
        REQUIRE(weights.validate().ok());
        std::vector<glm::vec3> out(weights.point_count());
        REQUIRE(control::ControlPointSkinningJob{&weights, matrices, out}.run());
        double worst = 0.0;
        for (std::size_t p = 0; p < out.size(); ++p) {
            glm::dvec4 sum(0.0);
            for (std::uint32_t k = 0; k < bones; ++k) {
                const std::size_t slot = p * bones + k;
                sum += glm::dmat4(matrices[weights.joints[slot]]) *
                       glm::dvec4(weights.coefficients[slot]);
            }
            worst = std::max(worst, glm::length(glm::dvec3(out[p]) - glm::dvec3(sum)));
        }
        INFO("bones per point " << bones);
        CHECK(worst < 1e-5);
    }
}
