// A real character on the GPU path (demo::CharacterScene): what the FFD, blend and LBS programs
// compute for every refined vertex (read back with transform feedback) against the character
// layer's CPU path (CharacterInstance::deform_refined), and the image the GPU draws against the
// CPU-deformed surface drawn with the pass-through program.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <latticeskin/character/character.h>
#include <latticeskin/demo/character_scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>

#include "gl_test_support.h"
#include "test_support.h"

using namespace latticeskin;
using namespace latticeskin::test;

namespace {

std::shared_ptr<const character::CharacterAsset> build(Result<anim::Model> model,
                                                       const character::CharacterOptions& options) {
    REQUIRE_MESSAGE(model.ok(), model.status().message());
    Result<character::CharacterAsset> asset = offline::build_character(
        std::make_shared<const anim::Model>(std::move(model).value()), options);
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

// The walker with a coarse lattice: the fit leaves many vertices blended or on direct skinning.
character::CharacterOptions coarse_walker_options() {
    character::CharacterOptions options;
    options.lattice.resolution = lattice::LatticeDims{6, 9, 5};
    options.refine.threshold = 5e-4;  // refines visibly within a few frames
    return options;
}

std::unique_ptr<demo::CharacterScene> make_scene(
    GlFixture& f, std::shared_ptr<const character::CharacterAsset> asset) {
    Result<std::unique_ptr<demo::CharacterScene>> scene =
        demo::CharacterScene::create(f.renderer, std::move(asset), "test");
    REQUIRE_MESSAGE(scene.ok(), scene.status().message());
    return std::move(scene).value();
}

struct ParityReport {
    double position = 0;  // largest error, as a fraction of the deformed bounding-box diagonal
    double normal = 0;    // largest per-component error of unit normals
    std::size_t vertices[3] = {};  // compared per program: lattice, direct, blend
    std::size_t refined = 0;       // midpoints among them (beyond the primitives' own vertices)
};

// At each of `times`, every lattice draw's refined vertices (its own without refinement) through
// every program that draws them: the lattice program for vertices on the lattice, LBS for those
// on direct skinning, and the blend program for all (it draws every triangle with a corner on
// the skin).
ParityReport transform_feedback_parity(GlFixture& f, demo::CharacterScene& scene,
                                       std::initializer_list<double> times) {
    ParityReport report;
    character::CharacterInstance& instance = scene.instance();
    const character::CharacterAsset& asset = instance.asset();
    for (const double time : times) {
        REQUIRE(scene.update(time * scene.duration(), 0.0).ok());
        for (const demo::CharacterScene::LatticeDraw& draw : scene.lattice_draws()) {
            const character::LatticePrimitive& lp = asset.primitives()[draw.lattice_primitive];
            const refine::RefineInstance* refinement = instance.refinement(draw.lattice_primitive);
            const anim::Primitive& primitive =
                asset.model().meshes[lp.mesh].primitives[lp.primitive];
            const auto n = refinement != nullptr
                               ? static_cast<std::uint32_t>(refinement->vertices().size())
                               : primitive.vertex_count();
            REQUIRE(draw.mesh.vertex_count() == n);
            std::vector<glm::vec3> cpu(n), cpu_normals(n);
            if (refinement != nullptr) {
                REQUIRE(instance
                            .deform_refined(draw.mesh_instance, draw.lattice_primitive, cpu,
                                            cpu_normals)
                            .ok());
            } else {
                REQUIRE(instance.deform(draw.mesh_instance, draw.primitive, cpu, cpu_normals).ok());
            }
            lattice::AabbF box;
            for (const glm::vec3& p : cpu)
                box.extend(p);
            const double diagonal = glm::length(glm::dvec3(box.extent()));
            const bool skinned = draw.mesh.buffers().layout().joint_count > 0;
            report.refined += n - lp.direct_weight.size();
            // The partition: each triangle drawn by the program its corners call for.
            std::uint32_t kinds[3] = {};
            const std::span<const std::uint32_t> indices =
                refinement != nullptr ? refinement->indices() : primitive.indices;
            for (std::size_t t = 0; t < indices.size(); t += 3) {
                int on_skin = 0, fully_direct = 0;
                for (std::size_t c = 0; c < 3; ++c) {
                    const std::uint32_t v = indices[t + c];
                    const float w = v < lp.direct_weight.size() ? lp.direct_weight[v] : 0.0f;
                    on_skin += w > 0.0f;
                    fully_direct += w == 1.0f;
                }
                ++kinds[fully_direct == 3 ? 1 : on_skin > 0 ? 2 : 0];
            }
            CHECK(draw.mesh.counts().lattice == kinds[0]);
            CHECK(draw.mesh.counts().direct == kinds[1]);
            CHECK(draw.mesh.counts().blend == kinds[2]);
            for (const gl::Deformation kind :
                 {gl::Deformation::lattice, gl::Deformation::direct, gl::Deformation::blend}) {
                if (kind != gl::Deformation::lattice && !skinned) continue;
                std::vector<glm::vec3> gpu(n), gpu_normals(n);
                const Status status = f.renderer.deform_vertices(draw.mesh.buffers(),
                                                                 &scene.deformer(lp.skin_lattice),
                                                                 kind, {0, n}, gpu, gpu_normals);
                REQUIRE_MESSAGE(status.ok(), status.message());
                for (std::uint32_t v = 0; v < n; ++v) {
                    const float w = v < lp.direct_weight.size() ? lp.direct_weight[v] : 0.0f;
                    const bool drawn_by = kind == gl::Deformation::blend    ? true
                                          : kind == gl::Deformation::direct ? w == 1.0f
                                                                            : w == 0.0f;
                    if (!drawn_by) continue;
                    ++report.vertices[static_cast<int>(kind)];
                    report.position = std::max(
                        report.position,
                        double(glm::length(glm::dvec3(gpu[v]) - glm::dvec3(cpu[v]))) / diagonal);
                    if (glm::length(cpu_normals[v]) == 0.0f) continue;  // no rest normal
                    for (int c = 0; c < 3; ++c) {
                        report.normal = std::max(
                            report.normal, double(std::abs(gpu_normals[v][c] - cpu_normals[v][c])));
                    }
                }
            }
        }
    }
    return report;
}

void check_report(const ParityReport& report, const std::string& what) {
    MESSAGE(what, ": largest position error ", report.position, " of the diagonal, normal error ",
            report.normal, "; vertices compared: ", report.vertices[0], " lattice, ",
            report.vertices[1], " direct, ", report.vertices[2], " blend (", report.refined,
            " refinement midpoints)");
    CHECK(report.position <= 1e-5);
    CHECK(report.normal <= 1e-5);
    CHECK(report.vertices[0] > 0);
}

}  // namespace

TEST_CASE("the walker's refined vertices on the GPU match the character layer's CPU path") {
    const auto asset =
        build(procedural::build_creature(procedural::walker()), coarse_walker_options());
    const character::LatticePrimitive& lp = asset->primitives()[0];
    const std::size_t direct = static_cast<std::size_t>(
        std::count(lp.direct_weight.begin(), lp.direct_weight.end(), 1.0f));
    REQUIRE(direct > 0);                          // some vertices on direct skinning
    REQUIRE(lp.direct_vertices.size() > direct);  // and some blended
    REQUIRE(asset->model().meshes[0].primitives[0].influences.per_vertex <= 4);
    for (int p = 0; p < gl::kFfdPathCount; ++p) {
        const auto path = static_cast<gl::FfdPath>(p);
        CAPTURE(gl::to_string(path));
        GlFixture f = make_fixture(path);
        std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
        const ParityReport report = transform_feedback_parity(f, *scene, {0.15, 0.4, 0.7});
        check_report(report, std::string("walker, ") + gl::to_string(path) + " path");
        CHECK(report.refined > 0);
        CHECK(report.vertices[1] > 0);
        CHECK(report.vertices[2] > report.vertices[1]);
        CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
    }
}

TEST_CASE("CesiumMan's refined vertices on the GPU match the character layer's CPU path") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    const auto asset =
        build(gltf::import_file(shared / "assets/gltf/CesiumMan/glTF-Binary/CesiumMan.glb"), {});
    REQUIRE(asset->model().meshes[0].primitives[0].influences.per_vertex <= 4);
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
    const ParityReport report = transform_feedback_parity(f, *scene, {0.3, 0.8});
    check_report(report, "CesiumMan, uniform path");
    CHECK(report.refined > 0);
    CHECK(report.vertices[2] > 0);  // its blended vertices
}

