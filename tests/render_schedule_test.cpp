// The schedule of a frame on the host alone (render/schedule.h), without OpenCL: the bricks in
// view and their layers, the device and host budgets against their closed forms, batches that
// fit the pool, the work lists and the host budget, the culling decisions, and the routing of
// tiles to the kernel paths.
#include "base/errors.h"
#include "render/plan.h"
#include "render/schedule.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <set>
#include <tuple>

using namespace vdbmarch;
using render::PixelRect;

namespace {

TEST(Schedule, SelectsTheBricksInViewInLayersThatCoverEachOnce) {
    const openvdb::FloatGrid::Ptr grid = samples::makeFogSphere(30.0);
    render::RenderSettings s;
    s.camera.width = 64;
    s.camera.height = 48;
    for (int view = 0; view < 2; ++view) {
        // The whole sphere, then a close view that sees part of it.
        if (view == 1) {
            s.camera.translate = openvdb::Vec3d(0, 0, 40);
            s.camera.lookat = openvdb::Vec3d(25, 0, 0);
            s.camera.fovDegrees = 20;
        }
        const render::FramePlan plan = render::planFrame(*grid, s);
        const brick::BrickLayout layout = brick::anchoredLayout(*grid, 16, 0, 1);
        const render::BrickSelection sel =
            render::selectBricks(*grid, layout, plan.camera, plan.geometry);
        ASSERT_GT(sel.set.keys.size(), 8u);
        std::set<std::uint32_t> seen;
        for (const auto& l : sel.layers)
            for (auto b : l)
                EXPECT_TRUE(seen.insert(b).second) << "brick " << b << " in two layers";
        EXPECT_EQ(seen.size(), sel.visible.size());
        ASSERT_EQ(sel.rects.size(), sel.visible.size());
        ASSERT_EQ(sel.visibleSet.keys.size(), sel.visible.size());
        for (std::size_t i = 0; i < sel.visible.size(); ++i) {
            EXPECT_FALSE(sel.rects[i].empty());
            EXPECT_EQ(sel.visibleSet.keys[i], sel.set.keys[sel.visible[i]]);
        }
        // Every brick left out is out of view: brickPixels gives it no pixel.
        std::set<std::uint32_t> visible(sel.visible.begin(), sel.visible.end());
        std::size_t culled = 0;
        for (std::uint32_t i = 0; i < sel.set.keys.size(); ++i) {
            if (visible.count(i))
                continue;
            ++culled;
            EXPECT_TRUE(render::brickPixels(plan.camera, grid->transform(), plan.geometry,
                                            sel.set.ownedCells(sel.set.keys[i]))
                            .empty());
        }
        if (view == 0)
            EXPECT_EQ(culled, 0u) << "the framed sphere is in view whole";
        else
            EXPECT_GT(culled, 0u) << "the close view sees part of the sphere";
    }
}

TEST(Schedule, DeviceBudgetMatchesItsClosedForm) {
    device::DeviceInfo info;
    info.globalMemoryBytes = 1ull << 30;
    const brick::BrickLayout layout{32, 1, 2};
    const std::uint64_t slot = 35ull * 35 * 35 * 4, perSlot = slot + sizeof(McBrick);
    const std::uint64_t frame = device::frameDeviceBytes(100, 80, 8, 1024);
    const std::uint64_t work = std::max<std::uint64_t>(64 << 10, 2 * 13 * 10 * sizeof(McWork));
    for (std::uint64_t budget :
         std::vector<std::uint64_t>{64ull << 20, 0, frame + work + perSlot, 3ull << 20}) {
        const render::DeviceBudget b =
            render::planDeviceBudget(budget, info, 100, 80, 8, 1024, layout, 1000);
        const std::uint64_t total = budget > 0 ? budget : (1ull << 30) / 4 * 3;
        EXPECT_EQ(b.budgetBytes, total);
        EXPECT_EQ(b.slotBytes, slot);
        EXPECT_EQ(b.frameBytes, frame);
        EXPECT_EQ(b.workReserveBytes, work);
        EXPECT_EQ(b.poolSlots, std::min<std::uint64_t>((total - frame - work) / perSlot, 1000));
        EXPECT_LE(b.frameBytes + b.workReserveBytes + b.poolSlots * perSlot, total);
    }
    // Never more slots than bricks; a pool of one for an empty frame.
    EXPECT_EQ(render::planDeviceBudget(0, info, 100, 80, 8, 1024, layout, 5).poolSlots, 5u);
    EXPECT_EQ(render::planDeviceBudget(0, info, 100, 80, 8, 1024, layout, 0).poolSlots, 1u);
    // Too small a budget names the option; a brick over the largest buffer names --brick.
    try {
        render::planDeviceBudget(frame + work + perSlot - 1, info, 100, 80, 8, 1024, layout, 10);
        ADD_FAILURE() << "a budget one byte short was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--device-memory"), std::string::npos) << e.what();
    }
    info.maxAllocBytes = slot - 1;
    EXPECT_THROW(render::planDeviceBudget(0, info, 100, 80, 8, 1024, layout, 10), InputError);
    info.maxAllocBytes = 3 * slot;
    EXPECT_EQ(render::planDeviceBudget(0, info, 100, 80, 8, 1024, layout, 10).poolSlots, 3u);
}

