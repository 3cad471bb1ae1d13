// Numerical edge cases with defined results: models at 1e-4 and 1e4 units through the whole
// import -> instance -> skinning (and lattice) path, points exactly on shared cell faces, points
// no cell can hold, and finite values whose squares overflow float. (Newton that does not
// converge, and embedding at faces and corners and at extreme scales in double, are in
// tests/lattice/test_embed.cpp.)
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/anim/instance.h>
#include <latticeskin/gltf/writer.h>
#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/generators.h>

#include "models.h"
#include "raw_gltf.h"

using namespace latticeskin;

namespace {

// The closed-form arm (tests/gltf/models.h) authored at `scale` units: every length scaled.
anim::Model arm_in_units(float scale) {
    anim::Model model = test::bending_arm();
    for (anim::Transform& rest : model.skeleton.rest)
        rest.translation *= scale;
    anim::Primitive& primitive = model.meshes[0].primitives[0];
    for (glm::vec3& p : primitive.positions)
        p *= scale;
    primitive.bounds_min *= scale;
    primitive.bounds_max *= scale;
    for (glm::mat4& m : model.skins[0].inverse_bind_matrices)
        m[3] = glm::vec4(glm::vec3(m[3]) * scale, 1.0f);
    return model;
}

// The same arm at unit lengths under a root joint scaled by `scale` (a unit conversion in the
// hierarchy): vertices authored where the scaled joints put them, inverse binds undoing
// `scale` (so they hold factors of 1/scale).
anim::Model arm_under_scaled_root(float scale) {
    anim::Model model = test::bending_arm();
    model.skeleton.rest[0].scale = glm::vec3(scale);
    anim::Primitive& primitive = model.meshes[0].primitives[0];
    for (glm::vec3& p : primitive.positions)
        p *= scale;
    primitive.bounds_min *= scale;
    primitive.bounds_max *= scale;
    const glm::mat4 root = glm::scale(glm::mat4(1.0f), glm::vec3(scale));
    const glm::mat4 elbow = root * glm::translate(glm::mat4(1.0f), glm::vec3(0, 1, 0));
    model.skins[0].inverse_bind_matrices = {glm::inverse(root), glm::inverse(elbow)};
    return model;
}

std::shared_ptr<const anim::Model> written_and_imported(const anim::Model& model,
                                                        gltf::Container container) {
    REQUIRE(model.validate().ok());
    const Result<latticeskin::Vector<std::uint8_t>> bytes = gltf::write_model(model, container);
    REQUIRE(bytes.ok());
    Result<anim::Model> imported = gltf::import_memory(*bytes, "scaled");
    REQUIRE_MESSAGE(imported.ok(), imported.status().message());
    return std::make_shared<const anim::Model>(std::move(imported).value());
}

// Deformed positions at `degrees` of the bend, divided by `scale`, against the closed form.
double worst_relative_error(anim::ModelInstance& instance, float scale) {
    double worst = 0.0;
    std::vector<glm::vec3> positions(3), normals(3);
    for (const float time : {0.0f, 0.25f, 0.5f, 1.0f}) {
        REQUIRE(instance.animator().play(0, anim::WrapMode::clamp, 1.0f, time).ok());
        instance.evaluate();
        REQUIRE(instance.deform(0, 0, positions, normals).ok());
        const test::ArmPose expected = test::bending_arm_at(90.0f * time);
        for (std::size_t v = 0; v < 3; ++v) {
            worst =
                std::max<double>(worst, glm::length(positions[v] / scale - expected.positions[v]));
            worst = std::max<double>(worst, glm::length(normals[v] - expected.normals[v]));
        }
    }
    return worst;
}

}  // namespace

TEST_CASE("models at 1e-4 and 1e4 units skin to the closed form, relative to their size") {
    for (const float scale : {1e-4f, 1.0f, 1e4f}) {
        for (const gltf::Container container :
             {gltf::Container::glb, gltf::Container::gltf_embedded}) {
            INFO("scale " << scale << (container == gltf::Container::glb ? " .glb" : " .gltf"));
            anim::ModelInstance units(written_and_imported(arm_in_units(scale), container));
            CHECK(worst_relative_error(units, scale) < 2e-6);
            anim::ModelInstance rooted(
                written_and_imported(arm_under_scaled_root(scale), container));
            CHECK(worst_relative_error(rooted, scale) < 2e-6);
        }
    }
}

