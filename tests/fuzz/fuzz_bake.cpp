// libFuzzer target: bake files through load_bake for the model they were made from (framing,
// checksum, sizes, every index and embedding, the lattice inside), then what loaded is used: a
// character instance plays a frame and deforms, and saving gives back the same bytes. As for
// lattice files, each input is also loaded with its checksum made right, to reach the checks
// behind it.
#include <memory>
#include <vector>

#include <latticeskin/character/bake.h>
#include <latticeskin/offline/bake_writer.h>

#include "fuzz_support.h"

namespace {

using namespace latticeskin;

void load_and_exercise(std::span<const std::uint8_t> bytes) {
    Result<character::CharacterAsset> loaded =
        character::load_bake(bytes, "fuzz.bake", fuzz::bake_model());
    if (!loaded) {
        fuzz::check_refusal(loaded.status(), "fuzz.bake");
        return;
    }
    if (offline::save_bake(*loaded) != std::vector<std::uint8_t>(bytes.begin(), bytes.end())) {
        fuzz::finding("a loaded bake does not save back to its own bytes");
    }
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(loaded).value());
    character::CharacterInstance instance(asset);
    if (!asset->model().clips.empty() && !instance.animation().animator().play(0).ok()) {
        fuzz::finding("the bake model's clip does not play");
    }
    if (!instance.update(0.25f).ok()) fuzz::finding("a loaded bake's instance fails to update");
    const anim::Primitive& primitive = asset->model().meshes[0].primitives[0];
    std::vector<glm::vec3> positions(primitive.vertex_count()), normals(positions.size());
    if (!instance.deform(0, 0, positions, normals).ok()) {
        fuzz::finding("a loaded bake's instance fails to deform");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::load_as_is_and_sealed({data, size}, load_and_exercise);
    return 0;
}
