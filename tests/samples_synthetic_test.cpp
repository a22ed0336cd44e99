// Synthetic grids: values against the analytic functions, transforms, determinism, topology.
#include "base/errors.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;
namespace samples = vdbmarch::samples;

/// Marschner & Lobb (1994), eq. 1-2, written out independently of the library.
double referenceMl(double x, double y, double z) {
    const double pi = std::acos(-1.0);
    const double fM = 6.0, alpha = 0.25;
    const double r = std::hypot(x, y);
    const double rhoR = std::cos(2.0 * pi * fM * std::cos(pi * r / 2.0));
    return (1.0 - std::sin(pi * z / 2.0) + alpha * (1.0 + rhoR)) / (2.0 * (1.0 + alpha));
}

TEST(MarschnerLobb, FunctionHasItsKnownValues) {
    // r = 0: cos(2 pi 6) = 1, so rho = (1 - sin(pi z / 2) + 0.5) / 2.5.
    EXPECT_NEAR(samples::marschnerLobb(0, 0, 0), 0.6, 1e-12);
    EXPECT_NEAR(samples::marschnerLobb(0, 0, 1), 0.2, 1e-12);
    EXPECT_NEAR(samples::marschnerLobb(0, 0, -1), 1.0, 1e-12);
    // cos(pi r / 2) = 1/12 puts the radial term at cos(pi) = -1: rho = (1 - 0) / 2.5.
    const double r = 2.0 / std::acos(-1.0) * std::acos(1.0 / 12.0);
    EXPECT_NEAR(samples::marschnerLobb(r, 0, 0), 0.4, 1e-12);
    EXPECT_NEAR(samples::marschnerLobb(0, r, 0), 0.4, 1e-12);
    for (double x = -1; x <= 1; x += 0.173) {
        for (double y = -1; y <= 1; y += 0.191) {
            for (double z = -1; z <= 1; z += 0.211) {
                const double v = samples::marschnerLobb(x, y, z);
                EXPECT_NEAR(v, referenceMl(x, y, z), 1e-12);
                EXPECT_GE(v, 0.0);
                EXPECT_LE(v, 1.0);
            }
        }
    }
}

TEST(MarschnerLobb, GridSamplesTheFunctionAtVoxelPositions) {
    const int n = 41;
    openvdb::FloatGrid::Ptr g = samples::makeMarschnerLobb(n);
    ASSERT_TRUE(g);
    EXPECT_EQ(g->getName(), "density");
    EXPECT_EQ(g->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(g->background(), 0.0f);
    EXPECT_EQ(g->activeVoxelCount(), static_cast<openvdb::Index64>(n) * n * n);
    EXPECT_EQ(g->evalActiveVoxelBoundingBox(), CoordBBox(Coord(0), Coord(n - 1)));

    // Index to world: voxel 0 at -1, voxel n-1 at +1, spacing 2/(n-1).
    const openvdb::Vec3d lo = g->indexToWorld(Coord(0, 0, 0));
    const openvdb::Vec3d hi = g->indexToWorld(Coord(n - 1, n - 1, n - 1));
    const openvdb::Vec3d mixed = g->indexToWorld(Coord(0, n - 1, (n - 1) / 2));
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(lo[a], -1.0, 1e-12);
        EXPECT_NEAR(hi[a], 1.0, 1e-12);
        EXPECT_NEAR(g->voxelSize()[a], 2.0 / (n - 1), 1e-15);
    }
    EXPECT_NEAR(mixed.x(), -1.0, 1e-12);
    EXPECT_NEAR(mixed.y(), 1.0, 1e-12);
    EXPECT_NEAR(mixed.z(), 0.0, 1e-12);

    openvdb::FloatGrid::ConstAccessor acc = g->getConstAccessor();
    int checked = 0;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            for (int k = 0; k < n; ++k) {
                const Coord ijk(i, j, k);
                ASSERT_TRUE(acc.isValueOn(ijk));
                const double x = -1.0 + 2.0 * i / (n - 1), y = -1.0 + 2.0 * j / (n - 1),
                             z = -1.0 + 2.0 * k / (n - 1);
                ASSERT_NEAR(acc.getValue(ijk), referenceMl(x, y, z), 1e-6) << ijk;
                ++checked;
            }
        }
    }
    EXPECT_EQ(checked, n * n * n);
    EXPECT_FALSE(acc.isValueOn(Coord(n, 0, 0)));
    EXPECT_FALSE(acc.isValueOn(Coord(-1, 0, 0)));
}

TEST(MarschnerLobb, RejectsTooSmallSizes) {
    EXPECT_THROW(samples::makeMarschnerLobb(1), vdbmarch::InputError);
    EXPECT_EQ(samples::makeMarschnerLobb(2)->activeVoxelCount(), 8u);
}

