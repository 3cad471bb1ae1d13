// The FEM controller (§6.5): the voxel tetrahedra, a cantilever's static deflection under
// gravity against beam theory, co-rotation (rigid motions cost no strain), retargeting through
// DMFFD, determinism and input errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/control/fem.h>
#include <latticeskin/control/fem_builder.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/fem_body_builder.h>
#include <latticeskin/scenarios/shapes.h>

#include "control_fixtures.h"

using namespace latticeskin;

namespace {

control::TetMesh voxelise(const scenarios::TriangleMesh& surface, double cell_size,
                          std::uint32_t max_nodes = 100000) {
    Result<control::TetMesh> mesh =
        control::voxel_tetrahedra(surface.positions, surface.indices, {cell_size, max_nodes});
    REQUIRE_MESSAGE(mesh.ok(), mesh.status().message());
    return std::move(mesh).value();
}

double total_volume(const control::TetMesh& mesh) {
    double volume = 0.0;
    for (const control::Tetrahedron& t : mesh.tetrahedra) {
        const glm::dvec3 x0 = mesh.nodes[t[0]];
        const double det = glm::determinant(
            glm::dmat3(mesh.nodes[t[1]] - x0, mesh.nodes[t[2]] - x0, mesh.nodes[t[3]] - x0));
        CHECK(det > 0.0);
        volume += det / 6.0;
    }
    return volume;
}

// A box lattice around the mesh's nodes, padded by `padding` of their extent on every side.
lattice::Lattice lattice_around(const control::TetMesh& mesh, const lattice::LatticeDims& dims,
                                double padding = 0.1) {
    lattice::Aabb box;
    for (const glm::dvec3& p : mesh.nodes)
        box.extend(p);
    const glm::dvec3 pad = padding * box.extent();
    return test::box_lattice({box.min - pad, box.max + pad}, dims);
}

std::shared_ptr<const control::FemBody> make_body(
    const lattice::Lattice& lattice, const control::TetMesh& mesh,
    std::span<const std::uint32_t> pinned, const control::FemParams& params,
    double regularization = control::fem_retarget_regularization) {
    Result<control::FemBody> body = offline::build_fem_body(lattice, mesh.nodes, mesh.tetrahedra,
                                                            pinned, params, {regularization});
    REQUIRE_MESSAGE(body.ok(), body.status().message());
    return std::make_shared<const control::FemBody>(std::move(body).value());
}

struct Cantilever {
    double length = 1.0, side = 0.1;  // along x; square cross-section in y and z
    double deflection_at(double x, const control::FemParams& p) const {
        // Timoshenko beam under its own weight q, clamped at x = 0: bending plus shear.
        const double q = p.density * -p.gravity.y * side * side;
        const double e = p.youngs_modulus, g = e / (2.0 * (1.0 + p.poisson_ratio));
        const double inertia = side * side * side * side / 12.0, shear_factor = 5.0 / 6.0;
        const double bending =
            q * x * x * (6.0 * length * length - 4.0 * length * x + x * x) / (24.0 * e * inertia);
        const double shear = q * (length * x - 0.5 * x * x) / (shear_factor * g * side * side);
        return bending + shear;
    }
};

// The bar's centre line at rest after settling: the largest relative error of the deflection
// at x in [L/4, L] against the closed form, and the tip's computed / closed-form ratio.
struct BeamResult {
    double worst_relative_error = 0.0;
    double tip_ratio = 0.0;
};

BeamResult settle_cantilever(std::uint32_t cubes_across) {
    const Cantilever beam;
    const scenarios::TriangleMesh surface =
        scenarios::make_box(glm::dvec3(0.0), glm::dvec3(beam.length, beam.side, beam.side));
    const double diagonal = glm::length(glm::dvec3(beam.length, beam.side, beam.side));
    const control::TetMesh mesh = voxelise(surface, beam.side / cubes_across / diagonal);
    const lattice::Lattice lattice = lattice_around(mesh, {8, 4, 4}, 0.5);
    latticeskin::Vector<std::uint32_t> clamped;
    for (std::uint32_t i = 0; i < mesh.nodes.size(); ++i)
        if (mesh.nodes[i].x == 0.0) clamped.push_back(i);
    control::FemParams params;
    params.youngs_modulus = 1.5e8;  // tip deflection about 1% of the length: small strains
    params.poisson_ratio = 0.3;
    params.density = 1000.0;
    params.time_step = 0.05;  // long steps: backward Euler heads straight for equilibrium
    params.mass_damping = 20.0;
    params.stiffness_damping = 0.0;
    params.max_solver_iterations = 5000;
    params.solver_tolerance = 1e-9;
    auto body = make_body(lattice, mesh, clamped, params);
    control::FemSimulation simulation(body);
    const latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float();
    double speed = 1.0;
    for (int step = 0; step < 2000 && speed > 1e-9; ++step) {
        REQUIRE(simulation.advance(params.time_step, rest).ok());
        speed = 0.0;
        for (const glm::dvec3& v : simulation.velocities())
            speed = std::max(speed, glm::length(v));
    }
    CHECK(speed <= 1e-9);  // settled: the static equilibrium f(x) + M g = 0

    BeamResult result;
    for (std::uint32_t i = 0; i < mesh.nodes.size(); ++i) {
        const glm::dvec3 rest_position = mesh.nodes[i];
        if (std::abs(rest_position.y - 0.5 * beam.side) > 1e-9 ||
            std::abs(rest_position.z - 0.5 * beam.side) > 1e-9 ||
            rest_position.x < 0.25 * beam.length - 1e-9)
            continue;
        const double computed = rest_position.y - simulation.positions()[i].y;
        const double expected = beam.deflection_at(rest_position.x, params);
        result.worst_relative_error =
            std::max(result.worst_relative_error, std::abs(computed - expected) / expected);
        if (std::abs(rest_position.x - beam.length) < 1e-9) result.tip_ratio = computed / expected;
    }
    return result;
}

}  // namespace