TEST_CASE("without refinement the primitive's own vertices are drawn, just as exactly") {
    character::CharacterOptions options = coarse_walker_options();
    options.refinement = false;
    const auto asset = build(procedural::build_creature(procedural::walker()), options);
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
    REQUIRE(scene->instance().refinement(0) == nullptr);
    const ParityReport report = transform_feedback_parity(f, *scene, {0.2, 0.6});
    check_report(report, "walker without refinement");
    CHECK(report.refined == 0);
    CHECK(report.vertices[1] > 0);
}

TEST_CASE("directly skinned vertices that a morph target displaces get their morphed rest data") {
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    // A morph target that lifts the tail (the vertices behind the body) at weight 0.7.
    anim::Primitive& primitive = walker->meshes[0].primitives[0];
    anim::MorphTarget lift;
    lift.positions.resize(primitive.vertex_count(), glm::vec3(0.0f));
    std::size_t lifted = 0;
    for (std::uint32_t v = 0; v < primitive.vertex_count(); ++v) {
        if (primitive.positions[v].z < -0.3f) {
            lift.positions[v] = glm::vec3(0.0f, 0.08f, -0.03f);
            ++lifted;
        }
    }
    REQUIRE(lifted > 0);
    primitive.morph_targets.push_back(lift);
    walker->meshes[0].default_weights = {0.7f};
    walker->rest_morph_weights = {0.7f};
    REQUIRE(walker->validate().ok());
    const auto asset = build(std::move(walker), coarse_walker_options());
    const character::LatticePrimitive& lp = asset->primitives()[0];
    REQUIRE(lp.direct_vertices.size() >= lifted);  // the displaced vertices skin directly
    REQUIRE_FALSE(lp.direct_part.morph_targets.empty());
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
    const ParityReport report = transform_feedback_parity(f, *scene, {0.25, 0.5});
    check_report(report, "walker with a morphed tail");
    CHECK(report.vertices[1] >= 2 * lifted);  // at both times
}

