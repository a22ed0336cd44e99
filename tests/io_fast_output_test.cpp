// Fast output: every EXR compression read back (headers and pixels), the zip level, PNG's
// deflate level, and several outputs of one render written together, all or none.
#include "base/errors.h"
#include "io/image.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <png.h>
#include <sstream>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {
// Smooth colour, alpha and depth with a few sharp edges: what a render looks like.
io::Image someImage(int w, int h) {
    io::Image img;
    img.width = w;
    img.height = h;
    img.rgba.resize(4 * static_cast<std::size_t>(w) * h);
    img.depth.resize(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            float* p = img.pixel(x, y);
            const float a = (x * 7 + y * 3) % 97 < 60 ? 0.5f + 0.5f * std::sin(0.05f * x) : 0.0f;
            p[0] = a * (0.5f + 0.5f * std::cos(0.03f * y));
            p[1] = a * 0.25f;
            p[2] = a * (x % 2 ? 0.75f : 0.125f);
            p[3] = a;
            img.depth[static_cast<std::size_t>(y) * w + x] = 10.0f + 0.01f * x + 0.02f * y;
        }
    }
    img.attributes["vdbmarch:filter"] = "catmull-rom";
    return img;
}

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The value of the header's "compression" attribute, read from the file's bytes as the EXR
// format defines it (magic, version, then attributes: name, type, size, value, until an empty
// name); -1 when there is none.
int headerCompression(const std::string& path) {
    const std::string b = readBytes(path);
    if (b.size() < 8 || b.compare(0, 4, "\x76\x2f\x31\x01") != 0)
        return -1;
    std::size_t pos = 8;
    while (pos < b.size() && b[pos] != '\0') {
        const std::size_t nameEnd = b.find('\0', pos);
        const std::size_t typeEnd = b.find('\0', nameEnd + 1);
        if (nameEnd == std::string::npos || typeEnd == std::string::npos || typeEnd + 4 > b.size())
            return -1;
        const std::string name = b.substr(pos, nameEnd - pos);
        std::uint32_t size = 0;
        for (int i = 3; i >= 0; --i)
            size = size << 8 | static_cast<unsigned char>(b[typeEnd + 1 + i]);
        const std::size_t value = typeEnd + 5;
        if (name == "compression")
            return size == 1 && value < b.size() ? static_cast<unsigned char>(b[value]) : -1;
        pos = value + size;
    }
    return -1;
}

// The format's numbers of the methods (OpenEXR's Imf::Compression, the file's byte).
constexpr int kNone = 0, kRle = 1, kZips = 2, kZip = 3, kPiz = 4;
}  // namespace

TEST(FastOutput, EveryLosslessCompressionReadsBackExactly) {
    test::TempDir dir;
    const io::Image img = someImage(203, 61);  // blocks of 16 and 32 lines with a remainder
    const std::pair<io::ExrCompression, int> cases[] = {{io::ExrCompression::None, kNone},
                                                        {io::ExrCompression::Rle, kRle},
                                                        {io::ExrCompression::Zips, kZips},
                                                        {io::ExrCompression::Zip, kZip},
                                                        {io::ExrCompression::Piz, kPiz}};
    for (const auto& [mine, imf] : cases) {
        for (int level : {0, 1, 6, 9}) {
            io::WriteOptions o;
            o.exrCompression = mine;
            o.zipLevel = level;
            const std::string path = dir.file(std::string(io::exrCompressionName(mine)) +
                                              std::to_string(level) + ".exr");
            io::writeImage(path, img, o);
            EXPECT_EQ(headerCompression(path), imf) << path;
            const io::Image back = io::readExr(path);
            EXPECT_TRUE(back.rgba == img.rgba) << path;
            EXPECT_TRUE(back.depth == img.depth) << path;
            EXPECT_EQ(back.attributes.at("vdbmarch:filter"), "catmull-rom") << path;
        }
    }
}

TEST(FastOutput, DefaultIsZipAtLevelOne) {
    test::TempDir dir;
    const io::Image img = someImage(320, 200);
    io::writeImage(dir.file("default.exr"), img, io::WriteOptions{});
    EXPECT_EQ(headerCompression(dir.file("default.exr")), kZip);
    io::WriteOptions one, nine;
    one.zipLevel = 1;
    nine.zipLevel = 9;
    io::writeImage(dir.file("one.exr"), img, one);
    io::writeImage(dir.file("nine.exr"), img, nine);
    EXPECT_EQ(readBytes(dir.file("default.exr")), readBytes(dir.file("one.exr")));
    EXPECT_LE(fs::file_size(dir.file("nine.exr")), fs::file_size(dir.file("one.exr")));
    EXPECT_TRUE(io::readExr(dir.file("nine.exr")).rgba == img.rgba);
}

