#include "latticeskin/anim/model.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>

#include "latticeskin/common/finite.h"

namespace latticeskin::anim {

const char* to_string(Interpolation interpolation) {
    switch (interpolation) {
        case Interpolation::step: return "STEP";
        case Interpolation::linear: return "LINEAR";
        case Interpolation::cubic_spline: return "CUBICSPLINE";
    }
    return "unknown";
}

const char* to_string(TrackPath path) {
    switch (path) {
        case TrackPath::translation: return "translation";
        case TrackPath::rotation: return "rotation";
        case TrackPath::scale: return "scale";
        case TrackPath::weights: return "weights";
    }
    return "unknown";
}

const char* to_string(AlphaMode mode) {
    switch (mode) {
        case AlphaMode::opaque: return "OPAQUE";
        case AlphaMode::mask: return "MASK";
        case AlphaMode::blend: return "BLEND";
    }
    return "?";
}

const char* to_string(Topology topology) {
    switch (topology) {
        case Topology::triangles: return "triangles";
        case Topology::lines: return "lines";
        case Topology::points: return "points";
    }
    return "unknown";
}

void AnimationClip::add_track(TrackPath path, Interpolation interpolation, std::uint32_t target,
                              std::uint32_t width, std::span<const float> key_times,
                              std::span<const float> key_values) {
    Track track;
    track.path = path;
    track.interpolation = interpolation;
    track.target = target;
    track.width = width;
    track.key_count = static_cast<std::uint32_t>(key_times.size());
    track.first_value = static_cast<std::uint32_t>(values.size());
    // Tracks on the same key times (exporters usually give a joint's translation, rotation and
    // scale one input) share them, which also lets sampling find the interval once for all.
    const Track* previous = tracks.empty() ? nullptr : &tracks.back();
    if (previous != nullptr && previous->key_count == track.key_count &&
        std::equal(key_times.begin(), key_times.end(), times.begin() + previous->first_time)) {
        track.first_time = previous->first_time;
    } else {
        track.first_time = static_cast<std::uint32_t>(times.size());
        times.insert(times.end(), key_times.begin(), key_times.end());
        layout.key_groups.push_back({track.first_time, track.key_count});
    }
    values.insert(values.end(), key_values.begin(), key_values.end());
    if (!key_times.empty()) duration = std::max(duration, key_times.back());

    const TrackRef ref{static_cast<std::uint32_t>(tracks.size()),
                       static_cast<std::uint32_t>(layout.key_groups.size() - 1), target,
                       track.first_value};
    const bool linear = interpolation == Interpolation::linear;
    switch (linear ? path : TrackPath::weights) {
        case TrackPath::translation: layout.translations.push_back(ref); break;
        case TrackPath::rotation: layout.rotations.push_back(ref); break;
        case TrackPath::scale: layout.scales.push_back(ref); break;
        case TrackPath::weights: layout.others.push_back(ref); break;
    }
    if (path == TrackPath::weights) {
        layout.weight_extent = std::max(layout.weight_extent, target + width);
    } else {
        layout.joint_extent = std::max(layout.joint_extent, target + 1);
    }
    tracks.push_back(track);
}

void AnimationClip::add_marker(float time, std::string_view name) {
    const auto after = std::upper_bound(markers.begin(), markers.end(), time,
                                        [](float t, const Marker& m) { return t < m.time; });
    markers.insert(after, Marker{time, String(name)});
}

std::optional<std::uint32_t> Model::find_clip(std::string_view name) const {
    for (std::uint32_t clip = 0; clip < clips.size(); ++clip) {
        if (clips[clip].name == name) return clip;
    }
    return std::nullopt;
}

std::uint32_t Model::add_mesh_instance(std::uint32_t joint, std::uint32_t mesh, std::int32_t skin) {
    MeshInstance instance;
    instance.joint = joint;
    instance.mesh = mesh;
    instance.skin = skin;
    instance.first_morph_weight = static_cast<std::uint32_t>(rest_morph_weights.size());
    const Vector<float>& defaults = meshes[mesh].default_weights;
    rest_morph_weights.insert(rest_morph_weights.end(), defaults.begin(), defaults.end());
    mesh_instances.push_back(instance);
    return static_cast<std::uint32_t>(mesh_instances.size() - 1);
}

namespace {

template <class T>
bool all_finite(const Vector<T>& values) {
    return std::all_of(values.begin(), values.end(), [](const T& v) { return is_finite(v); });
}

// An optional per-vertex attribute: empty or one entry per vertex, all finite.
template <class T>
Status check_attribute(const Vector<T>& values, std::size_t vertex_count, const char* what) {
    if (!values.empty() && values.size() != vertex_count) {
        return invalid_data(format("%zu %s for %zu vertices", values.size(), what, vertex_count));
    }
    if (!all_finite(values)) return invalid_data(format("%s are not all finite", what));
    return {};
}

Status validate_primitive(const Primitive& primitive, std::size_t target_count,
                          std::size_t material_count) {
    const std::size_t n = primitive.positions.size();
    if (n == 0) return invalid_data("no vertices");
    LATTICESKIN_RETURN_IF_ERROR(check_attribute(primitive.positions, n, "positions"));
    LATTICESKIN_RETURN_IF_ERROR(check_attribute(primitive.normals, n, "normals"));
    LATTICESKIN_RETURN_IF_ERROR(check_attribute(primitive.tangents, n, "tangents"));
    LATTICESKIN_RETURN_IF_ERROR(check_attribute(primitive.uv0, n, "uv0 coordinates"));
    LATTICESKIN_RETURN_IF_ERROR(check_attribute(primitive.uv1, n, "uv1 coordinates"));
    LATTICESKIN_RETURN_IF_ERROR(check_attribute(primitive.colors, n, "colors"));

    const std::size_t per_primitive = primitive.topology == Topology::triangles ? 3
                                      : primitive.topology == Topology::lines   ? 2
                                                                                : 1;
    if (primitive.indices.empty() || primitive.indices.size() % per_primitive != 0) {
        return invalid_data(format("%zu indices do not make whole %s", primitive.indices.size(),
                                   to_string(primitive.topology)));
    }
    for (std::size_t i = 0; i < primitive.indices.size(); ++i) {
        if (primitive.indices[i] >= n) {
            return invalid_data(
                format("index %zu is %u, beyond the %zu vertices", i, primitive.indices[i], n));
        }
    }
    if (primitive.material < -1 || primitive.material >= std::int64_t(material_count)) {
        return invalid_data(format("material %d out of range", primitive.material));
    }
    if (primitive.morph_targets.size() != target_count) {
        return invalid_data(format("%zu morph targets, but the mesh has %zu default weights",
                                   primitive.morph_targets.size(), target_count));
    }
    for (std::size_t t = 0; t < primitive.morph_targets.size(); ++t) {
        const MorphTarget& target = primitive.morph_targets[t];
        Status status = check_attribute(target.positions, n, "position deltas");
        if (status.ok()) status = check_attribute(target.normals, n, "normal deltas");
        if (!status.ok()) return status.with_context(format("morph target %zu: ", t));
    }

    const SkinInfluences& influences = primitive.influences;
    const std::size_t expected = n * influences.per_vertex;
    if (influences.joints.size() != expected || influences.weights.size() != expected) {
        return invalid_data(format("%zu influence joints and %zu weights for %zu vertices x %u",
                                   influences.joints.size(), influences.weights.size(), n,
                                   influences.per_vertex));
    }
    for (std::size_t v = 0; v < n && influences.per_vertex > 0; ++v) {
        double sum = 0.0;
        for (std::uint32_t k = 0; k < influences.per_vertex; ++k) {
            const float weight = influences.weights[v * influences.per_vertex + k];
            if (!is_finite(weight) || weight < 0.0f) {
                return invalid_data(
                    format("vertex %zu has influence weight %g", v, double(weight)));
            }
            sum += weight;
        }
        if (std::abs(sum - 1.0) > 1e-4) {
            return invalid_data(format("vertex %zu has influence weights summing to %g", v, sum));
        }
    }
    return {};
}

Status validate_track(const Track& track, const Model& model, const AnimationClip& clip) {
    const bool joint_path = track.path != TrackPath::weights;
    if (joint_path && track.target >= model.skeleton.joint_count()) {
        return invalid_data(
            format("targets joint %u of %u", track.target, model.skeleton.joint_count()));
    }
    const std::uint32_t expected_width = track.path == TrackPath::rotation ? 4 : 3;
    if (joint_path ? track.width != expected_width : track.width == 0) {
        return invalid_data(format("%s values of width %u", to_string(track.path), track.width));
    }
    if (!joint_path &&
        std::uint64_t(track.target) + track.width > model.rest_morph_weights.size()) {
        return invalid_data(format("targets morph weights %u..%u of %zu", track.target,
                                   track.target + track.width, model.rest_morph_weights.size()));
    }
    const std::uint32_t minimum_keys = track.interpolation == Interpolation::cubic_spline ? 2 : 1;
    if (track.key_count < minimum_keys) {
        return invalid_data(format("%u keys, %s needs at least %u", track.key_count,
                                   to_string(track.interpolation), minimum_keys));
    }
    if (std::uint64_t(track.first_time) + track.key_count > clip.times.size() ||
        std::uint64_t(track.first_value) + std::uint64_t(track.key_count) * track.values_per_key() >
            clip.values.size()) {
        return invalid_data("keys extend past the clip's pools");
    }
    const std::span<const float> times = clip.track_times(track);
    for (std::size_t k = 0; k < times.size(); ++k) {
        if (!is_finite(times[k]) || (k > 0 && times[k] < times[k - 1])) {
            return invalid_data(format("key %zu has time %g after %g", k, double(times[k]),
                                       k > 0 ? double(times[k - 1]) : 0.0));
        }
    }
    if (times.back() > clip.duration) {
        return invalid_data(format("last key at %g is past the clip duration %g",
                                   double(times.back()), double(clip.duration)));
    }
    for (const float value : clip.track_values(track)) {
        if (!is_finite(value)) return invalid_data("a key value is not finite");
    }
    return {};
}

// The layout must be what add_track derives from the tracks: each track referenced once, in the
// list of its kind, with its own target, values and key times; no joint property animated twice
// (which track would win would depend on the layout's order).
Status validate_layout(const AnimationClip& clip, std::uint32_t joint_count) {
    const TrackLayout& layout = clip.layout;
    Vector<std::uint8_t> seen(clip.tracks.size(), 0);
    Vector<std::uint8_t> animated(std::size_t(joint_count) * 3, 0);
    std::uint32_t joint_extent = 0;
    std::uint32_t weight_extent = 0;
    const auto check = [&](std::span<const TrackRef> refs, const char* list,
                           bool (*belongs)(const Track&)) -> Status {
        for (std::size_t r = 0; r < refs.size(); ++r) {
            const TrackRef& ref = refs[r];
            if (ref.track >= clip.tracks.size() || seen[ref.track] != 0 ||
                ref.group >= layout.key_groups.size()) {
                return invalid_data(
                    format("layout.%s[%zu] refers to track %u, group %u: out of "
                           "range or listed twice",
                           list, r, ref.track, ref.group));
            }
            const Track& track = clip.tracks[ref.track];
            const KeyGroup& group = layout.key_groups[ref.group];
            if (!belongs(track) || ref.target != track.target ||
                ref.first_value != track.first_value || group.first_time != track.first_time ||
                group.key_count != track.key_count) {
                return invalid_data(
                    format("layout.%s[%zu] does not match tracks[%u]", list, r, ref.track));
            }
            seen[ref.track] = 1;
            if (track.path == TrackPath::weights) {
                weight_extent = std::max(weight_extent, track.target + track.width);
                continue;
            }
            joint_extent = std::max(joint_extent, track.target + 1);
            std::uint8_t& once = animated[std::size_t(track.target) * 3 + std::size_t(track.path)];
            if (once != 0) {
                return invalid_data(format("tracks[%u]: joint %u's %s is animated twice", ref.track,
                                           track.target, to_string(track.path)));
            }
            once = 1;
        }
        return {};
    };
    LATTICESKIN_RETURN_IF_ERROR(check(layout.translations, "translations", [](const Track& t) {
        return t.interpolation == Interpolation::linear && t.path == TrackPath::translation;
    }));
    LATTICESKIN_RETURN_IF_ERROR(check(layout.rotations, "rotations", [](const Track& t) {
        return t.interpolation == Interpolation::linear && t.path == TrackPath::rotation;
    }));
    LATTICESKIN_RETURN_IF_ERROR(check(layout.scales, "scales", [](const Track& t) {
        return t.interpolation == Interpolation::linear && t.path == TrackPath::scale;
    }));
    LATTICESKIN_RETURN_IF_ERROR(check(layout.others, "others", [](const Track& t) {
        return t.interpolation != Interpolation::linear || t.path == TrackPath::weights;
    }));
    for (std::size_t t = 0; t < seen.size(); ++t) {
        if (seen[t] == 0) return invalid_data(format("tracks[%zu] is missing from the layout", t));
    }
    if (layout.joint_extent != joint_extent || layout.weight_extent != weight_extent) {
        return invalid_data(format("layout extents %u joints, %u weights; the tracks need %u, %u",
                                   layout.joint_extent, layout.weight_extent, joint_extent,
                                   weight_extent));
    }
    return {};
}

Status validate_markers(const AnimationClip& clip) {
    for (std::size_t m = 0; m < clip.markers.size(); ++m) {
        const float time = clip.markers[m].time;
        if (!is_finite(time) || time < 0.0f || time > clip.duration ||
            (m > 0 && time < clip.markers[m - 1].time)) {
            return invalid_data(
                format("markers[%zu] (\"%s\") at %g: not finite, outside [0, %g] "
                       "or before the marker ahead of it",
                       m, clip.markers[m].name.c_str(), double(time), double(clip.duration)));
        }
    }
    return {};
}

}  // namespace

Status Model::validate() const {
    LATTICESKIN_RETURN_IF_ERROR(skeleton.validate());
    const std::uint32_t joint_count = skeleton.joint_count();

    for (std::size_t i = 0; i < materials.size(); ++i) {
        const Material& material = materials[i];
        for (const std::int32_t texture :
             {material.base_color_texture, material.emissive_texture}) {
            if (texture < -1 || texture >= std::int64_t(textures.size())) {
                return invalid_data(format("materials[%zu]: texture %d out of range (%zu textures)",
                                           i, texture, textures.size()));
            }
        }
        if (!is_finite(material.base_color_factor) || !is_finite(material.emissive_factor)) {
            return invalid_data(format("materials[%zu]: a colour factor is not finite", i));
        }
        if (!(material.alpha_cutoff >= 0.0f) || !is_finite(material.alpha_cutoff)) {
            return invalid_data(format("materials[%zu]: alpha cutoff %g is not a finite value >= 0",
                                       i, double(material.alpha_cutoff)));
        }
    }
    for (std::size_t i = 0; i < textures.size(); ++i) {
        if (textures[i].image < -1 || textures[i].image >= std::int64_t(images.size())) {
            return invalid_data(
                format("textures[%zu]: image %d out of range", i, textures[i].image));
        }
    }
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const Mesh& mesh = meshes[m];
        if (!all_finite(mesh.default_weights)) {
            return invalid_data(format("meshes[%zu]: default weights are not all finite", m));
        }
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            Status status = validate_primitive(mesh.primitives[p], mesh.default_weights.size(),
                                               materials.size());
            if (!status.ok())
                return status.with_context(format("meshes[%zu].primitives[%zu]: ", m, p));
        }
    }
    for (std::size_t s = 0; s < skins.size(); ++s) {
        const Skin& skin = skins[s];
        if (skin.joints.empty() || skin.joints.size() > 65536 ||
            skin.inverse_bind_matrices.size() != skin.joints.size()) {
            return invalid_data(format("skins[%zu]: %zu joints and %zu inverse bind matrices", s,
                                       skin.joints.size(), skin.inverse_bind_matrices.size()));
        }
        for (std::size_t j = 0; j < skin.joints.size(); ++j) {
            if (skin.joints[j] >= joint_count || !is_finite(skin.inverse_bind_matrices[j])) {
                return invalid_data(
                    format("skins[%zu]: joint %zu is %u of %u, or its inverse bind "
                           "matrix is not finite",
                           s, j, skin.joints[j], joint_count));
            }
        }
        if (skin.skeleton_root < -1 || skin.skeleton_root >= std::int64_t(joint_count)) {
            return invalid_data(
                format("skins[%zu]: skeleton root %d out of range", s, skin.skeleton_root));
        }
    }
    if (!all_finite(rest_morph_weights))
        return invalid_data("rest morph weights are not all finite");
    for (std::size_t i = 0; i < mesh_instances.size(); ++i) {
        const MeshInstance& instance = mesh_instances[i];
        if (instance.joint >= joint_count || instance.mesh >= meshes.size() || instance.skin < -1 ||
            instance.skin >= std::int64_t(skins.size())) {
            return invalid_data(
                format("mesh instance %zu: joint %u, mesh %u or skin %d out of range", i,
                       instance.joint, instance.mesh, instance.skin));
        }
        const Mesh& mesh = meshes[instance.mesh];
        if (std::uint64_t(instance.first_morph_weight) + mesh.morph_target_count() >
            rest_morph_weights.size()) {
            return invalid_data(format("mesh instance %zu: morph weights past the end", i));
        }
        if (instance.skin < 0) continue;
        const std::uint32_t skin_joints = skins[std::size_t(instance.skin)].joint_count();
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            const SkinInfluences& influences = mesh.primitives[p].influences;
            if (influences.empty()) {
                return invalid_data(
                    format("mesh instance %zu: skinned, but meshes[%u].primitives[%zu] "
                           "has no influences",
                           i, instance.mesh, p));
            }
            for (const std::uint16_t joint : influences.joints) {
                if (joint >= skin_joints) {
                    return invalid_data(
                        format("mesh instance %zu: meshes[%u].primitives[%zu] uses "
                               "joint %u, but skins[%d] has %u",
                               i, instance.mesh, p, joint, instance.skin, skin_joints));
                }
            }
        }
    }
    for (std::size_t c = 0; c < clips.size(); ++c) {
        const AnimationClip& clip = clips[c];
        if (!is_finite(clip.duration) || clip.duration < 0.0f) {
            return invalid_data(format("clips[%zu]: duration %g", c, double(clip.duration)));
        }
        for (std::size_t t = 0; t < clip.tracks.size(); ++t) {
            Status status = validate_track(clip.tracks[t], *this, clip);
            if (!status.ok()) return status.with_context(format("clips[%zu].tracks[%zu]: ", c, t));
        }
        Status status = validate_layout(clip, joint_count);
        if (status.ok()) status = validate_markers(clip);
        if (!status.ok()) return status.with_context(format("clips[%zu]: ", c));
    }
    for (std::size_t s = 0; s < scenes.size(); ++s) {
        for (const std::uint32_t root : scenes[s].roots) {
            if (root >= joint_count) {
                return invalid_data(format("scenes[%zu]: root joint %u out of range", s, root));
            }
        }
    }
    if (default_scene < -1 || default_scene >= std::int64_t(scenes.size())) {
        return invalid_data(format("default scene %d out of range", default_scene));
    }
    return {};
}

}  // namespace latticeskin::anim
