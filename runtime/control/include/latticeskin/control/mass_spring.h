// Mass-spring controller (paper §6.4): every control point is a mass, the lattice's edges (and
// optionally its face and body diagonals) are damped springs whose rest lengths are those of the
// driven lattice (so a bent skeletal pose is the equilibrium, not a strain), with gravity and
// external forces.
// Layered on the skeleton as secondary motion: each mass is also pulled, by a damped "anchor"
// spring, toward where the layers below put it (its driven position), so a character jiggles
// and settles; pinned control points follow their driven position exactly.
//
// Integrator: semi-implicit (symplectic) Euler, v += h F(x, v) / m, x += h v, at a fixed step h.
// It has no numerical damping (the damping ratios set are the damping one gets, which is what
// secondary motion is tuned by), costs one pass over the springs per step, and is stable when
// h^2 w^2 + 2 h g < 4 (a damped mode) for the highest frequency w and damping rate g. Both are
// bounded once from the network by Gershgorin (w^2 <= max over masses of (2 sum k + k_anchor) /
// m, the same for g with the damping coefficients), and h is chosen with a safety factor as
// base_time_step / an integer, so frames of 1/30, 1/60, 1/120 s take whole numbers of steps.
// An update adds its dt to an accumulator and takes as many whole steps as it holds, with the
// driven positions interpolated linearly across them, so the frame rate changes the motion only
// through how finely the driven positions are sampled (not at all while they stand still).
// Every loop runs in a fixed order on one thread: two runs with the same inputs are
// bit-identical.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/control/controller.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::control {

enum class SpringSet : std::uint8_t {
    edges,                     // the 6 axis neighbours
    edges_and_face_diagonals,  // + the 12 face-diagonal neighbours (resists shear)
    all,                       // + the 8 body-diagonal neighbours
};

// Stiffness and damping are given as the natural frequency and damping ratio of one mass on one
// such spring (k = m (2 pi f)^2, c = 2 zeta m 2 pi f), so they mean the same at any mass and any
// lattice size.
struct MassSpringParams {
    double mass = 1.0;              // kg per control point (only external forces feel it)
    double spring_frequency = 8.0;  // Hz, > 0
    double spring_damping_ratio = 0.1;
    double anchor_frequency = 3.0;      // Hz; 0: no pull toward the driven positions
    double anchor_damping_ratio = 0.3;  // damps velocity relative to the driven motion
    glm::dvec3 gravity{0.0};  // lattice units / s^2 (secondary motion usually leaves it to the
                              // animation; set it for a hanging or sagging lattice)
    SpringSet springs = SpringSet::edges_and_face_diagonals;
    double base_time_step = 1.0 / 240.0;  // s; the step is this divided by a whole number
    // An update that would take more steps (a hitch) drops the rest of its time.
    std::uint32_t max_steps_per_update = 240;
};

enum class MassSpringPreset : std::uint8_t {
    soft,    // jelly: 3 Hz springs, loose anchors
    medium,  // the MassSpringParams defaults
    stiff,   // the stiffest defaults: 20 Hz springs on every diagonal, firm anchors
};
MassSpringParams mass_spring_preset(MassSpringPreset preset);

// A spring between control points a < b. Its rest length is, at every step, the distance of
// the two points' driven positions (the lattice's rest points at the bottom of a stack).
struct Spring {
    std::uint32_t a = 0, b = 0;
};

// Immutable, shared by instances: topology, rest lengths, coefficients and the time step.
class SpringNetwork {
public:
    // Springs between lattice neighbours as params.springs says, with rest lengths from the
    // lattice's rest points. pinned: control point indices that follow their driven positions.
    static Result<SpringNetwork> create(const lattice::Lattice& lattice,
                                        const MassSpringParams& params = {},
                                        std::span<const std::uint32_t> pinned = {});

    const lattice::LatticeDims& dims() const { return dims_; }
    const MassSpringParams& params() const { return params_; }
    std::span<const Spring> springs() const { return springs_; }
    bool pinned(std::size_t point) const { return pinned_[point] != 0; }

    double stiffness() const { return stiffness_; }  // N per lattice unit, every spring
    double damping() const { return damping_; }      // N s per lattice unit, along the spring
    double anchor_stiffness() const { return anchor_stiffness_; }
    double anchor_damping() const { return anchor_damping_; }
    double time_step() const { return time_step_; }  // the fixed step h, seconds

private:
    SpringNetwork() = default;

    lattice::LatticeDims dims_;
    MassSpringParams params_;
    Vector<Spring> springs_;
    Vector<std::uint8_t> pinned_;
    double stiffness_ = 0.0, damping_ = 0.0, anchor_stiffness_ = 0.0, anchor_damping_ = 0.0;
    double time_step_ = 0.0;
};

// Per instance: positions and velocities of the masses, external forces, the step accumulator.
class MassSpringController final : public Controller {
public:
    explicit MassSpringController(std::shared_ptr<const SpringNetwork> network);

    const lattice::LatticeDims& dims() const override { return network_->dims(); }
    const SpringNetwork& network() const { return *network_; }

    // Takes the whole steps the accumulated time holds, pulling toward (and pinning to)
    // control_points as given, then writes the masses' positions. The first update after
    // creation or reset() puts the masses at rest on their driven positions. Fails on a
    // non-finite driven position or external force (the state is left as it was).
    Status update(const ControlFrame& frame, std::span<glm::vec3> control_points) override;
    void reset() override;

    // External forces (N) per control point, applied at every step until changed; zero at first.
    std::span<glm::dvec3> external_forces() { return external_; }

    std::span<const glm::dvec3> positions() const { return positions_; }
    std::span<const glm::dvec3> velocities() const { return velocities_; }
    std::uint64_t steps_taken() const { return steps_taken_; }

private:
    // One step of h toward the driven positions previous + alpha (current - previous), which
    // move at (current - previous) * velocity_scale.
    void step(double alpha, double velocity_scale);

    std::shared_ptr<const SpringNetwork> network_;
    Vector<glm::dvec3> positions_, velocities_, forces_, external_;
    Vector<glm::dvec3> driven_previous_, driven_current_;
    Vector<glm::dvec3> anchors_;  // this step's driven positions
    double accumulator_ = 0.0;
    std::uint64_t steps_taken_ = 0;
    bool started_ = false;
};

}  // namespace latticeskin::control
