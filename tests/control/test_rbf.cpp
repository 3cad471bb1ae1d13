// RBF controller (§6.1, Eq. 3): interpolation, affine reproduction, the error without the affine
// term against a closed form for box corners, the bend helper.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <latticeskin/control/rbf.h>
#include <latticeskin/offline/lattice_builder.h>
#include <latticeskin/offline/rbf_builder.h>

#include "control_fixtures.h"

using namespace latticeskin;

namespace {

control::RbfInterpolation make_rbf(const lattice::Lattice& lattice,
                                   std::span<const std::uint32_t> points, bool affine) {
    Result<control::RbfInterpolation> made =
        offline::build_rbf_interpolation(lattice, points, {affine});
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::move(made).value();
}

// The control points after moving the interpolation points to `targets` (double throughout).
latticeskin::Vector<glm::dvec3> interpolate(const lattice::Lattice& lattice,
                                            const control::RbfInterpolation& rbf,
                                            std::span<const glm::dvec3> targets) {
    const auto rest = rbf.interpolation_rest_points();
    latticeskin::Vector<glm::dvec3> motion(targets.size());
    for (std::size_t i = 0; i < targets.size(); ++i)
        motion[i] = targets[i] - rest[i];
    latticeskin::Vector<glm::dvec3> points(lattice.rest_points().begin(),
                                           lattice.rest_points().end());
    const Status status = rbf.displace(motion, points);
    REQUIRE_MESSAGE(status.ok(), status.message());
    return points;
}

latticeskin::Vector<std::uint32_t> random_points(std::mt19937_64& rng,
                                                 const lattice::LatticeDims& dims,
                                                 std::size_t count) {
    latticeskin::Vector<std::uint32_t> all(dims.point_count());
    for (std::uint32_t i = 0; i < all.size(); ++i)
        all[i] = i;
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(count);
    return all;
}

}  // namespace

TEST_CASE("the interpolation points land on their targets") {
    std::mt19937_64 rng(31);
    const lattice::Lattice box = test::box_lattice({{-1.0, 0.0, 2.0}, {2.0, 1.5, 3.0}}, {6, 7, 5});
    const lattice::Lattice twisted = test::twisted_lattice({6, 6, 8});
    for (const lattice::Lattice* lattice : {&box, &twisted}) {
        const double size = test::lattice_size(*lattice);
        const latticeskin::Vector<std::uint32_t> corners =
            control::lattice_corners(lattice->dims());
        const latticeskin::Vector<std::uint32_t> scattered =
            random_points(rng, lattice->dims(), 40);
        for (const auto* points : {&corners, &scattered}) {
            for (bool affine : {true, false}) {
                const control::RbfInterpolation rbf = make_rbf(*lattice, *points, affine);
                latticeskin::Vector<glm::dvec3> targets;
                for (const glm::dvec3& x : rbf.interpolation_rest_points())
                    targets.push_back(x + test::random_vector(rng, 0.2 * size));
                const latticeskin::Vector<glm::dvec3> moved = interpolate(*lattice, rbf, targets);
                double worst = 0.0;
                for (std::size_t i = 0; i < targets.size(); ++i)
                    worst = std::max(worst, glm::length(moved[(*points)[i]] - targets[i]));
                INFO("points " << points->size() << ", affine " << affine);
                CHECK(worst <= 1e-9 * size);
            }
        }
    }
}

