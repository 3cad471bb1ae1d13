#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/control/skeletal.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/skeletal_fit.h>

using namespace latticeskin;

namespace {

// A tube along z from 0 to 2 (radius 0.25), bound to two bones: bone 0 below z = 1, bone 1
// above, blended linearly over |z - 1| < blend.
struct Tube {
    std::vector<glm::dvec3> positions;
    std::vector<std::uint16_t> joints;  // two influences per vertex
    std::vector<float> weights;

    offline::InfluenceView influences() const { return {2, joints, weights}; }
};

Tube make_tube(double blend) {
    Tube tube;
    for (int ring = 0; ring <= 40; ++ring) {
        const double z = 2.0 * ring / 40.0;
        for (int around = 0; around < 16; ++around) {
            const double angle = 2.0 * M_PI * around / 16.0;
            tube.positions.push_back({0.25 * std::cos(angle), 0.25 * std::sin(angle), z});
            const double upper = std::clamp((z - 1.0) / (2.0 * blend) + 0.5, 0.0, 1.0);
            tube.joints.insert(tube.joints.end(), {0, 1});
            tube.weights.insert(tube.weights.end(), {float(1.0 - upper), float(upper)});
        }
    }
    return tube;
}

lattice::Lattice fitted_box(const std::vector<glm::dvec3>& points, lattice::LatticeDims dims) {
    lattice::Aabb bounds;
    for (const glm::dvec3& p : points)
        bounds.extend(p);
    const glm::dvec3 margin(0.05 * glm::length(bounds.extent()));
    bounds.min -= margin;
    bounds.max += margin;
    Result<lattice::Lattice> lattice = offline::make_box_lattice(bounds, dims);
    REQUIRE(lattice.ok());
    return std::move(lattice).value();
}

std::vector<lattice::Embedding> embed_all(const lattice::Lattice& lattice,
                                          const std::vector<glm::dvec3>& points) {
    std::vector<lattice::Embedding> embeddings(points.size());
    const Result<lattice::EmbedStats> stats = lattice::embed_points(lattice, points, embeddings);
    REQUIRE(stats.ok());
    REQUIRE(stats->inside == points.size());
    return embeddings;
}

// The bent pose: bone 1 rotates by `angle` about the x axis through (0, 0, 1).
std::vector<glm::mat4> bent_pose(float angle) {
    const glm::mat4 pivot = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 1));
    const glm::mat4 bend =
        pivot * glm::rotate(glm::mat4(1.0f), angle, glm::vec3(1, 0, 0)) * glm::inverse(pivot);
    return {glm::mat4(1.0f), bend};
}

glm::dvec3 lbs(const Tube& tube, std::size_t v, const std::vector<glm::mat4>& pose) {
    glm::dvec3 sum(0.0);
    for (std::size_t n = 2 * v; n < 2 * v + 2; ++n) {
        sum += double(tube.weights[n]) *
               glm::dvec3(glm::dmat4(pose[tube.joints[n]]) * glm::dvec4(tube.positions[v], 1.0));
    }
    return sum;
}

}  // namespace

TEST_CASE(
    "skeletal fit: the bind pose gives the rest lattice, a rigid or affine motion of the "
    "whole skeleton moves every control point by it") {
    const Tube tube = make_tube(0.5);
    const lattice::Lattice lattice = fitted_box(tube.positions, {6, 6, 9});
    const std::vector<lattice::Embedding> embeddings = embed_all(lattice, tube.positions);
    for (const std::uint32_t bones : {1u, 2u}) {
        control::SkeletalFitOptions options;
        options.bones_per_point = bones;
        const Result<control::SkeletalLatticeWeights> weights = offline::fit_skeletal_lattice(
            lattice, tube.positions, embeddings, tube.influences(), 2, options);
        REQUIRE(weights.ok());
        const double size = glm::length(lattice.control_bounds().extent());

        std::vector<glm::vec3> points(lattice.dims().point_count());
        const std::vector<glm::mat4> bind{glm::mat4(1.0f), glm::mat4(1.0f)};
        REQUIRE(control::ControlPointSkinningJob{&*weights, bind, points}.run());
        double bind_error = 0.0;
        for (std::size_t c = 0; c < points.size(); ++c) {
            bind_error =
                std::max(bind_error, glm::length(glm::dvec3(points[c]) - lattice.rest_points()[c]));
        }
        CHECK(bind_error <= 1e-6 * size);

        glm::mat4 motion = glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, -1.0f, 2.0f)) *
                           glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(1, 2, 3)));
        motion[0][1] += 0.2f;  // and a shear: the property holds for any affine map
        const std::vector<glm::mat4> moved{motion, motion};
        REQUIRE(control::ControlPointSkinningJob{&*weights, moved, points}.run());
        double motion_error = 0.0;
        for (std::size_t c = 0; c < points.size(); ++c) {
            const glm::dvec3 expected =
                glm::dvec3(glm::dmat4(motion) * glm::dvec4(lattice.rest_points()[c], 1.0));
            motion_error = std::max(motion_error, glm::length(glm::dvec3(points[c]) - expected));
        }
        CHECK(motion_error <= 1e-5 * size);
    }
}

