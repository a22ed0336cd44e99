// Bricking: covering a grid's active topology with dense blocks of B^3 voxels plus a halo, and
// extracting their voxels. Host-only (OpenVDB + oneTBB), no OpenCL.
//
// Bricks sit on a lattice in index space: brick key K has the core [O + K*B, O + K*B + B) along
// each axis (half-open), for the lattice origin O. A sample belongs to the brick whose core
// contains it; the halo of `lo` voxels before and `hi` after the core makes every filter tap of
// a core sample readable inside the brick, so a kernel never reads a neighbour. The renderer
// anchors the lattice at the grid's sampled region (anchoredLayout), so that a grid starting
// at a lattice plane does not get a layer of bricks owning only the few planes in front of it.
#pragma once

#include <openvdb/openvdb.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace vdbmarch::brick {

/// The brick edge a render uses unless told otherwise. Against 32, bricks of 64 mean fewer
/// work-groups, each marching more planes with one ring, and less halo; on the CPU device they
/// made the whole process faster in 20 of 24 frames and at most 2 % slower in the others
/// (docs/BENCHMARKS.md, "Bricks of 64 by default").
inline constexpr int kDefaultBrickSize = 64;

struct BrickLayout {
    int size = kDefaultBrickSize;  ///< core edge B in voxels (a multiple of 8)
    int lo = 0;                    ///< halo before the core (filter taps before the sample's cell)
    int hi = 1;  ///< halo after the core (filter taps after the cell's base voxel)
    openvdb::Coord origin{0, 0, 0};  ///< lattice origin O: key 0's core starts here

    /// Edge of the dense block, halo included.
    int dim() const { return size + lo + hi; }
    std::size_t voxels() const {
        const auto d = static_cast<std::size_t>(dim());
        return d * d * d;
    }
    /// First voxel of the core of brick `key`.
    openvdb::Coord coreOrigin(const openvdb::Coord& key) const {
        return origin + openvdb::Coord(key.x() * size, key.y() * size, key.z() * size);
    }
    /// Index-space box of the core of brick `key`.
    openvdb::CoordBBox coreBox(const openvdb::Coord& key) const {
        const openvdb::Coord lo3 = coreOrigin(key);
        return openvdb::CoordBBox(lo3, lo3 + openvdb::Coord(size - 1));
    }
    /// Index-space box of the dense block (core and halo) of brick `key`.
    openvdb::CoordBBox paddedBox(const openvdb::Coord& key) const {
        const openvdb::Coord lo3 = coreOrigin(key);
        return openvdb::CoordBBox(lo3 - openvdb::Coord(lo), lo3 + openvdb::Coord(size - 1 + hi));
    }
};

/// The lattice keys of the bricks that can hold a sample with a non-background tap.
struct BrickSet {
    BrickLayout layout;
    std::vector<openvdb::Coord> keys;  ///< sorted, unique
    openvdb::CoordBBox keyBounds;      ///< bounding box of the keys (empty when no bricks)
    /// The sampled region: the cells (integer lower corners, inclusive) whose samples can have a
    /// tap on the active voxel bounding box [min, max], i.e. [min - hi, max + lo]. Samples
    /// elsewhere read only the background and are not taken (the same region as the C++
    /// reference renderer's), so what is sampled does not depend on the brick size.
    openvdb::CoordBBox sampledCells;

    /// The cells of brick `key`'s core that lie in the sampled region: the samples it owns
    /// (empty when it owns none).
    openvdb::CoordBBox ownedCells(const openvdb::Coord& key) const {
        openvdb::CoordBBox box = layout.coreBox(key);
        box.intersect(sampledCells);
        return box;
    }
};

/// The sampled region (BrickSet::sampledCells) of a grid for a filter whose taps of a sample in
/// cell c are c - lo .. c + hi; empty when the grid has no active voxels.
openvdb::CoordBBox sampledRegion(const openvdb::FloatGrid& grid, int lo, int hi);

/// The layout of B^3 bricks with halo lo/hi for a grid: its lattice starts at the sampled
/// region's first cell, rounded down to a multiple of 8 (so blocks start on leaf boundaries up
/// to the halo), and at 0 for a grid without active voxels. The first brick along each axis
/// then owns at least B - 7 planes of the region.
BrickLayout anchoredLayout(const openvdb::FloatGrid& grid, int size, int lo, int hi);

/// The key of the brick whose core holds cell c.
openvdb::Coord keyOfCell(const BrickLayout& layout, const openvdb::Coord& c);

/// Throws InputError unless B is a positive multiple of 8 no larger than 512 and the halo fits.
void validateLayout(const BrickLayout& layout);