TEST_CASE("with the affine term an affine motion of the corners moves every control point alike") {
    std::mt19937_64 rng(32);
    const lattice::Lattice box = test::box_lattice({{-1.0, 0.0, 2.0}, {2.0, 1.5, 3.0}}, {6, 7, 5});
    const lattice::Lattice twisted = test::twisted_lattice({6, 6, 8});
    for (const lattice::Lattice* lattice : {&box, &twisted}) {
        const double size = test::lattice_size(*lattice);
        const latticeskin::Vector<std::uint32_t> scattered =
            random_points(rng, lattice->dims(), 25);
        for (const auto& points : {control::lattice_corners(lattice->dims()), scattered}) {
            const control::RbfInterpolation rbf = make_rbf(*lattice, points, true);
            for (int trial = 0; trial < 5; ++trial) {
                const glm::dmat3 a = test::random_linear_map(rng);
                const glm::dvec3 b = test::random_vector(rng, size);
                latticeskin::Vector<glm::dvec3> targets;
                for (const glm::dvec3& x : rbf.interpolation_rest_points())
                    targets.push_back(a * x + b);
                const latticeskin::Vector<glm::dvec3> moved = interpolate(*lattice, rbf, targets);
                double worst = 0.0;
                for (std::size_t k = 0; k < moved.size(); ++k) {
                    const glm::dvec3 expected = a * lattice->rest_points()[k] + b;
                    worst = std::max(worst, glm::length(moved[k] - expected));
                }
                CHECK(worst <= 1e-9 * size);
            }
        }
    }
}

// Without the affine term, for the 8 corners x_i = x0 + sigma(i) h of a box (sigma in {-1,1}^3):
// H_ij = |x_i - x_j| depends only on sigma(i) sigma(j), so the Walsh vectors chi_S(i) =
// prod_{a in S} sigma_a(i) are eigenvectors of H with eigenvalues lambda_S = sum_j |x_c - x_j|
// chi_S(j) chi_S(c) (any corner c). The motion T(x) - x = t + G (x - x0) of an affine map T is
// t chi_0 + sum_a G e_a h_a chi_a at the corners, so the interpolant is, in closed form,
//     s(x) = t D_0(x) / lambda_0 + sum_a G e_a h_a D_a(x) / lambda_a,
//     D_S(x) = sum_i chi_S(i) |x - x_i|,
// and its error e(x) = s(x) - (T(x) - x) = t (D_0/lambda_0 - 1) + sum_a G e_a h_a (D_a/lambda_a -
// xi_a), xi = (x - x0) / h. Bounds, for x in the box:
//  - D_0 is convex and symmetric, equal to lambda_0 at the corners: kappa <= D_0/lambda_0 <= 1
//    with kappa = D_0(x0)/lambda_0 = 8 |h| / lambda_0, so a translation leaves an error of at
//    most (1 - kappa) |t|, reached at the centre (a cube: kappa = 4 sqrt3 / (3 + 3 sqrt2 + sqrt3)).
//  - D_a is odd in xi_a and monotone along axis a (each of the 4 pairs of corners that differ in
//    a contributes |x - x+| - |x - x-|, of magnitude <= 2 h_a), so D_a/lambda_a and xi_a share a
//    sign and |D_a/lambda_a - xi_a| <= max(1, 8 h_a / |lambda_a|).
// Hence |e(x)| <= (1 - kappa)|t| + sum_a |G e_a| h_a max(1, 8 h_a / |lambda_a|).
struct BoxCornerRbf {
    glm::dvec3 centre, half;
    glm::dvec3 corner[8];
    glm::dvec3 sigma[8];
    double lambda0 = 0.0;
    glm::dvec3 lambda{0.0};

