#include "latticeskin/gltf/writer.h"
#include "latticeskin/common/memory.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <new>

#include "base64.h"
#include "glb.h"
#include "latticeskin/common/version.h"

namespace latticeskin::gltf {

namespace {

using Json = nlohmann::ordered_json;

constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kFloat = 5126;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

// The binary buffer and the bufferViews/accessors that describe it.
class BinaryBuilder {
public:
    int add_view(const void* data, std::size_t bytes, int target) {
        bin_.resize((bin_.size() + 3) & ~std::size_t(3), 0);
        Json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
        if (target != 0) view["target"] = target;
        const auto* begin = static_cast<const std::uint8_t*>(data);
        bin_.insert(bin_.end(), begin, begin + bytes);
        views_.push_back(std::move(view));
        return int(views_.size() - 1);
    }

    // An accessor over `count` elements of `components` floats; min/max when asked.
    int add_floats(const float* values, std::size_t count, const char* type, std::size_t components,
                   int target, bool bounds) {
        const int view = add_view(values, count * components * sizeof(float), target);
        Json accessor = {
            {"bufferView", view}, {"componentType", kFloat}, {"count", count}, {"type", type}};
        if (bounds) {
            Json min = Json::array();
            Json max = Json::array();
            for (std::size_t c = 0; c < components; ++c) {
                float low = values[c];
                float high = values[c];
                for (std::size_t i = 1; i < count; ++i) {
                    low = std::min(low, values[i * components + c]);
                    high = std::max(high, values[i * components + c]);
                }
                min.push_back(low);
                max.push_back(high);
            }
            accessor["min"] = std::move(min);
            accessor["max"] = std::move(max);
        }
        return add_accessor(std::move(accessor));
    }

    template <class Vec>
    int add_vectors(const Vector<Vec>& values, const char* type, bool bounds = false) {
        return add_floats(&values[0][0], values.size(), type, sizeof(Vec) / sizeof(float),
                          kArrayBuffer, bounds);
    }

    template <class Index>
    int add_integers(const Vector<Index>& values, int component_type, const char* type,
                     std::size_t components, int target) {
        const int view = add_view(values.data(), values.size() * sizeof(Index), target);
        return add_accessor({{"bufferView", view},
                             {"componentType", component_type},
                             {"count", values.size() / components},
                             {"type", type}});
    }

    int add_accessor(Json accessor) {
        accessors_.push_back(std::move(accessor));
        return int(accessors_.size() - 1);
    }