// Linear tetrahedra are too stiff in bending (the constant-strain element locks in shear), so
// a coarse bar bends less than beam theory says; the error shrinks as the mesh is refined. The
// stated bound: with 6 cubes across the deflection along [L/4, L] is within 15% of the
// Timoshenko closed form, never above it, and each refinement (2, 4, 6 cubes across) cuts the
// worst error by at least a factor 1.5 (measured: 50%, 22%, 13%).
TEST_CASE("FEM: a cantilever under gravity settles at the closed-form beam deflection") {
    latticeskin::Vector<BeamResult> results;
    for (std::uint32_t across : {2u, 4u, 6u}) {
        results.push_back(settle_cantilever(across));
        std::printf(
            "cantilever, %u cubes across: tip at %.4f of the Timoshenko deflection, "
            "worst error %.4f\n",
            across, results.back().tip_ratio, results.back().worst_relative_error);
        CHECK(results.back().tip_ratio > 0.0);
        CHECK(results.back().tip_ratio <= 1.0);
    }
    CHECK(results[2].worst_relative_error < 0.15);
    CHECK(results[0].worst_relative_error > 1.5 * results[1].worst_relative_error);
    CHECK(results[1].worst_relative_error > 1.5 * results[2].worst_relative_error);
}

// The faces of the mesh that only one tetrahedron has: its outer surface (conforming: no inner
// face is left unmatched), and their total area.
double boundary_area(const control::TetMesh& mesh) {
    latticeskin::Vector<std::array<std::uint32_t, 4>>
        faces;  // sorted nodes, then the opposite node
    for (const control::Tetrahedron& t : mesh.tetrahedra) {
        for (int skip = 0; skip < 4; ++skip) {
            std::array<std::uint32_t, 4> f{};
            int k = 0;
            for (int a = 0; a < 4; ++a)
                if (a != skip) f[k++] = t[a];
            std::sort(f.begin(), f.begin() + 3);
            f[3] = t[skip];
            faces.push_back(f);
        }
    }
    std::sort(faces.begin(), faces.end());
    double area = 0.0;
    for (std::size_t f = 0; f < faces.size();) {
        std::size_t same = f + 1;
        while (same < faces.size() &&
               std::equal(faces[f].begin(), faces[f].begin() + 3, faces[same].begin()))
            ++same;
        CHECK(same - f <= 2);  // a face belongs to one or two tetrahedra
        if (same - f == 1) {
            const glm::dvec3 a = mesh.nodes[faces[f][0]], b = mesh.nodes[faces[f][1]],
                             c = mesh.nodes[faces[f][2]];
            area += 0.5 * glm::length(glm::cross(b - a, c - a));
        }
        f = same;
    }
    return area;
}

