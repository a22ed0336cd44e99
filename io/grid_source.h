// The grid a render reads: in memory, or opened from a file with delayed loading so that leaf
// voxels are read only when a brick needs them and can be dropped again. This is what bounds
// host memory (--host-memory) for files larger than the budget.
#pragma once

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>

namespace vdbmarch::io {

class GridSource {
  public:
    /// A grid already in memory (releaseVoxels does nothing).
    explicit GridSource(openvdb::FloatGrid::ConstPtr grid);
    /// A grid the caller keeps alive (and unchanged) for the life of the source.
    static GridSource borrow(const openvdb::FloatGrid& grid);
    /// Grid `gridName` of a file (empty: the first float grid) with delayed loading: the
    /// topology is read now, voxels when touched. Throws InputError as readFloatGrid does.
    static GridSource openDelayed(const std::string& path, const std::string& gridName);

    const openvdb::FloatGrid& grid() const { return *mGrid; }
    bool delayed() const { return !mPath.empty(); }
    /// Bytes the grid holds in memory now, as OpenVDB counts them (loaded leaf voxels
    /// included). Walks the tree: call it between batches, not per brick.
    std::uint64_t memoryBytes() const;
    /// Bytes of the grid with no voxels loaded (delayed) or of the whole grid (in memory).
    std::uint64_t baseBytes() const { return mBaseBytes; }
    /// Delayed: drops every loaded voxel by reading the topology again. The grid reference
    /// changes; the content does not.
    void releaseVoxels();
    /// Stays the same for the life of the source, across releaseVoxels: what a renderer keys
    /// its resident bricks by.
    std::uint64_t identity() const { return mIdentity; }

  private:
    GridSource() = default;
    openvdb::FloatGrid::ConstPtr mGrid;
    std::string mPath, mGridName;
    std::uint64_t mBaseBytes = 0;
    std::uint64_t mIdentity = 0;
};

}  // namespace vdbmarch::io
