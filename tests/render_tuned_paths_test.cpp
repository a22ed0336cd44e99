// The store of measured kernel paths (render/tuned_paths.h): what is stored is found again for
// the same device and program only, entries of other keys survive a store, and a corrupt file
// is an error naming the file and line that leaves the file as it was.
#include "base/errors.h"
#include "render/tuned_paths.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

device::DeviceInfo someDevice(const std::string& name) {
    device::DeviceInfo info;
    info.platform = "Some Platform";
    info.name = name;
    info.version = "OpenCL 3.0 v1";
    return info;
}

filters::FilterConfig config(filters::FilterKind kind) {
    return filters::configureFilters(kind, filters::Shading::Auto, false, 2);
}

TEST(TunedPaths, StoredPathIsFoundForItsDeviceAndProgramOnly) {
    test::TempDir dir;
    const std::string file = dir.file("cache/vdbmarch/tuned-paths.tsv");  // folder made
    const render::TunedPathKey cpuCubic =
        render::tunedPathKey(someDevice("cpu"), config(filters::FilterKind::CatmullRom));
    const render::TunedPathKey cpuLinear =
        render::tunedPathKey(someDevice("cpu"), config(filters::FilterKind::Trilinear));
    const render::TunedPathKey gpuCubic =
        render::tunedPathKey(someDevice("gpu"), config(filters::FilterKind::CatmullRom));

    EXPECT_FALSE(render::lookupTunedPath(file, cpuCubic));  // no file yet
    EXPECT_NO_THROW(render::checkTunedPaths(file));
    render::storeTunedPath(file, cpuCubic, device::Path::March, "note\twith a tab\n");
    render::storeTunedPath(file, gpuCubic, device::Path::Lockstep, "");
    EXPECT_EQ(render::lookupTunedPath(file, cpuCubic), device::Path::March);
    EXPECT_EQ(render::lookupTunedPath(file, gpuCubic), device::Path::Lockstep);
    EXPECT_FALSE(render::lookupTunedPath(file, cpuLinear));
    render::TunedPathKey otherDriver = cpuCubic;
    otherDriver.version = "OpenCL 3.0 v2";
    EXPECT_FALSE(render::lookupTunedPath(file, otherDriver));

    // A new measurement replaces the old one and keeps the other entries.
    render::storeTunedPath(file, cpuCubic, device::Path::Direct, "again");
    EXPECT_EQ(render::lookupTunedPath(file, cpuCubic), device::Path::Direct);
    EXPECT_EQ(render::lookupTunedPath(file, gpuCubic), device::Path::Lockstep);
    const std::string text = readText(file);
    int entries = 0;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
        entries += !line.empty() && line[0] != '#';
    EXPECT_EQ(entries, 2) << text;
    EXPECT_EQ(text.find("with a tab"), std::string::npos) << text;  // the note's tab replaced
}

TEST(TunedPaths, CorruptFileNamesFileAndLineAndIsLeftAsItWas) {
    test::TempDir dir;
    const render::TunedPathKey key =
        render::tunedPathKey(someDevice("cpu"), config(filters::FilterKind::BSpline));
    const std::string badPath = dir.file("bad-path.tsv"), badFields = dir.file("bad-fields.tsv");
    std::ofstream(badPath) << "# comment\n\nsideways\ta\tb\tc\td\te\n";
    std::ofstream(badFields) << "march\tonly three\tfields\n";
    for (const std::string& file : {badPath, badFields}) {
        const std::string before = readText(file);
        try {
            render::lookupTunedPath(file, key);
            ADD_FAILURE() << "no error for " << file;
        } catch (const InputError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(file + "' line "), std::string::npos) << what;
        }
        EXPECT_THROW(render::checkTunedPaths(file), InputError);
        EXPECT_THROW(render::storeTunedPath(file, key, device::Path::March, ""), InputError);
        EXPECT_EQ(readText(file), before);
    }
    // A folder where the file should be: it cannot be read, and nothing is written over it.
    fs::create_directories(dir.file("folder.tsv"));
    EXPECT_THROW(render::storeTunedPath(dir.file("folder.tsv"), key, device::Path::March, ""),
                 InputError);
    EXPECT_TRUE(fs::is_directory(dir.file("folder.tsv")));
}

}  // namespace
