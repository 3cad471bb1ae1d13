// Bake files: a round trip gives the same character, and every way a bake can be wrong is
// refused with its own message (and load_or_build falls back to building).
#include <doctest/doctest.h>

#include <filesystem>
#include <memory>
#include <string>

#include <latticeskin/character/bake.h>
#include <latticeskin/common/binary_file.h>
#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>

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

std::vector<glm::vec3> deformed(const std::shared_ptr<const character::CharacterAsset>& asset,
                                float time) {
    character::CharacterInstance instance(asset);
    REQUIRE(instance.animation().animator().play(0, anim::WrapMode::loop, 1.0f, time).ok());
    REQUIRE(instance.evaluate().ok());
    std::vector<glm::vec3> positions(asset->model().meshes[0].primitives[0].vertex_count());
    std::vector<glm::vec3> normals(positions.size());
    REQUIRE(instance.deform(0, 0, positions, normals).ok());
    positions.insert(positions.end(), normals.begin(), normals.end());
    return positions;
}

// `bytes` with payload byte `at` set to `value` and the framing (size, checksum) made right, so
// that the loader reaches the checks behind the checksum.
std::vector<std::uint8_t> resealed(const std::vector<std::uint8_t>& bytes, std::size_t at,
                                   std::uint8_t value) {
    std::vector<std::uint8_t> payload(bytes.begin() + file_header_size, bytes.end());
    payload.at(at) = value;
    FileMagic magic;
    std::copy(bytes.begin(), bytes.begin() + 8, magic.begin());
    return frame_file(magic, character::bake_file_version, payload);
}

struct Warnings {
    std::vector<std::string> messages;
    LogSink sink() {
        return {[](void* user, LogLevel, std::string_view message) {
                    static_cast<Warnings*>(user)->messages.emplace_back(message);
                },
                this};
    }
};

}  // namespace

TEST_CASE("bake: a saved and loaded bake gives the same character, bit for bit") {
    const auto model = walker_model();
    Result<character::CharacterAsset> built = offline::build_character(model, small_options());
    REQUIRE(built.ok());
    const std::vector<std::uint8_t> bytes = offline::save_bake(*built);
    Result<character::CharacterAsset> loaded = character::load_bake(bytes, "walker.bake", model);
    REQUIRE_MESSAGE(loaded.ok(), loaded.status().message());
    CHECK(offline::save_bake(*loaded) == bytes);
    const auto a = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    const auto b = std::make_shared<const character::CharacterAsset>(std::move(loaded).value());
    CHECK(a->lattice_vertex_fraction() == b->lattice_vertex_fraction());
    CHECK(a->lattice_vertex_fraction() < 1.0);
    for (const float t : {0.0f, 0.4f, 0.9f})
        CHECK(deformed(a, t) == deformed(b, t));

    Result<character::BakeSummary> summary = character::describe_bake(bytes, "walker.bake");
    REQUIRE(summary.ok());
    CHECK(summary->model_fingerprint == character::model_fingerprint(*model));
    REQUIRE(summary->skin_lattices.size() == 1);
    CHECK(summary->skin_lattices[0].dims == lattice::LatticeDims{6, 9, 5});
    REQUIRE(summary->primitives.size() == 1);
    const character::BakeSummary::PrimitiveSummary& p = summary->primitives[0];
    CHECK(p.on_lattice + p.blended + p.direct == p.vertices);
    CHECK(p.on_lattice == a->primitives()[0].lattice_vertex_count);
}

TEST_CASE("bake: corrupt, truncated, foreign and stale bakes each get their own message") {
    const auto model = walker_model();
    Result<character::CharacterAsset> built = offline::build_character(model, small_options());
    REQUIRE(built.ok());
    const std::vector<std::uint8_t> bytes = offline::save_bake(*built);

    std::vector<std::uint8_t> flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;
    CHECK(character::load_bake(flipped, "b", model)
              .status()
              .message()
              .starts_with("b: checksum mismatch"));

    const std::vector<std::uint8_t> truncated(bytes.begin(), bytes.begin() + 100);
    CHECK(character::load_bake(truncated, "b", model).status().message() ==
          format("b: truncated: the header declares %zu payload bytes, 68 present",
                 bytes.size() - 32));

    std::vector<std::uint8_t> version = bytes;
    version[8] = 7;
    CHECK(character::load_bake(version, "b", model).status().message() ==
          "b: unsupported bake file version 7 (this build reads version 2)");

    const std::vector<std::uint8_t> lattice_file = {'L', 'S', 'K', 'L', 'A', 'T', 'T', 0, 1, 0, 0,
                                                    0,   0,   0,   0,   0,   0,   0,   0, 0, 0, 0,
                                                    0,   0,   0,   0,   0,   0,   0,   0, 0, 0};
    CHECK(character::load_bake(lattice_file, "b", model).status().message() ==
          "b: not a latticeskin bake file (bad magic)");

    Result<anim::Model> other = procedural::build_creature(procedural::bending_tube());
    REQUIRE(other.ok());
    const Result<character::CharacterAsset> stale = character::load_bake(
        bytes, "b", std::make_shared<const anim::Model>(std::move(other).value()));
    CHECK(stale.status().message().starts_with("b: stale: made from another model"));
}

