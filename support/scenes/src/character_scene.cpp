#include "latticeskin/demo/character_scene.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "latticeskin/control/mass_spring.h"
#include "latticeskin/gltf/image_decode.h"
#include "latticeskin/offline/fem_body_builder.h"

namespace latticeskin::demo {

namespace {

constexpr control::MassSpringPreset kJigglePreset = control::MassSpringPreset::soft;

}  // namespace

std::optional<character::RefinementLod::Mode> parse_refinement_mode(std::string_view name) {
    using Mode = character::RefinementLod::Mode;
    if (name == "off") return Mode::off;
    if (name == "pixels") return Mode::pixels;
    if (name == "fraction") return Mode::fraction;
    return std::nullopt;
}

const char* to_string(character::RefinementLod::Mode mode) {
    switch (mode) {
        case character::RefinementLod::Mode::off: return "off";
        case character::RefinementLod::Mode::pixels: return "pixels";
        case character::RefinementLod::Mode::fraction: return "fraction";
    }
    return "?";
}

CharacterScene::CharacterScene(character::CharacterInstance instance, std::string name)
    : asset_(instance.shared_asset()), name_(std::move(name)), instance_(std::move(instance)) {}

CharacterScene::~CharacterScene() = default;

Result<std::unique_ptr<CharacterScene>> CharacterScene::create(
    gl::Renderer& renderer, std::shared_ptr<const character::CharacterAsset> asset,
    std::string name, const LogSink& log) {
    Result<character::CharacterInstance> instance =
        character::CharacterInstance::create(std::move(asset));
    if (!instance) return instance.status();
    std::unique_ptr<CharacterScene> scene(
        new CharacterScene(std::move(instance).value(), std::move(name)));
    const character::CharacterAsset& a = *scene->asset_;
    const anim::Model& model = a.model();

    // Base colour and emissive textures, decoded once per image that a drawn material uses:
    // the scene's texture of a model texture, or -1.
    Vector<std::int32_t> texture_of_image(model.images.size(), -1);
    const auto texture_of = [&](std::int32_t model_texture) -> std::int32_t {
        if (model_texture < 0) return -1;
        const std::int32_t image = model.textures[static_cast<std::size_t>(model_texture)].image;
        if (image < 0) return -1;
        std::int32_t& texture = texture_of_image[static_cast<std::size_t>(image)];
        if (texture == -1) {
            texture = -2;  // tried
            Result<gltf::DecodedImage> decoded =
                gltf::decode_image(model.images[static_cast<std::size_t>(image)]);
            Result<gl::Texture2D> uploaded =
                decoded ? renderer.create_texture(static_cast<int>(decoded->width),
                                                  static_cast<int>(decoded->height), decoded->rgba)
                        : Result<gl::Texture2D>(decoded.status());
            if (uploaded) {
                texture = static_cast<std::int32_t>(scene->textures_.size());
                scene->textures_.push_back(std::move(uploaded).value());
            } else {
                log.warn(format("images[%d]: drawn without its texture: %s", image,
                                uploaded.status().message().c_str()));
            }
        }
        return texture >= 0 ? texture : -1;
    };
    const auto material_of = [&](const anim::Primitive& primitive) {
        SurfaceMaterial material;
        if (primitive.material < 0) return material;
        const anim::Material& m = model.materials[static_cast<std::size_t>(primitive.material)];
        material.base_color = m.base_color_factor;
        material.emissive = m.emissive_factor;
        material.alpha_mode = m.alpha_mode == anim::AlphaMode::mask    ? gl::AlphaMode::mask
                              : m.alpha_mode == anim::AlphaMode::blend ? gl::AlphaMode::blend
                                                                       : gl::AlphaMode::opaque;
        material.alpha_cutoff = m.alpha_cutoff;
        material.double_sided = m.double_sided;
        material.texture = texture_of(m.base_color_texture);
        material.texcoord = m.base_color_texture >= 0 ? m.base_color_texcoord : 0;
        material.emissive_texture = texture_of(m.emissive_texture);
        material.emissive_texcoord = m.emissive_texture >= 0 ? m.emissive_texcoord : 0;
        return material;
    };

    Result<gl::CharacterBuffers> buffers = gl::CharacterBuffers::create(renderer, scene->instance_);
    if (!buffers) return buffers.status();
    scene->buffers_.emplace(std::move(buffers).value());
    for (const gl::CharacterPrimitive& p : scene->buffers_->primitives()) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[p.mesh_instance].mesh];
        const anim::Primitive& primitive = mesh.primitives[p.primitive];
        SurfaceMaterial material = material_of(primitive);
        const gl::MeshLayout& layout = p.mesh->layout();
        const std::string where = format("meshes[%u].primitives[%u]",
                                         model.mesh_instances[p.mesh_instance].mesh, p.primitive);
        for (std::uint32_t* texcoord : {&material.texcoord, &material.emissive_texcoord}) {
            if (*texcoord == 1 && !layout.uv1) {
                log.warn(where +
                         ": its material reads TEXCOORD_1, which it lacks; TEXCOORD_0 is drawn");
                *texcoord = 0;
            }
        }
        scene->materials_.push_back(material);
    }
    scene->blended_.reserve(scene->materials_.size());
    if (!model.clips.empty()) LATTICESKIN_RETURN_IF_ERROR(scene->select_animation(0));
    LATTICESKIN_RETURN_IF_ERROR(scene->update(0.0, 0.0));
    return scene;
}

