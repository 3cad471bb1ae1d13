// A real character on the GPU path (demo::CharacterScene): what the FFD, blend and LBS programs
// compute for every refined vertex (read back with transform feedback) against the character
// layer's CPU path (CharacterInstance::deform_refined), and the image the GPU draws against the
// CPU-deformed surface drawn with the pass-through program.
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>

#include <latticeskin/character/character.h>
#include <latticeskin/demo/character_scene.h>
#include <latticeskin/demo/image.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/character_buffers.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/procedural/creature.h>
#include <latticeskin/procedural/skins.h>

#include "allocation_counter.h"
#include "gl_test_support.h"
#include "require_ok.h"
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
    options.refine.sweep_period = 1;  // at each of the few sampled times
    return options;
}

std::unique_ptr<demo::CharacterScene> make_scene(
    GlFixture& f, std::shared_ptr<const character::CharacterAsset> asset) {
    Result<std::unique_ptr<demo::CharacterScene>> scene =
        demo::CharacterScene::create(f.renderer, std::move(asset), "test");
    REQUIRE_MESSAGE(scene.ok(), scene.status().message());
    return std::move(scene).value();
}

// How much the cofactor form of a lattice vertex's normal cancels: the sum of its three terms'
// lengths over the length of their sum (1 when they agree; the fp32 error of the unit normal
// grows with it), from the control points in double.
double cancellation(const lattice::LatticeDims& dims, std::span<const glm::vec3> control_points,
                    const refine::RefineVertex& vertex) {
    if (!vertex.embedding.inside()) return 1.0;
    const latticeskin::Vector<glm::dvec3> points(control_points.begin(), control_points.end());
    glm::dmat3 j;
    lattice::evaluate_ffd_jacobian(
        dims, points, lattice::EmbeddingD{vertex.embedding.cell, glm::dvec3(vertex.embedding.stu)},
        j);
    const glm::dvec3 m(vertex.lattice_normal);
    const glm::dvec3 terms[3] = {m.x * glm::cross(j[1], j[2]), m.y * glm::cross(j[2], j[0]),
                                 m.z * glm::cross(j[0], j[1])};
    const double sum = glm::length(terms[0] + terms[1] + terms[2]);
    const double lengths = glm::length(terms[0]) + glm::length(terms[1]) + glm::length(terms[2]);
    return sum > 0.0 ? std::max(1.0, lengths / sum) : 1.0;
}

struct ParityReport {
    double position = 0;  // largest error, as a fraction of the deformed bounding-box diagonal
    // Largest per-component error of unit normals, over its allowance: 1e-5 where the normal's
    // cofactor form does not cancel, and 1e-6 (some 16 fp32 roundings of its sums) times the
    // cancellation where it does (see cancellation()).
    double normal = 0;
    double most_cancellation = 1;
    std::size_t vertices[3] = {};  // compared per program: lattice, direct, blend
    std::size_t refined = 0;       // midpoints among them (beyond the primitives' own vertices)
};

// Triangles as sorted corner triples, for comparing index buffers as multisets.
using Triangle = std::array<std::uint32_t, 3>;
Triangle sorted(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    Triangle t{a, b, c};
    std::sort(t.begin(), t.end());
    return t;
}

