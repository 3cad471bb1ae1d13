// Bounded work and levels of detail: a budgeted update converges to the unbudgeted decisions on
// a still pose within the bound it states; after convergence every leaf meets the criterion
// (or a named limit stops it); settings change per update and the output follows them back and
// forth, crack-free in every update.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include <doctest/doctest.h>

#include <latticeskin/refine/refine_instance.h>
#include <latticeskin/scenarios/bend.h>

#include "refine_checks.h"

using namespace latticeskin;

namespace {

constexpr double quarter_turn = 1.5707963267948966;

latticeskin::Vector<glm::vec3> bent(const lattice::Lattice& lattice, double angle) {
    const lattice::Aabb& region = lattice.region_bounds();
    scenarios::Bend bend;
    bend.angle = angle;
    bend.begin = region.min.y + 0.3 * region.extent().y;
    bend.end = region.min.y + 0.7 * region.extent().y;
    bend.pivot = 0.5 * (region.min.x + region.max.x);
    latticeskin::Vector<glm::vec3> points(lattice.rest_points().size());
    scenarios::bend_points(bend, lattice.rest_points(), points);
    return points;
}

// The output as a set of triangles by their corners' rest positions (vertex ids depend on the
// order midpoints were made in).
using Corner = std::array<float, 3>;
std::multiset<std::array<Corner, 3>> geometric_triangles(const refine::RefineInstance& r) {
    std::multiset<std::array<Corner, 3>> set;
    const std::span<const std::uint32_t> indices = r.indices();
    for (std::size_t t = 0; t < indices.size() / 3; ++t) {
        std::array<Corner, 3> tri;
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 p = r.vertex(indices[3 * t + k]).rest_position;
            tri[k] = {p.x, p.y, p.z};
        }
        std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
        set.insert(tri);
    }
    return set;
}

refine::RefineInstance make(const refine::RefineMesh& mesh, const refine::RefineOptions& o) {
    Result<refine::RefineInstance> made = refine::RefineInstance::create(mesh, o);
    REQUIRE(made.ok());
    return std::move(*made);
}

// Every leaf's criterion is at most the threshold, or a named limit keeps it.
void check_converged(const refine::RefineInstance& r, std::span<const glm::vec3> points) {
    latticeskin::Vector<refine::LeafReport> leaves;
    REQUIRE(r.leaf_report(points, leaves).ok());
    const float threshold = float(r.settings().threshold * r.mesh().diagonal());
    std::size_t above = 0, pending = 0;
    for (const refine::LeafReport& leaf : leaves) {
        if (leaf.state == refine::LeafState::pending) ++pending;
        if (leaf.state == refine::LeafState::below_threshold) CHECK(leaf.error <= threshold);
        if (leaf.error > threshold) ++above;
    }
    CHECK(pending == 0);
    MESSAGE(leaves.size() << " leaves, " << above << " above the threshold at a named limit");
}

}  // namespace

TEST_CASE("a budgeted update reaches the unbudgeted decisions on a still pose within its bound") {
    const scenarios::TriangleMesh tube = scenarios::make_tube(0.5, 4.0, 24, 16);
    const auto rig = test::make_rig(tube, {5, 10, 5});
    const latticeskin::Vector<glm::vec3> pose = bent(rig->lattice, quarter_turn);
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        const std::string policy_name = to_string(policy);
        CAPTURE(policy_name);
        refine::RefineOptions options;
        options.threshold = 2e-4;
        options.boundary = policy;
        options.triangle_budget = 64 * tube.triangle_count();  // no pool runs out
        refine::RefineInstance unbounded = make(*rig->mesh, options);
        REQUIRE(unbounded.update(pose).ok());
        REQUIRE(unbounded.stats().refused_budget == 0);
        REQUIRE(unbounded.update(pose).ok());
        CHECK(unbounded.stats().splits == 0);  // one update reached its fixed point
        check_converged(unbounded, pose);

        for (const auto& variant : {std::pair{1u, 1u}, std::pair{7u, 1u}, std::pair{64u, 1u},
                                    std::pair{16u, 4u}, std::pair{100000u, 4u}}) {
            // Named copies: clang 14 cannot capture structured bindings (CAPTURE does).
            const std::uint32_t budget = variant.first, period = variant.second;
            CAPTURE(budget);
            CAPTURE(period);
            options.evaluation_budget = budget;
            options.sweep_period = period;
            refine::RefineInstance bounded = make(*rig->mesh, options);
            const std::uint32_t bound = bounded.converge_frames_bound();
            std::uint32_t frames = 0, quiet = 0;
            for (; frames < bound; ++frames) {
                REQUIRE(bounded.update(pose).ok());
                CHECK(bounded.stats().evaluated_nodes <= budget);
                // Still for a whole period: every slab had nothing left to do.
                quiet = bounded.stats().deferred_nodes == 0 && bounded.stats().splits == 0 &&
                                bounded.stats().merges == 0 && frames > 0
                            ? quiet + 1
                            : 0;
                if (quiet == period) break;
            }
            MESSAGE("budget " << budget << ", period " << period << ": " << frames
                              << " updates (bound " << bound << ")");
            CHECK(frames < bound);
            CHECK(geometric_triangles(bounded) == geometric_triangles(unbounded));
            check_converged(bounded, pose);
            // Converged means still: another period of updates does no work.
            for (std::uint32_t f = 0; f < period; ++f) {
                REQUIRE(bounded.update(pose).ok());
                CHECK(bounded.stats().visited_lists == 0);
            }
        }
    }
}

