#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/anim/skinning.h>
#include <latticeskin/anim/transform.h>

using namespace latticeskin::anim;

namespace {

struct RandomSkin {
    std::vector<glm::mat4> matrices;
    std::vector<glm::vec3> positions, normals;
    std::vector<std::uint16_t> joints;
    std::vector<float> weights;

    RandomSkin(std::size_t vertices, std::uint32_t influences, std::uint32_t joint_count,
               unsigned seed) {
        std::mt19937 random(seed);
        std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
        for (std::uint32_t j = 0; j < joint_count; ++j) {
            Transform transform;
            transform.translation = {unit(random), unit(random), unit(random)};
            transform.rotation =
                glm::normalize(glm::quat(unit(random), unit(random), unit(random), unit(random)));
            transform.scale = glm::vec3(1.0f + 0.2f * unit(random));
            matrices.push_back(to_matrix(transform));
        }
        for (std::size_t v = 0; v < vertices; ++v) {
            positions.emplace_back(unit(random), unit(random), unit(random));
            normals.push_back(glm::normalize(glm::vec3(unit(random), unit(random), 2.0f)));
            float sum = 0.0f;
            for (std::uint32_t k = 0; k < influences; ++k) {
                joints.push_back(std::uint16_t(random() % joint_count));
                weights.push_back(0.01f + std::abs(unit(random)));
                sum += weights.back();
            }
            for (std::uint32_t k = 0; k < influences; ++k)
                weights[weights.size() - 1 - k] /= sum;
        }
    }

    SkinningJob job(std::uint32_t influences, std::vector<glm::vec3>& out_positions,
                    std::vector<glm::vec3>* out_normals) {
        SkinningJob job;
        job.skinning_matrices = matrices;
        job.influences_per_vertex = influences;
        job.joints = joints;
        job.weights = weights;
        job.positions = positions;
        out_positions.assign(positions.size(), glm::vec3(0.0f));
        job.out_positions = out_positions;
        if (out_normals != nullptr) {
            job.normals = normals;
            out_normals->assign(normals.size(), glm::vec3(0.0f));
            job.out_normals = *out_normals;
        }
        return job;
    }
};

float max_distance(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
    float worst = 0.0f;
    for (std::size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, glm::length(a[i] - b[i]));
    return worst;
}

}  // namespace

TEST_CASE("linear blend skinning of one vertex between two joints, in closed form") {
    const glm::mat4 matrices[] = {glm::mat4(1.0f),
                                  glm::translate(glm::mat4(1.0f), glm::vec3(2, 0, 0))};
    const std::uint16_t joints[] = {0, 1};
    const float weights[] = {0.5f, 0.5f};
    const glm::vec3 positions[] = {{1, 2, 3}};
    glm::vec3 out[1];
    SkinningJob job;
    job.skinning_matrices = matrices;
    job.influences_per_vertex = 2;
    job.joints = joints;
    job.weights = weights;
    job.positions = positions;
    job.out_positions = out;
    REQUIRE(job.validate().ok());
    job.run();
    CHECK(out[0] == glm::vec3(2, 2, 3));
    job.run_portable();
    CHECK(out[0] == glm::vec3(2, 2, 3));
}

TEST_CASE("the SIMD skinning path equals the portable one for 1 to 9 influences, with normals") {
    for (std::uint32_t influences = 1; influences <= 9; ++influences) {
        // 4k + 3 vertices: every block of four and the leftover path.
        RandomSkin skin(103, influences, 17, influences);
        std::vector<glm::vec3> simd_positions, simd_normals, portable_positions, portable_normals;
        SkinningJob simd = skin.job(influences, simd_positions, &simd_normals);
        SkinningJob portable = skin.job(influences, portable_positions, &portable_normals);
        REQUIRE(simd.validate().ok());
        simd.run();
        portable.run_portable();
        CHECK(max_distance(simd_positions, portable_positions) < 1e-5f);
        CHECK(max_distance(simd_normals, portable_normals) < 1e-5f);
        for (const glm::vec3& n : simd_normals)
            CHECK(std::abs(glm::length(n) - 1.0f) < 1e-5f);

        std::vector<glm::vec3> positions_only;
        SkinningJob without_normals = skin.job(influences, positions_only, nullptr);
        without_normals.run();
        CHECK(max_distance(positions_only, portable_positions) < 1e-5f);
    }
}

TEST_CASE("skinning in place gives the same result") {
    RandomSkin skin(50, 4, 8, 3);
    std::vector<glm::vec3> expected;
    SkinningJob job = skin.job(4, expected, nullptr);
    job.run_portable();
    std::vector<glm::vec3> in_place = skin.positions;
    job.positions = in_place;
    job.out_positions = in_place;
    job.run();
    CHECK(max_distance(in_place, expected) < 1e-5f);
}

TEST_CASE("SkinningJob::validate names what is wrong") {
    RandomSkin skin(4, 2, 3, 1);
    std::vector<glm::vec3> out;
    SkinningJob job = skin.job(2, out, nullptr);
    skin.joints[5] = 3;
    CHECK(job.validate().message() == "skinning job: vertex 2 uses joint 3 of 3");
    job.influences_per_vertex = 3;
    CHECK(job.validate().message() == "skinning job: 8 joints and 8 weights for 4 vertices x 3");
}

TEST_CASE("MorphJob adds weighted deltas and renormalises moved normals") {
    MorphTarget a;
    a.positions = {{1, 0, 0}, {0, 0, 0}};
    MorphTarget b;
    b.positions = {{0, 2, 0}, {0, 0, 4}};
    b.normals = {{0, 1, 0}, {0, 0, 0}};
    const MorphTarget targets[] = {a, b};
    const float weights[] = {0.5f, 0.25f};
    const glm::vec3 positions[] = {{0, 0, 0}, {1, 1, 1}};
    const glm::vec3 normals[] = {{1, 0, 0}, {0, 0, 1}};
    glm::vec3 out_positions[2];
    glm::vec3 out_normals[2];
    MorphJob job{targets, weights, positions, normals, out_positions, out_normals};
    REQUIRE(job.validate().ok());
    job.run();
    CHECK(out_positions[0] == glm::vec3(0.5f, 0.5f, 0));
    CHECK(out_positions[1] == glm::vec3(1, 1, 2));
    CHECK(std::abs(glm::dot(out_normals[0], glm::normalize(glm::vec3(1, 0.25f, 0))) - 1.0f) <
          1e-6f);
    CHECK(out_normals[1] == glm::vec3(0, 0, 1));
}

TEST_CASE("skinning matrices are the joints' model matrices times their inverse binds") {
    Skin skin;
    skin.joints = {1, 0};
    const glm::mat4 bind = glm::translate(glm::mat4(1.0f), glm::vec3(0, 1, 0));
    skin.inverse_bind_matrices = {glm::inverse(bind), glm::mat4(1.0f)};
    const glm::mat4 model[] = {glm::mat4(1.0f),
                               bind * glm::mat4_cast(glm::angleAxis(1.0f, glm::vec3(0, 0, 1)))};
    glm::mat4 out[2];
    const SkinningMatricesJob job{&skin, model, out};
    REQUIRE(job.validate().ok());
    REQUIRE(job.run());
    const glm::mat4 expected = model[1] * glm::inverse(bind);
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r)
            CHECK(std::abs(out[0][c][r] - expected[c][r]) < 1e-6f);
    }
    CHECK(out[1] == glm::mat4(1.0f));
}
