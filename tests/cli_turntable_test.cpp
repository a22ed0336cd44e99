// `render --frames N --orbit DEG`: numbered images and statistics, bricks kept resident between
// frames, and a zero orbit that renders the same frame N times.
#include "io/image.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {
std::string quote(const std::string& s) {
    return "'" + s + "'";
}
nlohmann::json readJson(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}
}  // namespace

TEST(CliTurntable, FramesAreNumberedAndLaterFramesReuseTheResidentBricks) {
    test::TempDir dir;
    const test::CommandResult r =
        test::runVdbmarch("render --scene cloud --res 64x48 --frames 3 --orbit 90 -o " +
                          quote(dir.file("t.exr")) + " --stats-json " + quote(dir.file("s.json")));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_FALSE(fs::exists(dir.file("t.exr")));
    for (int i = 0; i < 3; ++i) {
        const std::string n = "_000" + std::to_string(i);
        ASSERT_TRUE(fs::exists(dir.file("t" + n + ".exr"))) << n;
        const nlohmann::json j = readJson(dir.file("s" + n + ".json"));
        if (i == 0) {
            EXPECT_GT(j["bricks_uploaded"].get<int>(), 0);
        } else {
            // The cloud is in view from every side: nothing new to upload after frame 0.
            EXPECT_EQ(j["bricks_uploaded"].get<int>(), 0) << n;
            EXPECT_EQ(j["bytes_uploaded"].get<int>(), 0) << n;
            EXPECT_GT(j["bricks_reused"].get<int>(), 0) << n;
        }
    }
    // The orbit moves the camera: frames differ.
    const io::Image a = io::readExr(dir.file("t_0000.exr"));
    const io::Image b = io::readExr(dir.file("t_0001.exr"));
    EXPECT_GT(test::compareImages(a, b).maxAbs, 0.01);
}

TEST(CliTurntable, AZeroOrbitRendersTheSameImageEveryFrame) {
    test::TempDir dir;
    const test::CommandResult one =
        test::runVdbmarch("render --scene sphere --res 40x30 -o " + quote(dir.file("one.exr")));
    ASSERT_EQ(one.exitCode, 0) << one.output;
    const test::CommandResult r = test::runVdbmarch(
        "render --scene sphere --res 40x30 --frames 2 --orbit 0 -o " + quote(dir.file("t.exr")));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const io::Image single = io::readExr(dir.file("one.exr"));
    for (const char* f : {"t_0000.exr", "t_0001.exr"}) {
        const test::ImageDiff d = test::compareImages(io::readExr(dir.file(f)), single);
        EXPECT_LE(d.maxAbs, 1e-6) << f << ": " << test::describe(d);
    }
}

TEST(CliTurntable, BadFrameCountsAreRefused) {
    test::TempDir dir;
    for (const char* bad : {"--frames 0", "--frames -2", "--orbit nan --frames 2"}) {
        const test::CommandResult r = test::runVdbmarch(std::string("render --res 16x16 ") + bad +
                                                        " -o " + quote(dir.file("t.exr")));
        EXPECT_EQ(r.exitCode, 2) << bad << "\n" << r.output;
        EXPECT_TRUE(fs::is_empty(dir.path())) << bad;
    }
}
