// The implicit body (procedural/body.h), the default asset: its polygonised surface is a
// closed, consistently wound, genus-0 manifold with outward normals on the implicit surface,
// its skin weights are normalised and stay within what each vertex sees, its walk bends every
// limb joint, and the character layer puts it on the lattice.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <numeric>
#include <utility>

#include <glm/geometric.hpp>

#include <latticeskin/anim/instance.h>
#include <latticeskin/character/character.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/body.h>

#include "refine_checks.h"
#include "require_ok.h"

using namespace latticeskin;

namespace {

struct Topology {
    std::size_t vertices = 0, edges = 0, triangles = 0;
    std::size_t unpaired = 0;    // directed edges without their reverse
    std::size_t repeated = 0;    // directed edges in more than one triangle
    std::size_t components = 0;  // connected by edges
    std::size_t degenerate = 0;  // triangles repeating a vertex
    long euler() const { return long(vertices) - long(edges) + long(triangles); }
};

// Closed and manifold with a consistent orientation: every directed edge once, and its
// reverse once (so every undirected edge in exactly two triangles, wound oppositely).
Topology topology(const anim::Primitive& primitive) {
    Topology t;
    t.vertices = primitive.positions.size();
    t.triangles = primitive.indices.size() / 3;
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    latticeskin::Vector<std::uint32_t> root(t.vertices);
    std::iota(root.begin(), root.end(), 0u);
    const auto find = [&](std::uint32_t v) {
        while (root[v] != v)
            v = root[v] = root[root[v]];
        return v;
    };
    for (std::size_t i = 0; i < primitive.indices.size(); i += 3) {
        const std::uint32_t* c = &primitive.indices[i];
        if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) ++t.degenerate;
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t a = c[e], b = c[(e + 1) % 3];
            ++directed[{a, b}];
            root[find(a)] = find(b);
        }
    }
    for (const auto& [edge, count] : directed) {
        if (count > 1) ++t.repeated;
        const auto reverse = directed.find({edge.second, edge.first});
        if (reverse == directed.end()) ++t.unpaired;
        if (edge.first < edge.second) ++t.edges;
    }
    t.edges += t.unpaired;  // an unpaired edge a > b was not counted by its (missing) reverse
    for (std::uint32_t v = 0; v < t.vertices; ++v)
        t.components += find(v) == v;
    return t;
}

void check_closed_genus0(const anim::Primitive& primitive, const char* name) {
    const Topology t = topology(primitive);
    MESSAGE(std::string(name), ": ", t.vertices, " vertices, ", t.triangles, " triangles, ",
            t.edges, " edges, Euler characteristic ", t.euler(), ", ", t.components, " components");
    CHECK(t.unpaired == 0);
    CHECK(t.repeated == 0);
    CHECK(t.degenerate == 0);
    CHECK(2 * t.edges == 3 * t.triangles);
    CHECK(t.euler() == 2);
    CHECK(t.components == 1);
}

double signed_volume(const anim::Primitive& primitive) {
    double volume = 0.0;
    for (std::size_t i = 0; i < primitive.indices.size(); i += 3) {
        const glm::dvec3 a(primitive.positions[primitive.indices[i]]);
        const glm::dvec3 b(primitive.positions[primitive.indices[i + 1]]);
        const glm::dvec3 c(primitive.positions[primitive.indices[i + 2]]);
        volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return volume;
}

// Triangles whose winding normal agrees with the mean of their corners' normals.
double outward_triangle_fraction(std::span<const glm::vec3> positions,
                                 std::span<const glm::vec3> normals,
                                 std::span<const std::uint32_t> indices) {
    std::size_t agree = 0;
    for (std::size_t i = 0; i < indices.size(); i += 3) {
        const glm::vec3 a = positions[indices[i]], b = positions[indices[i + 1]],
                        c = positions[indices[i + 2]];
        const glm::vec3 n = normals[indices[i]] + normals[indices[i + 1]] + normals[indices[i + 2]];
        agree += glm::dot(glm::cross(b - a, c - a), n) > 0.0f;
    }
    return double(agree) / double(indices.size() / 3);
}

glm::vec3 closest_on_segment(const glm::vec3& a, const glm::vec3& b, const glm::vec3& p) {
    const glm::vec3 ab = b - a;
    const float s = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0f, 1.0f);
    return a + s * ab;
}

