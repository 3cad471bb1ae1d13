// What the seed generators share: each seeds_<target>.cpp makes its target's seed corpus with
// the project's own writers and generators (plus, for glTF, the shared sample models when
// ../shared is there) and hands it to run_seed_generator from its main.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <latticeskin/gltf/writer.h>

namespace latticeskin::fuzz {

struct Seed {
    std::string name;  // a file name
    std::vector<std::uint8_t> bytes;
};

// A seed holding a copy of `bytes` (the library's files come as latticeskin::Vector).
inline Seed make_seed(std::string name, std::span<const std::uint8_t> bytes) {
    return {std::move(name), {bytes.begin(), bytes.end()}};
}

using SeedMaker = std::vector<Seed> (*)(const std::optional<std::filesystem::path>& shared_dir);

// Usage: <program> OUT_DIR [SHARED_DIR]. Empties OUT_DIR and writes the seeds there; SHARED_DIR
// (default $LATTICESKIN_SHARED_DIR) is passed on when it exists. Returns main's exit status.
int run_seed_generator(int argc, char** argv, SeedMaker make_seeds);

// Seeds larger than this are left out: every mutation copies the input, so big seeds slow
// fuzzing down far more than they add.
inline constexpr std::size_t max_seed_bytes = 64 * 1024;

// glTF seeds in one container: the test models, hand-written documents for what the writer
// never writes (sparse accessors, strips and fans, quantized and normalized attributes, node
// matrices, skins without inverse bind matrices, channels without target.node), and the shared
// sample models of that container (others rewritten into it) that fit max_seed_bytes.
std::vector<Seed> gltf_seeds(gltf::Container container,
                             const std::optional<std::filesystem::path>& shared_dir);

}  // namespace latticeskin::fuzz
