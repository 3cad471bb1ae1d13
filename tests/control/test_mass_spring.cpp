// Mass-spring controller (§6.4): topology, static equilibrium under gravity, energy decay, long-run
// stability at the stiffest preset, determinism, frame-rate independence, jiggle that settles.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/control/mass_spring.h>

#include "control_fixtures.h"

using namespace latticeskin;

namespace {

constexpr double two_pi = 6.28318530717958647692;

std::shared_ptr<const control::SpringNetwork> make_network(
    const lattice::Lattice& lattice, const control::MassSpringParams& params,
    std::span<const std::uint32_t> pinned = {}) {
    Result<control::SpringNetwork> made = control::SpringNetwork::create(lattice, params, pinned);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::make_shared<const control::SpringNetwork>(std::move(made).value());
}

// Neighbour pairs (a < b) of the lattice grid, found by brute force: grid offsets in {-1,0,1}^3
// with 1 (edges), 2 (face diagonals) or 3 (body diagonals) non-zero components.
struct Pair {
    std::size_t a, b;
    double rest;
};
latticeskin::Vector<Pair> neighbour_pairs(const lattice::Lattice& lattice, int max_nonzero) {
    const lattice::LatticeDims& d = lattice.dims();
    latticeskin::Vector<Pair> pairs;
    for (std::uint32_t k = 0; k < d.nz; ++k)
        for (std::uint32_t j = 0; j < d.ny; ++j)
            for (std::uint32_t i = 0; i < d.nx; ++i)
                for (int dk = -1; dk <= 1; ++dk)
                    for (int dj = -1; dj <= 1; ++dj)
                        for (int di = -1; di <= 1; ++di) {
                            const int nonzero = (di != 0) + (dj != 0) + (dk != 0);
                            const long ni = long(i) + di, nj = long(j) + dj, nk = long(k) + dk;
                            if (nonzero == 0 || nonzero > max_nonzero || ni < 0 || nj < 0 ||
                                nk < 0 || ni >= d.nx || nj >= d.ny || nk >= d.nz)
                                continue;
                            const std::size_t a = d.point_index(i, j, k);
                            const std::size_t b = d.point_index(
                                std::uint32_t(ni), std::uint32_t(nj), std::uint32_t(nk));
                            if (b > a) {
                                pairs.push_back({a, b,
                                                 glm::length(lattice.rest_points()[b] -
                                                             lattice.rest_points()[a])});
                            }
                        }
    return pairs;
}

int nonzero_of(control::SpringSet set) {
    return set == control::SpringSet::edges                      ? 1
           : set == control::SpringSet::edges_and_face_diagonals ? 2
                                                                 : 3;
}

// Total energy with the anchors at `anchors`: kinetic (world frame) + springs + anchors +
// gravity, from the parameters alone (conserved up to damping while the anchors stand still).
double energy(std::span<const Pair> springs, const control::MassSpringParams& p,
              const control::MassSpringController& c, std::span<const glm::dvec3> anchors) {
    const double m = p.mass, w = two_pi * p.spring_frequency, wa = two_pi * p.anchor_frequency;
    const double k = m * w * w, ka = m * wa * wa;
    double e = 0.0;
    const auto x = c.positions();
    const auto v = c.velocities();
    for (std::size_t i = 0; i < x.size(); ++i) {
        e += 0.5 * m * glm::dot(v[i], v[i]) - m * glm::dot(p.gravity, x[i]);
        e += 0.5 * ka * glm::dot(x[i] - anchors[i], x[i] - anchors[i]);
    }
    for (const Pair& s : springs) {
        const double stretch = glm::length(x[s.b] - x[s.a]) - s.rest;
        e += 0.5 * k * stretch * stretch;
    }
    return e;
}

}  // namespace

