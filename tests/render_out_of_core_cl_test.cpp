// Out of core: a device pool of a few bricks, bricks resident across frames, occlusion culling
// and a host budget smaller than the file all give the in-core image, bit for bit.
#include "base/errors.h"
#include "io/grid_source.h"
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <filesystem>
#include <fstream>

using namespace vdbmarch;

namespace {

device::Context& context() {
    return *test::openclContext();
}
device::ProgramCache& programs() {
    return *test::programCache();
}

render::RenderSettings smallSettings() {
    render::RenderSettings s;
    s.camera.width = 61;  // not a multiple of the tile
    s.camera.height = 47;
    s.densityScale = 0.6;  // dense enough that rays stop inside the cloud
    s.brickSize = 16;
    return s;
}

/// Device bytes for a pool of exactly `slots` bricks for this grid and these settings.
std::uint64_t budgetForSlots(const openvdb::FloatGrid& grid,
                             const render::RenderSettings& s,
                             std::uint64_t slots) {
    const render::FramePlan plan = render::planFrame(grid, s);
    const std::uint64_t dim = s.brickSize + plan.filters.lo + plan.filters.hi;
    return render::frameReserveBytes(s.camera.width, s.camera.height, s.tile,
                                     plan.tf.table.size()) +
           slots * (dim * dim * dim * sizeof(float) + sizeof(McBrick));
}

io::Image renderOnce(const openvdb::FloatGrid& grid,
                     const render::RenderSettings& s,
                     render::RenderStats& stats) {
    return render::renderFrame(grid, s, context(), programs(), stats);
}

void expectSame(const io::Image& a, const io::Image& b, const std::string& what) {
    const test::ImageDiff d = test::compareImages(a, b);
    EXPECT_FALSE(d.nonFinite) << what;
    EXPECT_EQ(d.maxAbs, 0.0) << what << ": " << test::describe(d);
}

}  // namespace

TEST(OutOfCore, PoolOfAFewBricksGivesTheInCoreImageForEveryPathAndFilter) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(48, 5);
    for (const auto& f : filters::allFilters()) {
        for (device::Path path :
             {device::Path::Direct, device::Path::Lockstep, device::Path::March}) {
            render::RenderSettings s = smallSettings();
            s.filter = f.kind;
            s.path = path;
            const std::string what = f.name + std::string(" ") + device::pathName(path);
            render::RenderStats inCore, pooled;
            const io::Image whole = renderOnce(*grid, s, inCore);
            ASSERT_GT(inCore.bricksRendered, 6u) << what;
            s.deviceMemory = budgetForSlots(*grid, s, 3);
            const io::Image streamed = renderOnce(*grid, s, pooled);
            EXPECT_EQ(pooled.poolSlots, 3u) << what;
            EXPECT_LE(pooled.peakPoolBytes, pooled.deviceBudgetBytes) << what;
            EXPECT_GT(pooled.batches, pooled.layers) << what << ": a layer exceeds the pool";
            EXPECT_EQ(pooled.bricksRendered, inCore.bricksRendered) << what;
            EXPECT_EQ(pooled.samples, inCore.samples) << what;
            expectSame(streamed, whole, what);
        }
    }
}

TEST(OutOfCore, BricksEightTimesTheDeviceBudgetStillRender) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(64, 2);
    render::RenderSettings s = smallSettings();
    s.filter = filters::FilterKind::CatmullRom;
    s.cutoff = 0.0;  // every brick is needed: no early termination
    render::RenderStats inCore, pooled;
    const io::Image whole = renderOnce(*grid, s, inCore);
    const std::uint64_t brickBytes = inCore.bytesUploaded;
    ASSERT_GT(brickBytes, 0u);
    const std::uint64_t slots = std::max<std::uint64_t>(1, inCore.bricksUploaded / 8);
    s.deviceMemory = budgetForSlots(*grid, s, slots);
    const io::Image streamed = renderOnce(*grid, s, pooled);
    EXPECT_LE(pooled.peakPoolBytes * 8, brickBytes) << "the pool holds an eighth of the bricks";
    EXPECT_EQ(pooled.bricksUploaded, inCore.bricksUploaded) << "each needed brick once";
    EXPECT_EQ(pooled.bytesUploaded, inCore.bytesUploaded);
    expectSame(streamed, whole, "1/8 pool");
}

