#include <cmath>
#include <map>
#include <utility>

#include "accessor.h"

namespace latticeskin::gltf {

namespace {

bool parse_path(const std::string& text, anim::TrackPath& path) {
    if (text == "translation")
        path = anim::TrackPath::translation;
    else if (text == "rotation")
        path = anim::TrackPath::rotation;
    else if (text == "scale")
        path = anim::TrackPath::scale;
    else if (text == "weights")
        path = anim::TrackPath::weights;
    else
        return false;
    return true;
}

Status parse_interpolation(const std::string& text, anim::Interpolation& interpolation) {
    if (text.empty() || text == "LINEAR")
        interpolation = anim::Interpolation::linear;
    else if (text == "STEP")
        interpolation = anim::Interpolation::step;
    else if (text == "CUBICSPLINE")
        interpolation = anim::Interpolation::cubic_spline;
    else
        return invalid_data(
            format("interpolation \"%s\" is not LINEAR, STEP or CUBICSPLINE", text.c_str()));
    return {};
}

// The keys of one sampler for one channel, checked and with rotations normalised.
Status read_sampler(const Context& context, const tinygltf::AnimationSampler& sampler,
                    anim::TrackPath path, std::uint32_t width, anim::Interpolation interpolation,
                    Unpacked<float>& times, Unpacked<float>& values) {
    Status status = unpack_accessor(context, sampler.input,
                                    AccessorUse{"input", kScalar, ComponentRule::floating}, times);
    if (!status.ok()) return status.with_context("input: ");
    for (std::uint32_t k = 1; k < times.count; ++k) {
        if (times.values[k] < times.values[k - 1]) {
            return invalid_data(format(
                "input: accessors[%d]: key %u at time %g comes before key %u at %g", sampler.input,
                k, double(times.values[k]), k - 1, double(times.values[k - 1])));
        }
    }
    const bool cubic = interpolation == anim::Interpolation::cubic_spline;
    if (cubic && times.count < 2) {
        return invalid_data(
            format("input: accessors[%d]: CUBICSPLINE needs at least 2 keys, not %u", sampler.input,
                   times.count));
    }
    const std::uint32_t types = path == anim::TrackPath::rotation  ? kVec4
                                : path == anim::TrackPath::weights ? kScalar
                                                                   : kVec3;
    status = unpack_accessor(context, sampler.output, AccessorUse{"output", types}, values);
    if (!status.ok()) return status.with_context("output: ");
    const std::uint64_t expected = std::uint64_t(times.count) * (cubic ? 3 : 1) * width;
    if (std::uint64_t(values.count) * values.components != expected) {
        return invalid_data(
            format("output: accessors[%d]: %llu values for %u keys of %u (%s)", sampler.output,
                   (unsigned long long)values.count * values.components, times.count, width,
                   cubic ? "CUBICSPLINE: x3" : "one value per key"));
    }
    if (path != anim::TrackPath::rotation) return {};
    // Normalise each rotation key (not the tangents): several sample files store quaternions
    // of length 0.9998-1.0002, and an unnormalised one scales the mesh.
    const std::uint32_t stride = cubic ? 12 : 4;
    const std::uint32_t offset = cubic ? 4 : 0;
    for (std::uint32_t k = 0; k < times.count; ++k) {
        float* q = values.values.data() + std::size_t(k) * stride + offset;
        // In double: the squares of float components beyond 1e19 overflow float, and q / inf
        // would be a zero rotation.
        const double length = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] +
                                        double(q[2]) * q[2] + double(q[3]) * q[3]);
        if (!(length > 1e-12))
            return invalid_data(format("output: accessors[%d]: rotation key %u has zero length",
                                       sampler.output, k));
        for (int c = 0; c < 4; ++c)
            q[c] = float(q[c] / length);
    }
    return {};
}

