// CharacterInstance::bounds() against the vertices it bounds: in every sampled frame of every
// clip of every shared model (and the built-in walker and default body), every deformed vertex
// (refinement's output included) lies inside, and the box is at most 1.5 times the volume of the
// deformed vertices' own box (each extent taken as at least 1% of that box's diagonal, so that flat
// models compare by area). Refinement midpoints are exercised by a coarse lattice that refines
// and by a given, curved lattice.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <latticeskin/character/character.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/procedural/body.h>
#include <latticeskin/procedural/creature.h>

#include "require_ok.h"
#include "test_support.h"

using namespace latticeskin;

namespace {

constexpr std::uint32_t kSamplesPerClip = 24;

struct BoundsReport {
    std::size_t frames = 0;
    std::size_t vertices = 0;  // checked, over all frames
    std::size_t outside = 0;   // of them outside the bounds
    std::size_t refined = 0;   // of them refinement midpoints
    double worst_ratio = 0.0;  // of the box volumes
};

double padded_volume(const glm::dvec3& extent, double floor) {
    return std::max(extent.x, floor) * std::max(extent.y, floor) * std::max(extent.z, floor);
}

// Every drawn vertex of the instance this frame, in model space.
void deformed_vertices(character::CharacterInstance& instance, std::vector<glm::vec3>& out,
                       std::size_t& refined) {
    out.clear();
    const character::CharacterAsset& asset = instance.asset();
    const anim::Model& model = asset.model();
    std::vector<glm::vec3> positions;
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            if (!mesh.primitives[p].drawn()) continue;
            const std::int32_t lattice_primitive = asset.lattice_primitive(mi, p);
            const refine::RefineInstance* refinement =
                lattice_primitive >= 0
                    ? instance.refinement(static_cast<std::uint32_t>(lattice_primitive))
                    : nullptr;
            if (refinement != nullptr) {
                positions.resize(refinement->vertex_count());
                REQUIRE(instance
                            .deform_refined(mi, static_cast<std::uint32_t>(lattice_primitive),
                                            positions)
                            .ok());
                // Only the vertices the triangles use (freed slots keep stale data).
                for (const std::uint32_t v : refinement->indices()) {
                    out.push_back(positions[v]);
                    refined += v >= mesh.primitives[p].vertex_count();
                }
            } else {
                positions.resize(mesh.primitives[p].vertex_count());
                REQUIRE(instance.deform(mi, p, positions).ok());
                out.insert(out.end(), positions.begin(), positions.end());
            }
        }
    }
}

void check_frame(character::CharacterInstance& instance, std::vector<glm::vec3>& scratch,
                 BoundsReport& report) {
    deformed_vertices(instance, scratch, report.refined);
    const lattice::AabbF bounds = instance.bounds();
    lattice::AabbF box;
    for (const glm::vec3& p : scratch) {
        box.extend(p);
        report.outside += !bounds.contains(p);
    }
    report.vertices += scratch.size();
    ++report.frames;
    if (box.empty()) return;
    const double floor = 0.01 * glm::length(glm::dvec3(box.extent()));
    report.worst_ratio =
        std::max(report.worst_ratio, padded_volume(glm::dvec3(bounds.extent()), floor) /
                                         padded_volume(glm::dvec3(box.extent()), floor));
}

BoundsReport check_model(std::shared_ptr<const anim::Model> model,
                         const character::CharacterOptions& options = {},
                         const lattice::Lattice* given = nullptr) {
    Result<character::CharacterAsset> built =
        given != nullptr ? offline::build_character_with_lattice(model, *given, options)
                         : offline::build_character(model, options);
    REQUIRE_MESSAGE(built.ok(), built.status().message());
    auto instance = test::require_ok(character::CharacterInstance::create(
        std::make_shared<const character::CharacterAsset>(std::move(built).value())));
    BoundsReport report;
    std::vector<glm::vec3> scratch;
    instance.animation().animator().stop();
    REQUIRE(instance.evaluate().ok());
    check_frame(instance, scratch, report);
    for (std::uint32_t clip = 0; clip < model->clips.size(); ++clip) {
        REQUIRE(instance.animation().animator().play(clip).ok());
        const float duration = model->clips[clip].duration;
        for (std::uint32_t s = 0; s < kSamplesPerClip; ++s) {
            instance.animation().animator().set_time(duration * float(s) / kSamplesPerClip);
            REQUIRE(instance.evaluate().ok());
            check_frame(instance, scratch, report);
        }
    }
    return report;
}