TEST_CASE("FEM builder: voxel tetrahedra fill a box exactly and a sphere closely, conforming") {
    const glm::dvec3 size(1.0, 2.0, 0.5);
    const control::TetMesh box = voxelise(scenarios::make_box(glm::dvec3(0.0), size), 0.1);
    CHECK(total_volume(box) == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(boundary_area(box) ==
          doctest::Approx(2.0 * (size.x * size.y + size.y * size.z + size.z * size.x))
              .epsilon(1e-12));
    for (const glm::dvec3& p : box.nodes) {
        CHECK(glm::all(glm::greaterThanEqual(p, glm::dvec3(0.0))));
        CHECK(glm::all(glm::lessThanEqual(p, size)));
    }

    // A sphere of radius 1: the cubes whose centres are inside, about its volume.
    const scenarios::TriangleMesh sphere = scenarios::make_uv_sphere(1.0, 32, 16);
    const control::TetMesh fine = voxelise(sphere, 0.04);
    const double exact = 4.0 / 3.0 * 3.14159265358979323846;
    CHECK(std::abs(total_volume(fine) / exact - 1.0) < 0.05);
    boundary_area(fine);  // conforming

    // The node budget coarsens the cubes.
    const control::TetMesh capped = voxelise(sphere, 0.04, 300);
    CHECK(capped.nodes.size() <= 300);
    CHECK(capped.nodes.size() > 50);

    const latticeskin::Vector<glm::vec3> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const latticeskin::Vector<std::uint32_t> triangle = {0, 1, 2}, beyond = {0, 1, 3};
    CHECK(control::voxel_tetrahedra(flat, triangle).status().message() ==
          "voxel tetrahedra: the surface is flat (extent 1 x 1 x 0)");
    CHECK(control::voxel_tetrahedra(flat, beyond).status().message() ==
          "voxel tetrahedra: indices[2] = 3, 3 positions");
}

TEST_CASE("FEM builder: nodes near bones, and parts the pins do not hold are pinned whole") {
    scenarios::TriangleMesh surface = scenarios::make_box(glm::dvec3(0.0), glm::dvec3(1.0));
    surface.append(scenarios::make_box(glm::dvec3(2.0, 0.0, 0.0), glm::dvec3(3.0, 1.0, 1.0)));
    surface.append(scenarios::make_box(glm::dvec3(4.0, 0.0, 0.0), glm::dvec3(5.0, 1.0, 1.0)));
    const control::TetMesh mesh = voxelise(surface, 0.05);
    // A bone through the first box's middle, a bone point in the third box's centre.
    const control::Segment bones[] = {{{0.5, 0.5, -1.0}, {0.5, 0.5, 2.0}},
                                      {{4.5, 0.5, 0.5}, {4.5, 0.5, 0.5}}};
    const latticeskin::Vector<std::uint32_t> near =
        control::nodes_near_segments(mesh.nodes, bones, 0.3);
    REQUIRE(!near.empty());
    std::size_t in_first = 0, in_third = 0;
    for (const std::uint32_t i : near) {
        const glm::dvec3 p = mesh.nodes[i];
        const bool first = std::hypot(p.x - 0.5, p.y - 0.5) <= 0.3;
        const bool third = glm::length(p - glm::dvec3(4.5, 0.5, 0.5)) <= 0.3;
        CHECK((first || third));
        in_first += first;
        in_third += third;
    }
    CHECK(in_first > 3);
    CHECK(in_third > 3);
    std::size_t expected = 0;  // every node within 0.3 of a bone is there
    for (const glm::dvec3& p : mesh.nodes)
        expected += std::hypot(p.x - 0.5, p.y - 0.5) <= 0.3 ||
                    glm::length(p - glm::dvec3(4.5, 0.5, 0.5)) <= 0.3;
    CHECK(near.size() == expected);

    // The first box is held by its bone's line of pins plus the nodes around it; the second has
    // no pin and the third a ball of pins: the second is pinned whole, the others keep theirs.
    const latticeskin::Vector<std::uint32_t> anchored = control::anchor_free_parts(mesh, near);
    std::size_t second = 0;
    for (const glm::dvec3& p : mesh.nodes)
        second += p.x >= 2.0 && p.x <= 3.0;
    CHECK(anchored.size() == near.size() + second);
    CHECK(std::includes(anchored.begin(), anchored.end(), near.begin(), near.end()));

    // Pins on one line only do not hold a part (it would spin about them): pinned whole.
    const scenarios::TriangleMesh bar = scenarios::make_box(glm::dvec3(0.0), glm::dvec3(1.0));
    const control::TetMesh cube = voxelise(bar, 0.2);
    latticeskin::Vector<std::uint32_t> line;
    for (std::uint32_t i = 0; i < cube.nodes.size(); ++i)
        if (cube.nodes[i].y == 0.0 && cube.nodes[i].z == 0.0) line.push_back(i);
    REQUIRE(line.size() >= 2);
    CHECK(control::anchor_free_parts(cube, line).size() == cube.nodes.size());
}

TEST_CASE("FEM: co-rotation, a body turned by its pinned end settles undeformed") {
    // A bar pinned at x = 0, no gravity, turned by 120 degrees about a skew axis and moved
    // over a second. Co-rotational elasticity has no energy in a rotation, so once the motion
    // stops every node is at its rigidly moved rest position (plain linear FEM would stretch it).
    const control::TetMesh mesh =
        voxelise(scenarios::make_box(glm::dvec3(0.0), glm::dvec3(1.0, 0.25, 0.25)), 0.06);
    const lattice::Lattice lattice = lattice_around(mesh, {7, 4, 4}, 0.2);
    latticeskin::Vector<std::uint32_t> pinned;
    for (std::uint32_t i = 0; i < mesh.nodes.size(); ++i)
        if (mesh.nodes[i].x == 0.0) pinned.push_back(i);
    control::FemParams params;
    params.youngs_modulus = 1e7;  // 4 Hz: settled long before the end
    params.gravity = glm::dvec3(0.0);
    params.time_step = 1.0 / 60.0;
    params.mass_damping = 20.0;
    params.solver_tolerance = 1e-9;
    params.max_solver_iterations = 1000;
    auto body = make_body(lattice, mesh, pinned, params);

    control::ControllerStack stack(lattice);
    REQUIRE(stack.push(std::make_unique<test::RigidJointController>(lattice)).ok());
    auto fem = std::make_unique<control::FemController>(body);
    control::FemController* fem_ptr = fem.get();
    REQUIRE(stack.push(std::move(fem)).ok());
    const glm::vec3 axis = glm::normalize(glm::vec3(0.3f, 1.0f, 0.5f));
    const glm::vec3 shift(0.2f, -0.1f, 0.3f);
    latticeskin::Vector<glm::vec3> out(lattice.dims().point_count());
    glm::mat4 joint(1.0f);
    for (int frame = 0; frame <= 240; ++frame) {
        const float s = std::min(1.0f, float(frame) / 60.0f);
        joint = glm::rotate(glm::translate(glm::mat4(1.0f), s * shift), s * 2.0943951f, axis);
        REQUIRE(stack.update({1.0 / 60, std::span<const glm::mat4>(&joint, 1)}, out).ok());
    }
    double worst = 0.0;
    const std::span<const glm::dvec3> positions = fem_ptr->simulation().positions();
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
        const glm::dvec3 rigid = glm::dvec3(joint * glm::vec4(glm::vec3(mesh.nodes[i]), 1.0f));
        worst = std::max(worst, glm::length(positions[i] - rigid));
    }
    CHECK(worst < 1e-5);
    // The retargeted lattice moves the nodes rigidly too.
    double retargeted = 0.0;
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
        const glm::dvec3 rigid = glm::dvec3(joint * glm::vec4(glm::vec3(mesh.nodes[i]), 1.0f));
        const glm::dvec3 image(
            lattice::evaluate_ffd(lattice.dims(), out, body->node_embeddings()[i]));
        retargeted = std::max(retargeted, glm::length(image - rigid));
    }
    CHECK(retargeted < 1e-5);
}

