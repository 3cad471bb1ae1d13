// Per-frame refinement: no refinement at rest or under affine motion, reversibility,
// concentration where the lattice bends, hysteresis, dirty ranges, limits, the hooks for
// triangles that must not refine, vertices outside the lattice, degenerate triangles and seams.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include <doctest/doctest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/refine_mesh_builder.h>
#include <latticeskin/refine/refine_instance.h>
#include <latticeskin/scenarios/bend.h>

#include "refine_checks.h"

using namespace latticeskin;
using latticeskin::scenarios::TriangleMesh;

namespace {

constexpr double quarter_turn = 1.5707963267948966;

refine::RefineInstance make_instance(const refine::RefineMesh& mesh,
                                     refine::RefineOptions options = {}) {
    Result<refine::RefineInstance> instance = refine::RefineInstance::create(mesh, options);
    REQUIRE(instance.ok());
    return std::move(*instance);
}

// The control points bent about their region's middle third along y (toward x).
std::vector<glm::vec3> bent(const lattice::Lattice& lattice, double angle, double begin = 0.0,
                            double end = 1.0) {
    const lattice::Aabb& region = lattice.region_bounds();
    scenarios::Bend bend;
    bend.angle = angle;
    bend.begin = region.min.y + begin * region.extent().y;
    bend.end = region.min.y + end * region.extent().y;
    bend.pivot = 0.5 * (region.min.x + region.max.x);
    std::vector<glm::vec3> points(lattice.rest_points().size());
    scenarios::bend_points(bend, lattice.rest_points(), points);
    return points;
}

std::multiset<std::array<std::uint32_t, 3>> triangle_set(std::span<const std::uint32_t> indices) {
    std::multiset<std::array<std::uint32_t, 3>> set;
    for (std::size_t t = 0; t < indices.size() / 3; ++t) {
        std::array<std::uint32_t, 3> tri = {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
        std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
        set.insert(tri);
    }
    return set;
}

glm::dvec3 rest_centroid(const refine::RefineInstance& instance, std::size_t t) {
    glm::dvec3 c(0.0);
    for (int k = 0; k < 3; ++k)
        c += glm::dvec3(instance.vertex(instance.indices()[3 * t + k]).rest_position) / 3.0;
    return c;
}

}  // namespace

TEST_CASE("an undeformed lattice refines nothing, nor does an affine motion of it") {
    const TriangleMesh meshes[] = {
        scenarios::make_box(glm::dvec3(-1.0), glm::dvec3(1.0)),
        scenarios::make_bookcase(),
        scenarios::make_uv_sphere(1.0, 24, 12),
    };
    for (const TriangleMesh& m : meshes) {
        const auto rig = test::make_rig(m, {5, 7, 5});
        refine::RefineOptions options;
        options.threshold = 1e-5;  // tiny: any non-affinity would show
        refine::RefineInstance instance = make_instance(*rig->mesh, options);
        REQUIRE(instance.update(test::rest_points(rig->lattice)).ok());
        CHECK(instance.stats().splits == 0);
        CHECK(instance.triangle_count() == m.triangle_count());
        CHECK(triangle_set(instance.indices()) == triangle_set(m.indices));
        // The cell bound proves it without evaluating Eq. 1 at a single centroid.
        CHECK(instance.stats().evaluated_nodes == 0);

        // A rotation, a uniform scale and a shear with a translation: still affine.
        const glm::dmat3 a = glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.7, glm::dvec3(1, 2, 3))) *
                             glm::dmat3(1.3, 0.2, 0.0, 0.0, 1.3, 0.1, 0.0, 0.0, 1.3);
        std::vector<glm::vec3> points;
        for (const glm::dvec3& p : rig->lattice.rest_points())
            points.emplace_back(a * p + glm::dvec3(4.0, -2.0, 1.0));
        REQUIRE(instance.update(points).ok());
        CHECK(instance.stats().splits == 0);
        CHECK(instance.triangle_count() == m.triangle_count());
        CHECK(instance.stats().evaluated_nodes == 0);
    }
}

