// The paper's Table 1 experiment (§7): models bent along their y axis by one controller, with
// the triangle counts of the refined mesh undeformed and deformed. The models: a 12-triangle
// cube and a 108-triangle bookcase (flat faces, which bending curves) and a finely tessellated
// sphere (already fine, so it should gain relatively few triangles).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <latticeskin/common/status.h>
#include <latticeskin/refine/refine_instance.h>

namespace latticeskin::scenarios {

struct Table1Row {
    std::string model;
    std::uint32_t undeformed = 0;
    std::uint32_t deformed = 0;
};

// Each model gets a box lattice of 5 x 8 x 5 control points fitted to its bounds and the same
// bend (a quarter turn about z over the lattice's height), refined with `options` (a budget of
// 0 there means 64 x the model's triangles).
refine::RefineOptions table1_options();
Result<std::vector<Table1Row>> run_table1(const refine::RefineOptions& options = table1_options());

}  // namespace latticeskin::scenarios