Status CharacterScene::set_refinement(character::RefinementLod::Mode mode, double pixels) {
    if (!(pixels > 0.0) || !std::isfinite(pixels))
        return invalid_argument(format("refinement: %g pixels is not positive", pixels));
    if (!asset_->options().refinement) return {};  // built without: it stays off
    character::RefinementLod lod = instance_.refinement_lod();
    lod.mode = mode;
    lod.threshold = mode == character::RefinementLod::Mode::pixels
                        ? pixels
                        : asset_->options().refine.threshold;
    return instance_.set_refinement_lod(lod);
}

Status CharacterScene::set_view(const gl::Camera& camera, const glm::vec2& viewport) {
    const lattice::AabbF bounds = instance_.bounds();
    const glm::vec3 centre = bounds.empty() ? glm::vec3(0.0f) : 0.5f * (bounds.min + bounds.max);
    return instance_.set_pixels_per_unit(
        character::pixels_per_unit(camera.projection * camera.view, viewport, centre));
}

Status CharacterScene::add_jiggle() {
    for (std::uint32_t sl = 0; sl < asset_->skeleton_lattices().size(); ++sl) {
        const lattice::Lattice& lattice = asset_->skeleton_lattices()[sl].lattice;
        const lattice::LatticeDims& dims = lattice.dims();
        // Control points no drawn vertex depends on are pinned to the skeleton's: they carry no
        // surface, and far from the mesh the skeletal fit may swing them widely, which would
        // only drag their neighbours through the springs.
        Vector<std::uint8_t> used(dims.point_count(), 0);
        for (const character::LatticePrimitive& lp : asset_->primitives()) {
            if (lp.skeleton_lattice != sl) continue;
            for (const lattice::Embedding& e : lp.embeddings) {
                if (!e.inside()) continue;
                const glm::uvec3 c = dims.cell_coords(e.cell);
                for (std::uint32_t k = 0; k < 4; ++k)
                    for (std::uint32_t j = 0; j < 4; ++j)
                        for (std::uint32_t i = 0; i < 4; ++i)
                            used[dims.block_point(c, i, j, k)] = 1;
            }
        }
        Vector<std::uint32_t> pinned;
        for (std::uint32_t p = 0; p < used.size(); ++p)
            if (used[p] == 0) pinned.push_back(p);
        Result<control::SpringNetwork> network = control::SpringNetwork::create(
            lattice, control::mass_spring_preset(kJigglePreset), pinned);
        if (!network) return network.status();
        LATTICESKIN_RETURN_IF_ERROR(
            instance_.controllers(sl)->push(std::make_unique<control::MassSpringController>(
                std::make_shared<const control::SpringNetwork>(std::move(network).value()))));
    }
    jiggle_ = true;
    return {};
}