// Markers from the animation's extras (see import.h), once the clip's duration is known.
void read_markers(const Context& context, const tinygltf::Value& extras, std::size_t animation,
                  anim::AnimationClip& clip) {
    if (!extras.IsObject() || !extras.Has("markers")) return;
    const tinygltf::Value& markers = extras.Get("markers");
    if (!markers.IsArray()) {
        context.warn(format("animations[%zu].extras.markers is not an array, ignored", animation));
        return;
    }
    for (std::size_t m = 0; m < markers.ArrayLen(); ++m) {
        const tinygltf::Value& marker = markers.Get(int(m));
        const bool has_time =
            marker.IsObject() && marker.Has("time") && marker.Get("time").IsNumber();
        const bool has_name =
            marker.IsObject() && marker.Has("name") && marker.Get("name").IsString();
        const double time = has_time ? marker.Get("time").GetNumberAsDouble() : 0.0;
        if (!has_time || !has_name || !std::isfinite(time) || time < 0.0 ||
            float(time) > clip.duration) {
            context.warn(
                format("animations[%zu].extras.markers[%zu]: needs a \"time\" within "
                       "[0, %g] and a string \"name\"; skipped",
                       animation, m, double(clip.duration)));
            continue;
        }
        clip.add_marker(float(time), marker.Get("name").Get<std::string>());
    }
}

}  // namespace

Status convert_animations(const Context& context, anim::Model& model) {
    const tinygltf::Model& gltf = context.gltf;
    const anim::Skeleton& skeleton = model.skeleton;
    std::map<std::uint32_t, std::uint32_t> instance_of_joint;
    for (std::uint32_t i = 0; i < model.mesh_instances.size(); ++i)
        instance_of_joint[model.mesh_instances[i].joint] = i;

    for (std::size_t a = 0; a < gltf.animations.size(); ++a) {
        const tinygltf::Animation& animation = gltf.animations[a];
        anim::AnimationClip clip;
        clip.name = animation.name;
        std::map<std::pair<int, anim::TrackPath>, std::uint32_t> animated;  // -> channel number
        for (std::size_t c = 0; c < animation.channels.size(); ++c) {
            const tinygltf::AnimationChannel& channel = animation.channels[c];
            const std::uint32_t number =
                a < context.channel_numbers.size() && c < context.channel_numbers[a].size()
                    ? context.channel_numbers[a][c]
                    : std::uint32_t(c);
            const std::string where = format("animations[%zu].channels[%u]", a, number);
            if (channel.sampler < 0 || std::size_t(channel.sampler) >= animation.samplers.size()) {
                return invalid_data(format("%s: sampler %d does not exist (%zu samplers)",
                                           where.c_str(), channel.sampler,
                                           animation.samplers.size()));
            }
            const int node = channel.target_node;
            if (node < 0 || std::size_t(node) >= gltf.nodes.size()) {
                return invalid_data(format("%s: target node %d does not exist (%zu nodes)",
                                           where.c_str(), node, gltf.nodes.size()));
            }
            anim::TrackPath path = anim::TrackPath::translation;
            if (!parse_path(channel.target_path, path)) {
                context.warn(format("%s: target.path \"%s\" is not supported, channel skipped",
                                    where.c_str(), channel.target_path.c_str()));
                continue;
            }
            const auto [previous, inserted] = animated.emplace(std::make_pair(node, path), number);
            if (!inserted) {
                return invalid_data(format("%s: nodes[%d].%s is already animated by channels[%u]",
                                           where.c_str(), node, channel.target_path.c_str(),
                                           previous->second));
            }
            const std::uint32_t joint = skeleton.joint_of_node[std::size_t(node)];
            std::uint32_t target = joint;
            std::uint32_t width = path == anim::TrackPath::rotation ? 4 : 3;
            if (path == anim::TrackPath::weights) {
                const auto instance = instance_of_joint.find(joint);
                const std::uint32_t targets =
                    instance == instance_of_joint.end()
                        ? 0
                        : model.meshes[model.mesh_instances[instance->second].mesh]
                              .morph_target_count();
                if (targets == 0) {
                    return invalid_data(
                        format("%s: animates the weights of nodes[%d], which has no morph targets",
                               where.c_str(), node));
                }
                target = model.mesh_instances[instance->second].first_morph_weight;
                width = targets;
            }
            const tinygltf::AnimationSampler& sampler =
                animation.samplers[std::size_t(channel.sampler)];
            anim::Interpolation interpolation = anim::Interpolation::linear;
            Status status = parse_interpolation(sampler.interpolation, interpolation);
            Unpacked<float> times;
            Unpacked<float> values;
            if (status.ok())
                status = read_sampler(context, sampler, path, width, interpolation, times, values);
            if (!status.ok())
                return status.with_context(
                    format("%s: samplers[%d].", where.c_str(), channel.sampler));
            clip.add_track(path, interpolation, target, width, times.values, values.values);
        }
        read_markers(context, animation.extras, a, clip);
        model.clips.push_back(std::move(clip));
    }
    return {};
}

}  // namespace latticeskin::gltf
