// Plate 1 of the paper: each model undeformed and bent, wireframe, side by side, rendered
// offscreen (OSMesa or EGL without a display).
#pragma once

#include <filesystem>
#include <span>
#include <string>

#include <latticeskin/common/status.h>
#include <latticeskin/scenarios/shapes.h>
#include <latticeskin/scenarios/table1.h>

namespace latticeskin::table1 {

struct PlateModel {
    const scenarios::TriangleMesh* rest = nullptr;  // as given
    const scenarios::Table1Bend* bend = nullptr;    // refined and bent
};

// Writes DIR/plate1-<model>.png per model (undeformed left, bent right) and DIR/plate1.png with
// all of them, one row each; returns the paths written, the plate last.
Result<std::vector<std::filesystem::path>> write_plate(const std::filesystem::path& dir,
                                                       std::span<const PlateModel> models);

}  // namespace latticeskin::table1