TEST(Schedule, HostBatchIsWhatTheBudgetHoldsBesideTheGrid) {
    EXPECT_EQ(render::hostBatchBricks(0, 1000, false, 100, 0),
              std::numeric_limits<std::size_t>::max());
    EXPECT_EQ(render::hostBatchBricks(1000 + 350, 1000, true, 100, 10), 3u);
    EXPECT_EQ(render::hostBatchBricks(1000 + 110, 1000, true, 100, 10), 1u);
    try {
        render::hostBatchBricks(1000 + 109, 1000, true, 100, 10);
        ADD_FAILURE() << "a host budget short of one brick was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--host-memory"), std::string::npos) << e.what();
    }
}

void batchesTakeTheCandidatesInOrderWithinEveryLimit(unsigned seed) {
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 200; ++trial) {
        std::uniform_int_distribution<int> count(0, 40), w(0, 9), lim(1, 12);
        std::vector<std::uint32_t> candidates(count(rng));
        std::vector<bool> resident;
        std::vector<std::uint64_t> work;
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            candidates[i] = static_cast<std::uint32_t>(3 * i + 1);
        }
        for (std::size_t i = 0; i < 3 * candidates.size() + 2; ++i) {
            resident.push_back(rng() % 2 == 0);
            work.push_back(static_cast<std::uint64_t>(w(rng)));
        }
        const render::BatchLimits limits{static_cast<std::uint32_t>(lim(rng)),
                                         static_cast<std::size_t>(lim(rng)),
                                         static_cast<std::uint64_t>(3 * lim(rng))};
        auto isResident = [&](std::uint32_t b) { return static_cast<bool>(resident[b]); };
        auto workOf = [&](std::uint32_t b) { return work[b]; };
        std::size_t next = 0;
        std::vector<std::uint32_t> all;
        while (next < candidates.size()) {
            const std::size_t from = next;
            const render::Batch batch =
                render::nextBatch(candidates, next, limits, isResident, workOf);
            SCOPED_TRACE("seed " + std::to_string(seed) + " trial " + std::to_string(trial));
            ASSERT_FALSE(batch.bricks.empty());
            ASSERT_EQ(next, from + batch.bricks.size());
            std::uint64_t items = 0;
            std::vector<std::uint32_t> extract;
            for (auto b : batch.bricks) {
                items += work[b];
                if (!resident[b])
                    extract.push_back(b);
                all.push_back(b);
            }
            EXPECT_EQ(batch.toExtract, extract);
            EXPECT_LE(batch.bricks.size(), limits.poolSlots);
            if (batch.bricks.size() > 1) {
                EXPECT_LE(items, limits.workItems);
                EXPECT_LE(extract.size(), limits.extractions);
            }
            // Full: the next candidate would have broken a limit.
            if (next < candidates.size()) {
                const std::uint32_t c = candidates[next];
                const bool fits = batch.bricks.size() < limits.poolSlots &&
                                  items + work[c] <= limits.workItems &&
                                  (resident[c] || extract.size() < limits.extractions);
                EXPECT_FALSE(fits) << "the batch stopped before a brick that fits";
            }
        }
        EXPECT_EQ(all, candidates);
    }
}

