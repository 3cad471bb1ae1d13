// DMFFD (§6.3) and retargeting: reachable targets are met, an under-determined change is the
// minimum-norm one, an over-determined one the least-squares one, against dense SVD solves of
// the weight matrix built from the basis directly.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <Eigen/Dense>

#include <latticeskin/control/dmffd.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/dmffd_builder.h>

#include "control_fixtures.h"

using namespace latticeskin;

namespace {

latticeskin::Vector<lattice::EmbeddingD> random_points(std::mt19937_64& rng,
                                                       const lattice::LatticeDims& dims,
                                                       std::size_t count, std::uint32_t cells = 0) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::uint32_t cell_count = cells ? cells : dims.cell_count();
    latticeskin::Vector<lattice::EmbeddingD> points(count);
    for (lattice::EmbeddingD& e : points)
        e = {static_cast<std::uint32_t>(rng() % cell_count), {unit(rng), unit(rng), unit(rng)}};
    return points;
}

control::DmffdSolver make_solver(const lattice::LatticeDims& dims,
                                 std::span<const lattice::EmbeddingD> points,
                                 const offline::DmffdOptions& options = {}) {
    Result<control::DmffdSolver> made = offline::build_dmffd_solver(dims, points, options);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::move(made).value();
}

Eigen::MatrixXd dense_weights(const lattice::LatticeDims& dims,
                              std::span<const lattice::EmbeddingD> points) {
    const latticeskin::Vector<double> a = test::weight_matrix(dims, points);
    Eigen::MatrixXd m(Eigen::Index(points.size()), Eigen::Index(dims.point_count()));
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
        for (Eigen::Index c = 0; c < m.cols(); ++c)
            m(r, c) = a[std::size_t(r * m.cols() + c)];
    }
    return m;
}

Eigen::MatrixXd as_matrix(std::span<const glm::dvec3> v) {
    Eigen::MatrixXd m(Eigen::Index(v.size()), 3);
    for (std::size_t i = 0; i < v.size(); ++i) {
        for (int a = 0; a < 3; ++a)
            m(Eigen::Index(i), a) = v[i][a];
    }
    return m;
}

latticeskin::Vector<glm::dvec3> images(const lattice::Lattice& lattice,
                                       std::span<const glm::dvec3> control_points,
                                       std::span<const lattice::EmbeddingD> points) {
    latticeskin::Vector<glm::dvec3> out;
    for (const lattice::EmbeddingD& e : points)
        out.push_back(lattice::evaluate_ffd(lattice.dims(), control_points, e));
    return out;
}

latticeskin::Vector<glm::dvec3> rest_copy(const lattice::Lattice& lattice) {
    return {lattice.rest_points().begin(), lattice.rest_points().end()};
}

latticeskin::Vector<glm::dvec3> random_displacements(std::mt19937_64& rng, std::size_t count) {
    latticeskin::Vector<glm::dvec3> displacements(count);
    for (glm::dvec3& v : displacements)
        v = test::random_vector(rng, 0.1);
    return displacements;
}

// The lattice's control points after the solver applies `displacements` to its rest points.
latticeskin::Vector<glm::dvec3> displaced(const control::DmffdSolver& solver,
                                          const lattice::Lattice& lattice,
                                          std::span<const glm::dvec3> displacements) {
    control::DmffdWorkspace ws(solver);
    latticeskin::Vector<glm::dvec3> control = rest_copy(lattice);
    REQUIRE(solver.apply_displacements(displacements, std::span<glm::dvec3>(control), ws).ok());
    return control;
}

}  // namespace