// The partition, read back from the GL index buffer: it holds exactly the refinement's
// triangles (in vertex slots), each kind one contiguous range drawn by its program.
void check_partition(const gl::GlFunctions& gl, const gl::LatticeMesh& mesh,
                     std::span<const std::uint32_t> indices, std::span<const float> direct_weight) {
    const gl::MeshBuffers& buffers = mesh.buffers();
    REQUIRE(buffers.index_count() == indices.size());
    latticeskin::Vector<std::uint32_t> uploaded(indices.size());
    GLint previous = 0;
    gl.GetIntegerv(GL_COPY_READ_BUFFER_BINDING, &previous);
    gl.BindBuffer(GL_COPY_READ_BUFFER, buffers.index_buffer());
    gl.GetBufferSubData(GL_COPY_READ_BUFFER, 0, static_cast<GLsizeiptr>(indices.size() * 4),
                        uploaded.data());
    gl.BindBuffer(GL_COPY_READ_BUFFER, static_cast<GLuint>(previous));
    const std::span<const std::uint32_t> slots = mesh.own_vertex_slots();
    const auto slot = [&](std::uint32_t v) { return v < slots.size() ? slots[v] : v; };
    // Expected triangles per kind (0 lattice, 1 direct, 2 blend: Deformation's order).
    latticeskin::Vector<Triangle> expected[3], drawn[3];
    for (std::size_t t = 0; t < indices.size(); t += 3) {
        int on_skin = 0, fully_direct = 0;
        for (std::size_t c = 0; c < 3; ++c) {
            const std::uint32_t v = indices[t + c];
            const float w = v < direct_weight.size() ? direct_weight[v] : 0.0f;
            on_skin += w > 0.0f;
            fully_direct += w == 1.0f;
        }
        expected[fully_direct == 3 ? 1
                 : on_skin > 0     ? 2
                                   : 0]
            .push_back(sorted(slot(indices[t]), slot(indices[t + 1]), slot(indices[t + 2])));
    }
    std::uint32_t covered = 0;
    for (int k = 0; k < 3; ++k) {
        const auto kind = static_cast<gl::Deformation>(k);
        const std::span<const gl::IndexRange> ranges = buffers.draw_ranges(kind);
        CHECK(ranges.size() <= 1);
        CHECK(mesh.triangles(kind) == expected[k].size());
        for (const gl::IndexRange& range : ranges) {
            covered += range.count;
            for (std::uint32_t i = range.first; i < range.first + range.count; i += 3)
                drawn[k].push_back(sorted(uploaded[i], uploaded[i + 1], uploaded[i + 2]));
        }
        std::sort(expected[k].begin(), expected[k].end());
        std::sort(drawn[k].begin(), drawn[k].end());
        CHECK(drawn[k] == expected[k]);
    }
    CHECK(covered == indices.size());
}

