#include "latticeskin/demo/image.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

// The one definition of stb_image_write in latticeskin, static so it cannot clash with the copy
// inside Debian's libstb that other libraries (tinygltf) link.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb_image_write.h>
// Likewise stb_image, for reading PNGs back (comparisons).
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#include <stb_image.h>

#include <webp/encode.h>
#include <webp/mux.h>

#include "latticeskin/demo/font.h"

namespace latticeskin::demo {

Image read_pixels(const gl::GlFunctions& gl, int width, int height) {
    Image image;
    image.width = width;
    image.height = height;
    const std::size_t row = static_cast<std::size_t>(width) * 4u;
    Vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(height));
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

Status write_animated_webp(const std::filesystem::path& path, std::span<const Image> frames,
                           int frame_ms, float quality) {
    if (frames.empty() || frame_ms < 1 || !(quality >= 0.0f && quality <= 100.0f)) {
        return invalid_argument(format("%s: %zu frames of %d ms at quality %g", path.c_str(),
                                       frames.size(), frame_ms, double(quality)));
    }
    const int width = frames[0].width, height = frames[0].height;
    WebPAnimEncoderOptions options;
    WebPConfig config;
    if (!WebPAnimEncoderOptionsInit(&options) || !WebPConfigInit(&config))
        return io_error(format("%s: libwebp's version does not match its headers", path.c_str()));
    options.anim_params.loop_count = 0;  // forever
    config.quality = quality;
    config.method = 4;
    // Owned here, released on every path out.
    const std::unique_ptr<WebPAnimEncoder, void (*)(WebPAnimEncoder*)> encoder(
        WebPAnimEncoderNew(width, height, &options), WebPAnimEncoderDelete);
    if (!encoder)
        return invalid_argument(format("%s: a %dx%d animation", path.c_str(), width, height));
    int timestamp = 0;
    for (const Image& frame : frames) {
        if (frame.width != width || frame.height != height ||
            frame.rgba.size() != std::size_t(width) * std::size_t(height) * 4u) {
            return invalid_argument(format("%s: a %dx%d frame among %dx%d ones", path.c_str(),
                                           frame.width, frame.height, width, height));
        }
        WebPPicture picture;
        if (!WebPPictureInit(&picture)) return io_error(path.string() + ": libwebp failed");
        picture.use_argb = 1;
        picture.width = width;
        picture.height = height;
        const bool added = WebPPictureImportRGBA(&picture, frame.rgba.data(), width * 4) &&
                           WebPAnimEncoderAdd(encoder.get(), &picture, timestamp, &config);
        WebPPictureFree(&picture);
        if (!added) {
            return io_error(format("%s: cannot encode a frame: %s", path.c_str(),
                                   WebPAnimEncoderGetError(encoder.get())));
        }
        timestamp += frame_ms;
    }
    WebPData data;
    WebPDataInit(&data);
    if (!WebPAnimEncoderAdd(encoder.get(), nullptr, timestamp, nullptr) ||
        !WebPAnimEncoderAssemble(encoder.get(), &data)) {
        return io_error(format("%s: cannot assemble the animation: %s", path.c_str(),
                               WebPAnimEncoderGetError(encoder.get())));
    }
    bool written = false;
    if (FILE* file = std::fopen(path.c_str(), "wb")) {
        written = std::fwrite(data.bytes, 1, data.size, file) == data.size;
        written = std::fclose(file) == 0 && written;
    }
    WebPDataClear(&data);
    if (!written) return io_error(format("%s: cannot be written", path.c_str()));
    return {};
}

Result<Image> read_png(const std::filesystem::path& path) {
    int width = 0, height = 0, channels = 0;
    stbi_uc* pixels = stbi_load(path.c_str(), &width, &height, &channels, 4);
    if (pixels == nullptr)
        return io_error(
            format("%s: cannot be read as a PNG (%s)", path.c_str(), stbi_failure_reason()));
    Image image;
    image.width = width;
    image.height = height;
    image.rgba.assign(
        pixels, pixels + static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4u);
    stbi_image_free(pixels);
    return image;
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

Result<Image> labelled_sheet(std::span<const LabelledRow> rows, int tile_width) {
    constexpr int kScale = 2;
    constexpr int kStrip = (kGlyphHeight + 4) * kScale;  // the caption and its margins
    Vector<Image> sheets;
    int width = 0, height = 0;
    for (const LabelledRow& row : rows) {
        Result<Image> sheet =
            contact_sheet(row.frames, static_cast<int>(row.frames.size()), tile_width);
        if (!sheet) return Status(sheet.status()).with_context(row.label + ": ");
        width = std::max(width, sheet->width);
        height += kStrip + sheet->height;
        sheets.push_back(std::move(sheet).value());
    }
    if (sheets.empty()) return invalid_argument("labelled sheet: no rows");
    Image out;
    out.width = width;
    out.height = height;
    out.rgba.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4u);
    for (std::size_t i = 0; i < out.rgba.size(); i += 4) {
        out.rgba[i] = out.rgba[i + 1] = out.rgba[i + 2] = 32;
        out.rgba[i + 3] = 255;
    }
    int top = 0;
    for (std::size_t r = 0; r < sheets.size(); ++r) {
        draw_text(out, kScale * 2, top + kScale * 2, rows[r].label, kScale, {220, 220, 220, 255});
        top += kStrip;
        const Image& sheet = sheets[r];
        const std::size_t row_bytes = static_cast<std::size_t>(sheet.width) * 4u;
        for (int y = 0; y < sheet.height; ++y) {
            std::memcpy(
                out.rgba.data() +
                    (static_cast<std::size_t>(top + y) * static_cast<std::size_t>(width)) * 4u,
                sheet.rgba.data() + static_cast<std::size_t>(y) * row_bytes, row_bytes);
        }
        top += sheet.height;
    }
    return out;
}

Result<std::size_t> changed_pixels(const Image& a, const Image& b, int tolerance) {
    if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) {
        return invalid_argument(
            format("a %dx%d image against a %dx%d one", a.width, a.height, b.width, b.height));
    }
    std::size_t changed = 0;
    for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
        bool differs = false;
        for (std::size_t c = 0; c < 4; ++c)
            differs |= std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])) > tolerance;
        changed += differs;
    }
    return changed;
}

}  // namespace latticeskin::demo
