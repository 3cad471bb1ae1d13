#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include <glm/geometric.hpp>

#include "accessor.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::gltf {

namespace {

constexpr int kPoints = TINYGLTF_MODE_POINTS;
constexpr int kLines = TINYGLTF_MODE_LINE;
constexpr int kLineLoop = TINYGLTF_MODE_LINE_LOOP;
constexpr int kLineStrip = TINYGLTF_MODE_LINE_STRIP;
constexpr int kTriangles = TINYGLTF_MODE_TRIANGLES;
constexpr int kTriangleStrip = TINYGLTF_MODE_TRIANGLE_STRIP;
constexpr int kTriangleFan = TINYGLTF_MODE_TRIANGLE_FAN;

const char* mode_name(int mode) {
    switch (mode) {
        case kPoints: return "POINTS";
        case kLines: return "LINES";
        case kLineLoop: return "LINE_LOOP";
        case kLineStrip: return "LINE_STRIP";
        case kTriangleStrip: return "TRIANGLE_STRIP";
        case kTriangleFan: return "TRIANGLE_FAN";
        default: return "TRIANGLES";
    }
}

// An attribute decoded into glm vectors of N floats, with `vertex_count` elements.
template <class Vec>
Status read_attribute(const Context& context, int accessor, const AccessorUse& use,
                      std::uint32_t vertex_count, Vector<Vec>& out) {
    Unpacked<float> unpacked;
    Status status = unpack_accessor(context, accessor, use, unpacked);
    if (status.ok() && vertex_count != 0 && unpacked.count != vertex_count) {
        status = invalid_data(format("accessors[%d]: %u elements for %u vertices", accessor,
                                     unpacked.count, vertex_count));
    }
    if (!status.ok()) return status.with_context(format("attributes.%s: ", use.semantic));
    constexpr std::uint32_t width = sizeof(Vec) / sizeof(float);
    out.resize(unpacked.count);
    if (unpacked.components == width) {
        std::memcpy(out.data(), unpacked.values.data(), out.size() * sizeof(Vec));
        return {};
    }
    // VEC3 colours: alpha 1.
    for (std::size_t i = 0; i < out.size(); ++i) {
        Vec value(1.0f);
        for (std::uint32_t c = 0; c < unpacked.components; ++c)
            value[int(c)] = unpacked.values[i * unpacked.components + c];
        out[i] = value;
    }
    return {};
}

// "JOINTS_3" -> 3 for prefix "JOINTS_"; -1 when `name` is not prefix + digits.
int set_index(const std::string& name, const char* prefix) {
    const std::size_t length = std::strlen(prefix);
    if (name.compare(0, length, prefix) != 0 || name.size() == length || name.size() > length + 4)
        return -1;
    int index = 0;
    for (std::size_t i = length; i < name.size(); ++i) {
        if (name[i] < '0' || name[i] > '9') return -1;
        index = index * 10 + (name[i] - '0');
    }
    return index;
}

struct InfluenceSets {
    std::map<int, int> joints;  // set -> accessor
    std::map<int, int> weights;
};

// Merges every JOINTS_n/WEIGHTS_n set into per-vertex (joint, weight) lists: zero weights
// dropped, sorted by decreasing weight, renormalised.
Status read_influences(const Context& context, const InfluenceSets& sets,
                       std::uint32_t vertex_count, anim::SkinInfluences& out, JointUse& use) {
    const std::size_t set_count = sets.joints.size();
    for (std::size_t s = 0; s < std::max(set_count, sets.weights.size()); ++s) {
        const bool has_joints = sets.joints.count(int(s)) != 0;
        const bool has_weights = sets.weights.count(int(s)) != 0;
        if (has_joints != has_weights) {
            return invalid_data(format("attributes.%s_%zu has no matching %s_%zu",
                                       has_joints ? "JOINTS" : "WEIGHTS", s,
                                       has_joints ? "WEIGHTS" : "JOINTS", s));
        }
        if (!has_joints) {
            return invalid_data(format(
                "attributes: JOINTS_%zu/WEIGHTS_%zu is missing (sets are numbered from 0)", s, s));
        }
    }
    Vector<Unpacked<std::uint32_t>> joints(set_count);
    Vector<Unpacked<float>> weights(set_count);
    for (std::size_t s = 0; s < set_count; ++s) {
        const std::string joints_name = format("JOINTS_%zu", s);
        const std::string weights_name = format("WEIGHTS_%zu", s);
        const AccessorUse joints_use{joints_name.c_str(), kVec4, ComponentRule::unsigned_integer};
        const AccessorUse weights_use{weights_name.c_str(), kVec4, ComponentRule::any};
        const int joints_accessor = sets.joints.at(int(s));
        const int weights_accessor = sets.weights.at(int(s));
        Status status = unpack_accessor(context, joints_accessor, joints_use, joints[s]);
        if (status.ok() && joints[s].count != vertex_count) {
            status = invalid_data(format("accessors[%d]: %u elements for %u vertices",
                                         joints_accessor, joints[s].count, vertex_count));
        }
        if (!status.ok())
            return status.with_context(format("attributes.%s: ", joints_name.c_str()));
        status = unpack_accessor(context, weights_accessor, weights_use, weights[s]);
        if (status.ok() && weights[s].count != vertex_count) {
            status = invalid_data(format("accessors[%d]: %u elements for %u vertices",
                                         weights_accessor, weights[s].count, vertex_count));
        }
        if (!status.ok())
            return status.with_context(format("attributes.%s: ", weights_name.c_str()));
    }

    struct Influence {
        std::uint32_t joint;
        float weight;
        std::uint32_t set;
    };
    Vector<Influence> scratch;
    Vector<Vector<Influence>> per_vertex(vertex_count);
    std::uint32_t widest = 1;
    for (std::uint32_t v = 0; v < vertex_count; ++v) {
        scratch.clear();
        double sum = 0.0;
        for (std::uint32_t s = 0; s < set_count; ++s) {
            for (std::uint32_t c = 0; c < 4; ++c) {
                const float weight = weights[s].values[std::size_t(v) * 4 + c];
                const std::uint32_t joint = joints[s].values[std::size_t(v) * 4 + c];
                if (weight < 0.0f) {
                    return invalid_data(
                        format("attributes.WEIGHTS_%u: vertex %u has negative weight %g", s, v,
                               double(weight)));
                }
                if (weight == 0.0f) continue;
                if (joint > 0xFFFF) {
                    return unsupported(format(
                        "attributes.JOINTS_%u: vertex %u uses joint %u (at most 65536 joints)", s,
                        v, joint));
                }
                scratch.push_back({joint, weight, s});
                sum += weight;
            }
        }
        if (scratch.empty()) {
            // glTF: the weights sum to 1 (exactly 255 or 65535 when normalized integers). With
            // none, the vertex has no defined position; guessing a joint would hide the defect.
            const std::string sets_name = set_count == 1
                                              ? std::string("WEIGHTS_0")
                                              : format("WEIGHTS_0 to WEIGHTS_%zu", set_count - 1);
            return invalid_data(
                format("attributes.%s: vertex %u has only zero weights", sets_name.c_str(), v));
        }
        std::stable_sort(
            scratch.begin(), scratch.end(),
            [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
        for (Influence& influence : scratch) {
            influence.weight = float(influence.weight / sum);
            if (influence.joint > use.max_joint) use = JointUse{influence.joint, influence.set, v};
        }
        widest = std::max(widest, std::uint32_t(scratch.size()));
        per_vertex[v] = scratch;
    }
    out.per_vertex = widest;
    out.joints.assign(std::size_t(vertex_count) * widest, 0);
    out.weights.assign(std::size_t(vertex_count) * widest, 0.0f);
    for (std::uint32_t v = 0; v < vertex_count; ++v) {
        for (std::size_t k = 0; k < per_vertex[v].size(); ++k) {
            out.joints[std::size_t(v) * widest + k] = std::uint16_t(per_vertex[v][k].joint);
            out.weights[std::size_t(v) * widest + k] = per_vertex[v][k].weight;
        }
    }
    return {};
}

// Indices as triangles, lines or points, strips, fans and loops expanded per the spec.
Status build_indices(int mode, const Vector<std::uint32_t>& source, anim::Primitive& out) {
    const std::size_t n = source.size();
    Vector<std::uint32_t>& indices = out.indices;
    switch (mode) {
        case kTriangles:
            if (n < 3 || n % 3 != 0)
                return invalid_data(format("%zu indices do not make whole triangles", n));
            out.topology = anim::Topology::triangles;
            indices = source;
            return {};
        case kTriangleStrip:
        case kTriangleFan:
            if (n < 3) return invalid_data(format("%s with %zu indices", mode_name(mode), n));
            out.topology = anim::Topology::triangles;
            indices.reserve((n - 2) * 3);
            for (std::size_t i = 0; i + 2 < n; ++i) {
                if (mode == kTriangleFan) {
                    indices.insert(indices.end(), {source[i + 1], source[i + 2], source[0]});
                } else if (i % 2 == 0) {
                    indices.insert(indices.end(), {source[i], source[i + 1], source[i + 2]});
                } else {
                    indices.insert(indices.end(), {source[i], source[i + 2], source[i + 1]});
                }
            }
            return {};
        case kLines:
            if (n < 2 || n % 2 != 0)
                return invalid_data(format("%zu indices do not make whole lines", n));
            out.topology = anim::Topology::lines;
            indices = source;
            return {};
        case kLineStrip:
        case kLineLoop:
            if (n < 2) return invalid_data(format("%s with %zu indices", mode_name(mode), n));
            out.topology = anim::Topology::lines;
            for (std::size_t i = 0; i + 1 < n; ++i)
                indices.insert(indices.end(), {source[i], source[i + 1]});
            if (mode == kLineLoop) indices.insert(indices.end(), {source[n - 1], source[0]});
            return {};
        case kPoints:
            out.topology = anim::Topology::points;
            indices = source;
            return {};
    }
    return invalid_data(format("mode %d is not a glTF primitive mode", mode));
}

Status convert_primitive(const Context& context, const tinygltf::Primitive& source,
                         const std::string& where, anim::Primitive& out, JointUse& joint_use) {
    const auto position = source.attributes.find("POSITION");
    if (position == source.attributes.end()) return invalid_data("no POSITION attribute");
    LATTICESKIN_RETURN_IF_ERROR(read_attribute(context, position->second,
                                               AccessorUse{"POSITION", kVec3}, 0, out.positions));
    const std::uint32_t n = out.vertex_count();

    InfluenceSets influence_sets;
    for (const auto& [name, accessor] : source.attributes) {
        if (name == "NORMAL") {
            LATTICESKIN_RETURN_IF_ERROR(
                read_attribute(context, accessor, AccessorUse{"NORMAL", kVec3}, n, out.normals));
            for (glm::vec3& normal : out.normals) {
                // In double, so that components beyond 1e19 do not overflow to a zero normal.
                const double length = glm::length(glm::dvec3(normal));
                if (length > 0.0) normal = glm::vec3(glm::dvec3(normal) / length);
            }
        } else if (name == "TANGENT") {
            LATTICESKIN_RETURN_IF_ERROR(
                read_attribute(context, accessor, AccessorUse{"TANGENT", kVec4}, n, out.tangents));
        } else if (name == "TEXCOORD_0") {
            LATTICESKIN_RETURN_IF_ERROR(
                read_attribute(context, accessor, AccessorUse{"TEXCOORD_0", kVec2}, n, out.uv0));
        } else if (name == "TEXCOORD_1") {
            LATTICESKIN_RETURN_IF_ERROR(
                read_attribute(context, accessor, AccessorUse{"TEXCOORD_1", kVec2}, n, out.uv1));
        } else if (name == "COLOR_0") {
            LATTICESKIN_RETURN_IF_ERROR(read_attribute(
                context, accessor, AccessorUse{"COLOR_0", kVec3 | kVec4, ComponentRule::color}, n,
                out.colors));
        } else if (const int set = set_index(name, "JOINTS_"); set >= 0) {
            influence_sets.joints[set] = accessor;
        } else if (const int weight_set = set_index(name, "WEIGHTS_"); weight_set >= 0) {
            influence_sets.weights[weight_set] = accessor;
        }
    }
    if (!influence_sets.joints.empty() || !influence_sets.weights.empty()) {
        LATTICESKIN_RETURN_IF_ERROR(
            read_influences(context, influence_sets, n, out.influences, joint_use));
    }

    Vector<std::uint32_t> indices;
    if (source.indices >= 0) {
        Unpacked<std::uint32_t> unpacked;
        Status status = unpack_accessor(
            context, source.indices,
            AccessorUse{"indices", kScalar, ComponentRule::unsigned_integer}, unpacked);
        if (!status.ok()) return status.with_context("indices: ");
        for (std::size_t i = 0; i < unpacked.values.size(); ++i) {
            if (unpacked.values[i] >= n) {
                return invalid_data(
                    format("indices: accessors[%d]: element %zu is %u, beyond the %u vertices",
                           source.indices, i, unpacked.values[i], n));
            }
        }
        indices = std::move(unpacked.values);
    } else {
        indices.resize(n);
        for (std::uint32_t i = 0; i < n; ++i)
            indices[i] = i;
    }
    const int mode = source.mode < 0 ? kTriangles : source.mode;
    LATTICESKIN_RETURN_IF_ERROR(build_indices(mode, indices, out));
    if (!out.drawn())
        context.warn(format("%s: %s imported but neither refined nor drawn", where.c_str(),
                            mode_name(mode)));

    // Morph targets displace positions and normals; TANGENT, TEXCOORD_n and COLOR_n deltas are
    // not used by the runtime and are not read.
    for (std::size_t t = 0; t < source.targets.size(); ++t) {
        anim::MorphTarget target;
        for (const auto& [name, accessor] : source.targets[t]) {
            Status status;
            if (name == "POSITION") {
                status = read_attribute(context, accessor, AccessorUse{"POSITION", kVec3}, n,
                                        target.positions);
            } else if (name == "NORMAL") {
                status = read_attribute(context, accessor, AccessorUse{"NORMAL", kVec3}, n,
                                        target.normals);
            }
            if (!status.ok()) return status.with_context(format("targets[%zu].", t));
        }
        out.morph_targets.push_back(std::move(target));
    }
    if (source.material >= 0) {
        if (std::size_t(source.material) >= context.gltf.materials.size()) {
            return invalid_data(format("material %d does not exist (%zu materials)",
                                       source.material, context.gltf.materials.size()));
        }
        out.material = source.material;
    }
    out.bounds_min = out.bounds_max = out.positions[0];
    for (const glm::vec3& p : out.positions) {
        out.bounds_min = glm::min(out.bounds_min, p);
        out.bounds_max = glm::max(out.bounds_max, p);
    }
    return {};
}

}  // namespace

Status convert_meshes(const Context& context, anim::Model& model,
                      Vector<Vector<JointUse>>& joint_uses) {
    const tinygltf::Model& gltf = context.gltf;
    joint_uses.assign(gltf.meshes.size(), {});
    for (std::size_t m = 0; m < gltf.meshes.size(); ++m) {
        const tinygltf::Mesh& source = gltf.meshes[m];
        anim::Mesh mesh;
        mesh.name = source.name;
        if (source.primitives.empty()) return invalid_data(format("meshes[%zu]: no primitives", m));
        joint_uses[m].resize(source.primitives.size());
        for (std::size_t p = 0; p < source.primitives.size(); ++p) {
            const std::string where = format("meshes[%zu].primitives[%zu]", m, p);
            anim::Primitive primitive;
            Status status = convert_primitive(context, source.primitives[p], where, primitive,
                                              joint_uses[m][p]);
            if (status.ok() && p > 0 &&
                primitive.morph_targets.size() != mesh.primitives[0].morph_targets.size()) {
                status = invalid_data(format("%zu morph targets, but primitives[0] has %zu",
                                             primitive.morph_targets.size(),
                                             mesh.primitives[0].morph_targets.size()));
            }
            if (!status.ok()) return status.with_context(where + ": ");
            mesh.primitives.push_back(std::move(primitive));
        }
        const std::size_t targets = mesh.primitives[0].morph_targets.size();
        if (!source.weights.empty() && source.weights.size() != targets) {
            return invalid_data(format("meshes[%zu]: %zu weights for %zu morph targets", m,
                                       source.weights.size(), targets));
        }
        mesh.default_weights.assign(targets, 0.0f);
        for (std::size_t t = 0; t < source.weights.size(); ++t) {
            if (!std::isfinite(source.weights[t]))
                return invalid_data(format("meshes[%zu]: weights[%zu] is not finite", m, t));
            mesh.default_weights[t] = float(source.weights[t]);
        }
        model.meshes.push_back(std::move(mesh));
    }
    return {};
}

}  // namespace latticeskin::gltf
