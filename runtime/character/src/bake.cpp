// Loading bakes (format: latticeskin/character/bake.h): every count is checked against the bytes
// left before anything is allocated, every value the runtime relies on is validated, and the
// asset is completed by the same code that completes a freshly built one.
#include "latticeskin/character/bake.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include "bake_format.h"
#include "character_internal.h"
#include "latticeskin/lattice/lattice_file.h"
#include "refine_mesh_access.h"

namespace latticeskin::character {

namespace {

using bake_format::as_scalars;
using bake_format::Scalars;

// Where a value sits in the bake, for messages: a chain of labels on the stack ("model:
// meshes[2].primitives[0]: positions"), spelled out only when a message needs it, so that a
// load that succeeds builds no string. A label points to its parent: keep the parent alive.
class Where {
public:
    Where(const char* label) : label_(label) {}  // NOLINT: a literal is a root label
    Where(const char* label, std::size_t index, const char* index_format = "[%zu]")
        : label_(label), index_(index), index_format_(index_format) {}

    Where child(const char* label) const { return Where(this, ": ", label); }
    Where child(const char* label, std::size_t index) const {
        return Where(this, ": ", label, index);
    }
    Where item(const char* label, std::size_t index) const {
        return Where(this, ".", label, index);
    }

    // Appended to `out`, cut where `out` is full; returns the length written.
    std::size_t spell(std::span<char> out) const {
        std::size_t at = parent_ != nullptr ? parent_->spell(out) : 0;
        const auto append = [&](int written) {
            if (written > 0) at = std::min(out.size() - 1, at + std::size_t(written));
        };
        if (at + 1 >= out.size()) return at;
        append(std::snprintf(out.data() + at, out.size() - at, "%s%s", join_, label_));
        if (index_ != no_index && at + 1 < out.size())
            append(std::snprintf(out.data() + at, out.size() - at, index_format_, index_));
        return at;
    }
    std::string text() const {
        char buffer[512];
        return std::string(buffer, spell(buffer));
    }

private:
    static constexpr std::size_t no_index = ~std::size_t(0);
    Where(const Where* parent, const char* join, const char* label, std::size_t index = no_index)
        : parent_(parent), join_(join), label_(label), index_(index) {}

    const Where* parent_ = nullptr;
    const char* join_ = "";
    const char* label_;
    std::size_t index_ = no_index;
    const char* index_format_ = "[%zu]";
};

// The payload with the first error it met. Reads past a failure return zeros and empty
// arrays, so a section reads on and checks ok() once; the first message wins.
class BakeReader {
public:
    BakeReader(std::span<const std::uint8_t> payload, std::string_view name)
        : in_(payload), name_(name) {}

    ByteReader& in() { return in_; }
    bool ok() const { return status_.ok() && !in_.overrun(); }
    // The first error, or "truncated" at `where` when the bytes ran out.
    Status status(const Where& where) const {
        if (!status_.ok()) return status_;
        if (in_.overrun()) return error(where.text() + ": truncated");
        return {};
    }
    Status error(const std::string& message) const {
        return invalid_data(std::string(name_) + ": " + message);
    }
    void fail(const std::string& message) {
        if (status_.ok()) status_ = error(message);
    }
    // "<bake name>: <where>" in `buffer`, for the loaders whose messages it starts.
    std::string_view label(const Where& where, std::span<char> buffer) const {
        const int written =
            std::snprintf(buffer.data(), buffer.size(), "%.*s: ", int(name_.size()), name_.data());
        const std::size_t at = std::min(buffer.size() - 1, std::size_t(std::max(written, 0)));
        return {buffer.data(), at + where.spell(buffer.subspan(at))};
    }

