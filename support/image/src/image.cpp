#include "latticeskin/demo/image.h"

#include <algorithm>
#include <cstring>

// The one definition of stb_image_write in latticeskin, static so it cannot clash with the copy
// inside Debian's libstb that other libraries (tinygltf) link.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb_image_write.h>

namespace latticeskin::demo {

Image read_pixels(const gl::GlFunctions& gl, int width, int height) {
    Image image;
    image.width = width;
    image.height = height;
    const std::size_t row = static_cast<std::size_t>(width) * 4u;
    std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(height));
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
    image.rgba.resize(bottom_up.size());
    for (int y = 0; y < height; ++y) {
        std::memcpy(image.rgba.data() + static_cast<std::size_t>(y) * row,
                    bottom_up.data() + static_cast<std::size_t>(height - 1 - y) * row, row);
    }
    return image;
}

Status write_png(const std::filesystem::path& path, const Image& image) {
    if (image.width < 1 || image.height < 1 ||
        image.rgba.size() !=
            static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 4u) {
        return invalid_argument(format("%s: not an RGBA8 image (%dx%d, %zu bytes)", path.c_str(),
                                       image.width, image.height, image.rgba.size()));
    }
    if (stbi_write_png(path.c_str(), image.width, image.height, 4, image.rgba.data(),
                       image.width * 4) == 0) {
        return io_error(format("%s: cannot be written", path.c_str()));
    }
    return {};
}

Result<Image> contact_sheet(std::span<const Image> frames, int columns, int tile_width) {
    if (frames.empty() || columns < 1 || tile_width < 1) {
        return invalid_argument(format("contact sheet: %zu frames in %d columns of width %d",
                                       frames.size(), columns, tile_width));
    }
    const int width = frames[0].width;
    const int height = frames[0].height;
    for (const Image& frame : frames) {
        if (frame.width != width || frame.height != height) {
            return invalid_argument(format("contact sheet: a %dx%d frame among %dx%d ones",
                                           frame.width, frame.height, width, height));
        }
    }
    const int factor = (width + tile_width - 1) / tile_width;
    const int tile_w = width / factor;
    const int tile_h = height / factor;
    const int count = static_cast<int>(frames.size());
    columns = std::min(columns, count);
    const int rows = (count + columns - 1) / columns;
    Image sheet;
    sheet.width = columns * tile_w;
    sheet.height = rows * tile_h;
    sheet.rgba.resize(static_cast<std::size_t>(sheet.width) *
                      static_cast<std::size_t>(sheet.height) * 4u);
    for (std::size_t i = 0; i < sheet.rgba.size();
         i += 4) {  // opaque dark grey where no frame lands
        sheet.rgba[i] = sheet.rgba[i + 1] = sheet.rgba[i + 2] = 32;
        sheet.rgba[i + 3] = 255;
    }
    for (int f = 0; f < count; ++f) {
        const Image& frame = frames[static_cast<std::size_t>(f)];
        const int x0 = (f % columns) * tile_w;
        const int y0 = (f / columns) * tile_h;
        for (int y = 0; y < tile_h; ++y) {
            for (int x = 0; x < tile_w; ++x) {
                int sum[4] = {};
                for (int dy = 0; dy < factor; ++dy) {
                    for (int dx = 0; dx < factor; ++dx) {
                        const std::size_t at = (static_cast<std::size_t>(y * factor + dy) *
                                                    static_cast<std::size_t>(width) +
                                                static_cast<std::size_t>(x * factor + dx)) *
                                               4u;
                        for (int c = 0; c < 4; ++c)
                            sum[c] += frame.rgba[at + static_cast<std::size_t>(c)];
                    }
                }
                const std::size_t out =
                    (static_cast<std::size_t>(y0 + y) * static_cast<std::size_t>(sheet.width) +
                     static_cast<std::size_t>(x0 + x)) *
                    4u;
                for (int c = 0; c < 4; ++c) {
                    sheet.rgba[out + static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(
                        (sum[c] + factor * factor / 2) / (factor * factor));
                }
            }
        }
    }
    return sheet;
}

}  // namespace latticeskin::demo
