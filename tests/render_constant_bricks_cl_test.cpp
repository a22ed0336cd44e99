// Constant bricks on the device: bricks whose voxels are one value render from a slot shared
// by that value, neither extracted nor uploaded, and the image is the same bit for bit as
// with every brick extracted and as the unbricked render; transparent ones stay culled.
#include "io/grid_source.h"
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>

#include <cmath>

using namespace vdbmarch;

namespace {
// Big tiles of one value (a filled cube), a cube of 0 (transparent) inside it, uniform leaves
// (set voxel by voxel) and a noisy region, all inside [4, 155]^3.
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
    return grid;
}

render::RenderSettings settings(filters::FilterKind filter, bool constant, int brick) {
    render::RenderSettings s;
    s.filter = filter;
    s.constantBricks = constant;
    s.brickSize = brick;
    s.camera.width = 45;
    s.camera.height = 37;
    s.camera.translate = openvdb::Vec3d(260, 210, 330);
    s.camera.lookat = openvdb::Vec3d(80, 80, 80);
    s.densityScale = 0.01;  // light through the whole cube: its inner bricks are not occluded
    return s;
}

io::Image renderOnce(const openvdb::FloatGrid& grid,
                     const render::RenderSettings& s,
                     render::RenderStats& stats) {
    return render::renderFrame(grid, s, *test::openclContext(), *test::programCache(), stats);
}

void expectSame(const io::Image& a, const io::Image& b, const std::string& what) {
    ASSERT_EQ(a.rgba.size(), b.rgba.size()) << what;
    EXPECT_TRUE(a.rgba == b.rgba) << what << ": " << test::describe(test::compareImages(a, b));
    EXPECT_TRUE(a.depth == b.depth) << what << ": depth differs";
}
}  // namespace

TEST(ConstantBricks, SameImageWithAndWithoutAndUnbricked) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = tiledGrid();
    for (const auto& f : filters::allFilters()) {
        render::RenderStats on, off, whole;
        const io::Image withConstant = renderOnce(*grid, settings(f.kind, true, 16), on);
        const io::Image without = renderOnce(*grid, settings(f.kind, false, 16), off);
        const io::Image unbricked = renderOnce(*grid, settings(f.kind, true, 256), whole);
        ASSERT_EQ(whole.bricksTotal, 1u) << f.name;
        EXPECT_EQ(whole.bricksConstant, 0u) << f.name;
        EXPECT_GT(on.bricksConstant, 20u) << f.name;
        EXPECT_EQ(off.bricksConstant, 0u) << f.name;
        EXPECT_EQ(on.bricksRendered, off.bricksRendered) << f.name;
        // Without the feature constant bricks are extracted, those culled as transparent too.
        EXPECT_LE(on.bricksExtracted + on.bricksConstant, off.bricksExtracted) << f.name;
        EXPECT_EQ(on.bricksUploaded + on.bricksConstant, off.bricksUploaded) << f.name;
        EXPECT_EQ(on.bricksCulledTransparent, off.bricksCulledTransparent) << f.name;
        EXPECT_GT(on.bricksCulledTransparent, 0u) << f.name << ": the cube of 0 is transparent";
        EXPECT_EQ(on.samples, off.samples) << f.name;
        expectSame(withConstant, without, std::string(f.name) + ": with against without");
        expectSame(withConstant, unbricked, std::string(f.name) + ": against unbricked");
    }
}

TEST(ConstantBricks, OtherModesAndPathsGiveTheSameImage) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = tiledGrid();
    for (render::RenderMode mode : {render::RenderMode::Mip, render::RenderMode::Iso}) {
        for (device::Path path :
             {device::Path::Direct, device::Path::Lockstep, device::Path::March}) {
            render::RenderSettings a = settings(filters::FilterKind::CatmullRom, true, 16);
            a.mode = mode;
            a.isovalue = 0.5;
            a.path = path;
            render::RenderSettings b = a;
            b.constantBricks = false;
            render::RenderStats sa, sb;
            const io::Image ia = renderOnce(*grid, a, sa);
            const io::Image ib = renderOnce(*grid, b, sb);
            EXPECT_GT(sa.bricksConstant, 0u);
            expectSame(ia, ib,
                       std::string("mode ") + std::to_string(static_cast<int>(mode)) + " path " +
                           device::pathName(path));
        }
    }
}

TEST(ConstantBricks, UploadFewerBytesAndShareSlotsInASmallPool) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = tiledGrid();
    const std::uint64_t slotBytes = 19ull * 19 * 19 * sizeof(float);  // 16 + halo 1 + 2 (cubic)
    render::RenderStats on, off;
    const auto f = filters::FilterKind::CatmullRom;
    const io::Image a = renderOnce(*grid, settings(f, true, 16), on);
    const io::Image b = renderOnce(*grid, settings(f, false, 16), off);
    ASSERT_GT(on.bricksConstant, 0u);
    EXPECT_EQ(off.bytesUploaded, off.bricksUploaded * slotBytes);
    EXPECT_EQ(on.bytesUploaded, on.bricksUploaded * slotBytes);
    EXPECT_EQ(on.bricksUploaded + on.bricksConstant, off.bricksUploaded);
    EXPECT_LT(on.bytesUploaded, off.bytesUploaded);
    // The constant bricks take one slot a value: the pool holds fewer bricks at its peak.
    EXPECT_LT(on.peakPoolBytes, off.peakPoolBytes);
    expectSame(a, b, "fresh pools");

    // A pool of a few slots: the shared slots are evicted and filled again, and the image
    // stays the same.
    const render::FramePlan plan = render::planFrame(*grid, settings(f, true, 16));
    const std::uint64_t reserve = render::frameReserveBytes(45, 37, 8, plan.tf.table.size());
    for (std::uint64_t slots : {2ull, 5ull}) {
        render::RenderSettings s = settings(f, true, 16);
        s.deviceMemory = reserve + slots * (slotBytes + sizeof(McBrick));
        render::RenderStats small;
        const io::Image c = renderOnce(*grid, s, small);
        EXPECT_EQ(small.poolSlots, slots);
        EXPECT_GT(small.batches, 2u);
        expectSame(a, c, std::to_string(slots) + " slots");
    }
}

TEST(ConstantBricks, DelayedLoadingFindsTheTilesAndRendersTheSameImage) {
    MC_REQUIRE_OPENCL();
    test::TempDir dir;
    const std::string file = dir.file("tiles.vdb");
    openvdb::FloatGrid::Ptr grid = tiledGrid();
    grid->setName("density");
    openvdb::io::File(file).write({grid});
    render::RenderSettings s = settings(filters::FilterKind::Trilinear, true, 16);
    s.hostMemory = 64ull << 20;
    io::GridSource source = io::GridSource::openDelayed(file, "density");
    device::ProgramCache& programs = *test::programCache();
    render::Renderer renderer(*test::openclContext(), programs);
    render::RenderStats delayed, inCoreOff, inCoreOn;
    const io::Image a = renderer.render(source, s, delayed);
    const io::Image b =
        renderOnce(*grid, settings(filters::FilterKind::Trilinear, false, 16), inCoreOff);
    renderOnce(*grid, settings(filters::FilterKind::Trilinear, true, 16), inCoreOn);
    EXPECT_GT(delayed.bricksConstant, 0u) << "no constant brick from the tiles";
    // The uniform leaves are not read to find constant bricks when loading is delayed.
    EXPECT_LT(delayed.bricksConstant, inCoreOn.bricksConstant);
    expectSame(a, b, "delayed loading with constant bricks against in core without");
}
