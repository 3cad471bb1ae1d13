// libFuzzer target: lattice + LTT files through load_lattice (sizes, checksum, geometry, folding,
// table consistency), then saving, embedding and deforming what loaded. A mutated payload
// almost never matches its checksum, so each input is also loaded with the checksum made right:
// that copy reaches every check behind it.
#include <vector>

#include <latticeskin/lattice/lattice_file.h>

#include "fuzz_support.h"

namespace {

using namespace latticeskin;

void load_and_exercise(std::span<const std::uint8_t> bytes) {
    const Result<lattice::Lattice> loaded = lattice::load_lattice(bytes, "fuzz.lattice");
    if (!loaded) {
        fuzz::check_refusal(loaded.status(), "fuzz.lattice");
        return;
    }
    fuzz::exercise_lattice(*loaded, bytes);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::load_as_is_and_sealed({data, size}, load_and_exercise);
    return 0;
}
