#include "io/grid_source.h"

#include "io/vdb_reader.h"

#include <atomic>

namespace vdbmarch::io {

namespace {
std::uint64_t nextIdentity() {
    static std::atomic<std::uint64_t> next{1};
    return next++;
}
}  // namespace

GridSource::GridSource(openvdb::FloatGrid::ConstPtr grid) : mGrid(std::move(grid)) {
    mBaseBytes = mGrid->memUsage();
    mIdentity = nextIdentity();
}

GridSource GridSource::borrow(const openvdb::FloatGrid& grid) {
    return GridSource(openvdb::FloatGrid::ConstPtr(&grid, [](const openvdb::FloatGrid*) {}));
}

GridSource GridSource::openDelayed(const std::string& path, const std::string& gridName) {
    GridSource s;
    s.mPath = path;
    s.mGridName = gridName;
    s.mGrid = readFloatGrid(path, gridName, true);
    s.mBaseBytes = s.mGrid->memUsage();
    s.mIdentity = nextIdentity();
    return s;
}

std::uint64_t GridSource::memoryBytes() const {
    return mGrid->memUsage();
}

void GridSource::releaseVoxels() {
    if (!delayed())
        return;
    mGrid.reset();  // first free what was loaded, then read the topology again
    mGrid = readFloatGrid(mPath, mGridName, true);
}

}  // namespace vdbmarch::io