    Vector<std::uint8_t>& bin() { return bin_; }
    Json& views() { return views_; }
    Json& accessors() { return accessors_; }

private:
    Vector<std::uint8_t> bin_;
    Json views_ = Json::array();
    Json accessors_ = Json::array();
};

Json vec_json(const float* values, int count) {
    Json array = Json::array();
    for (int i = 0; i < count; ++i)
        array.push_back(values[i]);
    return array;
}

const char* mime_of(const anim::Image& image) {
    if (!image.mime_type.empty()) return image.mime_type.c_str();
    const auto& b = image.encoded;
    if (b.size() >= 2 && b[0] == 0xFF && b[1] == 0xD8) return "image/jpeg";
    return "image/png";
}

int wrap_code(anim::TextureWrap wrap) {
    switch (wrap) {
        case anim::TextureWrap::clamp_to_edge: return 33071;
        case anim::TextureWrap::mirrored_repeat: return 33648;
        case anim::TextureWrap::repeat: break;
    }
    return 10497;
}

int filter_code(anim::TextureFilter filter) {
    switch (filter) {
        case anim::TextureFilter::nearest: return 9728;
        case anim::TextureFilter::linear: return 9729;
        case anim::TextureFilter::nearest_mipmap_nearest: return 9984;
        case anim::TextureFilter::linear_mipmap_nearest: return 9985;
        case anim::TextureFilter::nearest_mipmap_linear: return 9986;
        case anim::TextureFilter::linear_mipmap_linear: return 9987;
        case anim::TextureFilter::unspecified: break;
    }
    return 0;
}

Json primitive_json(const anim::Primitive& primitive, BinaryBuilder& binary) {
    Json attributes = Json::object();
    attributes["POSITION"] = binary.add_vectors(primitive.positions, "VEC3", true);
    if (!primitive.normals.empty())
        attributes["NORMAL"] = binary.add_vectors(primitive.normals, "VEC3");
    if (!primitive.tangents.empty())
        attributes["TANGENT"] = binary.add_vectors(primitive.tangents, "VEC4");
    if (!primitive.uv0.empty())
        attributes["TEXCOORD_0"] = binary.add_vectors(primitive.uv0, "VEC2");
    if (!primitive.uv1.empty())
        attributes["TEXCOORD_1"] = binary.add_vectors(primitive.uv1, "VEC2");
    if (!primitive.colors.empty())
        attributes["COLOR_0"] = binary.add_vectors(primitive.colors, "VEC4");
    const anim::SkinInfluences& influences = primitive.influences;
    const std::size_t n = primitive.vertex_count();
    for (std::uint32_t set = 0; set * 4 < influences.per_vertex; ++set) {
        Vector<std::uint16_t> joints(n * 4, 0);
        Vector<float> weights(n * 4, 0.0f);
        for (std::size_t v = 0; v < n; ++v) {
            for (std::uint32_t c = 0; c < 4 && set * 4 + c < influences.per_vertex; ++c) {
                joints[v * 4 + c] = influences.joints[v * influences.per_vertex + set * 4 + c];
                weights[v * 4 + c] = influences.weights[v * influences.per_vertex + set * 4 + c];
            }
        }
        attributes[format("JOINTS_%u", set)] =
            binary.add_integers(joints, kUnsignedShort, "VEC4", 4, kArrayBuffer);
        attributes[format("WEIGHTS_%u", set)] =
            binary.add_floats(weights.data(), n, "VEC4", 4, kArrayBuffer, false);
    }
    Json json = {{"attributes", std::move(attributes)}};
    if (n <= 0xFFFF) {
        const Vector<std::uint16_t> indices(primitive.indices.begin(), primitive.indices.end());
        json["indices"] =
            binary.add_integers(indices, kUnsignedShort, "SCALAR", 1, kElementArrayBuffer);
    } else {
        json["indices"] =
            binary.add_integers(primitive.indices, kUnsignedInt, "SCALAR", 1, kElementArrayBuffer);
    }
    json["mode"] = primitive.topology == anim::Topology::triangles ? 4
                   : primitive.topology == anim::Topology::lines   ? 1
                                                                   : 0;
    if (primitive.material >= 0) json["material"] = primitive.material;
    if (!primitive.morph_targets.empty()) {
        Json targets = Json::array();
        for (const anim::MorphTarget& target : primitive.morph_targets) {
            Json attributes_json = Json::object();
            if (!target.positions.empty() || target.normals.empty()) {
                const Vector<glm::vec3> zeros(target.positions.empty() ? n : 0, glm::vec3(0.0f));
                attributes_json["POSITION"] = binary.add_vectors(
                    target.positions.empty() ? zeros : target.positions, "VEC3", true);
            }
            if (!target.normals.empty())
                attributes_json["NORMAL"] = binary.add_vectors(target.normals, "VEC3");
            targets.push_back(std::move(attributes_json));
        }
        json["targets"] = std::move(targets);
    }
    return json;
}

Result<Json> animation_json(const anim::Model& model, const anim::AnimationClip& clip,
                            std::size_t index, BinaryBuilder& binary) {
    Json samplers = Json::array();
    Json channels = Json::array();
    for (std::size_t t = 0; t < clip.tracks.size(); ++t) {
        const anim::Track& track = clip.tracks[t];
        std::uint32_t node = 0;
        if (track.path == anim::TrackPath::weights) {
            const auto instance =
                std::find_if(model.mesh_instances.begin(), model.mesh_instances.end(),
                             [&](const anim::MeshInstance& i) {
                                 return i.first_morph_weight == track.target &&
                                        model.meshes[i.mesh].morph_target_count() == track.width;
                             });
            if (instance == model.mesh_instances.end()) {
                return invalid_argument(format(
                    "clips[%zu].tracks[%zu]: its weights are not one mesh instance's", index, t));
            }
            node = model.skeleton.source_nodes[instance->joint];
        } else {
            node = model.skeleton.source_nodes[track.target];
        }
        const std::span<const float> times = clip.track_times(track);
        const std::span<const float> values = clip.track_values(track);
        const int input = binary.add_floats(times.data(), times.size(), "SCALAR", 1, 0, true);
        const bool scalar = track.path == anim::TrackPath::weights;
        const std::size_t components = scalar ? 1 : track.width;
        const int output = binary.add_floats(values.data(), values.size() / components,
                                             scalar             ? "SCALAR"
                                             : track.width == 4 ? "VEC4"
                                                                : "VEC3",
                                             components, 0, false);
        samplers.push_back({{"input", input},
                            {"interpolation", anim::to_string(track.interpolation)},
                            {"output", output}});
        channels.push_back({{"sampler", samplers.size() - 1},
                            {"target", {{"node", node}, {"path", anim::to_string(track.path)}}}});
    }
    Json animation = {{"channels", std::move(channels)}, {"samplers", std::move(samplers)}};
    if (!clip.name.empty()) animation["name"] = clip.name;
    if (!clip.markers.empty()) {
        Json markers = Json::array();
        for (const anim::Marker& marker : clip.markers)
            markers.push_back({{"time", marker.time}, {"name", marker.name}});
        animation["extras"] = {{"markers", std::move(markers)}};
    }
    return animation;
}

Result<Json> document(const anim::Model& model, BinaryBuilder& binary) {
    const anim::Skeleton& skeleton = model.skeleton;
    const std::uint32_t joint_count = skeleton.joint_count();
    Vector<int> instance_of_joint(joint_count, -1);
    for (std::size_t i = 0; i < model.mesh_instances.size(); ++i) {
        const std::uint32_t joint = model.mesh_instances[i].joint;
        if (instance_of_joint[joint] >= 0) {
            return invalid_argument(
                format("joint %u has two mesh instances (a glTF node holds one mesh)", joint));
        }
        instance_of_joint[joint] = int(i);
    }
    Vector<Vector<std::uint32_t>> children(joint_count);
    for (std::uint32_t j = 0; j < joint_count; ++j) {
        if (skeleton.parents[j] >= 0)
            children[std::size_t(skeleton.parents[j])].push_back(skeleton.source_nodes[j]);
    }

    Json nodes = Json::array();
    for (std::uint32_t node = 0; node < joint_count; ++node) {
        const std::uint32_t joint = skeleton.joint_of_node[node];
        const anim::Transform& rest = skeleton.rest[joint];
        Json json = Json::object();
        if (!skeleton.names[joint].empty()) json["name"] = skeleton.names[joint];
        if (!children[joint].empty()) json["children"] = children[joint];
        if (rest.translation != glm::vec3(0.0f))
            json["translation"] = vec_json(&rest.translation.x, 3);
        if (rest.rotation != glm::quat(1, 0, 0, 0))
            json["rotation"] = vec_json(&rest.rotation.x, 4);
        if (rest.scale != glm::vec3(1.0f)) json["scale"] = vec_json(&rest.scale.x, 3);
        if (instance_of_joint[joint] >= 0) {
            const anim::MeshInstance& instance =
                model.mesh_instances[std::size_t(instance_of_joint[joint])];
            json["mesh"] = instance.mesh;
            if (instance.skin >= 0) json["skin"] = instance.skin;
            const anim::Mesh& mesh = model.meshes[instance.mesh];
            const float* weights = model.rest_morph_weights.data() + instance.first_morph_weight;
            if (!std::equal(mesh.default_weights.begin(), mesh.default_weights.end(), weights)) {
                json["weights"] = vec_json(weights, int(mesh.morph_target_count()));
            }
        }
        nodes.push_back(std::move(json));
    }

    Json meshes = Json::array();
    for (const anim::Mesh& mesh : model.meshes) {
        Json primitives = Json::array();
        for (const anim::Primitive& primitive : mesh.primitives)
            primitives.push_back(primitive_json(primitive, binary));
        Json json = {{"primitives", std::move(primitives)}};
        if (!mesh.name.empty()) json["name"] = mesh.name;
        if (mesh.morph_target_count() > 0)
            json["weights"] = vec_json(mesh.default_weights.data(), int(mesh.morph_target_count()));
        meshes.push_back(std::move(json));
    }

    Json skins = Json::array();
    for (const anim::Skin& skin : model.skins) {
        Json joints = Json::array();
        for (const std::uint32_t joint : skin.joints)
            joints.push_back(skeleton.source_nodes[joint]);
        Json json = {{"joints", std::move(joints)}};
        json["inverseBindMatrices"] = binary.add_floats(&skin.inverse_bind_matrices[0][0][0],
                                                        skin.joint_count(), "MAT4", 16, 0, false);
        if (skin.skeleton_root >= 0)
            json["skeleton"] = skeleton.source_nodes[std::size_t(skin.skeleton_root)];
        if (!skin.name.empty()) json["name"] = skin.name;
        skins.push_back(std::move(json));
    }

    Json animations = Json::array();
    for (std::size_t c = 0; c < model.clips.size(); ++c) {
        Result<Json> animation = animation_json(model, model.clips[c], c, binary);
        if (!animation) return animation.status();
        animations.push_back(std::move(*animation));
    }

    Json materials = Json::array();
    for (const anim::Material& material : model.materials) {
        Json pbr = {{"baseColorFactor", vec_json(&material.base_color_factor.x, 4)}};
        if (material.base_color_texture >= 0) {
            pbr["baseColorTexture"] = {{"index", material.base_color_texture},
                                       {"texCoord", material.base_color_texcoord}};
        }
        Json json = {{"pbrMetallicRoughness", std::move(pbr)}};
        json["emissiveFactor"] = vec_json(&material.emissive_factor.x, 3);
        if (material.emissive_texture >= 0) {
            json["emissiveTexture"] = {{"index", material.emissive_texture},
                                       {"texCoord", material.emissive_texcoord}};
        }
        json["alphaMode"] = anim::to_string(material.alpha_mode);
        if (material.alpha_mode == anim::AlphaMode::mask)
            json["alphaCutoff"] = material.alpha_cutoff;
        json["doubleSided"] = material.double_sided;
        if (!material.name.empty()) json["name"] = material.name;
        materials.push_back(std::move(json));
    }
    Json textures = Json::array();
    Json samplers = Json::array();
    for (const anim::Texture& texture : model.textures) {
        Json sampler = {{"wrapS", wrap_code(texture.wrap_s)}, {"wrapT", wrap_code(texture.wrap_t)}};
        if (filter_code(texture.mag_filter) != 0)
            sampler["magFilter"] = filter_code(texture.mag_filter);
        if (filter_code(texture.min_filter) != 0)
            sampler["minFilter"] = filter_code(texture.min_filter);
        samplers.push_back(std::move(sampler));
        Json json = {{"sampler", samplers.size() - 1}};
        if (texture.image >= 0) json["source"] = texture.image;
        textures.push_back(std::move(json));
    }
    Json images = Json::array();
    for (const anim::Image& image : model.images) {
        Json json = {{"bufferView", binary.add_view(image.encoded.data(), image.encoded.size(), 0)},
                     {"mimeType", mime_of(image)}};
        if (!image.name.empty()) json["name"] = image.name;
        images.push_back(std::move(json));
    }

    Json scenes = Json::array();
    for (const anim::Scene& scene : model.scenes) {
        Json roots = Json::array();
        for (const std::uint32_t root : scene.roots)
            roots.push_back(skeleton.source_nodes[root]);
        Json json = {{"nodes", std::move(roots)}};
        if (!scene.name.empty()) json["name"] = scene.name;
        scenes.push_back(std::move(json));
    }
    int default_scene = model.default_scene;
    if (scenes.empty() && joint_count > 0) {
        // A file without scenes shows nothing in most viewers: put every root in one.
        Json roots = Json::array();
        for (std::uint32_t j = 0; j < joint_count; ++j) {
            if (skeleton.parents[j] < 0) roots.push_back(skeleton.source_nodes[j]);
        }
        scenes.push_back({{"nodes", std::move(roots)}});
        default_scene = 0;
    }

    Json root = {
        {"asset", {{"version", "2.0"}, {"generator", "latticeskin " LATTICESKIN_VERSION_STRING}}}};
    if (default_scene >= 0) root["scene"] = default_scene;
    const auto put = [&root](const char* key, Json& array) {
        if (!array.empty()) root[key] = std::move(array);
    };
    put("scenes", scenes);
    put("nodes", nodes);
    put("meshes", meshes);
    put("skins", skins);
    put("animations", animations);
    put("materials", materials);
    put("textures", textures);
    put("samplers", samplers);
    put("images", images);
    put("accessors", binary.accessors());
    put("bufferViews", binary.views());
    return root;
}

// The file's bytes and, when the buffer goes to `external_uri`, the buffer's.
struct Written {
    Vector<std::uint8_t> file;
    Vector<std::uint8_t> external_buffer;
};

Result<Written> write_unchecked(const anim::Model& model, Container container,
                                const std::string& external_uri) {
    LATTICESKIN_RETURN_IF_ERROR(model.validate());
    BinaryBuilder binary;
    Result<Json> root = document(model, binary);
    if (!root) return root.status();
    Vector<std::uint8_t>& bin = binary.bin();
    bin.resize((bin.size() + 3) & ~std::size_t(3), 0);
    Written written;
    if (!bin.empty()) {
        Json buffer = {{"byteLength", bin.size()}};
        if (container == Container::gltf_embedded) {
            buffer["uri"] = external_uri.empty()
                                ? "data:application/octet-stream;base64," + base64_encode(bin)
                                : external_uri;
        }
        (*root)["buffers"] = Json::array({std::move(buffer)});
    }
    if (container == Container::glb) {
        written.file = make_glb(root->dump(), bin);
        return written;
    }
    const std::string text = root->dump(1);
    written.file.assign(text.begin(), text.end());
    if (!external_uri.empty()) written.external_buffer = std::move(bin);
    return written;
}

Status write_bytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    if (!file ||
        !file.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()))) {
        return io_error(format("%s: cannot write", path.string().c_str()));
    }
    return {};
}

}  // namespace