// One capsule along y from (0, 0, 0) to (0, 1, 0), radius 0.3, one bone along its axis.
procedural::ImplicitBodyDesc capsule(float cell) {
    procedural::ImplicitBodyDesc desc;
    desc.name = "capsule";
    desc.parts = {{{0, 0, 0}, {0, 1, 0}, 0.3f, 0.3f}};
    desc.cell = cell;
    desc.bones = {{"bone", -1, {0, 0, 0}, {0, 1, 0}}};
    return desc;
}

anim::Model build(const procedural::ImplicitBodyDesc& desc) {
    Result<anim::Model> model = procedural::build_implicit_body(desc);
    REQUIRE_MESSAGE(model.ok(), model.status().message());
    return std::move(model).value();
}

std::uint32_t joint_named(const anim::Model& model, const char* name) {
    for (std::uint32_t j = 0; j < model.skeleton.joint_count(); ++j) {
        if (model.skeleton.names[j] == name) return j;
    }
    FAIL("no joint ", name);
    return 0;
}

}  // namespace

// The capsule's closed form: distance to the axis segment minus the radius, and the normal
// along the direction from the axis; its volume pi r^2 L + 4/3 pi r^3, which the polygon,
// inscribed in the convex capsule, stays under.
void check_capsule(const procedural::ImplicitBodyDesc& desc, double tolerance, const char* name) {
    const anim::Model model = build(desc);
    REQUIRE(model.validate().ok());
    const anim::Primitive& primitive = model.meshes[0].primitives[0];
    check_closed_genus0(primitive, name);
    double worst = 0.0, worst_normal = 1.0;
    for (std::size_t v = 0; v < primitive.positions.size(); ++v) {
        const glm::vec3 p = primitive.positions[v];
        const glm::vec3 axis = closest_on_segment({0, 0, 0}, {0, 1, 0}, p);
        worst = std::max(worst, std::abs(double(glm::length(p - axis)) - 0.3));
        worst_normal = std::min(worst_normal,
                                double(glm::dot(primitive.normals[v], glm::normalize(p - axis))));
    }
    const double exact = M_PI * 0.09 * 1.0 + 4.0 / 3.0 * M_PI * 0.027;
    const double volume = signed_volume(primitive);
    MESSAGE(std::string(name), ": largest distance to the capsule ", worst, " (cell ", desc.cell,
            "), smallest normal agreement ", worst_normal, ", volume ", volume, " of ", exact);
    CHECK(worst < tolerance);
    CHECK(worst_normal > 0.99);
    CHECK(volume > 0.95 * exact);
    CHECK(volume < 1.001 * exact);
    CHECK(outward_triangle_fraction(primitive.positions, primitive.normals, primitive.indices) ==
          1.0);
    // One bone: every vertex on it alone.
    for (std::size_t v = 0; v < primitive.positions.size(); ++v) {
        CHECK(primitive.influences.joints[v * 4] == 0);
        CHECK(primitive.influences.weights[v * 4] == 1.0f);
    }
}

TEST_CASE("marching tetrahedra alone: a capsule's mesh is closed, within half a cell of it") {
    procedural::ImplicitBodyDesc desc = capsule(0.05f);
    desc.segments_around = 0.0f;  // no collapses
    desc.relax_iterations = 0;    // the linear interpolants' crossings as they are
    check_capsule(desc, 0.5 * desc.cell, "capsule, marching tetrahedra");
}

TEST_CASE("collapsed and relaxed, a capsule's mesh stays closed, its vertices on the capsule") {
    const procedural::ImplicitBodyDesc desc = capsule(0.05f);
    check_capsule(desc, 1e-4, "capsule");
}

