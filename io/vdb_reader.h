// Opening .vdb files: listing grids, choosing one, reading it as a FloatGrid.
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

/// One entry of a file's grid descriptor table, in file order.
struct GridDescriptorInfo {
    std::string name;      ///< as readFloatGrid accepts it ("name", or "name[N]" for duplicates)
    std::string treeType;  ///< e.g. "Tree_float_5_4_3" (without the half-float suffix)
    bool savedAsHalf = false;
    std::int64_t gridPos = 0;   ///< byte offset of the grid's metadata
    std::int64_t blockPos = 0;  ///< byte offset of the grid's tree
    std::int64_t endPos = 0;    ///< byte offset one past the grid's data
    bool isInstance = false;    ///< shares the tree of an earlier grid (stores none itself)
    /// Where the pre-check's walk of the tree started and ended: the topology (after the
    /// metadata and transform, ending at most at blockPos) and the leaf buffers (at most
    /// endPos); 0 where the walk did not get there (tree types it does not know; buffers of
    /// bool and mask leaves).
    std::int64_t topologyStart = 0;
    std::int64_t topologyEnd = 0;
    std::int64_t buffersEnd = 0;
};

/// What the structural pre-check learnt about a file without letting OpenVDB parse it.
struct VdbFileLayout {
    std::uint64_t fileBytes = 0;
    std::uint32_t formatVersion = 0;
    /// False for files written as a stream (no offsets); `grids` is then empty.
    bool hasGridOffsets = true;
    std::vector<GridDescriptorInfo> grids;
    /// For files written as a stream: the grids the walk got through, with the offsets where
    /// it found their data (the file's own offsets are zero). The walk stops at a grid whose
    /// end it cannot find (tree types it does not know, bool and mask leaves).
    std::vector<GridDescriptorInfo> streamedGrids;
};

/// Cheap structural check done before OpenVDB parses a file: the path is a readable regular
/// file, it starts with OpenVDB's magic number, and its header, metadata and grid descriptor
/// table are complete, with every grid's data inside the file (this is what catches a
/// truncated file, which OpenVDB itself may read without an error). For trees of the standard
/// value types it then walks each grid's metadata, transform, topology and leaf buffers the
/// way OpenVDB reads them, bounding every count and block size by the bytes left in the grid
/// (OpenVDB trusts them and may loop for minutes or allocate exabytes). Throws InputError.
VdbFileLayout precheckVdbFile(const std::string& path);

}  // namespace vdbmarch::io