TEST(OutOfCore, ASecondFrameOfTheSameViewUploadsNothing) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(48, 9);
    io::GridSource source(grid);
    render::Renderer renderer(context(), programs());
    render::RenderSettings a = smallSettings();
    a.camera.translate = openvdb::Vec3d(0, 0, 150);
    a.camera.lookat = openvdb::Vec3d(0, 0, 0);
    render::RenderSettings b = a;
    b.camera.translate = openvdb::Vec3d(150, 0, 0);

    render::RenderStats first, second, rotated, fresh, back;
    const io::Image img1 = renderer.render(source, a, first);
    ASSERT_GT(first.bricksUploaded, 0u);
    const io::Image img2 = renderer.render(source, a, second);
    EXPECT_EQ(second.bricksUploaded, 0u);
    EXPECT_EQ(second.bytesUploaded, 0u);
    EXPECT_EQ(second.bricksExtracted, 0u) << "ranges of resident bricks are remembered";
    EXPECT_EQ(second.bricksReused, first.bricksRendered);
    EXPECT_EQ(second.samples, first.samples);
    expectSame(img2, img1, "second frame");

    // A rotated view uploads only what it lacks: some bricks come from the pool.
    const io::Image imgB = renderer.render(source, b, rotated);
    renderOnce(*grid, b, fresh);
    EXPECT_EQ(rotated.bricksRendered, fresh.bricksRendered);
    EXPECT_EQ(rotated.bricksUploaded + rotated.bricksReused, rotated.bricksRendered);
    EXPECT_GT(rotated.bricksReused, 0u);
    EXPECT_LT(rotated.bricksUploaded, fresh.bricksUploaded);
    render::RenderStats freshB;
    expectSame(imgB, renderOnce(*grid, b, freshB), "rotated frame");

    // The pool holds both views: going back uploads nothing.
    renderer.render(source, a, back);
    EXPECT_EQ(back.bricksUploaded, 0u);
}

TEST(OutOfCore, AFrameThatKeepsNoBricksFreesThePoolAndTheNextRefillsIt) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(48, 9);
    io::GridSource source(grid);
    render::Renderer renderer(context(), programs());
    render::RenderSettings last = smallSettings();
    last.keepBricks = false;

    render::RenderStats first, second;
    const io::Image img1 = renderer.render(source, last, first);
    ASSERT_GT(first.bricksUploaded, 0u);
    // Nothing was kept: every brick the frame renders from its own voxels is uploaded again.
    const io::Image img2 = renderer.render(source, last, second);
    EXPECT_EQ(second.bricksReused, 0u);
    EXPECT_EQ(second.bricksUploaded, first.bricksUploaded);
    EXPECT_EQ(second.bricksRendered, first.bricksRendered);
    EXPECT_EQ(second.samples, first.samples);
    expectSame(img2, img1, "the frame after one that kept no bricks");
    render::RenderStats fresh;
    expectSame(img1, renderOnce(*grid, smallSettings(), fresh), "a fresh renderer's frame");

    // The last frame of a run that kept its bricks (a turntable's): the same pool, so the
    // bricks of the frame before are reused; then it is freed.
    render::RenderStats kept, lastOfRun, after;
    renderer.render(source, smallSettings(), kept);
    const io::Image imgLast = renderer.render(source, last, lastOfRun);
    EXPECT_EQ(lastOfRun.poolSlots, kept.poolSlots);
    EXPECT_EQ(lastOfRun.bricksReused, kept.bricksRendered);
    EXPECT_EQ(lastOfRun.bricksUploaded, 0u);
    expectSame(imgLast, img1, "the last frame of a run");
    renderer.render(source, last, after);
    EXPECT_EQ(after.bricksReused, 0u);
}

TEST(OutOfCore, AnOpaqueWallHidesTheBricksBehindIt) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    // The wall (nearer the camera) covers the view; the block behind it is 2x2x2 bricks.
    g->tree().fill(openvdb::CoordBBox(openvdb::Coord(-48, -48, 40), openvdb::Coord(47, 47, 55)),
                   1.0f, true);
    const openvdb::CoordBBox block(openvdb::Coord(-16, -16, -40), openvdb::Coord(15, 15, -9));
    g->tree().fill(block, 0.5f, true);
    for (bool ortho : {true, false}) {
        render::RenderSettings s = smallSettings();
        s.densityScale = 1.0;  // 16 voxels of wall: optical depth 16, far past the cutoff
        s.camera.orthographic = ortho;
        s.camera.translate = openvdb::Vec3d(0, 0, ortho ? 200 : 160);
        s.camera.lookat = openvdb::Vec3d(0, 0, 0);
        s.camera.frame = 60.0;
        s.camera.fovDegrees = 20.0;
        render::RenderStats culled, all;
        const io::Image a = renderOnce(*g, s, culled);
        s.cullOccluded = false;
        const io::Image b = renderOnce(*g, s, all);
        const std::string what = ortho ? "ortho" : "persp";
        // The block's bricks (8, plus halo neighbours) are never uploaded.
        EXPECT_GE(culled.bricksCulledOccluded, 8u) << what;
        // Every brick is uploaded, read from a shared constant slot, or culled as occluded.
        EXPECT_EQ(culled.bricksUploaded + culled.bricksConstant + culled.bricksCulledOccluded,
                  all.bricksUploaded + all.bricksConstant)
            << what;
        EXPECT_LT(culled.workGroups, all.workGroups) << what;
        EXPECT_EQ(culled.samples, all.samples) << what << ": stopped rays take no samples";
        EXPECT_EQ(all.bricksCulledOccluded, 0u);
        expectSame(a, b, what);
    }
}