    explicit BoxCornerRbf(const lattice::Aabb& box)
        : centre(0.5 * (box.min + box.max)), half(0.5 * box.extent()) {
        for (int i = 0; i < 8; ++i) {
            sigma[i] = {(i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0};
            corner[i] = centre + sigma[i] * half;
        }
        for (int j = 0; j < 8; ++j) {
            const double d = glm::length(corner[0] - corner[j]);
            lambda0 += d;
            for (int a = 0; a < 3; ++a)
                lambda[a] += d * sigma[j][a] * sigma[0][a];
        }
    }
    double d0(const glm::dvec3& x) const {
        double sum = 0.0;
        for (int i = 0; i < 8; ++i)
            sum += glm::length(x - corner[i]);
        return sum;
    }
    double da(const glm::dvec3& x, int a) const {
        double sum = 0.0;
        for (int i = 0; i < 8; ++i)
            sum += sigma[i][a] * glm::length(x - corner[i]);
        return sum;
    }
    glm::dvec3 motion(const glm::dvec3& x, const glm::dvec3& t, const glm::dmat3& g) const {
        glm::dvec3 s = t * (d0(x) / lambda0);
        for (int a = 0; a < 3; ++a)
            s += g[a] * (half[a] * da(x, a) / lambda[a]);
        return s;
    }
    double kappa() const { return 8.0 * glm::length(half) / lambda0; }
};

TEST_CASE("without the affine term the interpolant matches the closed form for box corners") {
    std::mt19937_64 rng(33);
    const lattice::Aabb region{{-1.0, 0.0, 2.0}, {2.0, 1.5, 3.0}};
    const lattice::Lattice lattice = test::box_lattice(region, {7, 6, 5});
    const control::RbfInterpolation rbf = make_rbf(lattice, {}, false);
    const BoxCornerRbf closed(lattice.control_bounds());
    const double size = test::lattice_size(lattice);
    double worst_ratio = 0.0;
    for (int trial = 0; trial < 6; ++trial) {
        const glm::dmat3 a = test::random_linear_map(rng);
        const glm::dvec3 b = test::random_vector(rng, size);
        auto map = [&](const glm::dvec3& x) { return a * x + b; };
        latticeskin::Vector<glm::dvec3> targets;
        for (const glm::dvec3& x : rbf.interpolation_rest_points())
            targets.push_back(map(x));
        const latticeskin::Vector<glm::dvec3> moved = interpolate(lattice, rbf, targets);
        const glm::dvec3 t = map(closed.centre) - closed.centre;
        const glm::dmat3 g = a - glm::dmat3(1.0);
        double bound = (1.0 - closed.kappa()) * glm::length(t);
        for (int axis = 0; axis < 3; ++axis) {
            bound += glm::length(g[axis]) * closed.half[axis] *
                     std::max(1.0, 8.0 * closed.half[axis] / std::abs(closed.lambda[axis]));
        }
        for (std::size_t k = 0; k < moved.size(); ++k) {
            const glm::dvec3 x = lattice.rest_points()[k];
            CHECK(glm::length(moved[k] - (x + closed.motion(x, t, g))) <= 1e-9 * size);
            const double error = glm::length(moved[k] - map(x));
            CHECK(error <= bound * (1.0 + 1e-12));
            worst_ratio = std::max(worst_ratio, error / bound);
        }
    }
    MESSAGE("largest error / bound over all control points: " << worst_ratio);
}

TEST_CASE(
    "without the affine term a translation errs by at most (1 - kappa)|t|, most at the centre") {
    // A cube lattice with an odd number of points per axis, so a control point sits at the centre.
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {2.0, 2.0, 2.0}}, {7, 7, 7});
    const control::RbfInterpolation rbf = make_rbf(lattice, {}, false);
    const BoxCornerRbf closed(lattice.control_bounds());
    const double sqrt2 = std::sqrt(2.0), sqrt3 = std::sqrt(3.0);
    CHECK(closed.kappa() ==
          doctest::Approx(4.0 * sqrt3 / (3.0 + 3.0 * sqrt2 + sqrt3)).epsilon(1e-14));

    const glm::dvec3 t(0.3, -0.2, 0.5);
    latticeskin::Vector<glm::dvec3> targets;
    for (const glm::dvec3& x : rbf.interpolation_rest_points())
        targets.push_back(x + t);
    const latticeskin::Vector<glm::dvec3> moved = interpolate(lattice, rbf, targets);
    const double bound = (1.0 - closed.kappa()) * glm::length(t);
    double worst = 0.0;
    for (std::size_t k = 0; k < moved.size(); ++k) {
        const glm::dvec3 moved_by = moved[k] - lattice.rest_points()[k];
        // Every point moves parallel to t, by a fraction in [kappa, 1] of it.
        const double fraction = glm::dot(moved_by, t) / glm::dot(t, t);
        CHECK(glm::length(moved_by - fraction * t) <= 1e-12);
        CHECK(fraction >= closed.kappa() - 1e-12);
        CHECK(fraction <= 1.0 + 1e-12);
        worst = std::max(worst, glm::length(moved_by - t));
    }
    const std::size_t centre = lattice.dims().point_index(3, 3, 3);
    CHECK(glm::length(moved[centre] - lattice.rest_points()[centre] - t) ==
          doctest::Approx(bound).epsilon(1e-9));
    CHECK(worst == doctest::Approx(bound).epsilon(1e-9));

    // A linear map about the centre is reproduced exactly there (D_a(x0) = 0, xi = 0).
    std::mt19937_64 rng(34);
    const glm::dmat3 a = test::random_linear_map(rng);
    targets.clear();
    for (const glm::dvec3& x : rbf.interpolation_rest_points())
        targets.push_back(closed.centre + a * (x - closed.centre));
    const latticeskin::Vector<glm::dvec3> turned = interpolate(lattice, rbf, targets);
    CHECK(glm::length(turned[centre] - closed.centre) <= 1e-12);
}

