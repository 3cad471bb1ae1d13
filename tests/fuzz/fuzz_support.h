// What the fuzz targets share: the import limits they run under, and using what loaded the way
// an application would, with the invariants every accepted input must keep. A broken invariant
// is a finding: it is printed and the process aborts, which libFuzzer (and the replay tests)
// report like a crash.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <memory>

#include <latticeskin/anim/model.h>
#include <latticeskin/gltf/import.h>
#include <latticeskin/gltf/writer.h>
#include <latticeskin/lattice/lattice.h>

namespace latticeskin::fuzz {

[[noreturn]] void finding(const std::string& what);

// The importer's own checks with limits small enough that one input takes milliseconds (the
// limit checks are then reached, and tested, by ordinary inputs).
gltf::ImportOptions import_options();

// A refusal must name the input (its message starts with "<name>: ") and never be the
// importer's "<name>: imported model fails validation (a latticeskin bug)".
void check_refusal(const Status& status, std::string_view name);

// Imports a .gltf or .glb from memory (no base directory, so external files are refused).
// When it imports: its images decode within a small pixel limit or are refused; it writes in
// `container` (the input's) and imports again with the same structure; a ModelInstance plays
// every clip (and a cross-fade) and deforms every primitive of every mesh instance.
void import_and_exercise(std::span<const std::uint8_t> bytes, std::string_view name,
                         gltf::Container container);

// A lattice that loaded: saving it gives back exactly the loaded bytes; points in its region
// embed, and an embedding found inside maps back to its point (never a wrong cell); the
// embedded points deform with the rest control points.
void exercise_lattice(const lattice::Lattice& lattice, std::span<const std::uint8_t> bytes);

// Runs load(bytes), then, for a framed binary file (lattice, bake) whose checksum does not match
// its payload, load() again on a copy with the checksum made right: a mutated payload almost
// never matches its checksum, and the copy reaches every check behind it.
void load_as_is_and_sealed(std::span<const std::uint8_t> bytes,
                           void (*load)(std::span<const std::uint8_t> bytes));

// The model the bake target's seeds are made from: the project's bending tube (two bones, one
// clip), built once.
std::shared_ptr<const anim::Model> bake_model();

}  // namespace latticeskin::fuzz
