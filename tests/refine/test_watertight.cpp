// Closed meshes stay closed under refinement: after each of 50 random smooth deformations every
// welded edge has exactly two triangles, using it in opposite directions, no vertex lies inside
// another triangle's edge, and the triangles tile exactly the input's rest surface.
#include <cstdio>
#include <random>
#include <string>

#include <doctest/doctest.h>

#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/refine_mesh_builder.h>
#include <latticeskin/refine/refine_instance.h>

#include "refine_checks.h"

using namespace latticeskin;
using latticeskin::scenarios::TriangleMesh;

namespace {

struct Closed {
    std::string name;
    TriangleMesh mesh;
};

std::vector<Closed> closed_meshes() {
    return {
        {"cube", scenarios::make_box(glm::dvec3(-1.0), glm::dvec3(1.0), {2, 2, 2})},
        {"sphere", scenarios::make_uv_sphere(1.0, 16, 8)},
        {"torus", scenarios::make_torus(1.0, 0.4, 16, 8)},
    };
}

struct Totals {
    std::uint64_t splits = 0, merges = 0, closure_splits = 0, forced_splits = 0;
    std::uint32_t max_level = 0;
    std::uint32_t refined_poses = 0;
};

// 50 deformations in sequence (so refinement and coarsening both happen), each checked.
Totals run_deformations(const lattice::Lattice& lattice, const refine::RefineMesh& mesh,
                        double expected_area, long expected_euler, refine::BoundaryPolicy policy,
                        std::uint64_t seed, std::uint32_t period = 1) {
    refine::RefineOptions options;
    options.sweep_period = period;
    options.threshold = 1e-3;
    options.max_depth = 3;
    options.boundary = policy;
    options.triangle_budget = 40 * mesh.triangle_count();
    Result<refine::RefineInstance> made = refine::RefineInstance::create(mesh, options);
    REQUIRE(made.ok());
    refine::RefineInstance& instance = *made;
    std::mt19937_64 rng(seed);
    Totals totals;
    for (int pose = 0; pose < 50; ++pose) {
        const std::vector<glm::vec3> points = test::random_smooth_deformation(rng, lattice, 0.06);
        REQUIRE(instance.update(points).ok());
        const refine::RefineStats& stats = instance.stats();
        totals.splits += stats.splits;
        totals.merges += stats.merges;
        totals.closure_splits += stats.closure_splits;
        totals.forced_splits += stats.forced_splits;
        totals.max_level = std::max(totals.max_level, stats.max_level);
        if (instance.triangle_count() > mesh.triangle_count()) ++totals.refined_poses;

        const test::Topology t =
            test::check_topology(test::output_vertices(instance), instance.indices());
        CAPTURE(pose);
        REQUIRE(t.triangles == instance.triangle_count());
        CHECK(t.edges_not_two == 0);
        CHECK(t.repeated_directed == 0);
        CHECK(t.t_junctions == 0);
        CHECK(t.degenerate == 0);
        CHECK(t.area == doctest::Approx(expected_area).epsilon(1e-5));
        // Euler characteristic of the welded surface is the input's: V - E + F.
        CHECK(t.euler() == expected_euler);
        CHECK(t.triangles <= options.triangle_budget);
        if (t.edges_not_two != 0 || t.t_junctions != 0) break;
    }
    return totals;
}

}  // namespace

TEST_CASE("closed meshes stay watertight under 50 random smooth deformations, both policies") {
    for (const Closed& closed : closed_meshes()) {
        const auto rig = test::make_rig(closed.mesh, {6, 6, 6});
        const double area = test::rest_area(closed.mesh);
        // The input itself is closed.
        const test::Topology input =
            test::check_topology(rig->mesh->corners(), closed.mesh.indices);
        REQUIRE(input.edges_not_two == 0);
        CHECK(input.euler() == (closed.name == "torus" ? 0 : 2));  // genus 1 and 0
        for (const refine::BoundaryPolicy policy :
             {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
            CAPTURE(closed.name);
            const std::string policy_name = to_string(policy);
            CAPTURE(policy_name);
            const Totals totals =
                run_deformations(rig->lattice, *rig->mesh, area, input.euler(), policy, 7);
            std::printf(
                "watertight %-6s %-11s: %llu splits (%llu forced, %llu boundary), %llu "
                "merges, deepest level %u, %u of 50 poses refined\n",
                closed.name.c_str(), to_string(policy),
                static_cast<unsigned long long>(totals.splits),
                static_cast<unsigned long long>(totals.forced_splits),
                static_cast<unsigned long long>(totals.closure_splits),
                static_cast<unsigned long long>(totals.merges), totals.max_level,
                totals.refined_poses);
            // The deformations really refine, to the maximum depth, and coarsen again.
            CHECK(totals.refined_poses >= 40);
            CHECK(totals.max_level >= 2);
            CHECK(totals.merges > 0);
            CHECK(totals.forced_splits > 0);
            if (policy == refine::BoundaryPolicy::resubdivide) CHECK(totals.closure_splits > 0);
            if (policy == refine::BoundaryPolicy::split) CHECK(totals.closure_splits == 0);
        }
    }
}

TEST_CASE("watertight when each update looks at one slab of the lattice (sweep period 3)") {
    for (const Closed& closed : closed_meshes()) {
        const auto rig = test::make_rig(closed.mesh, {6, 6, 7});
        const test::Topology input =
            test::check_topology(rig->mesh->corners(), closed.mesh.indices);
        for (const refine::BoundaryPolicy policy :
             {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
            CAPTURE(closed.name);
            const Totals totals =
                run_deformations(rig->lattice, *rig->mesh, test::rest_area(closed.mesh),
                                 input.euler(), policy, 13, 3);
            CHECK(totals.refined_poses >= 40);
            CHECK(totals.merges > 0);
        }
    }
}

TEST_CASE("watertight in a lattice that is not a box (criterion evaluated exactly everywhere)") {
    const TriangleMesh sphere = scenarios::make_uv_sphere(0.5, 16, 8);
    Result<lattice::Lattice> lattice =
        offline::make_bulged_lattice({7, 7, 7}, {glm::dvec3(1.0), 0.6});
    REQUIRE(lattice.ok());
    Result<refine::RefineMesh> mesh =
        offline::build_refine_mesh(*lattice, sphere.input(), "sphere");
    REQUIRE(mesh.ok());
    REQUIRE_FALSE(mesh->rest_affine());
    CHECK(mesh->stats().outside_corners == 0);
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        const std::string policy_name = to_string(policy);
        CAPTURE(policy_name);
        const Totals totals =
            run_deformations(*lattice, *mesh, test::rest_area(sphere), 2, policy, 11);
        CHECK(totals.refined_poses >= 40);
        CHECK(totals.merges > 0);
    }
}
