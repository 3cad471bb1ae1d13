// Bake files: a round trip gives the same character (model included, refined output included)
// without the model beside it, every way a bake can be wrong is refused with its own message,
// and load_or_build uses, rebuilds and (when asked) rewrites bakes.
#include <doctest/doctest.h>

#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include <latticeskin/character/bake.h>
#include <latticeskin/common/binary_file.h>
#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>

#include "require_ok.h"

using namespace latticeskin;

namespace {

std::shared_ptr<const anim::Model> walker_model() {
    Result<anim::Model> model = procedural::build_creature(procedural::walker());
    REQUIRE(model.ok());
    return std::make_shared<const anim::Model>(std::move(model).value());
}

character::CharacterOptions small_options() {
    character::CharacterOptions options;
    options.lattice.resolution = lattice::LatticeDims{6, 9, 5};  // coarse: some vertices go direct
    return options;
}

std::shared_ptr<const character::CharacterAsset> shared(Result<character::CharacterAsset> asset) {
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

latticeskin::Vector<glm::vec3> deformed(
    const std::shared_ptr<const character::CharacterAsset>& asset, float time) {
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0, anim::WrapMode::loop, 1.0f, time).ok());
    REQUIRE(instance.evaluate().ok());
    latticeskin::Vector<glm::vec3> positions(asset->model().meshes[0].primitives[0].vertex_count());
    latticeskin::Vector<glm::vec3> normals(positions.size());
    REQUIRE(instance.deform(0, 0, positions, normals).ok());
    positions.insert(positions.end(), normals.begin(), normals.end());
    return positions;
}

// `bytes` with payload byte `at` set to `value` and the framing (size, checksum) made right, so
// that the loader reaches the checks behind the checksum.
latticeskin::Vector<std::uint8_t> resealed(const latticeskin::Vector<std::uint8_t>& bytes,
                                           std::size_t at, std::uint8_t value) {
    latticeskin::Vector<std::uint8_t> payload(bytes.begin() + file_header_size, bytes.end());
    payload.at(at) = value;
    FileMagic magic;
    std::copy(bytes.begin(), bytes.begin() + 8, magic.begin());
    return frame_file(magic, character::bake_file_version, payload);
}

struct Warnings {
    latticeskin::Vector<std::string> messages;
    LogSink sink() {
        return {[](void* user, LogLevel level, std::string_view message) {
                    if (level == LogLevel::warning)
                        static_cast<Warnings*>(user)->messages.emplace_back(message);
                },
                this};
    }
};

std::filesystem::path fresh_folder(const char* name) {
    // Per process: test programs of other build trees may run at the same time.
    std::string unique = name;
    unique += '-';
    unique += std::to_string(::getpid());
    const std::filesystem::path folder = std::filesystem::temp_directory_path() / unique;
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder);
    return folder;
}

}  // namespace