Status CharacterScene::add_fem() {
    for (std::uint32_t sl = 0; sl < asset_->skeleton_lattices().size(); ++sl) {
        Result<control::FemBody> body = offline::build_character_fem_body(*asset_, sl);
        if (!body) return body.status();
        fem_ += format("%s%zu nodes, %zu tetrahedra", fem_.empty() ? "" : "; ", body->node_count(),
                       body->tetrahedron_count());
        LATTICESKIN_RETURN_IF_ERROR(
            instance_.controllers(sl)->push(std::make_unique<control::FemController>(
                std::make_shared<const control::FemBody>(std::move(body).value()))));
    }
    return {};
}

std::string CharacterScene::description() const {
    std::uint32_t lattice_vertices = 0, lattice_draws = 0;
    for (const gl::CharacterPrimitive& p : buffers_->primitives()) {
        if (p.lattice_primitive < 0) continue;
        ++lattice_draws;
        lattice_vertices += static_cast<std::uint32_t>(
            asset_->primitives()[static_cast<std::size_t>(p.lattice_primitive)].embeddings.size());
    }
    std::string lattices;
    for (const character::SkeletonLattice& skeleton_lattice : asset_->skeleton_lattices()) {
        const lattice::LatticeDims& d = skeleton_lattice.lattice.dims();
        lattices += format("%s%ux%ux%u", lattices.empty() ? "" : ", ", d.nx, d.ny, d.nz);
    }
    const std::string lattice_part =
        lattices.empty() ? std::string("no lattice")
                         : "lattice(s) " + lattices +
                               (jiggle_ ? "; skeleton + mass-spring jiggle" : "; skeleton") +
                               (fem_.empty() ? "" : " + FEM (" + fem_ + ")");
    return format(
        "%s: %u skinned primitive(s) on the lattice path (%u vertices, %.1f%% on the lattice), "
        "%zu rigid; %s",
        name_.c_str(), lattice_draws, lattice_vertices, 100.0 * asset_->lattice_vertex_fraction(),
        buffers_->primitives().size() - lattice_draws, lattice_part.c_str());
}

std::uint32_t CharacterScene::animation_count() const {
    return std::max<std::uint32_t>(1, static_cast<std::uint32_t>(asset_->model().clips.size()));
}

std::string CharacterScene::animation_name(std::uint32_t animation) const {
    const Vector<anim::AnimationClip>& clips = asset_->model().clips;
    if (animation >= clips.size()) return "rest pose";
    return clips[animation].name.empty() ? format("animation %u", animation)
                                         : std::string(clips[animation].name);
}

Status CharacterScene::select_animation(std::uint32_t animation) {
    if (asset_->model().clips.empty()) {
        if (animation == 0) return {};
        return invalid_argument(format("animation %u: the model has no animations", animation));
    }
    LATTICESKIN_RETURN_IF_ERROR(instance_.animation().animator().play(animation));
    clip_ = animation;
    return {};
}

double CharacterScene::duration() const {
    const Vector<anim::AnimationClip>& clips = asset_->model().clips;
    return clips.empty() ? 0.0 : clips[clip_].duration;
}

Status CharacterScene::update(double time, double dt) {
    instance_.animation().animator().set_time(static_cast<float>(time));
    instance_.animation().evaluate();
    LATTICESKIN_RETURN_IF_ERROR(instance_.update_from_matrices(static_cast<float>(dt)));
    return buffers_->update(instance_);
}

Status CharacterScene::advance(double dt) {
    LATTICESKIN_RETURN_IF_ERROR(instance_.update(static_cast<float>(dt)));
    return buffers_->update(instance_);
}

void CharacterScene::reset() {
    for (std::uint32_t sl = 0; sl < asset_->skeleton_lattices().size(); ++sl)
        instance_.controllers(sl)->reset();
}

lattice::AabbF CharacterScene::bounds() {
    return instance_.bounds();
}