// Where the nodes come from a lattice displacement, the retargeting finds it back: exactly (to
// rounding) with DMFFD's own tiny regularization; with the FEM's default, which keeps control
// points that barely weigh on any node with the layer below, within the bias that costs.
TEST_CASE("FEM: the retargeted lattice reproduces a reachable FEM displacement") {
    std::mt19937_64 rng(65);
    const control::TetMesh mesh = voxelise(scenarios::make_uv_sphere(1.0, 24, 12), 0.08);
    const lattice::Lattice lattice = lattice_around(mesh, {6, 6, 6}, 0.05);
    const lattice::LatticeDims& dims = lattice.dims();
    const double size = test::lattice_size(lattice);
    const latticeskin::Vector<std::uint32_t> pinned = {0};

    // Nodes where a randomly displaced lattice puts them: a displacement the lattice can make.
    latticeskin::Vector<glm::vec3> displaced = lattice.rest_points_float();
    for (glm::vec3& p : displaced)
        p += glm::vec3(test::random_vector(rng, 0.15));
    const auto worst_fit = [&](control::FemController& fem, std::span<const glm::dvec3> targets) {
        const latticeskin::Vector<glm::dvec3> still(targets.size(), glm::dvec3(0.0));
        REQUIRE(fem.simulation().set_state(targets, still).ok());
        latticeskin::Vector<glm::vec3> out = lattice.rest_points_float();
        REQUIRE(fem.update({0.0}, out).ok());  // no time: no step, only the retargeting
        double worst = 0.0;
        for (std::size_t i = 0; i < targets.size(); ++i) {
            const glm::dvec3 image(
                lattice::evaluate_ffd(dims, out, fem.simulation().body().node_embeddings()[i]));
            worst = std::max(worst, glm::length(image - targets[i]) / size);
        }
        return worst;
    };
    for (const double regularization : {1e-12, control::fem_retarget_regularization}) {
        auto body = make_body(lattice, mesh, pinned, {}, regularization);
        REQUIRE(body->solver().overdetermined());  // more nodes than control points they touch
        latticeskin::Vector<glm::dvec3> reachable(mesh.nodes.size());
        for (std::size_t i = 0; i < reachable.size(); ++i)
            reachable[i] =
                glm::dvec3(lattice::evaluate_ffd(dims, displaced, body->node_embeddings()[i]));
        control::FemController fem(body);
        const double error = worst_fit(fem, reachable);
        std::printf(
            "reachable displacement, regularization %g: worst node error %.3g of the "
            "lattice size\n",
            regularization, error);
        CHECK(error < (regularization < 1e-9 ? 1e-6 : 1e-4));

        // Noise on every node is not reachable: the least-squares fit leaves a residual.
        latticeskin::Vector<glm::dvec3> noisy = reachable;
        for (glm::dvec3& p : noisy)
            p += test::random_vector(rng, 0.05);
        CHECK(worst_fit(fem, noisy) > 1e-2);
    }
}

