// Marks drawn into an io::Image for the figures of `vdbmarch bench --figure`: text in a 5 x 7
// pixel font (capitals, digits and what numbers and names need), rectangles and lines. Enough
// to label panels and draw a plot without a graphics library.
#pragma once

#include "io/image.h"

#include <string>

namespace vdbmarch::tools {

constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;

/// True when `c` has a glyph of its own (a lower-case letter is drawn as its capital); any
/// other character is drawn as '?'.
bool hasGlyph(char c);
/// The glyph of `c`: kGlyphHeight rows, bit kGlyphWidth-1 the leftmost pixel of a row.
const unsigned char* glyphRows(char c);

/// Width in pixels of `text` at `scale`: each glyph kGlyphWidth x scale wide, one scaled
/// column between glyphs.
int textWidth(const std::string& text, int scale);

/// Draws `text` with the top-left corner of its first glyph at (x, y), each font pixel a
/// scale x scale square of `rgb` (opaque). Nothing is drawn right of `x + maxWidth` (when
/// maxWidth > 0) or outside the image.
void drawText(io::Image& image,
              int x,
              int y,
              const std::string& text,
              int scale,
              const float rgb[3],
              int maxWidth = 0);

/// Fills [x0, x1) x [y0, y1) with `rgb`, clipped to the image.
void fillRect(io::Image& image, int x0, int y0, int x1, int y1, const float rgb[3]);

/// A line one pixel wide from (x0, y0) to (x1, y1), both ends included, clipped to the image.
void drawLine(io::Image& image, int x0, int y0, int x1, int y1, const float rgb[3]);

}  // namespace vdbmarch::tools
