// The user-facing features of the executable: --print-camera reproduces the frame bit for bit,
// EXR and PNG outputs read back with the expected sizes, channels and header attributes, the
// new options are documented and checked, and `vdbmarch info` describes a file's grids.
#include "io/image.h"
#include "io/vdb_reader.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <png.h>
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
    };
    const char* scenes[] = {"--scene sphere", "--scene levelset --shader position"};
    int run = 0;
    for (const char* scene : scenes) {
        for (const char* camera : cameras) {
            const std::string a = tmp.file("a" + std::to_string(run) + ".exr");
            const std::string b = tmp.file("b" + std::to_string(run) + ".exr");
            ++run;
            const test::CommandResult first =
                test::runVdbmarch(std::string("render ") + scene +
                                  " --res 37x29 -q --print-camera -o " + a + " " + camera);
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

TEST(CliFeatures, PngPreviewHasTheSizeAndAlpha) {
    MC_REQUIRE_OPENCL();
    test::TempDir tmp;
    const std::string out = tmp.file("ls.png");
    const test::CommandResult r =
        test::runVdbmarch("render --scene levelset --res 23x17 --shader matte -q -o " + out);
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
