// Bricks: coverage of the active topology and voxel-exact extraction, halo included.
#include "brick/brick.h"

#include "io/vdb_reader.h"
#include "tests/support/grids.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <random>
#include <set>

using vdbmarch::brick::BrickLayout;

namespace {

// A grid with leaves at negative and positive coordinates, an active tile, inactive non-zero
// voxels and a non-zero background.
openvdb::FloatGrid::Ptr mixedGrid() {
    vdbmarch::io::initialize();
    openvdb::FloatGrid::Ptr g = vdbmarch::test::makeGrid<openvdb::FloatGrid>(0.25f);
    auto acc = g->getAccessor();
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> c(-70, 60);
    std::uniform_real_distribution<float> v(-1.0f, 3.0f);
    for (int n = 0; n < 3000; ++n)
        acc.setValue(openvdb::Coord(c(rng), c(rng), c(rng)), v(rng));
    for (int n = 0; n < 200; ++n)
        acc.setValueOff(openvdb::Coord(c(rng), c(rng), c(rng)), v(rng));
    // An active tile of a level-1 internal node (128^3), constant 1.5.
    g->tree().addTile(1, openvdb::Coord(256, 0, -128), 1.5f, true);
    return g;
}

TEST(Bricks, EveryVoxelEqualsTheGrid) {
    const openvdb::FloatGrid::Ptr g = mixedGrid();
    for (const BrickLayout layout : {BrickLayout{8, 0, 1}, BrickLayout{16, 1, 2},
                                     BrickLayout{24, 2, 3}, BrickLayout{64, 1, 2}}) {
        const auto set = vdbmarch::brick::coverActiveTopology(*g, layout);
        ASSERT_FALSE(set.keys.empty());
        std::vector<float> data(layout.voxels());
        auto acc = g->getConstAccessor();
        // Every brick of small sizes; a sample of the many bricks of the 128^3 tile otherwise.
        const std::size_t stride = std::max<std::size_t>(1, set.keys.size() / 300);
        for (std::size_t b = 0; b < set.keys.size(); b += stride) {
            const auto range = vdbmarch::brick::extractBrick(*g, layout, set.keys[b], data.data());
            const openvdb::CoordBBox box = layout.paddedBox(set.keys[b]);
            float lo = 1e30f, hi = -1e30f;
            std::size_t i = 0;
            for (int z = box.min().z(); z <= box.max().z(); ++z) {
                for (int y = box.min().y(); y <= box.max().y(); ++y) {
                    for (int x = box.min().x(); x <= box.max().x(); ++x, ++i) {
                        const float want = acc.getValue(openvdb::Coord(x, y, z));
                        ASSERT_EQ(data[i], want) << "brick " << set.keys[b] << " voxel " << x << ","
                                                 << y << "," << z << " B=" << layout.size;
                        lo = std::min(lo, want);
                        hi = std::max(hi, want);
                    }
                }
            }
            EXPECT_EQ(range.min, lo);
            EXPECT_EQ(range.max, hi);
        }
    }
}

TEST(Bricks, CoverNoBrickFarFromTheActiveTopology) {
    const openvdb::FloatGrid::Ptr g = mixedGrid();
    const BrickLayout layout{16, 1, 2};
    const auto set = vdbmarch::brick::coverActiveTopology(*g, layout);
    const std::set<openvdb::Coord> keys(set.keys.begin(), set.keys.end());
    EXPECT_EQ(keys.size(), set.keys.size()) << "keys must be unique";
    // No brick far from everything: every brick's block touches a leaf or a tile. (That every
    // brick a sample with an active tap needs is here: the next test.)
    for (const openvdb::Coord& k : set.keys) {
        const openvdb::CoordBBox block = layout.paddedBox(k);
        bool touches = false;
        for (auto leaf = g->tree().cbeginLeaf(); leaf && !touches; ++leaf) {
            touches = block.hasOverlap(leaf->getNodeBoundingBox());
        }
        for (auto it = g->cbeginValueOn(); it && !touches; ++it) {
            if (it.isVoxelValue())
                continue;
            openvdb::CoordBBox tb;
            it.getBoundingBox(tb);
            touches = block.hasOverlap(tb);
        }
        ASSERT_TRUE(touches) << "brick " << k << " covers empty space only";
    }
}

TEST(Bricks, EverySampleWithAnActiveTapIsOwnedByOneBrickOfTheSampledRegion) {
    const openvdb::FloatGrid::Ptr g = mixedGrid();
    // The lattice at 0 and anchored at the grid's sampled region.
    for (const BrickLayout& layout :
         {BrickLayout{16, 1, 2}, vdbmarch::brick::anchoredLayout(*g, 16, 1, 2)}) {
        const auto set = vdbmarch::brick::coverActiveTopology(*g, layout);
        // The region is the active box grown by the support: [min - hi, max + lo].
        const openvdb::CoordBBox active = g->evalActiveVoxelBoundingBox();
        EXPECT_EQ(set.sampledCells.min(), active.min() - openvdb::Coord(layout.hi));
        EXPECT_EQ(set.sampledCells.max(), active.max() + openvdb::Coord(layout.lo));
        const std::set<openvdb::Coord> keys(set.keys.begin(), set.keys.end());
        for (const openvdb::Coord& k : set.keys) {
            const openvdb::CoordBBox owned = set.ownedCells(k);
            ASSERT_FALSE(owned.empty()) << "brick " << k << " owns no sample";
            EXPECT_TRUE(layout.coreBox(k).isInside(owned)) << "brick " << k;
            EXPECT_TRUE(set.sampledCells.isInside(owned)) << "brick " << k;
        }
        // Cells c whose taps c - lo .. c + hi reach an active voxel v: c in [v - hi, v + lo].
        for (auto it = g->cbeginValueOn(); it; ++it) {
            if (!it.isVoxelValue())
                continue;
            const openvdb::Coord v = it.getCoord();
            for (int dz : {-layout.hi, layout.lo}) {
                for (int dy : {-layout.hi, layout.lo}) {
                    for (int dx : {-layout.hi, layout.lo}) {
                        const openvdb::Coord c = v + openvdb::Coord(dx, dy, dz);
                        const openvdb::Coord key = vdbmarch::brick::keyOfCell(layout, c);
                        ASSERT_TRUE(layout.coreBox(key).isInside(c));
                        ASSERT_TRUE(keys.count(key)) << "cell " << c << " needs brick " << key;
                        ASSERT_TRUE(set.ownedCells(key).isInside(c))
                            << "cell " << c << " is not owned by brick " << key;
                    }
                }
            }
        }
    }
}

TEST(Bricks, AnchoredLatticeStartsOnALeafBoundaryJustBeforeTheSampledRegion) {
    const openvdb::FloatGrid::Ptr g = mixedGrid();
    const BrickLayout layout = vdbmarch::brick::anchoredLayout(*g, 32, 1, 2);
    const openvdb::CoordBBox region = vdbmarch::brick::sampledRegion(*g, 1, 2);
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(((layout.origin[a] % 8) + 8) % 8, 0) << "axis " << a;
        EXPECT_LE(layout.origin[a], region.min()[a]) << "axis " << a;
        EXPECT_GT(layout.origin[a] + 8, region.min()[a]) << "axis " << a;
    }
    // So the first brick along each axis owns at least B - 7 planes of the region.
    const auto set = vdbmarch::brick::coverActiveTopology(*g, layout);
    for (const openvdb::Coord& k : set.keys) {
        const openvdb::CoordBBox owned = set.ownedCells(k);
        for (int a = 0; a < 3; ++a) {
            if (k[a] == set.keyBounds.min()[a]) {
                EXPECT_GE(owned.dim()[a], std::min(32 - 7, region.dim()[a])) << "brick " << k;
            }
        }
    }
}