TEST_CASE("the network has one spring per neighbour pair and a stable step") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 2.0, 1.5}}, {5, 6, 7});
    const std::size_t nx = 5, ny = 6, nz = 7;
    const std::size_t edges = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1);
    const std::size_t faces =
        2 * ((nx - 1) * (ny - 1) * nz + (nx - 1) * ny * (nz - 1) + nx * (ny - 1) * (nz - 1));
    const std::size_t bodies = 4 * (nx - 1) * (ny - 1) * (nz - 1);
    for (control::SpringSet set :
         {control::SpringSet::edges, control::SpringSet::edges_and_face_diagonals,
          control::SpringSet::all}) {
        control::MassSpringParams p;
        p.springs = set;
        const auto network = make_network(lattice, p);
        const std::size_t expected = set == control::SpringSet::edges ? edges
                                     : set == control::SpringSet::edges_and_face_diagonals
                                         ? edges + faces
                                         : edges + faces + bodies;
        CHECK(network->springs().size() == expected);
        const latticeskin::Vector<Pair> pairs = neighbour_pairs(lattice, nonzero_of(set));
        REQUIRE(pairs.size() == expected);
        latticeskin::Vector<std::pair<std::size_t, std::size_t>> mine, theirs;
        for (const control::Spring& s : network->springs()) {
            CHECK(s.a < s.b);
            mine.emplace_back(s.a, s.b);
        }
        for (const Pair& q : pairs)
            theirs.emplace_back(q.a, q.b);
        std::sort(mine.begin(), mine.end());
        std::sort(theirs.begin(), theirs.end());
        CHECK(mine == theirs);

        // h divides the base step, and h^2 w^2 + 2 h g <= 4 with the Gershgorin bounds of an
        // interior mass (degree 6, 18 or 26).
        const double degree = set == control::SpringSet::edges ? 6
                              : set == control::SpringSet::all ? 26
                                                               : 18;
        const double w = two_pi * p.spring_frequency, wa = two_pi * p.anchor_frequency;
        const double w2 = 2 * degree * w * w + wa * wa;
        const double g =
            2 * degree * 2 * p.spring_damping_ratio * w + 2 * p.anchor_damping_ratio * wa;
        const double h = network->time_step();
        const double ratio = p.base_time_step / h;
        CHECK(ratio == doctest::Approx(std::round(ratio)).epsilon(1e-12));
        CHECK(h * h * w2 + 2 * h * g <= 4.0);
        CHECK(network->stiffness() == doctest::Approx(p.mass * w * w));
    }
}

TEST_CASE("a hanging lattice converges to static equilibrium: spring forces balance gravity") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {4, 4, 4});
    const lattice::LatticeDims& d = lattice.dims();
    control::MassSpringParams p;
    p.gravity = {0.0, -9.81, 0.0};
    p.anchor_frequency = 0.0;  // hangs from its pinned top layer only
    p.spring_damping_ratio = 1.0;
    p.springs = control::SpringSet::all;
    latticeskin::Vector<std::uint32_t> top;
    for (std::uint32_t k = 0; k < d.nz; ++k)
        for (std::uint32_t i = 0; i < d.nx; ++i)
            top.push_back(static_cast<std::uint32_t>(d.point_index(i, d.ny - 1, k)));
    control::MassSpringController hanging(make_network(lattice, p, top));
    const latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float();
    latticeskin::Vector<glm::vec3> out(rest.size());
    for (int frame = 0; frame < 60 * 20; ++frame) {
        out = rest;
        REQUIRE(hanging.update({1.0 / 60}, out).ok());
    }
    const double w = two_pi * p.spring_frequency, k = p.mass * w * w;
    latticeskin::Vector<glm::dvec3> force(rest.size(), p.mass * p.gravity);
    const auto x = hanging.positions();
    for (const Pair& s : neighbour_pairs(lattice, 3)) {
        const glm::dvec3 dx = x[s.b] - x[s.a];
        const double length = glm::length(dx);
        const glm::dvec3 f = k * (length - s.rest) * dx / length;
        force[s.a] += f;
        force[s.b] -= f;
    }
    const double weight = p.mass * 9.81;
    double worst = 0.0, sag = 0.0;
    for (std::size_t i = 0; i < rest.size(); ++i) {
        if (std::find(top.begin(), top.end(), i) != top.end()) continue;
        worst = std::max(worst, glm::length(force[i]) / weight);
        sag = std::max(sag, double(rest[i].y) - x[i].y);
    }
    CHECK(worst <= 1e-6);
    CHECK(sag > 1e-3);  // it really hangs
    for (std::uint32_t index : top)
        CHECK(glm::length(x[index] - glm::dvec3(rest[index])) == 0.0);
}