TEST_CASE("a lattice around an imported model at 1e-4 and 1e4 units follows its joint exactly") {
    // A box lattice fitted around the imported arm, its control points moved by the elbow's
    // skinning matrix: by affine invariance every embedded vertex moves by that matrix too.
    for (const float scale : {1e-4f, 1.0f, 1e4f}) {
        INFO("scale " << scale);
        const auto model = written_and_imported(arm_in_units(scale), gltf::Container::glb);
        anim::ModelInstance instance(model);
        REQUIRE(instance.animator().play(0, anim::WrapMode::clamp, 1.0f, 0.7f).ok());
        instance.evaluate();
        const glm::mat4 elbow = instance.skinning_matrices(0)[1];

        const anim::Primitive& primitive = model->meshes[0].primitives[0];
        const glm::dvec3 pad(0.5 * scale);
        const Result<lattice::Lattice> lattice =
            offline::make_box_lattice(lattice::Aabb{glm::dvec3(primitive.bounds_min) - pad,
                                                    glm::dvec3(primitive.bounds_max) + pad},
                                      {5, 5, 5});
        REQUIRE(lattice.ok());
        std::vector<lattice::Embedding> embeddings(primitive.vertex_count());
        const Result<lattice::EmbedStats> stats =
            lattice::embed_points(*lattice, primitive.positions, embeddings);
        REQUIRE(stats.ok());
        CHECK(stats->inside == primitive.vertex_count());
        const Result<lattice::CellGroupedEmbeddings> groups =
            lattice::CellGroupedEmbeddings::create(lattice->dims(), embeddings,
                                                   primitive.positions);
        REQUIRE(groups.ok());
        latticeskin::Vector<glm::vec3> control_points = lattice->rest_points_float();
        for (glm::vec3& p : control_points)
            p = glm::vec3(elbow * glm::vec4(p, 1.0f));
        std::vector<glm::vec3> out(primitive.vertex_count());
        REQUIRE(lattice::FfdDeformJob{&*groups, control_points, out}.run());
        for (std::size_t v = 0; v < out.size(); ++v) {
            const glm::vec3 expected = glm::vec3(elbow * glm::vec4(primitive.positions[v], 1.0f));
            CHECK(glm::length(out[v] - expected) / scale < 1e-5f);
        }
    }
}

TEST_CASE("points exactly on a face, edge or corner shared by cells deform to one position") {
    const Result<lattice::Lattice> lattice = offline::make_twisted_lattice({6, 6, 7});
    REQUIRE(lattice.ok());
    const lattice::LatticeDims& dims = lattice->dims();
    // Deformed control points: the rest ones pushed around smoothly but unevenly.
    latticeskin::Vector<glm::vec3> control_points = lattice->rest_points_float();
    for (std::size_t i = 0; i < control_points.size(); ++i) {
        const float f = float(i);
        control_points[i] += 0.1f * glm::vec3(std::sin(f), std::cos(1.7f * f), std::sin(0.3f * f));
    }
    const float size = float(glm::length(lattice->control_bounds().extent()));
    std::vector<lattice::Embedding> embeddings;
    std::vector<glm::vec3> rest;
    double worst = 0.0;
    const glm::uvec3 cells = dims.cells();
    for (std::uint32_t cell = 0; cell < dims.cell_count(); ++cell) {
        const glm::uvec3 c = dims.cell_coords(cell);
        for (int axis = 0; axis < 3; ++axis) {
            if (c[axis] + 1 == cells[axis]) continue;
            glm::uvec3 next = c;
            ++next[axis];
            // On the shared face: its corners, edge midpoints and centre.
            for (int code = 0; code < 9; ++code) {
                glm::vec3 here(float(code % 3) * 0.5f, float(code / 3) * 0.5f, 0.0f);
                here = axis == 0   ? glm::vec3(1.0f, here.x, here.y)
                       : axis == 1 ? glm::vec3(here.x, 1.0f, here.y)
                                   : glm::vec3(here.x, here.y, 1.0f);
                glm::vec3 there = here;
                there[axis] = 0.0f;
                const lattice::Embedding a{cell, here};
                const lattice::Embedding b{dims.cell_index(next), there};
                const glm::vec3 pa = lattice::evaluate_ffd(dims, control_points, a);
                const glm::vec3 pb = lattice::evaluate_ffd(dims, control_points, b);
                worst = std::max<double>(worst, glm::length(pa - pb) / size);
                embeddings.insert(embeddings.end(), {a, b});
                rest.insert(rest.end(), {pa, pb});
            }
        }
    }
    CHECK(worst < 1e-6);
    // The grouped per-frame kernel agrees on both sides too.
    const Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(dims, embeddings, rest);
    REQUIRE(groups.ok());
    std::vector<glm::vec3> out(rest.size());
    REQUIRE(lattice::FfdDeformJob{&*groups, control_points, out}.run());
    double kernel = 0.0;
    for (std::size_t i = 0; i < out.size(); i += 2) {
        kernel = std::max<double>(kernel, glm::length(out[i] - out[i + 1]) / size);
        kernel = std::max<double>(kernel, glm::length(out[i] - rest[i]) / size);
    }
    CHECK(kernel < 1e-6);
}