// Each 8^3 cell's range is over the voxels its samples' taps read: the cell grown by the halo
// (checked against a scan of the block, for halos of several filters and a brick of one cell).
TEST(Bricks, CellRangesSpanTheTapsOfEachCell) {
    const openvdb::FloatGrid::Ptr g = mixedGrid();
    for (const BrickLayout layout : {BrickLayout{8, 0, 1}, BrickLayout{16, 1, 2},
                                     BrickLayout{24, 2, 3}, BrickLayout{32, 5, 6}}) {
        const auto set = vdbmarch::brick::coverActiveTopology(*g, layout);
        ASSERT_FALSE(set.keys.empty());
        const int n = layout.size / vdbmarch::brick::kRangeCell, dim = layout.dim();
        const int w = vdbmarch::brick::kRangeCell + layout.lo + layout.hi;
        std::vector<float> data(layout.voxels());
        const std::size_t stride = std::max<std::size_t>(1, set.keys.size() / 40);
        for (std::size_t b = 0; b < set.keys.size(); b += stride) {
            const auto range = vdbmarch::brick::extractBrick(*g, layout, set.keys[b], data.data());
            ASSERT_EQ(range.cells.min.size(), static_cast<std::size_t>(n * n * n));
            ASSERT_EQ(range.cells.max.size(), range.cells.min.size());
            for (int cz = 0, i = 0; cz < n; ++cz) {
                for (int cy = 0; cy < n; ++cy) {
                    for (int cx = 0; cx < n; ++cx, ++i) {
                        float lo = 1e30f, hi = -1e30f;
                        for (int z = 8 * cz; z < 8 * cz + w; ++z) {
                            for (int y = 8 * cy; y < 8 * cy + w; ++y) {
                                for (int x = 8 * cx; x < 8 * cx + w; ++x) {
                                    const float v =
                                        data[(static_cast<std::size_t>(z) * dim + y) * dim + x];
                                    lo = std::min(lo, v);
                                    hi = std::max(hi, v);
                                }
                            }
                        }
                        ASSERT_EQ(range.cells.min[i], lo)
                            << "brick " << set.keys[b] << " cell " << cx << "," << cy << "," << cz;
                        ASSERT_EQ(range.cells.max[i], hi)
                            << "brick " << set.keys[b] << " cell " << cx << "," << cy << "," << cz;
                    }
                }
            }
        }
    }
}

