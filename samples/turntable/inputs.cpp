#include "inputs.h"

#include <algorithm>
#include <fstream>
#include <set>

namespace latticeskin::turntable {

namespace {

bool is_model_file(const std::filesystem::path& path) {
    const std::string extension = path.extension().string();
    return extension == ".gltf" || extension == ".glb" || extension == ".bake";
}

Status add_folder(const std::filesystem::path& folder, std::vector<std::filesystem::path>& out) {
    std::error_code error;
    std::vector<std::filesystem::path> found;
    for (const std::filesystem::directory_entry& entry :
         std::filesystem::directory_iterator(folder, error)) {
        if (entry.is_regular_file(error) && is_model_file(entry.path()))
            found.push_back(entry.path());
    }
    if (error) {
        return io_error(
            format("%s: cannot list the folder: %s", folder.c_str(), error.message().c_str()));
    }
    if (found.empty())
        return invalid_argument(
            format("%s: the folder holds no .gltf, .glb or .bake file", folder.c_str()));
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
    return {};
}

Status add_argument(const std::filesystem::path& path, std::vector<std::filesystem::path>& out) {
    std::error_code error;
    if (std::filesystem::is_directory(path, error)) return add_folder(path, out);
    out.push_back(path);
    return {};
}

}  // namespace

Result<std::vector<Input>> expand_inputs(const std::vector<std::string>& arguments,
                                         const std::optional<std::filesystem::path>& list) {
    std::vector<std::filesystem::path> models;
    for (const std::string& argument : arguments)
        LATTICESKIN_RETURN_IF_ERROR(add_argument(argument, models));
    if (list) {
        std::ifstream file(*list);
        if (!file) return io_error(format("%s: cannot read the list", list->c_str()));
        for (std::string line; std::getline(file, line);) {
            while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
                line.pop_back();
            if (line.empty() || line[0] == '#') continue;
            LATTICESKIN_RETURN_IF_ERROR(add_argument(line, models));
        }
    }
    std::vector<Input> inputs;
    std::set<std::string> taken;
    for (const std::filesystem::path& model : models) {
        const std::string stem = model.stem().empty() ? "model" : model.stem().string();
        std::string unique = stem;
        for (int n = 2; taken.count(unique) != 0; ++n)
            unique = stem + "-" + std::to_string(n);
        taken.insert(unique);
        inputs.push_back({model, unique});
    }
    return inputs;
}

}  // namespace latticeskin::turntable