/// Every brick whose dense block (core + halo) overlaps a leaf node or an active tile and whose
/// core holds part of the sampled region: the bricks one of whose core samples can have a tap
/// on the active topology. Bricks over empty space are never produced.
BrickSet coverActiveTopology(const openvdb::FloatGrid& grid, const BrickLayout& layout);

/// Edge of the cells a brick's core is divided into for its cell ranges (BrickRange): a leaf.
inline constexpr int kRangeCell = 8;

/// The range of each 8^3 cell of a brick's core (x fastest, B / 8 a side) over the voxels its
/// samples' taps read: the cell grown by the halo. A brick whose transfer function makes some
/// cells transparent need not sample them (ownedCellsWhere).
struct CellRanges {
    std::vector<float> min, max;
};

/// Value range of one extracted brick (core and halo), after the voxel policy.
struct BrickRange {
    float min = 0.0f;
    float max = 0.0f;
    /// The grid had a NaN or infinite voxel here (replaced by the voxel policy; min/max hold
    /// the replacements).
    bool nonFinite = false;
    CellRanges cells;
    /// Every voxel of the block holds `min` (== `max`): the block was not extracted, and its
    /// pool slot is one shared by the bricks of that value (constantBlock). No cell ranges.
    bool constant = false;
};

/// A block whose voxels all hold one value: the value after the voxel policy, and whether the
/// grid's was NaN or infinite.
struct ConstantBlock {
    float value = 0.0f;
    bool nonFinite = false;
};

/// The one value of every voxel of brick `key`'s dense block (core and halo), when its voxels
/// are one bit pattern in the grid (inside a tile, or over leaves holding that value there);
/// nothing otherwise. Reads the tree's nodes, not a dense copy: a block inside a tile costs a
/// few lookups, one over leaves stops at the first voxel that differs. With `leaves` false a
/// block touching a leaf is not examined (a delayed-loading grid would read it from the file).
std::optional<ConstantBlock> constantBlock(const openvdb::FloatGrid& grid,
                                           const BrickLayout& layout,
                                           const openvdb::Coord& key,
                                           bool leaves = true);

/// constantBlock of bricks keys[indices[i]], in parallel (oneTBB).
std::vector<std::optional<ConstantBlock>> constantBlocks(const openvdb::FloatGrid& grid,
                                                         const BrickSet& set,
                                                         const std::vector<std::uint32_t>& indices,
                                                         bool leaves = true);

/// The range of a constant block (BrickRange::constant), as extractBrick would give it.
BrickRange constantRange(const ConstantBlock& block);

/// Copies the dense block of brick `key` into dst (layout.voxels() floats, x fastest, then y,
/// then z, starting at paddedBox(key).min()), maps every value through the voxel policy
/// (filters/voxel_policy.h: NaN, infinities, huge values, denormals), and returns its range and
/// its cells' ranges.
BrickRange extractBrick(const openvdb::FloatGrid& grid,
                        const BrickLayout& layout,
                        const openvdb::Coord& key,
                        float* dst);

/// The cells brick `key` owns (BrickSet::ownedCells) within the bounding box of its 8^3 cells
/// whose range (CellRanges) `mayContribute(min, max)` accepts: the samples of the others read
/// only values that `mayContribute` rejects. Empty when it accepts none; all the owned cells
/// when `cells` is empty.
template <typename Accept>
openvdb::CoordBBox ownedCellsWhere(const BrickSet& set,
                                   const openvdb::Coord& key,
                                   const CellRanges& cells,
                                   Accept&& mayContribute) {
    const openvdb::CoordBBox owned = set.ownedCells(key);
    const int n = set.layout.size / kRangeCell;
    if (cells.min.size() != static_cast<std::size_t>(n) * n * n || owned.empty())
        return owned;
    const openvdb::Coord core = set.layout.coreOrigin(key);
    openvdb::CoordBBox keep;  // empty
    for (int cz = 0, i = 0; cz < n; ++cz) {
        for (int cy = 0; cy < n; ++cy) {
            for (int cx = 0; cx < n; ++cx, ++i) {
                if (mayContribute(cells.min[i], cells.max[i])) {
                    const openvdb::Coord c =
                        core + openvdb::Coord(cx * kRangeCell, cy * kRangeCell, cz * kRangeCell);
                    keep.expand(openvdb::CoordBBox(c, c + openvdb::Coord(kRangeCell - 1)));
                }
            }
        }
    }
    keep.intersect(owned);
    return keep;
}

/// Extracts bricks keys[indices[i]] into dst + i * layout.voxels() in parallel (oneTBB).
std::vector<BrickRange> extractBricks(const openvdb::FloatGrid& grid,
                                      const BrickSet& set,
                                      const std::vector<std::uint32_t>& indices,
                                      float* dst);

}  // namespace vdbmarch::brick