// At each of `times`, every lattice-bound primitive's refined vertices (its own without
// refinement) through every program that draws them: the lattice program for vertices on the
// lattice, LBS for those on direct skinning, and the blend program for all (it draws every
// triangle with a corner on the skin). GPU vertices are in slots (LatticeMesh's order).
ParityReport transform_feedback_parity(GlFixture& f, demo::CharacterScene& scene,
                                       std::initializer_list<double> times) {
    ParityReport report;
    character::CharacterInstance& instance = scene.instance();
    const character::CharacterAsset& asset = instance.asset();
    for (const double time : times) {
        REQUIRE(scene.update(time * scene.duration(), 0.0).ok());
        const std::span<const gl::CharacterPrimitive> primitives = scene.buffers().primitives();
        for (std::uint32_t i = 0; i < primitives.size(); ++i) {
            const gl::CharacterPrimitive& p = primitives[i];
            if (p.lattice_primitive < 0) continue;
            const auto lattice_primitive = static_cast<std::uint32_t>(p.lattice_primitive);
            const character::LatticePrimitive& lp = asset.primitives()[lattice_primitive];
            const refine::RefineInstance* refinement = instance.refinement(lattice_primitive);
            const anim::Primitive& primitive =
                asset.model().meshes[lp.mesh].primitives[lp.primitive];
            const auto n =
                refinement != nullptr ? refinement->vertex_count() : primitive.vertex_count();
            const gl::LatticeMesh& mesh = *scene.buffers().lattice_mesh(i);
            REQUIRE(mesh.vertex_count() == n);
            latticeskin::Vector<glm::vec3> cpu(n), cpu_normals(n);
            if (refinement != nullptr) {
                REQUIRE(
                    instance.deform_refined(p.mesh_instance, lattice_primitive, cpu, cpu_normals)
                        .ok());
            } else {
                REQUIRE(instance.deform(p.mesh_instance, p.primitive, cpu, cpu_normals).ok());
            }
            lattice::AabbF box;
            for (const glm::vec3& q : cpu)
                box.extend(q);
            const double diagonal = glm::length(glm::dvec3(box.extent()));
            const bool skinned = mesh.buffers().layout().joint_count > 0;
            report.refined += n - lp.direct_weight.size();
            check_partition(f.renderer.gl(), mesh,
                            refinement != nullptr ? refinement->indices() : primitive.indices,
                            lp.direct_weight);
            const std::span<const std::uint32_t> slots = mesh.own_vertex_slots();
            for (const gl::Deformation kind :
                 {gl::Deformation::lattice, gl::Deformation::direct, gl::Deformation::blend}) {
                if (kind != gl::Deformation::lattice && !skinned) continue;
                latticeskin::Vector<glm::vec3> gpu(n), gpu_normals(n);
                const Status status = f.renderer.deform_vertices(
                    *p.mesh, &scene.buffers().deformer(lp.skeleton_lattice), kind, {0, n}, gpu,
                    gpu_normals);
                REQUIRE_MESSAGE(status.ok(), status.message());
                for (std::uint32_t v = 0; v < n; ++v) {
                    const float w = v < lp.direct_weight.size() ? lp.direct_weight[v] : 0.0f;
                    const bool drawn_by = kind == gl::Deformation::blend    ? true
                                          : kind == gl::Deformation::direct ? w == 1.0f
                                                                            : w == 0.0f;
                    if (!drawn_by) continue;
                    const std::uint32_t s = v < slots.size() ? slots[v] : v;
                    ++report.vertices[static_cast<int>(kind)];
                    report.position = std::max(
                        report.position,
                        double(glm::length(glm::dvec3(gpu[s]) - glm::dvec3(cpu[v]))) / diagonal);
                    if (glm::length(cpu_normals[v]) == 0.0f) continue;  // no rest normal
                    const double k =
                        w < 1.0f
                            ? cancellation(
                                  asset.skeleton_lattices()[lp.skeleton_lattice].lattice.dims(),
                                  instance.control_points(lp.skeleton_lattice),
                                  refinement != nullptr ? refinement->vertex(v)
                                                        : lp.refine_mesh.corners()[v])
                            : 1.0;
                    report.most_cancellation = std::max(report.most_cancellation, k);
                    const double allowance = std::max(1e-5, 1e-6 * k);
                    for (int c = 0; c < 3; ++c) {
                        report.normal = std::max(
                            report.normal,
                            double(std::abs(gpu_normals[s][c] - cpu_normals[v][c])) / allowance);
                    }
                }
            }
        }
    }
    return report;
}

void check_report(const ParityReport& report, const std::string& what) {
    MESSAGE(what, ": largest position error ", report.position, " of the diagonal, normal error ",
            report.normal, " of its allowance (most cancelling normal: ", report.most_cancellation,
            "); vertices compared: ", report.vertices[0], " lattice, ", report.vertices[1],
            " direct, ", report.vertices[2], " blend (", report.refined, " refinement midpoints)");
    CHECK(report.position <= 1e-5);
    CHECK(report.normal <= 1.0);
    CHECK(report.vertices[0] > 0);
}