// The cells' ranges of a brick stay with its pool slot: a brick reused from the pool still
// leaves out its transparent cells (brick::ownedCellsWhere).
TEST(OutOfCore, ResidentBricksStillLeaveOutTheirTransparentCells) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    openvdb::FloatGrid::Ptr grid = test::makeGrid<openvdb::FloatGrid>(0.0f);
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(-24), openvdb::Coord(23)), 0.2f, true);
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(2, -20, 5), openvdb::Coord(13, -9, 16)),
                      0.8f, true);
    io::GridSource source(grid);
    render::Renderer renderer(context(), programs());
    render::RenderSettings s = smallSettings();
    s.brickSize = 32;
    test::TempDir dir;
    s.transfer = dir.file("tf.txt");
    {
        std::ofstream tf(s.transfer);
        tf << "# transparent below 0.5\n0 1 1 1 0\n0.5 1 1 1 0\n0.6 1 0.5 0.2 0.5\n1 1 1 1 1\n";
    }
    s.camera.translate = openvdb::Vec3d(60, 45, 80);
    s.camera.lookat = openvdb::Vec3d(0, 0, 0);
    render::RenderStats first, second, all;
    const io::Image a = renderer.render(source, s, first);
    const io::Image b = renderer.render(source, s, second);
    EXPECT_EQ(second.bricksUploaded, 0u);
    EXPECT_EQ(second.bricksReused, first.bricksRendered);
    EXPECT_EQ(second.samples, first.samples);
    s.cullTransparent = false;
    const io::Image c = renderOnce(*grid, s, all);
    EXPECT_LT(first.samples, all.samples) << "a rendered brick has transparent cells";
    expectSame(b, a, "second frame");
    expectSame(a, c, "unculled");
}

TEST(OutOfCore, AFileLargerThanTheHostBudgetRenders) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    test::TempDir dir;
    const std::string path = dir.file("cloud.vdb");
    {
        openvdb::FloatGrid::Ptr dense = samples::makeMarschnerLobb(96);  // every voxel active
        dense->setName("density");
        openvdb::io::File file(path);
        file.write({dense});
    }
    const std::uint64_t fileBytes = std::filesystem::file_size(path);
    const openvdb::FloatGrid::Ptr whole = io::readFloatGrid(path, "");
    const std::uint64_t gridBytes = whole->memUsage();

    render::RenderSettings s = smallSettings();
    s.filter = filters::FilterKind::BSpline;
    render::RenderStats inCore, budgeted;
    const io::Image reference = renderOnce(*whole, s, inCore);

    io::GridSource source = io::GridSource::openDelayed(path, "");
    EXPECT_LT(source.baseBytes(), gridBytes / 4) << "delayed loading reads the topology only";
    s.hostMemory = std::min(fileBytes, gridBytes) / 3;
    render::Renderer renderer(context(), programs());
    const io::Image img = renderer.render(source, s, budgeted);
    EXPECT_LE(budgeted.peakHostBytes, s.hostMemory);
    EXPECT_GT(budgeted.gridReleases, 0u);
    EXPECT_EQ(budgeted.bricksRendered, inCore.bricksRendered);
    expectSame(img, reference, "host budget of a third of the file");
}

TEST(OutOfCore, BudgetsTooSmallAreRefusedWithTheSmallestThatWorks) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(32, 1);
    render::RenderSettings s = smallSettings();
    const std::uint64_t smallest = budgetForSlots(*grid, s, 1);
    s.deviceMemory = smallest - 1;
    render::RenderStats stats;
    try {
        renderOnce(*grid, s, stats);
        ADD_FAILURE() << "a device budget below one brick was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--device-memory"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("at least"), std::string::npos) << e.what();
    }
    s.deviceMemory = smallest;
    const io::Image one = renderOnce(*grid, s, stats);
    EXPECT_EQ(stats.poolSlots, 1u);
    s.deviceMemory = 0;
    render::RenderStats inCore;
    expectSame(one, renderOnce(*grid, s, inCore), "pool of one brick");

    s.hostMemory = 1024;
    try {
        renderOnce(*grid, s, stats);
        ADD_FAILURE() << "a host budget below one brick was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("--host-memory"), std::string::npos) << e.what();
    }
}
