// A pose: what sampling and blending produce and local-to-model consumes. Per instance,
// sized from the model once and then rewritten every frame without allocating.
#pragma once

#include "latticeskin/anim/model.h"
#include "latticeskin/anim/transform.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::anim {

struct Pose {
    Vector<Transform> locals;     // one per skeleton joint
    Vector<float> morph_weights;  // Model::rest_morph_weights layout
};

// The model's rest pose (allocates).
Pose make_rest_pose(const Model& model);

// Overwrites `pose` with the rest pose; allocates only if its sizes do not match the model.
void reset_to_rest(const Model& model, Pose& pose);

}  // namespace latticeskin::anim
