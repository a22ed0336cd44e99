// The host parts of sort-last rendering without MPI: the k-d tree's domains partition the
// bricks and balance them, its visibility order agrees with the order in which the kernels'
// float rays meet the bricks (brick::layersFromEye / layersAlongDirection, whose layers rise
// along every ray), and compositing two partial pixels gives what one accumulation of both
// gives.
#include "brick/order.h"
#include "distributed/composite.h"
#include "distributed/kd_tree.h"
#include "distributed/session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

using namespace vdbmarch;
using openvdb::Coord;

namespace {

brick::BrickSet latticeSet(const std::vector<Coord>& keys) {
    brick::BrickSet set;
    set.layout = brick::BrickLayout{32, 1, 2, Coord(0)};
    set.keys = keys;
    std::sort(set.keys.begin(), set.keys.end());
    for (const Coord& k : set.keys)
        set.keyBounds.expand(k);
    return set;
}

std::vector<Coord> randomKeys(std::mt19937& rng, int count, int extent) {
    std::uniform_int_distribution<int> u(-extent, extent);
    std::set<Coord> keys;
    while (static_cast<int>(keys.size()) < count)
        keys.insert(Coord(u(rng), u(rng), u(rng)));
    return {keys.begin(), keys.end()};
}

}  // namespace

TEST(KdTree, DomainsPartitionTheBricksAndBalanceThem) {
    std::mt19937 rng(7);
    for (int ranks : {1, 2, 3, 4, 7, 16}) {
        const brick::BrickSet set = latticeSet(randomKeys(rng, 300, 6));
        const distributed::KdTree tree(set, ranks);
        std::uint64_t total = 0, most = 0;
        for (const Coord& k : set.keys) {
            int owners = 0;
            for (int r = 0; r < ranks; ++r)
                owners += tree.contains(r, k);
            EXPECT_EQ(owners, 1) << "brick " << k << " with " << ranks << " ranks";
        }
        for (int r = 0; r < ranks; ++r) {
            total += tree.bricks(r);
            most = std::max(most, tree.bricks(r));
        }
        EXPECT_EQ(total, set.keys.size());
        // Cuts fall between distinct key values, so a domain may exceed its share by the bricks
        // of a lattice plane at each of its log2(ranks) levels; 300 random bricks over 13^3
        // keys put at most a few on one plane.
        const double share = static_cast<double>(set.keys.size()) / ranks;
        EXPECT_LE(static_cast<double>(most), share * 1.25 + 3) << ranks << " ranks";
    }
}

TEST(KdTree, MoreRanksThanBricksLeavesEmptyDomains) {
    const brick::BrickSet set = latticeSet({Coord(0, 0, 0), Coord(1, 0, 0)});
    const distributed::KdTree tree(set, 5);
    int empty = 0;
    for (int r = 0; r < 5; ++r)
        empty += tree.bricks(r) == 0;
    EXPECT_EQ(empty, 3);
}

