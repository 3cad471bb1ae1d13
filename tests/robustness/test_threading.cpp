// Shared assets, private instances: one imported Model shared by several threads, each with its
// own ModelInstance playing its own clips; one Lattice with its grouped embeddings shared by
// threads that each embed points and deform their own control points; one CharacterAsset whose
// instances (skeletal lattice, refinement, jiggle) update on their own threads. Every thread's
// results must equal the same work done sequentially, bit for bit. scripts/test --tsan runs this
// program (label threading) under ThreadSanitizer, which also reports any data race on the way.
#include <doctest/doctest.h>

#include <cmath>
#include <latch>
#include <memory>
#include <random>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/anim/instance.h>
#include <latticeskin/character/character.h>
#include <latticeskin/control/mass_spring.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/gltf/writer.h>
#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/procedural/creature.h>

#include "models.h"
#include "require_ok.h"
#include "test_support.h"

using namespace latticeskin;

namespace {

constexpr std::uint32_t thread_count = 4;

// Runs work(i) for every i, once on `thread_count` threads at once and once in turn on this
// thread, and checks that each gives the same, non-empty result both times. Work uses no
// doctest macro (it runs on other threads): it returns an empty result when a call fails.
template <class Work>
void check_parallel_equals_sequential(Work work) {
    using Output = decltype(work(0u));
    latticeskin::Vector<Output> sequential(thread_count);
    for (std::uint32_t i = 0; i < thread_count; ++i)
        sequential[i] = work(i);
    latticeskin::Vector<Output> parallel(thread_count);
    latticeskin::Vector<std::thread> threads;
    std::latch start(thread_count);  // all threads begin their work together
    for (std::uint32_t i = 0; i < thread_count; ++i) {
        threads.emplace_back([&parallel, &work, &start, i] {
            start.arrive_and_wait();
            parallel[i] = work(i);
        });
    }
    for (std::thread& thread : threads)
        thread.join();
    for (std::uint32_t i = 0; i < thread_count; ++i) {
        INFO("thread " << i);
        CHECK(!sequential[i].empty());
        CHECK(parallel[i] == sequential[i]);
    }
}

// Instance `index` of the model: its own clip, speed, start time and (for odd indices) a
// cross-fade; every mesh instance deformed on each of `frames` frames, positions and normals
// appended. Empty when a call fails.
latticeskin::Vector<glm::vec3> play_instance(const std::shared_ptr<const anim::Model>& model,
                                             std::uint32_t index, int frames) {
    anim::ModelInstance instance(model);
    const std::uint32_t clips = std::uint32_t(model->clips.size());
    if (clips > 0) {
        const float speed = 1.0f + 0.25f * float(index);
        if (!instance.animator()
                 .play(index % clips, anim::WrapMode::loop, speed, 0.1f * float(index))
                 .ok())
            return {};
        if (clips > 1 && index % 2 == 1 &&
            !instance.animator().cross_fade((index + 1) % clips, 0.4f).ok())
            return {};
    }
    latticeskin::Vector<glm::vec3> out;
    latticeskin::Vector<glm::vec3> positions, normals;
    for (int frame = 0; frame < frames; ++frame) {
        if (!instance.update(1.0f / 30.0f).ok()) return {};
        for (std::uint32_t i = 0; i < model->mesh_instances.size(); ++i) {
            const anim::Mesh& mesh = model->meshes[model->mesh_instances[i].mesh];
            for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
                positions.resize(mesh.primitives[p].vertex_count());
                normals.resize(mesh.primitives[p].normals.size());
                if (!instance.deform(i, p, positions, normals).ok()) return {};
                out.insert(out.end(), positions.begin(), positions.end());
                out.insert(out.end(), normals.begin(), normals.end());
            }
        }
    }
    return out;
}

void check_instances_of(const anim::Model& imported, int frames) {
    const auto model = std::make_shared<const anim::Model>(imported);
    check_parallel_equals_sequential(
        [&model, frames](std::uint32_t index) { return play_instance(model, index, frames); });
}

}  // namespace

TEST_CASE("instances of one imported model update in parallel exactly as in sequence") {
    // Morph targets, six influences per vertex, every interpolation, a rigid mesh.
    const Result<latticeskin::Vector<std::uint8_t>> bytes =
        gltf::write_model(test::everything_model(), gltf::Container::glb);
    REQUIRE(bytes.ok());
    const Result<anim::Model> imported = gltf::import_memory(*bytes, "everything.glb");
    REQUIRE_MESSAGE(imported.ok(), imported.status().message());
    check_instances_of(*imported, 120);
}

