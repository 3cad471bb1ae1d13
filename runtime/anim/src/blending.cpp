#include "latticeskin/anim/blending.h"

#include <cmath>
#include <cstdint>

#include "latticeskin/anim/sampling.h"
#include "latticeskin/common/finite.h"

namespace latticeskin::anim {

namespace {

// Joints are blended in chunks, layer by layer, so that the weight sums stay on the stack.
constexpr std::size_t kChunk = 64;

template <class A, class B>
bool overlaps(std::span<A> a, std::span<B> b) {
    if (a.empty() || b.empty()) return false;
    const auto a0 = reinterpret_cast<std::uintptr_t>(a.data());
    const auto b0 = reinterpret_cast<std::uintptr_t>(b.data());
    return a0 < b0 + b.size_bytes() && b0 < a0 + a.size_bytes();
}

// Sizes and weights: what run() checks (O(layers)); masks are validate()'s.
bool inputs_agree(const BlendingJob& job) {
    const std::size_t joints = job.rest.size();
    const std::size_t weights = job.rest_morph_weights.size();
    if (job.locals.size() != joints || job.morph_weights.size() != weights) return false;
    for (const BlendLayer& layer : job.layers) {
        if (layer.locals.size() != joints || layer.morph_weights.size() != weights ||
            (!layer.joint_weights.empty() && layer.joint_weights.size() != joints) ||
            !std::isfinite(layer.weight) || layer.weight < 0.0f) {
            return false;
        }
    }
    for (const AdditiveLayer& layer : job.additive_layers) {
        if (layer.locals.size() != joints || layer.reference.size() != joints ||
            layer.morph_weights.size() != weights ||
            layer.reference_morph_weights.size() != weights ||
            (!layer.joint_weights.empty() && layer.joint_weights.size() != joints) ||
            !(layer.weight >= 0.0f && layer.weight <= 1.0f)) {
            return false;
        }
    }
    return true;
}

Status check_mask(std::span<const float> mask, std::size_t joints, const char* kind,
                  std::size_t layer) {
    if (!mask.empty() && mask.size() != joints) {
        return invalid_argument(
            format("blending job: %s layer %zu has %zu joint weights for %zu "
                   "joints",
                   kind, layer, mask.size(), joints));
    }
    for (std::size_t j = 0; j < mask.size(); ++j) {
        if (!(mask[j] >= 0.0f && mask[j] <= 1.0f)) {
            return invalid_argument(
                format("blending job: %s layer %zu weighs joint %zu by %g, "
                       "not within [0, 1]",
                       kind, layer, j, double(mask[j])));
        }
    }
    return {};
}

void blend_chunk(const BlendingJob& job, std::size_t first, std::size_t count) {
    float total[kChunk] = {};
    Transform* out = job.locals.data() + first;
    for (std::size_t j = 0; j < count; ++j) {
        out[j].translation = glm::vec3(0.0f);
        out[j].rotation = glm::quat(0.0f, 0.0f, 0.0f, 0.0f);
        out[j].scale = glm::vec3(0.0f);
    }
    for (const BlendLayer& layer : job.layers) {
        if (!(layer.weight > 0.0f)) continue;
        const Transform* in = layer.locals.data() + first;
        const float* mask =
            layer.joint_weights.empty() ? nullptr : layer.joint_weights.data() + first;
        for (std::size_t j = 0; j < count; ++j) {
            const float w = mask != nullptr ? layer.weight * mask[j] : layer.weight;
            total[j] += w;
            out[j].translation += w * in[j].translation;
            out[j].scale += w * in[j].scale;
            // q and -q are the same rotation: add the one in the accumulated hemisphere.
            const float signed_w = glm::dot(out[j].rotation, in[j].rotation) < 0.0f ? -w : w;
            out[j].rotation = out[j].rotation + signed_w * in[j].rotation;
        }
    }
    const Transform* rest = job.rest.data() + first;
    for (std::size_t j = 0; j < count; ++j) {
        if (!(total[j] > 0.0f)) {
            out[j] = rest[j];
            continue;
        }
        out[j].translation /= total[j];
        out[j].scale /= total[j];
        glm::quat& q = out[j].rotation;
        const float norm = std::sqrt(glm::dot(q, q));
        q = norm > 1e-20f ? q / norm : rest[j].rotation;
    }
}

void blend_morph_weights(const BlendingJob& job) {
    float total = 0.0f;
    for (const BlendLayer& layer : job.layers)
        total += layer.weight > 0.0f ? layer.weight : 0.0f;
    const std::size_t count = job.morph_weights.size();
    float* out = job.morph_weights.data();
    if (!(total > 0.0f)) {
        for (std::size_t i = 0; i < count; ++i)
            out[i] = job.rest_morph_weights[i];
        return;
    }
    for (std::size_t i = 0; i < count; ++i)
        out[i] = 0.0f;
    for (const BlendLayer& layer : job.layers) {
        if (!(layer.weight > 0.0f)) continue;
        const float w = layer.weight / total;
        for (std::size_t i = 0; i < count; ++i)
            out[i] += w * layer.morph_weights[i];
    }
}

void apply_additive(const AdditiveLayer& layer, std::span<Transform> locals,
                    std::span<float> morph_weights) {
    if (!(layer.weight > 0.0f)) return;
    const std::size_t joints = locals.size();
    const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);
    for (std::size_t j = 0; j < joints; ++j) {
        const float w =
            layer.joint_weights.empty() ? layer.weight : layer.weight * layer.joint_weights[j];
        if (!(w > 0.0f)) continue;
        const Transform& pose = layer.locals[j];
        const Transform& reference = layer.reference[j];
        Transform& out = locals[j];
        out.translation += w * (pose.translation - reference.translation);
        const glm::quat delta = glm::conjugate(reference.rotation) * pose.rotation;
        out.rotation = out.rotation * (w == 1.0f ? delta : slerp_shortest(identity, delta, w));
        for (int c = 0; c < 3; ++c) {
            const float ratio =
                reference.scale[c] != 0.0f ? pose.scale[c] / reference.scale[c] : 1.0f;
            out.scale[c] *= 1.0f + w * (ratio - 1.0f);
        }
    }
    for (std::size_t i = 0; i < morph_weights.size(); ++i)
        morph_weights[i] +=
            layer.weight * (layer.morph_weights[i] - layer.reference_morph_weights[i]);
}

}  // namespace