TEST_CASE("unskinned and morph-only primitives are drawn from the CPU reference path") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    for (const char* name : {"BoxAnimated/glTF-Binary/BoxAnimated.glb",
                             "MorphPrimitivesTest/glTF-Binary/MorphPrimitivesTest.glb"}) {
        CAPTURE(name);
        const auto asset = build(gltf::import_file(shared / "assets/gltf" / name), {});
        GlFixture f = make_fixture(gl::FfdPath::uniform, 64, 64);
        std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
        CHECK(scene->lattice_draws().empty());
        REQUIRE(scene->update(0.5 * scene->duration(), 0.0).ok());
        const demo::SceneStats stats = scene->stats();
        CHECK(stats.reference_triangles > 0);
        CHECK(stats.triangles() == stats.reference_triangles);
        // What is drawn is what the CPU path deformed: the bounds come from it, and the frame
        // framed on them is covered.
        const demo::Orbit orbit;
        f.context.bind_framebuffer();
        f.context.gl().ClearColor(0, 0, 0, 1);
        f.context.gl().Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        REQUIRE(scene->draw(f.renderer, demo::orbit_camera(scene->bounds(), orbit, 1.0f), {}).ok());
        const demo::Image image = f.context.read_pixels();
        int covered = 0;
        for (std::size_t i = 0; i < image.rgba.size(); i += 4)
            covered += image.rgba[i] + image.rgba[i + 1] + image.rgba[i + 2] > 0;
        CHECK(covered > 64 * 64 / 20);
        CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
    }
}

