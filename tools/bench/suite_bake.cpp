// Suite "bake": what a self-contained bake saves at load time, per model (the default asset,
// the implicit body of procedural/body.h, under "body"; the walker of procedural/creature.h; and
// the shared CesiumMan and Fox when ../shared exists), measured in this process:
//   import_ms      glTF import of the source file (the models built in code: the build)
//   build_ms       the character set-up, offline::build_character, default options
//   load_ms        character::load_bake of the bake's bytes in memory (the model included)
//   load_speedup   (import_ms + build_ms) / load_ms: what a game gains by loading the bake
//   bake_bytes     the bake's size; source_bytes the glTF file's (0 for a model built in code)
//   save_ms        offline::save_bake (for completeness; offline)
// Medians: 3 builds (each takes seconds), 9 imports, 15 saves and loads.
#include <filesystem>
#include <memory>
#include <optional>

#include "bench.h"
#include "latticeskin/character/bake.h"
#include "latticeskin/gltf/import.h"
#include "latticeskin/offline/bake_writer.h"
#include "latticeskin/offline/character_builder.h"
#include "latticeskin/procedural/body.h"
#include "latticeskin/procedural/creature.h"

namespace latticeskin::bench {

namespace {

// `source`: a glTF file, or none to measure `build` (a model built in code).
void measure(const std::optional<std::filesystem::path>& source, Result<anim::Model> (*build)(),
             Json& out) {
    std::optional<anim::Model> model;
    Status failure;
    const double import_s = median_seconds(9, [&] {
        Result<anim::Model> made = source ? gltf::import_file(*source) : build();
        if (made) {
            model = std::move(made).value();
        } else {
            failure = made.status();
        }
    });
    if (!model) {
        out["skipped"] = failure.message();
        return;
    }
    const auto shared = std::make_shared<const anim::Model>(std::move(*model));
    std::optional<character::CharacterAsset> asset;
    const double build_s = median_seconds(3, [&] {
        Result<character::CharacterAsset> built = offline::build_character(shared);
        if (built) {
            asset.emplace(std::move(built).value());
        } else {
            failure = built.status();
        }
    });
    if (!asset) {
        out["skipped"] = failure.message();
        return;
    }
    latticeskin::Vector<std::uint8_t> bytes;
    const double save_s = median_seconds(15, [&] { bytes = offline::save_bake(*asset); });
    bool loaded = true;
    const double load_s = median_seconds(15, [&] {
        Result<character::CharacterAsset> back = character::load_bake(bytes, "bench.bake");
        loaded = loaded && back.ok();
        do_not_optimize(back);
    });
    if (!loaded) {
        out["skipped"] = "the bake does not load";
        return;
    }
    std::error_code error;
    out["source_bytes"] = source ? std::filesystem::file_size(*source, error) : 0;
    out["bake_bytes"] = bytes.size();
    out["import_ms"] = 1e3 * import_s;
    out["build_ms"] = 1e3 * build_s;
    out["save_ms"] = 1e3 * save_s;
    out["load_ms"] = 1e3 * load_s;
    out["load_speedup"] = (import_s + build_s) / load_s;
}

}  // namespace

void run_bake_suite(Json& out) {
    Json body = Json::object();
    measure(
        std::nullopt, [] { return procedural::build_implicit_body(procedural::default_body()); },
        body);
    out["body"] = std::move(body);
    Json walker = Json::object();
    measure(
        std::nullopt, [] { return procedural::build_creature(procedural::walker()); }, walker);
    out["walker"] = std::move(walker);
    const std::optional<std::filesystem::path> shared = shared_dir();
    if (!shared) {
        out["shared_models"] = Json{{"skipped", "../shared not found"}};
        return;
    }
    for (const char* name : {"CesiumMan", "Fox"}) {
        Json model = Json::object();
        measure(*shared / "assets/gltf" / name / "glTF-Binary" / (std::string(name) + ".glb"),
                nullptr, model);
        out[name] = std::move(model);
    }
}

}  // namespace latticeskin::bench