TEST_CASE("reachable targets are met within 1e-6 of the cell size") {
    std::mt19937_64 rng(41);
    const lattice::Lattice box =
        test::box_lattice({{0.0, 0.0, 0.0}, {7.0, 3.5, 5.0}}, {10, 10, 10});
    const lattice::Lattice twisted = test::twisted_lattice({10, 10, 10});
    for (const lattice::Lattice* lattice : {&box, &twisted}) {
        const latticeskin::Vector<lattice::EmbeddingD> points =
            random_points(rng, lattice->dims(), 100);
        const control::DmffdSolver solver = make_solver(lattice->dims(), points);
        CHECK(!solver.overdetermined());
        control::DmffdWorkspace ws(solver);
        latticeskin::Vector<glm::dvec3> control = rest_copy(*lattice);
        latticeskin::Vector<double> cell_sizes;
        for (int frame = 0; frame < 3; ++frame) {  // the cached factorisation, frame after frame
            latticeskin::Vector<glm::dvec3> targets = images(*lattice, control, points);
            for (std::size_t i = 0; i < points.size(); ++i)
                targets[i] += test::random_vector(rng, 0.3 * lattice->cell_size(points[i].cell));
            REQUIRE(solver
                        .apply_targets(std::span<const glm::dvec3>(targets),
                                       std::span<glm::dvec3>(control), ws)
                        .ok());
            const latticeskin::Vector<glm::dvec3> reached = images(*lattice, control, points);
            double worst = 0.0;
            for (std::size_t i = 0; i < points.size(); ++i) {
                worst = std::max(worst, glm::length(reached[i] - targets[i]) /
                                            lattice->cell_size(points[i].cell));
            }
            CHECK(worst <= 1e-6);
        }
    }
}

TEST_CASE("an under-determined request changes the control points by the minimum norm") {
    std::mt19937_64 rng(42);
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {5, 5, 5});
    const lattice::LatticeDims& d = lattice.dims();
    const latticeskin::Vector<lattice::EmbeddingD> points = random_points(rng, d, 6);
    const control::DmffdSolver solver = make_solver(d, points);
    const latticeskin::Vector<glm::dvec3> displacements = random_displacements(rng, points.size());
    const latticeskin::Vector<glm::dvec3> control = displaced(solver, lattice, displacements);

    // Direct pseudo-inverse of the 6 x 125 weight matrix (SVD).
    const Eigen::MatrixXd a = dense_weights(d, points);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::MatrixXd expected = svd.solve(as_matrix(displacements));
    double difference = 0.0, norm = 0.0;
    for (std::size_t k = 0; k < control.size(); ++k) {
        for (int axis = 0; axis < 3; ++axis) {
            const double change = control[k][axis] - lattice.rest_points()[k][axis];
            difference = std::max(difference, std::abs(change - expected(Eigen::Index(k), axis)));
            norm = std::max(norm, std::abs(expected(Eigen::Index(k), axis)));
        }
    }
    CHECK(difference <= 1e-8 * norm);
    // And it reaches them.
    const Eigen::MatrixXd moved = a * expected;
    CHECK((moved - as_matrix(displacements)).norm() <= 1e-9);
}

