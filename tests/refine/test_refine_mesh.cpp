// The shared refine mesh: welding, adjacency, root states, centroid embeddings, validation, and
// the checks a loaded mesh passes (RefineMeshAccess::assemble, what bake loading relies on).
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include <glm/geometric.hpp>

#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/refine_mesh_builder.h>
#include <latticeskin/refine/refine_mesh.h>

#include "refine_checks.h"
#include "refine_mesh_access.h"

using namespace latticeskin;
using latticeskin::scenarios::TriangleMesh;

namespace {

bool contains(const std::string& text, const char* part) {
    return text.find(part) != std::string::npos;
}

lattice::Lattice unit_lattice() {
    Result<lattice::Lattice> lattice =
        offline::make_box_lattice({glm::dvec3(-0.5), glm::dvec3(1.5)}, {5, 5, 5});
    REQUIRE(lattice.ok());
    return std::move(*lattice);
}

}  // namespace

TEST_CASE("a cube with per-face corners welds to 8 vertices and 18 edges, 12 of them seams") {
    const TriangleMesh cube = scenarios::make_box(glm::dvec3(0.0), glm::dvec3(1.0));
    REQUIRE(cube.positions.size() == 24);
    const lattice::Lattice lattice = unit_lattice();
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(lattice, cube.input(), "cube");
    REQUIRE(mesh.ok());
    const refine::RefineMeshStats& stats = mesh->stats();
    CHECK(stats.triangles == 12);
    CHECK(stats.corners == 24);
    CHECK(stats.welded_vertices == 8);
    CHECK(stats.interior_edges == 18);  // 12 cube edges + 6 face diagonals
    CHECK(stats.seam_edges == 12);      // the cube edges: each side has its own corners
    CHECK(stats.boundary_edges == 0);
    CHECK(stats.non_manifold_edges == 0);
    CHECK(stats.roots_by_state[0] == 12);
    CHECK(mesh->diagonal() == doctest::Approx(std::sqrt(3.0)));
    CHECK(mesh->rest_affine());

    const auto roots = mesh->roots();
    for (std::uint32_t t = 0; t < roots.size(); ++t) {
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t n = roots[t].neighbours[e];
            REQUIRE(n != refine::no_neighbour);
            const int ne = roots[t].neighbour_edges[e];
            CHECK(roots[n].neighbours[ne] == t);
            CHECK(roots[n].neighbour_edges[ne] == e);
            // Same welded ends, opposite directions.
            const auto w = mesh->welded_ids();
            CHECK(w[roots[t].corners[e]] == w[roots[n].corners[(ne + 1) % 3]]);
            CHECK(w[roots[t].corners[(e + 1) % 3]] == w[roots[n].corners[ne]]);
        }
    }
    // Welded corners share one embedding, bit for bit, and keep their own normal and UV.
    const auto corners = mesh->corners();
    for (std::uint32_t a = 0; a < corners.size(); ++a) {
        for (std::uint32_t b = 0; b < corners.size(); ++b) {
            if (mesh->welded_ids()[a] != mesh->welded_ids()[b]) continue;
            CHECK(corners[a].embedding.cell == corners[b].embedding.cell);
            CHECK(corners[a].embedding.stu == corners[b].embedding.stu);
            CHECK(corners[a].rest_normal == glm::vec3(cube.normals[a]));
        }
    }
}

TEST_CASE("root centroids are embedded: Eq. 1 at the rest control points gives the centroid") {
    const TriangleMesh sphere = scenarios::make_uv_sphere(0.3, 12, 6);
    Result<lattice::Lattice> lattice =
        offline::make_twisted_lattice({6, 6, 6}, {glm::dvec3(1.2, 1.2, 1.2), 0.8});
    REQUIRE(lattice.ok());
    TriangleMesh moved = sphere;
    for (glm::vec3& p : moved.positions)
        p += glm::vec3(0.0f, 0.0f, 0.6f);  // into the twisted box (z from 0 to 1.2)
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(*lattice, moved.input(), "sphere");
    REQUIRE(mesh.ok());
    CHECK_FALSE(mesh->rest_affine());
    for (const refine::RootTriangle& root : mesh->roots()) {
        REQUIRE(root.state == refine::RootState::refinable);
        glm::dvec3 centroid(0.0);
        for (const std::uint32_t c : root.corners)
            centroid += glm::dvec3(moved.positions[c]) / 3.0;
        const lattice::EmbeddingD e{root.centroid.cell, glm::dvec3(root.centroid.stu)};
        const glm::dvec3 mapped = lattice::evaluate_ffd(lattice->dims(), lattice->rest_points(), e);
        CHECK(glm::length(mapped - centroid) < 1e-5);
        CHECK(root.spread > 0.0f);
    }
}