TEST_CASE("with damping the energy decreases over every window of 10 steps") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {5, 5, 5});
    std::mt19937_64 rng(51);
    for (control::MassSpringPreset preset :
         {control::MassSpringPreset::soft, control::MassSpringPreset::medium,
          control::MassSpringPreset::stiff}) {
        for (bool with_gravity : {false, true}) {
            control::MassSpringParams p = control::mass_spring_preset(preset);
            if (with_gravity) p.gravity = {0.0, -9.81, 0.0};
            INFO("preset " << int(preset) << ", gravity " << with_gravity);
            control::MassSpringController c(make_network(lattice, p));
            const latticeskin::Vector<Pair> springs =
                neighbour_pairs(lattice, nonzero_of(p.springs));
            const double h = c.network().time_step();
            const latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float();
            const latticeskin::Vector<glm::dvec3> anchors(rest.begin(), rest.end());
            latticeskin::Vector<glm::vec3> out = rest;
            REQUIRE(c.update({0.0}, out).ok());
            // A kick of random forces, then free motion (the anchors stand still).
            for (glm::dvec3& f : c.external_forces())
                f = test::random_vector(rng, 20.0 * p.mass);
            for (int s = 0; s < 10; ++s) {
                out = rest;
                REQUIRE(c.update({h}, out).ok());
            }
            std::fill(c.external_forces().begin(), c.external_forces().end(), glm::dvec3(0.0));
            latticeskin::Vector<double> e;
            for (int s = 0; s < 2000; ++s) {
                e.push_back(energy(springs, p, c, anchors));
                out = rest;
                REQUIRE(c.update({h}, out).ok());
            }
            CHECK(c.steps_taken() == 2010);
            // Until the energy is within 1e-9 of where it ends (the equilibrium), after which
            // differences are rounding.
            const double settled = e.back() + 1e-9 * (e.front() - e.back());
            int violations = 0, windows = 0;
            for (std::size_t s = 0; s + 10 < e.size() && e[s + 10] > settled; ++s, ++windows)
                violations += e[s + 10] < e[s] ? 0 : 1;
            CHECK(violations == 0);
            CHECK(windows >= 400);
            CHECK(e.back() < e.front());
        }
    }
}

TEST_CASE("the stiffest preset stays stable for 10,000 steps at 60 Hz while driven") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {4, 4, 4});
    const control::MassSpringParams p =
        control::mass_spring_preset(control::MassSpringPreset::stiff);
    control::MassSpringController c(make_network(lattice, p));
    const auto rest = lattice.rest_points();
    latticeskin::Vector<glm::vec3> driven(rest.size()), out(rest.size());
    auto drive = [&](double t) {
        const glm::dmat4 m =
            glm::translate(glm::dmat4(1.0), {0.0, 0.3 * std::sin(two_pi * 1.3 * t), 0.0}) *
            glm::rotate(glm::dmat4(1.0), 0.8 * std::sin(two_pi * 0.7 * t),
                        glm::dvec3(0.0, 1.0, 0.0));
        for (std::size_t i = 0; i < rest.size(); ++i)
            driven[i] = glm::vec3(glm::dvec3(m * glm::dvec4(rest[i], 1.0)));
    };
    // Energy with the anchors where the drive puts them this frame (kinetic in the world frame).
    const latticeskin::Vector<Pair> springs = neighbour_pairs(lattice, nonzero_of(p.springs));
    latticeskin::Vector<glm::dvec3> anchors(rest.size());
    double lag[2] = {0.0, 0.0}, peak_energy[2] = {0.0, 0.0};
    bool finite = true;
    const int frames = 10000;
    for (int frame = 0; frame < frames; ++frame) {
        drive(frame / 60.0);
        out = driven;
        REQUIRE(c.update({1.0 / 60}, out).ok());
        const int half = frame < frames / 2 ? 0 : 1;
        for (std::size_t i = 0; i < out.size(); ++i) {
            finite = finite && std::isfinite(out[i].x) && std::isfinite(out[i].y) &&
                     std::isfinite(out[i].z);
            lag[half] = std::max(lag[half], double(glm::length(out[i] - driven[i])));
            anchors[i] = glm::dvec3(driven[i]);
        }
        const double e = energy(springs, p, c, anchors);
        finite = finite && std::isfinite(e);
        peak_energy[half] = std::max(peak_energy[half], e);
    }
    CHECK(finite);
    CHECK(c.steps_taken() ==
          std::uint64_t(frames) * std::uint64_t(std::llround(1.0 / 60 / c.network().time_step())));
    // The lag behind the drive stays small, and neither it nor the energy grows.
    CHECK(lag[0] > 0.0);
    CHECK(lag[0] < 0.1);
    CHECK(lag[1] <= 1.05 * lag[0]);
    CHECK(peak_energy[1] <= 1.05 * peak_energy[0]);
    // And the free lattice then loses its energy.
    const double before = energy(springs, p, c, anchors);
    for (int frame = 0; frame < 600; ++frame) {
        out = driven;
        REQUIRE(c.update({1.0 / 60}, out).ok());
    }
    CHECK(energy(springs, p, c, anchors) < 1e-6 * before);
}

