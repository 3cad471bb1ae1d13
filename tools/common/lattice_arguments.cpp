#include "lattice_arguments.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "latticeskin/lattice/lattice_file.h"
#include "latticeskin/offline/character_builder.h"

namespace latticeskin::tools {

namespace {

bool parse_positive(const char* text, double& out) {
    if (text == nullptr) return false;
    char* end = nullptr;
    out = std::strtod(text, &end);
    return end != text && *end == '\0' && std::isfinite(out) && out > 0.0;
}

}  // namespace

bool parse_lattice_option(std::string_view arg, const std::function<const char*()>& next,
                          LatticeArguments& out, std::string& error) {
    if (arg == "--lattice-resolution") {
        const char* text = next();
        unsigned nx = 0, ny = 0, nz = 0;
        char extra = 0;
        if (text == nullptr || std::sscanf(text, "%u,%u,%u%c", &nx, &ny, &nz, &extra) != 3) {
            error = "--lattice-resolution needs NX,NY,NZ control points per axis";
        } else {
            out.options.lattice.resolution = lattice::LatticeDims{nx, ny, nz};
        }
    } else if (arg == "--cell-size") {
        if (!parse_positive(next(), out.options.lattice.cell_size)) {
            error = "--cell-size needs a positive fraction of the diagonal";
        }
    } else if (arg == "--lattice-file") {
        const char* text = next();
        if (text == nullptr)
            error = "--lattice-file needs a file";
        else
            out.lattice_file = text;
    } else if (arg == "--bones") {
        double bones = 0.0;
        if (!parse_positive(next(), bones) || bones != std::floor(bones)) {
            error = "--bones needs a positive whole number";
        } else {
            out.options.skeletal.bones_per_point = static_cast<std::uint32_t>(bones);
        }
    } else if (arg == "--direct-threshold") {
        if (!parse_positive(next(), out.options.direct_threshold)) {
            error = "--direct-threshold needs a positive fraction of the diagonal";
        }
    } else {
        return false;
    }
    return true;
}

Result<character::CharacterAsset> build_character(std::shared_ptr<const anim::Model> model,
                                                  const LatticeArguments& arguments,
                                                  const LogSink& log) {
    if (arguments.lattice_file.empty()) {
        return offline::build_character(std::move(model), arguments.options, log);
    }
    Result<lattice::Lattice> lattice = lattice::load_lattice_file(arguments.lattice_file);
    if (!lattice) return lattice.status();
    return offline::build_character_with_lattice(std::move(model), *lattice, arguments.options,
                                                 log);
}

}  // namespace latticeskin::tools
