// libFuzzer target: bake files through load_bake, alone (framing, checksum, sizes, the model
// inside, every index and embedding, the lattice inside, the refinement meshes' topology), then
// what loaded is used: saving gives back the same bytes, and a character instance plays a frame
// and deforms every drawn primitive, refined ones included, to finite positions. As for lattice
// files, each input is also loaded with its checksum made right, to reach the checks behind it.
#include <cmath>
#include <memory>
#include <vector>

#include <latticeskin/character/bake.h>
#include <latticeskin/offline/bake_writer.h>

#include "fuzz_support.h"

namespace {

using namespace latticeskin;

bool finite(std::span<const glm::vec3> points) {
    for (const glm::vec3& p : points) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    }
    return true;
}

void load_and_exercise(std::span<const std::uint8_t> bytes) {
    Result<character::CharacterAsset> loaded = character::load_bake(bytes, "fuzz.bake");
    if (!loaded) {
        fuzz::check_refusal(loaded.status(), "fuzz.bake");
        return;
    }
    if (offline::save_bake(*loaded) != std::vector<std::uint8_t>(bytes.begin(), bytes.end())) {
        fuzz::finding("a loaded bake does not save back to its own bytes");
    }
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(loaded).value());
    const anim::Model& model = asset->model();
    character::CharacterInstance instance(asset);
    if (!model.clips.empty() && !instance.animation().animator().play(0).ok()) {
        fuzz::finding("the bake model's clip does not play");
    }
    if (!instance.update(0.25f).ok()) fuzz::finding("a loaded bake's instance fails to update");
    std::vector<glm::vec3> positions, normals;
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            if (!mesh.primitives[p].drawn()) continue;
            positions.resize(mesh.primitives[p].vertex_count());
            normals.resize(positions.size());
            if (!instance.deform(mi, p, positions, normals).ok()) {
                fuzz::finding("a loaded bake's instance fails to deform");
            }
            if (!finite(positions)) fuzz::finding("a loaded bake deforms to non-finite positions");
            const std::int32_t lp = asset->lattice_primitive(mi, p);
            const refine::RefineInstance* refined =
                lp < 0 ? nullptr : instance.refinement(std::uint32_t(lp));
            if (refined == nullptr) continue;
            positions.resize(refined->vertices().size());
            normals.resize(positions.size());
            if (!instance.deform_refined(mi, std::uint32_t(lp), positions, normals).ok()) {
                fuzz::finding("a loaded bake's instance fails to deform its refinement");
            }
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::load_as_is_and_sealed({data, size}, load_and_exercise);
    return 0;
}