TEST_CASE("FEM: runs with the same inputs are bit-identical, also after a reset") {
    const control::TetMesh mesh =
        voxelise(scenarios::make_box(glm::dvec3(0.0), glm::dvec3(1.0, 0.3, 0.3)), 0.06);
    const lattice::Lattice lattice = lattice_around(mesh, {7, 4, 4});
    latticeskin::Vector<std::uint32_t> pinned;
    for (std::uint32_t i = 0; i < mesh.nodes.size(); ++i)
        if (mesh.nodes[i].x == 0.0) pinned.push_back(i);
    control::FemParams params;
    params.youngs_modulus = 2e4;  // soft: it swings and sags visibly
    auto body = make_body(lattice, mesh, pinned, params);

    const auto run = [&](control::FemController& fem) {
        latticeskin::Vector<latticeskin::Vector<glm::vec3>> frames;
        control::ControllerStack stack(lattice);
        REQUIRE(stack.push(std::make_unique<test::RigidJointController>(lattice)).ok());
        for (int frame = 0; frame < 45; ++frame) {
            const glm::mat4 joint = glm::rotate(glm::mat4(1.0f), 0.6f * std::sin(0.2f * frame),
                                                glm::vec3(0.0f, 0.0f, 1.0f));
            latticeskin::Vector<glm::vec3> out(lattice.dims().point_count());
            REQUIRE(stack.update({1.0 / 60, std::span<const glm::mat4>(&joint, 1)}, out).ok());
            REQUIRE(fem.update({1.0 / 60}, out).ok());
            frames.push_back(out);
        }
        return frames;
    };
    control::FemController a(body), b(body);
    const auto first = run(a);
    CHECK(run(b) == first);
    a.reset();
    CHECK(run(a) == first);
    CHECK(a.simulation().steps_taken() == 90);  // 2 steps of 1/120 s per frame
    CHECK(first.back() != first.front());
}

