// Fidelity of the lattice path on the shared skinned models: over every reference file and
// time, the lattice path's world-space positions (no refinement, so vertices correspond)
// against the independent reference, at the default settings. Bounds (issue 6): RMS <= 0.005
// and maximum <= 0.03 of the bounding-box diagonal, at least 75% of vertices on the lattice.
#include <doctest/doctest.h>

#include <cstdio>
#include <memory>

#include <latticeskin/character/character.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/offline/character_builder.h>

#include "reference.h"
#include "test_support.h"

using namespace latticeskin;

TEST_CASE(
    "conformance: the lattice path follows the reference skinning of every shared skinned "
    "model") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    const std::filesystem::path references = shared / "assets/reference";
    int models = 0;
    std::printf("%-14s %8s %10s %10s %10s\n", "model", "points", "rms", "max", "on lattice");
    for (const auto& entry : std::filesystem::directory_iterator(references)) {
        if (!entry.is_directory()) continue;
        const std::vector<std::filesystem::path> files = reference::files_in(entry.path());
        REQUIRE(!files.empty());
        Result<reference::File> first = reference::load(files.front());
        REQUIRE_MESSAGE(first.ok(), first.status().message());
        Result<anim::Model> imported = gltf::import_file(shared / "assets/gltf" / first->model);
        REQUIRE_MESSAGE(imported.ok(), imported.status().message());
        if (imported->skins.empty()) continue;  // node-animated and morph-only models
        const auto model = std::make_shared<const anim::Model>(std::move(imported).value());
        Result<character::CharacterAsset> built = offline::build_character(model);
        REQUIRE_MESSAGE(built.ok(), built.status().message());
        const auto asset =
            std::make_shared<const character::CharacterAsset>(std::move(built).value());
        character::CharacterInstance instance(asset);
        Result<reference::Deviation> deviation =
            reference::lattice_fidelity(instance, entry.path());
        REQUIRE_MESSAGE(deviation.ok(), deviation.status().message());
        std::size_t points = 0;
        for (const character::SkinLattice& sl : asset->skin_lattices())
            points += sl.lattice.dims().point_count();
        const std::string name = entry.path().filename().string();
        std::printf("%-14s %8zu %10.5f %10.5f %10.3f\n", name.c_str(), points, deviation->rms(),
                    deviation->max, asset->lattice_vertex_fraction());
        INFO(name);
        CHECK(deviation->rms() <= 0.005);
        CHECK(deviation->max <= 0.03);
        CHECK(asset->lattice_vertex_fraction() >= 0.75);
        ++models;
    }
    CHECK(models == 5);
}
