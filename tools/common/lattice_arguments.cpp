#include "lattice_arguments.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "latticeskin/lattice/lattice_file.h"
#include "latticeskin/offline/character_builder.h"

namespace latticeskin::tools {

namespace {

bool parse_number(const char* text, double& out) {
    if (text == nullptr) return false;
    char* end = nullptr;
    out = std::strtod(text, &end);
    return end != text && *end == '\0' && std::isfinite(out);
}

bool parse_positive(const char* text, double& out) {
    return parse_number(text, out) && out > 0.0;
}

// A whole number in [minimum, 2^32 - 1].
bool parse_count(const char* text, std::uint32_t minimum, std::uint32_t& out) {
    double value = 0.0;
    if (!parse_number(text, value) || value != std::floor(value) || value < minimum ||
        value > double(std::numeric_limits<std::uint32_t>::max())) {
        return false;
    }
    out = static_cast<std::uint32_t>(value);
    return true;
}

}  // namespace

bool parse_lattice_option(std::string_view arg, const std::function<const char*()>& next,
                          LatticeArguments& out, std::string& error) {
    character::CharacterOptions& o = out.options;
    const auto real = [&](double& field, bool positive, const char* what) {
        const char* text = next();
        if (!(positive ? parse_positive(text, field) : parse_number(text, field))) {
            error = std::string(arg) + " needs " + what;
        }
    };
    const auto count = [&](std::uint32_t& field, std::uint32_t minimum, const char* what) {
        if (!parse_count(next(), minimum, field)) error = std::string(arg) + " needs " + what;
    };
    if (arg == "--lattice-resolution") {
        const char* text = next();
        unsigned nx = 0, ny = 0, nz = 0;
        char extra = 0;
        if (text == nullptr || std::sscanf(text, "%u,%u,%u%c", &nx, &ny, &nz, &extra) != 3) {
            error = "--lattice-resolution needs NX,NY,NZ control points per axis";
        } else {
            o.lattice.resolution = lattice::LatticeDims{nx, ny, nz};
        }
    } else if (arg == "--cell-size") {
        real(o.lattice.cell_size, true, "a positive fraction of the diagonal");
    } else if (arg == "--max-control-points") {
        count(o.lattice.max_control_points, 64, "a whole number of at least 64");
    } else if (arg == "--margin") {
        real(o.lattice.margin, false, "a fraction of the diagonal");
    } else if (arg == "--lattice-file") {
        const char* text = next();
        if (text == nullptr)
            error = "--lattice-file needs a file";
        else
            out.lattice_file = text;
    } else if (arg == "--bones") {
        count(o.skeletal.bones_per_point, 1, "a positive whole number");
    } else if (arg == "--smoothness") {
        real(o.skeletal.smoothness, true, "a positive number");
    } else if (arg == "--rigid-prior") {
        real(o.skeletal.rigid_prior, true, "a positive number");
    } else if (arg == "--direct-threshold") {
        real(o.direct_threshold, true, "a positive fraction of the diagonal");
    } else if (arg == "--samples-per-clip") {
        count(o.samples_per_clip, 0, "a whole number");
    } else if (arg == "--no-refinement") {
        o.refinement = false;
    } else if (arg == "--refine-threshold") {
        real(o.refine.threshold, true, "a positive fraction of the diagonal");
    } else if (arg == "--refine-hysteresis") {
        real(o.refine.hysteresis, true, "a number in (0, 1]");
    } else if (arg == "--refine-depth") {
        count(o.refine.max_depth, 0, "a whole number");
    } else if (arg == "--refine-budget") {
        count(o.refine.triangle_budget, 0, "a whole number of triangles");
    } else if (arg == "--refine-budget-factor") {
        real(o.refine_budget_factor, true, "a multiple of the triangles");
    } else if (arg == "--refine-boundary") {
        const char* text = next();
        const std::string_view policy = text == nullptr ? "" : text;
        if (policy == "split") {
            o.refine.boundary = refine::BoundaryPolicy::split;
        } else if (policy == "resubdivide") {
            o.refine.boundary = refine::BoundaryPolicy::resubdivide;
        } else {
            error = "--refine-boundary needs split or resubdivide";
        }
    } else if (arg == "--refine-exact") {
        o.refine.use_bounds = false;
    } else {
        return false;
    }
    out.given = true;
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
