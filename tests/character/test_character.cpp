// The skeletal lattice on models the tests build and write themselves.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/common/borrow.h>
#include <latticeskin/control/mass_spring.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/gltf/writer.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>

#include "allocation_counter.h"
#include "frame_checks.h"
#include "require_ok.h"

using namespace latticeskin;

namespace {

// The bending tube, written as GLB and imported again, so it goes through the same path as a
// user's file.
std::shared_ptr<const anim::Model> imported_tube() {
    Result<anim::Model> built = procedural::build_creature(procedural::bending_tube());
    REQUIRE(built.ok());
    const Result<latticeskin::Vector<std::uint8_t>> bytes =
        gltf::write_model(*built, gltf::Container::glb);
    REQUIRE(bytes.ok());
    Result<anim::Model> imported = gltf::import_memory(*bytes, "tube.glb");
    REQUIRE_MESSAGE(imported.ok(), imported.status().message());
    return std::make_shared<const anim::Model>(std::move(imported).value());
}

std::shared_ptr<const character::CharacterAsset> build_asset(
    std::shared_ptr<const anim::Model> model, const character::CharacterOptions& options = {}) {
    Result<character::CharacterAsset> asset = offline::build_character(std::move(model), options);
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

// The project's default asset, the walker (13 bones), as a character.
std::shared_ptr<const character::CharacterAsset> walker_asset(
    const character::CharacterOptions& options = {}) {
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    return build_asset(std::make_shared<const anim::Model>(std::move(walker).value()), options);
}

// The tube's closed form: bone 1 turns by pi/4 (1 - cos(pi t)) about z through (0, 1, 0).
glm::dvec3 tube_closed_form(const anim::Primitive& primitive, std::size_t v, double t) {
    const double angle = 0.25 * M_PI * (1.0 - std::cos(M_PI * t));
    const glm::dvec3 pivot(0, 1, 0);
    const glm::dvec3 p = glm::dvec3(primitive.positions[v]) - pivot;
    const glm::dvec3 turned(std::cos(angle) * p.x - std::sin(angle) * p.y,
                            std::sin(angle) * p.x + std::cos(angle) * p.y, p.z);
    glm::dvec3 result(0.0);
    for (std::uint32_t k = 0; k < primitive.influences.per_vertex; ++k) {
        const std::size_t n = v * primitive.influences.per_vertex + k;
        const double w = primitive.influences.weights[n];
        result += w * (primitive.influences.joints[n] == 0 ? glm::dvec3(primitive.positions[v])
                                                           : turned + pivot);
    }
    return result;
}

double diagonal_of(const anim::Primitive& primitive) {
    return glm::length(glm::dvec3(primitive.bounds_max) - glm::dvec3(primitive.bounds_min));
}

}  // namespace

TEST_CASE(
    "character: a two-bone bending tube written by the tests follows its closed-form "
    "skinning within the fidelity bounds") {
    // The default lattice has more control points than the tube has vertices; the coarse one
    // (300 control points for 370 vertices) has to approximate.
    character::CharacterOptions coarse;
    coarse.lattice.resolution = lattice::LatticeDims{5, 12, 5};
    for (const bool use_coarse : {false, true}) {
        const auto asset =
            build_asset(imported_tube(), use_coarse ? coarse : character::CharacterOptions{});
        REQUIRE(asset->skeleton_lattices().size() == 1);
        REQUIRE(asset->primitives().size() == 1);
        auto instance = test::require_ok(character::CharacterInstance::create(asset));
        const anim::Primitive& primitive = asset->model().meshes[0].primitives[0];
        const double diagonal = diagonal_of(primitive);
        REQUIRE(instance.animation().animator().play(0, anim::WrapMode::clamp).ok());
        std::vector<glm::vec3> positions(primitive.vertex_count()), normals(positions.size());
        double sum_sq = 0.0, worst = 0.0;
        std::size_t count = 0;
        for (const double t : {0.0, 0.3, 0.6, 1.0, 1.4, 2.0}) {
            instance.animation().animator().set_time(float(t));
            REQUIRE(instance.evaluate().ok());
            REQUIRE(instance.deform(0, 0, positions, normals).ok());
            for (std::size_t v = 0; v < positions.size(); ++v) {
                const double error =
                    glm::length(glm::dvec3(positions[v]) - tube_closed_form(primitive, v, t)) /
                    diagonal;
                sum_sq += error * error;
                worst = std::max(worst, error);
                ++count;
                REQUIRE(std::abs(glm::length(normals[v]) - 1.0f) < 1e-4f);
            }
        }
        const double rms = std::sqrt(sum_sq / double(count));
        MESSAGE("bending tube, " << std::string(use_coarse ? "coarse" : "default")
                                 << " lattice: rms " << rms << ", max " << worst
                                 << ", lattice vertex fraction "
                                 << asset->lattice_vertex_fraction());
        CHECK(rms <= 0.005);
        CHECK(worst <= 0.03);
        CHECK(asset->lattice_vertex_fraction() >= 0.75);
    }
}

TEST_CASE(
    "character: moving the whole skeleton by one rigid transform moves every control point "
    "and every vertex by exactly that transform") {
    // The walker has 13 bones, more than the 8 each control point keeps: the coefficients are
    // pruned, and the rigidity must survive that. A coarse lattice puts some vertices on the
    // blend and direct paths too.
    character::CharacterOptions options;
    options.lattice.resolution = lattice::LatticeDims{6, 9, 5};
    const auto asset = walker_asset(options);
    REQUIRE(asset->skeleton_lattices()[0].weights.joint_count > options.skeletal.bones_per_point);
    REQUIRE(asset->lattice_vertex_fraction() < 1.0);
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    const anim::Primitive& primitive = asset->model().meshes[0].primitives[0];
    const double diagonal = diagonal_of(primitive);
    REQUIRE(instance.animation().animator().play(0, anim::WrapMode::clamp, 1.0f, 0.7f).ok());
    REQUIRE(instance.evaluate().ok());
    const std::vector<glm::vec3> points_before(instance.control_points(0).begin(),
                                               instance.control_points(0).end());
    std::vector<glm::vec3> before(primitive.vertex_count()), after(before.size());
    REQUIRE(instance.deform(0, 0, before).ok());

    const glm::mat4 motion = glm::translate(glm::mat4(1.0f), glm::vec3(2.0f, -1.0f, 0.5f)) *
                             glm::rotate(glm::mat4(1.0f), 1.1f, glm::normalize(glm::vec3(1, 1, 0)));
    anim::Pose& pose = instance.animation().pose();
    const anim::Skeleton& skeleton = asset->model().skeleton;
    for (std::uint32_t j = 0; j < skeleton.joint_count(); ++j) {
        if (skeleton.parents[j] >= 0) continue;
        const std::optional<anim::Transform> moved =
            anim::decompose(glm::dmat4(motion * anim::to_matrix(pose.locals[j])));
        REQUIRE(moved);
        pose.locals[j] = *moved;
    }
    instance.animation().update_matrices();
    REQUIRE(instance.update_from_matrices().ok());
    REQUIRE(instance.deform(0, 0, after).ok());

    double point_error = 0.0, vertex_error = 0.0;
    const std::span<const glm::vec3> points_after = instance.control_points(0);
    for (std::size_t c = 0; c < points_after.size(); ++c) {
        point_error = std::max(
            point_error, double(glm::length(points_after[c] -
                                            glm::vec3(motion * glm::vec4(points_before[c], 1)))));
    }
    for (std::size_t v = 0; v < before.size(); ++v) {
        vertex_error =
            std::max(vertex_error,
                     double(glm::length(after[v] - glm::vec3(motion * glm::vec4(before[v], 1)))));
    }
    CHECK(point_error <= 1e-5 * diagonal);
    CHECK(vertex_error <= 1e-5 * diagonal);
}

TEST_CASE(
    "character: vertices a morph target moves follow their bones directly, exactly like the "
    "reference path") {
    Result<anim::Model> built = procedural::build_creature(procedural::bending_tube());
    REQUIRE(built.ok());
    anim::Model model = std::move(built).value();
    anim::Primitive& primitive = model.meshes[0].primitives[0];
    // A bulge on the first 40 vertices (the tube's bottom rings), half applied by default.
    anim::MorphTarget bulge;
    bulge.positions.assign(primitive.vertex_count(), glm::vec3(0.0f));
    for (std::size_t v = 0; v < 40; ++v)
        bulge.positions[v] = 0.1f * primitive.normals[v];
    primitive.morph_targets.push_back(bulge);
    model.meshes[0].default_weights = {0.5f};
    model.rest_morph_weights = {0.5f};
    REQUIRE(model.validate().ok());
    const auto shared = std::make_shared<const anim::Model>(std::move(model));
    const auto asset = build_asset(shared);
    const character::LatticePrimitive& lp = asset->primitives()[0];
    for (std::size_t v = 0; v < 40; ++v)
        CHECK(lp.direct_weight[v] == 1.0f);

    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    anim::ModelInstance reference(shared);
    REQUIRE(instance.animation().animator().play(0, anim::WrapMode::clamp, 1.0f, 0.8f).ok());
    REQUIRE(reference.animator().play(0, anim::WrapMode::clamp, 1.0f, 0.8f).ok());
    REQUIRE(instance.evaluate().ok());
    reference.evaluate();
    std::vector<glm::vec3> ours(lp.direct_weight.size()), theirs(ours.size());
    REQUIRE(instance.deform(0, 0, ours).ok());
    REQUIRE(reference.deform(0, 0, theirs).ok());
    for (std::size_t v = 0; v < 40; ++v)
        CHECK(ours[v] == theirs[v]);
}

TEST_CASE("character: the instance bounds hold every deformed vertex") {
    // A coarse lattice leaves some vertices on direct skinning, whose bounds come from joints.
    character::CharacterOptions coarse;
    coarse.lattice.resolution = lattice::LatticeDims{5, 6, 5};
    const auto asset = walker_asset(coarse);
    CHECK(asset->lattice_vertex_fraction() < 1.0);
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0).ok());
    std::vector<glm::vec3> positions(asset->model().meshes[0].primitives[0].vertex_count());
    for (int frame = 0; frame < 12; ++frame) {
        REQUIRE(instance.update(0.1f).ok());
        REQUIRE(instance.deform(0, 0, positions).ok());
        lattice::AabbF bounds = instance.bounds();
        const glm::vec3 slack(1e-5f * glm::length(bounds.extent()));
        bounds.min -= slack;
        bounds.max += slack;
        for (const glm::vec3& p : positions)
            REQUIRE(bounds.contains(p));
    }
}