TEST_CASE("skeletal fit: a bent two-bone tube follows its linear blend skinning") {
    const Tube tube = make_tube(0.5);
    const lattice::Lattice lattice = fitted_box(tube.positions, {7, 7, 12});
    const std::vector<lattice::Embedding> embeddings = embed_all(lattice, tube.positions);
    const Result<control::SkeletalLatticeWeights> weights =
        offline::fit_skeletal_lattice(lattice, tube.positions, embeddings, tube.influences(), 2);
    REQUIRE(weights.ok());
    CHECK(weights->bones_per_point == 2);

    lattice::Aabb bounds;
    for (const glm::dvec3& p : tube.positions)
        bounds.extend(p);
    const double diagonal = glm::length(bounds.extent());
    std::vector<glm::vec3> points(lattice.dims().point_count());
    for (const float angle : {0.4f, 0.9f, 1.4f}) {
        const std::vector<glm::mat4> pose = bent_pose(angle);
        REQUIRE(control::ControlPointSkinningJob{&*weights, pose, points}.run());
        double sum_sq = 0.0, max_error = 0.0;
        for (std::size_t v = 0; v < tube.positions.size(); ++v) {
            const double error = glm::length(glm::dvec3(lattice::evaluate_ffd(
                                                 lattice.dims(), points, embeddings[v])) -
                                             lbs(tube, v, pose)) /
                                 diagonal;
            sum_sq += error * error;
            max_error = std::max(max_error, error);
        }
        const double rms = std::sqrt(sum_sq / double(tube.positions.size()));
        INFO("angle " << angle << ": rms " << rms << ", max " << max_error);
        CHECK(rms <= 0.005);
        CHECK(max_error <= 0.03);
    }
}

TEST_CASE("skeletal fit: one bone is reproduced exactly, whatever its motion") {
    Tube tube = make_tube(0.5);
    for (float& w : tube.weights)
        w = 0.5f;  // both influences on joint 1, unnormalised
    for (std::uint16_t& j : tube.joints)
        j = 1;
    const lattice::Lattice lattice = fitted_box(tube.positions, {5, 5, 7});
    const std::vector<lattice::Embedding> embeddings = embed_all(lattice, tube.positions);
    const Result<control::SkeletalLatticeWeights> weights =
        offline::fit_skeletal_lattice(lattice, tube.positions, embeddings, tube.influences(), 3);
    REQUIRE(weights.ok());
    const glm::mat4 motion = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)) *
                             glm::rotate(glm::mat4(1.0f), 2.0f, glm::vec3(0, 1, 0));
    const std::vector<glm::mat4> pose{glm::mat4(1.0f), motion, glm::mat4(1.0f)};
    std::vector<glm::vec3> points(lattice.dims().point_count());
    REQUIRE(control::ControlPointSkinningJob{&*weights, pose, points}.run());
    for (std::size_t v = 0; v < tube.positions.size(); ++v) {
        const glm::dvec3 expected =
            glm::dvec3(glm::dmat4(motion) * glm::dvec4(tube.positions[v], 1.0));
        REQUIRE(
            glm::length(glm::dvec3(lattice::evaluate_ffd(lattice.dims(), points, embeddings[v])) -
                        expected) <= 1e-5);
    }
}

