// An image as PNG bytes in memory, for the page: the same sRGB preview over a background that
// io::writeImage writes to a .png, with the fastest compression (the page asks for many frames).
#pragma once

#include "io/image.h"

#include <cstdint>
#include <string>

namespace vdbmarch::viewer {

/// Linear (clamped to [0, 1]) to the 8-bit sRGB io's PNG writer gives, from a table of the
/// 255 values where the byte steps up: the same bytes without a pow per channel.
std::uint8_t linearToSrgb8(float linear);

/// 8-bit sRGB RGB of the premultiplied colour over `background` (linear). Throws IoError when
/// libpng fails.
std::string encodePng(const io::Image& image, const io::Rgb& background);

}  // namespace vdbmarch::viewer
