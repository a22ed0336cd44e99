// The program binary cache on the device: a second cache over the same folder loads what the
// first built, a damaged or foreign entry is rebuilt and replaced, and the images are the same
// bit for bit whichever way the program came.
#include "device/program.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {
render::RenderSettings smallSettings() {
    render::RenderSettings s;
    s.camera.width = 40;
    s.camera.height = 28;
    s.brickSize = test::kSeveralBricks;
    return s;
}

struct Frame {
    io::Image image;
    render::RenderStats stats;
};

// PoCL caches programs itself (device::driverCachesPrograms): the cache is forced on unless
// `force` is false.
Frame renderWith(const std::string& folder, bool force = true) {
    static const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(48, 3);
    device::ProgramCache programs(*test::openclContext(), folder, force);
    Frame f;
    f.image =
        render::renderFrame(*grid, smallSettings(), *test::openclContext(), programs, f.stats);
    return f;
}

std::vector<fs::path> entries(const std::string& folder) {
    std::vector<fs::path> out;
    if (fs::exists(folder)) {
        for (const auto& e : fs::directory_iterator(folder))
            out.push_back(e.path());
    }
    return out;
}

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeAll(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << text;
}

// The part of a stored entry that names the program (its format line, then the identity's
// length and the identity: platform, device, driver, options, source), without the binary.
std::string entryIdentity(const std::string& entry) {
    const std::size_t line = entry.find('\n');
    const std::size_t sizeEnd = line == std::string::npos ? line : entry.find('\n', line + 1);
    if (sizeEnd == std::string::npos)
        return {};
    const std::size_t size = std::stoul(entry.substr(line + 1, sizeEnd - line - 1));
    return entry.substr(0, std::min(entry.size(), sizeEnd + 1 + size));
}

// The entry `was` (damaged or foreign) has been replaced by one of the same program as `good`.
// Not the same bytes: a driver's compiler need not give the same binary twice (Intel's CPU
// runtime does not), so the test checks the identity here and, by loading it, the binary.
void expectReplaced(const fs::path& entry,
                    const std::string& was,
                    const std::string& good,
                    const std::string& what) {
    const std::string now = readAll(entry);
    EXPECT_NE(now, was) << what << ": the entry was not replaced";
    EXPECT_FALSE(entryIdentity(good).empty()) << what;
    EXPECT_EQ(entryIdentity(now), entryIdentity(good))
        << what << ": the entry was not replaced by one of this program";
    EXPECT_GT(now.size(), entryIdentity(now).size()) << what << ": no binary";
}

void expectSame(const io::Image& a, const io::Image& b, const std::string& what) {
    ASSERT_EQ(a.rgba.size(), b.rgba.size()) << what;
    EXPECT_TRUE(a.rgba == b.rgba) << what << ": " << test::describe(test::compareImages(a, b));
    EXPECT_TRUE(a.depth == b.depth) << what;
}
}  // namespace

TEST(ProgramCacheDevice, PoclKeepsItsOwnCache) {
    MC_REQUIRE_OPENCL();
    const device::DeviceInfo& info = test::openclContext()->info();
    test::TempDir dir;
    const Frame f = renderWith(dir.file("programs"), false);
    if (device::driverCachesPrograms(info)) {
        EXPECT_EQ(f.stats.programCache, "driver");
        EXPECT_TRUE(entries(dir.file("programs")).empty());
    } else {
        EXPECT_EQ(f.stats.programCache, "miss");
        EXPECT_EQ(entries(dir.file("programs")).size(), 1u);
    }
    EXPECT_EQ(device::driverCachesPrograms(info),
              info.platform.find("Portable Computing Language") != std::string::npos);
}