TEST_CASE("bend_along_y bends the box's axis into an arc of the same length") {
    const lattice::Aabb box{{-1.0, 2.0, -0.5}, {1.0, 5.0, 0.5}};
    const double height = 3.0;
    for (double angle : {0.8, -1.2, 1e-12}) {
        INFO("angle " << angle);
        const double radius = height / angle;
        const glm::dvec3 pivot(radius, box.min.y, 0.0);  // centre of curvature (centre.x = 0)
        for (double y : {2.0, 3.0, 4.5, 5.0}) {
            const glm::dvec3 axis = control::bend_along_y({0.0, y, 0.25}, box, angle);
            const double theta = angle * (y - box.min.y) / height;
            CHECK(axis.z == 0.25);
            if (std::abs(angle) > 1e-6) {
                // On the circle of radius R about the pivot, at arc length y - min.y.
                CHECK(glm::length(glm::dvec2(axis - pivot)) ==
                      doctest::Approx(std::abs(radius)).epsilon(1e-12));
                CHECK(std::atan2(axis.y - pivot.y, (angle > 0 ? 1 : -1) * (pivot.x - axis.x)) ==
                      doctest::Approx(std::abs(theta)).epsilon(1e-12));
            } else {
                CHECK(glm::length(axis - glm::dvec3(0.0, y, 0.25)) <= 1e-9);
            }
            // An offset from the axis stays perpendicular to the arc, at the same distance.
            const glm::dvec3 off = control::bend_along_y({0.6, y, 0.25}, box, angle);
            CHECK(glm::length(off - axis) == doctest::Approx(0.6).epsilon(1e-12));
            CHECK(std::abs(glm::dot(off - axis,
                                    glm::dvec3(std::sin(theta), std::cos(theta), 0.0))) <= 1e-12);
        }
        // The bottom stays put.
        CHECK(glm::length(control::bend_along_y({0.7, 2.0, 0.1}, box, angle) -
                          glm::dvec3(0.7, 2.0, 0.1)) <= 1e-15);
    }
    CHECK(control::bend_along_y({0.3, 4.0, 0.2}, box, 0.0) == glm::dvec3(0.3, 4.0, 0.2));
}

TEST_CASE("an RBF bend of a box lattice moves its corners onto the bend and stays a lattice") {
    const lattice::Lattice lattice =
        test::box_lattice({{-0.5, 0.0, -0.5}, {0.5, 2.0, 0.5}}, {5, 8, 5});
    auto rbf = std::make_shared<const control::RbfInterpolation>(make_rbf(lattice, {}, true));
    control::RbfController controller(rbf, control::TargetMode::positions);
    const lattice::Aabb box = lattice.control_bounds();
    latticeskin::Vector<glm::vec3> points = lattice.rest_points_float();

    // At rest (targets = rest corners) the controller passes its input through.
    REQUIRE(controller.update({1.0 / 60}, points).ok());
    for (std::size_t k = 0; k < points.size(); ++k)
        CHECK(glm::length(glm::dvec3(points[k]) - lattice.rest_points()[k]) <= 1e-6);

    const double angle = 1.2;
    REQUIRE(control::bend_targets(*rbf, box, angle, controller.targets()).ok());
    points = lattice.rest_points_float();
    REQUIRE(controller.update({1.0 / 60}, points).ok());
    const auto corners = rbf->interpolation_points();
    for (std::size_t i = 0; i < corners.size(); ++i) {
        const glm::dvec3 expected =
            control::bend_along_y(lattice.rest_points()[corners[i]], box, angle);
        CHECK(glm::length(glm::dvec3(points[corners[i]]) - expected) <= 1e-5);
    }
    // The middle column moves toward +x more the higher it is, and the lattice does not fold.
    const lattice::LatticeDims& d = lattice.dims();
    double previous = -1.0;
    for (std::uint32_t j = 1; j < d.ny; ++j) {
        const std::size_t k = d.point_index(2, j, 2);
        const double dx = points[k].x - lattice.rest_points()[k].x;
        CHECK(dx > previous);
        previous = dx;
    }
    latticeskin::Vector<glm::dvec3> bent(points.begin(), points.end());
    const Result<lattice::Lattice> bent_lattice = offline::build_lattice(d, bent);
    CHECK_MESSAGE(bent_lattice.ok(), bent_lattice.status().message());
}

