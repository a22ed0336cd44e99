// The user-facing features of the executable: --print-camera reproduces the frame bit for bit
// (--rotate alone frames the volume), EXR and PNG outputs read back with the expected sizes,
// channels and header attributes, PNG and PPM are composited over --background, the new
// options are documented and checked, and `vdbmarch info` describes a file's grids.
#include "io/image.h"
#include "io/vdb_reader.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <png.h>
#include <sstream>
#include <string>
#include <vector>

using namespace vdbmarch;

namespace {

constexpr int kOk = 0;
constexpr int kUsage = 2;

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
    return s;
}

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), 4 * a.size()) == 0;
}

TEST(CliFeatures, PrintedCameraReproducesTheFrameBitForBit) {
    MC_REQUIRE_OPENCL();
    test::TempDir tmp;
    // Cameras resolved in each way: framing the volume, looking at its centre from a position,
    // --lookat with --up, --rotate, orthographic framing and an explicit frame.
    const char* cameras[] = {
        "",
        "--translate 31.7,-20.2,90.1",
        "--translate 60,35,70 --lookat 1.5,-2,3.25 --up 0.1,1,0.2 --fov 31.3",
        "--translate 5,8,120 --rotate 3.3,-7.1,12.9 --near 20 --far 160",
        "--camera ortho",
        "--camera ortho --frame 77.7 --translate 10,90,40 --lookat 0,0,0",
        "--rotate 25,-40,10",
        "--camera ortho --rotate -60,30,0 --near 0.5",
    };
    const char* scenes[] = {"--scene sphere", "--scene levelset --shader position"};
    int run = 0;
    for (const char* scene : scenes) {
        for (const char* camera : cameras) {
            const std::string a = tmp.file("a" + std::to_string(run) + ".exr");
            const std::string b = tmp.file("b" + std::to_string(run) + ".exr");
            ++run;
            // stdout alone: a driver compiling the program may write its warnings to stderr.
            const test::CommandResult first = test::runVdbmarch(
                std::string("render ") + scene + " --res 37x29 -q --print-camera -o " + a + " " +
                camera + " 2>/dev/null");
            ASSERT_EQ(first.exitCode, kOk) << first.output;
            const std::string printed = trimmed(first.output);
            ASSERT_EQ(printed.find('\n'), std::string::npos) << printed;
            for (const char* part :
                 {"--camera ", "--res 37x29", "--translate ", "--near ", "--far "}) {
                EXPECT_NE(printed.find(part), std::string::npos) << part << " in " << printed;
            }
            EXPECT_TRUE(printed.find("--rotate ") != std::string::npos ||
                        printed.find("--lookat ") != std::string::npos)
                << printed;
            // Numbers in their shortest form: the defaults as a person writes them.
            if (std::string(camera).empty()) {
                EXPECT_NE(printed.find(" --rotate 0,0,0 --fov 44.8 --near 0.001 --far 3.4e+38"),
                          std::string::npos)
                    << printed;
            }
            const test::CommandResult second =
                test::runVdbmarch(std::string("render ") + scene + " -q -o " + b + " " + printed);
            ASSERT_EQ(second.exitCode, kOk) << second.output;
            const io::Image ia = io::readExr(a), ib = io::readExr(b);
            EXPECT_EQ(ia.width, 37);
            EXPECT_EQ(ia.height, 29);
            EXPECT_TRUE(sameBits(ia.rgba, ib.rgba)) << scene << " | " << camera << " | " << printed;
            EXPECT_TRUE(sameBits(ia.depth, ib.depth)) << scene << " | " << camera;
            EXPECT_EQ(ia.attributes.at("vdbmarch:camera"), printed);
            // Not a vacuous comparison: the frame shows something.
            double alpha = 0.0;
            for (std::size_t i = 3; i < ia.rgba.size(); i += 4)
                alpha += ia.rgba[i];
            EXPECT_GT(alpha, 1.0) << scene << " | " << camera;
        }
    }
}