TEST_CASE("character: the instance bounds stay tight enough to cull with") {
    // Control points no vertex constrains follow the skeleton (the fit's rigid prior) instead
    // of swinging far out: over a walk cycle, the bounds' diagonal stays within 2.5 times the
    // deformed mesh's (the control points of the default lattice reach a cell beyond it).
    const auto asset = walker_asset();
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0).ok());
    std::vector<glm::vec3> positions(asset->model().meshes[0].primitives[0].vertex_count());
    for (int frame = 0; frame < 24; ++frame) {
        REQUIRE(instance.update(0.05f).ok());
        REQUIRE(instance.deform(0, 0, positions).ok());
        lattice::AabbF mesh;
        for (const glm::vec3& p : positions)
            mesh.extend(p);
        CHECK(glm::length(instance.bounds().extent()) <= 2.5f * glm::length(mesh.extent()));
    }
}

TEST_CASE("character: a frame allocates nothing") {
    const auto asset = walker_asset();
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    test::check_frames_allocate_nothing(instance, 0, 0,
                                        asset->model().meshes[0].primitives[0].vertex_count());

    // With refinement: the refined output's CPU path, into buffers sized for its budget.
    const refine::RefineInstance* refinement = instance.refinement(0);
    REQUIRE(refinement != nullptr);
    std::vector<glm::vec3> refined(refinement->vertex_capacity());
    std::vector<glm::vec3> refined_normals(refined.size());
    const long before_refined = test::allocation_count();
    for (int frame = 0; frame < 10; ++frame) {
        REQUIRE(instance.update(0.05f).ok());
        const std::size_t n = refinement->vertex_count();
        REQUIRE(instance
                    .deform_refined(0, 0, std::span<glm::vec3>(refined.data(), n),
                                    std::span<glm::vec3>(refined_normals.data(), n))
                    .ok());
    }
    CHECK(test::allocation_count() == before_refined);
}

