// Rendered frames on the CPU: RGBA8 images read back from the bound framebuffer, PNG files and a
// contact sheet of many frames. GL-free except read_pixels, which takes the caller's functions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "latticeskin/common/status.h"
#include "latticeskin/gl/functions.h"

namespace latticeskin::demo {

// RGBA8 pixels, top row first.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;
};

// The colour of the framebuffer bound for reading, [0, width) x [0, height), top row first
// (GL's rows start at the bottom).
Image read_pixels(const gl::GlFunctions& gl, int width, int height);

// io_error naming the file when it cannot be written.
Status write_png(const std::filesystem::path& path, const Image& image);

// The frames (all the same size) in rows of `columns`, each box-filtered down by the smallest
// integer factor that makes it at most tile_width wide; tiles without a frame are dark grey.
Result<Image> contact_sheet(std::span<const Image> frames, int columns, int tile_width);

}  // namespace latticeskin::demo