TEST_CASE("two runs are bit-identical, and reset starts over") {
    const lattice::Lattice lattice = test::twisted_lattice({5, 5, 6});
    const control::MassSpringParams p;
    const auto network = make_network(lattice, p);
    auto run = [&](control::MassSpringController& c) {
        std::mt19937_64 rng(52);
        const latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float();
        latticeskin::Vector<glm::vec3> out(rest.size());
        for (int frame = 0; frame < 300; ++frame) {
            for (glm::dvec3& f : c.external_forces())
                f = frame < 30 ? test::random_vector(rng, 5.0) : glm::dvec3(0.0);
            const glm::vec3 shift(0.2f * std::sin(0.1f * float(frame)), 0.0f, 0.0f);
            for (std::size_t i = 0; i < rest.size(); ++i)
                out[i] = rest[i] + shift;
            REQUIRE(c.update({1.0 / 60}, out).ok());
        }
        return out;
    };
    control::MassSpringController first(network), second(network);
    const latticeskin::Vector<glm::vec3> a = run(first), b = run(second);
    REQUIRE(a.size() == b.size());
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec3)) == 0);
    CHECK(std::memcmp(first.positions().data(), second.positions().data(),
                      first.positions().size_bytes()) == 0);
    CHECK(std::memcmp(first.velocities().data(), second.velocities().data(),
                      first.velocities().size_bytes()) == 0);
    first.reset();
    const latticeskin::Vector<glm::vec3> again = run(first);
    CHECK(std::memcmp(a.data(), again.data(), a.size() * sizeof(glm::vec3)) == 0);
}

TEST_CASE("while the driven positions stand still the motion does not depend on the frame rate") {
    // With the driven positions still, every step has the same anchors and no anchor velocity,
    // so the state after n steps is the same whatever frames the steps were grouped into. The
    // frame rate then only decides how many steps a frame's end has reached: the accumulator
    // must take floor(t / h) steps by time t (never one too many, never one lost to rounding),
    // so a frame's end lags the wall clock by less than one step h and its state is, bit for
    // bit, the reference's after that many steps. 30, 60 and 120 Hz frames hold whole numbers
    // of steps; 50 and 144 Hz frames do not (a 1/50 s frame is 4.8 base steps, a 1/144 s one
    // 1.67), so they exercise the carried remainder. After one second every rate has taken
    // exactly 1/h steps and all agree bit for bit.
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {5, 5, 5});
    control::MassSpringParams p;
    p.gravity = {0.0, -9.81, 0.0};
    const auto network = make_network(lattice, p);
    const double h = network->time_step();
    const auto steps_per_second = std::uint64_t(std::llround(1.0 / h));
    REQUIRE(std::abs(double(steps_per_second) * h - 1.0) < 1e-12);
    const latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float();
    auto start = [&] {
        auto c = std::make_unique<control::MassSpringController>(network);
        c->external_forces()[7] = {3.0, 0.0, 1.0};
        return c;
    };

    // The reference: one step per update, the state after every step.
    latticeskin::Vector<latticeskin::Vector<glm::dvec3>> reference;
    {
        const auto c = start();
        latticeskin::Vector<glm::vec3> out = rest;
        REQUIRE(c->update({0.0}, out).ok());  // takes no step: the state is the driven one
        reference.emplace_back(c->positions().begin(), c->positions().end());
        for (std::uint64_t s = 1; s <= steps_per_second; ++s) {
            out = rest;
            REQUIRE(c->update({h}, out).ok());
            REQUIRE(c->steps_taken() == s);
            reference.emplace_back(c->positions().begin(), c->positions().end());
        }
    }

    for (const int fps : {30, 50, 60, 120, 144}) {
        INFO(fps, " Hz");
        const auto c = start();
        latticeskin::Vector<glm::vec3> out(rest.size());
        int lagging = 0, mismatched = 0;
        for (int frame = 1; frame <= fps; ++frame) {
            out = rest;
            REQUIRE(c->update({1.0 / fps}, out).ok());
            // floor(t / h) in exact rational arithmetic: t / h = frame * steps_per_second / fps.
            const std::uint64_t expected = std::uint64_t(frame) * steps_per_second / fps;
            if (c->steps_taken() != expected) ++lagging;
            const latticeskin::Vector<glm::dvec3>& truth =
                reference[std::min(c->steps_taken(), std::uint64_t(reference.size() - 1))];
            if (std::memcmp(c->positions().data(), truth.data(), c->positions().size_bytes()) != 0)
                ++mismatched;
        }
        CHECK(lagging == 0);
        CHECK(mismatched == 0);
        CHECK(c->steps_taken() == steps_per_second);
        CHECK(std::memcmp(c->positions().data(), reference.back().data(),
                          c->positions().size_bytes()) == 0);
    }
}

