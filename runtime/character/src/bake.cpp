#include "latticeskin/character/bake.h"

#include <cmath>
#include <cstring>

#include "character_internal.h"
#include "latticeskin/common/binary_file.h"
#include "latticeskin/lattice/lattice_file.h"

namespace latticeskin::character {

namespace {

// A bake holds at most a few lattices of max_lattice_points plus per-vertex data: anything
// larger is not a bake.
constexpr std::uint64_t max_bake_bytes = std::uint64_t(1) << 31;

// FNV-1a over the bytes of plain values and arrays, in a fixed order.
class Fingerprint {
public:
    template <class T>
    void add(const T& value) {
        add_bytes(&value, sizeof value);
    }
    template <class T>
    void add(const std::vector<T>& values) {
        add(values.size());
        if (!values.empty()) add_bytes(values.data(), values.size() * sizeof(T));
    }
    std::uint64_t value() const { return hash_; }

private:
    void add_bytes(const void* data, std::size_t size) {
        const auto* bytes = static_cast<const std::uint8_t*>(data);
        for (std::size_t i = 0; i < size; ++i) {
            hash_ ^= bytes[i];
            hash_ *= 1099511628211ull;
        }
    }
    std::uint64_t hash_ = 14695981039346656037ull;
};

Status bake_error(std::string_view name, const std::string& message) {
    return invalid_data(std::string(name) + ": " + message);
}

// A flag byte is 0 or 1, so that a loaded bake saves back to the same bytes.
bool read_flag(ByteReader& in, bool& ok) {
    const std::uint8_t byte = in.u8();
    ok = ok && byte <= 1;
    return byte == 1;
}

Result<CharacterOptions> read_options(ByteReader& in, std::string_view name, bool& lattice_given) {
    CharacterOptions options;
    bool flags_ok = true;
    const bool has_resolution = read_flag(in, flags_ok);
    lattice::LatticeDims dims;
    dims.nx = in.u32();
    dims.ny = in.u32();
    dims.nz = in.u32();
    if (has_resolution) options.lattice.resolution = dims;
    options.lattice.cell_size = in.f64();
    options.lattice.max_control_points = in.u32();
    options.lattice.margin = in.f64();
    options.skeletal.bones_per_point = in.u32();
    options.skeletal.smoothness = in.f64();
    options.skeletal.rigid_prior = in.f64();
    options.direct_threshold = in.f64();
    options.samples_per_clip = in.u32();
    options.refinement = read_flag(in, flags_ok);
    options.refine.threshold = in.f64();
    options.refine.hysteresis = in.f64();
    options.refine.max_depth = in.u32();
    options.refine.triangle_budget = in.u32();
    const std::uint8_t boundary = in.u8();
    options.refine.boundary = static_cast<refine::BoundaryPolicy>(boundary);
    options.refine.use_bounds = read_flag(in, flags_ok);
    options.refine_budget_factor = in.f64();
    lattice_given = read_flag(in, flags_ok);
    if (in.overrun()) return bake_error(name, "truncated options");
    if (!flags_ok || boundary > std::uint8_t(refine::BoundaryPolicy::resubdivide) ||
        (!has_resolution && dims.point_count() != 0)) {
        return bake_error(name, "options: a flag or the boundary policy is out of range");
    }
    if (Status status = validate(options); !status.ok()) {
        return status.with_context(std::string(name) + ": options: ");
    }
    return options;
}

// Everything a bake stores, before it meets its model.
struct BakeContents {
    std::uint64_t fingerprint = 0;
    CharacterOptions options;
    bool lattice_given = false;
    std::vector<SkinLattice> skin_lattices;
    std::vector<StoredPrimitive> primitives;
};

Result<BakeContents> parse_bake(std::span<const std::uint8_t> bytes, std::string_view name) {
    Result<std::span<const std::uint8_t>> payload =
        unframe_file(bytes, name, bake_file_magic, bake_file_version, "bake");
    if (!payload) return payload.status();
    ByteReader in(*payload);
    BakeContents contents;
    contents.fingerprint = in.u64();
    Result<CharacterOptions> options = read_options(in, name, contents.lattice_given);
    if (!options) return options.status();
    contents.options = *options;
    const std::uint32_t lattice_count = in.u32();
    if (in.overrun()) return bake_error(name, "truncated header fields");
    // Each lattice needs at least its fixed fields (a framed lattice file and counts).
    if (lattice_count > in.remaining() / (file_header_size + 32)) {
        return bake_error(name, format("declares %u skin lattices, more than its %zu bytes hold",
                                       lattice_count, in.remaining()));
    }
    for (std::uint32_t l = 0; l < lattice_count; ++l) {
        const std::string where = format("skin lattice %u: ", l);
        const std::uint32_t skin = in.u32();
        const double diagonal = in.f64();
        const std::uint64_t lattice_bytes = in.u64();
        if (in.overrun() || lattice_bytes > in.remaining()) {
            return bake_error(name, where + "truncated lattice");
        }
        std::vector<std::uint8_t> blob(lattice_bytes);
        for (std::uint8_t& b : blob)
            b = in.u8();
        Result<lattice::Lattice> lattice =
            lattice::load_lattice(blob, std::string(name) + ": " + where + "lattice");
        if (!lattice) return lattice.status();
        control::SkeletalLatticeWeights weights;
        weights.dims = lattice->dims();
        weights.bones_per_point = in.u32();
        weights.joint_count = in.u32();
        const std::uint64_t slots = in.u64();
        if (in.overrun() ||
            slots != weights.point_count() * std::uint64_t(weights.bones_per_point) ||
            slots > in.remaining() / 20) {
            return bake_error(name, where + format("%llu coefficient slots do not fit %zu control "
                                                   "points x %u bones in the bytes left",
                                                   static_cast<unsigned long long>(slots),
                                                   weights.point_count(), weights.bones_per_point));
        }
        weights.joints.resize(slots);
        weights.coefficients.resize(slots);
        for (std::uint64_t s = 0; s < slots; ++s) {
            weights.joints[s] = in.u32();
            for (int c = 0; c < 4; ++c)
                weights.coefficients[s][c] = in.f32();
        }
        if (Status status = weights.validate(); !status.ok()) {
            return status.with_context(std::string(name) + ": " + where);
        }
        if (!(diagonal > 0.0) || !std::isfinite(diagonal)) {
            return bake_error(name, where + format("diagonal %g is not positive", diagonal));
        }
        contents.skin_lattices.push_back(
            SkinLattice{skin, std::move(lattice).value(), std::move(weights), diagonal, {}});
    }
    const std::uint32_t primitive_count = in.u32();
    if (in.overrun() || primitive_count > in.remaining() / 16) {
        return bake_error(
            name, format("declares %u primitives, more than its bytes hold", primitive_count));
    }
    for (std::uint32_t p = 0; p < primitive_count; ++p) {
        const std::string where = format("primitive %u: ", p);
        StoredPrimitive& sp = contents.primitives.emplace_back();
        sp.mesh = in.u32();
        sp.primitive = in.u32();
        sp.skin_lattice = in.u32();
        const std::uint32_t vertices = in.u32();
        const std::size_t per_vertex = 20;
        if (in.overrun() || vertices > in.remaining() / per_vertex) {
            return bake_error(name,
                              where + format("%u vertices do not fit in the bytes left", vertices));
        }
        if (sp.skin_lattice >= contents.skin_lattices.size()) {
            return bake_error(name, where + format("skin lattice %u of %zu", sp.skin_lattice,
                                                   contents.skin_lattices.size()));
        }
        const lattice::LatticeDims& dims = contents.skin_lattices[sp.skin_lattice].lattice.dims();
        sp.embeddings.resize(vertices);
        sp.direct_weight.resize(vertices);
        for (std::uint32_t v = 0; v < vertices; ++v) {
            lattice::Embedding& e = sp.embeddings[v];
            e.cell = in.u32();
            for (int a = 0; a < 3; ++a)
                e.stu[a] = in.f32();
            const float w = in.f32();
            sp.direct_weight[v] = w;
            const bool stu_ok = e.stu.x >= 0.0f && e.stu.x <= 1.0f && e.stu.y >= 0.0f &&
                                e.stu.y <= 1.0f && e.stu.z >= 0.0f && e.stu.z <= 1.0f;
            if ((e.inside() && (e.cell >= dims.cell_count() || !stu_ok)) ||
                !(w >= 0.0f && w <= 1.0f) || (!e.inside() && w != 1.0f)) {
                return bake_error(name,
                                  where + format("vertex %u: invalid embedding or weight", v));
            }
        }
    }
    if (in.overrun()) return bake_error(name, "truncated payload");
    if (in.remaining() != 0) {
        return bake_error(name,
                          format("%zu unexpected bytes at the end of the payload", in.remaining()));
    }
    return contents;
}

}  // namespace

std::uint64_t model_fingerprint(const anim::Model& model) {
    Fingerprint f;
    f.add(model.skeleton.parents);
    for (const anim::Transform& t : model.skeleton.rest)
        f.add(t);
    for (const anim::Skin& skin : model.skins) {
        f.add(skin.joints);
        f.add(skin.inverse_bind_matrices);
    }
    for (const anim::Mesh& mesh : model.meshes) {
        f.add(mesh.primitives.size());
        for (const anim::Primitive& p : mesh.primitives) {
            f.add(p.topology);
            f.add(p.positions);
            f.add(p.normals);
            f.add(p.indices);
            f.add(p.influences.per_vertex);
            f.add(p.influences.joints);
            f.add(p.influences.weights);
            for (const anim::MorphTarget& target : p.morph_targets) {
                f.add(target.positions);
                f.add(target.normals);
            }
        }
    }
    for (const anim::MeshInstance& instance : model.mesh_instances) {
        f.add(instance.joint);
        f.add(instance.mesh);
        f.add(instance.skin);
    }
    for (const anim::AnimationClip& clip : model.clips) {
        for (const anim::Track& track : clip.tracks) {  // field by field: Track has padding
            f.add(track.path);
            f.add(track.interpolation);
            f.add(track.target);
            f.add(track.width);
            f.add(track.key_count);
            f.add(track.first_time);
            f.add(track.first_value);
        }
        f.add(clip.times);
        f.add(clip.values);
    }
    return f.value();
}

Result<BakeSummary> describe_bake(std::span<const std::uint8_t> bytes, std::string_view name) {
    Result<BakeContents> contents = parse_bake(bytes, name);
    if (!contents) return contents.status();
    BakeSummary summary;
    summary.model_fingerprint = contents->fingerprint;
    summary.options = contents->options;
    summary.lattice_given = contents->lattice_given;
    for (const SkinLattice& sl : contents->skin_lattices) {
        summary.skin_lattices.push_back(
            {sl.skin, sl.lattice.dims(), sl.weights.bones_per_point, sl.diagonal});
    }
    for (const StoredPrimitive& sp : contents->primitives) {
        BakeSummary::PrimitiveSummary p;
        p.mesh = sp.mesh;
        p.primitive = sp.primitive;
        p.vertices = static_cast<std::uint32_t>(sp.direct_weight.size());
        for (const float w : sp.direct_weight) {
            if (w == 0.0f)
                ++p.on_lattice;
            else if (w == 1.0f)
                ++p.direct;
            else
                ++p.blended;
        }
        summary.primitives.push_back(p);
    }
    return summary;
}

Result<CharacterAsset> load_bake(std::span<const std::uint8_t> bytes, std::string_view name,
                                 std::shared_ptr<const anim::Model> model) {
    if (!model) return invalid_argument("load_bake: no model");
    Result<BakeContents> contents = parse_bake(bytes, name);
    if (!contents) return contents.status();
    if (contents->fingerprint != model_fingerprint(*model)) {
        return Status(StatusCode::invalid_argument,
                      format("%s: stale: made from another model (fingerprint %016llx, the model's "
                             "is %016llx)",
                             std::string(name).c_str(),
                             static_cast<unsigned long long>(contents->fingerprint),
                             static_cast<unsigned long long>(model_fingerprint(*model))));
    }
    // The fingerprint matches, so the model is the one the bake was made from; still check the
    // indices, since a file can be crafted.
    for (const SkinLattice& sl : contents->skin_lattices) {
        if (sl.skin >= model->skins.size() ||
            sl.weights.joint_count != model->skins[sl.skin].joint_count()) {
            return bake_error(name, format("skin %u does not match the model's skins", sl.skin));
        }
    }
    for (const StoredPrimitive& sp : contents->primitives) {
        const bool exists = sp.mesh < model->meshes.size() &&
                            sp.primitive < model->meshes[sp.mesh].primitives.size();
        if (!exists || model->meshes[sp.mesh].primitives[sp.primitive].vertex_count() !=
                           sp.embeddings.size()) {
            return bake_error(name, format("meshes[%u].primitives[%u] does not match the model",
                                           sp.mesh, sp.primitive));
        }
    }
    CharacterAsset asset =
        CharacterAssetAccess::blank(std::move(model), contents->options, contents->lattice_given);
    CharacterAssetAccess::skin_lattices(asset) = std::move(contents->skin_lattices);
    // finish() also checks what a checksum cannot: every embedding must map to its vertex.
    if (Status status = CharacterAssetAccess::finish(asset, std::move(contents->primitives));
        !status.ok()) {
        return status.with_context(std::string(name) + ": ");
    }
    return asset;
}

Result<CharacterAsset> load_bake_file(const std::filesystem::path& path,
                                      std::shared_ptr<const anim::Model> model) {
    Result<std::vector<std::uint8_t>> bytes = read_file(path, max_bake_bytes, "bake");
    if (!bytes) return bytes.status();
    return load_bake(*bytes, path.string(), std::move(model));
}

}  // namespace latticeskin::character