TEST_CASE("reversible: bend, then back to rest, returns exactly to the input") {
    const TriangleMesh meshes[] = {
        scenarios::make_box(glm::dvec3(-0.5, -2.0, -0.5), glm::dvec3(0.5, 2.0, 0.5), {1, 4, 1}),
        scenarios::make_tube(0.5, 4.0, 24, 16),
    };
    for (const TriangleMesh& m : meshes) {
        const auto rig = test::make_rig(m, {5, 10, 5});
        for (const refine::BoundaryPolicy policy :
             {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
            const std::string policy_name = to_string(policy);
            CAPTURE(policy_name);
            refine::RefineOptions options;
            options.threshold = 5e-5;
            options.boundary = policy;
            options.triangle_budget = 64 * m.triangle_count();
            refine::RefineInstance instance = make_instance(*rig->mesh, options);
            const auto rest = test::rest_points(rig->lattice);
            REQUIRE(instance.update(rest).ok());
            // Straight to the bend and back in one update each...
            REQUIRE(instance.update(bent(rig->lattice, quarter_turn)).ok());
            const std::uint32_t refined = instance.triangle_count();
            CHECK(refined > 3 * m.triangle_count());
            CHECK(instance.stats().max_level >= 2);
            REQUIRE(instance.update(rest).ok());
            CHECK(instance.triangle_count() == m.triangle_count());
            CHECK(instance.stats().vertices == m.positions.size());
            CHECK(triangle_set(instance.indices()) == triangle_set(m.indices));
            // ... and gradually, there and back.
            for (int frame = 0; frame <= 40; ++frame) {
                const double angle = quarter_turn * std::sin(3.14159265358979 * frame / 40.0);
                REQUIRE(instance.update(bent(rig->lattice, angle)).ok());
                if (frame == 20) CHECK(instance.triangle_count() > m.triangle_count());
            }
            CHECK(instance.triangle_count() == m.triangle_count());
            CHECK(instance.stats().vertices == m.positions.size());
        }
    }
}

TEST_CASE("concentration: a long box bent about its middle refines there, not at its ends") {
    const TriangleMesh box =
        scenarios::make_box(glm::dvec3(-0.5, -5.0, -0.5), glm::dvec3(0.5, 5.0, 0.5), {2, 40, 2});
    const auto rig = test::make_rig(box, {5, 23, 5}, 0.0);
    refine::RefineOptions options;
    options.threshold = 2e-4;
    options.max_depth = 3;
    refine::RefineInstance instance = make_instance(*rig->mesh, options);
    // The bend curves y in [-1, 1]; the B-spline spreads it by two spacings (about 1) each way.
    const lattice::Aabb& region = rig->lattice.region_bounds();
    const double length = region.extent().y;
    const double begin = (-1.0 - region.min.y) / length, end = (1.0 - region.min.y) / length;
    REQUIRE(instance.update(bent(rig->lattice, quarter_turn, begin, end)).ok());

    auto region_of = [](double y) {
        return y < -3.0 ? 0 : y > 3.0 ? 2 : std::abs(y) < 1.5 ? 1 : 3;
    };
    int input[4] = {0, 0, 0, 0}, output[4] = {0, 0, 0, 0};
    for (std::size_t t = 0; t < box.triangle_count(); ++t) {
        double y = 0.0;
        for (int k = 0; k < 3; ++k)
            y += box.positions[box.indices[3 * t + k]].y / 3.0;
        ++input[region_of(y)];
    }
    for (std::size_t t = 0; t < instance.triangle_count(); ++t)
        ++output[region_of(rest_centroid(instance, t).y)];
    MESSAGE("triangles by region (input -> output): low end "
            << input[0] << " -> " << output[0] << ", middle " << input[1] << " -> " << output[1]
            << ", high end " << input[2] << " -> " << output[2]);
    CHECK(output[0] == input[0]);
    CHECK(output[2] == input[2]);
    CHECK(output[1] >= 4 * input[1]);
    CHECK(instance.stats().max_level >= 2);
}

TEST_CASE("a still pose does no work, and hysteresis keeps levels near the threshold") {
    const TriangleMesh tube = scenarios::make_tube(0.5, 4.0, 24, 16);
    const auto rig = test::make_rig(tube, {5, 10, 5});
    refine::RefineOptions options;
    options.threshold = 2e-4;
    options.hysteresis = 0.5;
    refine::RefineInstance instance = make_instance(*rig->mesh, options);
    const auto pose = bent(rig->lattice, 0.6);
    REQUIRE(instance.update(pose).ok());
    const std::uint32_t count = instance.triangle_count();
    REQUIRE(count > tube.triangle_count());
    REQUIRE(instance.update(pose).ok());
    CHECK(instance.stats().moved_cells == 0);
    CHECK(instance.stats().visited_lists == 0);
    CHECK(instance.stats().evaluated_nodes == 0);
    CHECK(instance.triangle_count() == count);
    CHECK(instance.dirty_vertex_ranges().empty());
    CHECK(instance.dirty_index_ranges().empty());

    // Unbending a little lowers every error by a few percent: a triangle just above the
    // threshold would merge without hysteresis (at 0.97 of the angle, errors fall by ~3%),
    // but nothing falls below half the threshold, so nothing merges.
    REQUIRE(instance.update(bent(rig->lattice, 0.6 * 0.97)).ok());
    CHECK(instance.stats().merges == 0);
    CHECK(instance.triangle_count() <= count);
    refine::RefineOptions no_hysteresis = options;
    no_hysteresis.hysteresis = 1.0;
    refine::RefineInstance plain = make_instance(*rig->mesh, no_hysteresis);
    REQUIRE(plain.update(pose).ok());
    REQUIRE(plain.update(bent(rig->lattice, 0.6 * 0.97)).ok());
    CHECK(plain.stats().merges > 0);
}

TEST_CASE("dirty ranges let a renderer keep an exact copy of the output") {
    const TriangleMesh sphere = scenarios::make_uv_sphere(1.0, 16, 8);
    const auto rig = test::make_rig(sphere, {6, 6, 6});
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        refine::RefineOptions options;
        options.threshold = 1e-3;
        options.boundary = policy;
        refine::RefineInstance instance = make_instance(*rig->mesh, options);
        // The renderer uploads the shared corners once, then what each update marks.
        std::vector<refine::RefineVertex> vertex_copy(instance.vertex_capacity());
        std::copy(rig->mesh->corners().begin(), rig->mesh->corners().end(), vertex_copy.begin());
        std::vector<std::uint32_t> index_copy(3 * std::size_t(instance.capacity().triangles));
        std::mt19937_64 rng(5);
        std::size_t uploaded = 0, total = 0;
        for (int frame = 0; frame < 30; ++frame) {
            const auto points = frame % 3 == 2
                                    ? test::rest_points(rig->lattice)
                                    : test::random_smooth_deformation(rng, rig->lattice, 0.05);
            REQUIRE(instance.update(points).ok());
            std::uint32_t last = instance.base_vertex_count();
            for (const refine::IndexRange& r : instance.dirty_vertex_ranges()) {
                REQUIRE(r.begin >= last);
                REQUIRE(r.end > r.begin);
                REQUIRE(r.end <= instance.vertex_count());
                for (std::uint32_t v = r.begin; v < r.end; ++v)
                    vertex_copy[v] = instance.vertex(static_cast<std::uint32_t>(v));
                last = r.end;
            }
            last = 0;
            for (const refine::IndexRange& r : instance.dirty_index_ranges()) {
                REQUIRE(r.begin >= last);
                REQUIRE(r.end <= instance.indices().size());
                std::copy(instance.indices().begin() + r.begin, instance.indices().begin() + r.end,
                          index_copy.begin() + r.begin);
                uploaded += r.end - r.begin;
                last = r.end;
            }
            total += instance.indices().size();
            // Every referenced vertex and every index of the copy matches.
            for (std::size_t i = 0; i < instance.indices().size(); ++i) {
                REQUIRE(index_copy[i] == instance.indices()[i]);
                const refine::RefineVertex &a = vertex_copy[index_copy[i]],
                                           &b = instance.vertex(index_copy[i]);
                REQUIRE(a.rest_position == b.rest_position);
                REQUIRE(a.embedding.stu == b.embedding.stu);
                REQUIRE(a.uv == b.uv);
            }
        }
        MESSAGE(std::string(to_string(policy))
                << ": uploaded " << uploaded << " of " << total << " indices");
        CHECK(uploaded < total);
    }
}

