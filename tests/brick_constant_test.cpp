// Constant blocks found from the tree (brick::constantBlock) against the dense copy of every
// brick (brick::extractBrick): a block is constant exactly when every voxel of its copy holds
// one bit pattern, with that value.
#include "brick/brick.h"
#include "io/vdb_reader.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

using namespace vdbmarch;

namespace {
// Tiles of one value (a filled cube), a cube of value 0 inside it, leaves that hold one value
// (set voxel by voxel, so not pruned to a tile), a noisy region, a NaN tile and a -0 leaf.
openvdb::FloatGrid::Ptr tiledGrid() {
    io::initialize();
    openvdb::FloatGrid::Ptr grid = test::makeGrid<openvdb::FloatGrid>(0.0f);
    grid->fill(openvdb::CoordBBox(openvdb::Coord(4), openvdb::Coord(155)), 0.6f, true);
    grid->fill(openvdb::CoordBBox(openvdb::Coord(16), openvdb::Coord(63)), 0.0f, true);
    auto acc = grid->getAccessor();
    for (int z = 72; z < 104; ++z)
        for (int y = 72; y < 104; ++y)
            for (int x = 72; x < 104; ++x)
                acc.setValue(openvdb::Coord(x, y, z), 0.35f);
    for (int z = 112; z < 136; ++z)
        for (int y = 8; y < 40; ++y)
            for (int x = 100; x < 140; ++x)
                acc.setValue(openvdb::Coord(x, y, z),
                             static_cast<float>(0.6 + 0.3 * std::sin(0.3 * x + 0.2 * y + 0.1 * z)));
    grid->fill(openvdb::CoordBBox(openvdb::Coord(200), openvdb::Coord(263)),
               std::numeric_limits<float>::quiet_NaN(), true);
    for (int z = 300; z < 316; ++z)
        for (int y = 300; y < 316; ++y)
            for (int x = 300; x < 316; ++x)
                acc.setValue(openvdb::Coord(x, y, z), -0.0f);
    return grid;
}

std::uint32_t bits(float v) {
    std::uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
}

// Every brick of `grid`: constantBlock against the dense copy.
void checkEveryBrick(const openvdb::FloatGrid& grid, int size, int lo, int hi, int& constants) {
    const brick::BrickLayout layout = brick::anchoredLayout(grid, size, lo, hi);
    const brick::BrickSet set = brick::coverActiveTopology(grid, layout);
    std::vector<float> block(layout.voxels());
    for (const openvdb::Coord& key : set.keys) {
        // The raw voxels (the copy before the voxel policy), read with an accessor.
        auto acc = grid.getConstAccessor();
        const openvdb::CoordBBox box = layout.paddedBox(key);
        const std::uint32_t first = bits(acc.getValue(box.min()));
        bool same = true;
        for (auto it = box.begin(); it && same; ++it)
            same = bits(acc.getValue(*it)) == first;
        const brick::BrickRange range = brick::extractBrick(grid, layout, key, block.data());
        const std::optional<brick::ConstantBlock> c = brick::constantBlock(grid, layout, key);
        ASSERT_EQ(c.has_value(), same) << "key " << key << " B=" << size;
        if (!c)
            continue;
        ++constants;
        for (float v : block)
            ASSERT_EQ(bits(v), bits(c->value)) << "key " << key;
        EXPECT_EQ(c->nonFinite, range.nonFinite) << "key " << key;
        const brick::BrickRange cr = brick::constantRange(*c);
        EXPECT_TRUE(cr.constant);
        EXPECT_EQ(bits(cr.min), bits(range.min));
        EXPECT_EQ(bits(cr.max), bits(range.max));
        EXPECT_EQ(cr.nonFinite, range.nonFinite);
    }
}
}  // namespace

TEST(ConstantBlocks, AgreeWithTheDenseCopyOfEveryBrick) {
    const openvdb::FloatGrid::Ptr grid = tiledGrid();
    int constants = 0;
    for (int size : {8, 16, 32})
        checkEveryBrick(*grid, size, 1, 2, constants);
    checkEveryBrick(*grid, 16, 0, 1, constants);
    checkEveryBrick(*grid, 16, 3, 3, constants);
    EXPECT_GT(constants, 100) << "the grid's tiles made too few constant bricks to test";
}

TEST(ConstantBlocks, SmoothFieldsAgreeToo) {
    // Mostly leaves of varying values: only a few blocks of background at the edges are
    // constant, and checkEveryBrick asserts each block's answer against its dense copy.
    int constants = 0;
    checkEveryBrick(*samples::makeNoiseCloud(48, 5), 16, 1, 2, constants);
    checkEveryBrick(*samples::makeMarschnerLobb(24), 8, 1, 2, constants);
    EXPECT_LT(constants, 8);
}

TEST(ConstantBlocks, WithoutLeavesOnlyTilesCount) {
    const openvdb::FloatGrid::Ptr grid = tiledGrid();
    const brick::BrickLayout layout = brick::anchoredLayout(*grid, 16, 1, 2);
    const brick::BrickSet set = brick::coverActiveTopology(*grid, layout);
    int fromTiles = 0, fromLeaves = 0;
    for (const openvdb::Coord& key : set.keys) {
        const auto all = brick::constantBlock(*grid, layout, key, true);
        const auto tilesOnly = brick::constantBlock(*grid, layout, key, false);
        // Whether the block touches a leaf, by the tree's own probe of every voxel.
        bool touchesLeaf = false;
        const openvdb::CoordBBox box = layout.paddedBox(key);
        for (auto it = box.begin(); it && !touchesLeaf; ++it)
            touchesLeaf = grid->tree().probeConstLeaf(*it) != nullptr;
        if (touchesLeaf) {
            EXPECT_FALSE(tilesOnly.has_value()) << "key " << key;
            fromLeaves += all.has_value();
        } else {
            ASSERT_EQ(all.has_value(), tilesOnly.has_value()) << "key " << key;
            fromTiles += all.has_value();
        }
    }
    EXPECT_GT(fromTiles, 0);
    EXPECT_GT(fromLeaves, 0) << "the uniform leaves made no constant brick";
}