// The weight matrix of a B-spline lattice is ill-conditioned: a control point near a corner of
// the lattice has weight at most 1/216 anywhere and far less at random points, so the exact
// least-squares control points are poorly determined (here |x| is in the thousands for a unit
// lattice) while the residual and the fit A x are well determined. Those are what is compared:
// the default regularization (1e-12) costs ~1e-9 of the residual and shifts the fit along the
// weakest directions by ~3e-5 of the cell size.
TEST_CASE("an over-determined request gives the least-squares residual of a direct solve") {
    std::mt19937_64 rng(43);
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {2.0, 1.0, 1.5}}, {5, 5, 5});
    const lattice::LatticeDims& d = lattice.dims();
    const latticeskin::Vector<lattice::EmbeddingD> points = random_points(rng, d, 400);
    const control::DmffdSolver solver = make_solver(d, points);
    CHECK(solver.overdetermined());
    CHECK(solver.active_control_point_count() == 125);
    control::DmffdWorkspace ws(solver);
    latticeskin::Vector<glm::dvec3> targets = images(lattice, lattice.rest_points(), points);
    for (glm::dvec3& t : targets)
        t += test::random_vector(rng, 0.2);
    latticeskin::Vector<glm::dvec3> control = rest_copy(lattice);
    REQUIRE(
        solver
            .apply_targets(std::span<const glm::dvec3>(targets), std::span<glm::dvec3>(control), ws)
            .ok());
    double residual = 0.0;
    const latticeskin::Vector<glm::dvec3> reached = images(lattice, control, points);
    for (std::size_t i = 0; i < points.size(); ++i)
        residual += glm::dot(reached[i] - targets[i], reached[i] - targets[i]);

    const Eigen::MatrixXd a = dense_weights(d, points);
    const Eigen::MatrixXd b = as_matrix(targets);
    const Eigen::MatrixXd x = a.colPivHouseholderQr().solve(b);
    const Eigen::MatrixXd fit = a * x;
    const double direct = (fit - b).squaredNorm();
    CHECK(direct > 0.1);  // the targets really cannot all be met
    CHECK(residual == doctest::Approx(direct).epsilon(1e-8));
    double worst = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const glm::dvec3 q(fit(Eigen::Index(i), 0), fit(Eigen::Index(i), 1),
                           fit(Eigen::Index(i), 2));
        worst = std::max(worst, glm::length(reached[i] - q) / lattice.cell_size(points[i].cell));
    }
    CHECK(worst <= 1e-4);
}

TEST_CASE("a larger regularization trades residual for a smaller change") {
    std::mt19937_64 rng(47);
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {2.0, 1.0, 1.5}}, {5, 5, 5});
    const lattice::LatticeDims& d = lattice.dims();
    const latticeskin::Vector<lattice::EmbeddingD> points = random_points(rng, d, 400);
    latticeskin::Vector<glm::dvec3> targets = images(lattice, lattice.rest_points(), points);
    for (glm::dvec3& t : targets)
        t += test::random_vector(rng, 0.2);
    double previous_norm = 1e300, previous_residual = 0.0;
    for (double regularization : {1e-12, 1e-9, 1e-6, 1e-3}) {
        const control::DmffdSolver solver = make_solver(d, points, {regularization});
        control::DmffdWorkspace ws(solver);
        latticeskin::Vector<glm::dvec3> control = rest_copy(lattice);
        REQUIRE(solver
                    .apply_targets(std::span<const glm::dvec3>(targets),
                                   std::span<glm::dvec3>(control), ws)
                    .ok());
        double norm = 0.0, residual = 0.0;
        for (std::size_t k = 0; k < control.size(); ++k) {
            const glm::dvec3 change = control[k] - lattice.rest_points()[k];
            norm += glm::dot(change, change);
        }
        const latticeskin::Vector<glm::dvec3> reached = images(lattice, control, points);
        for (std::size_t i = 0; i < points.size(); ++i)
            residual += glm::dot(reached[i] - targets[i], reached[i] - targets[i]);
        INFO("regularization " << regularization);
        CHECK(norm < previous_norm);
        CHECK(residual > previous_residual);
        previous_norm = norm;
        previous_residual = residual;
    }
}