TEST_CASE("the RBF controller in displacement mode moves the points on top of its input") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {5, 5, 5});
    auto rbf = std::make_shared<const control::RbfInterpolation>(make_rbf(lattice, {}, true));
    control::RbfController controller(rbf, control::TargetMode::displacements);
    const glm::vec3 below_shift(0.5f, 0.0f, -0.25f);
    const glm::dvec3 lift(0.0, 0.1, 0.0);
    for (glm::dvec3& t : controller.targets())
        t = lift;
    latticeskin::Vector<glm::vec3> points = lattice.rest_points_float();
    for (glm::vec3& p : points)
        p += below_shift;
    REQUIRE(controller.update({0.0}, points).ok());
    for (std::size_t k = 0; k < points.size(); ++k) {
        CHECK(glm::length(glm::dvec3(points[k]) -
                          (lattice.rest_points()[k] + glm::dvec3(below_shift) + lift)) <= 1e-6);
    }
}

TEST_CASE("degenerate RBF choices are errors") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {4, 4, 4});
    const lattice::LatticeDims& d = lattice.dims();
    const std::uint32_t repeated[] = {0, 5, 0, 63};
    CHECK(offline::build_rbf_interpolation(lattice, repeated).status().message() ==
          "RBF: interpolation point 0 given twice");
    const std::uint32_t outside[] = {0, 64};
    CHECK(offline::build_rbf_interpolation(lattice, outside).status().code() ==
          StatusCode::invalid_argument);
    const std::uint32_t three[] = {0, 3, 12};
    CHECK(!offline::build_rbf_interpolation(lattice, three).ok());
    CHECK(offline::build_rbf_interpolation(lattice, three, {false}).ok());
    // The 4 corners of the bottom face are coplanar: the affine term is undetermined.
    const std::uint32_t coplanar[] = {0, 3, static_cast<std::uint32_t>(d.point_index(0, 0, 3)),
                                      static_cast<std::uint32_t>(d.point_index(3, 0, 3))};
    const Result<control::RbfInterpolation> flat =
        offline::build_rbf_interpolation(lattice, coplanar);
    CHECK(flat.status().code() == StatusCode::invalid_data);
    CHECK(flat.status().message().find("coplanar") != std::string::npos);
    CHECK(offline::build_rbf_interpolation(lattice, coplanar, {false}).ok());

    latticeskin::Vector<std::uint32_t> too_many(2049);
    for (std::uint32_t i = 0; i < too_many.size(); ++i)
        too_many[i] = i;
    const lattice::Lattice big =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {16, 16, 16});
    CHECK(offline::build_rbf_interpolation(big, too_many).status().message() ==
          "RBF: 2049 interpolation points for 4096 control points; at most 2048, and at most "
          "67108864 weights");

    const control::RbfInterpolation rbf = make_rbf(lattice, {}, true);
    latticeskin::Vector<glm::dvec3> motion(7), points(64);
    CHECK(!rbf.displace(motion, points).ok());
    latticeskin::Vector<glm::dvec3> targets(7);
    CHECK(!control::bend_targets(rbf, lattice.control_bounds(), 1.0, targets).ok());
}
