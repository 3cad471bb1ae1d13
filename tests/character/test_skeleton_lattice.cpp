// One lattice per skeleton: skins that share joints (with the same inverse bind matrices) share
// one lattice and one set of control points; the walker split into parts on several skins is
// checked against the same parts on one skin and against the glTF's own skinning.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <vector>

#include <latticeskin/character/bake.h>
#include <latticeskin/character/character.h>
#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>
#include <latticeskin/procedural/skins.h>

#include "frame_checks.h"
#include "require_ok.h"

using namespace latticeskin;

namespace {

constexpr std::uint32_t kParts = 3;

std::shared_ptr<const anim::Model> walker_in_parts(procedural::PartSkins skins) {
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    Result<anim::Model> split = procedural::split_skins(*walker, kParts, skins);
    REQUIRE_MESSAGE(split.ok(), split.status().message());
    return std::make_shared<const anim::Model>(std::move(split).value());
}

// A coarse lattice puts some vertices on the blend and direct paths (their joint indices are
// the lattice's), the rest on the lattice.
character::CharacterOptions coarse_options() {
    character::CharacterOptions options;
    options.lattice.resolution = lattice::LatticeDims{6, 9, 5};
    return options;
}

std::shared_ptr<const character::CharacterAsset> asset_of(
    std::shared_ptr<const anim::Model> model) {
    Result<character::CharacterAsset> asset =
        offline::build_character(std::move(model), coarse_options());
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

double diagonal_of(const anim::Model& model) {
    lattice::Aabb box;
    for (const anim::Mesh& mesh : model.meshes) {
        for (const anim::Primitive& primitive : mesh.primitives) {
            box.extend(glm::dvec3(primitive.bounds_min));
            box.extend(glm::dvec3(primitive.bounds_max));
        }
    }
    return glm::length(box.extent());
}

// Over a walk cycle: every part of `asset` against anim::ModelInstance::deform of its model
// (the glTF's linear blend skinning) within the character tolerances (rms 0.5%, max 3% of the
// diagonal), and inside the instance bounds; with `same` set, also against the same part of
// `same` (the same mesh on other skins) within float rounding.
void check_deformation(const std::shared_ptr<const character::CharacterAsset>& asset,
                       const std::shared_ptr<const character::CharacterAsset>& same = nullptr) {
    const anim::Model& model = asset->model();
    const double diagonal = diagonal_of(model);
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    anim::ModelInstance reference(asset->shared_model());
    std::optional<character::CharacterInstance> other;
    if (same) other.emplace(test::require_ok(character::CharacterInstance::create(same)));
    const float duration = model.clips[0].duration;
    double sum_sq = 0.0, worst = 0.0, worst_same = 0.0;
    std::size_t count = 0;
    latticeskin::Vector<glm::vec3> ours, theirs, normals;
    REQUIRE(instance.animation().animator().play(0).ok());
    REQUIRE(reference.animator().play(0).ok());
    if (other) REQUIRE(other->animation().animator().play(0).ok());
    for (int frame = 0; frame < 12; ++frame) {
        const float t = duration * float(frame) / 12.0f;
        instance.animation().animator().set_time(t);
        reference.animator().set_time(t);
        REQUIRE(instance.evaluate().ok());
        reference.evaluate();
        if (other) {
            other->animation().animator().set_time(t);
            REQUIRE(other->evaluate().ok());
        }
        lattice::AabbF bounds = instance.bounds();
        for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
            const anim::Primitive& primitive =
                model.meshes[model.mesh_instances[mi].mesh].primitives[0];
            ours.resize(primitive.vertex_count());
            theirs.resize(ours.size());
            normals.resize(ours.size());
            REQUIRE(asset->lattice_primitive(mi, 0) >= 0);
            REQUIRE(instance.deform(mi, 0, ours, normals).ok());
            REQUIRE(reference.deform(mi, 0, theirs).ok());
            for (std::size_t v = 0; v < ours.size(); ++v) {
                const double error =
                    glm::length(glm::dvec3(ours[v]) - glm::dvec3(theirs[v])) / diagonal;
                sum_sq += error * error;
                worst = std::max(worst, error);
                ++count;
                REQUIRE(bounds.contains(ours[v]));
            }
            if (!other) continue;
            REQUIRE(other->deform(mi, 0, theirs, normals).ok());  // the same path as ours
            for (std::size_t v = 0; v < ours.size(); ++v) {
                worst_same =
                    std::max(worst_same, double(glm::length(ours[v] - theirs[v])) / diagonal);
            }
        }
    }
    const double rms = std::sqrt(sum_sq / double(count));
    MESSAGE("against the glTF's skinning: rms " << rms << ", max " << worst);
    if (other) MESSAGE("against the same mesh on one skin: max " << worst_same);
    CHECK(rms <= 0.005);
    CHECK(worst <= 0.03);
    CHECK(worst_same <= 1e-6);
}

std::size_t control_points(const character::CharacterAsset& asset) {
    std::size_t points = 0;
    for (const character::SkeletonLattice& sl : asset.skeleton_lattices())
        points += sl.lattice.dims().point_count();
    return points;
}

}  // namespace

