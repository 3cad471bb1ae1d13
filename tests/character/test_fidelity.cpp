// Fidelity of the lattice path on the shared skinned models: over every reference file and
// time, the lattice path's world-space positions (no refinement, so vertices correspond)
// against the independent reference. Bounds (issue 6), at the default settings: RMS <= 0.005
// and maximum <= 0.03 of the bounding-box diagonal, at least 75% of vertices on the lattice.
// Two stricter readings of the same figures (issue 15): over the reference times that the
// set-up's classification did not sample (it measures the fitted error at the rest pose and at
// evenly spaced times of each clip, ends included), so a vertex's lattice-or-bones choice is not
// judged at the poses it was made from; and lattice-only, every vertex forced onto the lattice,
// so the skeletal fit itself is judged without the direct skinning that hides its worst errors
// (it meets the same bounds).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <latticeskin/character/character.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/offline/character_builder.h>

#include "reference.h"
#include "require_ok.h"
#include "test_support.h"

using namespace latticeskin;

namespace {

struct Figures {
    reference::Deviation all, unsampled;
    double on_lattice = 0.0;
};

// Whether the set-up's classification sampled this pose: the rest pose, or a clip time
// duration * n / (samples - 1) (the reference holds times past the end at the last key, as
// the fit's clamped sampling does).
bool sampled_by_set_up(const anim::Model& model, std::uint32_t samples, const reference::File& file,
                       const reference::Frame& frame) {
    if (file.anim < 0) return true;
    const double duration = model.clips[std::size_t(file.anim)].duration;
    const double t = std::clamp(frame.time, 0.0, duration);
    for (std::uint32_t n = 0; n < samples; ++n) {
        const double sample = samples > 1 ? duration * double(n) / double(samples - 1) : 0.0;
        if (std::abs(t - sample) <= 1e-6 * std::max(duration, 1.0)) return true;
    }
    return false;
}

Figures measure(const std::shared_ptr<const anim::Model>& model,
                const character::CharacterOptions& options, const std::filesystem::path& folder) {
    Result<character::CharacterAsset> built = offline::build_character(model, options);
    REQUIRE_MESSAGE(built.ok(), built.status().message());
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    Figures figures;
    Result<reference::Deviation> all = reference::lattice_fidelity(instance, folder);
    REQUIRE_MESSAGE(all.ok(), all.status().message());
    figures.all = *all;
    Result<reference::Deviation> unsampled = reference::lattice_fidelity(
        instance, folder, [&](const reference::File& file, const reference::Frame& frame) {
            return !sampled_by_set_up(*model, options.samples_per_clip, file, frame);
        });
    REQUIRE_MESSAGE(unsampled.ok(), unsampled.status().message());
    figures.unsampled = *unsampled;
    figures.on_lattice = asset->lattice_vertex_fraction();
    return figures;
}

}  // namespace

TEST_CASE(
    "conformance: the lattice path follows the reference skinning of every shared skinned "
    "model") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    const std::filesystem::path references = shared / "assets/reference";
    // Every vertex on the lattice: the classification's threshold beyond any fitted error.
    character::CharacterOptions lattice_only;
    lattice_only.direct_threshold = std::numeric_limits<double>::max();
    int models = 0;
    std::printf("%-14s %-12s %8s %10s %10s %10s %10s %10s\n", "model", "settings", "points", "rms",
                "max", "rms unsmp", "max unsmp", "on lattice");
    for (const auto& entry : std::filesystem::directory_iterator(references)) {
        if (!entry.is_directory()) continue;
        const latticeskin::Vector<std::filesystem::path> files = reference::files_in(entry.path());
        REQUIRE(!files.empty());
        Result<reference::File> first = reference::load(files.front());
        REQUIRE_MESSAGE(first.ok(), first.status().message());
        Result<anim::Model> imported = gltf::import_file(shared / "assets/gltf" / first->model);
        REQUIRE_MESSAGE(imported.ok(), imported.status().message());
        if (imported->skins.empty()) continue;  // node-animated and morph-only models
        const auto model = std::make_shared<const anim::Model>(std::move(imported).value());
        const std::string name = entry.path().filename().string();
        INFO(name);

        const Figures defaults = measure(model, {}, entry.path());
        const Figures forced = measure(model, lattice_only, entry.path());
        for (const auto& [settings, f] :
             {std::pair{"default", defaults}, {"lattice-only", forced}}) {
            std::printf("%-14s %-12s %10.5f %10.5f %14.5f %14.5f %10.3f\n", name.c_str(), settings,
                        f.all.rms(), f.all.max, f.unsampled.rms(), f.unsampled.max, f.on_lattice);
        }
        // Every animated model has reference times the classification never saw.
        CHECK(defaults.unsampled.count > 0);
        CHECK(defaults.all.rms() <= 0.005);
        CHECK(defaults.all.max <= 0.03);
        CHECK(defaults.unsampled.rms() <= 0.005);
        CHECK(defaults.unsampled.max <= 0.03);
        CHECK(defaults.on_lattice >= 0.75);
        // The fit alone meets the same bounds.
        CHECK(forced.on_lattice == 1.0);
        CHECK(forced.all.rms() <= 0.005);
        CHECK(forced.all.max <= 0.03);
        CHECK(forced.unsampled.rms() <= 0.005);
        CHECK(forced.unsampled.max <= 0.03);
        ++models;
    }
    CHECK(models == 5);
}