TEST_CASE("instances of a shared sample character update in parallel exactly as in sequence") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    // Fox: 24 joints, three clips, 1728 vertices.
    const Result<anim::Model> fox =
        gltf::import_file(shared / "assets/gltf/Fox/glTF-Binary/Fox.glb");
    REQUIRE_MESSAGE(fox.ok(), fox.status().message());
    check_instances_of(*fox, 30);
}

TEST_CASE("one lattice shared by threads that embed and deform on their own") {
    const Result<lattice::Lattice> made = offline::make_twisted_lattice({7, 7, 8});
    REQUIRE(made.ok());
    const lattice::Lattice& lattice = *made;
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    latticeskin::Vector<glm::dvec3> points;
    latticeskin::Vector<glm::vec3> rest;
    for (int i = 0; i < 2000; ++i) {
        const lattice::EmbeddingD e{std::uint32_t(rng() % lattice.cell_count()),
                                    glm::dvec3(unit(rng), unit(rng), unit(rng))};
        points.push_back(lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(), e));
        rest.push_back(glm::vec3(points.back()));
    }
    latticeskin::Vector<lattice::Embedding> embeddings(points.size());
    REQUIRE(lattice::embed_points(lattice, points, embeddings).ok());
    const Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(lattice.dims(), embeddings, rest);
    REQUIRE(groups.ok());

    // Embedding: each thread a different share of the points, from the shared LTT.
    check_parallel_equals_sequential([&](std::uint32_t index) {
        latticeskin::Vector<glm::dvec3> found;
        for (std::size_t i = index; i < points.size(); i += 7 * thread_count) {
            const lattice::EmbedResult result = lattice::embed_point(lattice, points[i]);
            found.push_back(glm::dvec3(result.embedding.cell, 0, 0) + result.embedding.stu);
        }
        return found;
    });
    // Deformation: each thread turns its own copy of the control points, frame after frame.
    check_parallel_equals_sequential([&](std::uint32_t index) {
        latticeskin::Vector<glm::vec3> control_points(lattice.dims().point_count());
        latticeskin::Vector<glm::vec3> out(points.size());
        latticeskin::Vector<glm::vec3> all;
        for (int frame = 0; frame < 20; ++frame) {
            const float angle = 0.05f * float(frame) * float(index + 1);
            const glm::mat4 turn = glm::rotate(glm::mat4(1.0f), angle, glm::vec3(0, 0, 1));
            const latticeskin::Vector<glm::vec3> rest_points = lattice.rest_points_float();
            for (std::size_t i = 0; i < control_points.size(); ++i) {
                const float lift = 0.01f * float(index) * std::sin(float(i + frame));
                control_points[i] =
                    glm::vec3(turn * glm::vec4(rest_points[i], 1.0f)) + glm::vec3(0, 0, lift);
            }
            if (!lattice::FfdDeformJob{&*groups, control_points, out}.run())
                return latticeskin::Vector<glm::vec3>{};
            all.insert(all.end(), out.begin(), out.end());
        }
        return all;
    });
}

TEST_CASE("characters of one shared asset update in parallel exactly as in sequence") {
    // The walker: skeletal lattice, refinement, blended vertices (a coarse lattice) and a
    // mass-spring jiggle on top; everything a frame touches is per instance.
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    character::CharacterOptions options;
    options.lattice.resolution = lattice::LatticeDims{6, 9, 5};
    Result<character::CharacterAsset> built = offline::build_character(
        std::make_shared<const anim::Model>(std::move(walker).value()), options);
    REQUIRE_MESSAGE(built.ok(), built.status().message());
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    Result<control::SpringNetwork> springs =
        control::SpringNetwork::create(asset->skeleton_lattices()[0].lattice);
    REQUIRE(springs.ok());
    const auto network = std::make_shared<const control::SpringNetwork>(std::move(springs).value());
    check_parallel_equals_sequential([&](std::uint32_t index) {
        auto character = test::require_ok(character::CharacterInstance::create(asset));
        if (!character.animation()
                 .animator()
                 .play(0, anim::WrapMode::loop, 1.0f, 0.2f * float(index))
                 .ok() ||
            !character.controllers(0)
                 ->push(std::make_unique<control::MassSpringController>(network))
                 .ok())
            return latticeskin::Vector<glm::vec3>{};
        latticeskin::Vector<glm::vec3> out, refined;
        for (int frame = 0; frame < 30; ++frame) {
            if (!character.update(1.0f / 30.0f).ok()) return latticeskin::Vector<glm::vec3>{};
            refined.resize(character.refinement(0)->vertex_count());
            if (!character.deform_refined(0, 0, refined).ok())
                return latticeskin::Vector<glm::vec3>{};
            out.insert(out.end(), refined.begin(), refined.end());
        }
        return out;
    });
}