TEST_CASE("the budget, the depth and depth 0 are respected; options are validated") {
    const TriangleMesh tube = scenarios::make_tube(0.5, 4.0, 12, 8);
    const auto rig = test::make_rig(tube, {5, 10, 5});
    const auto pose = bent(rig->lattice, quarter_turn);
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        refine::RefineOptions options;
        options.threshold = 1e-5;
        options.boundary = policy;
        options.triangle_budget = tube.triangle_count() + 100;
        refine::RefineInstance instance = make_instance(*rig->mesh, options);
        REQUIRE(instance.update(pose).ok());
        CHECK(instance.triangle_count() <= options.triangle_budget);
        CHECK(instance.triangle_count() + 6 > options.triangle_budget);  // it filled the budget
        CHECK(instance.stats().refused_budget > 0);
        // On a still pose the refused refinement is not retried: no work at all.
        REQUIRE(instance.update(pose).ok());
        CHECK(instance.stats().visited_lists == 0);
        CHECK(instance.stats().refused_budget == 0);
        // Still conforming: boundary edges only at the tube's two rims, as long as the input's.
        const test::Topology t =
            test::check_topology(test::output_vertices(instance), instance.indices());
        const test::Topology input = test::check_topology(rig->mesh->corners(), tube.indices);
        CHECK(t.t_junctions == 0);
        CHECK(t.repeated_directed == 0);
        CHECK(t.area == doctest::Approx(test::rest_area(tube)).epsilon(1e-5));
        CHECK(t.euler() == input.euler());
        const double low = tube.bounds().min.y, high = tube.bounds().max.y;
        const auto rim_length = [&](const test::Topology& topology) {
            double length = 0.0;
            std::size_t off_rim = 0;
            for (const auto& [a, b] : topology.boundary) {
                const bool on_low = std::abs(a.y - low) < 1e-6 && std::abs(b.y - low) < 1e-6;
                const bool on_high = std::abs(a.y - high) < 1e-6 && std::abs(b.y - high) < 1e-6;
                if (!on_low && !on_high) ++off_rim;
                length += glm::length(glm::dvec3(b - a));
            }
            CHECK(off_rim == 0);
            return length;
        };
        CHECK(input.boundary.size() == 2 * 12);  // two rims of 12 segments
        CHECK(rim_length(t) == doctest::Approx(rim_length(input)).epsilon(1e-6));
    }
    refine::RefineOptions options;
    options.threshold = 1e-6;
    options.max_depth = 2;
    refine::RefineInstance deep = make_instance(*rig->mesh, options);
    REQUIRE(deep.update(pose).ok());
    CHECK(deep.stats().max_level == 2);
    CHECK(deep.triangle_count() <= 16 * tube.triangle_count());
    options.max_depth = 0;
    refine::RefineInstance flat = make_instance(*rig->mesh, options);
    REQUIRE(flat.update(pose).ok());
    CHECK(flat.triangle_count() == tube.triangle_count());

    const refine::RefineMesh& mesh = *rig->mesh;
    auto fails = [&](refine::RefineOptions o) {
        return !refine::RefineInstance::create(mesh, o).ok();
    };
    refine::RefineOptions o;
    o.threshold = 0.0;
    CHECK(fails(o));
    o = {};
    o.hysteresis = 0.0;
    CHECK(fails(o));
    o.hysteresis = 1.5;
    CHECK(fails(o));
    o = {};
    o.max_depth = 13;
    CHECK(fails(o));
    o = {};
    o.triangle_budget = tube.triangle_count() - 1;
    CHECK(fails(o));

    refine::RefineInstance instance = make_instance(mesh);
    std::vector<glm::vec3> points = test::rest_points(rig->lattice);
    points.pop_back();
    CHECK_FALSE(instance.update(points).ok());
    points = test::rest_points(rig->lattice);
    points[7].x = std::numeric_limits<float>::infinity();
    const Status status = instance.update(points);
    REQUIRE_FALSE(status.ok());
    CHECK(status.message().find("control_points[7]") != std::string::npos);
}

