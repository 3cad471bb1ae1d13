// Plays a bake with the installed latticeskin::core alone, the way an embedding engine would:
// no glTF, no JSON parser, no Eigen in the link line of the core configuration (run.cmake
// checks it), built with -fno-exceptions; the library it runs with has the version of the
// headers it was compiled with. The bake is made by the build (consumer-strip builds and bakes
// it with latticeskin::offline); what it holds is known here only by its closed form: the clip
// "bend" turns the elbow at (0, 1, 0) a quarter turn about z in one second, carrying the strip's
// top vertex (0.2, 2, 0) along. With the gltf component (CONSUMER_GLTF) the bake's model also
// goes through a GLB and back; with gl (CONSUMER_GL) the renderer's library links.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <latticeskin/character/bake.h>
#include <latticeskin/common/version.h>
#ifdef CONSUMER_GLTF
#include <latticeskin/gltf/import.h>
#include <latticeskin/gltf/writer.h>
#endif
#ifdef CONSUMER_GL
#include <latticeskin/gl/renderer.h>
#endif

namespace {

using namespace latticeskin;

int fail(const std::string& what) {
    std::fprintf(stderr, "consumer: %s\n", what.c_str());
    return 1;
}

glm::vec3 top_vertex_at(float t) {
    const float angle = 1.5707963f * std::fmin(t, 1.0f);
    const glm::vec3 arm(0.2f, 1.0f, 0.0f);  // top vertex from the elbow, at rest
    return glm::vec3(0.0f, 1.0f, 0.0f) +
           glm::vec3(arm.x * std::cos(angle) - arm.y * std::sin(angle),
                     arm.x * std::sin(angle) + arm.y * std::cos(angle), 0.0f);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) return fail("usage: consumer STRIP.bake");
    const Version linked = version();
    if (linked.major != LATTICESKIN_VERSION_MAJOR || linked.minor != LATTICESKIN_VERSION_MINOR ||
        linked.patch != LATTICESKIN_VERSION_PATCH ||
        std::strcmp(version_string(), LATTICESKIN_VERSION_STRING) != 0) {
        return fail("the library's version differs from its headers'");
    }
    Result<character::CharacterAsset> loaded = character::load_bake_file(argv[1]);
    if (!loaded) return fail(loaded.status().message());
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(loaded).value());
    const std::optional<std::uint32_t> bend = asset->model().find_clip("bend");
    if (!bend || asset->primitives().empty()) return fail("the bake has no bend or no lattice");
#ifdef CONSUMER_GLTF
    Result<Vector<std::uint8_t>> glb = gltf::write_model(asset->model(), gltf::Container::glb);
    if (!glb) return fail(glb.status().message());
    Result<anim::Model> imported = gltf::import_memory(*glb, "strip.glb", {});
    if (!imported) return fail(imported.status().message());
    if (imported->meshes[0].primitives[0].positions !=
        asset->model().meshes[0].primitives[0].positions) {
        return fail("the GLB round trip changed the positions");
    }
#endif
#ifdef CONSUMER_GL
    if (!gl::parse_ffd_path("texture")) return fail("gl::parse_ffd_path does not know texture");
#endif
    Result<character::CharacterInstance> created = character::CharacterInstance::create(asset);
    if (!created) return fail(created.status().message());
    character::CharacterInstance& instance = *created;
    if (!instance.animation().animator().play(*bend, anim::WrapMode::clamp).ok()) {
        return fail("the clip does not play");
    }

    // One second at 60 frames per second, checked against the closed form half way and at the
    // end; every deformed vertex inside the instance's bounds throughout.
    std::vector<glm::vec3> positions(asset->model().meshes[0].primitives[0].vertex_count());
    float worst = 0.0f;
    for (int frame = 1; frame <= 60; ++frame) {
        if (!instance.update(1.0f / 60.0f).ok()) return fail("update failed");
        if (!instance.deform(0, 0, positions).ok()) return fail("deform failed");
        const lattice::AabbF bounds = instance.bounds();
        for (const glm::vec3& p : positions) {
            if (!bounds.contains(p)) return fail("a vertex lies outside the instance's bounds");
        }
        if (frame == 30 || frame == 60) {
            const float t = float(frame) / 60.0f;
            worst = std::fmax(worst, glm::length(positions.back() - top_vertex_at(t)));
        }
    }
    if (!(worst < 0.02f)) return fail("the lattice path does not follow the bend");
    std::printf(
        "consumer: latticeskin %s played %s without its model: %zu control points, top "
        "vertex within %.2g of the closed form\n",
        version_string(), argv[1], asset->skeleton_lattices()[0].lattice.dims().point_count(),
        double(worst));
    return 0;
}