// The scene's lattice primitive 0 (mesh instance 0) at its last update, drawn by the GPU
// programs, against its CPU-deformed refined surface (CharacterInstance::deform_refined) drawn
// as is by the pass-through program with the primitive's material, from the same camera.
// `uv1_at`, `color_at` (when set): the reference's TEXCOORD_1 and COLOR_0 at a vertex's rest
// position, and the material samples `texture` at TEXCOORD_1.
struct SurfaceComparison {
    int different = 0;  // pixels differing by more than 1 in some channel
    int largest = 0;    // the largest difference
    int covered = 0;    // reference pixels that are not the background
    demo::Image gpu, reference;
};
struct ReferenceStreams {
    std::function<glm::vec2(const glm::vec3&)> uv1_at;
    std::function<glm::vec4(const glm::vec3&)> color_at;
    const gl::Texture2D* texture = nullptr;
};
SurfaceComparison compare_with_cpu_surface(GlFixture& f, demo::CharacterScene& scene,
                                           const ReferenceStreams& streams = {}) {
    character::CharacterInstance& instance = scene.instance();
    const refine::RefineInstance* refinement = instance.refinement(0);
    REQUIRE(refinement != nullptr);
    const std::size_t n = refinement->vertex_count();
    latticeskin::Vector<glm::vec3> positions(n), normals(n);
    latticeskin::Vector<glm::vec2> uvs, uv1;
    latticeskin::Vector<glm::vec4> colors;
    for (std::uint32_t v = 0; v < n; ++v) {
        const refine::RefineVertex& vertex = refinement->vertex(v);
        uvs.push_back(vertex.uv);
        if (streams.uv1_at) uv1.push_back(streams.uv1_at(vertex.rest_position));
        if (streams.color_at) colors.push_back(streams.color_at(vertex.rest_position));
    }
    REQUIRE(instance.deform_refined(0, 0, positions, normals).ok());
    gl::MeshLayout layout;
    layout.uvs = true;
    layout.uv1 = !uv1.empty();
    layout.colors = !colors.empty();
    Result<gl::MeshBuffers> cpu = f.renderer.create_mesh(layout);
    REQUIRE(cpu.ok());
    gl::VertexStreams vertex_streams;
    vertex_streams.positions = positions;
    vertex_streams.normals = normals;
    vertex_streams.uvs = uvs;
    vertex_streams.uv1 = uv1;
    vertex_streams.colors = colors;
    const gl::VertexRange all{0, static_cast<std::uint32_t>(n)};
    REQUIRE(cpu->upload_vertices(vertex_streams, std::span(&all, 1)).ok());
    const gl::IndexRange triangles{0, static_cast<std::uint32_t>(refinement->indices().size())};
    REQUIRE(cpu->upload_indices(refinement->indices(), std::span(&triangles, 1)).ok());
    REQUIRE(cpu->set_draw_ranges(gl::Deformation::none, std::span(&triangles, 1)).ok());

    const demo::Orbit orbit;
    const gl::Camera camera = demo::orbit_camera(scene.bounds(), orbit, 1.0f);
    demo::SceneDraw draw;
    draw.light_direction = demo::key_light(orbit);
    const auto render = [&](bool gpu) {
        f.context.bind_framebuffer();
        f.context.gl().ClearColor(0.1f, 0.1f, 0.15f, 1.0f);
        f.context.gl().Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (gpu) {
            REQUIRE(scene.draw(f.renderer, camera, draw).ok());
        } else {
            gl::DrawOptions options;
            options.base_color = scene.materials()[0].base_color;
            options.base_color_texture = streams.texture;
            options.base_color_texcoord = streams.texture != nullptr ? 1 : 0;
            options.light_direction = draw.light_direction;
            REQUIRE(f.renderer.draw(*cpu, nullptr, camera, options).ok());
        }
        return f.context.read_pixels();
    };
    SurfaceComparison c;
    c.gpu = render(true);
    c.reference = render(false);
    for (std::size_t i = 0; i < c.gpu.rgba.size(); i += 4) {
        int difference = 0;
        for (std::size_t k = 0; k < 3; ++k) {
            difference = std::max(difference,
                                  std::abs(int(c.gpu.rgba[i + k]) - int(c.reference.rgba[i + k])));
        }
        c.different += difference > 1;
        c.largest = std::max(c.largest, difference);
        c.covered += c.reference.rgba[i] != c.reference.rgba[0] ||
                     c.reference.rgba[i + 1] != c.reference.rgba[1];
    }
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
    return c;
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

TEST_CASE(
    "a character on several skins in different joint orders: its one lattice's GPU programs "
    "skin every part with the lattice's joint matrices, as its CPU path does") {
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    const auto asset = build(procedural::split_skins(*walker, 3, procedural::PartSkins::permuted),
                             coarse_walker_options());
    REQUIRE(asset->skeleton_lattices().size() == 1);
    REQUIRE(asset->primitives().size() == 3);
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
    const ParityReport report = transform_feedback_parity(f, *scene, {0.15, 0.6});
    check_report(report, "walker in 3 parts on 3 skins");
    CHECK(report.vertices[1] > 0);  // directly skinned vertices, on the permuted skins too
    CHECK(report.vertices[2] > 0);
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

TEST_CASE("unskinned and morph-only primitives are drawn as rigid meshes with their node matrix") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    for (const char* name : {"BoxAnimated/glTF-Binary/BoxAnimated.glb",
                             "MorphPrimitivesTest/glTF-Binary/MorphPrimitivesTest.glb"}) {
        CAPTURE(name);
        const auto asset = build(gltf::import_file(shared / "assets/gltf" / name), {});
        GlFixture f = make_fixture(gl::FfdPath::uniform, 64, 64);
        std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
        for (const gl::CharacterPrimitive& p : scene->buffers().primitives())
            CHECK(p.lattice_primitive < 0);
        REQUIRE(scene->update(0.5 * scene->duration(), 0.0).ok());
        const demo::SceneStats stats = scene->stats();
        CHECK(stats.rigid_triangles > 0);
        CHECK(stats.triangles() == stats.rigid_triangles);
        CHECK(stats.draw_calls == scene->buffers().primitives().size());
        // What the GPU draws (node matrix times the uploaded, possibly morphed, vertices) is what
        // the CPU reference path deforms.
        for (const gl::CharacterPrimitive& p : scene->buffers().primitives()) {
            const anim::Primitive& primitive =
                asset->model()
                    .meshes[asset->model().mesh_instances[p.mesh_instance].mesh]
                    .primitives[p.primitive];
            const std::uint32_t n = primitive.vertex_count();
            latticeskin::Vector<glm::vec3> cpu(n), gpu(n);
            REQUIRE(scene->instance().deform(p.mesh_instance, p.primitive, cpu).ok());
            REQUIRE(f.renderer.deform_vertices(*p.mesh, nullptr, gl::Deformation::none, {0, n}, gpu)
                        .ok());
            lattice::AabbF box;
            for (const glm::vec3& q : cpu)
                box.extend(q);
            const double diagonal = glm::length(glm::dvec3(box.extent()));
            double error = 0;
            for (std::uint32_t v = 0; v < n; ++v) {
                const glm::vec3 drawn = glm::vec3(p.node_matrix * glm::vec4(gpu[v], 1.0f));
                error = std::max(error, double(glm::length(drawn - cpu[v])) / diagonal);
            }
            CHECK(error <= 1e-5);
        }
        // The frame framed on the instance's bounds is covered.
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
        const SurfaceComparison c = compare_with_cpu_surface(f, *scene);
        const double fraction = double(c.different) / (size * size);
        MESSAGE(std::string(gl::to_string(path)), " path: ", c.different, " of ", size * size,
                " pixels differ by more than 1 (", fraction * 100, "%), largest difference ",
                c.largest, "; the walker covers ", c.covered,
                "; triangles: ", stats.lattice_triangles, " FFD, ", stats.blend_triangles,
                " blend, ", stats.direct_triangles, " LBS");
        CHECK(c.covered > size * size / 20);
        CHECK(fraction <= 0.005);
    }
}

TEST_CASE("vertex colours and a TEXCOORD_1 texture on the refined walker draw as on the CPU path") {
    // COLOR_0 and TEXCOORD_1 affine in the rest position: the refinement's midpoints (rest
    // midpoints of their edges) take their edge's means, which are these functions' values at
    // the midpoint, so the reference computes every refined vertex's from its rest position.
    // TEXCOORD_0 holds one texel's u everywhere: a draw that read it, or dropped the colours,
    // would show it.
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    anim::Primitive& primitive = walker->meshes[0].primitives[0];
    lattice::AabbF box;
    for (const glm::vec3& q : primitive.positions)
        box.extend(q);
    const glm::vec3 low = box.min, extent = box.extent();
    const auto unit = [=](const glm::vec3& q) { return (q - low) / extent; };
    const ReferenceStreams streams{[=](const glm::vec3& q) { return glm::vec2(unit(q).y, 0.5f); },
                                   [=](const glm::vec3& q) {
                                       const glm::vec3 u = unit(q);
                                       return glm::vec4(0.2f + 0.8f * u.x, 1.0f - 0.6f * u.z,
                                                        0.3f + 0.5f * u.y, 1.0f);
                                   },
                                   nullptr};
    primitive.uv1.clear();
    primitive.colors.clear();
    for (const glm::vec3& q : primitive.positions) {
        primitive.uv1.push_back(streams.uv1_at(q));
        primitive.colors.push_back(streams.color_at(q));
    }
    primitive.uv0.assign(primitive.positions.size(), glm::vec2(0.0625f, 0.5f));
    // 8 x 1 sRGB texels from red through green to blue along u.
    latticeskin::Vector<std::uint8_t> texels;
    for (int x = 0; x < 8; ++x) {
        texels.insert(texels.end(),
                      {std::uint8_t(255 - 36 * x), std::uint8_t(x < 4 ? 60 * x : 420 - 60 * x),
                       std::uint8_t(36 * x), 255});
    }
    const std::filesystem::path png =
        std::filesystem::temp_directory_path() /
        ("latticeskin-colours-" + std::to_string(::getpid()) + ".png");
    REQUIRE(demo::write_png(png, demo::Image{8, 1, texels}).ok());
    anim::Image image;
    image.mime_type = "image/png";
    {
        std::ifstream in(png, std::ios::binary);
        image.encoded.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    std::filesystem::remove(png);
    anim::Material material;
    material.base_color_factor = {0.9f, 1.0f, 0.8f, 1.0f};
    material.base_color_texture = 0;
    material.base_color_texcoord = 1;
    walker->materials = {material};
    walker->textures = {anim::Texture{0}};
    walker->images = {image};
    for (anim::Primitive& p : walker->meshes[0].primitives)
        p.material = 0;
    REQUIRE(walker->validate().ok());
    const auto asset = build(std::move(walker), coarse_walker_options());

    const int size = 160;
    GlFixture f = make_fixture(gl::FfdPath::uniform, size, size);
    std::unique_ptr<demo::CharacterScene> scene = make_scene(f, asset);
    const gl::MeshLayout& layout = scene->buffers().primitives()[0].mesh->layout();
    CHECK(layout.uv1);
    CHECK(layout.colors);
    CHECK(scene->materials()[0].texcoord == 1);
    REQUIRE(scene->update(0.35 * scene->duration(), 0.0).ok());
    REQUIRE(scene->instance().refinement(0)->stats().added_vertices > 0);
    const demo::SceneStats stats = scene->stats();
    REQUIRE(stats.blend_triangles > 0);
    REQUIRE(stats.direct_triangles > 0);
    Result<gl::Texture2D> texture = f.renderer.create_texture(8, 1, texels);
    REQUIRE(texture.ok());
    ReferenceStreams with_texture = streams;
    with_texture.texture = &*texture;
    const SurfaceComparison c = compare_with_cpu_surface(f, *scene, with_texture);
    const double fraction = double(c.different) / (size * size);
    MESSAGE(c.different, " of ", size * size, " pixels differ by more than 1 (", fraction * 100,
            "%), largest difference ", c.largest, "; the walker covers ", c.covered);
    CHECK(c.covered > size * size / 20);
    CHECK(fraction <= 0.005);
    // Midpoints cover few pixels: one whose colour or uv1 were wrong shows as a large difference
    // (71 with black midpoints), not as many pixels.
    CHECK(c.largest <= 4);
    // Without the streams (the primitive's material alone, TEXCOORD_0) most of the walker
    // looks otherwise.
    const SurfaceComparison plain = compare_with_cpu_surface(f, *scene);
    CHECK(plain.different > c.covered / 2);
    // Pixels sampled where the walker is: its colours vary over the body as the streams do.
    std::set<std::array<int, 3>> distinct;
    for (std::size_t i = 0; i < c.gpu.rgba.size(); i += 4) {
        if (c.reference.rgba[i] == c.reference.rgba[0] &&
            c.reference.rgba[i + 1] == c.reference.rgba[1])
            continue;
        distinct.insert({c.gpu.rgba[i] / 16, c.gpu.rgba[i + 1] / 16, c.gpu.rgba[i + 2] / 16});
    }
    CHECK(distinct.size() > 20);
}

TEST_CASE("a frame of the GPU glue allocates nothing: update, draw, deform once, instanced draw") {
    const auto asset =
        build(procedural::build_creature(procedural::walker()), coarse_walker_options());
    GlFixture f = make_fixture(gl::FfdPath::buffer, 32, 32);
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0).ok());
    Result<gl::CharacterBuffers> buffers = gl::CharacterBuffers::create(f.renderer, instance);
    REQUIRE(buffers.ok());
    const gl::CharacterPrimitive& p = buffers->primitives()[0];
    Result<gl::DeformedVertices> deformed = f.renderer.create_deformed(*p.mesh);
    REQUIRE(deformed.ok());
    Result<gl::InstanceBatch> batch = f.renderer.create_batch(
        buffers->deformer(0).lattice(),
        static_cast<std::uint32_t>(asset->skeleton_lattices()[0].joints.size()), 2);
    REQUIRE(batch.ok());
    const gl::Camera camera = demo::orbit_camera(instance.bounds(), demo::Orbit{}, 1.0f);
    const float dt = asset->model().clips[0].duration / 30.0f;
    const auto frame = [&] {
        REQUIRE(instance.update(dt).ok());
        REQUIRE(buffers->update(instance).ok());
        gl::DeformerBuffers& deformer = buffers->deformer(0);
        REQUIRE(f.renderer.draw(*p.mesh, &deformer, camera).ok());
        for (int k = 0; k < gl::kDeformationCount - 1; ++k) {
            const auto kind = static_cast<gl::Deformation>(k);
            REQUIRE(f.renderer.deform(*p.mesh, &deformer, kind, p.vertices[k], *deformed).ok());
        }
        REQUIRE(f.renderer.draw_deformed(*p.mesh, *deformed, camera).ok());
        for (std::uint32_t k = 0; k < 2; ++k) {
            REQUIRE(
                batch->set_instance(k, instance.control_points(0), instance.skinning_matrices(0))
                    .ok());
        }
        REQUIRE(batch->set_count(2).ok());
        (void)instance.bounds();
    };
    // Two loops of the walk: every buffer has grown to what the walk needs.
    for (int i = 0; i < 60; ++i)
        frame();
    const long before = test::allocation_count();
    for (int i = 0; i < 30; ++i)
        frame();
    CHECK(test::allocation_count() == before);
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}