TEST_CASE("character: the fitted lattice covers the vertices and respects the size cap") {
    lattice::Aabb bounds;
    bounds.extend({-1.0, 0.0, -0.2});
    bounds.extend({1.0, 3.0, 0.2});
    character::LatticeFitOptions options;
    const Result<lattice::Lattice> lattice = offline::fit_box_lattice(bounds, options);
    REQUIRE(lattice.ok());
    CHECK(lattice->dims().point_count() <= 4096);
    const lattice::Aabb& region = lattice->region_bounds();
    const double margin = options.margin * glm::length(bounds.extent());
    for (int axis = 0; axis < 3; ++axis) {
        CHECK(region.min[axis] <= bounds.min[axis] - margin + 1e-9);
        CHECK(region.max[axis] >= bounds.max[axis] + margin - 1e-9);
    }
    options.max_control_points = 200;
    const Result<lattice::Lattice> capped = offline::fit_box_lattice(bounds, options);
    REQUIRE(capped.ok());
    CHECK(capped->dims().point_count() <= 200);

    // A flat set of vertices still gets a region of positive depth.
    lattice::Aabb flat;
    flat.extend({0.0, 0.0, 0.0});
    flat.extend({1.0, 1.0, 0.0});
    const Result<lattice::Lattice> thin = offline::fit_box_lattice(flat, {});
    REQUIRE(thin.ok());
    CHECK(thin->region_bounds().extent().z > 0.0);

    options.resolution = lattice::LatticeDims{5, 6, 7};
    const Result<lattice::Lattice> given = offline::fit_box_lattice(bounds, options);
    REQUIRE(given.ok());
    CHECK(given->dims() == lattice::LatticeDims{5, 6, 7});
}