// `tight`: the volume ratio is checked too (fitted box lattices, whose rest shape is affine).
void check_report(const BoundsReport& report, const std::string& name, bool tight = true) {
    MESSAGE(name, ": ", report.vertices, " vertices (", report.refined, " midpoints) over ",
            report.frames, " frames, ", report.outside,
            " outside the bounds; largest volume ratio ", report.worst_ratio);
    CHECK(report.frames > 0);
    CHECK(report.outside == 0);
    if (tight) CHECK(report.worst_ratio <= 1.5);
}

}  // namespace

TEST_CASE("the walker's bounds hold every deformed vertex tightly in every frame") {
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    check_report(check_model(std::make_shared<const anim::Model>(std::move(walker).value())),
                 "walker");
}

TEST_CASE("the default body's bounds hold every deformed vertex tightly in every frame") {
    Result<anim::Model> body = procedural::build_implicit_body(procedural::default_body());
    REQUIRE(body.ok());
    check_report(check_model(std::make_shared<const anim::Model>(std::move(body).value())),
                 "default body");
}

TEST_CASE("bounds hold the midpoints of a coarse lattice that refines, and of a curved lattice") {
    Result<anim::Model> walker = procedural::build_creature(procedural::walker());
    REQUIRE(walker.ok());
    const auto model = std::make_shared<const anim::Model>(std::move(walker).value());
    character::CharacterOptions coarse;
    coarse.lattice.resolution = lattice::LatticeDims{6, 9, 5};
    coarse.refine.threshold = 5e-4;
    const BoundsReport refining = check_model(model, coarse);
    check_report(refining, "walker, coarse lattice");
    CHECK(refining.refined > 0);

    // A given lattice whose rest shape is not affine (a box bulged toward a sphere): midpoints
    // are embedded by Newton, so the bounds take whole cells where refinable triangles may
    // reach: conservative, but not held to the 1.5 ratio.
    lattice::Aabb rest;
    for (const glm::vec3& p : model->meshes[0].primitives[0].positions)
        rest.extend(glm::dvec3(p));
    offline::BulgedShape shape;
    shape.half_size = 1.6 * glm::max(glm::abs(rest.min), glm::abs(rest.max));
    shape.bulge = 0.3;
    Result<lattice::Lattice> bulged = offline::make_bulged_lattice({9, 9, 9}, shape);
    REQUIRE(bulged.ok());
    const BoundsReport curved = check_model(model, coarse, &*bulged);
    check_report(curved, "walker, bulged lattice", false);
    CHECK(curved.refined > 0);
}

TEST_CASE("every shared model's bounds hold every deformed vertex tightly in every frame") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    std::vector<std::filesystem::path> files;
    for (const auto& model : std::filesystem::directory_iterator(shared / "assets/gltf")) {
        const std::string name = model.path().filename().string();
        const std::filesystem::path glb = model.path() / "glTF-Binary" / (name + ".glb");
        const std::filesystem::path gltf = model.path() / "glTF" / (name + ".gltf");
        if (std::filesystem::exists(glb)) {
            files.push_back(glb);
        } else if (std::filesystem::exists(gltf)) {
            files.push_back(gltf);
        }
    }
    std::sort(files.begin(), files.end());
    REQUIRE(files.size() >= 10);
    for (const std::filesystem::path& file : files) {
        CAPTURE(file.string());
        Result<anim::Model> model = gltf::import_file(file);
        REQUIRE_MESSAGE(model.ok(), model.status().message());
        check_report(check_model(std::make_shared<const anim::Model>(std::move(model).value())),
                     file.filename().string());
    }
}