    // A u32 count of elements of at least `bytes_each` bytes, refused when they cannot fit.
    std::uint32_t count(std::size_t bytes_each, const Where& what) {
        const std::uint32_t n = in_.u32();
        if (ok() && n > in_.remaining() / bytes_each) {
            fail(format("%s: %u elements do not fit in the %zu bytes left", what.text().c_str(), n,
                        in_.remaining()));
        }
        return ok() ? n : 0;
    }
    template <class T>
    Vector<T> array(const Where& what) {
        Vector<T> values(count(sizeof(T), what));
        in_.scalars(as_scalars(std::span<T>(values)));
        return values;
    }
    String string(const Where& what) {
        const std::uint32_t size = count(1, what);
        String text(size, '\0');
        in_.scalars(std::span<char>(text.data(), size));
        return text;
    }
    std::int32_t i32() { return static_cast<std::int32_t>(in_.u32()); }
    // A byte that must not exceed `last` (an enum's last value, or 1 for a flag), so that a
    // loaded bake saves back to the same bytes.
    std::uint8_t enumerator(std::uint8_t last, const Where& what) {
        const std::uint8_t value = in_.u8();
        if (ok() && value > last)
            fail(format("%s: %u is out of range", what.text().c_str(), value));
        return value;
    }
    bool flag(const Where& what) { return enumerator(1, what) == 1; }

private:
    ByteReader in_;
    std::string_view name_;
    Status status_;
};

// ---- options -------------------------------------------------------------------------------

Result<CharacterOptions> read_options(BakeReader& r, bool& lattice_given) {
    ByteReader& in = r.in();
    CharacterOptions options;
    const bool has_resolution = r.flag("options: resolution flag");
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
    options.refinement = r.flag("options: refinement flag");
    options.refine.threshold = in.f64();
    options.refine.hysteresis = in.f64();
    options.refine.max_depth = in.u32();
    options.refine.triangle_budget = in.u32();
    options.refine.boundary = static_cast<refine::BoundaryPolicy>(r.enumerator(
        std::uint8_t(refine::BoundaryPolicy::resubdivide), "options: boundary policy"));
    options.refine.use_bounds = r.flag("options: use_bounds flag");
    options.refine_budget_factor = in.f64();
    lattice_given = r.flag("options: lattice-given flag");
    LATTICESKIN_RETURN_IF_ERROR(r.status("options"));
    if (!has_resolution && dims.point_count() != 0) {
        return r.error("options: no resolution, but its dims are not zero");
    }
    if (Status status = validate(options); !status.ok()) {
        return r.error("options: " + status.message());
    }
    return options;
}

// ---- model ---------------------------------------------------------------------------------

Status read_skeleton(BakeReader& r, anim::Skeleton& skeleton) {
    const std::uint32_t joints = r.count(4, "model: skeleton names");
    for (std::uint32_t j = 0; j < joints && r.ok(); ++j)
        skeleton.names.emplace_back(r.string(Where("model: skeleton names", j)));
    skeleton.parents = r.array<std::int32_t>("model: skeleton parents");
    const Vector<float> rest = r.array<float>("model: skeleton rest transforms");
    if (r.ok() && rest.size() % bake_format::transform_floats != 0) {
        r.fail(format("model: skeleton rest transforms: %zu floats are not whole transforms",
                      rest.size()));
    }
    for (std::size_t at = 0; at + bake_format::transform_floats <= rest.size() && r.ok();
         at += bake_format::transform_floats) {
        anim::Transform& t = skeleton.rest.emplace_back();
        t.translation = {rest[at], rest[at + 1], rest[at + 2]};
        t.rotation = glm::quat(rest[at + 6], rest[at + 3], rest[at + 4], rest[at + 5]);
        t.scale = {rest[at + 7], rest[at + 8], rest[at + 9]};
    }
    skeleton.source_nodes = r.array<std::uint32_t>("model: skeleton source nodes");
    skeleton.joint_of_node = r.array<std::uint32_t>("model: skeleton joint of node");
    return r.status("model: skeleton");
}

Status read_primitive(BakeReader& r, anim::Primitive& p, const Where& where) {
    ByteReader& in = r.in();
    p.topology = static_cast<anim::Topology>(
        r.enumerator(std::uint8_t(anim::Topology::points), where.child("topology")));
    p.material = r.i32();
    in.scalars(std::span<float>(&p.bounds_min.x, 3));
    in.scalars(std::span<float>(&p.bounds_max.x, 3));
    p.positions = r.array<glm::vec3>(where.child("positions"));
    p.normals = r.array<glm::vec3>(where.child("normals"));
    p.tangents = r.array<glm::vec4>(where.child("tangents"));
    p.uv0 = r.array<glm::vec2>(where.child("uv0"));
    p.uv1 = r.array<glm::vec2>(where.child("uv1"));
    p.colors = r.array<glm::vec4>(where.child("colors"));
    p.indices = r.array<std::uint32_t>(where.child("indices"));
    const std::uint32_t targets = r.count(8, where.child("morph targets"));
    for (std::uint32_t t = 0; t < targets && r.ok(); ++t) {
        anim::MorphTarget& target = p.morph_targets.emplace_back();
        const Where at = where.child("morph targets", t);
        target.positions = r.array<glm::vec3>(at.child("positions"));
        target.normals = r.array<glm::vec3>(at.child("normals"));
    }
    p.influences.per_vertex = in.u32();
    p.influences.joints = r.array<std::uint16_t>(where.child("influence joints"));
    p.influences.weights = r.array<float>(where.child("influence weights"));
    const bool bounds_finite = std::isfinite(p.bounds_min.x) && std::isfinite(p.bounds_min.y) &&
                               std::isfinite(p.bounds_min.z) && std::isfinite(p.bounds_max.x) &&
                               std::isfinite(p.bounds_max.y) && std::isfinite(p.bounds_max.z);
    if (r.ok() && !bounds_finite) r.fail(where.text() + ": bounds are not finite");
    return r.status(where);
}

Status read_model(BakeReader& r, anim::Model& model) {
    ByteReader& in = r.in();
    LATTICESKIN_RETURN_IF_ERROR(read_skeleton(r, model.skeleton));

    const std::uint32_t meshes = r.count(12, "model: meshes");
    for (std::uint32_t m = 0; m < meshes && r.ok(); ++m) {
        anim::Mesh& mesh = model.meshes.emplace_back();
        const Where where("model: meshes", m);
        mesh.name = r.string(where.child("name"));
        mesh.default_weights = r.array<float>(where.child("default weights"));
        const std::uint32_t primitives = r.count(40, where.child("primitives"));
        for (std::uint32_t p = 0; p < primitives && r.ok(); ++p) {
            LATTICESKIN_RETURN_IF_ERROR(
                read_primitive(r, mesh.primitives.emplace_back(), where.item("primitives", p)));
        }
    }

    const std::uint32_t skins = r.count(16, "model: skins");
    for (std::uint32_t s = 0; s < skins && r.ok(); ++s) {
        anim::Skin& skin = model.skins.emplace_back();
        const Where where("model: skins", s);
        skin.name = r.string(where.child("name"));
        skin.joints = r.array<std::uint32_t>(where.child("joints"));
        skin.inverse_bind_matrices = r.array<glm::mat4>(where.child("inverse bind matrices"));
        skin.skeleton_root = r.i32();
    }

    const std::uint32_t clips = r.count(20, "model: clips");
    for (std::uint32_t c = 0; c < clips && r.ok(); ++c) {
        anim::AnimationClip& clip = model.clips.emplace_back();
        const Where where("model: clips", c);
        clip.name = r.string(where.child("name"));
        clip.duration = in.f32();
        const std::uint32_t track_count = r.count(22, where.child("tracks"));
        Vector<anim::Track> tracks;
        for (std::uint32_t t = 0; t < track_count && r.ok(); ++t) {
            anim::Track& track = tracks.emplace_back();
            const Where at = where.item("tracks", t);
            track.path = static_cast<anim::TrackPath>(
                r.enumerator(std::uint8_t(anim::TrackPath::weights), at.child("path")));
            track.interpolation = static_cast<anim::Interpolation>(r.enumerator(
                std::uint8_t(anim::Interpolation::cubic_spline), at.child("interpolation")));
            track.target = in.u32();
            track.width = in.u32();
            track.key_count = in.u32();
            track.first_time = in.u32();
            track.first_value = in.u32();
        }
        const Vector<float> times = r.array<float>(where.child("times"));
        const Vector<float> values = r.array<float>(where.child("values"));
        // The clip is rebuilt track by track (add_track derives the sampling layout), from
        // ranges checked here first.
        const float duration = clip.duration;
        for (std::size_t t = 0; t < tracks.size() && r.ok(); ++t) {
            const anim::Track& track = tracks[t];
            const std::uint64_t value_count =
                std::uint64_t(track.key_count) * track.values_per_key();
            if (track.key_count == 0 || track.width == 0 || track.width > 1024 ||
                std::uint64_t(track.first_time) + track.key_count > times.size() ||
                std::uint64_t(track.first_value) + value_count > values.size()) {
                r.fail(format("%s.%s: keys beyond the clip's %zu times and %zu values",
                              where.text().c_str(), format("tracks[%zu]", t).c_str(), times.size(),
                              values.size()));
                break;
            }
            clip.add_track(track.path, track.interpolation, track.target, track.width,
                           std::span(times).subspan(track.first_time, track.key_count),
                           std::span(values).subspan(track.first_value, value_count));
        }
        if (r.ok() && (clip.times != times || clip.values != values)) {
            r.fail(where.text() + ": the tracks' keys are not laid out as add_track lays them");
        }
        clip.duration = duration;
        const std::uint32_t markers = r.count(8, where.child("markers"));
        for (std::uint32_t m = 0; m < markers && r.ok(); ++m) {
            const float time = in.f32();
            clip.add_marker(time, r.string(where.item("markers", m).child("name")));
        }
    }

    const std::uint32_t instances = r.count(16, "model: mesh instances");
    for (std::uint32_t i = 0; i < instances && r.ok(); ++i) {
        anim::MeshInstance& instance = model.mesh_instances.emplace_back();
        instance.joint = in.u32();
        instance.mesh = in.u32();
        instance.skin = r.i32();
        instance.first_morph_weight = in.u32();
    }
    model.rest_morph_weights = r.array<float>("model: rest morph weights");

    const std::uint32_t materials = r.count(54, "model: materials");
    for (std::uint32_t m = 0; m < materials && r.ok(); ++m) {
        anim::Material& material = model.materials.emplace_back();
        const Where where("model: materials", m);
        material.name = r.string(where.child("name"));
        in.scalars(std::span<float>(&material.base_color_factor.x, 4));
        material.base_color_texture = r.i32();
        material.base_color_texcoord = in.u32();
        in.scalars(std::span<float>(&material.emissive_factor.x, 3));
        material.emissive_texture = r.i32();
        material.emissive_texcoord = in.u32();
        material.alpha_mode = static_cast<anim::AlphaMode>(
            r.enumerator(std::uint8_t(anim::AlphaMode::blend), where.child("alpha mode")));
        material.alpha_cutoff = in.f32();
        material.double_sided = r.flag(where.child("double-sided flag"));
    }
    const std::uint32_t textures = r.count(12, "model: textures");
    for (std::uint32_t t = 0; t < textures && r.ok(); ++t) {
        anim::Texture& texture = model.textures.emplace_back();
        const Where where("model: textures", t);
        texture.image = r.i32();
        std::uint16_t fields[4];
        in.scalars(std::span<std::uint16_t>(fields));
        const auto wrap = [&](std::uint16_t value, const char* what) {
            if (r.ok() && value > std::uint16_t(anim::TextureWrap::mirrored_repeat))
                r.fail(format("%s: %s %u is out of range", where.text().c_str(), what, value));
            return static_cast<anim::TextureWrap>(value);
        };
        const auto filter = [&](std::uint16_t value, const char* what) {
            if (r.ok() && value > std::uint16_t(anim::TextureFilter::linear_mipmap_linear))
                r.fail(format("%s: %s %u is out of range", where.text().c_str(), what, value));
            return static_cast<anim::TextureFilter>(value);
        };
        texture.wrap_s = wrap(fields[0], "wrap_s");
        texture.wrap_t = wrap(fields[1], "wrap_t");
        texture.mag_filter = filter(fields[2], "mag_filter");
        texture.min_filter = filter(fields[3], "min_filter");
    }
    const std::uint32_t images = r.count(28, "model: images");
    for (std::uint32_t i = 0; i < images && r.ok(); ++i) {
        anim::Image& image = model.images.emplace_back();
        const Where where("model: images", i);
        image.name = r.string(where.child("name"));
        image.mime_type = r.string(where.child("mime type"));
        image.uri = r.string(where.child("uri"));
        image.width = in.u32();
        image.height = in.u32();
        image.channels = in.u32();
        image.encoded = r.array<std::uint8_t>(where.child("encoded bytes"));
    }
    const std::uint32_t scenes = r.count(8, "model: scenes");
    for (std::uint32_t s = 0; s < scenes && r.ok(); ++s) {
        anim::Scene& scene = model.scenes.emplace_back();
        const Where where("model: scenes", s);
        scene.name = r.string(where.child("name"));
        scene.roots = r.array<std::uint32_t>(where.child("roots"));
    }
    model.default_scene = r.i32();
    LATTICESKIN_RETURN_IF_ERROR(r.status("model"));
    if (Status status = model.validate(); !status.ok()) {
        return r.error("model: " + status.message());
    }
    return {};
}

// ---- skeleton lattices and primitives ----------------------------------------------------------

Status read_skeleton_lattices(BakeReader& r, const anim::Model& model,
                              Vector<SkeletonLattice>& skeleton_lattices) {
    ByteReader& in = r.in();
    // Each lattice needs at least its fixed fields (a framed lattice file, one skin, counts).
    const std::uint32_t count = r.count(file_header_size + 36, "skeleton lattices");
    Vector<bool> served(model.skins.size(), false);
    for (std::uint32_t l = 0; l < count && r.ok(); ++l) {
        const Where where("skeleton lattice", l, " %zu");
        Vector<std::uint32_t> skins = r.array<std::uint32_t>(where.child("skins"));
        const double diagonal = in.f64();
        const Vector<std::uint8_t> file = r.array<std::uint8_t>(where.child("lattice"));
        LATTICESKIN_RETURN_IF_ERROR(r.status(where));
        // Skins ascending, each served by one lattice, lattices in the order of their first skin
        // (as the set-up groups them).
        if (skins.empty() || (l > 0 && skins.front() <= skeleton_lattices.back().skins.front())) {
            return r.error(where.text() + ": no skins, or out of order");
        }
        for (std::size_t i = 0; i < skins.size(); ++i) {
            if (skins[i] >= model.skins.size() || served[skins[i]] ||
                (i > 0 && skins[i] <= skins[i - 1])) {
                return r.error(
                    format("%s: skin %u: not one of the model's %zu skins, served "
                           "twice, or out of order",
                           where.text().c_str(), skins[i], model.skins.size()));
            }
            served[skins[i]] = true;
        }
        Vector<LatticeJoint> joints;
        Vector<Vector<std::uint32_t>> joint_maps;
        if (Status status = CharacterAssetAccess::lattice_joints(model, skins, joints, joint_maps);
            !status.ok()) {
            return r.error(where.text() + ": " + status.message());
        }
        if (!(diagonal > 0.0) || !std::isfinite(diagonal)) {
            return r.error(
                format("%s: diagonal %g is not positive", where.text().c_str(), diagonal));
        }
        char label[512];
        Result<lattice::Lattice> lattice = lattice::load_lattice(file, r.label(where, label));
        if (!lattice) return lattice.status();
        control::SkeletalLatticeWeights weights;
        weights.dims = lattice->dims();
        weights.bones_per_point = in.u32();
        weights.joint_count = in.u32();
        weights.joints = r.array<std::uint32_t>(where.child("coefficient joints"));
        weights.coefficients = r.array<glm::vec4>(where.child("coefficients"));
        LATTICESKIN_RETURN_IF_ERROR(r.status(where));
        if (Status status = weights.validate(); !status.ok()) {
            return r.error(where.text() + ": " + status.message());
        }
        if (weights.joint_count != joints.size()) {
            return r.error(format("%s: coefficients for %u joints, its skins have %zu",
                                  where.text().c_str(), weights.joint_count, joints.size()));
        }
        skeleton_lattices.push_back(
            SkeletonLattice{std::move(skins), std::move(joints), std::move(joint_maps),
                            std::move(lattice).value(), std::move(weights), diagonal});
    }
    return r.status("skeleton lattices");
}

bool has_morph_delta(const anim::Primitive& primitive, std::uint32_t v) {
    for (const anim::MorphTarget& target : primitive.morph_targets) {
        if (!target.positions.empty() && target.positions[v] != glm::vec3(0.0f)) return true;
        if (!target.normals.empty() && target.normals[v] != glm::vec3(0.0f)) return true;
    }
    return false;
}

// Where a primitive may come in the list: the set-up lists the drawn primitives of each skinned
// (mesh, skin) pair, pairs in mesh-instance order and each once, primitives in order. Sets the
// primitive's skeleton lattice: the one serving its skin.
Status check_primitive_place(BakeReader& r, const anim::Model& model,
                             std::span<const SkeletonLattice> skeleton_lattices,
                             std::span<const StoredPrimitive> earlier, StoredPrimitive& sp,
                             const Where& where) {
    const auto serving =
        std::find_if(skeleton_lattices.begin(), skeleton_lattices.end(),
                     [&](const SkeletonLattice& l) { return !l.joint_map(sp.skin).empty(); });
    if (serving == skeleton_lattices.end()) {
        return r.error(
            format("%s: skins[%u] has no skeleton lattice", where.text().c_str(), sp.skin));
    }
    sp.skeleton_lattice = static_cast<std::uint32_t>(serving - skeleton_lattices.begin());
    const std::uint32_t skin = sp.skin;
    const bool bound = std::any_of(model.mesh_instances.begin(), model.mesh_instances.end(),
                                   [&](const anim::MeshInstance& i) {
                                       return i.mesh == sp.mesh && i.skin == std::int32_t(skin);
                                   });
    if (sp.mesh >= model.meshes.size() || sp.primitive >= model.meshes[sp.mesh].primitives.size() ||
        !bound || !model.meshes[sp.mesh].primitives[sp.primitive].drawn()) {
        return r.error(
            format("%s: meshes[%u].primitives[%u] is not a drawn primitive that skins[%u] "
                   "skins",
                   where.text().c_str(), sp.mesh, sp.primitive, skin));
    }
    if (!earlier.empty()) {
        const StoredPrimitive& last = earlier.back();
        const bool same_pair = last.mesh == sp.mesh && last.skin == sp.skin;
        const bool pair_seen = std::any_of(earlier.begin(), earlier.end(), [&](const auto& e) {
            return e.mesh == sp.mesh && e.skin == sp.skin;
        });
        if (same_pair ? sp.primitive <= last.primitive : pair_seen) {
            return r.error(format("%s: meshes[%u].primitives[%u] is out of order or repeated",
                                  where.text().c_str(), sp.mesh, sp.primitive));
        }
    }
    return {};
}

Status read_primitives(BakeReader& r, const anim::Model& model,
                       std::span<const SkeletonLattice> skeleton_lattices,
                       Vector<StoredPrimitive>& stored) {
    ByteReader& in = r.in();
    const std::uint32_t count = r.count(36, "primitives");
    for (std::uint32_t p = 0; p < count && r.ok(); ++p) {
        const Where where("primitive", p, " %zu");
        StoredPrimitive sp;
        sp.mesh = in.u32();
        sp.primitive = in.u32();
        sp.skin = in.u32();
        LATTICESKIN_RETURN_IF_ERROR(r.status(where));
        LATTICESKIN_RETURN_IF_ERROR(
            check_primitive_place(r, model, skeleton_lattices, stored, sp, where));
        const anim::Primitive& primitive = model.meshes[sp.mesh].primitives[sp.primitive];
        const lattice::Lattice& lattice = skeleton_lattices[sp.skeleton_lattice].lattice;

        const Vector<std::uint32_t> cells = r.array<std::uint32_t>(where.child("cells"));
        const Vector<glm::vec3> stu = r.array<glm::vec3>(where.child("parameters"));
        sp.direct_weight = r.array<float>(where.child("direct weights"));
        LATTICESKIN_RETURN_IF_ERROR(r.status(where));
        const std::uint32_t n = primitive.vertex_count();
        if (cells.size() != n || stu.size() != n || sp.direct_weight.size() != n) {
            return r.error(
                format("%s: %zu cells, %zu parameters and %zu weights for the %u "
                       "vertices of meshes[%u].primitives[%u]",
                       where.text().c_str(), cells.size(), stu.size(), sp.direct_weight.size(), n,
                       sp.mesh, sp.primitive));
        }
        sp.embeddings.resize(n);
        for (std::uint32_t v = 0; v < n; ++v) {
            lattice::Embedding& e = sp.embeddings[v];
            e = {cells[v], stu[v]};
            const float w = sp.direct_weight[v];
            const bool stu_ok = glm::all(glm::greaterThanEqual(e.stu, glm::vec3(0.0f))) &&
                                glm::all(glm::lessThanEqual(e.stu, glm::vec3(1.0f)));
            const bool forced = !e.inside() || has_morph_delta(primitive, v);
            if ((e.inside() && (e.cell >= lattice.cell_count() || !stu_ok)) ||
                !(w >= 0.0f && w <= 1.0f) || (forced && w != 1.0f)) {
                return r.error(where.text() +
                               format(": vertex %u: invalid embedding or weight", v));
            }
        }

        // The refinement mesh: what its build decided, checked and completed by assemble().
        Vector<std::uint32_t> welded_ids = r.array<std::uint32_t>(where.child("welded ids"));
        const Vector<std::uint32_t> neighbours =
            r.array<std::uint32_t>(where.child("root neighbours"));
        const Vector<std::uint8_t> neighbour_edges =
            r.array<std::uint8_t>(where.child("root neighbour edges"));
        const Vector<std::uint8_t> states = r.array<std::uint8_t>(where.child("root states"));
        const Vector<std::uint32_t> centroid_cells =
            r.array<std::uint32_t>(where.child("centroid cells"));
        const Vector<glm::vec3> centroid_stu =
            r.array<glm::vec3>(where.child("centroid parameters"));
        const std::uint32_t boundary_edges = in.u32();
        const std::uint32_t non_manifold_edges = in.u32();
        RefinementPeaks& peaks = sp.refine_peaks;
        peaks.triangles = in.u32();
        peaks.splits = in.u32();
        peaks.touched_roots = in.u32();
        peaks.vertices = in.u32();
        LATTICESKIN_RETURN_IF_ERROR(r.status(where));
        const auto triangle_count = static_cast<std::uint32_t>(primitive.indices.size() / 3);
        const bool recorded = peaks.triangles != 0;
        if ((recorded && peaks.triangles < triangle_count) ||
            (!recorded && (peaks.splits | peaks.touched_roots | peaks.vertices) != 0) ||
            std::max({peaks.triangles, peaks.splits, peaks.touched_roots, peaks.vertices}) >
                refine::max_refine_budget) {
            return r.error(
                format("%s: refinement peaks %u triangles, %u splits, %u touched roots, "
                       "%u vertices are out of range for %u triangles",
                       where.text().c_str(), peaks.triangles, peaks.splits, peaks.touched_roots,
                       peaks.vertices, triangle_count));
        }
        const std::size_t roots = primitive.indices.size() / 3;
        if (neighbours.size() != 3 * roots || neighbour_edges.size() != 3 * roots ||
            states.size() != roots || centroid_cells.size() != roots ||
            centroid_stu.size() != roots) {
            return r.error(
                format("%s: refinement roots do not match the primitive's %zu "
                       "triangles",
                       where.text().c_str(), roots));
        }
        Vector<refine::RootTriangle> root_data(roots);
        for (std::size_t t = 0; t < roots; ++t) {
            refine::RootTriangle& root = root_data[t];
            for (int e = 0; e < 3; ++e) {
                root.neighbours[e] = neighbours[3 * t + e];
                root.neighbour_edges[e] = neighbour_edges[3 * t + e];
            }
            if (states[t] > std::uint8_t(refine::RootState::non_manifold)) {
                return r.error(format("%s: roots[%zu]: state %u is out of range",
                                      where.text().c_str(), t, states[t]));
            }
            root.state = static_cast<refine::RootState>(states[t]);
            root.centroid = {centroid_cells[t], centroid_stu[t]};
        }
        sp.normals = CharacterAssetAccess::lattice_normals(primitive);
        Vector<std::uint8_t> refinable;
        char label[512];
        Result<refine::RefineMesh> mesh = refine::detail::RefineMeshAccess::assemble(
            lattice, CharacterAssetAccess::refine_input(primitive, sp, refinable),
            std::move(welded_ids), std::move(root_data), boundary_edges, non_manifold_edges,
            r.label(where.child("refinement"), label));
        if (!mesh) {
            // The loaded data is at fault, even where the builder's input would be.
            return Status(StatusCode::invalid_data, mesh.status().message());
        }
        sp.refine_mesh = std::move(mesh).value();
        stored.push_back(std::move(sp));
    }
    return r.status("primitives");
}

}  // namespace

Result<CharacterAsset> load_bake(std::span<const std::uint8_t> bytes, std::string_view name) {
    Result<std::span<const std::uint8_t>> payload =
        unframe_file(bytes, name, bake_file_magic, bake_file_version, "bake");
    if (!payload) return payload.status();
    BakeReader r(*payload, name);
    bool lattice_given = false;
    Result<CharacterOptions> options = read_options(r, lattice_given);
    if (!options) return options.status();
    auto model = new_shared<anim::Model>();
    LATTICESKIN_RETURN_IF_ERROR(read_model(r, *model));

    CharacterAsset asset = CharacterAssetAccess::blank(model, *options, lattice_given);
    // The lattices first, and never moved after: the refinement meshes point to them.
    Vector<SkeletonLattice>& skeleton_lattices = CharacterAssetAccess::skeleton_lattices(asset);
    LATTICESKIN_RETURN_IF_ERROR(read_skeleton_lattices(r, *model, skeleton_lattices));
    Vector<StoredPrimitive> stored;
    LATTICESKIN_RETURN_IF_ERROR(read_primitives(r, *model, skeleton_lattices, stored));
    if (r.in().remaining() != 0) {
        return r.error(
            format("%zu unexpected bytes at the end of the payload", r.in().remaining()));
    }
    if (Status status = CharacterAssetAccess::finish(asset, std::move(stored)); !status.ok()) {
        return r.error(status.message());
    }
    return asset;
}

Result<CharacterAsset> load_bake_file(const std::filesystem::path& path) {
    Result<Vector<std::uint8_t>> bytes = read_file(path, max_bake_bytes, "bake");
    if (!bytes) return bytes.status();
    return load_bake(*bytes, path.string());
}

bool is_bake_file(const std::filesystem::path& path) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                         std::fclose);
    FileMagic magic{};
    return file && std::fread(magic.data(), 1, magic.size(), file.get()) == magic.size() &&
           magic == bake_file_magic;
}

}  // namespace latticeskin::character