TEST_CASE("bake: load_or_build uses a matching bake and rebuilds, with a warning, otherwise") {
    const auto model = walker_model();
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / "latticeskin-test-bake";
    std::filesystem::create_directories(folder);
    const std::filesystem::path path = folder / "walker.bake";
    Result<character::CharacterAsset> built = offline::build_character(model, small_options());
    REQUIRE(built.ok());
    REQUIRE(offline::save_bake_file(*built, path).ok());

    Warnings quiet;
    Result<character::CharacterAsset> loaded =
        offline::load_or_build(model, small_options(), path, quiet.sink());
    REQUIRE(loaded.ok());
    CHECK(quiet.messages.empty());

    Warnings other_options;
    Result<character::CharacterAsset> rebuilt =
        offline::load_or_build(model, {}, path, other_options.sink());
    REQUIRE(rebuilt.ok());
    REQUIRE(other_options.messages.size() == 1);
    CHECK(other_options.messages[0] == path.string() + ": made with other options; rebuilding");

    std::vector<std::uint8_t> corrupt = offline::save_bake(*built);
    corrupt.back() ^= 1;
    REQUIRE(write_file(path, corrupt).ok());
    Warnings damaged;
    REQUIRE(offline::load_or_build(model, small_options(), path, damaged.sink()).ok());
    REQUIRE(damaged.messages.size() == 1);
    CHECK(damaged.messages[0].find("checksum mismatch") != std::string::npos);
    CHECK(damaged.messages[0].ends_with("; rebuilding"));
    std::filesystem::remove_all(folder);
}

TEST_CASE("bake: every option is kept, so a loaded asset refines as the saved one did") {
    const auto model = walker_model();
    character::CharacterOptions options = small_options();
    options.skeletal.rigid_prior = 3e-2;
    options.refinement = false;
    options.refine.threshold = 2e-3;
    options.refine.boundary = refine::BoundaryPolicy::resubdivide;
    options.refine.use_bounds = false;
    options.refine_budget_factor = 2.5;
    Result<character::CharacterAsset> built = offline::build_character(model, options);
    REQUIRE(built.ok());
    Result<character::CharacterAsset> loaded =
        character::load_bake(offline::save_bake(*built), "b", model);
    REQUIRE(loaded.ok());
    const character::CharacterOptions& kept = loaded->options();
    CHECK(kept.skeletal.rigid_prior == 3e-2);
    CHECK_FALSE(kept.refinement);
    CHECK(kept.refine.threshold == 2e-3);
    CHECK(kept.refine.boundary == refine::BoundaryPolicy::resubdivide);
    CHECK_FALSE(kept.refine.use_bounds);
    CHECK(kept.refine_budget_factor == 2.5);
    CHECK(kept.lattice.resolution == lattice::LatticeDims{6, 9, 5});
    const character::CharacterInstance instance(
        std::make_shared<const character::CharacterAsset>(std::move(loaded).value()));
    CHECK(instance.refinement(0) == nullptr);

    // load_or_build compares the refinement options too.
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / "latticeskin-test-bake-options";
    std::filesystem::create_directories(folder);
    const std::filesystem::path path = folder / "walker.bake";
    REQUIRE(offline::save_bake_file(*built, path).ok());
    Warnings same, other;
    REQUIRE(offline::load_or_build(model, options, path, same.sink()).ok());
    CHECK(same.messages.empty());
    options.refine.threshold = 4e-3;
    REQUIRE(offline::load_or_build(model, options, path, other.sink()).ok());
    CHECK(other.messages.size() == 1);
    std::filesystem::remove_all(folder);
}

TEST_CASE("bake: out-of-range option bytes are refused, so a loaded bake saves to its own bytes") {
    const auto model = walker_model();
    Result<character::CharacterAsset> built = offline::build_character(model, small_options());
    REQUIRE(built.ok());
    const std::vector<std::uint8_t> bytes = offline::save_bake(*built);
    // Payload: fingerprint (8 bytes), then the resolution flag (found by a fuzzer: 38 was
    // read as true and saved back as 1).
    const std::size_t resolution_flag = 8;
    REQUIRE(character::load_bake(resealed(bytes, resolution_flag, 1), "b", model).ok());
    CHECK(
        character::load_bake(resealed(bytes, resolution_flag, 38), "b", model).status().message() ==
        "b: options: a flag or the boundary policy is out of range");
    // Without a resolution the dims that follow must be zero.
    CHECK(
        character::load_bake(resealed(bytes, resolution_flag, 0), "b", model).status().message() ==
        "b: options: a flag or the boundary policy is out of range");
    // direct_threshold: after the flag, dims (12), cell size (8), max points (4), margin (8),
    // bones per point (4), smoothness (8) and rigid prior (8); 0xFF in its top byte makes NaN.
    const std::size_t direct_threshold_top = 8 + 1 + 12 + 8 + 4 + 8 + 4 + 8 + 8 + 7;
    CHECK(character::load_bake(resealed(bytes, direct_threshold_top, 0xFF), "b", model)
              .status()
              .message() == "b: options: character: direct_threshold must be positive and finite");
}
