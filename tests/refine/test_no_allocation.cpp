// No allocation per frame: after create(), update() and deform_vertices() never call operator
// new, however much they refine and coarsen. tests/support/allocation_counter.cpp counts them.
#include <cmath>
#include <cstdlib>

#include <doctest/doctest.h>

#include <latticeskin/refine/refine_instance.h>
#include <latticeskin/scenarios/bend.h>

#include "allocation_counter.h"
#include "refine_checks.h"

using namespace latticeskin;

TEST_CASE("update and deform_output allocate nothing once the instance exists") {
    const scenarios::TriangleMesh meshes[] = {
        scenarios::make_box(glm::dvec3(-1.0), glm::dvec3(1.0), {2, 2, 2}),
        scenarios::make_uv_sphere(1.0, 16, 8),
    };
    for (const scenarios::TriangleMesh& m : meshes) {
        const auto rig = test::make_rig(m, {6, 6, 6});
        for (const refine::BoundaryPolicy policy :
             {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
            refine::RefineOptions options;
            options.threshold = 5e-4;
            options.boundary = policy;
            // Budgets and slabs too: the resubdivide runs look at one slab of two per update.
            options.evaluation_budget = policy == refine::BoundaryPolicy::split ? 0 : 512;
            options.sweep_period = policy == refine::BoundaryPolicy::split ? 1 : 2;
            Result<refine::RefineInstance> instance =
                refine::RefineInstance::create(*rig->mesh, options);
            REQUIRE(instance.ok());
            // Everything a frame needs, allocated before the frames.
            const lattice::Aabb& region = rig->lattice.region_bounds();
            scenarios::Bend bend;
            bend.begin = region.min.y;
            bend.end = region.max.y;
            bend.pivot = 0.5 * (region.min.x + region.max.x);
            std::vector<glm::vec3> points(rig->lattice.rest_points().size());
            const std::size_t most = instance->vertex_capacity();
            std::vector<glm::vec3> positions(most), normals(most);
            std::uint64_t splits = 0, merges = 0;

            const long before = test::allocation_count();
            // The bend and back, then still frames (merges across slabs take a look per level).
            for (int frame = 0; frame <= 80; ++frame) {
                bend.angle = frame < 60 ? 1.6 * std::sin(3.14159265358979 * frame / 30.0) : 0.0;
                scenarios::bend_points(bend, rig->lattice.rest_points(), points);
                if (!instance->update(points).ok()) break;
                const std::size_t n = instance->vertex_count();
                if (!refine::deform_output(*instance, points, std::span(positions).first(n),
                                           std::span(normals).first(n))
                         .ok())
                    break;
                splits += instance->stats().splits;
                merges += instance->stats().merges;
            }
            const long during = test::allocation_count() - before;
            CHECK(during == 0);
            CHECK(splits > 100);
            CHECK(merges > 100);
            CHECK(instance->triangle_count() == m.triangle_count());  // ends at rest
        }
    }
}