TEST_CASE("bake: a loaded bake is the character that was saved, model included, bit for bit") {
    // A material with every field away from its default, and a clip marker: both must survive.
    Result<anim::Model> made = procedural::build_creature(procedural::walker());
    REQUIRE(made.ok());
    anim::Material material;
    material.name = "skin";
    material.base_color_factor = {0.8f, 0.5f, 0.4f, 0.6f};
    material.emissive_factor = {0.1f, 0.2f, 0.3f};
    material.alpha_mode = anim::AlphaMode::blend;
    material.alpha_cutoff = 0.25f;
    material.double_sided = true;
    made->materials.push_back(material);
    made->clips[0].add_marker(0.5f * made->clips[0].duration, "step");
    const auto model = std::make_shared<const anim::Model>(std::move(made).value());
    const auto built = shared(offline::build_character(model, small_options()));
    const latticeskin::Vector<std::uint8_t> bytes = offline::save_bake(*built);
    const auto loaded = shared(character::load_bake(bytes, "walker.bake"));
    CHECK(offline::save_bake(*loaded) == bytes);
    CHECK(loaded->shared_model() != model);  // its own model, read from the bake

    const anim::Model& a = *model;
    const anim::Model& b = loaded->model();
    CHECK(b.skeleton.names == a.skeleton.names);
    CHECK(b.skeleton.parents == a.skeleton.parents);
    REQUIRE(b.meshes.size() == a.meshes.size());
    CHECK(b.meshes[0].primitives[0].positions == a.meshes[0].primitives[0].positions);
    CHECK(b.meshes[0].primitives[0].influences.weights ==
          a.meshes[0].primitives[0].influences.weights);
    REQUIRE(b.clips.size() == a.clips.size());
    CHECK(b.clips[0].name == a.clips[0].name);
    REQUIRE(b.clips[0].markers.size() == a.clips[0].markers.size());
    CHECK(b.clips[0].markers.back().name == "step");
    REQUIRE(b.materials.size() == a.materials.size());
    const anim::Material& m = b.materials.back();
    CHECK(m.base_color_factor == material.base_color_factor);
    CHECK(m.emissive_factor == material.emissive_factor);
    CHECK(m.alpha_mode == anim::AlphaMode::blend);
    CHECK(m.alpha_cutoff == 0.25f);
    CHECK(m.double_sided);
    CHECK(b.clips[0].values == a.clips[0].values);
    CHECK(b.skins[0].inverse_bind_matrices == a.skins[0].inverse_bind_matrices);

    CHECK(loaded->lattice_vertex_fraction() == built->lattice_vertex_fraction());
    CHECK(built->lattice_vertex_fraction() < 1.0);
    for (const float t : {0.0f, 0.4f, 0.9f})
        CHECK(deformed(built, t) == deformed(loaded, t));
}

TEST_CASE("bake: with refinement on, a loaded bake refines exactly as the built asset does") {
    character::CharacterOptions options = small_options();
    options.refine.threshold = 2e-4;  // fine enough that the walk refines
    const auto built = shared(offline::build_character(walker_model(), options));
    const auto loaded = shared(character::load_bake(offline::save_bake(*built), "walker.bake"));
    const refine::RefineMesh& a = built->primitives()[0].refine_mesh;
    const refine::RefineMesh& b = loaded->primitives()[0].refine_mesh;
    CHECK(b.welded_ids().size() == a.welded_ids().size());
    CHECK(b.stats().seam_edges == a.stats().seam_edges);
    CHECK(b.stats().roots_by_state == a.stats().roots_by_state);
    CHECK(b.rest_affine() == a.rest_affine());

    auto x = test::require_ok(character::CharacterInstance::create(built));
    auto y = test::require_ok(character::CharacterInstance::create(loaded));
    REQUIRE(x.animation().animator().play(0).ok());
    REQUIRE(y.animation().animator().play(0).ok());
    std::uint32_t most = 0;
    latticeskin::Vector<glm::vec3> px, nx, py, ny;
    for (int frame = 0; frame < 24; ++frame) {
        REQUIRE(x.update(0.05f).ok());
        REQUIRE(y.update(0.05f).ok());
        const refine::RefineInstance* rx = x.refinement(0);
        const refine::RefineInstance* ry = y.refinement(0);
        REQUIRE(rx != nullptr);
        REQUIRE(ry != nullptr);
        most = std::max(most, rx->triangle_count());
        REQUIRE(rx->triangle_count() == ry->triangle_count());
        REQUIRE(std::equal(rx->indices().begin(), rx->indices().end(), ry->indices().begin(),
                           ry->indices().end()));
        px.resize(rx->vertex_count()), nx.resize(px.size());
        py.resize(ry->vertex_count()), ny.resize(py.size());
        REQUIRE(x.deform_refined(0, 0, px, nx).ok());
        REQUIRE(y.deform_refined(0, 0, py, ny).ok());
        REQUIRE(px == py);
        REQUIRE(nx == ny);
    }
    CHECK(most > a.triangle_count());  // the comparison covered refined triangles
}