TEST_CASE("character: a direct threshold beyond any error puts every vertex on the lattice") {
    // The coarse lattice leaves some vertices blended or direct at the default threshold.
    character::CharacterOptions options;
    options.lattice.resolution = lattice::LatticeDims{6, 9, 5};
    CHECK(walker_asset(options)->lattice_vertex_fraction() < 1.0);
    // Even the largest double (threshold * diagonal overflows): weights 0, never NaN.
    for (const double threshold : {1e6, std::numeric_limits<double>::max()}) {
        options.direct_threshold = threshold;
        const auto asset = walker_asset(options);
        CHECK(asset->lattice_vertex_fraction() == 1.0);
        for (const float w : asset->primitives()[0].direct_weight)
            REQUIRE(w == 0.0f);
    }
}

TEST_CASE("character: the refinement budget stays within what a refiner accepts") {
    character::CharacterOptions options;
    CHECK(character::refine_triangle_budget(options, 1000) == 4000);  // refine_budget_factor 4
    options.refine.triangle_budget = 10;                              // below the mesh: the mesh
    CHECK(character::refine_triangle_budget(options, 1000) == 1000);
    options.refine.triangle_budget = 0;
    options.refine_budget_factor = 64.0;
    CHECK(character::refine_triangle_budget(options, refine::max_refine_budget / 2) ==
          refine::max_refine_budget);

    options.refine_budget_factor = 0.5;
    CHECK(validate(options).message() == "character: refine_budget_factor must lie in [1, 64]");
    options = {};
    options.skeletal.rigid_prior = std::numeric_limits<double>::infinity();
    CHECK(validate(options).message() ==
          "character: smoothness and rigid_prior must be positive and finite");
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    CHECK(offline::build_character(std::make_shared<const anim::Model>(std::move(walker).value()),
                                   options)
              .status()
              .message() == "character: smoothness and rigid_prior must be positive and finite");
}