TEST_CASE("the default body is one closed genus-0 manifold on its implicit surface") {
    const procedural::ImplicitBodyDesc desc = procedural::default_body();
    const anim::Model model = build(desc);
    const anim::Primitive& primitive = model.meshes[0].primitives[0];
    check_closed_genus0(primitive, "default body");
    // About a thousand vertices: coarse enough that the refinement shows where joints bend,
    // few enough to keep the turntable, the tests and CI fast.
    CHECK(primitive.positions.size() > 500);
    CHECK(primitive.positions.size() < 3000);

    double worst = 0.0;
    for (const glm::vec3& p : primitive.positions) {
        worst = std::max(
            worst,
            double(std::abs(procedural::implicit_body_field(desc.parts, desc.smoothing, p))));
    }
    MESSAGE("largest field value at a vertex: ", worst, " (cell ", desc.cell, ")");
    CHECK(worst < 0.5 * desc.cell);

    const double volume = signed_volume(primitive);
    MESSAGE("volume ", volume);
    CHECK(volume > 0.0);
    // Normals point away from the skeleton: from the nearest bone segment to the vertex.
    std::size_t away = 0;
    for (std::size_t v = 0; v < primitive.positions.size(); ++v) {
        const glm::vec3 p = primitive.positions[v];
        float nearest = 1e30f;
        glm::vec3 from(0.0f);
        for (const procedural::BodyBone& bone : desc.bones) {
            const glm::vec3 q = closest_on_segment(bone.head, bone.tail, p);
            if (glm::length(p - q) < nearest) {
                nearest = glm::length(p - q);
                from = q;
            }
        }
        CHECK(std::abs(glm::length(primitive.normals[v]) - 1.0f) < 1e-5f);
        away += glm::dot(primitive.normals[v], p - from) > 0.0f;
    }
    const double away_fraction = double(away) / double(primitive.positions.size());
    const double outward =
        outward_triangle_fraction(primitive.positions, primitive.normals, primitive.indices);
    MESSAGE("normals away from the nearest bone: ", away_fraction,
            "; triangles wound like their normals: ", outward);
    CHECK(away_fraction > 0.97);
    CHECK(outward > 0.995);
}

TEST_CASE("the default body's weights are normalised, smooth across joints and stay in a limb") {
    const anim::Model model = build(procedural::default_body());
    REQUIRE(model.validate().ok());
    const anim::Primitive& primitive = model.meshes[0].primitives[0];
    const anim::SkinInfluences& influences = primitive.influences;
    REQUIRE(influences.per_vertex == 4);
    const std::uint32_t thigh_l = joint_named(model, "thigh_l"),
                        shin_l = joint_named(model, "shin_l");
    const std::uint32_t upper_l = joint_named(model, "upper_arm_l");
    const std::uint32_t forearm_l = joint_named(model, "forearm_l");
    const std::uint32_t thigh_r = joint_named(model, "thigh_r"),
                        shin_r = joint_named(model, "shin_r");
    const std::uint32_t foot_r = joint_named(model, "foot_r");
    std::size_t blended_knees = 0, blended_elbows = 0, leaks = 0, right_leg = 0;
    for (std::size_t v = 0; v < primitive.positions.size(); ++v) {
        float sum = 0.0f;
        float weight_of[16] = {};
        for (std::uint32_t k = 0; k < 4; ++k) {
            const float w = influences.weights[v * 4 + k];
            REQUIRE(std::isfinite(w));
            CHECK(w >= 0.0f);
            if (k > 0) CHECK(w <= influences.weights[v * 4 + k - 1]);  // heaviest first
            sum += w;
            REQUIRE(influences.joints[v * 4 + k] < 16);
            weight_of[influences.joints[v * 4 + k]] += w;
        }
        CHECK(std::abs(sum - 1.0f) < 1e-5f);
        // Around the knee and the elbow, vertices are shared between the two bones.
        blended_knees += weight_of[thigh_l] > 0.25f && weight_of[shin_l] > 0.25f;
        blended_elbows += weight_of[upper_l] > 0.25f && weight_of[forearm_l] > 0.25f;
        // The right leg below the crotch sees nothing of the left leg.
        const glm::vec3 p = primitive.positions[v];
        if (p.x < -0.04f && p.y < 0.75f) {
            ++right_leg;
            leaks += weight_of[thigh_l] + weight_of[shin_l] > 0.0f;
            CHECK(weight_of[thigh_r] + weight_of[shin_r] + weight_of[foot_r] > 0.95f);
        }
    }
    MESSAGE(blended_knees, " vertices blended at the left knee, ", blended_elbows,
            " at the left elbow; ", right_leg, " vertices on the right leg, ", leaks,
            " weighted by the left leg");
    CHECK(blended_knees >= 10);
    CHECK(blended_elbows >= 10);
    CHECK(right_leg > 100);
    CHECK(leaks == 0);
}