TEST(CliFeatures, ExrHasRgbaDepthAndTheSettingsInItsHeader) {
    MC_REQUIRE_OPENCL();
    test::TempDir tmp;
    const std::string out = tmp.file("ls.exr");
    const test::CommandResult r = test::runVdbmarch(
        "render --scene levelset --res 31x23 --shader normal --filter catmull-rom -q -o " + out);
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    const io::Image img = io::readExr(out);
    EXPECT_EQ(img.width, 31);
    EXPECT_EQ(img.height, 23);
    EXPECT_EQ(img.rgba.size(), 31u * 23u * 4u);
    ASSERT_EQ(img.depth.size(), 31u * 23u) << "no Z channel";
    const std::size_t centre = 11 * 31 + 15;
    EXPECT_TRUE(std::isfinite(img.depth[centre]));
    EXPECT_EQ(img.rgba[4 * centre + 3], 1.0f);
    EXPECT_TRUE(std::isinf(img.depth[0])) << "the corner ray misses the sphere";
    EXPECT_EQ(img.rgba[3], 0.0f);
    const std::pair<const char*, const char*> expected[] = {
        {"vdbmarch:mode", "iso"},           {"vdbmarch:grid-class", "level set"},
        {"vdbmarch:isovalue", "0"},         {"vdbmarch:shader", "normal"},
        {"vdbmarch:filter", "catmull-rom"}, {"vdbmarch:input", "built-in scene levelset"},
    };
    for (const auto& [key, value] : expected) {
        ASSERT_TRUE(img.attributes.count(key)) << key;
        EXPECT_EQ(img.attributes.at(key), value) << key;
    }
    for (const char* key : {"vdbmarch:camera", "vdbmarch:depth", "vdbmarch:step", "vdbmarch:brick",
                            "vdbmarch:transfer", "vdbmarch:path"}) {
        EXPECT_TRUE(img.attributes.count(key)) << key;
    }

    // dvr and mip say what their depth means.
    const std::string dvr = tmp.file("dvr.exr"), mip = tmp.file("mip.exr");
    ASSERT_EQ(test::runVdbmarch("render --scene sphere --res 9x7 -q --depth-opacity 0.25 -o " + dvr)
                  .exitCode,
              kOk);
    ASSERT_EQ(test::runVdbmarch("render --scene sphere --res 9x7 -q --mode mip -o " + mip).exitCode,
              kOk);
    const io::Image d = io::readExr(dvr), m = io::readExr(mip);
    EXPECT_EQ(d.attributes.at("vdbmarch:mode"), "dvr");
    EXPECT_EQ(d.attributes.at("vdbmarch:depth-opacity"), "0.25");
    EXPECT_EQ(m.attributes.at("vdbmarch:mode"), "mip");
    EXPECT_EQ(d.depth.size(), 63u);
    EXPECT_TRUE(std::isfinite(d.depth[3 * 9 + 4]));
    EXPECT_TRUE(std::isfinite(m.depth[3 * 9 + 4]));
}

TEST(CliFeatures, PngPreviewWithoutBackgroundHasTheSizeAndAlpha) {
    MC_REQUIRE_OPENCL();
    test::TempDir tmp;
    const std::string out = tmp.file("ls.png");
    const test::CommandResult r = test::runVdbmarch(
        "render --scene levelset --res 23x17 --shader matte --background none -q -o " + out);
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    ASSERT_TRUE(png_image_begin_read_from_file(&png, out.c_str())) << png.message;
    EXPECT_EQ(png.width, 23u);
    EXPECT_EQ(png.height, 17u);
    EXPECT_TRUE(png.format & PNG_FORMAT_FLAG_ALPHA);
    EXPECT_TRUE(png.format & PNG_FORMAT_FLAG_COLOR);
    png.format = PNG_FORMAT_RGBA;
    std::vector<unsigned char> px(PNG_IMAGE_SIZE(png));
    ASSERT_TRUE(png_image_finish_read(&png, nullptr, px.data(), 0, nullptr)) << png.message;
    const std::size_t centre = 4 * (8 * 23 + 11);
    // matte: the white surface, opaque; the corner is empty.
    EXPECT_EQ(px[centre + 3], 255);
    EXPECT_EQ(px[centre + 0], 255);
    EXPECT_EQ(px[3], 0);
}