Result<Vector<std::uint8_t>> write_model(const anim::Model& model, Container container) {
    try {
        Result<Written> written = write_unchecked(model, container, {});
        if (!written) return written.status();
        return std::move(written->file);
    } catch (const std::bad_alloc&) {
        return Status(StatusCode::out_of_memory, "out of memory while writing glTF");
    } catch (const std::exception& exception) {
        return invalid_argument(format("writing glTF failed: %s", exception.what()));
    }
}

Status write_model_file(const anim::Model& model, const std::filesystem::path& path,
                        bool external_buffer) {
    try {
        const bool glb = path.extension() == ".glb";
        const std::filesystem::path bin_path =
            std::filesystem::path(path).replace_extension(".bin");
        const std::string uri =
            !glb && external_buffer ? bin_path.filename().string() : std::string();
        Result<Written> written =
            write_unchecked(model, glb ? Container::glb : Container::gltf_embedded, uri);
        if (!written) return written.status();
        if (!uri.empty())
            LATTICESKIN_RETURN_IF_ERROR(write_bytes(bin_path, written->external_buffer));
        return write_bytes(path, written->file);
    } catch (const std::exception& exception) {
        return io_error(format("%s: writing failed: %s", path.string().c_str(), exception.what()));
    }
}

}  // namespace latticeskin::gltf
