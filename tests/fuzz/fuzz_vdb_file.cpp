// libFuzzer target: the file-reading path. The input bytes are written to a temporary .vdb
// file, then go through the structural pre-check and, when it passes, OpenVDB's reader as the
// renderer uses it (listing grids, reading the first float grid, its value range and bricks).
// A clean InputError is the expected outcome for most inputs; anything else (a crash, a
// sanitizer report, a hang, another exception type) is a finding.
#include "base/errors.h"
#include "brick/brick.h"
#include "io/vdb_precheck.h"
#include "io/vdb_reader.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {
/// Largest grid (active voxels) the target covers with bricks.
constexpr openvdb::Index64 kMaxBrickedVoxels = openvdb::Index64{1} << 22;

std::string tempPath() {
    static const std::string path = (std::filesystem::temp_directory_path() /
                                     ("vdbmarch_fuzz_" + std::to_string(::getpid()) + ".vdb"))
                                        .string();
    return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    vdbmarch::io::initialize();
    const std::string path = tempPath();
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        vdbmarch::io::precheckVdbFile(path);
        vdbmarch::io::listGrids(path);
        openvdb::FloatGrid::Ptr grid = vdbmarch::io::readFloatGrid(path, "");
        // A flip can turn a small grid into a valid huge one (an active tile of 2^36 voxels);
        // bricking it takes as long as bricking any grid that size, which is no reading
        // defect (docs/STABILITY.md, open findings). Such grids are not bricked.
        if (grid->activeVoxelCount() <= kMaxBrickedVoxels) {
            // What rendering does next with the grid: cover it with bricks, extract a few.
            const vdbmarch::brick::BrickLayout layout{8, 1, 2};
            const vdbmarch::brick::BrickSet set =
                vdbmarch::brick::coverActiveTopology(*grid, layout);
            std::vector<float> voxels(layout.voxels());
            for (std::size_t i = 0; i < set.keys.size() && i < 4; ++i)
                vdbmarch::brick::extractBrick(*grid, layout, set.keys[i], voxels.data());
        }
    } catch (const vdbmarch::InputError&) {
        // the expected rejection of a bad file
    }
    std::remove(path.c_str());
    return 0;
}
