// Eq. 1 and its Jacobian for one point.
#include <cmath>
#include <random>

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>

#include <latticeskin/lattice/bspline.h>
#include <latticeskin/lattice/evaluate.h>

#include "lattice_fixtures.h"

using namespace latticeskin;

namespace {

double frobenius(const glm::dmat3& m) {
    double sum = 0.0;
    for (int c = 0; c < 3; ++c)
        sum += glm::dot(m[c], m[c]);
    return std::sqrt(sum);
}

}  // namespace

TEST_CASE("the basis sums to one, its derivative to zero, and matches finite differences") {
    for (double s = 0.0; s <= 1.0; s += 0.125) {
        double b[4], d[4], lo[4], hi[4];
        lattice::bspline_basis(s, b);
        lattice::bspline_basis_derivative(s, d);
        const double h = 1e-6;
        lattice::bspline_basis(s - h, lo);
        lattice::bspline_basis(s + h, hi);
        CHECK(b[0] + b[1] + b[2] + b[3] == doctest::Approx(1.0).epsilon(1e-15));
        CHECK(d[0] + d[1] + d[2] + d[3] == doctest::Approx(0.0).epsilon(1e-15));
        // Linear precision: sum l B_l(s) = 1 + s, which makes a regular grid an affine map.
        CHECK(b[1] + 2 * b[2] + 3 * b[3] == doctest::Approx(1.0 + s).epsilon(1e-15));
        for (int l = 0; l < 4; ++l) {
            CHECK(d[l] == doctest::Approx((hi[l] - lo[l]) / (2 * h)).epsilon(1e-8));
        }
    }
    // The closed forms of the brief at one point: B(1/2) = (1/48, 23/48, 23/48, 1/48).
    double b[4];
    lattice::bspline_basis(0.5, b);
    CHECK(b[0] == doctest::Approx(1.0 / 48));
    CHECK(b[1] == doctest::Approx(23.0 / 48));
    CHECK(b[2] == doctest::Approx(23.0 / 48));
    CHECK(b[3] == doctest::Approx(1.0 / 48));
}

TEST_CASE("the Jacobian matches central finite differences in double") {
    std::mt19937_64 rng(11);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        const auto points = lattice.rest_points();
        double worst = 0.0;
        for (int i = 0; i < 500; ++i) {
            const lattice::EmbeddingD e = test::random_embedding(rng, lattice);
            glm::dmat3 jacobian;
            const glm::dvec3 q =
                lattice::evaluate_ffd_jacobian(lattice.dims(), points, e, jacobian);
            const glm::dvec3 plain = lattice::evaluate_ffd(lattice.dims(), points, e);
            CHECK(glm::length(q - plain) <= 1e-14 * glm::length(lattice.control_bounds().extent()));
            // Eq. 1 is a polynomial in (s,t,u), so stepping past [0,1] is fine.
            const double h = 1e-5;
            glm::dmat3 numeric;
            for (int a = 0; a < 3; ++a) {
                lattice::EmbeddingD lo = e, hi = e;
                lo.stu[a] -= h;
                hi.stu[a] += h;
                numeric[a] = (lattice::evaluate_ffd(lattice.dims(), points, hi) -
                              lattice::evaluate_ffd(lattice.dims(), points, lo)) /
                             (2 * h);
            }
            worst = std::max(worst, frobenius(numeric - jacobian) / frobenius(jacobian));
        }
        CHECK(worst < 1e-6);
    }
}

TEST_CASE("float evaluation agrees with double") {
    std::mt19937_64 rng(12);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        const latticeskin::Vector<glm::vec3> points = lattice.rest_points_float();
        const double size = glm::length(lattice.control_bounds().extent());
        double worst_position = 0.0, worst_jacobian = 0.0;
        for (int i = 0; i < 500; ++i) {
            const lattice::EmbeddingD e = test::random_embedding(rng, lattice);
            const lattice::Embedding ef = lattice::to_float(e);
            glm::dmat3 jd;
            glm::mat3 jf;
            const glm::dvec3 qd = lattice::evaluate_ffd_jacobian(
                lattice.dims(), lattice.rest_points(), {e.cell, glm::dvec3(ef.stu)}, jd);
            const glm::vec3 qf = lattice::evaluate_ffd_jacobian(lattice.dims(), points, ef, jf);
            worst_position = std::max(worst_position, glm::length(glm::dvec3(qf) - qd) / size);
            worst_jacobian =
                std::max(worst_jacobian, frobenius(glm::dmat3(jf) - jd) / frobenius(jd));
        }
        CHECK(worst_position < 1e-6);
        CHECK(worst_jacobian < 1e-5);
    }
}

TEST_CASE("an affine map of the control points moves every deformed point by the same map") {
    // A rotation, a shear with unequal scales, and a mirror, each with a translation.
    const glm::dmat3 rotation(
        glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1, 2, 3))));
    const glm::dmat3 shear(glm::dvec3(2.0, 0.3, 0.0), glm::dvec3(0.5, 0.7, 0.1),
                           glm::dvec3(-0.2, 0.0, 1.3));
    const glm::dmat3 mirror(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
    const glm::dvec3 offset(10.0, -4.0, 2.5);
    std::mt19937_64 rng(13);
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        for (const glm::dmat3& a : {rotation, shear, mirror}) {
            INFO(name);
            const latticeskin::Vector<glm::dvec3> moved = test::transformed(lattice, a, offset);
            const latticeskin::Vector<glm::vec3> moved_float(moved.begin(), moved.end());
            const latticeskin::Vector<glm::vec3> rest_float = lattice.rest_points_float();
            const double size =
                glm::length(a * lattice.control_bounds().extent()) + glm::length(offset);
            double worst = 0.0;
            for (int i = 0; i < 300; ++i) {
                const lattice::Embedding e =
                    lattice::to_float(test::random_embedding(rng, lattice));
                const glm::vec3 expected =
                    glm::mat3(a) * lattice::evaluate_ffd(lattice.dims(), rest_float, e) +
                    glm::vec3(offset);
                const glm::vec3 got = lattice::evaluate_ffd(lattice.dims(), moved_float, e);
                worst = std::max(worst, double(glm::length(got - expected)) / size);
            }
            CHECK(worst < 1e-5);
        }
    }
}