// Tikhonov's solution never has a larger norm than the pseudo-inverse one, and its residual
// never is smaller; with the default regularization the residual agrees with the SVD's to 1e-9
// and the norm to 1e-6 (the weakest directions are damped by a few 1e-8).
TEST_CASE("a rank-deficient request gives the pseudo-inverse solution") {
    std::mt19937_64 rng(44);
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {5, 5, 5});
    const lattice::LatticeDims& d = lattice.dims();
    // 300 points on the plane u = 0.5 of the bottom cells: over-determined, yet only the
    // weighted sums along u are determined.
    latticeskin::Vector<lattice::EmbeddingD> points = random_points(rng, d, 300, 4);
    for (lattice::EmbeddingD& e : points)
        e.stu.z = 0.5;
    // And one point given twice with different displacements: they cannot both be met.
    points.push_back(points[0]);
    const control::DmffdSolver solver = make_solver(d, points);
    const latticeskin::Vector<glm::dvec3> displacements = random_displacements(rng, points.size());
    const latticeskin::Vector<glm::dvec3> control = displaced(solver, lattice, displacements);
    const Eigen::MatrixXd a = dense_weights(d, points);
    const Eigen::MatrixXd r = as_matrix(displacements);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
    CHECK(svd.rank() < Eigen::Index(solver.active_control_point_count()));
    const Eigen::MatrixXd pinv = svd.solve(r);
    Eigen::MatrixXd change(Eigen::Index(control.size()), 3);
    for (std::size_t k = 0; k < control.size(); ++k) {
        for (int axis = 0; axis < 3; ++axis)
            change(Eigen::Index(k), axis) = control[k][axis] - lattice.rest_points()[k][axis];
    }
    CHECK(change.norm() <= pinv.norm() * (1.0 + 1e-12));
    CHECK(change.norm() == doctest::Approx(pinv.norm()).epsilon(1e-6));
    const double residual = (a * change - r).squaredNorm(), best = (a * pinv - r).squaredNorm();
    CHECK(residual >= best * (1.0 - 1e-12));
    CHECK(residual == doctest::Approx(best).epsilon(1e-9));
    // The repeated point goes to the mean of its two requests.
    const glm::dvec3 moved = lattice::evaluate_ffd(d, control, points[0]) -
                             lattice::evaluate_ffd(d, lattice.rest_points(), points[0]);
    const glm::dvec3 mean = 0.5 * (displacements[0] + displacements.back());
    const Eigen::MatrixXd fit = a * pinv;
    const glm::dvec3 expected(fit(0, 0), fit(0, 1), fit(0, 2));
    CHECK(glm::length(moved - expected) <= 1e-6 * glm::length(mean));
}

TEST_CASE("thousands of copies of a few points: each goes to the mean of its requests") {
    std::mt19937_64 rng(48);
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {6, 6, 6});
    const lattice::LatticeDims& d = lattice.dims();
    const latticeskin::Vector<lattice::EmbeddingD> distinct = random_points(rng, d, 3);
    latticeskin::Vector<lattice::EmbeddingD> points;
    latticeskin::Vector<glm::dvec3> displacements;
    latticeskin::Vector<glm::dvec3> mean(distinct.size(), glm::dvec3(0.0));
    const int copies = 3000;
    for (int c = 0; c < copies; ++c) {
        for (std::size_t i = 0; i < distinct.size(); ++i) {
            points.push_back(distinct[i]);
            displacements.push_back(test::random_vector(rng, 0.1));
            mean[i] += displacements.back() / double(copies);
        }
    }
    const control::DmffdSolver solver = make_solver(d, points);
    CHECK(solver.overdetermined());
    const latticeskin::Vector<glm::dvec3> control = displaced(solver, lattice, displacements);
    for (std::size_t i = 0; i < distinct.size(); ++i) {
        const glm::dvec3 moved = lattice::evaluate_ffd(d, control, distinct[i]) -
                                 lattice::evaluate_ffd(d, lattice.rest_points(), distinct[i]);
        CHECK(glm::length(moved - mean[i]) <= 1e-6 * glm::length(mean[i]));
    }
    // A^T A has rank 3 and its rounding (3000 equal rows) exceeds the default regularization:
    // the solver raised it until the factorisation existed, and says so.
    CHECK(solver.regularization() > offline::DmffdOptions().regularization);
    CHECK(solver.regularization() <= 1e-6);
}