TEST_CASE("after an animation, a budgeted instance converges on the final pose") {
    const scenarios::TriangleMesh sphere = scenarios::make_uv_sphere(1.0, 24, 12);
    const auto rig = test::make_rig(sphere, {6, 6, 6});
    refine::RefineOptions options;
    options.threshold = 2e-4;
    options.evaluation_budget = 16;
    refine::RefineInstance r = make(*rig->mesh, options);
    std::mt19937_64 rng(9);
    std::uint64_t deferred = 0;
    for (int frame = 0; frame < 30; ++frame) {
        REQUIRE(r.update(test::random_smooth_deformation(rng, rig->lattice, 0.05)).ok());
        CHECK(r.stats().evaluated_nodes <= 16);
        deferred += r.stats().deferred_nodes;
    }
    CHECK(deferred > 0);  // the budget really limited the work
    const auto final_pose = test::random_smooth_deformation(rng, rig->lattice, 0.05);
    const std::uint32_t bound = r.converge_frames_bound();
    std::uint32_t frames = 0;
    do {
        REQUIRE(r.update(final_pose).ok());
        ++frames;
    } while (r.stats().visited_lists > 0 && frames <= bound);
    CHECK(frames <= bound);
    check_converged(r, final_pose);
    // An unbudgeted update from there changes nothing: the decisions are the unbudgeted ones.
    refine::RefineSettings settings = r.settings();
    settings.evaluation_budget = 0;
    REQUIRE(r.set_settings(settings).ok());
    const auto before = geometric_triangles(r);
    REQUIRE(r.update(final_pose).ok());
    CHECK(r.stats().splits == 0);
    CHECK(r.stats().merges == 0);
    CHECK(geometric_triangles(r) == before);
}

TEST_CASE(
    "under motion a budgeted decision waits a bounded number of updates, the large list's too") {
    // A fine tube, whose lists the bounds decide, beside a coarse one whose triangles are longer
    // than a cell: those are in the large list, which no bound decides with a period above 1,
    // so under motion every look of slab 0 leaves all of them to the budget, more than it buys.
    scenarios::TriangleMesh tubes = scenarios::make_tube(0.5, 4.0, 24, 16);
    scenarios::TriangleMesh coarse = scenarios::make_tube(0.5, 4.0, 24, 2);
    for (glm::vec3& p : coarse.positions)
        p.x += 2.0f;
    tubes.append(coarse);
    const auto rig = test::make_rig(tubes, {12, 16, 6});
    const std::size_t large = rig->mesh->list_roots(rig->mesh->large_list()).size();
    refine::RefineOptions options;
    options.threshold = 1e-4;
    options.max_depth = 1;  // the frontier is the roots: at most one decision each per look
    options.triangle_budget = 64 * tubes.triangle_count();  // no pool runs out
    options.evaluation_budget = 16;
    options.sweep_period = 2;
    REQUIRE(large >= 4 * options.evaluation_budget);
    refine::RefineInstance r = make(*rig->mesh, options);
    // Each look serves those that waited longest first, so a decision that matters (a leaf at
    // least twice its limit) waits for at most the looks the budget takes to serve every root
    // once, plus its own.
    const std::uint32_t bound =
        options.sweep_period * (tubes.triangle_count() / options.evaluation_budget + 2);
    const float twice = float(2.0 * options.threshold * rig->mesh->diagonal());
    std::map<std::uint32_t, std::uint32_t> waiting;  // root: updates pending above twice
    std::uint32_t longest = 0, large_waits = 0;
    latticeskin::Vector<refine::LeafReport> leaves;
    for (int frame = 0; frame < 4 * int(bound); ++frame) {
        const latticeskin::Vector<glm::vec3> pose =
            bent(rig->lattice, quarter_turn * (0.5 + 0.4 * std::sin(0.05 * frame)));
        REQUIRE(r.update(pose).ok());
        REQUIRE(r.leaf_report(pose, leaves).ok());
        std::map<std::uint32_t, std::uint32_t> next;
        for (const refine::LeafReport& leaf : leaves) {
            if (leaf.level != 0 || leaf.state != refine::LeafState::pending || leaf.error <= twice)
                continue;
            const std::uint32_t frames = waiting.count(leaf.root) ? waiting[leaf.root] + 1 : 1;
            next[leaf.root] = frames;
            longest = std::max(longest, frames);
            large_waits += rig->mesh->roots()[leaf.root].list == rig->mesh->large_list();
        }
        waiting = std::move(next);
    }
    MESSAGE(large << " of " << tubes.triangle_count() << " roots in the large list; longest wait "
                  << longest << " updates (bound " << bound << ")");
    CHECK(large_waits > 0);  // the large list did wait for the budget
    CHECK(longest <= bound);
}

