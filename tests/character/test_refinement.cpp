// A character's refinement at run time: levels of detail per instance (fraction and pixels
// modes, a camera moving away and back), transitions without cracks, refinement pools leased
// by the instances near enough, no allocation per frame while all that changes, and the
// criterion met on a converged still pose; the time an update spends refining (zero when
// it does not refine).
#include <doctest/doctest.h>

#include <cmath>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>

#include "allocation_counter.h"
#include "refine_checks.h"
#include "require_ok.h"
#include "test_support.h"

using namespace latticeskin;

namespace {

std::shared_ptr<const character::CharacterAsset> tube_asset() {
    Result<anim::Model> built = procedural::build_creature(procedural::bending_tube());
    REQUIRE(built.ok());
    character::CharacterOptions options;
    options.refine.threshold = 2e-4;  // the finest level of detail instances may ask for
    options.refine_budget_factor = 16.0;
    Result<character::CharacterAsset> asset = offline::build_character(
        std::make_shared<const anim::Model>(std::move(built).value()), options);
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

// A camera on the z axis looking at the origin from `distance`, 60 degrees vertically,
// 1280x720: the pixels per unit at the origin.
float pixels_at(float distance) {
    const glm::mat4 projection =
        glm::perspective(glm::radians(60.0f), 1280.0f / 720.0f, 0.01f, 1e3f);
    const glm::mat4 view =
        glm::lookAt(glm::vec3(0.0f, 0.0f, distance), glm::vec3(0.0f), glm::vec3(0, 1, 0));
    return character::pixels_per_unit(projection * view, {1280.0f, 720.0f}, glm::vec3(0.0f));
}

std::uint32_t triangles(const character::CharacterInstance& instance) {
    const refine::RefineInstance* r = instance.refinement(0);
    return r != nullptr ? r->triangle_count()
                        : instance.asset().primitives()[0].refine_mesh.triangle_count();
}

void check_crack_free(const character::CharacterInstance& instance, long euler) {
    const refine::RefineInstance* r = instance.refinement(0);
    if (r == nullptr) return;
    const test::Topology t = test::check_topology(test::output_vertices(*r), r->indices());
    CHECK(t.t_junctions == 0);
    CHECK(t.repeated_directed == 0);
    CHECK(t.euler() == euler);
}

character::RefinementLod pixels_lod(double pixels) {
    character::RefinementLod lod;
    lod.mode = character::RefinementLod::Mode::pixels;
    lod.threshold = pixels;
    lod.min_screen_diagonal = 150.0;
    return lod;
}

}  // namespace

TEST_CASE("pixels_per_unit is the closed form of a perspective camera") {
    for (const float d : {2.0f, 5.0f, 40.0f}) {
        const float expected = 360.0f / (d * std::tan(glm::radians(30.0f)));
        CHECK(pixels_at(d) == doctest::Approx(expected).epsilon(1e-5));
    }
    const glm::mat4 behind = glm::perspective(glm::radians(60.0f), 1.0f, 0.1f, 10.0f);
    CHECK(character::pixels_per_unit(behind, {100, 100}, glm::vec3(0, 0, 1)) == 0.0f);
}

TEST_CASE("a camera moving away and back: merged back far, the same refinement near, no cracks") {
    const auto asset = tube_asset();
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.set_refinement_lod(pixels_lod(1.0)).ok());
    REQUIRE(instance.animation().animator().play(0).ok());
    const test::Topology input = test::check_topology(
        asset->primitives()[0].refine_mesh.corners(),
        asset->model().meshes[asset->primitives()[0].mesh].primitives[0].indices);
    const std::uint32_t base = asset->primitives()[0].refine_mesh.triangle_count();
    // The pose at the bend's peak, held still while the camera moves.
    REQUIRE(instance.update(0.5f * asset->model().clips[0].duration).ok());
    const auto hold = [&](float distance, int frames) {
        REQUIRE(instance.set_pixels_per_unit(pixels_at(distance)).ok());
        for (int f = 0; f < frames; ++f) {
            REQUIRE(instance.evaluate().ok());
            check_crack_free(instance, input.euler());
        }
    };
    hold(1.5f, 12);
    const std::uint32_t near = triangles(instance);
    CHECK(instance.refining());
    CHECK(near > base);
    // Away: the threshold coarsens over a few frames, never all at once, until nothing is left.
    REQUIRE(instance.set_pixels_per_unit(pixels_at(60.0f)).ok());
    std::uint32_t previous = near, frames = 0;
    while (instance.refining() && frames < 64) {
        REQUIRE(instance.evaluate().ok());
        check_crack_free(instance, input.euler());
        CHECK(triangles(instance) <= previous);
        if (frames == 0) CHECK(triangles(instance) > base);  // no jump to the input
        previous = triangles(instance);
        ++frames;
    }
    MESSAGE("merged back in " << frames << " updates");
    CHECK_FALSE(instance.refining());
    CHECK(instance.refinement(0) == nullptr);
    CHECK(frames >= 2);
    // Far, it costs what a character without refinement costs: no refinement work at all.
    hold(60.0f, 3);
    CHECK(triangles(instance) == base);
    // Back: the same refinement again.
    hold(1.5f, 12);
    CHECK(instance.refining());
    CHECK(triangles(instance) == near);
}

