// latticeskin-table1: the paper's Table 1 (§7) for the cube and bookcase built in code and for
// any glTF meshes given. Each model gets a box lattice fitted around it, bent along y by the
// RBF controller on the lattice's corners (Eq. 3, phi(r) = r, the same bend for every model)
// and refined; printed are its undeformed and deformed triangle counts beside the paper's and
// where along y the added triangles lie. --json prints one object keyed by model name (a
// file's stem); --images DIR writes Plate 1.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <latticeskin/gltf/import.h>
#include <latticeskin/scenarios/shapes.h>
#include <latticeskin/scenarios/table1.h>

#include "model_mesh.h"
#ifdef LATTICESKIN_TABLE1_IMAGES
#include "plate.h"
#endif

using namespace latticeskin;

namespace {

constexpr const char* kUsage =
    "usage: latticeskin-table1 [MODEL.gltf|.glb ...] [--json] [--images DIR]\n"
    "Bends the cube and bookcase built in code, and every MODEL (its meshes at rest), along y\n"
    "with the RBF controller on the corners of a 5x8x5 box lattice (a quarter turn), refines\n"
    "them, and prints the triangle counts undeformed and deformed beside the paper's Table 1\n"
    "and where the added triangles lie (10 bins along y, low to high). --json: one object keyed\n"
    "by model name (the file's stem) with undeformed, deformed and added_histogram. --images\n"
    "DIR: Plate 1, each model undeformed and bent in wireframe (plate1-NAME.png, plate1.png).\n";

struct Options {
    std::vector<std::filesystem::path> models;
    bool json = false;
    std::optional<std::filesystem::path> images;
};

int usage_error(const std::string& message) {
    std::fprintf(stderr, "latticeskin-table1: %s\n%s", message.c_str(), kUsage);
    return 2;
}

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-table1: %s\n", message.c_str());
    return 1;
}

std::optional<int> parse(int argc, char** argv, Options& options) {
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::printf("%s", kUsage);
            return 0;
        } else if (arg == "--json") {
            options.json = true;
        } else if (arg == "--images") {
            if (i + 1 == argc) return usage_error("--images needs a folder");
            options.images = argv[++i];
        } else if (!arg.empty() && arg[0] != '-') {
            options.models.emplace_back(arg);
        } else {
            return usage_error("unknown argument '" + arg + "'");
        }
    }
    return std::nullopt;
}

std::string lower(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

const scenarios::PaperRow* paper_row(const std::string& model) {
    for (const scenarios::PaperRow& row : scenarios::paper_table1())
        if (lower(model) == row.model) return &row;
    return nullptr;
}

struct Model {
    std::string name;
    scenarios::TriangleMesh mesh;
    scenarios::Table1Bend bend;
};

}  // namespace

int main(int argc, char** argv) {
    Options options;
    if (const std::optional<int> code = parse(argc, argv, options)) return *code;
#ifndef LATTICESKIN_TABLE1_IMAGES
    if (options.images) return fail("--images: built without OpenGL (LATTICESKIN_BUILD_GL=OFF)");
#endif

    // The built-in models first, then the files, each named by its stem.
    std::vector<std::pair<std::string, scenarios::TriangleMesh>> meshes;
    meshes.emplace_back("cube", scenarios::make_box(glm::dvec3(-1.0), glm::dvec3(1.0)));
    meshes.emplace_back("bookcase", scenarios::make_bookcase());
    for (const std::filesystem::path& path : options.models) {
        const std::string name = path.stem().string();
        for (const auto& [taken, mesh] : meshes) {
            if (taken == name) {
                return fail(path.string() + ": the name '" + name +
                            "' is taken (models are named by their file's stem)");
            }
        }
        Result<anim::Model> model = gltf::import_file(path);
        if (!model) return fail(model.status().message());
        Result<scenarios::TriangleMesh> mesh = table1::static_mesh(*model);
        if (!mesh) return fail(path.string() + ": " + mesh.status().message());
        meshes.emplace_back(name, std::move(mesh).value());
    }
    std::vector<std::unique_ptr<Model>> models;
    for (auto& [name, mesh] : meshes) {
        Result<scenarios::Table1Bend> bend = scenarios::bend_table1_model(name, mesh);
        if (!bend) return fail(bend.status().message());
        models.push_back(
            std::unique_ptr<Model>(new Model{name, std::move(mesh), std::move(bend).value()}));
    }

    if (options.json) {
        nlohmann::ordered_json out = nlohmann::ordered_json::object();
        for (const std::unique_ptr<Model>& m : models) {
            const scenarios::Table1Row& row = m->bend.row;
            out[row.model] = {{"undeformed", row.undeformed},
                              {"deformed", row.deformed},
                              {"added_histogram", row.added_histogram}};
        }
        std::printf("%s\n", out.dump(2).c_str());
    } else {
        const refine::RefineOptions refine = scenarios::table1_options();
        std::printf(
            "Table 1: bent along y by the RBF controller on the corners of a %ux%ux%u box lattice "
            "(a quarter turn), refined (threshold %g of the diagonal, depth %u, %s policy)\n\n",
            scenarios::table1_lattice.nx, scenarios::table1_lattice.ny,
            scenarios::table1_lattice.nz, refine.threshold, refine.max_depth,
            refine::to_string(refine.boundary));
        std::printf("%-16s %10s %10s %8s   %s\n", "model", "undeformed", "deformed", "ratio",
                    "paper (undeformed -> deformed)");
        for (const std::unique_ptr<Model>& m : models) {
            const scenarios::Table1Row& row = m->bend.row;
            const scenarios::PaperRow* paper = paper_row(row.model);
            std::printf("%-16s %10u %10u %8.2f   ", row.model.c_str(), row.undeformed, row.deformed,
                        double(row.deformed) / row.undeformed);
            if (paper) {
                std::printf("%u -> %u (%.2f)\n", paper->undeformed, paper->deformed,
                            double(paper->deformed) / paper->undeformed);
            } else {
                std::printf("-\n");
            }
        }
        std::printf("\nthe paper's models:");
        for (const scenarios::PaperRow& row : scenarios::paper_table1())
            std::printf(" %s %u -> %u;", row.model, row.undeformed, row.deformed);
        std::printf("\n\nadded triangles along y (%zu bins of the model's height, low to high):\n",
                    scenarios::table1_bins);
        for (const std::unique_ptr<Model>& m : models) {
            std::printf("%-16s", m->bend.row.model.c_str());
            for (const std::int64_t added : m->bend.row.added_histogram)
                std::printf(" %6lld", static_cast<long long>(added));
            std::printf("\n");
        }
    }

#ifdef LATTICESKIN_TABLE1_IMAGES
    if (options.images) {
        std::vector<table1::PlateModel> plate;
        for (const std::unique_ptr<Model>& m : models)
            plate.push_back({&m->mesh, &m->bend});
        Result<std::vector<std::filesystem::path>> written =
            table1::write_plate(*options.images, plate);
        if (!written) return fail(written.status().message());
        // With --json stdout is the JSON alone.
        std::fprintf(options.json ? stderr : stdout, "%sPlate 1: %s\n", options.json ? "" : "\n",
                     written->back().c_str());
    }
#endif
    return 0;
}
