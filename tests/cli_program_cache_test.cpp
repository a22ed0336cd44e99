// vdbmarch render and its program cache: stored under $XDG_CACHE_HOME/vdbmarch/programs, the
// statistics say hit or miss, --no-program-cache neither reads nor writes it.
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {
std::string quote(const std::string& s) {
    return "'" + s + "'";
}

// PoCL's own kernel cache where this process's environment puts it: the runs below move
// XDG_CACHE_HOME to a fresh folder for vdbmarch's cache, which would move PoCL's too and make
// each run compile every kernel again. What they test, vdbmarch's cache, does not depend on it.
std::string poclCacheEnv() {
    const char* given = std::getenv("POCL_CACHE_DIR");
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    const char* home = std::getenv("HOME");
    const std::string dir = given && *given ? given
                            : xdg && *xdg   ? std::string(xdg) + "/pocl/kcache"
                            : home && *home ? std::string(home) + "/.cache/pocl/kcache"
                                            : "";
    return dir.empty() ? "" : " POCL_CACHE_DIR=" + quote(dir);
}

nlohmann::json renderStats(const test::TempDir& dir,
                           const std::string& extra,
                           const std::string& always = "always") {
    const std::string json = dir.file("stats.json");
    const test::CommandResult r =
        test::runVdbmarch("render --scene sphere --res 24x16 -q -o " + quote(dir.file("out.exr")) +
                              " --stats-json " + quote(json) + " " + extra,
                          "VDBMARCH_TUNED_PATHS= VDBMARCH_PROGRAM_CACHE=" + always +
                              " XDG_CACHE_HOME=" + quote(dir.file("cache")) + poclCacheEnv());
    EXPECT_EQ(test::deviceFailure(r), "");
    EXPECT_EQ(r.exitCode, 0) << r.output;
    std::ifstream in(json);
    return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

std::size_t entryCount(const std::string& folder) {
    if (!fs::exists(folder))
        return 0;
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(folder), {}));
}
}  // namespace

TEST(CliProgramCache, MissThenHitUnderXdgCacheHome) {
    test::TempDir dir;
    const std::string folder = dir.file("cache") + "/vdbmarch/programs";
    EXPECT_EQ(renderStats(dir, "--no-program-cache").value("program_cache", ""), "off");
    EXPECT_EQ(entryCount(folder), 0u) << "--no-program-cache stored a program";
    EXPECT_EQ(renderStats(dir, "").value("program_cache", ""), "miss");
    EXPECT_EQ(entryCount(folder), 1u);
    EXPECT_EQ(renderStats(dir, "").value("program_cache", ""), "hit");
    EXPECT_EQ(renderStats(dir, "--no-program-cache").value("program_cache", ""), "off");
    EXPECT_EQ(entryCount(folder), 1u);
}

TEST(CliProgramCache, PoclUsesItsOwnCacheByDefault) {
    test::TempDir dir;
    const nlohmann::json j = renderStats(dir, "", "");
    const std::string device = j.value("device", "");
    const std::string want =
        test::openclContext() && device::driverCachesPrograms(test::openclContext()->info())
            ? "driver"
            : "miss";
    EXPECT_EQ(j.value("program_cache", ""), want) << device;
}

// The program is built on a thread of its own while the first bricks are extracted
// (Raycaster::setProgram): a build that fails still ends the render with exit code 3 and the
// device compiler's log, and writes no image.
TEST(CliProgramCache, AFailedBuildExitsWithItsLogAndWritesNothing) {
    test::TempDir dir;
    const std::string tree = dir.file("tree");
    fs::create_directories(tree);
    for (const char* folder : {"base", "device", "filters"}) {
        fs::copy(std::string(MC_SOURCE_DIR) + "/" + folder, tree + "/" + folder,
                 fs::copy_options::recursive);
    }
    std::ofstream(tree + "/device/kernels/raycast.cl", std::ios::app)
        << "\n#error broken on purpose\n";
    const std::string out = dir.file("out.exr");
    const test::CommandResult r = test::runVdbmarch(
        "render --scene sphere --res 24x16 -q --no-program-cache -o " + quote(out),
        "VDBMARCH_TUNED_PATHS= MC_KERNEL_DIR=" + quote(tree));
    EXPECT_EQ(r.exitCode, 3) << r.output;
    EXPECT_NE(r.output.find("OpenCL program build failed"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("broken on purpose"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
}