TEST_CASE("refinement_time: zero for an update that does not refine, measured for one that does") {
    const auto asset = tube_asset();
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0).ok());
    REQUIRE(instance.update(0.5f * asset->model().clips[0].duration).ok());
    CHECK(instance.refining());
    CHECK(instance.refinement_time().count() > 0);
    character::RefinementLod off;
    off.mode = character::RefinementLod::Mode::off;
    REQUIRE(instance.set_refinement_lod(off).ok());
    for (int f = 0; f < 64 && instance.refining(); ++f)
        REQUIRE(instance.evaluate().ok());
    REQUIRE_FALSE(instance.refining());
    REQUIRE(instance.evaluate().ok());
    CHECK(instance.refinement_time().count() == 0);
    // Pixels mode with no pixels given: the character is nowhere on screen.
    REQUIRE(instance.set_refinement_lod(pixels_lod(1.0)).ok());
    REQUIRE(instance.evaluate().ok());
    CHECK_FALSE(instance.refining());
    CHECK(instance.refinement_time().count() == 0);
}

TEST_CASE("a refinement pool: the instances near enough lease its slots, the others wait") {
    const auto asset = tube_asset();
    Result<latticeskin::UniquePtr<character::RefinementPool>> pool =
        character::RefinementPool::create(asset, 1);
    REQUIRE(pool.ok());
    character::InstanceOptions options;
    options.refinement_pool = pool->get();
    auto a = test::require_ok(character::CharacterInstance::create(asset, options));
    auto b = test::require_ok(character::CharacterInstance::create(asset, options));
    for (character::CharacterInstance* c : {&a, &b}) {
        REQUIRE(c->set_refinement_lod(pixels_lod(1.0)).ok());
        REQUIRE(c->animation().animator().play(0).ok());
    }
    REQUIRE(a.set_pixels_per_unit(pixels_at(1.5f)).ok());
    REQUIRE(b.set_pixels_per_unit(pixels_at(1.5f)).ok());
    for (int f = 0; f < 10; ++f) {
        REQUIRE(a.update(0.02f).ok());
        REQUIRE(b.update(0.02f).ok());
    }
    CHECK(a.refining());
    CHECK_FALSE(b.refining());
    CHECK(b.refinement_starved() >= 10);
    CHECK((*pool)->leased() == 1);
    // a goes far away: it merges back, gives the slot back, and b takes it.
    REQUIRE(a.set_pixels_per_unit(pixels_at(80.0f)).ok());
    for (int f = 0; f < 64 && a.refining(); ++f) {
        REQUIRE(a.update(0.02f).ok());
        REQUIRE(b.update(0.02f).ok());
    }
    CHECK_FALSE(a.refining());
    REQUIRE(b.update(0.02f).ok());
    CHECK(b.refining());
    CHECK((*pool)->leased() == 1);
}