// The values after "--NAME " in --print-camera's output.
std::vector<double> printedVector(const std::string& printed, const std::string& name) {
    std::istringstream in(printed);
    std::string word, value;
    while (in >> word) {
        if (word == name && in >> value) {
            std::vector<double> out;
            std::istringstream parts(value);
            std::string part;
            while (std::getline(parts, part, ','))
                out.push_back(std::strtod(part.c_str(), nullptr));
            return out;
        }
    }
    return {};
}

TEST(CliFeatures, RotateWithoutTranslateFramesAVolumeWhoseOriginIsInside) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    test::TempDir tmp;
    // A column of smoke standing on the origin, as a fire is stored: index x and z from -10 to
    // 10, y from 0 to 40, unit voxels.
    const std::string path = tmp.file("fire.vdb");
    openvdb::FloatGrid::Ptr fire = test::makeGrid<openvdb::FloatGrid>(0.0f);
    fire->setName("density");
    fire->tree().fill(openvdb::CoordBBox(openvdb::Coord(-10, 0, -10), openvdb::Coord(10, 40, 10)),
                      1.0f, true);
    openvdb::io::File(path).write({fire});
    const openvdb::Vec3d centre(0.0, 20.0, 0.0);
    const double radius = 0.5 * openvdb::Vec3d(22, 42, 22).length();  // voxel corners

    for (const char* camera : {"--rotate -20,35,0", "--camera ortho --rotate 70,-10,5"}) {
        const std::string out = tmp.file("fire.exr");
        const test::CommandResult r = test::runVdbmarch("render " + path + " " + camera +
                                                        " --res 32x24 -q --print-camera -o " + out);
        ASSERT_EQ(r.exitCode, kOk) << r.output;
        const std::vector<double> eye = printedVector(r.output, "--translate");
        ASSERT_EQ(eye.size(), 3u) << r.output;
        const openvdb::Vec3d e(eye[0], eye[1], eye[2]);
        // Outside the column's bounding sphere: vdb_render's origin would be on its base.
        EXPECT_GT((e - centre).length(), radius) << camera << ": " << r.output;
        // Looking through the middle of the column: the centre pixel is well covered.
        const io::Image img = io::readExr(out);
        EXPECT_GT(img.pixel(16, 12)[3], 0.5f) << camera;
        EXPECT_EQ(img.pixel(0, 0)[3], 0.0f) << camera << ": the corner misses the column";
    }
}

// The 8-bit sRGB code of a linear value, in double precision.
int srgbByte(double linear) {
    const double c = std::clamp(linear, 0.0, 1.0);
    const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return static_cast<int>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
}

// RGB bytes of a PNG, and whether it has an alpha channel.
std::vector<unsigned char> readPngRgb(const std::string& path, bool& hasAlpha) {
    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str())) {
        ADD_FAILURE() << path << ": " << png.message;
        return {};
    }
    hasAlpha = (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
    png.format = PNG_FORMAT_RGB;
    std::vector<unsigned char> px(PNG_IMAGE_SIZE(png));
    if (!png_image_finish_read(&png, nullptr, px.data(), 0, nullptr))
        ADD_FAILURE() << path << ": " << png.message;
    return px;
}

// RGB bytes of a binary PPM (P6, 255).
std::vector<unsigned char> readPpmRgb(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t at = 0;
    for (int newlines = 0; at < bytes.size() && newlines < 3; ++at)
        newlines += bytes[at] == '\n';
    return std::vector<unsigned char>(bytes.begin() + at, bytes.end());
}

