// The page's PNG frames (viewer/png_encode.h) hold the bytes of io's PNG writer: the table of
// sRGB steps against the transfer curve computed directly, and a whole frame against the .png
// that io::writeImage writes of it.
#include "io/image.h"
#include "tests/support/test_support.h"
#include "viewer/png_encode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <png.h>
#include <random>
#include <string>
#include <vector>

using namespace vdbmarch;

namespace {

// The sRGB curve as io/image.cpp computes it for each channel.
std::uint8_t direct(float linear) {
    const float c = std::min(1.0f, std::max(0.0f, linear));
    const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    return static_cast<std::uint8_t>(std::lround(std::min(1.0f, std::max(0.0f, s)) * 255.0f));
}

// RGB bytes of a PNG file through libpng's own reader.
std::vector<std::uint8_t> readPngRgb(const std::string& path, int& width, int& height) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path.c_str()))
        return {};
    img.format = PNG_FORMAT_RGB;
    std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(img));
    if (!png_image_finish_read(&img, nullptr, rgb.data(), 0, nullptr))
        return {};
    width = static_cast<int>(img.width);
    height = static_cast<int>(img.height);
    return rgb;
}

float fromBits(std::uint32_t b) {
    float f;
    std::memcpy(&f, &b, sizeof f);
    return f;
}

}  // namespace

TEST(ViewerPng, TheTableGivesTheCurvesBytes) {
    // Every 61st float of [0, 1] (about 17 million), both ends, and values outside.
    for (std::uint32_t b = 0; b <= 0x3f800000u; b += 61)
        ASSERT_EQ(viewer::linearToSrgb8(fromBits(b)), direct(fromBits(b))) << fromBits(b);
    for (float v : {0.0f, 1.0f, -1.0f, 2.0f, 1e-30f, 0.0031308f, std::nanf("")})
        EXPECT_EQ(viewer::linearToSrgb8(v), direct(v)) << v;
    // Around each step, where a table off by one float would show.
    for (std::uint32_t b = 0x3a000000u; b <= 0x3f800000u; b += 4099) {
        for (std::uint32_t d = 0; d < 8; ++d)
            ASSERT_EQ(viewer::linearToSrgb8(fromBits(b + d)), direct(fromBits(b + d)));
    }
}

TEST(ViewerPng, AFrameHoldsTheSavedPngsPixels) {
    io::Image image;
    image.width = 37;
    image.height = 23;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.1f, 1.1f);
    for (int i = 0; i < image.width * image.height; ++i) {
        const float a = std::min(1.0f, std::max(0.0f, u(rng)));
        for (int c = 0; c < 3; ++c)
            image.rgba.push_back(u(rng) * a);
        image.rgba.push_back(a);
    }
    const io::Rgb background = {0.1f, 0.1f, 0.1f};
    const std::string png = viewer::encodePng(image, background);
    ASSERT_EQ(png.substr(1, 3), "PNG");

    // The reference: what io::writeImage writes of the same image over the same background.
    test::TempDir dir;
    io::WriteOptions options;
    options.background = background;
    io::writeImage(dir.file("io.png"), image, options);
    std::ofstream(dir.file("viewer.png"), std::ios::binary) << png;
    int w1 = 0, h1 = 0, w2 = 0, h2 = 0;
    const std::vector<std::uint8_t> ours = readPngRgb(dir.file("viewer.png"), w1, h1);
    const std::vector<std::uint8_t> theirs = readPngRgb(dir.file("io.png"), w2, h2);
    ASSERT_EQ(ours.size(), 3u * 37 * 23);
    EXPECT_EQ(w1, w2);
    EXPECT_EQ(h1, h2);
    EXPECT_EQ(ours, theirs);
}