TEST_CASE("no allocation per frame while the level of detail changes and slots are leased") {
    const auto asset = tube_asset();
    Result<latticeskin::UniquePtr<character::RefinementPool>> pool =
        character::RefinementPool::create(asset, 1);
    REQUIRE(pool.ok());
    character::InstanceOptions options;
    options.refinement_pool = pool->get();
    auto pooled = test::require_ok(character::CharacterInstance::create(asset, options));
    auto owning = test::require_ok(character::CharacterInstance::create(asset));
    for (character::CharacterInstance* c : {&pooled, &owning}) {
        REQUIRE(c->set_refinement_lod(pixels_lod(1.0)).ok());
        REQUIRE(c->animation().animator().play(0).ok());
    }
    std::uint64_t leases = 0;
    bool was_refining = false;
    const long before = test::allocation_count();
    for (int frame = 0; frame < 240; ++frame) {
        // The camera flies away and back twice.
        const float distance = 1.5f + 40.0f * float(0.5 - 0.5 * std::cos(frame * 0.052));
        for (character::CharacterInstance* c : {&pooled, &owning}) {
            if (!c->set_pixels_per_unit(pixels_at(distance)).ok() || !c->update(1.0f / 60).ok()) {
                FAIL("update failed");
            }
        }
        leases += pooled.refining() && !was_refining;
        was_refining = pooled.refining();
    }
    CHECK(test::allocation_count() == before);
    CHECK(leases >= 2);
}

TEST_CASE("levels of detail are validated and a refused one changes nothing") {
    const auto asset = tube_asset();
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    const character::RefinementLod before = instance.refinement_lod();
    character::RefinementLod lod;
    lod.threshold = std::nan("");
    CHECK_FALSE(instance.set_refinement_lod(lod).ok());
    lod = {};
    lod.hysteresis = 0.0;
    CHECK_FALSE(instance.set_refinement_lod(lod).ok());
    lod = {};
    lod.max_depth = asset->options().refine.max_depth + 1;
    CHECK_FALSE(instance.set_refinement_lod(lod).ok());
    lod = {};
    lod.min_screen_diagonal = -1.0;
    CHECK_FALSE(instance.set_refinement_lod(lod).ok());
    CHECK(instance.refinement_lod().threshold == before.threshold);
    CHECK_FALSE(instance.set_pixels_per_unit(-1.0f).ok());
    CHECK_FALSE(instance.set_pixels_per_unit(std::numeric_limits<float>::infinity()).ok());
    // Off: merged back, no refinement.
    lod = {};
    lod.mode = character::RefinementLod::Mode::off;
    REQUIRE(instance.set_refinement_lod(lod).ok());
    for (int f = 0; f < 64 && instance.refining(); ++f)
        REQUIRE(instance.update(0.02f).ok());
    CHECK_FALSE(instance.refining());
}

TEST_CASE("CesiumMan: after a still pose converges, every leaf meets the criterion") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    Result<anim::Model> model =
        gltf::import_file(shared / "assets/gltf/CesiumMan/glTF-Binary/CesiumMan.glb");
    REQUIRE(model.ok());
    character::CharacterOptions options;
    options.refine.threshold = 1e-3;
    Result<character::CharacterAsset> built = offline::build_character(
        std::make_shared<const anim::Model>(std::move(model).value()), options);
    REQUIRE(built.ok());
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    character::RefinementLod lod;
    lod.threshold = 1e-3;
    lod.evaluation_budget = 64;
    REQUIRE(instance.set_refinement_lod(lod).ok());
    REQUIRE(instance.animation().animator().play(0).ok());
    REQUIRE(instance.update(0.4f).ok());
    std::uint32_t splits = 0;
    for (int f = 0; f < 400; ++f) {
        REQUIRE(instance.evaluate().ok());
        for (std::uint32_t p = 0; p < asset->primitives().size(); ++p)
            splits += instance.refinement(p)->stats().splits;
    }
    CHECK(splits > 0);
    for (std::uint32_t p = 0; p < asset->primitives().size(); ++p) {
        const refine::RefineInstance& r = *instance.refinement(p);
        latticeskin::Vector<refine::LeafReport> leaves;
        REQUIRE(
            r.leaf_report(instance.control_points(asset->primitives()[p].skeleton_lattice), leaves)
                .ok());
        const float threshold = float(r.settings().threshold * r.mesh().diagonal());
        std::size_t pending = 0, limited = 0;
        for (const refine::LeafReport& leaf : leaves) {
            if (leaf.state == refine::LeafState::pending) ++pending;
            if (leaf.state == refine::LeafState::below_threshold) CHECK(leaf.error <= threshold);
            if (leaf.error > threshold) ++limited;
        }
        CHECK(pending == 0);
        MESSAGE("CesiumMan primitive " << p << ": " << leaves.size() << " leaves, " << limited
                                       << " above the threshold at a named limit");
    }
}