TEST_CASE("an open tube has its rims as boundary edges") {
    const TriangleMesh tube = scenarios::make_tube(0.5, 1.0, 12, 4);
    const lattice::Lattice lattice = unit_lattice();
    TriangleMesh moved = tube;
    for (glm::vec3& p : moved.positions)
        p += glm::vec3(0.5f);
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(lattice, moved.input(), "tube");
    REQUIRE(mesh.ok());
    CHECK(mesh->stats().boundary_edges == 24);
    CHECK(mesh->stats().seam_edges == 4);  // the UV seam along the tube
    CHECK(mesh->stats().welded_vertices == 12 * 5);
}

TEST_CASE("degenerate, non-manifold, outside and disabled triangles are never refined") {
    const TriangleMesh m = test::mixed_mesh();
    latticeskin::Vector<std::uint8_t> refinable(m.triangle_count(), 1);
    refinable[2] = 0;  // triangle 2: disabled by the caller
    const lattice::Lattice lattice = unit_lattice();
    refine::RefineMeshInput in = m.input();
    in.refinable = refinable;
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(lattice, in, "mixed");
    REQUIRE(mesh.ok());
    const auto roots = mesh->roots();
    REQUIRE(roots.size() == 9);
    // Edge ab carries triangles 0, 6 and 8 (the repeated-corner triangle 4 takes no part).
    CHECK(roots[0].state == refine::RootState::non_manifold);
    CHECK(roots[6].state == refine::RootState::non_manifold);
    CHECK(roots[8].state == refine::RootState::non_manifold);
    CHECK(roots[0].neighbours[0] == refine::no_neighbour);
    CHECK(roots[1].state == refine::RootState::refinable);
    CHECK(roots[2].state == refine::RootState::disabled);
    CHECK(roots[3].state == refine::RootState::refinable);
    CHECK(roots[4].state == refine::RootState::degenerate);
    CHECK(roots[4].neighbours[0] == refine::no_neighbour);
    CHECK(roots[4].neighbours[1] == refine::no_neighbour);
    CHECK(roots[5].state == refine::RootState::degenerate);
    CHECK(roots[7].state == refine::RootState::outside);
    CHECK(mesh->stats().outside_corners == 1);
    CHECK(mesh->stats().non_manifold_edges == 1);
    CHECK(mesh->stats().roots_by_state[static_cast<int>(refine::RootState::degenerate)] == 2);
    // The collinear triangle lies along edge de of triangle 2 and links to it, though it runs
    // that edge in the same direction.
    CHECK(roots[5].neighbours[2] == 2);
    CHECK(roots[2].neighbours[0] == 5);
    // The outside triangle links to triangle 1 across bd.
    CHECK(roots[7].neighbours[2] == 1);
}

TEST_CASE("invalid input is reported with the mesh name and the element") {
    const TriangleMesh cube = scenarios::make_box(glm::dvec3(0.0), glm::dvec3(1.0));
    const lattice::Lattice lattice = unit_lattice();
    {
        TriangleMesh bad = cube;
        bad.positions[3].y = std::nanf("");
        Result<refine::RefineMesh> mesh =
            offline::build_refine_mesh(lattice, bad.input(), "cube.gltf");
        REQUIRE_FALSE(mesh.ok());
        CHECK(contains(mesh.status().message(), "cube.gltf: positions[3] is not finite"));
    }
    {
        TriangleMesh bad = cube;
        bad.indices[5] = 24;
        Result<refine::RefineMesh> mesh =
            offline::build_refine_mesh(lattice, bad.input(), "cube.gltf");
        REQUIRE_FALSE(mesh.ok());
        CHECK(contains(mesh.status().message(), "indices[5] = 24 out of range (24 corners)"));
    }
    {
        TriangleMesh bad = cube;
        bad.indices.pop_back();
        CHECK(contains(offline::build_refine_mesh(lattice, bad.input(), "m").status().message(),
                       "not a multiple of 3"));
        bad = cube;
        bad.normals.pop_back();
        CHECK(contains(offline::build_refine_mesh(lattice, bad.input(), "m").status().message(),
                       "23 normals, expected 24"));
    }
    {
        // Embeddings that do not map to the positions.
        latticeskin::Vector<lattice::Embedding> embeddings(cube.positions.size());
        REQUIRE(lattice::embed_points(lattice, cube.positions, embeddings).ok());
        embeddings[7].stu.x = std::min(1.0f, embeddings[7].stu.x + 0.25f);
        refine::RefineMeshInput in = cube.input();
        in.embeddings = embeddings;
        Result<refine::RefineMesh> mesh = offline::build_refine_mesh(lattice, in, "m");
        REQUIRE_FALSE(mesh.ok());
        CHECK(contains(mesh.status().message(), "m: embeddings[7] maps to a point"));
        embeddings[7].cell = 1000;
        CHECK(contains(offline::build_refine_mesh(lattice, in, "m").status().message(),
                       "embeddings[7]: cell 1000"));
    }
    {
        refine::RefineMeshInput in = cube.input();
        const std::uint8_t flags[3] = {1, 1, 1};
        in.refinable = flags;
        CHECK(contains(offline::build_refine_mesh(lattice, in, "m").status().message(),
                       "3 refinable flags, expected 12"));
    }
}