// Domains are disjoint boxes of keys. A ray moves away from the eye's brick on every axis (or,
// orthographic, along its direction; docs/ARCHITECTURE.md, "Front to back"), so it cannot go
// from domain q to domain r when a plane between them has r on the eye's side. The order is
// right when that holds for every r before q.
TEST(KdTree, VisibilityOrderPutsTheEyesSideOfEveryCutFirst) {
    const unsigned seed = std::random_device{}();
    std::printf("seed %u\n", seed);
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 200; ++trial) {
        const int ranks = 2 + trial % 7;
        const brick::BrickSet set = latticeSet(randomKeys(rng, 60, 3));
        const distributed::KdTree tree(set, ranks);
        std::uniform_real_distribution<double> u(-200.0, 200.0);
        render::FrameGeometry g;
        g.orthographic = trial % 2 == 1;
        g.origin = Coord(0);
        g.ou = g.ov = g.du = g.dv = openvdb::Vec3d(0.0);
        // A perspective eye or an orthographic direction, through the frame's own ray model.
        const openvdb::Vec3d point(u(rng), u(rng), u(rng));
        for (int a = 0; a < 3; ++a) {
            g.o0[a] = g.orthographic ? 0.0 : point[a];
            g.d0[a] = g.orthographic ? point[a] : 1.0;
        }
        const std::vector<int> order = tree.visibilityOrder(g, set.layout);
        ASSERT_EQ(order.size(), static_cast<std::size_t>(ranks));
        std::vector<int> position(ranks);
        for (int i = 0; i < ranks; ++i)
            position[order[i]] = i;
        const openvdb::Vec3d eye = distributed::floatEye(g);
        const openvdb::Vec3d dir = distributed::floatDirection(g);
        for (int r = 0; r < ranks; ++r) {
            for (int q = 0; q < ranks; ++q) {
                if (position[r] >= position[q])
                    continue;
                bool separated = false;
                for (int a = 0; a < 3; ++a) {
                    const int rLo = tree.domainLo(r)[a], rHi = tree.domainHi(r)[a];
                    const int qLo = tree.domainLo(q)[a], qHi = tree.domainHi(q)[a];
                    if (g.orthographic) {
                        separated |= (rHi <= qLo && dir[a] >= 0) || (rLo >= qHi && dir[a] <= 0);
                    } else {
                        const double e = std::floor(eye[a] / set.layout.size);
                        separated |= (rHi <= qLo && e < qLo) || (rLo >= qHi && e >= qHi);
                    }
                }
                EXPECT_TRUE(separated) << "trial " << trial << ": rank " << r << " before " << q;
            }
        }
    }
}

TEST(KdTree, IsoShellKeepsOnlyBricksOfEarlierRanks) {
    std::mt19937 rng(3);
    const brick::BrickSet set = latticeSet(randomKeys(rng, 200, 4));
    const distributed::KdTree tree(set, 4);
    const std::vector<int> order{2, 0, 3, 1};
    for (int r = 0; r < 4; ++r) {
        brick::BrickSet mine = set;
        distributed::keepDomain(mine, tree, r, order, 1);
        const int pos = static_cast<int>(std::find(order.begin(), order.end(), r) - order.begin());
        std::uint64_t own = 0;
        for (const Coord& k : mine.keys) {
            if (tree.contains(r, k)) {
                ++own;
                continue;
            }
            int owner = 0;
            while (!tree.contains(owner, k))
                ++owner;
            const int ownerPos =
                static_cast<int>(std::find(order.begin(), order.end(), owner) - order.begin());
            EXPECT_LT(ownerPos, pos) << "rank " << r << " keeps " << k << " of a later rank";
        }
        EXPECT_EQ(own, tree.bricks(r));
        EXPECT_TRUE(std::is_sorted(mine.keys.begin(), mine.keys.end()));
    }
}

namespace {
// One process's accumulation of a ray's dvr segments, with the kernels' compositing.
void accumulate(float* px, const std::vector<std::array<float, 5>>& segments, float tauMax) {
    for (const auto& s : segments) {
        if (px[3] > tauMax)
            return;
        const float rgbs[4] = {s[0], s[1], s[2], s[3]};
        mc_composite(px, &px[4], rgbs, s[4]);
    }
}
}  // namespace

TEST(Composite, DvrOverEqualsOneAccumulationWithinRounding) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    double worst = 0.0;
    for (int trial = 0; trial < 2000; ++trial) {
        std::vector<std::array<float, 5>> front, back;
        for (int i = 0; i < 20; ++i)
            front.push_back({u(rng), u(rng), u(rng), 0.1f * u(rng), 1.0f});
        for (int i = 0; i < 20; ++i)
            back.push_back({u(rng), u(rng), u(rng), 0.1f * u(rng), 1.0f});
        const float tauMax = INFINITY;  // --cutoff 0
        float one[8] = {}, f[8] = {}, b[8] = {};
        accumulate(one, front, tauMax);
        accumulate(one, back, tauMax);
        accumulate(f, front, tauMax);
        accumulate(b, back, tauMax);
        distributed::compositeOver({render::RenderMode::Dvr, tauMax}, f, b, 1);
        for (int c = 0; c < 4; ++c)
            worst = std::max(worst, std::abs(static_cast<double>(one[c]) - b[c]));
    }
    EXPECT_LT(worst, 2e-6);
}