TEST_CASE(
    "skeleton lattice: skins over one skeleton in different joint orders share one lattice "
    "that deforms as the same mesh on one skin and as the glTF's skinning") {
    const auto permuted = asset_of(walker_in_parts(procedural::PartSkins::permuted));
    const auto one_skin = asset_of(walker_in_parts(procedural::PartSkins::shared));
    const anim::Model& model = permuted->model();
    REQUIRE(model.skins.size() == kParts);
    REQUIRE(model.skins[1].joints != model.skins[0].joints);  // another order
    REQUIRE(permuted->skeleton_lattices().size() == 1);
    const character::SkeletonLattice& sl = permuted->skeleton_lattices()[0];
    CHECK(sl.skins == latticeskin::Vector<std::uint32_t>{0, 1, 2});
    CHECK(sl.joints.size() == model.skins[0].joint_count());
    CHECK(sl.weights.joint_count == sl.joints.size());
    for (std::uint32_t s = 0; s < kParts; ++s) {
        // The map sends each skin's joint to the lattice joint of the same skeleton joint.
        const std::span<const std::uint32_t> map = sl.joint_map(s);
        REQUIRE(map.size() == model.skins[s].joint_count());
        for (std::uint32_t j = 0; j < map.size(); ++j)
            CHECK(sl.joints[map[j]].joint == model.skins[s].joints[j]);
    }
    CHECK(control_points(*permuted) == control_points(*one_skin));
    CHECK(permuted->primitives().size() == kParts);
    REQUIRE(permuted->lattice_vertex_fraction() < 1.0);  // direct parts are exercised
    check_deformation(permuted, one_skin);
}

TEST_CASE("skeleton lattice: skins over disjoint skeletons keep a lattice each") {
    const auto asset = asset_of(walker_in_parts(procedural::PartSkins::own_skeleton));
    REQUIRE(asset->skeleton_lattices().size() == kParts);
    for (std::uint32_t s = 0; s < kParts; ++s)
        CHECK(asset->skeleton_lattices()[s].skins == latticeskin::Vector<std::uint32_t>{s});
    check_deformation(asset);
}

TEST_CASE(
    "skeleton lattice: skins sharing joints with different inverse bind matrices keep a "
    "lattice each (their bind spaces differ)") {
    const auto asset = asset_of(walker_in_parts(procedural::PartSkins::rebound));
    REQUIRE(asset->skeleton_lattices().size() == kParts);
    for (std::uint32_t s = 0; s < kParts; ++s)
        CHECK(asset->skeleton_lattices()[s].skins == latticeskin::Vector<std::uint32_t>{s});
    check_deformation(asset);
}

TEST_CASE("skeleton lattice: a multi-skin character's bake loads back to the same lattice") {
    const auto built = asset_of(walker_in_parts(procedural::PartSkins::permuted));
    const latticeskin::Vector<std::uint8_t> bytes = offline::save_bake(*built);
    Result<character::CharacterAsset> loaded = character::load_bake(bytes, "parts.bake");
    REQUIRE_MESSAGE(loaded.ok(), loaded.status().message());
    CHECK(offline::save_bake(*loaded) == bytes);
    REQUIRE(loaded->skeleton_lattices().size() == 1);
    const character::SkeletonLattice& a = built->skeleton_lattices()[0];
    const character::SkeletonLattice& b = loaded->skeleton_lattices()[0];
    CHECK(b.skins == a.skins);
    CHECK(b.joint_maps == a.joint_maps);
    for (std::size_t j = 0; j < a.joints.size(); ++j) {
        CHECK(b.joints[j].joint == a.joints[j].joint);
        CHECK(b.joints[j].skin == a.joints[j].skin);
        CHECK(b.joints[j].index == a.joints[j].index);
    }
    check_deformation(std::make_shared<const character::CharacterAsset>(std::move(loaded).value()),
                      built);
}

TEST_CASE("skeleton lattice: a multi-skin character's frame allocates nothing") {
    const auto asset = asset_of(walker_in_parts(procedural::PartSkins::permuted));
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    test::check_frames_allocate_nothing(instance, 1, 0,
                                        asset->model().meshes[1].primitives[0].vertex_count());
}
