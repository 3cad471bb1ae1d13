// Decoding an imported image (PNG, JPEG, BMP, GIF, ... through stb_image) to RGBA8 pixels,
// bounded: the header's width x height is checked before any pixel memory is allocated.
#pragma once

#include <cstdint>

#include "latticeskin/anim/mesh.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::gltf {

struct DecodedImage {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    Vector<std::uint8_t> rgba;  // width * height * 4, rows top to bottom
};

Result<DecodedImage> decode_image(const anim::Image& image,
                                  std::uint64_t max_pixels = std::uint64_t(1) << 26);

}  // namespace latticeskin::gltf