TEST(FastOutput, LossyCompressionsAreReadable) {
    test::TempDir dir;
    const io::Image img = someImage(64, 40);
    for (io::ExrCompression c :
         {io::ExrCompression::Pxr24, io::ExrCompression::B44, io::ExrCompression::B44a,
          io::ExrCompression::Dwaa, io::ExrCompression::Dwab}) {
        for (io::ExrPixelType type : {io::ExrPixelType::Float, io::ExrPixelType::Half}) {
            io::WriteOptions o;
            o.exrCompression = c;
            o.exrType = type;
            const std::string path = dir.file(std::string(io::exrCompressionName(c)) + ".exr");
            io::writeImage(path, img, o);
            EXPECT_EQ(headerCompression(path),
                      5 + static_cast<int>(c) - static_cast<int>(io::ExrCompression::Pxr24))
                << path;
            const io::Image back = io::readExr(path);
            ASSERT_EQ(back.rgba.size(), img.rgba.size()) << path;
            double worst = 0.0;
            for (std::size_t i = 0; i < img.rgba.size(); ++i)
                worst = std::max(worst, std::abs(double(back.rgba[i]) - img.rgba[i]));
            // b44 quantises 4x4 blocks of half values: at the image's sharp edges by up to 0.08.
            EXPECT_LT(worst, 0.1) << path;
        }
    }
}

TEST(FastOutput, CompressionNamesRoundTripAndUnknownOnesAreRefused) {
    for (const char* name :
         {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"})
        EXPECT_STREQ(io::exrCompressionName(io::parseExrCompression(name)), name);
    try {
        io::parseExrCompression("zstd");
        ADD_FAILURE() << "zstd accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("zstd"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("piz"), std::string::npos) << e.what();
    }
    io::WriteOptions bad;
    bad.zipLevel = 10;
    test::TempDir dir;
    EXPECT_THROW(io::writeImage(dir.file("x.exr"), someImage(4, 4), bad), InputError);
    EXPECT_FALSE(fs::exists(dir.file("x.exr")));
}

TEST(FastOutput, PngLevelsDecodeToTheSamePixels) {
    test::TempDir dir;
    const io::Image img = someImage(150, 90);
    std::vector<std::vector<std::uint8_t>> decoded;
    for (int level : {0, 1, 9}) {
        io::WriteOptions o;
        o.zipLevel = level;
        o.background = io::Rgb{0.1f, 0.1f, 0.1f};
        const std::string path = dir.file("l" + std::to_string(level) + ".png");
        io::writeImage(path, img, o);
        png_image png{};
        png.version = PNG_IMAGE_VERSION;
        ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
        EXPECT_EQ(png.width, 150u);
        EXPECT_EQ(png.height, 90u);
        png.format = PNG_FORMAT_RGB;
        std::vector<std::uint8_t> data(PNG_IMAGE_SIZE(png));
        ASSERT_TRUE(png_image_finish_read(&png, nullptr, data.data(), 0, nullptr)) << png.message;
        decoded.push_back(std::move(data));
    }
    EXPECT_TRUE(decoded[0] == decoded[1]);
    EXPECT_TRUE(decoded[0] == decoded[2]);
    EXPECT_LT(fs::file_size(dir.file("l9.png")), fs::file_size(dir.file("l0.png")));
}

TEST(FastOutput, SeveralOutputsAreWrittenTogetherAllOrNone) {
    test::TempDir dir;
    const io::Image img = someImage(80, 50);
    io::WriteOptions o;
    o.background = io::Rgb{0.1f, 0.1f, 0.1f};
    const std::vector<std::string> paths{dir.file("a.exr"), dir.file("a.png"), dir.file("a.ppm")};
    io::writeImages(paths, img, o);
    for (const std::string& p : paths) {
        // Each the same file as a write of it alone.
        const std::string alone = dir.file("alone" + fs::path(p).extension().string());
        io::writeImage(alone, img, o);
        EXPECT_EQ(readBytes(p), readBytes(alone)) << p;
        fs::remove(alone);
    }
    // One output fails mid-write ("channels" is a reserved EXR attribute of another type):
    // none of the targets changes and no temporary file is left.
    for (const std::string& p : paths)
        std::ofstream(p, std::ios::trunc) << "previous " << p;
    io::Image broken = img;
    broken.attributes["channels"] = "not a channel list";
    EXPECT_THROW(
        io::writeImages({dir.file("a.png"), dir.file("a.exr"), dir.file("a.ppm")}, broken, o),
        IoError);
    for (const std::string& p : paths)
        EXPECT_EQ(readBytes(p), "previous " + p) << p;
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir.path())) {
        (void)e;
        ++files;
    }
    EXPECT_EQ(files, paths.size());
}