TEST(FogSphere, DensityProfile) {
    EXPECT_DOUBLE_EQ(samples::fogSphereDensity(0.0, 10.0, 2.0), 2.0);
    EXPECT_DOUBLE_EQ(samples::fogSphereDensity(5.0, 10.0, 2.0), 1.5);
    EXPECT_DOUBLE_EQ(samples::fogSphereDensity(10.0, 10.0, 2.0), 0.0);
    EXPECT_DOUBLE_EQ(samples::fogSphereDensity(12.0, 10.0, 2.0), 0.0);
}

TEST(FogSphere, VoxelsInsideTheRadiusCarryTheProfile) {
    const double radius = 10.5, peak = 2.0;
    openvdb::FloatGrid::Ptr g = samples::makeFogSphere(radius, peak);
    ASSERT_TRUE(g);
    EXPECT_EQ(g->voxelSize(), openvdb::Vec3d(1.0));
    EXPECT_EQ(g->indexToWorld(Coord(3, -4, 5)), openvdb::Vec3d(3, -4, 5));
    EXPECT_EQ(g->evalActiveVoxelBoundingBox(), CoordBBox(Coord(-10), Coord(10)));
    openvdb::FloatGrid::ConstAccessor acc = g->getConstAccessor();
    openvdb::Index64 inside = 0;
    for (int x = -12; x <= 12; ++x) {
        for (int y = -12; y <= 12; ++y) {
            for (int z = -12; z <= 12; ++z) {
                const Coord ijk(x, y, z);
                const double r = std::sqrt(double(x * x + y * y + z * z));
                if (r < radius) {
                    ++inside;
                    ASSERT_TRUE(acc.isValueOn(ijk)) << ijk;
                    ASSERT_NEAR(acc.getValue(ijk), peak * (1.0 - (r / radius) * (r / radius)), 1e-6)
                        << ijk;
                } else {
                    ASSERT_FALSE(acc.isValueOn(ijk)) << ijk;
                    ASSERT_EQ(acc.getValue(ijk), 0.0f) << ijk;
                }
            }
        }
    }
    EXPECT_EQ(g->activeVoxelCount(), inside);
    EXPECT_FLOAT_EQ(acc.getValue(Coord(0)), 2.0f);
    EXPECT_THROW(samples::makeFogSphere(0.0), vdbmarch::InputError);
}

std::vector<std::tuple<Coord, float>> activeValues(const openvdb::FloatGrid& g) {
    std::vector<std::tuple<Coord, float>> out;
    for (auto it = g.cbeginValueOn(); it; ++it)
        out.emplace_back(it.getCoord(), *it);
    return out;
}

TEST(NoiseCloud, DeterministicPerSeedAndWithinUnitRange) {
    const int n = 48;
    openvdb::FloatGrid::Ptr a = samples::makeNoiseCloud(n, 7);
    openvdb::FloatGrid::Ptr b = samples::makeNoiseCloud(n, 7);
    openvdb::FloatGrid::Ptr c = samples::makeNoiseCloud(n, 8);
    const auto va = activeValues(*a);
    EXPECT_EQ(va, activeValues(*b));
    EXPECT_NE(va, activeValues(*c));

    ASSERT_GT(va.size(), 1000u);
    EXPECT_LT(va.size(), static_cast<size_t>(n) * n * n / 2);  // holes and a soft ellipsoid
    for (const auto& [ijk, v] : va) {
        ASSERT_GT(v, 0.0f) << ijk;  // zeros are inactive
        ASSERT_LE(v, 1.0f) << ijk;
        ASSERT_TRUE(CoordBBox(Coord(0), Coord(n - 1)).isInside(ijk)) << ijk;
    }
    const openvdb::math::MinMax<float> mm = vdbmarch::test::minMax(a->tree());
    EXPECT_GT(mm.max(), 0.5f);  // not a flat haze
    EXPECT_EQ(a->background(), 0.0f);
    EXPECT_EQ(a->getName(), "density");
}

TEST(NoiseCloud, IsSmooth) {
    // Band-limited noise: neighbouring voxels differ by little on average.
    openvdb::FloatGrid::Ptr g = samples::makeNoiseCloud(64, 3);
    openvdb::FloatGrid::ConstAccessor acc = g->getConstAccessor();
    double sumDiff = 0.0, sum = 0.0, sumSq = 0.0;
    long pairs = 0, count = 0;
    for (auto it = g->cbeginValueOn(); it; ++it) {
        const Coord ijk = it.getCoord();
        const double v = *it;
        sum += v;
        sumSq += v * v;
        ++count;
        for (const Coord& d : {Coord(1, 0, 0), Coord(0, 1, 0), Coord(0, 0, 1)}) {
            if (acc.isValueOn(ijk + d)) {
                sumDiff += std::abs(acc.getValue(ijk + d) - v);
                ++pairs;
            }
        }
    }
    ASSERT_GT(pairs, 0);
    const double mean = sum / count;
    const double stddev = std::sqrt(sumSq / count - mean * mean);
    EXPECT_GT(stddev, 0.05);
    EXPECT_LT(sumDiff / pairs, 0.5 * stddev);
}