TEST_CASE("triangles marked not refinable stay whole but for their neighbours' midpoints") {
    const TriangleMesh tube = scenarios::make_tube(0.5, 4.0, 24, 16);
    Result<lattice::Lattice> lattice = scenarios::fit_box_lattice(tube.bounds(), {5, 10, 5}, 0.05);
    REQUIRE(lattice.ok());
    // The skeletal layer's hook: every triangle touching a "directly skinned" vertex (here the
    // vertices of the tube's middle ring) is marked.
    std::vector<std::uint8_t> refinable(tube.triangle_count(), 1);
    std::uint32_t marked = 0;
    for (std::size_t t = 0; t < tube.triangle_count(); ++t) {
        for (int k = 0; k < 3; ++k) {
            if (std::abs(tube.positions[tube.indices[3 * t + k]].y) < 1e-6f) {
                refinable[t] = 0;
            }
        }
        marked += refinable[t] == 0;
    }
    REQUIRE(marked == 4 * 24);
    refine::RefineMeshInput in = tube.input();
    in.refinable = refinable;
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(*lattice, in, "tube");
    REQUIRE(mesh.ok());
    refine::RefineOptions options;
    options.threshold = 1e-4;
    refine::RefineInstance instance = make_instance(*mesh, options);
    REQUIRE(instance.update(bent(*lattice, quarter_turn)).ok());
    REQUIRE(instance.stats().max_level >= 2);
    // Marked triangles gain no vertex of their own: no output vertex lies strictly inside the
    // marked band |y| < one ring, while the unmarked neighbours refined up to its rims and put
    // their midpoints on them (the band's rim edges).
    const double ring = 4.0 / 16.0;
    std::size_t inside_band = 0, on_rims = 0;
    for (const std::uint32_t v : instance.indices()) {
        if (v < tube.positions.size()) continue;
        const double y = std::abs(instance.vertex(static_cast<std::uint32_t>(v)).rest_position.y);
        if (y < ring - 1e-5) ++inside_band;
        if (std::abs(y - ring) < 1e-6) ++on_rims;
    }
    CHECK(inside_band == 0);
    CHECK(on_rims > 0);
    const test::Topology t =
        test::check_topology(test::output_vertices(instance), instance.indices());
    CHECK(t.t_junctions == 0);
    CHECK(t.repeated_directed == 0);
}

