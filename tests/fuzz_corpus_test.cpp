// The committed fuzz corpus (tests/fuzz/corpus) replayed through the libFuzzer targets' own entry
// points, without clang or libFuzzer: tests/CMakeLists.txt compiles each target's source with
// its LLVMFuzzerTestOneInput renamed, so both link here. An input passes when the entry point
// returns 0 without throwing (a crash or a sanitizer report, under scripts/sanitize.sh, ends
// the test). Every file of the corpus is replayed, and the valid seeds are read back directly
// to show the replay reaches the reader and not only its rejections.
#include "base/errors.h"
#include "io/vdb_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int mcFuzzVdbFileOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int mcFuzzOptionsOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

namespace {

using EntryPoint = int (*)(const std::uint8_t*, std::size_t);

std::string corpusDir(const std::string& name) {
    return std::string(MC_SOURCE_DIR) + "/tests/fuzz/corpus/" + name;
}

std::vector<fs::path> corpusFiles(const std::string& name) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(corpusDir(name)))
        if (entry.is_regular_file())
            files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

std::string readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Replays every file of corpus/<name>; returns how many were replayed.
std::size_t replay(const std::string& name, EntryPoint entry) {
    std::size_t replayed = 0;
    for (const fs::path& file : corpusFiles(name)) {
        const std::string bytes = readBytes(file);
        SCOPED_TRACE(file.string());
        EXPECT_EQ(fs::file_size(file), bytes.size());
        try {
            EXPECT_EQ(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
        } catch (const std::exception& e) {
            ADD_FAILURE() << "the entry point let an exception out: " << e.what();
        } catch (...) {
            ADD_FAILURE() << "the entry point let a non-standard exception out";
        }
        ++replayed;
    }
    return replayed;
}

TEST(FuzzCorpus, VdbFileSeedsReplayThroughTheEntryPoint) {
    const std::size_t n = replay("vdb_file", mcFuzzVdbFileOneInput);
    EXPECT_GE(n, 7u) << "the committed corpus of fuzz_vdb_file has 7 files";
    // The empty input and a truncated header, which no seed is.
    EXPECT_EQ(mcFuzzVdbFileOneInput(nullptr, 0), 0);
    const std::string head = readBytes(corpusDir("vdb_file") + "/float_zip.vdb").substr(0, 40);
    EXPECT_EQ(
        mcFuzzVdbFileOneInput(reinterpret_cast<const std::uint8_t*>(head.data()), head.size()), 0);
}

TEST(FuzzCorpus, VdbFileSeedsAreWhatTheirNamesSay) {
    // The float seeds read as float grids with active voxels; the others are the reader's
    // clean rejections (no grid, no float grid): the replay above covers both outcomes.
    vdbmarch::io::initialize();
    int floats = 0;
    for (const fs::path& file : corpusFiles("vdb_file")) {
        const std::string name = file.filename().string();
        SCOPED_TRACE(name);
        if (name.rfind("float_", 0) == 0 || name == "two_grids.vdb") {
            const openvdb::FloatGrid::Ptr grid = vdbmarch::io::readFloatGrid(file.string(), "");
            ASSERT_TRUE(grid);
            EXPECT_GT(grid->activeVoxelCount(), 0u);
            ++floats;
        } else {
            EXPECT_THROW(vdbmarch::io::readFloatGrid(file.string(), ""), vdbmarch::InputError);
        }
    }
    EXPECT_EQ(floats, 5);
}

TEST(FuzzCorpus, OptionSeedsReplayThroughTheEntryPoint) {
    const std::size_t n = replay("options", mcFuzzOptionsOneInput);
    EXPECT_GE(n, 11u) << "the committed corpus of fuzz_options has 11 files";
    EXPECT_EQ(mcFuzzOptionsOneInput(nullptr, 0), 0);
}

}  // namespace
