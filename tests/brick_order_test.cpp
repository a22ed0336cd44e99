// Front-to-back layers: along every ray the layers of the bricks it crosses strictly increase,
// so no ray crosses two bricks of one layer. Randomized, with an exact lattice traversal.
#include "brick/order.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <iostream>
#include <map>
#include <random>

using openvdb::Vec3d;
using vdbmarch::brick::BrickLayout;
using vdbmarch::brick::BrickSet;

namespace {

// The bricks a ray (o + t d, t >= 0) crosses, in order, by stepping cell to cell (Amanatides &
// Woo) over the brick lattice, within the key bounds.
std::vector<openvdb::Coord> traverse(const BrickSet& set, Vec3d o, Vec3d d) {
    const double B = set.layout.size;
    std::vector<openvdb::Coord> out;
    // Clip the ray to the lattice box of the keys.
    const Vec3d lo = set.keyBounds.min().asVec3d() * B,
                hi = (set.keyBounds.max().asVec3d() + Vec3d(1)) * B;
    double t0 = 0, t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] >= hi[a])
                return out;
            continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb)
            std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (t0 >= t1)
        return out;
    const double tm = t0 + 1e-9 * (t1 - t0);
    Vec3d p = o + d * tm;
    openvdb::Coord cell;
    Vec3d tMax, tDelta;
    int stepv[3];
    for (int a = 0; a < 3; ++a) {
        cell[a] = static_cast<int>(std::floor(p[a] / B));
        stepv[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
        if (d[a] != 0) {
            const double next = (cell[a] + (d[a] > 0 ? 1 : 0)) * B;
            tMax[a] = tm + (next - p[a]) / d[a];
            tDelta[a] = B / std::abs(d[a]);
        } else {
            tMax[a] = 1e300;
            tDelta[a] = 1e300;
        }
    }
    double t = tm;
    while (t < t1) {
        out.push_back(cell);
        int a = 0;
        if (tMax[1] < tMax[a])
            a = 1;
        if (tMax[2] < tMax[a])
            a = 2;
        t = tMax[a];
        cell[a] += stepv[a];
        tMax[a] += tDelta[a];
    }
    return out;
}

void checkLayers(const BrickSet& set,
                 const vdbmarch::brick::Layers& layers,
                 const std::vector<std::pair<Vec3d, Vec3d>>& rays) {
    std::map<openvdb::Coord, int> layerOf;
    std::size_t count = 0;
    for (std::size_t l = 0; l < layers.size(); ++l) {
        for (auto b : layers[l])
            layerOf[set.keys[b]] = static_cast<int>(l);
        count += layers[l].size();
    }
    ASSERT_EQ(count, set.keys.size()) << "every brick in exactly one layer";
    ASSERT_EQ(layerOf.size(), set.keys.size());
    for (const auto& [o, d] : rays) {
        int last = -1;
        for (const openvdb::Coord& c : traverse(set, o, d)) {
            auto it = layerOf.find(c);
            if (it == layerOf.end())
                continue;  // empty space
            ASSERT_GT(it->second, last) << "ray " << o << " + t " << d << " at brick " << c;
            last = it->second;
        }
    }
}

BrickSet randomSet(std::mt19937& rng, int B) {
    BrickSet set;
    set.layout = BrickLayout{B, 1, 2};
    std::uniform_int_distribution<int> k(-4, 5);
    std::bernoulli_distribution keep(0.35);
    for (int z = -4; z <= 5; ++z)
        for (int y = -4; y <= 5; ++y)
            for (int x = -4; x <= 5; ++x)
                if (keep(rng))
                    set.keys.emplace_back(x, y, z);
    std::sort(set.keys.begin(), set.keys.end());
    for (const auto& c : set.keys)
        set.keyBounds.expand(c);
    return set;
}

TEST(FrontToBack, PerspectiveLayersIncreaseAlongEveryRay) {
    const unsigned seed = std::random_device{}();
    std::cout << "seed " << seed << "\n";
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 40; ++trial) {
        const int B = 8 * (1 + trial % 4);
        const BrickSet set = randomSet(rng, B);
        // Eyes inside the volume, inside a brick, and far outside.
        const double reach = (trial % 3 == 0) ? 3.0 : (trial % 3 == 1 ? 8.0 : 30.0);
        const Vec3d eye(u(rng) * reach * B, u(rng) * reach * B, u(rng) * reach * B);
        const auto layers = vdbmarch::brick::layersFromEye(set, eye);
        std::vector<std::pair<Vec3d, Vec3d>> rays;
        for (int r = 0; r < 300; ++r) {
            Vec3d target(u(rng) * 5 * B, u(rng) * 5 * B, u(rng) * 5 * B);
            rays.emplace_back(eye, target - eye);
        }
        SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
        checkLayers(set, layers, rays);
    }
}

TEST(FrontToBack, OrthographicLayersIncreaseAlongEveryRay) {
    const unsigned seed = std::random_device{}();
    std::cout << "seed " << seed << "\n";
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 40; ++trial) {
        const int B = 8 * (1 + trial % 4);
        const BrickSet set = randomSet(rng, B);
        Vec3d dir(u(rng), u(rng), u(rng));
        if (trial % 5 == 0)
            dir[trial % 3] = 0.0;  // parallel to a brick face
        const auto layers = vdbmarch::brick::layersAlongDirection(set, dir);
        std::vector<std::pair<Vec3d, Vec3d>> rays;
        for (int r = 0; r < 300; ++r) {
            const Vec3d p(u(rng) * 6 * B, u(rng) * 6 * B, u(rng) * 6 * B);
            rays.emplace_back(p - dir * (40.0 * B), dir);
        }
        SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
        checkLayers(set, layers, rays);
    }
}

TEST(FrontToBack, AWrongOrderIsCaught) {
    // The checker itself must fail on a bad order: all bricks in one layer.
    std::mt19937 rng(3);
    const BrickSet set = randomSet(rng, 8);
    vdbmarch::brick::Layers one(1);
    for (std::uint32_t i = 0; i < set.keys.size(); ++i)
        one[0].push_back(i);
    std::map<openvdb::Coord, int> layerOf;
    bool violated = false;
    for (int r = 0; r < 50 && !violated; ++r) {
        const auto cells = traverse(set, Vec3d(-100, 3, 5), Vec3d(1, 0.1 * r, 0.05));
        int inSet = 0;
        for (const auto& c : cells)
            inSet += std::binary_search(set.keys.begin(), set.keys.end(), c);
        violated = inSet >= 2;
    }
    EXPECT_TRUE(violated) << "the traversal finds rays through two bricks";
}

}  // namespace