TEST_CASE("levels of detail: a coarser threshold merges back, a finer one refines again") {
    const scenarios::TriangleMesh tube = scenarios::make_tube(0.5, 4.0, 24, 16);
    const auto rig = test::make_rig(tube, {5, 10, 5});
    const latticeskin::Vector<glm::vec3> pose = bent(rig->lattice, quarter_turn);
    const test::Topology input = test::check_topology(rig->mesh->corners(), tube.indices);
    refine::RefineOptions options;
    options.threshold = 1e-4;
    options.triangle_budget = 64 * tube.triangle_count();  // no pool runs out
    refine::RefineInstance r = make(*rig->mesh, options);
    REQUIRE(r.update(pose).ok());
    REQUIRE(r.stats().refused_budget == 0);
    const std::uint32_t fine = r.triangle_count();
    const auto fine_set = geometric_triangles(r);
    REQUIRE(fine > tube.triangle_count());
    // Coarser step by step, then back: every step crack-free, and the way back ends where it
    // started.
    std::uint32_t previous = fine;
    refine::RefineSettings settings = r.settings();
    for (int step = 0; step < 12; ++step) {
        settings.threshold *= 2.0;
        REQUIRE(r.set_settings(settings).ok());
        REQUIRE(r.update(pose).ok());
        CHECK(r.triangle_count() <= previous);
        previous = r.triangle_count();
        const test::Topology t = test::check_topology(test::output_vertices(r), r.indices());
        CHECK(t.t_junctions == 0);
        CHECK(t.repeated_directed == 0);
        CHECK(t.euler() == input.euler());
    }
    CHECK(r.triangle_count() == tube.triangle_count());
    CHECK(r.unrefined());
    for (int step = 0; step < 12; ++step) {
        settings.threshold *= 0.5;
        REQUIRE(r.set_settings(settings).ok());
        REQUIRE(r.update(pose).ok());
        const test::Topology t = test::check_topology(test::output_vertices(r), r.indices());
        CHECK(t.t_junctions == 0);
        CHECK(t.euler() == input.euler());
    }
    MESSAGE("back: " << r.triangle_count() << " of " << fine);
    CHECK(geometric_triangles(r) == fine_set);
    // A shallower depth merges what lies deeper at once.
    settings.max_depth = 1;
    REQUIRE(r.set_settings(settings).ok());
    REQUIRE(r.update(pose).ok());
    CHECK(r.stats().max_level <= 1);
    settings.max_depth = 0;
    REQUIRE(r.set_settings(settings).ok());
    REQUIRE(r.update(pose).ok());
    CHECK(r.unrefined());
    CHECK(r.triangle_count() == tube.triangle_count());
    settings.threshold = -1.0;
    CHECK_FALSE(r.set_settings(settings).ok());
    CHECK(r.settings().max_depth == 0);  // a refused call changes nothing
}

TEST_CASE("reset returns to the input at once and the instance refines again as new") {
    const scenarios::TriangleMesh tube = scenarios::make_tube(0.5, 4.0, 24, 16);
    const auto rig = test::make_rig(tube, {5, 10, 5});
    const latticeskin::Vector<glm::vec3> pose = bent(rig->lattice, quarter_turn);
    refine::RefineOptions options;
    options.threshold = 5e-5;
    refine::RefineInstance r = make(*rig->mesh, options);
    REQUIRE(r.update(pose).ok());
    const auto refined = geometric_triangles(r);
    r.reset();
    CHECK(r.unrefined());
    CHECK(r.triangle_count() == tube.triangle_count());
    REQUIRE(r.update(pose).ok());
    CHECK(geometric_triangles(r) == refined);
}
