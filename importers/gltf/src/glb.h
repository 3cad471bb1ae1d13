// The GLB container (glTF spec, "Binary glTF Layout"): a 12-byte header, a JSON chunk and an
// optional BIN chunk, little endian, chunks 4-byte aligned.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::gltf {

bool is_glb(std::span<const std::uint8_t> bytes);

struct GlbChunks {
    std::string_view json;
    std::span<const std::uint8_t> bin;  // empty when there is no BIN chunk
};

// Splits a GLB, checking every declared length against the bytes there are.
Result<GlbChunks> parse_glb(std::span<const std::uint8_t> bytes);

// A GLB holding `json` (padded with spaces) and, when not empty, `bin` (padded with zeros).
Vector<std::uint8_t> make_glb(std::string_view json, std::span<const std::uint8_t> bin);

}  // namespace latticeskin::gltf
