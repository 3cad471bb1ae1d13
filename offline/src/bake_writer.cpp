// Writing bakes, and load_or_build: the offline side of latticeskin/character/bake.h.
#include "latticeskin/offline/bake_writer.h"

#include "latticeskin/character/bake.h"
#include "latticeskin/common/binary_file.h"
#include "latticeskin/lattice/lattice_file.h"
#include "latticeskin/offline/character_builder.h"

namespace latticeskin::offline {

using character::CharacterAsset;
using character::CharacterOptions;
using character::LatticeFitOptions;
using character::LatticePrimitive;
using character::SkinLattice;

namespace {

// Every option, so that a loaded asset behaves as the one that was saved (refinement included)
// and load_or_build can tell whether the caller asks for the same.
void write_options(ByteWriter& out, const CharacterOptions& options, bool lattice_given) {
    const LatticeFitOptions& fit = options.lattice;
    out.u8(fit.resolution ? 1 : 0);
    const lattice::LatticeDims dims = fit.resolution.value_or(lattice::LatticeDims{});
    out.u32(dims.nx);
    out.u32(dims.ny);
    out.u32(dims.nz);
    out.f64(fit.cell_size);
    out.u32(fit.max_control_points);
    out.f64(fit.margin);
    out.u32(options.skeletal.bones_per_point);
    out.f64(options.skeletal.smoothness);
    out.f64(options.skeletal.rigid_prior);
    out.f64(options.direct_threshold);
    out.u32(options.samples_per_clip);
    out.u8(options.refinement ? 1 : 0);
    out.f64(options.refine.threshold);
    out.f64(options.refine.hysteresis);
    out.u32(options.refine.max_depth);
    out.u32(options.refine.triangle_budget);
    out.u8(static_cast<std::uint8_t>(options.refine.boundary));
    out.u8(options.refine.use_bounds ? 1 : 0);
    out.f64(options.refine_budget_factor);
    out.u8(lattice_given ? 1 : 0);
}

bool same_options(const CharacterOptions& a, const CharacterOptions& b) {
    const refine::RefineOptions &ra = a.refine, &rb = b.refine;
    return a.lattice.resolution == b.lattice.resolution &&
           a.lattice.cell_size == b.lattice.cell_size &&
           a.lattice.max_control_points == b.lattice.max_control_points &&
           a.lattice.margin == b.lattice.margin &&
           a.skeletal.bones_per_point == b.skeletal.bones_per_point &&
           a.skeletal.smoothness == b.skeletal.smoothness &&
           a.skeletal.rigid_prior == b.skeletal.rigid_prior &&
           a.direct_threshold == b.direct_threshold && a.samples_per_clip == b.samples_per_clip &&
           a.refinement == b.refinement && ra.threshold == rb.threshold &&
           ra.hysteresis == rb.hysteresis && ra.max_depth == rb.max_depth &&
           ra.triangle_budget == rb.triangle_budget && ra.boundary == rb.boundary &&
           ra.use_bounds == rb.use_bounds && a.refine_budget_factor == b.refine_budget_factor;
}

}  // namespace

std::vector<std::uint8_t> save_bake(const CharacterAsset& asset) {
    ByteWriter out;
    out.u64(character::model_fingerprint(asset.model()));
    write_options(out, asset.options(), asset.lattice_given());
    out.u32(static_cast<std::uint32_t>(asset.skin_lattices().size()));
    for (const SkinLattice& sl : asset.skin_lattices()) {
        out.u32(sl.skin);
        out.f64(sl.diagonal);
        const std::vector<std::uint8_t> lattice = lattice::save_lattice(sl.lattice);
        out.u64(lattice.size());
        out.bytes(lattice);
        out.u32(sl.weights.bones_per_point);
        out.u32(sl.weights.joint_count);
        out.u64(sl.weights.joints.size());
        for (std::size_t s = 0; s < sl.weights.joints.size(); ++s) {
            out.u32(sl.weights.joints[s]);
            for (int c = 0; c < 4; ++c)
                out.f32(sl.weights.coefficients[s][c]);
        }
    }
    out.u32(static_cast<std::uint32_t>(asset.primitives().size()));
    for (const LatticePrimitive& lp : asset.primitives()) {
        out.u32(lp.mesh);
        out.u32(lp.primitive);
        out.u32(lp.skin_lattice);
        out.u32(static_cast<std::uint32_t>(lp.embeddings.size()));
        for (std::size_t v = 0; v < lp.embeddings.size(); ++v) {
            out.u32(lp.embeddings[v].cell);
            for (int a = 0; a < 3; ++a)
                out.f32(lp.embeddings[v].stu[a]);
            out.f32(lp.direct_weight[v]);
        }
    }
    return frame_file(character::bake_file_magic, character::bake_file_version, out.data());
}

Status save_bake_file(const CharacterAsset& asset, const std::filesystem::path& path) {
    return write_file(path, save_bake(asset));
}

Result<CharacterAsset> load_or_build(std::shared_ptr<const anim::Model> model,
                                     const CharacterOptions& options,
                                     const std::filesystem::path& bake, const LogSink& log) {
    std::error_code error;
    if (std::filesystem::exists(bake, error)) {
        Result<CharacterAsset> loaded = character::load_bake_file(bake, model);
        if (loaded && !loaded->lattice_given() && same_options(loaded->options(), options)) {
            return loaded;
        }
        log.warn(loaded ? format("%s: made with other options; rebuilding", bake.string().c_str())
                        : loaded.status().message() + "; rebuilding");
    }
    return build_character(std::move(model), options, log);
}

}  // namespace latticeskin::offline