TEST_CASE("corners outside the lattice stay at rest and their triangles never refine") {
    const TriangleMesh tube = scenarios::make_tube(0.5, 4.0, 16, 16);
    // A lattice over the middle half of the tube only.
    Result<lattice::Lattice> lattice = offline::make_box_lattice(
        {glm::dvec3(-0.7, -1.05, -0.7), glm::dvec3(0.7, 1.05, 0.7)}, {5, 8, 5});
    REQUIRE(lattice.ok());
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(*lattice, tube.input(), "tube");
    REQUIRE(mesh.ok());
    const std::uint32_t outside = mesh->stats().outside_corners;
    CHECK(outside == 8 * 17);  // the 8 rings at |y| >= 1.25, 17 corners each
    refine::RefineOptions options;
    options.threshold = 1e-4;
    refine::RefineInstance instance = make_instance(*mesh, options);
    REQUIRE(instance.update(bent(*lattice, quarter_turn)).ok());
    CHECK(instance.triangle_count() > tube.triangle_count());
    std::size_t outside_vertices = 0;
    for (std::size_t i = 0; i < instance.indices().size(); ++i) {
        const refine::RefineVertex& v = instance.vertex(instance.indices()[i]);
        if (!v.embedding.inside()) {
            CHECK(instance.indices()[i] < tube.positions.size());  // an input corner
            ++outside_vertices;
        }
    }
    CHECK(outside_vertices > 0);
    std::vector<glm::vec3> positions(instance.vertex_count()), normals(positions.size());
    REQUIRE(refine::deform_output(instance, bent(*lattice, quarter_turn), positions, normals).ok());
    for (std::size_t v = 0; v < positions.size(); ++v) {
        if (!instance.vertex(static_cast<std::uint32_t>(v)).embedding.inside())
            CHECK(positions[v] == instance.vertex(static_cast<std::uint32_t>(v)).rest_position);
    }
}

TEST_CASE("degenerate triangles give defined results") {
    const TriangleMesh m = test::mixed_mesh();
    Result<lattice::Lattice> lattice =
        offline::make_box_lattice({glm::dvec3(-0.5), glm::dvec3(1.5)}, {6, 6, 6});
    REQUIRE(lattice.ok());
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(*lattice, m.input(), "mixed");
    REQUIRE(mesh.ok());
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        refine::RefineOptions options;
        options.threshold = 1e-4;
        options.boundary = policy;
        refine::RefineInstance instance = make_instance(*mesh, options);
        const auto points = bent(*lattice, quarter_turn);
        REQUIRE(instance.update(points).ok());
        CHECK(instance.triangle_count() > m.triangle_count());
        // The repeated-corner triangle comes out as it went in.
        const auto triangles = triangle_set(instance.indices());
        CHECK(triangles.count({m.indices[12], m.indices[13], m.indices[14]}) == 1);
        // The collinear triangle's pieces all have zero area; nothing else has.
        std::size_t zero_area = 0;
        for (std::size_t t = 0; t < instance.triangle_count(); ++t) {
            glm::dvec3 x[3];
            for (int k = 0; k < 3; ++k)
                x[k] = glm::dvec3(instance.vertex(instance.indices()[3 * t + k]).rest_position);
            const double area = glm::length(glm::cross(x[1] - x[0], x[2] - x[0]));
            if (area < 1e-12) {
                ++zero_area;
                const bool collinear_piece = x[0].y == 1.0 && x[1].y == 1.0 && x[2].y == 1.0;
                const bool repeated = x[0] == x[1] || x[1] == x[2] || x[2] == x[0];
                CHECK((collinear_piece || repeated));
            }
        }
        CHECK(zero_area >= 2);
        std::vector<glm::vec3> positions(instance.vertex_count()), normals(positions.size());
        REQUIRE(refine::deform_output(instance, points, positions, normals).ok());
        for (std::size_t v = 0; v < positions.size(); ++v) {
            CHECK(std::isfinite(positions[v].x + positions[v].y + positions[v].z));
            CHECK(std::isfinite(normals[v].x + normals[v].y + normals[v].z));
        }
        REQUIRE(instance.update(test::rest_points(*lattice)).ok());
        CHECK(instance.triangle_count() == m.triangle_count());
    }
}