TEST_CASE("FEM: bad bodies and inputs are refused, naming the element") {
    const control::TetMesh mesh =
        voxelise(scenarios::make_box(glm::dvec3(0.0), glm::dvec3(1.0)), 0.3);
    const lattice::Lattice lattice = lattice_around(mesh, {5, 5, 5});
    const latticeskin::Vector<std::uint32_t> none;
    const auto create =
        [&](std::span<const glm::dvec3> nodes, std::span<const control::Tetrahedron> tets,
            std::span<const std::uint32_t> pinned, const control::FemParams& params = {}) {
            return offline::build_fem_body(lattice, nodes, tets, pinned, params).status().message();
        };
    REQUIRE(offline::build_fem_body(lattice, mesh.nodes, mesh.tetrahedra, none).ok());
    latticeskin::Vector<control::Tetrahedron> tets = mesh.tetrahedra;
    tets[3][1] = 999;
    CHECK(create(mesh.nodes, tets, none) ==
          "FEM: tetrahedra[3] has node 999, the body has " + std::to_string(mesh.nodes.size()));
    tets = mesh.tetrahedra;
    tets[2][3] = tets[2][0];
    CHECK(create(mesh.nodes, tets, none).find("FEM: tetrahedra[2] repeats node") == 0);
    latticeskin::Vector<glm::dvec3> nodes = mesh.nodes;
    nodes[mesh.tetrahedra[0][1]] = nodes[mesh.tetrahedra[0][0]];
    CHECK(create(nodes, mesh.tetrahedra, none).find("FEM: tetrahedra[0] (nodes") == 0);
    nodes = mesh.nodes;
    nodes[5].x = NAN;
    CHECK(create(nodes, mesh.tetrahedra, none) == "FEM: node 5 is not finite");
    nodes = mesh.nodes;
    nodes.push_back(glm::dvec3(0.5));
    CHECK(create(nodes, mesh.tetrahedra, none) ==
          "FEM: node " + std::to_string(mesh.nodes.size()) + " is in no tetrahedron");
    nodes = mesh.nodes;
    for (glm::dvec3& p : nodes)
        p += glm::dvec3(0.0, 10.0, 0.0);
    CHECK(create(nodes, mesh.tetrahedra, none).find("FEM: node 0 at (0, 10, 0) is outside") == 0);
    const latticeskin::Vector<std::uint32_t> bad_pin = {std::uint32_t(mesh.nodes.size())};
    CHECK(create(mesh.nodes, mesh.tetrahedra, bad_pin).find("FEM: pinned[0] = ") == 0);
    control::FemParams params;
    params.poisson_ratio = 0.5;
    CHECK(create(mesh.nodes, mesh.tetrahedra, none, params) ==
          "FEM: Poisson's ratio 0.5 must be in [0, 0.49]");
    params = {};
    params.time_step = 0.0;
    CHECK(create(mesh.nodes, mesh.tetrahedra, none, params) ==
          "FEM: time step 0 s must be in (0, 1]");

    auto body = make_body(lattice, mesh, none, {});
    control::FemController fem(body);
    latticeskin::Vector<glm::vec3> points = lattice.rest_points_float();
    points[7].y = INFINITY;
    CHECK(fem.update({1.0 / 60}, points).message() == "FEM: control point 7 is not finite");
    latticeskin::Vector<glm::vec3> few(3);
    CHECK(fem.update({1.0 / 60}, few).message() ==
          "FEM controller: 3 control points given, the 5x5x5 lattice has 125");
    const latticeskin::Vector<glm::dvec3> two(2);
    CHECK(fem.simulation().set_state(two, two).message().find("FEM: 2 positions and 2") == 0);
}