TEST_CASE("bake: corrupt, truncated, foreign and inconsistent bakes each get their own message") {
    const auto built = shared(offline::build_character(walker_model(), small_options()));
    const latticeskin::Vector<std::uint8_t> bytes = offline::save_bake(*built);

    latticeskin::Vector<std::uint8_t> flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;
    CHECK(
        character::load_bake(flipped, "b").status().message().starts_with("b: checksum mismatch"));

    const latticeskin::Vector<std::uint8_t> truncated(bytes.begin(), bytes.begin() + 100);
    CHECK(character::load_bake(truncated, "b").status().message() ==
          format("b: truncated: the header declares %zu payload bytes, 68 present",
                 bytes.size() - 32));

    latticeskin::Vector<std::uint8_t> version = bytes;
    version[8] = 7;
    CHECK(character::load_bake(version, "b").status().message() ==
          "b: unsupported bake file version 7 (this build reads version 4)");
    // Version 3 (one lattice per skin) is refused the same way: it is rebuilt, not misread.
    version[8] = 3;
    CHECK(character::load_bake(version, "b").status().message() ==
          "b: unsupported bake file version 3 (this build reads version 4)");

    const latticeskin::Vector<std::uint8_t> lattice_file = {
        'L', 'S', 'K', 'L', 'A', 'T', 'T', 0, 1, 0, 0, 0, 0, 0, 0, 0,
        0,   0,   0,   0,   0,   0,   0,   0, 0, 0, 0, 0, 0, 0, 0, 0};
    CHECK(character::load_bake(lattice_file, "b").status().message() ==
          "b: not a latticeskin bake file (bad magic)");

    // A payload cut short (and resealed) is truncated at the element where it stops: 2 bytes
    // into the last array before the edge counts (8 bytes) and refinement peaks (16).
    latticeskin::Vector<std::uint8_t> payload(bytes.begin() + file_header_size, bytes.end());
    payload.resize(payload.size() - 26);
    const Status short_payload =
        character::load_bake(
            frame_file(character::bake_file_magic, character::bake_file_version, payload), "b")
            .status();
    CHECK(short_payload.code() == StatusCode::invalid_data);
    CHECK(short_payload.message().starts_with(
        "b: primitive 0: centroid parameters: 2380 elements do not fit in the "));

    // The model inside is validated like an imported one. After the options (101 bytes) come
    // the joint names (a count, then each name's length and bytes) and the parents (a count,
    // then one i32 each): the root's parent -1 with its top byte cleared becomes 0x00FFFFFF.
    const anim::Model& model = built->model();
    std::size_t first_parent = 101 + 4 + 4;
    for (const latticeskin::String& name : model.skeleton.names)
        first_parent += 4 + name.size();
    CHECK(character::load_bake(resealed(bytes, first_parent + 3, 0x00), "b").status().message() ==
          "b: model: skeleton: joint 0 has parent 16777215, which does not come before it");
}

TEST_CASE("bake: out-of-range option bytes are refused, so a loaded bake saves to its own bytes") {
    const auto built = shared(offline::build_character(walker_model(), small_options()));
    const latticeskin::Vector<std::uint8_t> bytes = offline::save_bake(*built);
    // The payload starts with the options: the resolution flag first (found by a fuzzer: 38 was
    // read as true and saved back as 1).
    const std::size_t resolution_flag = 0;
    REQUIRE(character::load_bake(resealed(bytes, resolution_flag, 1), "b").ok());
    CHECK(character::load_bake(resealed(bytes, resolution_flag, 38), "b").status().message() ==
          "b: options: resolution flag: 38 is out of range");
    // Without a resolution the dims that follow must be zero.
    CHECK(character::load_bake(resealed(bytes, resolution_flag, 0), "b").status().message() ==
          "b: options: no resolution, but its dims are not zero");
    // direct_threshold: after the flag, dims (12), cell size (8), max points (4), margin (8),
    // bones per point (4), smoothness (8) and rigid prior (8); 0xFF in its top byte makes NaN.
    const std::size_t direct_threshold_top = 1 + 12 + 8 + 4 + 8 + 4 + 8 + 8 + 7;
    CHECK(
        character::load_bake(resealed(bytes, direct_threshold_top, 0xFF), "b").status().message() ==
        "b: options: character: direct_threshold must be positive and finite");
}

