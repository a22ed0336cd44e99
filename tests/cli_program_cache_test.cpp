// vdbmarch render and its program cache: stored under $XDG_CACHE_HOME/vdbmarch/programs, the
// statistics say hit or miss, --no-program-cache neither reads nor writes it.
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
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

// $VDBMARCH_EXTRA_BUILD_OPTIONS joins every build's options (a driver's own, as
// scripts/gpu_bench.sh passes NVIDIA's -cl-nv-verbose), and $VDBMARCH_BUILD_LOG receives each
// build's options and log: an option the driver rejects fails the render with its message, and
// a log that cannot be written fails it too, before any image.
TEST(CliProgramCache, ExtraBuildOptionsAndTheBuildLogFromTheEnvironment) {
    test::TempDir dir;
    const std::string log = dir.file("build.log");
    const std::string render =
        "render --scene sphere --res 24x16 -q --no-program-cache -o " + quote(dir.file("a.exr"));
    const test::CommandResult ok =
        test::runVdbmarch(render, "VDBMARCH_TUNED_PATHS= VDBMARCH_BUILD_LOG=" + quote(log) +
                                      " VDBMARCH_EXTRA_BUILD_OPTIONS='-D MC_UNUSED_EXTRA=1'");
    ASSERT_EQ(test::deviceFailure(ok), "");
    EXPECT_EQ(ok.exitCode, 0) << ok.output;
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.rfind("options: ", 0), 0u) << text;
    EXPECT_NE(text.find("-cl-std=CL1.2 -D MC_UNUSED_EXTRA=1"), std::string::npos) << text;

    const std::string rejected = dir.file("b.exr");
    const test::CommandResult bad = test::runVdbmarch(
        "render --scene sphere --res 24x16 -q --no-program-cache -o " + quote(rejected),
        "VDBMARCH_TUNED_PATHS= VDBMARCH_EXTRA_BUILD_OPTIONS=-cl-no-such-option");
    EXPECT_EQ(bad.exitCode, 3) << bad.output;
    EXPECT_NE(bad.output.find("-cl-no-such-option"), std::string::npos) << bad.output;
    EXPECT_FALSE(fs::exists(rejected));

    const std::string unlogged = dir.file("c.exr");
    const test::CommandResult noLog = test::runVdbmarch(
        "render --scene sphere --res 24x16 -q --no-program-cache -o " + quote(unlogged),
        "VDBMARCH_TUNED_PATHS= VDBMARCH_BUILD_LOG=" + quote(dir.file("missing/build.log")));
    EXPECT_NE(noLog.exitCode, 0) << noLog.output;
    EXPECT_NE(noLog.output.find("cannot append the build log"), std::string::npos) << noLog.output;
    EXPECT_FALSE(fs::exists(unlogged));
}