/// Leaf voxels whose value exceeds all 26 neighbours.
std::set<Coord> strictMaxima(const openvdb::FloatGrid& g) {
    std::set<Coord> out;
    openvdb::FloatGrid::ConstAccessor acc = g.getConstAccessor();
    for (auto leaf = g.tree().cbeginLeaf(); leaf; ++leaf) {
        for (auto it = leaf->cbeginValueOn(); it; ++it) {
            const Coord ijk = it.getCoord();
            bool isMax = true;
            for (int dx = -1; dx <= 1 && isMax; ++dx) {
                for (int dy = -1; dy <= 1 && isMax; ++dy) {
                    for (int dz = -1; dz <= 1 && isMax; ++dz) {
                        if (dx == 0 && dy == 0 && dz == 0)
                            continue;
                        if (acc.getValue(ijk.offsetBy(dx, dy, dz)) >= *it)
                            isMax = false;
                    }
                }
            }
            if (isMax)
                out.insert(ijk);
        }
    }
    return out;
}

TEST(SparseScene, HasTilesLeavesAndTheRequestedBlobs) {
    const int extent = 256, count = 40;
    openvdb::FloatGrid::Ptr g = samples::makeSparseScene(extent, count, 3);
    ASSERT_TRUE(g);
    const openvdb::FloatTree& tree = g->tree();
    EXPECT_EQ(tree.activeTileCount(), 3u);
    EXPECT_GT(tree.leafCount(), static_cast<openvdb::Index32>(count) - 1);
    EXPECT_TRUE(CoordBBox(Coord(0), Coord(extent - 1)).isInside(g->evalActiveVoxelBoundingBox()));

    // Each blob has one strict maximum at its centre, of the blob's peak value.
    const std::set<Coord> maxima = strictMaxima(*g);
    EXPECT_EQ(maxima.size(), static_cast<size_t>(count));
    const samples::SparseSceneLayout layout = samples::sparseSceneLayout(extent, count, 3);
    ASSERT_EQ(layout.blobs.size(), static_cast<size_t>(count));
    for (const samples::SparseBlob& b : layout.blobs) {
        EXPECT_EQ(maxima.count(b.centre), 1u) << b.centre;
        EXPECT_FLOAT_EQ(tree.getValue(b.centre), static_cast<float>(b.peak));
        EXPECT_GE(b.radius, 3.0);
        EXPECT_LE(b.radius, 8.0);
        EXPECT_GE(b.peak, 0.5);
        EXPECT_LE(b.peak, 1.0);
    }

    // Tiles: two 8^3 tiles in lower internal nodes, one 128^3 tile in an upper one.
    ASSERT_EQ(layout.tiles.size(), 3u);
    int small = 0, large = 0;
    for (const samples::SparseTile& t : layout.tiles) {
        const Coord c = t.bbox.min() + Coord(t.bbox.dim().x() / 2);
        EXPECT_TRUE(tree.isValueOn(c));
        EXPECT_FLOAT_EQ(tree.getValue(c), 0.05f);
        EXPECT_EQ(tree.probeConstLeaf(c), nullptr);  // a tile, not a leaf
        // Depth of the node holding the value: root 0, upper internal 1, lower internal 2.
        if (t.bbox.dim() == Coord(8)) {
            EXPECT_EQ(tree.getValueDepth(c), 2);
            ++small;
        } else if (t.bbox.dim() == Coord(128)) {
            EXPECT_EQ(tree.getValueDepth(c), 1);
            ++large;
        }
    }
    EXPECT_EQ(small, 2);
    EXPECT_EQ(large, 1);
    const openvdb::Index64 tileVoxels = 2 * 512 + 128 * 128 * 128;
    EXPECT_GT(g->activeVoxelCount(), tileVoxels);
}

TEST(SparseScene, DeterministicPerSeed) {
    const auto a = activeValues(*samples::makeSparseScene(64, 10, 5));
    EXPECT_EQ(a, activeValues(*samples::makeSparseScene(64, 10, 5)));
    EXPECT_NE(a, activeValues(*samples::makeSparseScene(64, 10, 6)));
}

TEST(SparseScene, SmallExtentHasTwoTilesAndRejectsTooManyBlobs) {
    openvdb::FloatGrid::Ptr g = samples::makeSparseScene(64, 5, 1);
    EXPECT_EQ(g->tree().activeTileCount(), 2u);
    EXPECT_EQ(strictMaxima(*g).size(), 5u);
    EXPECT_TRUE(CoordBBox(Coord(0), Coord(63)).isInside(g->evalActiveVoxelBoundingBox()));
    EXPECT_THROW(samples::makeSparseScene(32, 1000, 1), vdbmarch::InputError);
    EXPECT_THROW(samples::makeSparseScene(16, 1, 1), vdbmarch::InputError);
}

}  // namespace
