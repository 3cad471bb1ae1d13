// latticeskin-bake MODEL [asset options] -o FILE       computes the offline part of a character
// latticeskin-bake --builtin default|tube [...] -o FILE  ... of a model built into the programs
// latticeskin-bake --info FILE                        describes a bake
//
// The bake holds the model and everything offline::build_character computes (lattices, LTTs,
// embeddings, control-point coefficients, the per-vertex choice, refinement meshes), so a
// runtime loads it (character::load_bake) without the glTF and without recomputing. The asset
// options (every CharacterOptions field) are listed in tools/common/lattice_arguments.h. Exit
// status 0, 1 with a one-line error for a file it refuses, 2 for a bad command line (--help:
// usage, status 0).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "lattice_arguments.h"
#include "latticeskin/character/bake.h"
#include "latticeskin/cli/cli.h"
#include "latticeskin/common/binary_file.h"
#include "latticeskin/gltf/import.h"
#include "latticeskin/offline/bake_writer.h"
#include "latticeskin/procedural/builtin.h"

namespace {

using namespace latticeskin;

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-bake: %s\n", message.c_str());
    return 1;
}

std::string usage_text() {
    return std::string("usage: latticeskin-bake MODEL|--builtin default|tube ") +
           tools::lattice_usage +
           " -o FILE\n"
           "       latticeskin-bake --info FILE\n"
           "Computes the offline part of a character from the glTF or GLB file MODEL (lattice\n"
           "fit, LTT, embeddings, control-point coefficients, the per-vertex choice) and writes\n"
           "it to the bake FILE, which the runtime loads instead of recomputing; --info describes\n"
           "a bake. --builtin bakes a model built into the programs instead of a file: the\n"
           "default asset (the procedural body the turntable shows with no MODEL) or the bending\n"
           "tube.\n" LATTICESKIN_CLI_EXIT_STATUS_HELP;
}

int usage(const std::string& message) {
    return cli::usage_error("latticeskin-bake", message, usage_text().c_str());
}

void print_warning(void*, LogLevel, std::string_view message) {
    std::fprintf(stderr, "latticeskin-bake: warning: %.*s\n", int(message.size()), message.data());
}

int info(const std::string& path) {
    Result<latticeskin::Vector<std::uint8_t>> bytes =
        read_file(path, character::max_bake_bytes, "bake");
    if (!bytes) return fail(bytes.status().message());
    Result<character::CharacterAsset> asset = character::load_bake(*bytes, path);
    if (!asset) return fail(asset.status().message());
    const character::CharacterOptions& o = asset->options();
    const anim::Model& model = asset->model();
    std::printf("%s: latticeskin bake version %u, %zu bytes\n", path.c_str(),
                character::bake_file_version, bytes->size());
    std::printf("model: %u joints, %zu meshes, %zu skins, %zu clips, %zu images\n",
                model.skeleton.joint_count(), model.meshes.size(), model.skins.size(),
                model.clips.size(), model.images.size());
    if (asset->lattice_given()) {
        std::printf("lattice: from a lattice file\n");
    } else if (o.lattice.resolution) {
        std::printf("lattice: fitted box, %ux%ux%u control points\n", o.lattice.resolution->nx,
                    o.lattice.resolution->ny, o.lattice.resolution->nz);
    } else {
        std::printf(
            "lattice: fitted box, cell size %g of the diagonal, at most %u control points\n",
            o.lattice.cell_size, o.lattice.max_control_points);
    }
    std::printf(
        "bones per control point %u, smoothness %g, direct threshold %g, %u samples per "
        "clip\n",
        o.skeletal.bones_per_point, o.skeletal.smoothness, o.direct_threshold, o.samples_per_clip);
    for (const character::SkeletonLattice& sl : asset->skeleton_lattices()) {
        const lattice::LatticeDims& dims = sl.lattice.dims();
        std::string skins;
        for (const std::uint32_t s : sl.skins)
            skins += format("%sskins[%u]", skins.empty() ? "" : ", ", s);
        std::printf(
            "%s: %zu joints, %ux%ux%u lattice (%zu control points), %u bones each, bind-pose "
            "diagonal %g\n",
            skins.c_str(), sl.joints.size(), dims.nx, dims.ny, dims.nz, dims.point_count(),
            sl.weights.bones_per_point, sl.diagonal);
    }
    for (const character::LatticePrimitive& lp : asset->primitives()) {
        const std::size_t vertices = lp.direct_weight.size();
        const std::size_t direct = static_cast<std::size_t>(
            std::count(lp.direct_weight.begin(), lp.direct_weight.end(), 1.0f));
        std::printf(
            "meshes[%u].primitives[%u]: %zu vertices: %u on the lattice (%.1f%%), %zu "
            "blended, %zu skinned directly; %u triangles, %u refinable\n",
            lp.mesh, lp.primitive, vertices, lp.lattice_vertex_count,
            vertices ? 100.0 * lp.lattice_vertex_count / vertices : 0.0,
            vertices - lp.lattice_vertex_count - direct, direct, lp.refine_mesh.triangle_count(),
            lp.refine_mesh.stats().roots_by_state[0]);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::string model_path, output, info_path;
    std::optional<procedural::BuiltinModel> builtin;
    tools::LatticeArguments lattice;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const auto next = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        std::string error;
        if (cli::is_help(arg)) {
            std::printf("%s", usage_text().c_str());
            return cli::exit_success;
        }
        if (tools::parse_lattice_option(arg, next, lattice, error)) {
            if (!error.empty()) return usage(error);
        } else if (arg == "-o") {
            const char* value = next();
            if (value == nullptr) return usage("-o needs a file");
            output = value;
        } else if (arg == "--builtin") {
            const char* value = next();
            if (value == nullptr) return usage("--builtin needs default or tube");
            builtin = procedural::parse_builtin_model(value);
            if (!builtin)
                return usage(std::string("--builtin: '") + value + "' is not default or tube");
        } else if (arg == "--info") {
            const char* value = next();
            if (value == nullptr) return usage("--info needs a bake file");
            info_path = value;
        } else if (!arg.empty() && arg[0] == '-') {
            return usage("unknown option " + arg);
        } else if (model_path.empty()) {
            model_path = arg;
        } else {
            return usage("more than one model given");
        }
    }
    if (!info_path.empty()) return info(info_path);
    if (model_path.empty() == !builtin) return usage("give one MODEL or --builtin");
    if (output.empty()) return usage("no output file given (-o FILE)");

    gltf::ImportOptions options;
    options.log = LogSink{print_warning, nullptr};
    Result<anim::Model> imported = builtin ? procedural::build_builtin_model(*builtin)
                                           : gltf::import_file(model_path, options);
    if (!imported) return fail(imported.status().message());
    const auto model = std::make_shared<const anim::Model>(std::move(imported).value());
    Result<character::CharacterAsset> asset = tools::build_character(model, lattice, options.log);
    if (!asset) return fail(asset.status().message());
    if (asset->skeleton_lattices().empty()) {
        return fail((builtin ? std::string("the built-in model") : model_path) +
                    ": no skinned mesh to bake (node-animated and morph-only models "
                    "play through the reference path)");
    }
    if (Status status = offline::save_bake_file(*asset, output); !status.ok()) {
        return fail(status.message());
    }
    std::printf("%s: %zu skeleton lattice(s), %.1f%% of vertices on the lattice\n", output.c_str(),
                asset->skeleton_lattices().size(), 100.0 * asset->lattice_vertex_fraction());
    return 0;
}
