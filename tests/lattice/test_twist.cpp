// A cylinder lattice around a limb follows a twist of it (scenarios/twist.h): with every control
// point twisted, each layer of the lattice is rotated rigidly, so Eq. 1 at height u in a cell is
// the cross-section rotated and scaled by w(u) = sum_l B_l(u) exp(i phi_(c+l)) (phi_k the twist
// of layer k): a closed form the deformed tube must match, with round cross-sections. The box the
// character layer fits around the tilted limb, with as many control points, cuts the limb
// obliquely and does not keep them round.
#include <cmath>
#include <complex>
#include <vector>

#include <doctest/doctest.h>

#include <glm/geometric.hpp>

#include <latticeskin/lattice/bspline.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/scenarios/twist.h>

using namespace latticeskin;

TEST_CASE("a cylinder lattice around a tilted limb follows its twist as the closed form says") {
    const scenarios::TwistedTube tube;
    const lattice::LatticeDims dims{4, 6, 13};
    Result<lattice::Lattice> made = scenarios::tube_cylinder_lattice(tube, dims);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    const lattice::Lattice& cylinder = *made;
    std::vector<glm::dvec3> twisted(cylinder.rest_points().begin(), cylinder.rest_points().end());
    for (glm::dvec3& p : twisted)
        p = scenarios::twist_point(tube, p);

    // Layer k of the control points lies at height (k - 1) * spacing (generators.h).
    const double spacing = tube.length / (dims.nz - 3);
    const latticeskin::Vector<glm::dvec3> samples = scenarios::tube_surface(tube, 40, 40);
    double worst = 0.0;
    for (const glm::dvec3& x : samples) {
        const lattice::EmbedResult e = lattice::embed_point(cylinder, x);
        REQUIRE(e.outcome == lattice::EmbedOutcome::inside);
        const glm::dvec3 q = lattice::evaluate_ffd(cylinder.dims(), twisted, e.embedding);

        const double along = glm::dot(x, tube.axis);
        const double cell = std::min(std::floor(along / spacing), double(dims.nz - 4));
        double b[4];
        lattice::bspline_basis(along / spacing - cell, b);
        std::complex<double> w(0.0);
        for (int l = 0; l < 4; ++l)
            w += b[l] * std::polar(1.0, tube.twist * (cell + l - 1.0) * spacing / tube.length);
        const glm::dvec3 across = x - along * tube.axis;
        const glm::dvec3 expected =
            along * tube.axis + w.real() * across + w.imag() * glm::cross(tube.axis, across);
        worst = std::max(worst, glm::length(q - expected) / tube.radius);
    }
    CHECK(worst < 1e-12);

    const Result<scenarios::TwistFit> on_cylinder = scenarios::measure_twist(cylinder, tube);
    REQUIRE_MESSAGE(on_cylinder.ok(), on_cylinder.status().message());
    const Result<lattice::Lattice> box =
        scenarios::tube_box_lattice(tube, cylinder.dims().point_count());
    REQUIRE_MESSAGE(box.ok(), box.status().message());
    CHECK(box->dims().point_count() <= cylinder.dims().point_count());
    const Result<scenarios::TwistFit> on_box = scenarios::measure_twist(*box, tube);
    REQUIRE_MESSAGE(on_box.ok(), on_box.status().message());
    MESSAGE("twist " << tube.twist << " rad: cylinder " << on_cylinder->lattice << " max "
                     << on_cylinder->max_deviation << " R, roundness " << on_cylinder->roundness
                     << " R; box " << on_box->lattice << " max " << on_box->max_deviation
                     << " R, roundness " << on_box->roundness << " R; retargeted: cylinder "
                     << on_cylinder->retarget_max_deviation << " R, box "
                     << on_box->retarget_max_deviation << " R");
    // Rigid layers: the cross-sections stay circles, only their radius shrinks by |w|.
    CHECK(on_cylinder->roundness < 1e-9);
    CHECK(on_box->roundness > 1e-5);
    CHECK(on_cylinder->max_deviation < on_box->max_deviation);
    // The retargeted fit undoes most of the layer blend's shrinkage.
    CHECK(on_cylinder->retarget_max_deviation < 0.01 * on_cylinder->max_deviation);
}
