// Direct manipulation of a character's surface (paper §6.3, DMFFD): grab a point of the surface
// along a ray (the viewer's mouse), drag it, and the control points move so that it follows,
// by the least-norm change (the rest of the surface deforms smoothly with the B-splines, and
// only the 64 control points of the grabbed point's cell move). The viewer and the tests share
// this code; nothing here touches GL.
//
// Picking: the ray against the triangles of this frame's CPU deformation
// (CharacterInstance::deform: each primitive's own vertices, no refinement), only triangles of
// lattice-bound primitives whose three corners follow the lattice (direct_weight 0), so that the
// grabbed point is drawn where Eq. 1 puts it. The hit's barycentric coordinates give the point
// of the rest triangle under it, which is embedded in the skin's lattice; Eq. 1 of that
// embedding with the current control points is the grabbed point (on the curved deformed
// surface, next to the flat triangle's hit).
//
// Dragging: a DragController on top of each skeleton lattice's stack adds the edits of earlier
// drags (a displacement per control point) to what the layers below produce and, while a drag is
// on, the least-norm change (a one-point DmffdSolver made when the drag starts) that puts the
// grabbed point at its target. The change is recomputed every frame from that frame's input, so
// the point stays on the target while an animation plays under it; when the drag ends, the
// last change becomes part of the edits. Targets are in model space (the instance's control
// points' space). drag_to() moves the target in the plane through the grabbed point that faces
// the grabbing ray, by where the ray now crosses it.
//
// Allocation: attach() and begin() allocate (controllers, the deformed positions, the solver);
// drag_to(), set_target() and the controller's per-frame update do not.
#pragma once

#include <cstdint>
#include <optional>

#include <glm/vec3.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/common/status.h>
#include <latticeskin/control/controller.h>
#include <latticeskin/control/dmffd.h>
#include <latticeskin/lattice/lattice.h>
#include "latticeskin/common/memory.h"

namespace latticeskin::manipulation {

struct Ray {
    glm::dvec3 origin{0.0};
    glm::dvec3 direction{0.0, 0.0, -1.0};  // need not be unit; distances are in its length
};

// A grabbable point of the surface under a ray.
struct SurfacePick {
    std::uint32_t mesh_instance = 0;
    std::uint32_t primitive = 0;
    std::uint32_t lattice_primitive = 0;  // into CharacterAsset::primitives()
    std::uint32_t skeleton_lattice = 0;
    std::uint32_t triangle = 0;
    glm::dvec3 barycentric{0.0};   // of the hit in the triangle
    double distance = 0.0;         // along the ray, in ray.direction lengths
    glm::dvec3 hit{0.0};           // on the deformed (flat) triangle, model space
    lattice::Embedding embedding;  // of the rest point under the hit
};

// The nearest grabbable point along the ray (see above), or nullopt when the ray hits none.
// Fails when the CPU deformation does.
Result<std::optional<SurfacePick>> pick_surface(character::CharacterInstance& instance,
                                                const Ray& ray);

// The top of one skeleton lattice's stack.
class DragController final : public control::Controller {
public:
    explicit DragController(const lattice::LatticeDims& dims);

    const lattice::LatticeDims& dims() const override { return dims_; }

    // Steers the point at `embedding` (inside, (s,t,u) in [0,1]^3) from now on: makes its
    // one-point solver (allocates). The target starts where the point is at the next update.
    Status grab(const lattice::Embedding& embedding);
    // Model space, finite. No allocation.
    Status set_target(const glm::vec3& target);
    // Ends the drag; the change of the last update stays as an edit.
    void release();
    // Drops every edit (and any drag).
    void clear();
    bool grabbing() const { return solver_.has_value(); }

    Status update(const control::ControlFrame& frame, std::span<glm::vec3> control_points) override;

private:
    lattice::LatticeDims dims_;
    Vector<glm::vec3> edits_;   // per control point
    Vector<glm::vec3> change_;  // per control point: the drag's change at the last update
    Vector<glm::vec3> before_;  // scratch
    std::optional<control::DmffdSolver> solver_;
    std::optional<control::DmffdWorkspace> workspace_;
    std::optional<glm::vec3> target_;
};

class SurfaceDrag {
public:
    // Pushes a DragController on top of every skeleton lattice's stack of `instance`, which must
    // outlive this object (and keep those controllers).
    static Result<SurfaceDrag> attach(character::CharacterInstance& instance);

    // Picks along the ray; on a hit starts a drag of that point, its target where the point is
    // now. False when the ray hits no grabbable point (a drag in progress is ended first).
    Result<bool> begin(const Ray& ray);
    // The target where `ray` crosses the drag's plane (ignored when the ray is parallel to it).
    Status drag_to(const Ray& ray);
    // The target itself (model space).
    Status set_target(const glm::vec3& target);
    void end();
    // Drops the edits of every drag.
    void clear();

    bool dragging() const { return pick_.has_value(); }
    // The drag in progress (dragging() only).
    const SurfacePick& grabbed() const { return *pick_; }
    const glm::vec3& target() const { return target_; }
    // Eq. 1 at the grabbed point with the instance's current control points (dragging() only).
    glm::dvec3 grabbed_position() const;
    // The size of the grabbed point's cell (Lattice::cell_size; dragging() only).
    double grabbed_cell_size() const;

private:
    explicit SurfaceDrag(character::CharacterInstance& instance) : instance_(&instance) {}
    character::CharacterInstance* instance_;
    Vector<DragController*> controllers_;  // per skeleton lattice, owned by the stacks
    std::optional<SurfacePick> pick_;
    glm::dvec3 plane_normal_{0.0};
    glm::dvec3 plane_offset_{0.0};  // grabbed point - where the grabbing ray crossed the plane
    glm::dvec3 plane_point_{0.0};
    glm::vec3 target_{0.0f};
};

}  // namespace latticeskin::manipulation
