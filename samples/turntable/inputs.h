// What latticeskin-turntable renders: the models its command line names (files, folders, a
// list file), in order, each with the folder name its output gets.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <latticeskin/common/status.h>

namespace latticeskin::turntable {

struct Input {
    std::filesystem::path model;
    // The output folder's name under --out in a batch: the file's stem; a stem already taken
    // by an earlier model (in input order) gets "-2", else "-3", ... appended.
    std::string stem;
};

// The models of `arguments` (files as given, folders contributing their .gltf, .glb and .bake
// files sorted by name, not recursively) followed by those of `list` (a file of one path per
// line, relative ones from the current folder; empty lines and lines starting with '#'
// skipped). A file is kept even when it does not exist (rendering it fails, naming it). Errors:
// a folder or list that cannot be read, a folder with no model.
Result<std::vector<Input>> expand_inputs(const std::vector<std::string>& arguments,
                                         const std::optional<std::filesystem::path>& list);

}  // namespace latticeskin::turntable
