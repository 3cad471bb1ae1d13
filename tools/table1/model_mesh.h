// A glTF model as one static triangle mesh: what latticeskin-table1 bends.
#pragma once

#include <filesystem>

#include <latticeskin/anim/model.h>
#include <latticeskin/common/status.h>
#include <latticeskin/scenarios/shapes.h>

namespace latticeskin::table1 {

// Every drawn (triangle) primitive of every mesh instance, at the model's rest pose, in model
// space (morph targets at their default weights, skins in their rest pose), with its normals
// (area-weighted face normals where a primitive has none) and first UV set (zeros where none).
// Fails when the model draws no triangle.
Result<scenarios::TriangleMesh> static_mesh(const anim::Model& model);

}  // namespace latticeskin::table1