// Every pixel of `rgb` is C + (1 - a) B of the EXR's premultiplied pixel, within one code of
// rounding; returns how many partly covered pixels show the composite (neither C nor B alone).
int expectComposited(const io::Image& exr,
                     const std::vector<unsigned char>& rgb,
                     const std::array<double, 3>& b,
                     const std::string& what) {
    EXPECT_EQ(rgb.size(), 3u * exr.width * exr.height) << what;
    if (rgb.size() != 3u * exr.width * exr.height)
        return 0;
    int mixed = 0, wrong = 0;
    for (int y = 0; y < exr.height; ++y) {
        for (int x = 0; x < exr.width; ++x) {
            const float* p = exr.pixel(x, y);
            const unsigned char* o = &rgb[3 * (static_cast<std::size_t>(y) * exr.width + x)];
            bool shows = p[3] > 0.05f && p[3] < 0.95f;
            for (int c = 0; c < 3; ++c) {
                const int want = srgbByte(p[c] + (1.0 - p[3]) * b[c]);
                if (std::abs(o[c] - want) > 1 && wrong++ < 5) {
                    ADD_FAILURE() << what << " pixel " << x << "," << y << " channel " << c << ": "
                                  << int(o[c]) << ", expected " << want;
                }
                shows = shows && std::abs(o[c] - srgbByte(p[c])) > 2 &&
                        std::abs(o[c] - srgbByte(b[c])) > 2;
            }
            mixed += shows;
        }
    }
    EXPECT_EQ(wrong, 0) << what;
    return mixed;
}

TEST(CliFeatures, PngAndPpmAreCompositedOverTheBackground) {
    MC_REQUIRE_OPENCL();
    test::TempDir tmp;
    const std::string scene = "render --scene sphere --res 32x24 -q ";
    const std::string exr = tmp.file("s.exr");
    ASSERT_EQ(test::runVdbmarch(scene + "-o " + exr).exitCode, kOk);
    const io::Image ref = io::readExr(exr);
    ASSERT_EQ(ref.pixel(0, 0)[3], 0.0f) << "the corner is empty";

    // The default, a dark grey: linear 0.1, sRGB 89.
    for (const char* name : {"default.png", "default.ppm"}) {
        const std::string out = tmp.file(name);
        const test::CommandResult r = test::runVdbmarch(scene + "-o " + out);
        ASSERT_EQ(r.exitCode, kOk) << r.output;
        const bool isPng = std::string(name).find(".png") != std::string::npos;
        bool alpha = false;
        const std::vector<unsigned char> rgb = isPng ? readPngRgb(out, alpha) : readPpmRgb(out);
        EXPECT_FALSE(alpha) << name << ": opaque over the background";
        ASSERT_GE(rgb.size(), 3u);
        EXPECT_EQ(rgb[0], 89) << name;
        EXPECT_EQ(rgb[1], 89) << name;
        EXPECT_EQ(rgb[2], 89) << name;
        EXPECT_GT(expectComposited(ref, rgb, {0.1, 0.1, 0.1}, name), 10) << name;
    }

    // A chosen colour: the empty corner is that colour, covered pixels C + (1 - a) B.
    const std::string png = tmp.file("blue.png");
    ASSERT_EQ(test::runVdbmarch(scene + "--background 0.2,0.4,0.6 -o " + png).exitCode, kOk);
    bool alpha = true;
    const std::vector<unsigned char> rgb = readPngRgb(png, alpha);
    EXPECT_FALSE(alpha);
    ASSERT_GE(rgb.size(), 3u);
    EXPECT_EQ(rgb[0], 124);
    EXPECT_EQ(rgb[1], 170);
    EXPECT_EQ(rgb[2], 203);
    EXPECT_GT(expectComposited(ref, rgb, {0.2, 0.4, 0.6}, "blue.png"), 10);
}

TEST(CliFeatures, ExrKeepsAlphaWhateverTheBackground) {
    MC_REQUIRE_OPENCL();
    test::TempDir tmp;
    const std::string a = tmp.file("a.exr"), b = tmp.file("b.exr");
    const std::string scene = "render --scene sphere --res 32x24 -q ";
    ASSERT_EQ(test::runVdbmarch(scene + "-o " + a).exitCode, kOk);
    ASSERT_EQ(test::runVdbmarch(scene + "--background 1,0.5,0 -o " + b).exitCode, kOk);
    const io::Image ia = io::readExr(a), ib = io::readExr(b);
    EXPECT_TRUE(sameBits(ia.rgba, ib.rgba));
    EXPECT_TRUE(sameBits(ia.depth, ib.depth));
    EXPECT_EQ(ia.attributes, ib.attributes);
    EXPECT_EQ(ib.pixel(0, 0)[3], 0.0f) << "transparent where nothing was rendered";
    EXPECT_EQ(ib.pixel(0, 0)[0], 0.0f);
}