TEST_CASE("retargeting fits the lattice to a mesh-space result") {
    std::mt19937_64 rng(45);
    const lattice::Lattice lattice = test::twisted_lattice({6, 6, 7});
    const lattice::LatticeDims& d = lattice.dims();
    // The "simulator": vertices embedded in the lattice, moved by some other control points.
    latticeskin::Vector<glm::dvec3> truth = rest_copy(lattice);
    for (std::size_t k = 0; k < truth.size(); ++k)
        truth[k] += glm::dvec3(0.1 * std::sin(truth[k].z), 0.05 * truth[k].x * truth[k].y, 0.0);
    const latticeskin::Vector<lattice::EmbeddingD> embedded = random_points(rng, d, 3000);
    latticeskin::Vector<lattice::Embedding> vertices;
    for (const lattice::EmbeddingD& e : embedded)
        vertices.push_back(lattice::to_float(e));
    latticeskin::Vector<lattice::EmbeddingD> as_double;
    for (const lattice::Embedding& e : vertices)
        as_double.push_back({e.cell, glm::dvec3(e.stu)});
    Result<control::DmffdSolver> made =
        offline::build_dmffd_solver(d, std::span<const lattice::Embedding>(vertices));
    REQUIRE(made.ok());
    const control::DmffdSolver& solver = *made;
    CHECK(solver.overdetermined());
    control::DmffdWorkspace ws(solver);
    latticeskin::Vector<glm::vec3> targets;
    for (const glm::dvec3& q : images(lattice, truth, as_double))
        targets.push_back(glm::vec3(q));
    const latticeskin::Vector<glm::vec3> reference = lattice.rest_points_float();
    latticeskin::Vector<glm::vec3> out(reference.size());
    REQUIRE(control::retarget(solver, reference, targets, out, ws).ok());
    // The system is consistent: the retargeted lattice puts every vertex on its target (to
    // float precision), whether or not each control point is the one it came from.
    latticeskin::Vector<glm::dvec3> result(out.begin(), out.end());
    const latticeskin::Vector<glm::dvec3> fitted = images(lattice, result, as_double);
    const double size = test::lattice_size(lattice);
    double worst = 0.0;
    for (std::size_t i = 0; i < fitted.size(); ++i)
        worst = std::max(worst, glm::length(fitted[i] - glm::dvec3(targets[i])));
    CHECK(worst <= 1e-5 * size);
    // In place gives the same.
    latticeskin::Vector<glm::vec3> in_place = reference;
    REQUIRE(control::retarget(solver, in_place, targets, in_place, ws).ok());
    CHECK(in_place == out);
}

TEST_CASE("the DMFFD controller rides on its input and passes it through when disabled") {
    std::mt19937_64 rng(46);
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {3.0, 3.0, 3.0}}, {6, 6, 6});
    const lattice::LatticeDims& d = lattice.dims();
    latticeskin::Vector<lattice::EmbeddingD> handles = random_points(rng, d, 5);
    latticeskin::Vector<lattice::Embedding> handles_f;
    for (const lattice::EmbeddingD& e : handles)
        handles_f.push_back(lattice::to_float(e));
    Result<control::DmffdSolver> made =
        offline::build_dmffd_solver(d, std::span<const lattice::Embedding>(handles_f));
    REQUIRE(made.ok());
    auto solver = std::make_shared<const control::DmffdSolver>(std::move(made).value());

    control::DmffdController drag(solver, control::TargetMode::displacements);
    const glm::vec3 shift(0.25f, 0.5f, 0.0f);  // what the layers below did
    latticeskin::Vector<glm::vec3> displacements(handles.size(), glm::vec3(0.0f, 0.0f, 0.2f));
    REQUIRE(drag.set_targets(displacements).ok());
    latticeskin::Vector<glm::vec3> control = lattice.rest_points_float();
    for (glm::vec3& p : control)
        p += shift;
    REQUIRE(drag.update({1.0 / 60}, control).ok());
    for (const lattice::Embedding& e : handles_f) {
        const glm::vec3 q = lattice::evaluate_ffd(d, control, e);
        const glm::vec3 rest = lattice::evaluate_ffd(d, lattice.rest_points_float(), e);
        CHECK(glm::length(q - (rest + shift + glm::vec3(0.0f, 0.0f, 0.2f))) <= 1e-5f);
    }

    control::DmffdController pin(solver, control::TargetMode::positions);
    CHECK(!pin.enabled());  // no targets yet
    latticeskin::Vector<glm::vec3> untouched = lattice.rest_points_float();
    REQUIRE(pin.update({1.0 / 60}, untouched).ok());
    CHECK(untouched == lattice.rest_points_float());
    latticeskin::Vector<glm::vec3> targets(handles.size(), glm::vec3(1.5f));
    REQUIRE(pin.set_targets(targets).ok());
    REQUIRE(pin.update({1.0 / 60}, control).ok());
    for (const lattice::Embedding& e : handles_f)
        CHECK(glm::length(lattice::evaluate_ffd(d, control, e) - glm::vec3(1.5f)) <= 1e-5f);
    pin.set_enabled(false);
    untouched = lattice.rest_points_float();
    REQUIRE(pin.update({1.0 / 60}, untouched).ok());
    CHECK(untouched == lattice.rest_points_float());
}