TEST_CASE("seams: a cube with per-face UVs refines without cracks, each face keeping its UVs") {
    const TriangleMesh cube = scenarios::make_box(glm::dvec3(-1.0), glm::dvec3(1.0));
    const auto rig = test::make_rig(cube, {6, 6, 6});
    for (const refine::BoundaryPolicy policy :
         {refine::BoundaryPolicy::split, refine::BoundaryPolicy::resubdivide}) {
        refine::RefineOptions options;
        options.threshold = 1e-3;
        options.boundary = policy;
        refine::RefineInstance instance = make_instance(*rig->mesh, options);
        const auto points = bent(rig->lattice, quarter_turn);
        REQUIRE(instance.update(points).ok());
        CHECK(instance.triangle_count() > 10 * cube.triangle_count());
        const test::Topology t =
            test::check_topology(test::output_vertices(instance), instance.indices());
        CHECK(t.edges_not_two == 0);
        CHECK(t.t_junctions == 0);
        CHECK(t.repeated_directed == 0);

        std::vector<glm::vec3> positions(instance.vertex_count()), normals(positions.size());
        REQUIRE(refine::deform_output(instance, points, positions, normals).ok());
        // Output vertices at one rest position deform to one position, bit for bit.
        std::map<std::tuple<float, float, float>, glm::vec3> deformed;
        std::size_t shared = 0;
        for (std::size_t i = 0; i < instance.indices().size(); ++i) {
            const std::uint32_t v = instance.indices()[i];
            const glm::vec3 r = instance.vertex(static_cast<std::uint32_t>(v)).rest_position;
            const auto [it, added] = deformed.emplace(std::make_tuple(r.x, r.y, r.z), positions[v]);
            if (!added) {
                CHECK(it->second == positions[v]);
                ++shared;
            }
        }
        CHECK(shared > 0);
        // UVs are interpolated per face: on face (axis, side) uv is the affine map of the two
        // other coordinates that make_box uses, exactly representable by midpoints.
        for (std::size_t i = 0; i < instance.indices().size(); ++i) {
            const refine::RefineVertex& v = instance.vertex(instance.indices()[i]);
            int axis = 0;
            for (int a = 0; a < 3; ++a) {
                if (std::abs(v.rest_normal[a]) > 0.5f) axis = a;
            }
            const int b = (axis + 1) % 3, c = (axis + 2) % 3;
            CHECK(v.uv.x == doctest::Approx(0.5 * (v.rest_position[b] + 1.0)).epsilon(1e-6));
            CHECK(v.uv.y == doctest::Approx(0.5 * (v.rest_position[c] + 1.0)).epsilon(1e-6));
        }
    }
}