TEST(CliFeatures, BadBackgroundsAreUsageErrors) {
    test::TempDir tmp;
    for (const char* value :
         {"1,2", "0.5,0.5,1.5", "-0.1,0,0", "grey", "nan,0,0", "0.1,0.1,0.1,1", "''"}) {
        const test::CommandResult r =
            test::runVdbmarch(std::string("render --scene sphere --res 8x8 --background ") + value +
                              " -o " + tmp.file("x.png"));
        EXPECT_EQ(r.exitCode, kUsage) << value << ": " << r.output;
        EXPECT_NE(r.output.find("vdbmarch render: error: --background"), std::string::npos)
            << value << ": " << r.output;
    }
    EXPECT_TRUE(std::filesystem::is_empty(tmp.path()));
    const test::CommandResult help = test::runVdbmarch("render --help");
    EXPECT_NE(help.output.find("--background arg (=0.1,0.1,0.1)"), std::string::npos)
        << help.output;
}

TEST(CliFeatures, NewOptionsAreDocumentedAndChecked) {
    const test::CommandResult help = test::runVdbmarch("render --help");
    ASSERT_EQ(help.exitCode, kOk);
    for (const char* text : {"--mode", "--isovalue", "--shader arg (=phong)",
                             "--depth-opacity arg (=0.1)", "--print-camera", "levelset"}) {
        EXPECT_NE(help.output.find(text), std::string::npos) << text;
    }
    EXPECT_EQ(test::runVdbmarch("info --help").exitCode, kOk);
    const std::pair<const char*, const char*> bad[] = {
        {"--mode volume", "--mode 'volume' is not known (accepted: dvr, mip, iso)"},
        {"--shader glossy", "--shader 'glossy'"},
        {"--depth-opacity 1", "--depth-opacity 1 must lie in (0, 1)"},
        {"--depth-opacity 0", "--depth-opacity 0 must lie in (0, 1)"},
        {"--scene levelset --isovalue 100", "--isovalue 100"},
    };
    test::TempDir tmp;
    for (const auto& [args, message] : bad) {
        const test::CommandResult r =
            test::runVdbmarch(std::string("render --res 8x8 -o ") + tmp.file("x.png") + " " + args);
        EXPECT_EQ(r.exitCode, kUsage) << args << ": " << r.output;
        EXPECT_NE(r.output.find(message), std::string::npos) << args << ": " << r.output;
    }
    EXPECT_TRUE(std::filesystem::is_empty(tmp.path()));
}

TEST(CliFeatures, InfoDescribesGridsClassesBoundsAndBricks) {
    io::initialize();
    test::TempDir tmp;
    const std::string path = tmp.file("two.vdb");
    openvdb::FloatGrid::Ptr ls = samples::makeLevelSetSphere(6.0, openvdb::Vec3d(0.0), 0.5);
    ls->setName("surface");
    openvdb::FloatGrid::Ptr fog = samples::makeFogSphere(10.0, 0.8);
    fog->setName("fog");
    openvdb::io::File(path).write({ls, fog});
    const test::CommandResult r =
        test::runVdbmarch("info " + path + " --brick 16 --filter bspline");
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    for (const char* text :
         {"grid 'surface': float, level set", "grid 'fog': float, fog volume", "index bbox",
          "world bbox", "voxel size    [0.5, 0.5, 0.5]", " voxels, ", " tiles, ", " leaves",
          "MiB as VDB", "narrow band half width 3 voxels",
          "renders as    a surface: --mode iso at --isovalue 0",
          "renders as    a volume: --mode dvr", "of 16^3 + halo 1/2 (bspline)"}) {
        EXPECT_NE(r.output.find(text), std::string::npos) << text << " in\n" << r.output;
    }
    const test::CommandResult badBrick = test::runVdbmarch("info " + path + " --brick 12");
    EXPECT_EQ(badBrick.exitCode, kUsage) << badBrick.output;
    EXPECT_NE(badBrick.output.find("12"), std::string::npos) << badBrick.output;
}

}  // namespace
