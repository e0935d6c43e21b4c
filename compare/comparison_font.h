#pragma once
// A tiny built-in 5x7 bitmap font for the labels of the comparison grid (no font files, no
// dependencies). Covers A-Z, a-z, 0-9, space and - . _ : ( ) % / + = , ; others draw as '?'.
#include <cstdint>
#include <string_view>
#include <vector>

namespace mist {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

/// An 8-bit RGB image, row 0 at the top.
struct Rgb8Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;

    Rgb8Image() = default;
    Rgb8Image(int w, int h, uint8_t fill = 0)
        : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, fill) {}
    void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
        if (x < 0 || y < 0 || x >= width || y >= height) return;
        uint8_t* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
        p[0] = r, p[1] = g, p[2] = b;
    }
};

/// Row bits of `c` (bit 4 = leftmost column), kGlyphHeight rows.
const uint8_t* glyph_rows(char c);

/// Pixel width of `text` at `scale`.
inline int text_width(std::string_view text, int scale) {
    return text.empty() ? 0 : (int(text.size()) * kGlyphAdvance - 1) * scale;
}

/// Draws `text` with its top-left corner at (x, y), each font pixel a scale x scale square.
void draw_text(Rgb8Image& img, int x, int y, std::string_view text, int scale, uint8_t r, uint8_t g,
               uint8_t b);

}  // namespace mist
