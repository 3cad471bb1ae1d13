// What every model built in code ends with: one material, one mesh of one primitive, one skin,
// the mesh on a node of its own, one scene and the clip (when it has tracks).
#pragma once

#include <string>

#include <glm/vec4.hpp>

#include "latticeskin/anim/model.h"
#include "latticeskin/common/status.h"

namespace latticeskin::procedural {

// Completes `model`, whose skeleton holds the skin's joints: sets the primitive's bounds and
// material, sorts each vertex's influences heaviest first (as the importer leaves them), adds
// the rest named `name`, then validates the model.
Status assemble_model(anim::Model& model, anim::Primitive primitive, anim::Skin skin,
                      anim::AnimationClip clip, const std::string& name, const glm::vec4& color);

}  // namespace latticeskin::procedural
