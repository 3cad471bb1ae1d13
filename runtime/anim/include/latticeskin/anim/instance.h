// One animated character: its playback state, pose, joint matrices and deformation scratch,
// all preallocated from the shared model so that a frame never allocates. Instances of one
// model can be updated on different threads at once.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/anim/animator.h"
#include "latticeskin/anim/model.h"
#include "latticeskin/anim/pose.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::anim {

class ModelInstance;

// Edits the pose between blending and the skinning matrices: inverse kinematics (ik.h),
// procedural motion. Called by ModelInstance::evaluate() (so by update()) with pose() blended
// and model_matrices() computed from it; after changing locals, call
// update_model_matrices(first changed joint) before reading model matrices again (a chain of
// pose jobs does it between jobs). It must leave the locals finite and must not call evaluate()
// or update(). Owned by the caller; one instance per hook while they run on different threads.
class PoseHook {
public:
    virtual ~PoseHook() = default;
    virtual void apply(ModelInstance& instance) = 0;
};

class ModelInstance {
public:
    // `model` must pass Model::validate() (the importer guarantees it). The animator gets
    // room for `max_layers` layers and `max_events` events per update (animator.h).
    explicit ModelInstance(std::shared_ptr<const Model> model, std::uint32_t max_layers = 4,
                           std::uint32_t max_events = 64);

    const Model& model() const { return *model_; }
    Animator& animator() { return animator_; }
    const Animator& animator() const { return animator_; }
    // The pose of the last evaluate(); may be edited, then update_matrices().
    Pose& pose() { return pose_; }
    const Pose& pose() const { return pose_; }

    // Runs between blending and the skinning matrices from now on; null removes it. Not owned.
    void set_pose_hook(PoseHook* hook) { hook_ = hook; }

    // One frame: advance playback by dt (finite, >= 0; refused otherwise, nothing changed),
    // then evaluate().
    Status update(float dt);
    // The pose from the animator at its current times, the model matrices, the pose hook,
    // then the skinning matrices.
    void evaluate();
    // Model matrices and every skin's skinning matrices from pose() (no hook).
    void update_matrices();
    // Model matrices of the joints from `from` on (LocalToModelJob::from), after a pose job
    // changed joint `from` and maybe its descendants.
    void update_model_matrices(std::uint32_t from = 0);

    // Per joint, in model space.
    std::span<const glm::mat4> model_matrices() const { return model_matrices_; }
    // Per joint of skins[skin]: model(joint) * inverse bind; empty when skin is out of range.
    std::span<const glm::mat4> skinning_matrices(std::uint32_t skin) const;
    // The current morph weights of mesh_instances[mesh_instance]; empty when out of range.
    std::span<const float> morph_weights(std::uint32_t mesh_instance) const;

    // The reference CPU deformation of one primitive of one mesh instance, in model space:
    // morph targets, then linear blend skinning (skinned instances) or the joint's model
    // matrix. `positions` has the primitive's vertex count; `normals` likewise, or is empty.
    Status deform(std::uint32_t mesh_instance, std::uint32_t primitive,
                  std::span<glm::vec3> positions, std::span<glm::vec3> normals = {});

private:
    void update_skinning_matrices();

    std::shared_ptr<const Model> model_;
    Animator animator_;
    PoseHook* hook_ = nullptr;
    Pose pose_;
    Vector<glm::mat4> model_matrices_;
    Vector<glm::mat4, cache_line> skinning_matrices_;  // all skins, concatenated
    Vector<std::uint32_t> first_skinning_matrix_;      // per skin
    Vector<glm::vec3> morphed_positions_;              // scratch, the largest morphed primitive
    Vector<glm::vec3> morphed_normals_;
};

}  // namespace latticeskin::anim
