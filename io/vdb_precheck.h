// The structural pre-check of a .vdb file, done before OpenVDB parses it (io/vdb_reader.h
// runs it on every file it opens). Holds no OpenVDB types, so the fuzzer and the tests can
// call it alone.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch::io {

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

/// Throws the InputError that the pre-check and the reader give for a file they cannot read:
/// "'PATH' is not a readable VDB file: REASON".
[[noreturn]] void throwUnreadableVdb(const std::string& path, const std::string& reason);

}  // namespace vdbmarch::io