TEST(Composite, DvrFrontPastTheCutoffHidesTheBack) {
    float f[8] = {0.5f, 0.4f, 0.3f, 7.5f, 0, 2.0f, 1.0f, 0};
    float b[8] = {0.9f, 0.9f, 0.9f, 3.0f, 0, 9.0f, 1.0f, 0};
    distributed::compositeOver({render::RenderMode::Dvr, 6.9f}, f, b, 1);
    for (int c = 0; c < 8; ++c)
        EXPECT_EQ(b[c], f[c]) << c;
}

TEST(Composite, MipKeepsTheFirstOfEqualMaximaAndTheLargest) {
    const distributed::CompositeRule rule{render::RenderMode::Mip, INFINITY};
    float f[8] = {1, 1, 1, 1, 0, 3.0f, 1.0f, 0.5f};
    float b[8] = {2, 2, 2, 2, 0, 5.0f, 1.0f, 0.5f};
    distributed::compositeOver(rule, f, b, 1);
    EXPECT_EQ(b[5], 3.0f) << "equal maxima: the front's (the first sample) stays";
    float f2[8] = {1, 1, 1, 1, 0, 3.0f, 1.0f, 0.5f};
    float b2[8] = {2, 2, 2, 2, 0, 5.0f, 1.0f, 0.75f};
    distributed::compositeOver(rule, f2, b2, 1);
    EXPECT_EQ(b2[5], 5.0f);
    EXPECT_EQ(b2[7], 0.75f);
    float f3[8] = {};  // no sample in front
    float b3[8] = {2, 2, 2, 2, 0, 5.0f, 1.0f, -0.25f};
    distributed::compositeOver(rule, f3, b3, 1);
    EXPECT_EQ(b3[7], -0.25f);
}

TEST(Composite, IsoTakesTheFrontHit) {
    const distributed::CompositeRule rule{render::RenderMode::Iso, 0.5f};
    float f[8] = {0.2f, 0.3f, 0.4f, 1.0f, 0, 4.0f, 1.0f, 0};
    float b[8] = {0.9f, 0.9f, 0.9f, 1.0f, 0, 8.0f, 1.0f, 0};
    distributed::compositeOver(rule, f, b, 1);
    EXPECT_EQ(b[5], 4.0f);
    float f2[8] = {0.1f, 0.1f, 0.1f, 0.0f, 12.0f, 0, 1.0f, 0.2f};  // no hit in front
    float b2[8] = {0.9f, 0.9f, 0.9f, 1.0f, 0, 8.0f, 1.0f, 0};
    distributed::compositeOver(rule, f2, b2, 1);
    EXPECT_EQ(b2[5], 8.0f);
    EXPECT_EQ(b2[3], 1.0f);
}

// Each rank its device: with several GPUs the node-local ranks take them round robin, in the
// order the devices are listed (CPU devices left out); one GPU or none, or a --device given,
// and every rank takes what one process would.
TEST(RankDevice, NodeLocalRanksTakeTheGpusRoundRobin) {
    const std::vector<std::string> mixed = {"cpu", "gpu", "gpu", "accelerator", "gpu"};
    const char* expected[] = {"1", "2", "4", "1", "2", "4"};
    for (int local = 0; local < 6; ++local)
        EXPECT_EQ(distributed::rankDeviceSelector("", mixed, local), expected[local]) << local;
    EXPECT_EQ(distributed::rankDeviceSelector("cpu", mixed, 2), "cpu");
    EXPECT_EQ(distributed::rankDeviceSelector("0", mixed, 1), "0");
    EXPECT_EQ(distributed::rankDeviceSelector("", {"cpu", "gpu"}, 3), "");
    EXPECT_EQ(distributed::rankDeviceSelector("", {"cpu"}, 1), "");
    EXPECT_EQ(distributed::rankDeviceSelector("", {}, 0), "");
}