TEST_CASE("bake: load_or_build uses a matching bake and rebuilds, with a warning, otherwise") {
    const auto model = walker_model();
    const std::filesystem::path folder = fresh_folder("latticeskin-test-bake");
    const std::filesystem::path path = folder / "walker.bake";
    const auto built = shared(offline::build_character(model, small_options()));
    REQUIRE(offline::save_bake_file(*built, path).ok());
    const auto written = std::filesystem::last_write_time(path);

    Warnings quiet;
    Result<character::CharacterAsset> loaded = offline::load_or_build(
        model, small_options(), path, offline::BakeWrite::when_rebuilt, quiet.sink());
    REQUIRE(loaded.ok());
    CHECK(quiet.messages.empty());
    CHECK(offline::save_bake(*loaded) == offline::save_bake(*built));
    CHECK(std::filesystem::last_write_time(path) == written);  // used, not rewritten

    Warnings other_options;
    REQUIRE(offline::load_or_build(model, {}, path, offline::BakeWrite::never, other_options.sink())
                .ok());
    REQUIRE(other_options.messages.size() == 1);
    CHECK(other_options.messages[0] == path.string() + ": made with other options; rebuilding");

    Result<anim::Model> tube = procedural::build_creature(procedural::bending_tube());
    REQUIRE(tube.ok());
    const auto other_model = std::make_shared<const anim::Model>(std::move(tube).value());
    Warnings other_model_warnings;
    REQUIRE(offline::load_or_build(other_model, small_options(), path, offline::BakeWrite::never,
                                   other_model_warnings.sink())
                .ok());
    REQUIRE(other_model_warnings.messages.size() == 1);
    CHECK(other_model_warnings.messages[0] ==
          path.string() + ": made from another model; rebuilding");

    latticeskin::Vector<std::uint8_t> corrupt = offline::save_bake(*built);
    corrupt.back() ^= 1;
    REQUIRE(write_file(path, corrupt).ok());
    Warnings damaged;
    REQUIRE(offline::load_or_build(model, small_options(), path, offline::BakeWrite::never,
                                   damaged.sink())
                .ok());
    REQUIRE(damaged.messages.size() == 1);
    CHECK(damaged.messages[0].find("checksum mismatch") != std::string::npos);
    CHECK(damaged.messages[0].ends_with("; rebuilding"));
    CHECK(character::load_bake_file(path).status().message().find("checksum mismatch") !=
          std::string::npos);  // never: the file is left as it was
    std::filesystem::remove_all(folder);
}

TEST_CASE("bake: load_or_build writes the bake when asked: a missing or stale one, then uses it") {
    const auto model = walker_model();
    const std::filesystem::path folder = fresh_folder("latticeskin-test-bake-write");
    const std::filesystem::path path = folder / "walker.bake";

    Warnings first;
    Result<character::CharacterAsset> made = offline::load_or_build(
        model, small_options(), path, offline::BakeWrite::when_rebuilt, first.sink());
    REQUIRE(made.ok());
    CHECK(first.messages.empty());  // no file yet is not worth a warning
    REQUIRE(std::filesystem::exists(path));
    Result<character::CharacterAsset> from_file = character::load_bake_file(path);
    REQUIRE(from_file.ok());
    CHECK(offline::save_bake(*from_file) == offline::save_bake(*made));

    // Stale (other options): rebuilt and refreshed, so the next call loads it quietly.
    character::CharacterOptions finer = small_options();
    finer.lattice.resolution = lattice::LatticeDims{7, 10, 6};
    Warnings stale, after;
    REQUIRE(
        offline::load_or_build(model, finer, path, offline::BakeWrite::when_rebuilt, stale.sink())
            .ok());
    CHECK(stale.messages.size() == 1);
    Result<character::CharacterAsset> refreshed =
        offline::load_or_build(model, finer, path, offline::BakeWrite::when_rebuilt, after.sink());
    REQUIRE(refreshed.ok());
    CHECK(after.messages.empty());
    CHECK(refreshed->skeleton_lattices()[0].lattice.dims() == lattice::LatticeDims{7, 10, 6});

    // A folder that cannot take the file: a warning, and the built asset all the same.
    Warnings unwritable;
    const std::filesystem::path nowhere = folder / "missing-folder" / "walker.bake";
    REQUIRE(offline::load_or_build(model, small_options(), nowhere,
                                   offline::BakeWrite::when_rebuilt, unwritable.sink())
                .ok());
    REQUIRE(unwritable.messages.size() == 1);
    CHECK(unwritable.messages[0].ends_with("the asset was built but its bake not written"));
    std::filesystem::remove_all(folder);
}