TEST_CASE("a second uv set and vertex colours reach midpoints as the means of their edge's ends") {
    // Both are affine functions of the rest position, which midpoints (rest midpoints of their
    // edge) therefore reproduce; a mesh without them holds and emits none.
    const TriangleMesh sphere = scenarios::make_uv_sphere(1.0, 16, 8);
    const auto uv1_at = [](const glm::vec3& p) {
        return glm::vec2(0.25f * p.x + 0.5f, 0.5f - 0.25f * p.z);
    };
    const auto color_at = [](const glm::vec3& p) {
        return glm::vec4(0.5f + 0.4f * p.x, 0.5f + 0.4f * p.y, 0.5f + 0.4f * p.z,
                         0.8f - 0.1f * p.y);
    };
    std::vector<glm::vec2> uv1;
    std::vector<glm::vec4> colors;
    for (const glm::vec3& p : sphere.positions) {
        uv1.push_back(uv1_at(p));
        colors.push_back(color_at(p));
    }
    const auto rig = test::make_rig(sphere, {6, 6, 6});
    refine::RefineMeshInput input = sphere.input();
    input.uv1 = uv1;
    input.colors = colors;
    Result<refine::RefineMesh> mesh = offline::build_refine_mesh(rig->lattice, input);
    REQUIRE_MESSAGE(mesh.ok(), mesh.status().message());
    CHECK(mesh->corner_uv1().size() == sphere.positions.size());
    CHECK(mesh->corner_colors().size() == sphere.positions.size());
    refine::RefineOptions options;
    options.threshold = 5e-4;
    refine::RefineInstance instance = make_instance(*mesh, options);
    const auto points = bent(rig->lattice, quarter_turn);
    REQUIRE(instance.update(points).ok());
    REQUIRE(instance.stats().added_vertices > 0);
    REQUIRE(instance.added_uv1().size() == instance.added_vertices().size());
    REQUIRE(instance.added_colors().size() == instance.added_vertices().size());
    double uv1_error = 0.0, color_error = 0.0;
    for (std::size_t i = 0; i < instance.added_vertices().size(); ++i) {
        const glm::vec3 rest = instance.added_vertices()[i].rest_position;
        uv1_error =
            std::max(uv1_error, double(glm::length(instance.added_uv1()[i] - uv1_at(rest))));
        color_error =
            std::max(color_error, double(glm::length(instance.added_colors()[i] - color_at(rest))));
    }
    CHECK(uv1_error <= 1e-6);
    CHECK(color_error <= 1e-6);

    // Without them: none, on the mesh or the instance.
    refine::RefineInstance plain = make_instance(*rig->mesh, options);
    REQUIRE(plain.update(points).ok());
    REQUIRE_FALSE(plain.added_vertices().empty());
    CHECK(rig->mesh->corner_uv1().empty());
    CHECK(rig->mesh->corner_colors().empty());
    CHECK(plain.added_uv1().empty());
    CHECK(plain.added_colors().empty());
    CHECK(plain.capacity().bytes < instance.capacity().bytes);

    // Checked like the other corner streams.
    colors.pop_back();
    input.colors = colors;
    CHECK(offline::build_refine_mesh(rig->lattice, input)
              .status()
              .message()
              .find(std::to_string(colors.size()) + " colors, expected") != std::string::npos);
    colors.push_back(glm::vec4(1.0f));
    uv1[3].y = std::nanf("");
    input.colors = colors;
    CHECK(offline::build_refine_mesh(rig->lattice, input)
              .status()
              .message()
              .find("uv1[3] is not finite") != std::string::npos);
}

TEST_CASE("new vertices are rest midpoints, embedded where Eq. 1 maps them back") {
    const TriangleMesh sphere = scenarios::make_uv_sphere(1.0, 16, 8);
    const auto rig = test::make_rig(sphere, {6, 6, 6});
    refine::RefineOptions options;
    options.threshold = 5e-4;
    refine::RefineInstance instance = make_instance(*rig->mesh, options);
    REQUIRE(instance.update(bent(rig->lattice, quarter_turn)).ok());
    REQUIRE(instance.stats().embedded_points > 0);
    const lattice::LatticeDims& dims = rig->lattice.dims();
    std::set<std::uint32_t> used(instance.indices().begin(), instance.indices().end());
    for (const std::uint32_t v : used) {
        const refine::RefineVertex& vertex = instance.vertex(static_cast<std::uint32_t>(v));
        REQUIRE(vertex.embedding.inside());
        const lattice::EmbeddingD e{vertex.embedding.cell, glm::dvec3(vertex.embedding.stu)};
        const glm::dvec3 mapped = lattice::evaluate_ffd(dims, rig->lattice.rest_points(), e);
        CHECK(glm::length(mapped - glm::dvec3(vertex.rest_position)) < 1e-5);
        CHECK(glm::length(vertex.rest_normal) == doctest::Approx(1.0).epsilon(1e-5));
    }
}