TEST_CASE("a jiggle: the lattice lags, overshoots and settles on its driven position") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {5, 5, 5});
    const auto rest = lattice.rest_points();
    const std::uint32_t pinned[] = {0};
    control::MassSpringController c(make_network(lattice, control::MassSpringParams(), pinned));
    latticeskin::Vector<glm::vec3> driven(rest.size()), out(rest.size());
    double lag = 0.0, overshoot = 0.0, residual = 0.0;
    const std::size_t centre = lattice.dims().point_index(2, 2, 2);
    for (int frame = 0; frame < 60 * 6; ++frame) {
        const double t = frame / 60.0;
        const double shift = std::min(t / 0.25, 1.0);  // moves by 1 in a quarter second, stops
        for (std::size_t i = 0; i < rest.size(); ++i)
            driven[i] = glm::vec3(rest[i] + glm::dvec3(shift, 0.0, 0.0));
        out = driven;
        REQUIRE(c.update({1.0 / 60}, out).ok());
        const double offset = double(out[centre].x) - double(driven[centre].x);
        if (t <= 0.25) lag = std::max(lag, -offset);
        if (t > 0.25) overshoot = std::max(overshoot, offset);
        // Pinned control points follow their driven position.
        CHECK(glm::length(out[0] - driven[0]) <= 1e-6f);
        residual = 0.0;
        for (std::size_t i = 0; i < rest.size(); ++i)
            residual = std::max(residual, glm::length(c.positions()[i] - glm::dvec3(driven[i])));
    }
    CHECK(lag > 0.01);
    CHECK(overshoot > 0.01);
    CHECK(residual <= 1e-5);
}

TEST_CASE("bad mass-spring input is an error and leaves the state alone") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {4, 4, 4});
    control::MassSpringParams bad;
    bad.mass = 0.0;
    CHECK(!control::SpringNetwork::create(lattice, bad).ok());
    bad = {};
    bad.spring_frequency = std::nan("");
    CHECK(!control::SpringNetwork::create(lattice, bad).ok());
    bad = {};
    bad.gravity.y = INFINITY;
    CHECK(control::SpringNetwork::create(lattice, bad).status().message() ==
          "mass-spring: gravity is not finite");
    bad = {};
    bad.anchor_damping_ratio = -1.0;
    CHECK(!control::SpringNetwork::create(lattice, bad).ok());
    bad = {};
    bad.max_steps_per_update = 0;
    CHECK(!control::SpringNetwork::create(lattice, bad).ok());
    const std::uint32_t pinned[] = {3, 64};
    CHECK(control::SpringNetwork::create(lattice, {}, pinned).status().message() ==
          "mass-spring: pinned[1] = 64 is not a control point of the 4x4x4 lattice");

    control::MassSpringController c(make_network(lattice, {}));
    latticeskin::Vector<glm::vec3> out = lattice.rest_points_float();
    REQUIRE(c.update({1.0 / 60}, out).ok());
    const latticeskin::Vector<glm::dvec3> before(c.positions().begin(), c.positions().end());
    out[5].y = NAN;
    CHECK(c.update({1.0 / 60}, out).message() ==
          "mass-spring: control point 5: driven position or external force is not finite");
    CHECK(!c.update({-1.0}, out).ok());
    latticeskin::Vector<glm::vec3> short_buffer(10);
    CHECK(!c.update({1.0 / 60}, short_buffer).ok());
    CHECK(std::equal(before.begin(), before.end(), c.positions().begin()));
}
