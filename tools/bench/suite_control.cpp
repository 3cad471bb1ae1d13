// Suite "control": per-frame costs of the controllers. RBF: one update of a 10x10x10 lattice
// from its 8 corners (affine term). DMFFD: 100 targets on a 10x10x10 lattice, the first solve
// (building and factorising the system, then solving) against a solve with the cached
// factorisation. Mass-spring: one fixed integration step of a 16x16x16 lattice (default
// parameters, edges and face diagonals), timed over whole 60 Hz frames and divided by the
// steps each frame takes. FEM (§6.5): an FEM body of the walker (procedural/creature.h) on its
// skeletal lattice over 120 frames of its walk: one implicit step of 1/120 s (fem_step_us, with the
// node and tetrahedron counts) and the retargeting of the nodes to the lattice (fem_retarget_us),
// each timed alone, and how far the retargeted lattice puts the nodes from where the simulation has
// them (fem_retarget_error: the largest over nodes and frames, a fraction of the skin's
// bind-pose diagonal).
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <latticeskin/character/character.h>
#include <latticeskin/control/dmffd.h>
#include <latticeskin/control/fem.h>
#include <latticeskin/control/mass_spring.h>
#include <latticeskin/control/rbf.h>
#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offline/dmffd_builder.h>
#include <latticeskin/offline/fem_body_builder.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/rbf_builder.h>
#include <latticeskin/procedural/creature.h>

#include "bench.h"