TEST_CASE(
    "character: refinement follows the bend, never splits triangles on direct skinning, and "
    "its CPU path agrees with the unrefined one on the primitive's own vertices") {
    character::CharacterOptions options;
    options.lattice.resolution = lattice::LatticeDims{6, 9, 5};  // some vertices on direct skinning
    options.refine.threshold = 2e-4;
    const auto asset = walker_asset(options);
    const character::LatticePrimitive& lp = asset->primitives()[0];
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0).ok());
    const refine::RefineInstance* refinement = instance.refinement(0);
    REQUIRE(refinement != nullptr);
    const std::uint32_t input_triangles = lp.refine_mesh.triangle_count();
    CHECK(refinement->triangle_count() == input_triangles);  // the rest pose needs nothing

    std::uint32_t most = 0;
    std::vector<glm::vec3> base(lp.embeddings.size()), refined;
    for (int frame = 0; frame < 20; ++frame) {
        REQUIRE(instance.update(0.05f).ok());
        most = std::max(most, refinement->triangle_count());
        refined.resize(refinement->vertex_count());
        REQUIRE(instance.deform_refined(0, 0, refined).ok());
        REQUIRE(instance.deform(0, 0, base).ok());
        for (std::size_t v = 0; v < base.size(); ++v) {
            REQUIRE(glm::length(refined[v] - base[v]) <= 1e-5f * float(lp.refine_mesh.diagonal()));
        }
    }
    CHECK(most > input_triangles);
    // A root touching a directly skinned vertex stays unrefined.
    for (const refine::RootTriangle& root : lp.refine_mesh.roots()) {
        bool touches_direct = false;
        for (const std::uint32_t c : root.corners)
            touches_direct |= lp.direct_weight[c] > 0.0f;
        if (touches_direct) CHECK(root.state == refine::RootState::disabled);
    }
}

TEST_CASE(
    "character: a mass-spring layered on the skeleton jiggles while it moves and settles on "
    "the skeleton's control points when it stops") {
    const auto asset = walker_asset();
    const lattice::Lattice& lattice = asset->skeleton_lattices()[0].lattice;
    Result<control::SpringNetwork> network = control::SpringNetwork::create(
        lattice, control::mass_spring_preset(control::MassSpringPreset::medium));
    REQUIRE(network.ok());
    auto jiggly = test::require_ok(character::CharacterInstance::create(asset));
    auto plain = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(jiggly.controllers(0)
                ->push(std::make_unique<control::MassSpringController>(
                    std::make_shared<const control::SpringNetwork>(std::move(network).value())))
                .ok());
    for (character::CharacterInstance* instance : {&jiggly, &plain}) {
        REQUIRE(instance->animation().animator().play(0, anim::WrapMode::clamp).ok());
    }
    const double diagonal = asset->skeleton_lattices()[0].diagonal;
    const auto largest_gap = [&] {
        double gap = 0.0;
        for (std::size_t c = 0; c < lattice.dims().point_count(); ++c) {
            gap = std::max(
                gap, double(glm::length(jiggly.control_points(0)[c] - plain.control_points(0)[c])));
        }
        return gap / diagonal;
    };
    double moving_gap = 0.0;
    for (int frame = 0; frame < 60; ++frame) {  // the walk cycle plays (1.2 s)
        REQUIRE(jiggly.update(1.0f / 60.0f).ok());
        REQUIRE(plain.update(1.0f / 60.0f).ok());
        moving_gap = std::max(moving_gap, largest_gap());
    }
    CHECK(moving_gap > 1e-3);  // secondary motion is visible
    const long before = test::allocation_count();
    for (int frame = 0; frame < 600; ++frame) {  // held on the last key: the lattice settles
        REQUIRE(jiggly.update(1.0f / 60.0f).ok());
        REQUIRE(plain.update(1.0f / 60.0f).ok());
    }
    CHECK(test::allocation_count() == before);
    CHECK(largest_gap() < 1e-5);
}

