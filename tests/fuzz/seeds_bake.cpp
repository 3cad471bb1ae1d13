// Seeds of the bake target: bakes of fuzz::bake_model() (the model goes into the bake) with a
// coarse lattice (some vertices blended or skinned directly), a fine one, and one bone per
// control point.
#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>

#include "fuzz_support.h"
#include "seed_support.h"

namespace {

using namespace latticeskin;

std::vector<fuzz::Seed> bake_seeds(const std::optional<std::filesystem::path>&) {
    std::vector<fuzz::Seed> seeds;
    const auto add = [&](const char* name, character::CharacterOptions options) {
        Result<character::CharacterAsset> asset =
            offline::build_character(fuzz::bake_model(), options);
        if (asset) seeds.push_back(fuzz::make_seed(name, offline::save_bake(*asset)));
    };
    character::CharacterOptions coarse;
    coarse.lattice.resolution = lattice::LatticeDims{4, 6, 4};
    add("coarse.bake", coarse);
    character::CharacterOptions fine;
    fine.lattice.resolution = lattice::LatticeDims{6, 9, 6};
    add("fine.bake", fine);
    character::CharacterOptions one_bone = coarse;
    one_bone.skeletal.bones_per_point = 1;
    add("one-bone.bake", one_bone);
    return seeds;
}

}  // namespace

int main(int argc, char** argv) {
    return fuzz::run_seed_generator(argc, argv, bake_seeds);
}