namespace latticeskin::bench {

namespace {

constexpr std::size_t dmffd_targets = 100;
constexpr int fem_frames = 120;

// Median microseconds per call of fn, over `repeats` batches of `batch` calls.
template <class F>
double median_us(int repeats, int batch, F&& fn) {
    return 1e6 / batch * median_seconds(repeats, [&] {
               for (int i = 0; i < batch; ++i)
                   fn();
           });
}

// The FEM figures on the walker; false when a step failed.
bool run_fem(Json& out) {
    Result<anim::Model> model = procedural::build_creature(procedural::walker());
    if (!model) {
        out["fem_skipped"] = model.status().message();
        return true;
    }
    Result<character::CharacterAsset> built =
        offline::build_character(std::make_shared<const anim::Model>(std::move(model).value()));
    if (!built) {
        out["fem_skipped"] = built.status().message();
        return true;
    }
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    Result<control::FemBody> made = offline::build_character_fem_body(*asset, 0);
    if (!made) {
        out["fem_skipped"] = made.status().message();
        return true;
    }
    const auto body = std::make_shared<const control::FemBody>(std::move(made).value());
    // The skeleton alone drives the instance's lattice; the FEM runs beside it, as it would on
    // top of it in the stack (FemController::update: advance, then retarget).
    character::CharacterInstance instance = make_instance(asset);
    if (!instance.animation().animator().play(0).ok()) return false;
    control::FemSimulation simulation(body);
    control::DmffdWorkspace workspace(body->solver());
    const double h = body->params().time_step;
    std::vector<glm::vec3> retargeted(body->dims().point_count());
    std::vector<glm::vec3> images(body->node_count());
    std::vector<double> step_times, retarget_times, iterations;
    double worst = 0.0;
    bool ok = true;
    for (int frame = 0; frame < fem_frames && ok; ++frame) {
        ok = instance.update(2.0f * float(h)).ok();
        const std::span<const glm::vec3> skeletal = instance.control_points(0);
        for (int s = 0; s < 2 && ok; ++s) {
            const double t0 = now_seconds();
            ok = simulation.advance(h, skeletal).ok();
            step_times.push_back(now_seconds() - t0);
            iterations.push_back(simulation.last_solve().iterations);
        }
        const double t0 = now_seconds();
        ok = ok && control::retarget(body->solver(), skeletal, simulation.positions_float(),
                                     retargeted, workspace)
                       .ok();
        retarget_times.push_back(now_seconds() - t0);
        ok = ok && lattice::FfdDeformJob{&body->node_groups(), retargeted, images}.run();
        for (std::size_t i = 0; ok && i < images.size(); ++i) {
            worst =
                std::max(worst, double(glm::length(images[i] - simulation.positions_float()[i])));
        }
    }
    out["fem_step_us"] = 1e6 * median(step_times);
    out["fem_nodes"] = body->node_count();
    out["fem_tetrahedra"] = body->tetrahedron_count();
    out["fem_pinned_nodes"] = body->pinned_count();
    out["fem_solver_iterations"] = median(iterations);
    out["fem_retarget_us"] = 1e6 * median(retarget_times);
    out["fem_retarget_error"] = worst / asset->skeleton_lattices()[0].diagonal;
    return ok;
}

}  // namespace

void run_control_suite(Json& out) {
    Result<lattice::Lattice> made =
        offline::make_box_lattice({{0.0, 0.0, 0.0}, {1.0, 2.0, 1.0}}, {10, 10, 10});
    Result<lattice::Lattice> large =
        offline::make_box_lattice({{0.0, 0.0, 0.0}, {1.0, 2.0, 1.0}}, {16, 16, 16});
    if (!made || !large) {
        out["skipped"] = (made ? large.status() : made.status()).message();
        return;
    }
    const lattice::Lattice& lattice = *made;
    const lattice::LatticeDims& dims = lattice.dims();
    const latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float();
    latticeskin::Vector<glm::vec3> points = rest;
    bool ok = true;

    // RBF: bend the corners, let the other 992 control points follow.
    Result<control::RbfInterpolation> rbf = offline::build_rbf_interpolation(lattice);
    if (!rbf) {
        out["skipped"] = rbf.status().message();
        return;
    }
    control::RbfController bend(
        std::make_shared<const control::RbfInterpolation>(std::move(rbf).value()),
        control::TargetMode::positions);
    ok = ok &&
         control::bend_targets(bend.interpolation(), lattice.control_bounds(), 1.0, bend.targets())
             .ok();
    out["rbf_update_us"] = median_us(21, 200, [&] {
        ok = ok && bend.update({1.0 / 60}, points).ok();
        do_not_optimize(points[500]);
    });

    // DMFFD: 100 handles spread over the cells, each dragged by a little.
    std::mt19937_64 rng(20010601);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<lattice::Embedding> handles(dmffd_targets);
    for (lattice::Embedding& e : handles)
        e = {static_cast<std::uint32_t>(rng() % dims.cell_count()),
             {unit(rng), unit(rng), unit(rng)}};
    std::vector<glm::vec3> targets;
    for (const lattice::Embedding& e : handles)
        targets.push_back(lattice::evaluate_ffd(dims, rest, e) +
                          0.05f * glm::vec3(unit(rng), unit(rng), unit(rng)));
    const double solve_us = median_us(7, 3, [&] {
        Result<control::DmffdSolver> solver =
            offline::build_dmffd_solver(dims, std::span<const lattice::Embedding>(handles));
        ok = ok && solver.ok();
        if (!solver) return;
        control::DmffdWorkspace ws(*solver);
        points = rest;
        ok = ok && solver
                       ->apply_targets(std::span<const glm::vec3>(targets),
                                       std::span<glm::vec3>(points), ws)
                       .ok();
        do_not_optimize(points[500]);
    });
    Result<control::DmffdSolver> cached =
        offline::build_dmffd_solver(dims, std::span<const lattice::Embedding>(handles));
    if (!cached) {
        out["skipped"] = cached.status().message();
        return;
    }
    control::DmffdWorkspace ws(*cached);
    const double update_us = median_us(21, 200, [&] {
        points = rest;
        ok = ok && cached
                       ->apply_targets(std::span<const glm::vec3>(targets),
                                       std::span<glm::vec3>(points), ws)
                       .ok();
        do_not_optimize(points[500]);
    });
    out["dmffd_solve_us"] = solve_us;
    out["dmffd_update_us"] = update_us;
    out["dmffd_cached_speedup"] = solve_us / update_us;

    // Mass-spring: a 16x16x16 lattice swinging on its driven positions.
    Result<control::SpringNetwork> network =
        control::SpringNetwork::create(*large, control::MassSpringParams());
    if (!network) {
        out["skipped"] = network.status().message();
        return;
    }
    control::MassSpringController jiggle(
        std::make_shared<const control::SpringNetwork>(std::move(network).value()));
    const latticeskin::Vector<glm::vec3> large_rest = large->rest_points_float();
    std::vector<glm::vec3> driven(large_rest.size());
    int frame = 0;
    std::uint64_t steps = 0;
    const double frame_us = median_us(15, 4, [&] {
        const glm::vec3 shift(0.1f * std::sin(0.2f * float(frame++)), 0.0f, 0.0f);
        for (std::size_t i = 0; i < driven.size(); ++i)
            driven[i] = large_rest[i] + shift;
        const std::uint64_t before = jiggle.steps_taken();
        ok = ok && jiggle.update({1.0 / 60}, driven).ok();
        steps = jiggle.steps_taken() - before;
        do_not_optimize(driven[1000]);
    });
    out["massspring_step_us"] = steps > 0 ? frame_us / double(steps) : 0.0;
    ok = ok && run_fem(out);
    if (!ok) out["skipped"] = "a controller update failed";
}

}  // namespace latticeskin::bench
