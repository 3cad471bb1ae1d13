#include "latticeskin/demo/scene.h"
#include "latticeskin/offline/character_builder.h"

#include <algorithm>
#include <cstdlib>

#include "latticeskin/character/bake.h"
#include "latticeskin/character/character.h"
#include "latticeskin/demo/character_scene.h"
#include "latticeskin/gltf/import.h"
#include "latticeskin/procedural/builtin.h"

namespace latticeskin::demo {

namespace {

// The clip `name` names: a clip's name first, else a decimal index.
Result<std::uint32_t> find_animation(const anim::Model& model, const std::string& name) {
    if (const std::optional<std::uint32_t> clip = model.find_clip(name)) return *clip;
    char* end = nullptr;
    const unsigned long index = std::strtoul(name.c_str(), &end, 10);
    if (!name.empty() && *end == '\0' && index < model.clips.size())
        return static_cast<std::uint32_t>(index);
    std::string names;
    for (std::size_t c = 0; c < model.clips.size(); ++c) {
        names += format("%s%zu '%s'", names.empty() ? "" : ", ", c, model.clips[c].name.c_str());
    }
    return invalid_argument(format("--anim '%s': no such animation (the model's animations: %s)",
                                   name.c_str(), names.empty() ? "none" : names.c_str()));
}

}  // namespace

const char* to_string(SceneController controller) {
    switch (controller) {
        case SceneController::skeleton: return "skeleton";
        case SceneController::jiggle: return "jiggle";
        case SceneController::fem: return "fem";
        case SceneController::rbf_bend: return "rbf-bend";
    }
    return "?";
}

std::optional<SceneController> parse_controller(std::string_view name) {
    if (name == "rbf-bend") return SceneController::rbf_bend;
    if (name == "jiggle") return SceneController::jiggle;
    if (name == "fem") return SceneController::fem;
    return std::nullopt;
}

Result<std::unique_ptr<Scene>> create_scene(gl::Renderer& renderer, const SceneOptions& options) {
    if (options.controller == SceneController::rbf_bend) {
        if (options.model || options.animation ||
            options.builtin != procedural::BuiltinModel::default_asset) {
            return invalid_argument(
                "--controller rbf-bend renders its own cube and bookcase: no MODEL, --builtin or "
                "--anim");
        }
        return create_bend_scene(renderer);
    }
    std::string name;
    std::shared_ptr<const character::CharacterAsset> asset;
    std::uint32_t clip = 0;
    if (options.model && character::is_bake_file(*options.model)) {
        // A bake holds the model and its set-up: nothing to import or build.
        Result<character::CharacterAsset> loaded = character::load_bake_file(*options.model);
        if (!loaded) return loaded.status();
        asset = std::make_shared<const character::CharacterAsset>(std::move(loaded).value());
        name = options.model->filename().string();
        if (options.animation) {
            Result<std::uint32_t> found = find_animation(asset->model(), *options.animation);
            if (!found) return found.status();
            clip = *found;
        }
    } else {
        Result<anim::Model> model = Status(StatusCode::invalid_argument, "no model");
        if (options.model) {
            gltf::ImportOptions import;
            import.log = options.log;
            model = gltf::import_file(*options.model, import);
            name = options.model->filename().string();
        } else {
            model = procedural::build_builtin_model(options.builtin);
            name = options.builtin == procedural::BuiltinModel::bending_tube
                       ? "bending tube (built in)"
                       : "body (the built-in default asset)";
        }
        if (!model) return model.status();
        if (options.animation) {
            Result<std::uint32_t> found = find_animation(*model, *options.animation);
            if (!found) return found.status();
            clip = *found;
        }
        Result<character::CharacterAsset> built = offline::build_character(
            std::make_shared<const anim::Model>(std::move(model).value()), {}, options.log);
        if (!built) {
            Status status = built.status();
            return status.with_context(name + ": character set-up: ");
        }
        asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    }
    Result<std::unique_ptr<CharacterScene>> scene =
        CharacterScene::create(renderer, std::move(asset), name, options.log);
    if (!scene) return scene.status();
    if (options.controller == SceneController::jiggle)
        LATTICESKIN_RETURN_IF_ERROR((*scene)->add_jiggle());
    if (options.controller == SceneController::fem)
        LATTICESKIN_RETURN_IF_ERROR((*scene)->add_fem());
    LATTICESKIN_RETURN_IF_ERROR((*scene)->select_animation(clip));
    LATTICESKIN_RETURN_IF_ERROR((*scene)->update(0.0, 0.0));
    return std::unique_ptr<Scene>(std::move(scene).value());
}

Result<lattice::AabbF> animation_bounds(Scene& scene, std::uint32_t samples) {
    samples = std::max(samples, 1u);
    const double step = scene.duration() / samples;
    lattice::AabbF bounds;
    for (std::uint32_t s = 0; s < samples; ++s) {
        LATTICESKIN_RETURN_IF_ERROR(scene.update(s * step, s == 0 ? 0.0 : step));
        const lattice::AabbF b = scene.bounds();
        if (b.empty()) continue;
        bounds.extend(b.min);
        bounds.extend(b.max);
    }
    scene.reset();
    if (bounds.empty()) return invalid_data("the scene draws nothing: its bounds are empty");
    return bounds;
}

}  // namespace latticeskin::demo