Status BlendingJob::validate() const {
    const std::size_t joints = rest.size();
    const std::size_t weights = rest_morph_weights.size();
    if (locals.size() != joints || morph_weights.size() != weights) {
        return invalid_argument(
            format("blending job: outputs of %zu joints and %zu morph weights "
                   "for a rest pose of %zu and %zu",
                   locals.size(), morph_weights.size(), joints, weights));
    }
    for (std::size_t i = 0; i < layers.size(); ++i) {
        const BlendLayer& layer = layers[i];
        if (layer.locals.size() != joints || layer.morph_weights.size() != weights) {
            return invalid_argument(
                format("blending job: layer %zu has %zu joints and %zu morph "
                       "weights, not %zu and %zu",
                       i, layer.locals.size(), layer.morph_weights.size(), joints, weights));
        }
        if (!std::isfinite(layer.weight) || layer.weight < 0.0f) {
            return invalid_argument(
                format("blending job: layer %zu has weight %g", i, double(layer.weight)));
        }
        LATTICESKIN_RETURN_IF_ERROR(check_mask(layer.joint_weights, joints, "normal", i));
        if (overlaps(locals, layer.locals) || overlaps(morph_weights, layer.morph_weights)) {
            return invalid_argument(format("blending job: the output overlaps layer %zu", i));
        }
    }
    for (std::size_t i = 0; i < additive_layers.size(); ++i) {
        const AdditiveLayer& layer = additive_layers[i];
        if (layer.locals.size() != joints || layer.reference.size() != joints ||
            layer.morph_weights.size() != weights ||
            layer.reference_morph_weights.size() != weights) {
            return invalid_argument(
                format("blending job: additive layer %zu has %zu joints (%zu "
                       "in its reference), not %zu, or morph weights not %zu",
                       i, layer.locals.size(), layer.reference.size(), joints, weights));
        }
        if (!(layer.weight >= 0.0f && layer.weight <= 1.0f)) {
            return invalid_argument(
                format("blending job: additive layer %zu has weight %g, not "
                       "within [0, 1]",
                       i, double(layer.weight)));
        }
        LATTICESKIN_RETURN_IF_ERROR(check_mask(layer.joint_weights, joints, "additive", i));
        for (std::size_t j = 0; j < joints; ++j) {
            const glm::vec3& s = layer.reference[j].scale;
            if (!is_finite(s) || s.x == 0.0f || s.y == 0.0f || s.z == 0.0f) {
                return invalid_argument(
                    format("blending job: additive layer %zu's reference "
                           "scales joint %zu by zero or a non-finite value",
                           i, j));
            }
        }
        if (overlaps(locals, layer.locals) || overlaps(locals, layer.reference) ||
            overlaps(morph_weights, layer.morph_weights) ||
            overlaps(morph_weights, layer.reference_morph_weights)) {
            return invalid_argument(
                format("blending job: the output overlaps additive layer %zu", i));
        }
    }
    if (overlaps(locals, rest) || overlaps(morph_weights, rest_morph_weights)) {
        return invalid_argument("blending job: the output overlaps the rest pose");
    }
    return {};
}

bool BlendingJob::run() const {
    if (!inputs_agree(*this)) return false;
    for (std::size_t first = 0; first < rest.size(); first += kChunk)
        blend_chunk(*this, first, std::min(kChunk, rest.size() - first));
    blend_morph_weights(*this);
    for (const AdditiveLayer& layer : additive_layers)
        apply_additive(layer, locals, morph_weights);
    return true;
}

}  // namespace latticeskin::anim