TEST_CASE("bad DMFFD input is an error, not garbage") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {4, 4, 4});
    const lattice::LatticeDims& d = lattice.dims();
    CHECK(
        offline::build_dmffd_solver(d, std::span<const lattice::EmbeddingD>()).status().message() ==
        "DMFFD: no points to steer");
    const lattice::EmbeddingD outside[] = {{0, {0.5, 0.5, 0.5}}, {}};
    CHECK(offline::build_dmffd_solver(d, outside).status().message() ==
          "DMFFD: points[1] is outside the lattice, no control point moves it");
    const lattice::EmbeddingD bad_cell[] = {{1, {0.5, 0.5, 0.5}}};
    CHECK(!offline::build_dmffd_solver(d, bad_cell).ok());
    const lattice::EmbeddingD bad_stu[] = {{0, {0.5, std::nan(""), 0.5}}};
    CHECK(!offline::build_dmffd_solver(d, bad_stu).ok());
    const latticeskin::Vector<lattice::EmbeddingD> too_many((std::size_t(1) << 18) + 1,
                                                            {0, {0.5, 0.5, 0.5}});
    CHECK(offline::build_dmffd_solver(d, too_many).status().message() ==
          "DMFFD: 262145 points, at most 262144 per solver");
    const lattice::EmbeddingD good[] = {{0, {0.5, 0.5, 0.5}}, {0, {0.0, 1.0, 0.25}}};
    CHECK(!offline::build_dmffd_solver(d, good, {-1.0}).ok());

    const control::DmffdSolver solver = make_solver(d, good);
    control::DmffdWorkspace ws(solver);
    latticeskin::Vector<glm::dvec3> control = rest_copy(lattice);
    const latticeskin::Vector<glm::dvec3> nan_target = {glm::dvec3(0.0), glm::dvec3(std::nan(""))};
    CHECK(solver
              .apply_targets(std::span<const glm::dvec3>(nan_target),
                             std::span<glm::dvec3>(control), ws)
              .message() == "DMFFD: a target is not finite");
    const latticeskin::Vector<glm::dvec3> one(1);
    CHECK(!solver
               .apply_displacements(std::span<const glm::dvec3>(one),
                                    std::span<glm::dvec3>(control), ws)
               .ok());
    const control::DmffdSolver other =
        make_solver(d, std::span<const lattice::EmbeddingD>(good, 1));
    control::DmffdWorkspace other_ws(other);
    const latticeskin::Vector<glm::dvec3> two(2);
    CHECK(solver
              .apply_displacements(std::span<const glm::dvec3>(two), std::span<glm::dvec3>(control),
                                   other_ws)
              .message() == "DMFFD: the workspace was made for another solver");
    // Without regularization a well-posed request is solved exactly; the same point twice
    // (a singular A A^T) needs the default.
    CHECK(offline::build_dmffd_solver(d, good, {0.0}).ok());
    const lattice::EmbeddingD twice[] = {{0, {0.5, 0.5, 0.5}}, {0, {0.5, 0.5, 0.5}}};
    CHECK(offline::build_dmffd_solver(d, twice).ok());
}