SceneStats CharacterScene::stats() const {
    SceneStats stats;
    for (std::uint32_t i = 0; i < buffers_->primitives().size(); ++i) {
        const gl::CharacterPrimitive& p = buffers_->primitives()[i];
        stats.vertices += p.mesh->vertex_count();
        if (const gl::LatticeMesh* mesh = buffers_->lattice_mesh(i)) {
            stats.lattice_triangles += mesh->triangles(gl::Deformation::lattice);
            stats.blend_triangles += mesh->triangles(gl::Deformation::blend);
            stats.direct_triangles += mesh->triangles(gl::Deformation::direct);
        } else {
            stats.rigid_triangles += p.mesh->index_count() / 3;
        }
    }
    stats.draw_calls = buffers_->draw_calls();
    stats.refinement_seconds = std::chrono::duration<double>(instance_.refinement_time()).count();
    return stats;
}

Status CharacterScene::draw_primitive(gl::Renderer& renderer, std::uint32_t primitive,
                                      const gl::Camera& camera, const SceneDraw& options) {
    const gl::CharacterPrimitive& p = buffers_->primitives()[primitive];
    const SurfaceMaterial& material = materials_[primitive];
    gl::DrawOptions o;
    o.model = p.node_matrix;
    o.base_color = material.base_color;
    o.base_color_texture =
        material.texture >= 0 ? &textures_[static_cast<std::size_t>(material.texture)] : nullptr;
    o.base_color_texcoord = material.texcoord;
    o.emissive = material.emissive;
    o.emissive_texture = material.emissive_texture >= 0
                             ? &textures_[static_cast<std::size_t>(material.emissive_texture)]
                             : nullptr;
    o.emissive_texcoord = material.emissive_texcoord;
    o.alpha_mode = material.alpha_mode;
    o.alpha_cutoff = material.alpha_cutoff;
    o.cull_back_faces = !material.double_sided;
    o.light_direction = options.light_direction;
    o.wireframe = options.wireframe;
    gl::DeformerBuffers* deformer =
        p.skeleton_lattice >= 0
            ? &buffers_->deformer(static_cast<std::uint32_t>(p.skeleton_lattice))
            : nullptr;
    return renderer.draw(*p.mesh, deformer, camera, o);
}

Status CharacterScene::draw(gl::Renderer& renderer, const gl::Camera& camera,
                            const SceneDraw& options) {
    // Opaque and masked primitives first; then the blended ones, farthest (rest-bounds centre
    // under this frame's node matrix) first.
    const anim::Model& model = asset_->model();
    const glm::vec3 eye = glm::vec3(glm::inverse(camera.view)[3]);
    blended_.clear();
    for (std::uint32_t i = 0; i < buffers_->primitives().size(); ++i) {
        if (materials_[i].alpha_mode != gl::AlphaMode::blend) {
            LATTICESKIN_RETURN_IF_ERROR(draw_primitive(renderer, i, camera, options));
            continue;
        }
        const gl::CharacterPrimitive& p = buffers_->primitives()[i];
        const anim::Primitive& primitive =
            model.meshes[model.mesh_instances[p.mesh_instance].mesh].primitives[p.primitive];
        const glm::vec3 centre = glm::vec3(
            p.node_matrix * glm::vec4(0.5f * (primitive.bounds_min + primitive.bounds_max), 1.0f));
        blended_.emplace_back(glm::length(centre - eye), i);
    }
    std::sort(blended_.begin(), blended_.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [distance, i] : blended_)
        LATTICESKIN_RETURN_IF_ERROR(draw_primitive(renderer, i, camera, options));
    if (options.cage) {
        for (std::uint32_t sl = 0; sl < asset_->skeleton_lattices().size(); ++sl) {
            LATTICESKIN_RETURN_IF_ERROR(
                renderer.draw_cage(buffers_->deformer(sl), camera, glm::mat4(1.0f),
                                   glm::vec4(0.1005f, 0.6038f, 1.0f, 1.0f)));
        }
    }
    return {};
}

}  // namespace latticeskin::demo
