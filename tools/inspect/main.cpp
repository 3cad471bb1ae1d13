// latticeskin-inspect MODEL [--anim NAME|INDEX] [--times t1,t2,...] [--mode lbs|lattice]
//                     [lattice options, see tools/common/lattice_arguments.h] [--json]
//
// MODEL is a glTF or GLB file, or a bake (latticeskin-bake), whose model and character are
// used as they are (no asset options then).
// Without --times: a summary of the model (as JSON with --json). With --times: JSON on stdout
// with the world-space deformed positions of every mesh primitive and the world matrices of
// every joint and node at those times, in the format of ../shared/assets/reference/, so that
// any glTF can be compared with another implementation. Exit status 0 on success, 1 with a
// one-line error on stderr for a file it refuses, 2 for a bad command line (--help: usage,
// status 0). --mode lattice
// deforms through the skeletal lattice (refinement off, so vertices correspond one to one),
// with a lattice fitted by control points per axis or cell size (a fraction of the
// bounding-box diagonal), or loaded from a lattice file.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "deformer.h"
#include "dump.h"
#include "latticeskin/character/bake.h"
#include "latticeskin/cli/cli.h"
#include "latticeskin/gltf/import.h"
#include "summary.h"

namespace {

using namespace latticeskin;

struct Arguments {
    std::string model;
    std::string anim;  // empty: none
    bool has_times = false;
    std::vector<double> times;
    std::string mode = "lbs";
    bool json = false;
    tools::LatticeArguments lattice;
};

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-inspect: %s\n", message.c_str());
    return 1;
}

std::string usage_text() {
    return std::string(
               "usage: latticeskin-inspect MODEL|BAKE [--anim NAME|INDEX] [--times t1,t2,...] "
               "[--mode ") +
           inspect::deformer_modes() + "]\n                          " + tools::lattice_usage +
           " [--json]\n"
           "Without --times: a summary of the glTF, GLB or bake file MODEL (JSON with --json). "
           "With\n"
           "--times: JSON on stdout with the deformed positions of every mesh primitive and the\n"
           "world matrices of every joint and node at those times (seconds), in the format of\n"
           "../shared/assets/reference/. --mode lattice deforms through the skeletal lattice\n"
           "(fitted by control points per axis, by cell size as a fraction of the bounding-box\n"
           "diagonal, or loaded from a lattice file), lbs (the default) by linear blend "
           "skinning.\n" LATTICESKIN_CLI_EXIT_STATUS_HELP;
}

int usage(const std::string& message) {
    return cli::usage_error("latticeskin-inspect", message, usage_text().c_str());
}

bool parse_times(const std::string& text, std::vector<double>& times) {
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t end = std::min(text.find(',', start), text.size());
        const std::string item = text.substr(start, end - start);
        char* stop = nullptr;
        const double value = std::strtod(item.c_str(), &stop);
        if (item.empty() || stop != item.c_str() + item.size() || !std::isfinite(value))
            return false;
        times.push_back(value);
        start = end + 1;
    }
    return !times.empty();
}

// --anim as an index when it is a number in range, else as a name.
Result<std::int32_t> find_clip(const anim::Model& model, const std::string& anim) {
    char* stop = nullptr;
    const long index = std::strtol(anim.c_str(), &stop, 10);
    if (!anim.empty() && stop == anim.c_str() + anim.size() && index >= 0 &&
        std::size_t(index) < model.clips.size()) {
        return std::int32_t(index);
    }
    if (const std::optional<std::uint32_t> named = model.find_clip(anim))
        return std::int32_t(*named);
    return invalid_argument(
        format("--anim %s: no animation with that index or name (%zu animations)", anim.c_str(),
               model.clips.size()));
}

void collect_warning(void* user, LogLevel level, std::string_view message) {
    if (level != LogLevel::info)
        static_cast<std::vector<std::string>*>(user)->emplace_back(message);
}

}  // namespace

int main(int argc, char** argv) {
    Arguments arguments;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const auto value = [&](std::string& out) {
            if (i + 1 == argc) return false;
            out = argv[++i];
            return true;
        };
        std::string text;
        std::string error;
        if (cli::is_help(arg)) {
            std::printf("%s", usage_text().c_str());
            return cli::exit_success;
        }
        if (tools::parse_lattice_option(
                arg, [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; },
                arguments.lattice, error)) {
            if (!error.empty()) return usage(error);
        } else if (arg == "--anim") {
            if (!value(arguments.anim)) return usage("--anim needs a name or an index");
        } else if (arg == "--times") {
            if (!value(text) || !parse_times(text, arguments.times))
                return usage("--times needs finite numbers t1,t2,...");
            arguments.has_times = true;
        } else if (arg == "--mode") {
            if (!value(arguments.mode)) return usage("--mode needs a mode");
            if (!inspect::is_deformer_mode(arguments.mode)) {
                return usage("--mode " + arguments.mode +
                             " is not supported (supported: " + inspect::deformer_modes() + ")");
            }
        } else if (arg == "--json") {
            arguments.json = true;
        } else if (!arg.empty() && arg[0] == '-') {
            return usage("unknown option " + arg);
        } else if (arguments.model.empty()) {
            arguments.model = arg;
        } else {
            return usage("more than one model given");
        }
    }
    if (arguments.model.empty()) return usage("no model given");

    try {
        std::vector<std::string> warnings;
        std::shared_ptr<const anim::Model> model;
        std::shared_ptr<const character::CharacterAsset> baked;  // MODEL is a bake
        if (character::is_bake_file(arguments.model)) {
            if (arguments.lattice.given) {
                return usage("a bake holds its own character: no asset options with it");
            }
            Result<character::CharacterAsset> loaded = character::load_bake_file(arguments.model);
            if (!loaded) return fail(loaded.status().message());
            baked = std::make_shared<const character::CharacterAsset>(std::move(loaded).value());
            model = baked->shared_model();
        } else {
            gltf::ImportOptions options;
            options.log = LogSink{collect_warning, &warnings};
            Result<anim::Model> imported = gltf::import_file(arguments.model, options);
            if (!imported) return fail(imported.status().message());
            model = std::make_shared<const anim::Model>(std::move(imported).value());
        }

        std::int32_t clip = -1;
        if (!arguments.anim.empty()) {
            const Result<std::int32_t> found = find_clip(*model, arguments.anim);
            if (!found) return fail(found.status().message());
            clip = *found;
        }
        Result<std::unique_ptr<inspect::Deformer>> deformer =
            inspect::make_deformer(arguments.mode, model, arguments.lattice, baked);
        if (!deformer) return fail(deformer.status().message());

        if (!arguments.has_times) {
            if (arguments.json) {
                std::printf(
                    "%s\n",
                    inspect::summary_json(arguments.model, *model, warnings).dump(2).c_str());
            } else {
                std::printf("%s", inspect::summary_text(arguments.model, *model, warnings).c_str());
            }
            return 0;
        }
        inspect::DumpRequest request;
        request.model_path = arguments.model;
        request.clip = clip;
        request.times = arguments.times;
        request.mode = arguments.mode;
        request.warnings = warnings;
        const Result<inspect::Json> dumped = inspect::dump(model, request, **deformer);
        if (!dumped) return fail(dumped.status().message());
        std::printf("%s\n", dumped->dump().c_str());
        return 0;
    } catch (const std::exception& exception) {
        return fail(exception.what());
    }
}
