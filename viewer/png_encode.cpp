#include "viewer/png_encode.h"

#include "base/errors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <png.h>
#include <vector>

namespace vdbmarch::viewer {

namespace {

float clamp01(float v) {
    return std::min(1.0f, std::max(0.0f, v));
}

// As io's PNG writer converts, so that the page shows what a saved .png holds.
std::uint8_t srgb8Direct(float linear) {
    const float c = clamp01(linear);
    const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return static_cast<std::uint8_t>(std::lround(clamp01(s) * 255.0f));
}

// thresholds[k - 1]: the smallest float whose 8-bit sRGB is k or more (the curve rises, so a
// value's byte is the number of thresholds at or below it). Found by bisection over the bit
// patterns of the floats in [0, 1], which order as the floats do.
std::array<float, 255> makeThresholds() {
    std::array<float, 255> t{};
    for (int k = 1; k <= 255; ++k) {
        std::uint32_t lo = 0, hi = 0x3f800000u;  // 0.0f, 1.0f
        while (lo < hi) {
            const std::uint32_t mid = lo + (hi - lo) / 2;
            float f;
            std::memcpy(&f, &mid, sizeof f);
            if (srgb8Direct(f) >= k)
                hi = mid;
            else
                lo = mid + 1;
        }
        std::memcpy(&t[k - 1], &lo, sizeof lo);
    }
    return t;
}

void appendBytes(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::string*>(png_get_io_ptr(png));
    out->append(reinterpret_cast<const char*>(data), length);
}

void onError(png_structp png, png_const_charp message) {
    *static_cast<std::string*>(png_get_error_ptr(png)) = message;
    png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

}  // namespace

std::uint8_t linearToSrgb8(float linear) {
    static const std::array<float, 255> thresholds = makeThresholds();
    const float c = clamp01(linear);
    return static_cast<std::uint8_t>(std::upper_bound(thresholds.begin(), thresholds.end(), c) -
                                     thresholds.begin());
}

std::string encodePng(const io::Image& image, const io::Rgb& background) {
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    std::vector<std::uint8_t> pixels(3 * n);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const float* p = &image.rgba[4 * i];
                const float a = clamp01(p[3]);
                for (int c = 0; c < 3; ++c) {
                    pixels[3 * i + c] = linearToSrgb8(p[c] + (1.0f - a) * background[c]);
                }
            }
        });
    std::vector<png_bytep> rows(image.height);
    for (int y = 0; y < image.height; ++y)
        rows[y] = &pixels[3 * static_cast<std::size_t>(y) * image.width];

    std::string out, error;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, onError, onWarning);
    if (!png)
        MC_THROW(IoError, "PNG encoder: out of memory");
    png_infop info = png_create_info_struct(png);
    // No C++ object with a destructor is created between setjmp and the writes below.
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        MC_THROW(IoError, "PNG encoder: ", error.empty() ? "failed" : error);
    }
    png_set_write_fn(png, &out, appendBytes, nullptr);
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_image(png, rows.data());
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return out;
}

}  // namespace vdbmarch::viewer