TEST_CASE("the walker drawn by the GPU programs matches its CPU-deformed surface drawn as is") {
    const auto asset =
        build(procedural::build_creature(procedural::walker()), coarse_walker_options());
    const int size = 160;
    for (int p = 0; p < gl::kFfdPathCount; ++p) {
        const auto path = static_cast<gl::FfdPath>(p);
        CAPTURE(gl::to_string(path));
        GlFixture f = make_fixture(path, size, size);
        std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
        REQUIRE(scene->update(0.35 * scene->duration(), 0.0).ok());
        const demo::SceneStats stats = scene->stats();
        REQUIRE(stats.blend_triangles > 0);
        REQUIRE(stats.direct_triangles > 0);

        // The CPU path's refined surface, as a pass-through mesh.
        character::CharacterInstance& instance = scene->instance();
        const refine::RefineInstance* refinement = instance.refinement(0);
        REQUIRE(refinement != nullptr);
        const std::size_t n = refinement->vertices().size();
        std::vector<glm::vec3> positions(n), normals(n);
        std::vector<glm::vec2> uvs;
        for (const refine::RefineVertex& v : refinement->vertices())
            uvs.push_back(v.uv);
        REQUIRE(instance.deform_refined(0, 0, positions, normals).ok());
        gl::MeshLayout layout;
        layout.uvs = true;
        Result<gl::MeshBuffers> cpu = f.renderer.create_mesh(layout);
        REQUIRE(cpu.ok());
        gl::VertexStreams streams;
        streams.positions = positions;
        streams.normals = normals;
        streams.uvs = uvs;
        const gl::VertexRange all{0, static_cast<std::uint32_t>(n)};
        REQUIRE(cpu->upload_vertices(streams, std::span(&all, 1)).ok());
        const gl::IndexRange triangles{0, static_cast<std::uint32_t>(refinement->indices().size())};
        REQUIRE(cpu->upload_indices(refinement->indices(), std::span(&triangles, 1)).ok());
        REQUIRE(cpu->set_draw_ranges(gl::Deformation::none, std::span(&triangles, 1)).ok());

        const demo::Orbit orbit;
        const gl::Camera camera = demo::orbit_camera(scene->bounds(), orbit, 1.0f);
        demo::SceneDraw draw;
        draw.light_direction = demo::key_light(orbit);
        const auto render = [&](bool gpu) {
            f.context.bind_framebuffer();
            f.context.gl().ClearColor(0.1f, 0.1f, 0.15f, 1.0f);
            f.context.gl().Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            if (gpu) {
                REQUIRE(scene->draw(f.renderer, camera, draw).ok());
            } else {
                gl::DrawOptions options;
                options.base_color = scene->lattice_draws()[0].material.base_color;
                options.light_direction = draw.light_direction;
                REQUIRE(f.renderer.draw(*cpu, nullptr, camera, options).ok());
            }
            return f.context.read_pixels();
        };
        const demo::Image gpu = render(true);
        const demo::Image reference = render(false);
        int different = 0, covered = 0, largest = 0;
        for (std::size_t i = 0; i < gpu.rgba.size(); i += 4) {
            int difference = 0;
            for (std::size_t c = 0; c < 3; ++c) {
                difference = std::max(difference,
                                      std::abs(int(gpu.rgba[i + c]) - int(reference.rgba[i + c])));
            }
            different += difference > 1;
            largest = std::max(largest, difference);
            covered += reference.rgba[i] != reference.rgba[0] ||
                       reference.rgba[i + 1] != reference.rgba[1];
        }
        const double fraction = double(different) / (size * size);
        MESSAGE(std::string(gl::to_string(path)), " path: ", different, " of ", size * size,
                " pixels differ by more than 1 (", fraction * 100, "%), largest difference ",
                largest, "; the walker covers ", covered, "; triangles: ", stats.lattice_triangles,
                " FFD, ", stats.blend_triangles, " blend, ", stats.direct_triangles, " LBS");
        CHECK(covered > size * size / 20);
        CHECK(fraction <= 0.005);
        CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
    }
}
