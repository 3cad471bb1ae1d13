// The FEM body of a character (offline/fem_body_builder.h) on top of its skeleton: which nodes
// follow the bones, and what gravity does to the rest.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>

#include <glm/geometric.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/lattice/deform.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offline/fem_body_builder.h>
#include <latticeskin/procedural/creature.h>

#include "require_ok.h"

using namespace latticeskin;

namespace {

std::shared_ptr<const character::CharacterAsset> tube_asset() {
    Result<anim::Model> built = procedural::build_creature(procedural::bending_tube());
    REQUIRE(built.ok());
    Result<character::CharacterAsset> asset =
        offline::build_character(std::make_shared<const anim::Model>(std::move(built).value()));
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

}  // namespace

TEST_CASE("FEM body: the nodes along the tube's bones are pinned, the outer layer is free") {
    // The tube: radius 0.25 along +y from 0 to 2, bones from y = 0 to 1 and on from 1.
    const auto asset = tube_asset();
    offline::CharacterFemOptions options;
    options.pin_radius = 0.05;  // of the diagonal: about 0.1 around the axis
    Result<control::FemBody> body = offline::build_character_fem_body(*asset, 0, options);
    REQUIRE_MESSAGE(body.ok(), body.status().message());
    const double radius = options.pin_radius * asset->skeleton_lattices()[0].diagonal;
    std::size_t free_nodes = 0;
    for (std::size_t i = 0; i < body->node_count(); ++i) {
        const glm::dvec3 p = body->rest_positions()[i];
        const double from_axis = std::hypot(p.x, p.z);
        CHECK(std::max(std::abs(p.x), std::abs(p.z)) <= 0.25 + 1e-6);  // in the surface's bounds
        // The second bone has no child joint: it runs through its vertices' centroid (about
        // y = 1.5) to twice as far, the tube's end.
        const bool near_bone = from_axis <= radius && p.y >= -1e-9 && p.y <= 2.0 + 1e-9;
        CHECK(body->pinned(i) == near_bone);
        free_nodes += !body->pinned(i);
    }
    CHECK(free_nodes > body->node_count() / 2);
    CHECK(body->pinned_count() > 10);
    CHECK(offline::build_character_fem_body(*asset, 1).status().message() ==
          "FEM body: skeleton lattice 1, the character has 1");
}

TEST_CASE("FEM body: on the skeleton, the free layer sags under gravity and settles") {
    const auto asset = tube_asset();
    Result<control::FemBody> made = offline::build_character_fem_body(*asset, 0);
    REQUIRE(made.ok());
    const auto body = std::make_shared<const control::FemBody>(std::move(made).value());
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    auto fem = std::make_unique<control::FemController>(body);
    control::FemController* fem_ptr = fem.get();
    REQUIRE(instance.controllers(0)->push(std::move(fem)).ok());
    // Rest pose, two seconds: the free layer hangs from the pinned core.
    for (int frame = 0; frame < 120; ++frame)
        REQUIRE(instance.update_from_matrices(1.0f / 60.0f).ok());
    std::vector<glm::vec3> skeletal(body->node_count());
    const latticeskin::Vector<glm::vec3> rest =
        asset->skeleton_lattices()[0].lattice.rest_points_float();
    REQUIRE(lattice::FfdDeformJob{&body->node_groups(), rest, skeletal}.run());
    const std::span<const glm::dvec3> positions = fem_ptr->simulation().positions();
    double sag = 0.0, sideways = 0.0;
    std::size_t free_nodes = 0;
    for (std::size_t i = 0; i < body->node_count(); ++i) {
        const glm::dvec3 d = positions[i] - glm::dvec3(skeletal[i]);
        if (body->pinned(i)) {
            CHECK(glm::length(d) < 1e-5);  // on the skeleton's lattice
            continue;
        }
        sag += d.y;
        sideways = std::max(sideways, std::hypot(d.x, d.z));
        ++free_nodes;
    }
    sag /= double(free_nodes);
    // Down along -y, by a small fraction of the tube (1e4 .. 1e5 Pa tissue is firm at this size).
    CHECK(sag < 0.0);
    CHECK(sag > -0.05);
    CHECK(sideways < std::abs(sag));  // a shear along the axis, hardly any spread
    // Settled: the velocities have died down.
    double speed = 0.0;
    for (const glm::dvec3& v : fem_ptr->simulation().velocities())
        speed = std::max(speed, glm::length(v));
    CHECK(speed < 1e-3);
    // The lattice the stack outputs moved down with the free layer.
    const std::span<const glm::vec3> points = instance.control_points(0);
    double moved = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i)
        moved += double(points[i].y - rest[i].y);
    CHECK(moved < 0.0);
}
