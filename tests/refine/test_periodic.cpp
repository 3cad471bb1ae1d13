// Refinement on a lattice that wraps (a cylinder lattice, lattice/generators.h): a torus around
// the cylinder's axis crosses the periodic seam. It stays watertight under random smooth
// deformations, and a motion of only the control points at the seam refines the triangles on
// both sides of it exactly as a fresh instance does (which counts every cell as moved).
#include <algorithm>
#include <array>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <doctest/doctest.h>

#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/refine_mesh_builder.h>
#include <latticeskin/refine/refine_instance.h>

#include "refine_checks.h"

using namespace latticeskin;

namespace {

// 12 angular cells, the seam along +x (the world axis least aligned with z).
lattice::Lattice cylinder() {
    Result<lattice::Lattice> made =
        offline::make_cylinder_lattice({5, 12, 5}, {{0.0, 0.0, -0.3}, {0.0, 0.0, 0.3}, 0.7, 1.3});
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::move(made).value();
}

refine::RefineOptions options_for(const refine::RefineMesh& mesh, refine::BoundaryPolicy policy) {
    refine::RefineOptions options;
    options.threshold = 1e-3;
    options.max_depth = 3;
    options.boundary = policy;
    options.triangle_budget = 40 * mesh.triangle_count();
    return options;
}

// The refined output as a set of triangles of rest positions (order-free).
using Triangle = std::array<std::tuple<float, float, float>, 3>;
std::multiset<Triangle> triangles_of(const refine::RefineInstance& instance) {
    std::multiset<Triangle> out;
    const std::vector<refine::RefineVertex> vertices = test::output_vertices(instance);
    const auto indices = instance.indices();
    for (std::size_t t = 0; t < instance.triangle_count(); ++t) {
        Triangle tri;
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = vertices[indices[3 * t + k]].rest_position;
            tri[k] = {p.x, p.y, p.z};
        }
        std::sort(tri.begin(), tri.end());
        out.insert(tri);
    }
    return out;
}

}  // namespace

TEST_CASE("a torus across the seam of a cylinder lattice stays watertight, both policies") {
    const lattice::Lattice lattice = cylinder();
    const scenarios::TriangleMesh torus = scenarios::make_torus(1.0, 0.2, 24, 8);
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(lattice, torus.input(), "torus");
    REQUIRE_MESSAGE(mesh.ok(), mesh.status().message());
    CHECK_FALSE(mesh->rest_affine());
    CHECK(mesh->stats().outside_corners == 0);
    const double area = test::rest_area(torus);
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        const std::string policy_name = to_string(policy);
        CAPTURE(policy_name);
        Result<refine::RefineInstance> made =
            refine::RefineInstance::create(*mesh, options_for(*mesh, policy));
        REQUIRE(made.ok());
        std::mt19937_64 rng(31);
        std::uint64_t splits = 0, merges = 0;
        for (int pose = 0; pose < 30; ++pose) {
            CAPTURE(pose);
            const std::vector<glm::vec3> points =
                test::random_smooth_deformation(rng, lattice, 0.04);
            REQUIRE(made->update(points).ok());
            splits += made->stats().splits;
            merges += made->stats().merges;
            const test::Topology t =
                test::check_topology(test::output_vertices(*made), made->indices());
            CHECK(t.edges_not_two == 0);
            CHECK(t.repeated_directed == 0);
            CHECK(t.t_junctions == 0);
            CHECK(t.area == doctest::Approx(area).epsilon(1e-5));
            if (t.edges_not_two != 0 || t.t_junctions != 0) break;
        }
        CHECK(splits > 0);
        CHECK(merges > 0);
    }
}

TEST_CASE("moving only the control points at the seam refines both sides like a fresh instance") {
    const lattice::Lattice lattice = cylinder();
    const lattice::LatticeDims& dims = lattice.dims();
    const scenarios::TriangleMesh torus = scenarios::make_torus(1.0, 0.2, 24, 8);
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(lattice, torus.input(), "torus");
    REQUIRE(mesh.ok());
    const refine::RefineOptions options = options_for(*mesh, refine::BoundaryPolicy::split);

    // A bump of the three angular layers around the seam (j = ny-1, 0, 1): outward, most in the
    // middle one; every other control point stays where it is.
    latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float(), bumped = rest;
    std::size_t moved = 0;
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j : {dims.ny - 1, 0u, 1u}) {
            for (std::uint32_t i = 0; i < dims.nx; ++i) {
                glm::vec3& p = bumped[dims.point_index(i, j, k)];
                p += glm::vec3(p.x, p.y, 0.0f) * (j == 0 ? 0.25f : 0.1f);
                ++moved;
            }
        }
    }
    REQUIRE(moved < rest.size());

    Result<refine::RefineInstance> incremental = refine::RefineInstance::create(*mesh, options);
    Result<refine::RefineInstance> fresh = refine::RefineInstance::create(*mesh, options);
    REQUIRE(incremental.ok());
    REQUIRE(fresh.ok());
    REQUIRE(incremental->update(rest).ok());
    CHECK(incremental->triangle_count() == mesh->triangle_count());
    REQUIRE(incremental->update(bumped).ok());
    REQUIRE(fresh->update(bumped).ok());
    CHECK(incremental->triangle_count() > mesh->triangle_count());
    CHECK(incremental->triangle_count() == fresh->triangle_count());
    CHECK(triangles_of(*incremental) == triangles_of(*fresh));

    // New vertices on both sides of the seam (y < 0 and y > 0 near +x).
    int below = 0, above = 0;
    const std::vector<refine::RefineVertex> vertices = test::output_vertices(*incremental);
    for (std::size_t v = mesh->corner_count(); v < vertices.size(); ++v) {
        const glm::vec3& p = vertices[v].rest_position;
        if (p.x < 0.8f) continue;
        below += p.y < -1e-3f;
        above += p.y > 1e-3f;
    }
    CHECK(below > 0);
    CHECK(above > 0);
}