TEST_CASE("the region's corners in float, NaN, infinite and far points: defined results") {
    const Result<lattice::Lattice> lattice = offline::make_bulged_lattice({6, 6, 6});
    REQUIRE(lattice.ok());
    const lattice::Aabb& region = lattice->region_bounds();
    std::vector<glm::vec3> points;
    for (int corner = 0; corner < 8; ++corner) {
        points.push_back(glm::vec3(glm::mix(
            region.min, region.max, glm::dvec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1))));
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float infinity = std::numeric_limits<float>::infinity();
    const std::size_t first_bad = points.size();
    points.insert(points.end(),
                  {glm::vec3(nan, 0, 0), glm::vec3(0, infinity, 0), glm::vec3(0, 0, -infinity),
                   glm::vec3(3e38f, 0, 0), glm::vec3(1e-40f, 0, 0)});
    for (std::size_t i = first_bad; i + 1 < points.size(); ++i) {
        INFO("point " << i);
        CHECK(lattice::embed_point(*lattice, glm::dvec3(points[i])).outcome ==
              lattice::EmbedOutcome::outside);
    }
    // The bulged lattice's region is centred on the origin: a denormal there is inside.
    CHECK(lattice::embed_point(*lattice, glm::dvec3(points.back())).outcome ==
          lattice::EmbedOutcome::inside);

    // Embedding them all is not an error; whatever is outside keeps its position, and the
    // corners (inside, or just outside after rounding to float) come back where they were.
    std::vector<lattice::Embedding> embeddings(points.size());
    const Result<lattice::EmbedStats> stats = lattice::embed_points(*lattice, points, embeddings);
    REQUIRE(stats.ok());
    CHECK(stats->outside >= 4);
    const Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(lattice->dims(), embeddings, points);
    REQUIRE(groups.ok());
    std::vector<glm::vec3> out(points.size());
    REQUIRE(lattice::FfdDeformJob{&*groups, lattice->rest_points_float(), out}.run());
    const float size = float(glm::length(region.extent()));
    for (std::size_t i = 0; i < first_bad; ++i)
        CHECK(glm::length(out[i] - points[i]) / size < 1e-5f);
    CHECK(std::isnan(out[first_bad].x));
    for (std::size_t i = first_bad + 1; i + 1 < points.size(); ++i)
        CHECK(out[i] == points[i]);
}

TEST_CASE("rotation keys and normals whose squares overflow float still normalise") {
    // Found by the glb fuzz target: a rotation key of length 1e24 became (0, 0, 0, 0).
    test::RawGltf raw = test::triangle();
    const std::vector<float> normals = {0, 3e20f, 0, 1e30f, 0, 1e30f, 0, 0, 1};
    raw.json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] =
        raw.accessor(raw.view(normals), 5126, 3, "VEC3");
    const std::vector<float> times = {0, 1};
    const std::vector<float> keys = {0, 1e24f, 0, 1e24f, 0, 0, 0, 1};
    raw.animate(raw.accessor(raw.view(times), 5126, 2, "SCALAR", {{"min", {0}}, {"max", {1}}}),
                raw.accessor(raw.view(keys), 5126, 2, "VEC4"), 0, "rotation");
    const test::Imported imported = test::import(raw);
    REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
    const anim::Primitive& primitive = imported.model->meshes[0].primitives[0];
    const float half = std::sqrt(0.5f);
    CHECK(glm::length(primitive.normals[0] - glm::vec3(0, 1, 0)) < 1e-6f);
    CHECK(glm::length(primitive.normals[1] - glm::vec3(half, 0, half)) < 1e-6f);
    const anim::AnimationClip& clip = imported.model->clips[0];
    const std::span<const float> first = clip.track_values(clip.tracks[0]).subspan(0, 4);
    CHECK(std::abs(first[0]) < 1e-6f);
    CHECK(std::abs(first[1] - half) < 1e-6f);
    CHECK(std::abs(first[2]) < 1e-6f);
    CHECK(std::abs(first[3] - half) < 1e-6f);
}