TEST(Schedule, BatchesTakeTheCandidatesInOrderWithinEveryLimit) {
    for (const unsigned seed : test::seeds({1, 2})) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        batchesTakeTheCandidatesInOrderWithinEveryLimit(seed);
    }
}

TEST(Schedule, TileFlagsVisitTheLiveTilesARectMeets) {
    render::TileFlags flags(37, 21, 8);  // 5 x 3 tiles, the last ones partial
    ASSERT_EQ(flags.count(), 15u);
    std::vector<std::uint8_t> stopped(15, 0);
    stopped[1 * 5 + 2] = 1;  // tile (16, 8)
    stopped[0] = 1;
    flags.assign(stopped);
    const PixelRect r{3, 5, 30, 17};  // tiles x 0..3, y 0..2
    std::set<std::pair<int, int>> got;
    flags.forLive(r, [&](int x, int y) { got.insert({x, y}); });
    std::set<std::pair<int, int>> want;
    for (int ty = 0; ty < 3; ++ty)
        for (int tx = 0; tx < 4; ++tx)
            if (!(tx == 0 && ty == 0) && !(tx == 2 && ty == 1))
                want.insert({8 * tx, 8 * ty});
    EXPECT_EQ(got, want);
    EXPECT_EQ(flags.live(r), want.size());
    EXPECT_EQ(flags.live(PixelRect{}), 0u);
}

TEST(Schedule, TransparentBricksAreThoseTheTransferFunctionGivesNoExtinction) {
    // The band of samples/tf_isoband.txt over [0, 1]: transparent below 0.44; where exactly is
    // read off the table.
    const render::TransferFunction tf =
        render::loadTransferFunction(std::string(MC_SOURCE_DIR) + "/samples/tf_isoband.txt",
                                     std::pair<double, double>{0, 1}, 1.0);
    double clear = 0.0;  // largest value whose whole range [0, v] has no sigma
    for (double v = 0.0; v <= 1.0; v += 1.0 / 1024) {
        if (tf.maxSigma(0.0, v) > 0.0)
            break;
        clear = v;
    }
    ASSERT_GT(clear, 0.4) << "the band is transparent below 0.44";
    const filters::FilterConfig tri =
        filters::configureFilters(filters::FilterKind::Trilinear, filters::Shading::None, false, 1);
    const filters::FilterConfig cr = filters::configureFilters(filters::FilterKind::CatmullRom,
                                                               filters::Shading::None, false, 1);
    const render::BrickCulling onTri(tf, tri, true), onCr(tf, cr, true), off(tf, tri, false);
    brick::BrickRange r;
    r.min = 0.0f;
    r.max = static_cast<float>(clear * 0.9);
    EXPECT_TRUE(onTri.transparent(r));
    EXPECT_FALSE(off.transparent(r)) << "culling off keeps every brick";
    r.nonFinite = true;
    EXPECT_FALSE(onTri.transparent(r)) << "a brick with NaN or Inf voxels is kept";
    r.nonFinite = false;
    // Catmull-Rom overshoots its data range: a range just under the threshold can reach it.
    r.min = static_cast<float>(clear * 0.5);
    r.max = static_cast<float>(clear * 0.999);
    EXPECT_TRUE(onTri.transparent(r));
    EXPECT_FALSE(onCr.transparent(r));
    r.max = static_cast<float>(std::min(1.0, clear + 0.1));
    EXPECT_FALSE(onTri.transparent(r));
}