TEST(ProgramCacheDevice, SecondRunLoadsTheBinaryAndRendersTheSameImage) {
    MC_REQUIRE_OPENCL();
    test::TempDir dir;
    const std::string folder = dir.file("programs");
    const Frame off = renderWith("");
    EXPECT_EQ(off.stats.programCache, "off");
    EXPECT_TRUE(entries(folder).empty());

    const Frame miss = renderWith(folder);
    EXPECT_EQ(miss.stats.programCache, "miss");
    const std::vector<fs::path> stored = entries(folder);
    ASSERT_EQ(stored.size(), 1u);
    EXPECT_EQ(stored[0].extension(), ".clbin");

    const Frame hit = renderWith(folder);
    EXPECT_EQ(hit.stats.programCache, "hit");
    EXPECT_EQ(entries(folder).size(), 1u);
    expectSame(off.image, miss.image, "built without a cache against built and stored");
    expectSame(off.image, hit.image, "built from source against loaded from the cache");
}

TEST(ProgramCacheDevice, DamagedEntryIsRebuiltAndReplaced) {
    MC_REQUIRE_OPENCL();
    test::TempDir dir;
    const std::string folder = dir.file("programs");
    const Frame first = renderWith(folder);
    ASSERT_EQ(entries(folder).size(), 1u);
    const fs::path entry = entries(folder)[0];
    const std::string good = readAll(entry);

    // A flipped byte in the middle of the binary.
    std::string damaged = good;
    damaged[damaged.size() / 2 + damaged.size() / 4] ^= 0x40;
    writeAll(entry, damaged);
    const Frame rebuilt = renderWith(folder);
    EXPECT_EQ(rebuilt.stats.programCache, "miss");
    expectSame(first.image, rebuilt.image, "after a damaged entry");
    expectReplaced(entry, damaged, good, "a damaged entry");
    const Frame reloaded = renderWith(folder);
    EXPECT_EQ(reloaded.stats.programCache, "hit");
    expectSame(first.image, reloaded.image, "loaded from the replaced entry");

    // Cut short, as by a crash in a writer that did not write atomically.
    const std::string cut = good.substr(0, good.size() / 3);
    writeAll(entry, cut);
    EXPECT_EQ(renderWith(folder).stats.programCache, "miss");
    expectReplaced(entry, cut, good, "an entry cut short");

    // Garbage of the right size.
    writeAll(entry, std::string(good.size(), '\x7f'));
    const Frame garbage = renderWith(folder);
    EXPECT_EQ(garbage.stats.programCache, "miss");
    expectSame(first.image, garbage.image, "after a garbage entry");
    EXPECT_EQ(renderWith(folder).stats.programCache, "hit");
}

TEST(ProgramCacheDevice, ForeignEntryUnderTheSameNameIsIgnored) {
    MC_REQUIRE_OPENCL();
    test::TempDir dir;
    const std::string folder = dir.file("programs");
    const Frame first = renderWith(folder);
    ASSERT_EQ(entries(folder).size(), 1u);
    const fs::path entry = entries(folder)[0];
    const std::string good = readAll(entry);
    // A well-formed entry of another program (as a hash collision, or a file copied from
    // another machine, would be): its binary must not be used.
    device::DeviceInfo other = test::openclContext()->info();
    other.driverVersion += " (another build)";
    writeAll(entry, device::encodeProgramEntry(
                        device::programIdentity(other, "-D OTHER=1", "kernel void k() {}"),
                        "not a program binary"));
    const std::string foreign = readAll(entry);
    const Frame rebuilt = renderWith(folder);
    EXPECT_EQ(rebuilt.stats.programCache, "miss");
    expectSame(first.image, rebuilt.image, "after a foreign entry");
    expectReplaced(entry, foreign, good, "a foreign entry");
}

TEST(ProgramCacheDevice, UnwritableFolderStillRenders) {
    MC_REQUIRE_OPENCL();
    test::TempDir dir;
    // A file where the folder should be: nothing can be stored, the render goes on.
    writeAll(dir.file("programs"), "a file, not a folder");
    const Frame f = renderWith(dir.file("programs"));
    EXPECT_EQ(f.stats.programCache, "miss");
    expectSame(renderWith("").image, f.image, "with an unwritable cache");
    EXPECT_EQ(readAll(dir.file("programs")), "a file, not a folder");
}
