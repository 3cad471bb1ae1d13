// A built-in 5x7 bitmap font (upper case, digits and punctuation; lower case drawn as upper
// case, anything else as '?'), for text in images and on screen without a font file.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "latticeskin/demo/image.h"

namespace latticeskin::demo {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;

// A glyph's rows top to bottom as bit masks, bit 4 the leftmost column.
using GlyphRows = std::array<std::uint8_t, kGlyphHeight>;

const GlyphRows& glyph(char c);

// Draws `text` into `image` with its top left at (x, y), each font pixel scale x scale image
// pixels, characters (kGlyphWidth + 1) * scale apart; what falls outside the image is clipped.
void draw_text(Image& image, int x, int y, std::string_view text, int scale,
               std::array<std::uint8_t, 4> rgba);

}  // namespace latticeskin::demo
