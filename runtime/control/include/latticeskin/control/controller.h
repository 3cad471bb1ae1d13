// Controlling mechanisms (paper §3, §6): what moves the lattice's control points each frame.
//
// A controller reads the instance's time step and the control points produced by the layer
// below it and replaces them with its own output. Controllers stack in order, per instance,
// e.g. skeleton -> mass-spring jiggle -> direct manipulation (DMFFD). The bottom of the stack
// starts from the lattice's rest points; a skeletal controller at the bottom overwrites them
// from the frame's joint matrices.
//
// Every controller splits into an immutable part that instances share (an RBF factorisation, a
// DMFFD factorisation for a fixed set of points, a spring network), held by shared_ptr<const>,
// and small per-instance state (targets, velocities, scratch) allocated when the controller is
// made (from a non-null shared part). update() allocates nothing, so instances update on
// different threads without locks.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::control {

// What one frame of one instance hands to every controller of its stack.
struct ControlFrame {
    double dt = 0.0;  // seconds since this instance's previous update, finite and >= 0
    // This frame's skinning matrices (joint world matrix times inverse bind matrix), one per
    // joint the coefficients index (a character's: its skeleton lattice's joints, in order);
    // empty for an instance without a skeleton.
    std::span<const glm::mat4> skinning_matrices = {};
};

// How a controller reads the targets it is given: absolute positions in lattice coordinates,
// or displacements from where the layers below put those points this frame (so that direct
// manipulation rides on top of an animation).
enum class TargetMode : std::uint8_t { positions, displacements };

class Controller {
public:
    virtual ~Controller() = default;

    // The lattice this controller was made for; update() needs dims().point_count() points.
    virtual const lattice::LatticeDims& dims() const = 0;

    // control_points holds the output of the layers below (the rest points at the bottom); the
    // controller overwrites it with its own output. No allocation.
    virtual Status update(const ControlFrame& frame, std::span<glm::vec3> control_points) = 0;

    // Forget what earlier frames left behind (e.g. after a teleport or a cut), so the next
    // update starts from its input at rest. Stateless controllers have nothing to forget.
    virtual void reset() {}
};

// One instance's controllers, bottom first. Owns them; the caller keeps a plain pointer to any
// controller it wants to steer (targets, external forces) between frames.
class ControllerStack {
public:
    // The stack of a lattice starts every frame from its rest points (as float).
    explicit ControllerStack(const lattice::Lattice& lattice);

    // Appends a controller on top; it must be made for this stack's lattice dimensions. One the
    // caller made with `new` (std::make_unique) is freed with `delete`; one made by new_unique
    // (latticeskin/common/memory.h) through latticeskin_deallocate.
    Status push(UniquePtr<Controller> controller);
    Status push(std::unique_ptr<Controller> controller) {
        return push(adopt(std::move(controller)));
    }

    std::size_t size() const { return controllers_.size(); }

    // control_points = rest points, then every controller bottom to top. Checks dt and the
    // buffer size; stops at (and returns) the first controller error, naming its position.
    Status update(const ControlFrame& frame, std::span<glm::vec3> control_points);

    // reset() of every controller.
    void reset();

    const lattice::LatticeDims& dims() const { return dims_; }
    std::span<const glm::vec3> rest_points() const { return rest_points_; }

private:
    lattice::LatticeDims dims_;
    Vector<glm::vec3> rest_points_;
    Vector<UniquePtr<Controller>> controllers_;
};

// The checks every update() starts with: dt finite and >= 0, control_points.size() equal to the
// lattice's point count. `who` names the controller in the message.
Status check_frame(const char* who, const lattice::LatticeDims& dims, const ControlFrame& frame,
                   std::span<const glm::vec3> control_points);

}  // namespace latticeskin::control
