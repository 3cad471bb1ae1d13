// Seeds of the lattice target: small lattices of every generator saved with their LTTs, at
// the default cube size and at a coarse one (cubes overlapping several cells), and one with
// the minimum of 4 control points per axis; the cylinder and the sphere are version-2 files.
#include <latticeskin/lattice/lattice_file.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/lattice_builder.h>

#include "seed_support.h"

namespace {

using namespace latticeskin;

std::vector<fuzz::Seed> lattice_seeds(const std::optional<std::filesystem::path>&) {
    offline::LttOptions coarse;
    coarse.cubes_per_cell = 0.25;
    const std::pair<const char*, Result<lattice::Lattice>> lattices[] = {
        {"box-4x4x4", offline::make_box_lattice(lattice::Aabb{{0, 0, 0}, {1, 1, 1}}, {4, 4, 4})},
        {"box-6x5x4",
         offline::make_box_lattice(lattice::Aabb{{-1, 0.5, 2}, {1.5, 2, 3}}, {6, 5, 4})},
        {"bent-6x6x4", offline::make_bent_lattice({6, 6, 4})},
        {"bulged-5x5x5", offline::make_bulged_lattice({5, 5, 5})},
        {"twisted-4x4x7", offline::make_twisted_lattice({4, 4, 7})},
        {"twisted-coarse-5x5x6", offline::make_twisted_lattice({5, 5, 6}, {}, coarse)},
        {"star-9x9x4", offline::make_star_lattice({9, 9, 4})},
        {"cylinder-4x6x4", offline::make_cylinder_lattice({4, 6, 4})},
        {"sphere-4x6x5",
         offline::make_sphere_lattice({4, 6, 5}, {{0, 0, 0}, {0, 0, 1}, 0.5, 0.8, 0.7})},
    };
    std::vector<fuzz::Seed> seeds;
    for (const auto& [name, lattice] : lattices) {
        if (lattice)
            seeds.push_back(
                fuzz::make_seed(std::string(name) + ".lattice", lattice::save_lattice(*lattice)));
    }
    return seeds;
}

}  // namespace

int main(int argc, char** argv) {
    return fuzz::run_seed_generator(argc, argv, lattice_seeds);
}