TEST_CASE("the default body's bind pose reproduces its mesh and its walk bends every limb") {
    const auto model = std::make_shared<const anim::Model>(build(procedural::default_body()));
    const anim::Primitive& primitive = model->meshes[0].primitives[0];
    REQUIRE(model->clips.size() == 1);
    anim::ModelInstance instance(model);
    instance.evaluate();  // nothing plays: the rest pose
    latticeskin::Vector<glm::vec3> positions(primitive.positions.size()), normals(positions.size());
    REQUIRE(instance.deform(0, 0, positions, normals).ok());
    float worst = 0.0f;
    for (std::size_t v = 0; v < positions.size(); ++v)
        worst = std::max(worst, glm::length(positions[v] - primitive.positions[v]));
    CHECK(worst < 1e-5f);

    // Over one loop every knee, elbow, hip and shoulder turns by at least 0.5 rad, and the
    // skinned surface stays wound outward: the bends are smooth, not folded.
    const char* joints[] = {"thigh_l", "shin_l", "upper_arm_l", "forearm_l",
                            "thigh_r", "shin_r", "upper_arm_r", "forearm_r"};
    latticeskin::Vector<float> low(8, 10.0f), high(8, -10.0f);
    REQUIRE(instance.animator().play(0).ok());
    const int frames = 24;
    const float dt = model->clips[0].duration / frames;
    double worst_outward = 1.0;
    for (int f = 0; f < frames; ++f) {
        REQUIRE(instance.update(f == 0 ? 0.0f : dt).ok());
        for (int j = 0; j < 8; ++j) {
            const glm::quat q = instance.pose().locals[joint_named(*model, joints[j])].rotation;
            const float angle = 2.0f * std::atan2(glm::length(glm::vec3(q.x, q.y, q.z)), q.w) *
                                (q.x < 0.0f ? -1.0f : 1.0f);
            low[j] = std::min(low[j], angle);
            high[j] = std::max(high[j], angle);
        }
        REQUIRE(instance.deform(0, 0, positions, normals).ok());
        worst_outward = std::min(worst_outward,
                                 outward_triangle_fraction(positions, normals, primitive.indices));
    }
    for (int j = 0; j < 8; ++j) {
        MESSAGE(joints[j], ": ", low[j], " .. ", high[j], " rad");
        CHECK(high[j] - low[j] > 0.5f);
    }
    MESSAGE("fewest triangles wound like their skinned normals in a frame: ", worst_outward);
    CHECK(worst_outward > 0.99);
}

TEST_CASE("the default body is deterministic and the character layer puts it on the lattice") {
    const anim::Model a = build(procedural::default_body());
    const anim::Model b = build(procedural::default_body());
    const anim::Primitive &pa = a.meshes[0].primitives[0], &pb = b.meshes[0].primitives[0];
    REQUIRE(pa.positions.size() == pb.positions.size());
    REQUIRE(pa.indices == pb.indices);
    CHECK(std::memcmp(pa.positions.data(), pb.positions.data(),
                      pa.positions.size() * sizeof(glm::vec3)) == 0);
    CHECK(pa.influences.weights == pb.influences.weights);
    CHECK(pa.influences.joints == pb.influences.joints);

    Result<character::CharacterAsset> asset =
        offline::build_character(std::make_shared<const anim::Model>(a));
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    const double fraction = asset->lattice_vertex_fraction();
    MESSAGE("lattice vertex fraction: ", fraction);
    CHECK(fraction > 0.9);
}