// The cells a brick samples are the bounding box of the accepted cells, within what it owns.
TEST(Bricks, OwnedCellsWhereBoundsTheAcceptedCells) {
    vdbmarch::io::initialize();
    openvdb::FloatGrid::Ptr g = vdbmarch::test::makeGrid<openvdb::FloatGrid>(0.0f);
    // Active over [-3, 40] along each axis: with lo = 1, hi = 2, the region is [-5, 41].
    g->tree().fill(openvdb::CoordBBox(openvdb::Coord(-3), openvdb::Coord(40)), 1.0f, true);
    const BrickLayout layout = vdbmarch::brick::anchoredLayout(*g, 32, 1, 2);
    const auto set = vdbmarch::brick::coverActiveTopology(*g, layout);
    const openvdb::Coord key(0, 0, 0);
    ASSERT_TRUE(std::binary_search(set.keys.begin(), set.keys.end(), key));
    const openvdb::Coord core = layout.coreOrigin(key);  // -8: owns [-5, 23] along each axis
    vdbmarch::brick::CellRanges r;
    r.min.assign(64, 0.0f);
    r.max.assign(64, 0.0f);
    auto cell = [](int x, int y, int z) { return (z * 4 + y) * 4 + x; };
    r.max[cell(1, 2, 0)] = 1.0f;
    r.max[cell(2, 3, 1)] = 1.0f;
    r.max[cell(0, 0, 0)] = 2.0f;  // rejected below
    const auto accept = [](float, float mx) { return mx == 1.0f; };
    const openvdb::CoordBBox box = vdbmarch::brick::ownedCellsWhere(set, key, r, accept);
    EXPECT_EQ(box.min(), core + openvdb::Coord(8, 16, 3));  // z from the owned -5
    EXPECT_EQ(box.max(), core + openvdb::Coord(23, 31, 15));
    // Nothing accepted: nothing sampled. No cell ranges: everything owned.
    EXPECT_TRUE(
        vdbmarch::brick::ownedCellsWhere(set, key, r, [](float, float) { return false; }).empty());
    EXPECT_EQ(vdbmarch::brick::ownedCellsWhere(set, key, vdbmarch::brick::CellRanges{}, accept),
              set.ownedCells(key));
}

TEST(Bricks, EmptyGridHasNoBricks) {
    vdbmarch::io::initialize();
    openvdb::FloatGrid::Ptr g = vdbmarch::test::makeGrid<openvdb::FloatGrid>(0.0f);
    const auto set = vdbmarch::brick::coverActiveTopology(*g, BrickLayout{32, 1, 2});
    EXPECT_TRUE(set.keys.empty());
    EXPECT_TRUE(set.sampledCells.empty());
}

TEST(Bricks, BadSizesAreRefused) {
    vdbmarch::io::initialize();
    openvdb::FloatGrid::Ptr g = vdbmarch::test::makeGrid<openvdb::FloatGrid>(0.0f);
    for (int b : {0, 4, 12, 1024, -8}) {
        EXPECT_THROW(vdbmarch::brick::coverActiveTopology(*g, BrickLayout{b, 1, 2}),
                     std::runtime_error)
            << b;
    }
}

}  // namespace