TEST_CASE("skeletal fit: bad input is refused with a message") {
    const Tube tube = make_tube(0.5);
    const lattice::Lattice lattice = fitted_box(tube.positions, {5, 5, 6});
    const std::vector<lattice::Embedding> embeddings = embed_all(lattice, tube.positions);
    const Result<control::SkeletalLatticeWeights> too_few_joints =
        offline::fit_skeletal_lattice(lattice, tube.positions, embeddings, tube.influences(), 1);
    REQUIRE_FALSE(too_few_joints.ok());
    // Ring 11 (z = 0.55) is the first whose joint-1 weight is not zero padding: vertex 11 * 16.
    CHECK(too_few_joints.status().message() ==
          "skeletal fit: vertex 176: joint 1 beyond the skin's 1 joints");

    const std::span<const lattice::Embedding> short_embeddings(embeddings.data(),
                                                               embeddings.size() - 1);
    const Result<control::SkeletalLatticeWeights> mismatch = offline::fit_skeletal_lattice(
        lattice, tube.positions, short_embeddings, tube.influences(), 2);
    REQUIRE_FALSE(mismatch.ok());
    CHECK(mismatch.status().code() == StatusCode::invalid_argument);

    control::SkeletalLatticeWeights corrupt =
        *offline::fit_skeletal_lattice(lattice, tube.positions, embeddings, tube.influences(), 2);
    corrupt.joints[5] = 7;
    CHECK(corrupt.validate().message() ==
          "skeletal weights: control point 2: joint 7 beyond the skin's 2 joints");
}

TEST_CASE(
    "control point skinning job: every invalid input is refused, a refused run writes nothing") {
    const Tube tube = make_tube(0.5);
    const lattice::Lattice lattice = fitted_box(tube.positions, {4, 4, 6});
    const std::vector<lattice::Embedding> embeddings = embed_all(lattice, tube.positions);
    const Result<control::SkeletalLatticeWeights> weights =
        offline::fit_skeletal_lattice(lattice, tube.positions, embeddings, tube.influences(), 2);
    REQUIRE(weights.ok());
    const std::vector<glm::mat4> matrices(2, glm::mat4(1.0f));
    std::vector<glm::vec3> out(lattice.dims().point_count());
    const control::ControlPointSkinningJob good{&*weights, matrices, out};
    CHECK(good.validate().ok());
    CHECK(good.run());

    const auto refused = [&](const control::ControlPointSkinningJob& job, const char* message) {
        std::vector<glm::vec3> before(job.out.begin(), job.out.end());
        CHECK(job.validate().message() == message);
        if (std::string(message).find("not finite") == std::string::npos &&
            std::string(message).find("beyond") == std::string::npos) {
            CHECK_FALSE(job.run());  // O(1) checks catch sizes and a missing input
            CHECK(std::equal(before.begin(), before.end(), job.out.begin()));
        }
    };
    refused({nullptr, matrices, out}, "control point skinning: no weights");
    const std::vector<glm::mat4> one(1, glm::mat4(1.0f));
    refused({&*weights, one, out}, "control point skinning: 1 matrices for 2 joints");
    std::vector<glm::vec3> short_out(out.size() - 1, glm::vec3(3.0f));
    refused({&*weights, matrices, short_out},
            "control point skinning: output holds 95 points, the lattice has 96");
    std::vector<glm::mat4> not_finite = matrices;
    not_finite[1][3][0] = std::numeric_limits<float>::infinity();
    refused({&*weights, not_finite, out}, "control point skinning: matrix 1 is not finite");
    control::SkeletalLatticeWeights corrupt = *weights;
    corrupt.joints[0] = 9;
    refused({&corrupt, matrices, out},
            "skeletal weights: control point 0: joint 9 beyond the skin's 2 joints");
    control::SkeletalLatticeWeights truncated = *weights;
    truncated.coefficients.pop_back();
    const control::ControlPointSkinningJob short_weights{&truncated, matrices, out};
    CHECK_FALSE(short_weights.validate().ok());
    CHECK_FALSE(short_weights.run());  // never reads past the weights' arrays
}