TEST_CASE("a character on a wrapping lattice is refused by the GPU scene, not drawn wrong") {
    // The walker in a cylinder lattice around its body: the CPU path deforms it (the character
    // layer builds it), but the GPU programs index cells without wrapping.
    Result<anim::Model> model = procedural::build_creature(procedural::walker());
    REQUIRE(model.ok());
    Result<lattice::Lattice> cylinder =
        offline::make_cylinder_lattice({5, 12, 8}, {{0.0, -0.2, 0.0}, {0.0, 2.2, 0.0}, 0.4, 1.2});
    REQUIRE_MESSAGE(cylinder.ok(), cylinder.status().message());
    Result<character::CharacterAsset> asset = offline::build_character_with_lattice(
        std::make_shared<const anim::Model>(std::move(model).value()), *cylinder);
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const Result<std::unique_ptr<demo::CharacterScene>> scene = demo::CharacterScene::create(
        f.renderer, std::make_shared<const character::CharacterAsset>(std::move(asset).value()),
        "walker");
    REQUIRE_FALSE(scene.ok());
    CHECK(scene.status().message() ==
          "skeleton lattice 0: the 5x12x8 lattice wraps (periodic axes 0x2), which the GPU FFD "
          "programs do not support; deform it on the CPU (CharacterInstance::deform)");
}
