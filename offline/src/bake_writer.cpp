// Writing bakes (format: latticeskin/character/bake.h), and load_or_build. Every field is
// written in the order the runtime's reader (runtime/character/src/bake.cpp) reads it.
#include "latticeskin/offline/bake_writer.h"
#include "latticeskin/common/memory.h"

#include <system_error>

#include "bake_format.h"
#include "latticeskin/character/bake.h"
#include "latticeskin/common/binary_file.h"
#include "latticeskin/lattice/lattice_file.h"
#include "latticeskin/offline/character_builder.h"

namespace latticeskin::offline {

using character::CharacterAsset;
using character::CharacterOptions;
using character::LatticeFitOptions;
using character::LatticePrimitive;
using character::SkeletonLattice;
using character::bake_format::as_scalars;

namespace {

template <class T>
void write_array(ByteWriter& out, std::span<const T> values) {
    out.u32(static_cast<std::uint32_t>(values.size()));
    out.scalars(as_scalars(values));
}
template <class T>
void write_array(ByteWriter& out, const Vector<T>& values) {
    write_array(out, std::span<const T>(values));
}
void write_i32(ByteWriter& out, std::int32_t value) {
    out.u32(static_cast<std::uint32_t>(value));
}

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

void write_primitive(ByteWriter& out, const anim::Primitive& p) {
    out.u8(static_cast<std::uint8_t>(p.topology));
    write_i32(out, p.material);
    out.scalars(std::span<const float>(&p.bounds_min.x, 3));
    out.scalars(std::span<const float>(&p.bounds_max.x, 3));
    write_array(out, p.positions);
    write_array(out, p.normals);
    write_array(out, p.tangents);
    write_array(out, p.uv0);
    write_array(out, p.uv1);
    write_array(out, p.colors);
    write_array(out, p.indices);
    out.u32(static_cast<std::uint32_t>(p.morph_targets.size()));
    for (const anim::MorphTarget& target : p.morph_targets) {
        write_array(out, target.positions);
        write_array(out, target.normals);
    }
    out.u32(p.influences.per_vertex);
    write_array(out, p.influences.joints);
    write_array(out, p.influences.weights);
}

void write_model(ByteWriter& out, const anim::Model& model) {
    const anim::Skeleton& skeleton = model.skeleton;
    out.u32(static_cast<std::uint32_t>(skeleton.names.size()));
    for (const String& name : skeleton.names)
        out.string(name);
    write_array(out, skeleton.parents);
    Vector<float> rest;
    for (const anim::Transform& t : skeleton.rest) {
        rest.insert(rest.end(),
                    {t.translation.x, t.translation.y, t.translation.z, t.rotation.x, t.rotation.y,
                     t.rotation.z, t.rotation.w, t.scale.x, t.scale.y, t.scale.z});
    }
    write_array(out, rest);
    write_array(out, skeleton.source_nodes);
    write_array(out, skeleton.joint_of_node);

    out.u32(static_cast<std::uint32_t>(model.meshes.size()));
    for (const anim::Mesh& mesh : model.meshes) {
        out.string(mesh.name);
        write_array(out, mesh.default_weights);
        out.u32(static_cast<std::uint32_t>(mesh.primitives.size()));
        for (const anim::Primitive& primitive : mesh.primitives)
            write_primitive(out, primitive);
    }
    out.u32(static_cast<std::uint32_t>(model.skins.size()));
    for (const anim::Skin& skin : model.skins) {
        out.string(skin.name);
        write_array(out, skin.joints);
        write_array(out, skin.inverse_bind_matrices);
        write_i32(out, skin.skeleton_root);
    }
    out.u32(static_cast<std::uint32_t>(model.clips.size()));
    for (const anim::AnimationClip& clip : model.clips) {
        out.string(clip.name);
        out.f32(clip.duration);
        out.u32(static_cast<std::uint32_t>(clip.tracks.size()));
        for (const anim::Track& track : clip.tracks) {
            out.u8(static_cast<std::uint8_t>(track.path));
            out.u8(static_cast<std::uint8_t>(track.interpolation));
            out.u32(track.target);
            out.u32(track.width);
            out.u32(track.key_count);
            out.u32(track.first_time);
            out.u32(track.first_value);
        }
        write_array(out, clip.times);
        write_array(out, clip.values);
        out.u32(static_cast<std::uint32_t>(clip.markers.size()));
        for (const anim::Marker& marker : clip.markers) {
            out.f32(marker.time);
            out.string(marker.name);
        }
    }
    out.u32(static_cast<std::uint32_t>(model.mesh_instances.size()));
    for (const anim::MeshInstance& instance : model.mesh_instances) {
        out.u32(instance.joint);
        out.u32(instance.mesh);
        write_i32(out, instance.skin);
        out.u32(instance.first_morph_weight);
    }
    write_array(out, model.rest_morph_weights);
    out.u32(static_cast<std::uint32_t>(model.materials.size()));
    for (const anim::Material& material : model.materials) {
        out.string(material.name);
        out.scalars(std::span<const float>(&material.base_color_factor.x, 4));
        write_i32(out, material.base_color_texture);
        out.u32(material.base_color_texcoord);
        out.scalars(std::span<const float>(&material.emissive_factor.x, 3));
        write_i32(out, material.emissive_texture);
        out.u32(material.emissive_texcoord);
        out.u8(static_cast<std::uint8_t>(material.alpha_mode));
        out.f32(material.alpha_cutoff);
        out.u8(material.double_sided ? 1 : 0);
    }
    out.u32(static_cast<std::uint32_t>(model.textures.size()));
    for (const anim::Texture& texture : model.textures) {
        write_i32(out, texture.image);
        const std::uint16_t fields[4] = {
            std::uint16_t(texture.wrap_s), std::uint16_t(texture.wrap_t),
            std::uint16_t(texture.mag_filter), std::uint16_t(texture.min_filter)};
        out.scalars(std::span<const std::uint16_t>(fields));
    }
    out.u32(static_cast<std::uint32_t>(model.images.size()));
    for (const anim::Image& image : model.images) {
        out.string(image.name);
        out.string(image.mime_type);
        out.string(image.uri);
        out.u32(image.width);
        out.u32(image.height);
        out.u32(image.channels);
        write_array(out, image.encoded);
    }
    out.u32(static_cast<std::uint32_t>(model.scenes.size()));
    for (const anim::Scene& scene : model.scenes) {
        out.string(scene.name);
        write_array(out, scene.roots);
    }
    write_i32(out, model.default_scene);
}

void write_primitive_data(ByteWriter& out, const LatticePrimitive& lp) {
    out.u32(lp.mesh);
    out.u32(lp.primitive);
    out.u32(lp.skin);
    Vector<std::uint32_t> cells;
    Vector<glm::vec3> stu;
    for (const lattice::Embedding& e : lp.embeddings) {
        cells.push_back(e.cell);
        stu.push_back(e.stu);
    }
    write_array(out, cells);
    write_array(out, stu);
    write_array(out, lp.direct_weight);

    const refine::RefineMesh& mesh = lp.refine_mesh;
    write_array(out, mesh.welded_ids());
    Vector<std::uint32_t> neighbours, centroid_cells;
    Vector<std::uint8_t> neighbour_edges, states;
    Vector<glm::vec3> centroid_stu;
    for (const refine::RootTriangle& root : mesh.roots()) {
        neighbours.insert(neighbours.end(), root.neighbours.begin(), root.neighbours.end());
        neighbour_edges.insert(neighbour_edges.end(), root.neighbour_edges.begin(),
                               root.neighbour_edges.end());
        states.push_back(static_cast<std::uint8_t>(root.state));
        centroid_cells.push_back(root.centroid.cell);
        centroid_stu.push_back(root.centroid.stu);
    }
    write_array(out, neighbours);
    write_array(out, neighbour_edges);
    write_array(out, states);
    write_array(out, centroid_cells);
    write_array(out, centroid_stu);
    out.u32(mesh.stats().boundary_edges);
    out.u32(mesh.stats().non_manifold_edges);
    out.u32(lp.refine_peaks.triangles);
    out.u32(lp.refine_peaks.splits);
    out.u32(lp.refine_peaks.touched_roots);
    out.u32(lp.refine_peaks.vertices);
}

Vector<std::uint8_t> model_bytes(const anim::Model& model) {
    ByteWriter out;
    write_model(out, model);
    return out.take();
}

}  // namespace

Vector<std::uint8_t> save_bake(const CharacterAsset& asset) {
    ByteWriter out;
    write_options(out, asset.options(), asset.lattice_given());
    write_model(out, asset.model());
    out.u32(static_cast<std::uint32_t>(asset.skeleton_lattices().size()));
    for (const SkeletonLattice& sl : asset.skeleton_lattices()) {
        write_array(out, sl.skins);
        out.f64(sl.diagonal);
        write_array(out, lattice::save_lattice(sl.lattice));
        out.u32(sl.weights.bones_per_point);
        out.u32(sl.weights.joint_count);
        write_array(out, sl.weights.joints);
        write_array(out, sl.weights.coefficients);
    }
    out.u32(static_cast<std::uint32_t>(asset.primitives().size()));
    for (const LatticePrimitive& lp : asset.primitives())
        write_primitive_data(out, lp);
    return frame_file(character::bake_file_magic, character::bake_file_version, out.data());
}

Status save_bake_file(const CharacterAsset& asset, const std::filesystem::path& path) {
    return write_file(path, save_bake(asset));
}

Result<CharacterAsset> load_or_build(std::shared_ptr<const anim::Model> model,
                                     const CharacterOptions& options,
                                     const std::filesystem::path& bake, BakeWrite write,
                                     const LogSink& log) {
    if (!model) return invalid_argument("load_or_build: no model");
    std::error_code error;
    if (std::filesystem::exists(bake, error)) {
        Result<CharacterAsset> loaded = character::load_bake_file(bake);
        const char* stale = nullptr;
        if (!loaded) {
            stale = "";
        } else if (model_bytes(loaded->model()) != model_bytes(*model)) {
            stale = "made from another model";
        } else if (loaded->lattice_given()) {
            stale = "made with a lattice file";
        } else if (!same_options(loaded->options(), options)) {
            stale = "made with other options";
        }
        if (stale == nullptr) return loaded;
        log.warn(loaded ? format("%s: %s; rebuilding", bake.string().c_str(), stale)
                        : loaded.status().message() + "; rebuilding");
    }
    Result<CharacterAsset> built = build_character(std::move(model), options, log);
    if (built && write == BakeWrite::when_rebuilt) {
        if (Status status = save_bake_file(*built, bake); !status.ok()) {
            log.warn(status.message() + "; the asset was built but its bake not written");
        } else {
            log(LogLevel::info, format("%s: written", bake.string().c_str()));
        }
    }
    return built;
}

}  // namespace latticeskin::offline