TEST_CASE("only lists near moved cells are looked at") {
    const TriangleMesh tube = scenarios::make_tube(0.5, 8.0, 16, 64);
    const auto rig = test::make_rig(tube, {5, 19, 5});
    refine::RefineOptions options;
    options.threshold = 1e-4;
    refine::RefineInstance instance = make_instance(*rig->mesh, options);
    REQUIRE(instance.update(test::rest_points(rig->lattice)).ok());
    const std::uint32_t cells = rig->lattice.cell_count();
    CHECK(instance.stats().moved_cells == cells);
    // Move the control points of the lowest two layers across the tube.
    std::vector<glm::vec3> points = test::rest_points(rig->lattice);
    const lattice::LatticeDims& d = rig->lattice.dims();
    for (std::uint32_t k = 0; k < d.nz; ++k) {
        for (std::uint32_t j = 0; j < 2; ++j) {
            for (std::uint32_t i = 0; i < d.nx; ++i)
                points[d.point_index(i, j, k)].x += 0.8f;
        }
    }
    REQUIRE(instance.update(points).ok());
    const refine::RefineStats& stats = instance.stats();
    // Cells whose 4x4x4 block includes layer 0 or 1: cj = 0 or 1.
    CHECK(stats.moved_cells == 2 * (d.nx - 3) * (d.nz - 3));
    // Lists within one cell of those (cj <= 2), and the large list.
    CHECK(stats.visited_lists <= 3 * (d.nx - 3) * (d.nz - 3) + 1);
    CHECK(stats.splits > 0);
    // Everything refined lies at the low end: above y = -2 the output is the input.
    std::size_t input_above = 0, output_above = 0;
    for (std::size_t t = 0; t < tube.triangle_count(); ++t) {
        double y = 0.0;
        for (int k = 0; k < 3; ++k)
            y += tube.positions[tube.indices[3 * t + k]].y / 3.0;
        input_above += y > -2.0;
    }
    for (std::size_t t = 0; t < instance.triangle_count(); ++t)
        output_above += rest_centroid(instance, t).y > -2.0;
    CHECK(output_above == input_above);
}

TEST_CASE("the bounds change no decision: same output as evaluating Eq. 1 everywhere") {
    // A smooth animation, where the motion bound saves most, and random poses (no coherence
    // from one frame to the next: only the cell bound helps).
    struct Case {
        TriangleMesh mesh;
        bool smooth;
    };
    const Case cases[] = {
        {scenarios::make_tube(0.5, 4.0, 24, 16), true},
        {scenarios::make_uv_sphere(1.0, 16, 8), false},
    };
    for (const Case& c : cases) {
        const TriangleMesh& m = c.mesh;
        const auto rig = test::make_rig(m, {6, 9, 6});
        for (const auto& variant : {std::pair{refine::BoundaryPolicy::split, 1u},
                                    std::pair{refine::BoundaryPolicy::resubdivide, 1u},
                                    std::pair{refine::BoundaryPolicy::split, 3u}}) {
            // Named copies: clang 14 cannot capture structured bindings (CAPTURE does).
            const refine::BoundaryPolicy policy = variant.first;
            const std::uint32_t period = variant.second;
            CAPTURE(period);
            refine::RefineOptions options;
            options.threshold = 2e-4;
            options.boundary = policy;
            options.sweep_period = period;  // slabs: the same looks, with and without bounds
            refine::RefineInstance bounded = make_instance(*rig->mesh, options);
            options.use_bounds = false;
            refine::RefineInstance exact = make_instance(*rig->mesh, options);
            std::mt19937_64 rng(3);
            std::uint64_t bounded_evaluations = 0, exact_evaluations = 0, splits = 0;
            for (int frame = 0; frame < 60; ++frame) {
                const auto points =
                    c.smooth ? bent(rig->lattice, quarter_turn * std::sin(3.14159265 * frame / 60))
                             : test::random_smooth_deformation(rng, rig->lattice, 0.04);
                REQUIRE(bounded.update(points).ok());
                REQUIRE(exact.update(points).ok());
                CAPTURE(frame);
                REQUIRE(bounded.triangle_count() == exact.triangle_count());
                REQUIRE(std::equal(bounded.indices().begin(), bounded.indices().end(),
                                   exact.indices().begin()));
                bounded_evaluations += bounded.stats().evaluated_nodes;
                exact_evaluations += exact.stats().evaluated_nodes;
                splits += bounded.stats().splits;
            }
            CHECK(splits > 100);
            CHECK(exact.stats().bounded_nodes == 0);
            MESSAGE(std::string(to_string(policy))
                    << ": Eq. 1 at " << bounded_evaluations << " centroids with the bounds, "
                    << exact_evaluations << " without");
            CHECK(bounded_evaluations < exact_evaluations);
            if (c.smooth && period == 1) CHECK(3 * bounded_evaluations < exact_evaluations);
        }
    }
}