TEST_CASE("bake: every option is kept, so a loaded asset refines as the saved one did") {
    character::CharacterOptions options = small_options();
    options.skeletal.rigid_prior = 3e-2;
    options.refinement = false;
    options.refine.threshold = 2e-3;
    options.refine.boundary = refine::BoundaryPolicy::resubdivide;
    options.refine.use_bounds = false;
    options.refine_budget_factor = 2.5;
    const auto model = walker_model();
    const auto built = shared(offline::build_character(model, options));
    Result<character::CharacterAsset> loaded =
        character::load_bake(offline::save_bake(*built), "b");
    REQUIRE(loaded.ok());
    const character::CharacterOptions& kept = loaded->options();
    CHECK(kept.skeletal.rigid_prior == 3e-2);
    CHECK_FALSE(kept.refinement);
    CHECK(kept.refine.threshold == 2e-3);
    CHECK(kept.refine.boundary == refine::BoundaryPolicy::resubdivide);
    CHECK_FALSE(kept.refine.use_bounds);
    CHECK(kept.refine_budget_factor == 2.5);
    CHECK(kept.lattice.resolution == lattice::LatticeDims{6, 9, 5});
    const auto instance = test::require_ok(character::CharacterInstance::create(
        std::make_shared<const character::CharacterAsset>(std::move(loaded).value())));
    CHECK(instance.refinement(0) == nullptr);

    // load_or_build compares the refinement options too.
    const std::filesystem::path folder = fresh_folder("latticeskin-test-bake-options");
    const std::filesystem::path path = folder / "walker.bake";
    REQUIRE(offline::save_bake_file(*built, path).ok());
    Warnings same, other;
    REQUIRE(
        offline::load_or_build(model, options, path, offline::BakeWrite::never, same.sink()).ok());
    CHECK(same.messages.empty());
    options.refine.threshold = 4e-3;
    REQUIRE(
        offline::load_or_build(model, options, path, offline::BakeWrite::never, other.sink()).ok());
    CHECK(other.messages.size() == 1);
    std::filesystem::remove_all(folder);
}

TEST_CASE("bake: is_bake_file tells bakes from other files") {
    const std::filesystem::path folder = fresh_folder("latticeskin-test-bake-kind");
    const auto built = shared(offline::build_character(walker_model(), small_options()));
    REQUIRE(offline::save_bake_file(*built, folder / "a.bake").ok());
    const latticeskin::Vector<std::uint8_t> text = {'{', '"', 'a', 's', 's', 'e',
                                                    't', '"', ':', '{', '}'};
    REQUIRE(write_file(folder / "a.gltf", text).ok());
    CHECK(character::is_bake_file(folder / "a.bake"));
    CHECK_FALSE(character::is_bake_file(folder / "a.gltf"));
    CHECK_FALSE(character::is_bake_file(folder / "missing.bake"));
    std::filesystem::remove_all(folder);
}