TEST(Schedule, TilesAreRoutedToThePathsTheirRaysAndWindowsAllow) {
    const openvdb::FloatGrid::Ptr grid = samples::makeFogSphere(20.0);
    render::RenderSettings s;
    s.camera.width = 60;  // 8 x 8 tiles of 8, the last column partial
    s.camera.height = 64;
    s.camera.translate = openvdb::Vec3d(0, 0, 30);
    s.camera.lookat = openvdb::Vec3d(0, 0, 0);
    const render::FramePlan plan = render::planFrame(*grid, s);
    // Sampling along x for every tile: the rays of the tiles around the image's centre column
    // (x = 30) run both ways along x.
    render::FrameGeometry g = plan.geometry;
    std::fill(g.axes.begin(), g.axes.end(), std::uint8_t{0});
    const render::TileFlags flags(60, 64, 8);
    const PixelRect all{0, 0, 60, 64};
    const openvdb::Coord coreMin(-16, -16, -16);
    int bothWays = 0;
    for (int ty = 0; ty < 64; ty += 8)
        for (int tx = 0; tx < 60; tx += 8)
            bothWays += render::tileDirection(g, tx, ty, 8, g.axisAt(tx, ty)) == 0;
    ASSERT_GT(bothWays, 0);
    ASSERT_LT(bothWays, 64);
    render::TileRouting r;
    r.tile = 8;
    r.brickSize = 32;
    r.lo = 0;
    r.hi = 1;
    r.sideCap = 1000;
    auto routed = [&](render::TileRouting routing) {
        render::WorkLists w;
        render::routeTiles(g, routing, flags, all, 7, coreMin, w);
        std::size_t march = 0;
        for (const auto& [size, items] : w.march) {
            march += items.size();
            EXPECT_TRUE(size.first % 8 == 0 || size.first == routing.sideCap);
            EXPECT_TRUE(size.second % 8 == 0 || size.second == routing.sideCap);
        }
        EXPECT_EQ(w.tiles, 64u);
        EXPECT_EQ(w.direct.size() + w.lockstep.size() + march, 64u);
        for (const McWork& item : w.direct)
            EXPECT_EQ(item.brick, 7u);
        return std::make_tuple(w.direct.size(), w.lockstep.size(), march, w.fallback, w.wideDirect);
    };
    r.path = device::Path::Direct;
    EXPECT_EQ(routed(r), std::make_tuple(std::size_t{64}, std::size_t{0}, std::size_t{0},
                                         std::uint64_t{0}, std::uint64_t{0}));
    r.path = device::Path::Lockstep;
    const auto n = static_cast<std::size_t>(bothWays);
    EXPECT_EQ(routed(r),
              std::make_tuple(n, 64 - n, std::size_t{0}, std::uint64_t(n), std::uint64_t{0}));
    r.path = device::Path::March;
    EXPECT_EQ(routed(r),
              std::make_tuple(n, std::size_t{0}, 64 - n, std::uint64_t(n), std::uint64_t{0}));
    r.sideCap = 1;  // no window fits: march tiles fall back to lockstep
    EXPECT_EQ(routed(r),
              std::make_tuple(n, 64 - n, std::size_t{0}, std::uint64_t{64}, std::uint64_t{0}));
    r.sideCap = 1000;
    r.wideTilesDirect = true;
    r.wideWindow = 0;  // every window is wide: march tiles go to direct
    EXPECT_EQ(routed(r), std::make_tuple(std::size_t{64}, std::size_t{0}, std::size_t{0},
                                         std::uint64_t(n), std::uint64_t(64 - n)));
    // A stopped tile is not routed at all.
    render::TileFlags some(60, 64, 8);
    std::vector<std::uint8_t> stopped(64, 0);
    stopped[9] = 1;
    some.assign(stopped);
    render::WorkLists w;
    render::routeTiles(g, r, some, all, 0, coreMin, w);
    EXPECT_EQ(w.tiles, 63u);
}

}  // namespace