TEST_CASE("walking, the default body refines where its joints bend, without cracks") {
    const procedural::ImplicitBodyDesc desc = procedural::default_body();
    Result<character::CharacterAsset> built =
        offline::build_character(std::make_shared<const anim::Model>(build(desc)));
    REQUIRE_MESSAGE(built.ok(), built.status().message());
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0).ok());
    const int frames = 24;
    const float dt = asset->model().clips[0].duration / frames;
    // The limb joints: where the walk bends the surface (every bone's head but the hips' and
    // the chest's, which only twist).
    const float kNear = 0.08f;  // about a limb's thickness
    latticeskin::Vector<glm::vec3> joints;
    for (std::size_t b = 2; b < desc.bones.size(); ++b)
        joints.push_back(desc.bones[b].head);
    std::size_t added = 0, near_joint = 0;
    int refined_frames = 0;
    for (int f = 0; f < frames; ++f) {
        REQUIRE(instance.update(f == 0 ? 0.0f : dt).ok());
        const refine::RefineInstance* refinement = instance.refinement(0);
        if (refinement == nullptr || refinement->added_vertices().empty()) continue;
        ++refined_frames;
        const test::Topology t =
            test::check_topology(test::output_vertices(*refinement), refinement->indices());
        CHECK(t.t_junctions == 0);
        CHECK(t.edges_not_two == 0);
        CHECK(t.repeated_directed == 0);
        CHECK(t.euler() == 2);
        for (const refine::RefineVertex& v : refinement->added_vertices()) {
            float nearest = 1e30f;
            for (const glm::vec3& j : joints)
                nearest = std::min(nearest, glm::length(v.rest_position - j));
            ++added;
            near_joint += nearest < kNear;
        }
    }
    // The same fraction of the mesh's own vertices, for comparison: the refinement is drawn to
    // the joints, well beyond how much of the surface lies near them.
    std::size_t surface_near = 0;
    const latticeskin::Vector<glm::vec3>& positions =
        asset->model().meshes[0].primitives[0].positions;
    for (const glm::vec3& p : positions) {
        float nearest = 1e30f;
        for (const glm::vec3& j : joints)
            nearest = std::min(nearest, glm::length(p - j));
        surface_near += nearest < kNear;
    }
    const double fraction = added > 0 ? double(near_joint) / double(added) : 0.0;
    const double surface_fraction = double(surface_near) / double(positions.size());
    MESSAGE(refined_frames, " of ", frames, " frames refined, ", added,
            " midpoints in all, a fraction ", fraction, " within ", kNear,
            " of a limb joint (of the mesh's vertices: ", surface_fraction, ")");
    CHECK(refined_frames > frames / 2);
    CHECK(added > 100);
    CHECK(fraction > 1.4 * surface_fraction);
}

TEST_CASE("inconsistent body descriptions are refused, naming the element") {
    procedural::ImplicitBodyDesc desc = capsule(0.05f);
    desc.parts.clear();
    Result<anim::Model> none = procedural::build_implicit_body(desc);
    REQUIRE_FALSE(none.ok());
    CHECK(none.status().message().find("no parts") != std::string::npos);

    desc = capsule(0.05f);
    desc.bones.push_back({"child", 3, {0, 1, 0}, {0, 2, 0}});
    Result<anim::Model> parent = procedural::build_implicit_body(desc);
    REQUIRE_FALSE(parent.ok());
    CHECK(parent.status().message().find("bones[1]") != std::string::npos);

    desc = capsule(0.05f);
    desc.parts[0].radius_b = std::nanf("");
    Result<anim::Model> radius = procedural::build_implicit_body(desc);
    REQUIRE_FALSE(radius.ok());
    CHECK(radius.status().message().find("parts[0]") != std::string::npos);

    desc = capsule(1e-4f);
    Result<anim::Model> fine = procedural::build_implicit_body(desc);
    REQUIRE_FALSE(fine.ok());
    CHECK(fine.status().message().find("grid points") != std::string::npos);
}