TEST_CASE("an asset the caller owns, borrowed: no owner, no count, the same frames") {
    // The model and the asset live here, as values; nothing made from them owns them.
    anim::Model model = test::require_ok(procedural::build_creature(procedural::walker()));
    const character::CharacterAsset asset =
        test::require_ok(offline::build_character(borrow(model), {}));
    CHECK(&asset.model() == &model);
    const std::shared_ptr<const character::CharacterAsset> borrowed = borrow(asset);
    CHECK(borrowed.get() == &asset);
    CHECK(borrowed.use_count() == 0);
    auto pool = test::require_ok(character::RefinementPool::create(borrowed, 1));
    auto mine = test::require_ok(
        character::CharacterInstance::create(borrowed, {.refinement_pool = pool.get()}));
    CHECK(&mine.asset() == &asset);
    CHECK(mine.shared_asset().use_count() == 0);
    CHECK(asset.shared_model().use_count() == 0);
    CHECK(&mine.animation().model() == &model);

    // A shared asset built the same way gives the same frames (also refining from a pool).
    const std::shared_ptr<const character::CharacterAsset> owned = walker_asset();
    auto shared_pool = test::require_ok(character::RefinementPool::create(owned, 1));
    auto shared = test::require_ok(
        character::CharacterInstance::create(owned, {.refinement_pool = shared_pool.get()}));
    CHECK(owned.use_count() == 3);  // here, the pool and the instance
    std::vector<glm::vec3> a(model.meshes[0].primitives[0].vertex_count()), b(a.size());
    REQUIRE(mine.animation().animator().play(0).ok());
    REQUIRE(shared.animation().animator().play(0).ok());
    for (int frame = 0; frame < 5; ++frame) {
        REQUIRE(mine.update(0.1f).ok());
        REQUIRE(shared.update(0.1f).ok());
        REQUIRE(mine.deform(0, 0, a).ok());
        REQUIRE(shared.deform(0, 0, b).ok());
        CHECK(a == b);
        REQUIRE(mine.refinement(0) != nullptr);
        CHECK(mine.refinement(0)->triangle_count() == shared.refinement(0)->triangle_count());
    }
}

TEST_CASE("creating an instance, and every index an instance takes, is checked") {
    const auto asset = build_asset(imported_tube());
    const auto other = build_asset(imported_tube());
    const auto refused = [](Result<character::CharacterInstance> made, const char* words) {
        REQUIRE_FALSE(made.ok());
        CHECK(made.status().code() == StatusCode::invalid_argument);
        CHECK_MESSAGE(made.status().message().find(words) != std::string::npos,
                      made.status().message());
    };
    refused(character::CharacterInstance::create(nullptr), "asset is null");
    refused(character::CharacterInstance::create(asset, {.max_layers = 0}), "max_layers");
    Result<latticeskin::UniquePtr<character::RefinementPool>> pool =
        character::RefinementPool::create(other, 1);
    REQUIRE(pool.ok());
    refused(character::CharacterInstance::create(asset, {.refinement_pool = pool->get()}),
            "another asset");
    CHECK((*pool)->leased() == 0);

    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    const auto lattices = static_cast<std::uint32_t>(asset->skeleton_lattices().size());
    REQUIRE(lattices == 1);
    CHECK(instance.controllers(0) != nullptr);
    CHECK(instance.controllers(lattices) == nullptr);
    CHECK(instance.control_points(0).size() ==
          asset->skeleton_lattices()[0].lattice.dims().point_count());
    CHECK(instance.control_points(lattices).empty());
    CHECK(instance.skinning_matrices(0).size() == asset->skeleton_lattices()[0].joints.size());
    CHECK(instance.skinning_matrices(lattices).empty());
    CHECK(std::as_const(instance).control_points(lattices).empty());
    const auto primitives = static_cast<std::uint32_t>(asset->primitives().size());
    CHECK(instance.refinement(0) != nullptr);
    CHECK(instance.refinement(primitives) == nullptr);
    CHECK(instance.animation().skinning_matrices(1).empty());
    CHECK(instance.animation().morph_weights(1).empty());
    std::vector<glm::vec3> positions(asset->model().meshes[0].primitives[0].vertex_count());
    CHECK(instance.deform(0, 0, positions).ok());
    CHECK_FALSE(instance.deform(1, 0, positions).ok());
    CHECK_FALSE(instance.deform(0, 1, positions).ok());
    CHECK_FALSE(instance.deform_refined(0, primitives, positions).ok());
}
