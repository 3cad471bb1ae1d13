// Rendered frames on the CPU: RGBA8 images read back from the bound framebuffer, PNG files
// (written and read), contact sheets of many frames (labelled ones too) and pixel comparison.
// GL-free except read_pixels, which takes the caller's functions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/functions.h"

namespace latticeskin::demo {

// RGBA8 pixels, top row first.
struct Image {
    int width = 0;
    int height = 0;
    Vector<std::uint8_t> rgba;
};

// The colour of the framebuffer bound for reading, [0, width) x [0, height), top row first
// (GL's rows start at the bottom).
Image read_pixels(const gl::GlFunctions& gl, int width, int height);

// io_error naming the file when it cannot be written.
Status write_png(const std::filesystem::path& path, const Image& image);

// The frames (all the same size, at least one) as an animated WebP that loops forever, each
// shown `frame_ms` milliseconds (>= 1), lossy at `quality` (0..100) with alpha kept.
// invalid_argument for frames it cannot take, io_error naming the file when it cannot be
// written.
Status write_animated_webp(const std::filesystem::path& path, std::span<const Image> frames,
                           int frame_ms, float quality = 85.0f);

// The PNG at `path` as RGBA8; io_error naming the file when it cannot be read or decoded.
Result<Image> read_png(const std::filesystem::path& path);

// The frames (all the same size) in rows of `columns`, each box-filtered down by the smallest
// integer factor that makes it at most tile_width wide; tiles without a frame are dark grey.
Result<Image> contact_sheet(std::span<const Image> frames, int columns, int tile_width);

// One row of a labelled sheet: a caption above its frames.
struct LabelledRow {
    std::string label;
    Vector<Image> frames;  // all the size of every other row's
};

// The rows one under another, each its caption (font.h, upper case, light grey) on a strip of
// the background over its frames in one row, the frames tiled as contact_sheet tiles them;
// rows with fewer frames than the widest are padded with dark grey.
Result<Image> labelled_sheet(std::span<const LabelledRow> rows, int tile_width);

// Pixels of `a` and `b` (the same size) with any channel differing by more than `tolerance`.
// invalid_argument when the sizes differ.
Result<std::size_t> changed_pixels(const Image& a, const Image& b, int tolerance);

}  // namespace latticeskin::demo