TEST_CASE("assemble rebuilds a built mesh from its topology and refuses any it could not build") {
    const TriangleMesh m = test::mixed_mesh();
    latticeskin::Vector<std::uint8_t> refinable(m.triangle_count(), 1);
    refinable[2] = 0;
    const lattice::Lattice lattice = unit_lattice();
    latticeskin::Vector<lattice::Embedding> embeddings(m.positions.size());
    REQUIRE(lattice::embed_points(lattice, m.positions, embeddings).ok());
    refine::RefineMeshInput in = m.input();
    in.refinable = refinable;
    in.embeddings = embeddings;
    Result<refine::RefineMesh> built = offline::build_refine_mesh(lattice, in, "mixed");
    REQUIRE(built.ok());
    const latticeskin::Vector<std::uint32_t> ids(built->welded_ids().begin(),
                                                 built->welded_ids().end());
    const latticeskin::Vector<refine::RootTriangle> roots(built->roots().begin(),
                                                          built->roots().end());
    const refine::RefineMeshStats& stats = built->stats();
    using refine::detail::RefineMeshAccess;
    const auto assemble = [&](latticeskin::Vector<std::uint32_t> w,
                              latticeskin::Vector<refine::RootTriangle> r) {
        return RefineMeshAccess::assemble(lattice, in, std::move(w), std::move(r),
                                          stats.boundary_edges, stats.non_manifold_edges, "m");
    };

    // What the build decided is all it takes: the same mesh, derived data included.
    Result<refine::RefineMesh> again = assemble(ids, roots);
    REQUIRE_MESSAGE(again.ok(), again.status().message());
    CHECK(again->stats().interior_edges == stats.interior_edges);
    CHECK(again->stats().seam_edges == stats.seam_edges);
    CHECK(again->stats().roots_by_state == stats.roots_by_state);
    CHECK(again->stats().outside_corners == stats.outside_corners);
    CHECK(again->diagonal() == built->diagonal());
    for (std::size_t t = 0; t < roots.size(); ++t) {
        CHECK(again->roots()[t].spread == roots[t].spread);
        CHECK(again->roots()[t].neighbours == roots[t].neighbours);
    }
    for (std::size_t c = 0; c < ids.size(); ++c) {
        CHECK(again->corners()[c].lattice_normal == built->corners()[c].lattice_normal);
    }

    const auto refused = [&](latticeskin::Vector<std::uint32_t> w,
                             latticeskin::Vector<refine::RootTriangle> r) {
        Result<refine::RefineMesh> mesh = assemble(std::move(w), std::move(r));
        REQUIRE_FALSE(mesh.ok());
        CHECK(mesh.status().code() == StatusCode::invalid_data);
        return mesh.status().message();
    };
    {
        latticeskin::Vector<std::uint32_t> w = ids;
        w[0] = w[1] == w[0] ? w[2] : w[1];  // another vertex, at another position
        CHECK(contains(refused(w, roots), "m: corner "));
    }
    {
        latticeskin::Vector<refine::RootTriangle> r = roots;
        r[1].neighbours[0] = refine::no_neighbour;  // its neighbour still names it
        r[1].neighbour_edges[0] = 0;
        CHECK(contains(refused(ids, r), "does not link back"));
        r = roots;
        r[1].neighbour_edges[0] = (r[1].neighbour_edges[0] + 1) % 3;
        CHECK(contains(refused(ids, r), "does not link back"));
    }
    {
        latticeskin::Vector<refine::RootTriangle> r = roots;
        r[1].state = refine::RootState::degenerate;
        r[1].centroid = {};
        CHECK(refused(ids, r) == "m: roots[1] is degenerate, but its corners make it refinable");
        r = roots;
        r[2].state = refine::RootState::refinable;  // disabled by the caller's flags
        CHECK(contains(refused(ids, r),
                       "m: roots[2] is refinable, but its corners make it "
                       "disabled"));
    }
    {
        latticeskin::Vector<refine::RootTriangle> r = roots;
        r[1].centroid.stu = glm::vec3(1.0f) - r[1].centroid.stu;  // elsewhere in its cell
        CHECK(contains(refused(ids, r), "m: roots[1]: the centroid embedding"));
        r = roots;
        r[2].centroid = r[1].centroid;  // a disabled triangle has none
        CHECK(refused(ids, r) == "m: roots[2] is disabled but has a centroid embedding");
        r = roots;
        r[4].neighbour_edges[0] = 1;  // no neighbour there
        CHECK(contains(refused(ids, r), "m: roots[4]: edge 0 has no neighbour"));
    }
}