TEST_CASE(
    "refinement budgets: the recorded peaks with a margin, capped, unless a budget is given") {
    character::CharacterOptions options;  // refine_budget_factor 4
    const character::RefinementPeaks peaks{1400, 100, 300, 250};
    refine::RefineOptions r = character::refinement_budgets(options, 1000, peaks);
    CHECK(r.triangle_budget == 1000 + 500 + 64);  // 1.25 x the growth of 400, and 64
    CHECK(r.split_budget == 125 + 16);
    CHECK(r.touched_budget == 375 + 48);
    CHECK(r.vertex_budget == 313 + 48);  // 1.25 x 250 rounded up
    CHECK(r.threshold == options.refine.threshold);
    // Never beyond the factor's budget.
    CHECK(character::refinement_budgets(options, 1000, {5000, 1, 1, 1}).triangle_budget == 4000);
    // Nothing recorded: the factor's budget, worst-case pools.
    r = character::refinement_budgets(options, 1000, {});
    CHECK(r.triangle_budget == 4000);
    CHECK(r.split_budget + r.touched_budget + r.vertex_budget == 0);
    // A budget given: that one, as given.
    options.refine.triangle_budget = 2000;
    r = character::refinement_budgets(options, 1000, peaks);
    CHECK(r.triangle_budget == 2000);
    CHECK(r.split_budget + r.touched_budget + r.vertex_budget == 0);
}

TEST_CASE("memory by demand: instances sized by the set-up's peaks refine every frame unrefused") {
    const auto asset = tube_asset();
    const character::LatticePrimitive& lp = asset->primitives()[0];
    const std::uint32_t base = lp.refine_mesh.triangle_count();
    const character::RefinementPeaks& peaks = lp.refine_peaks;
    MESSAGE("peaks: " << peaks.triangles << " triangles of " << base << ", " << peaks.splits
                      << " splits, " << peaks.touched_roots << " touched roots, " << peaks.vertices
                      << " vertices");
    REQUIRE(peaks.triangles > base);  // the tube bends: the recording refined
    CHECK(lp.refine_options.triangle_budget >= peaks.triangles);
    CHECK(lp.refine_options.split_budget >= peaks.splits);
    // Sized by demand, far below the factor's worst case.
    const refine::RefineCapacity demand = refine::plan_capacity(lp.refine_mesh, lp.refine_options);
    const refine::RefineCapacity worst = refine::plan_capacity(
        lp.refine_mesh, character::refinement_budgets(asset->options(), base, {}));
    MESSAGE("nodes " << demand.nodes << " vs " << worst.nodes << ", vertices " << demand.vertices
                     << " vs " << worst.vertices);
    CHECK(demand.nodes < worst.nodes);
    CHECK(demand.vertices < worst.vertices);

    // Played at the finest level of detail, at times the set-up did not sample (37 updates per
    // loop, two loops), the refinement never meets a full pool.
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    character::RefinementLod finest;
    finest.threshold = asset->options().refine.threshold;
    finest.max_depth = asset->options().refine.max_depth;
    REQUIRE(instance.set_refinement_lod(finest).ok());
    REQUIRE(instance.animation().animator().play(0).ok());
    const float dt = asset->model().clips[0].duration / 37.0f;
    std::uint32_t most = 0;
    for (int frame = 0; frame < 74; ++frame) {
        REQUIRE(instance.update(dt).ok());
        const refine::RefineInstance* r = instance.refinement(0);
        REQUIRE(r != nullptr);
        CHECK(r->stats().refused_budget == 0);
        most = std::max(most, r->triangle_count());
    }
    MESSAGE("most triangles while playing: " << most);
    CHECK(most > base);
}
