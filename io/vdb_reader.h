// Opening .vdb files: listing grids, choosing one, reading it as a FloatGrid. Every file is
// pre-checked first (io/vdb_precheck.h).
// Included by render/ and cli/; holds no OpenCL.
#pragma once

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch::io {

/// What a file says about one grid, read from its metadata and (for counts) its tree.
struct GridSummary {
    std::string name;
    std::string valueType;         ///< OpenVDB's type name, e.g. "float", "vec3s"
    std::string gridClass;         ///< "fog volume", "level set", "unknown", ...
    openvdb::CoordBBox indexBBox;  ///< active voxel bounding box in index space (may be empty)
    openvdb::BBoxd worldBBox;      ///< world box of those voxels (centres grown by half a voxel)
    openvdb::Vec3d voxelSize;      ///< world units per voxel along x, y, z
    bool uniformVoxels = true;     ///< voxels are cubes
    std::uint64_t activeVoxels = 0;
    std::uint64_t activeTiles = 0;
    std::uint64_t leafNodes = 0;
    std::uint64_t memoryBytes = 0;  ///< in-memory size of the tree as OpenVDB reports it
};

/// Makes sure OpenVDB is initialised (idempotent, thread-safe).
void initialize();

/// Lists the grids of a file. Throws InputError (missing file, not a VDB, corrupt or
/// truncated file) with a short message that names the path.
std::vector<GridSummary> listGrids(const std::string& path);

/// Reads one scalar float grid. With an empty `gridName` takes the first grid of value type
/// float. Throws InputError when the name is unknown (the message lists the file's grids), when
/// the grid is not a float grid (message names its type), or when the file has no float grid.
/// With `delayedLoading` only the topology is read now; leaf voxels are read from the mapped
/// file when first touched (the file must not change while the grid lives).
openvdb::FloatGrid::Ptr readFloatGrid(const std::string& path,
                                      const std::string& gridName,
                                      bool delayedLoading = false);

}  // namespace vdbmarch::io
