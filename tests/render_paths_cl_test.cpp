// The three kernel paths take the same samples in the same order: their images must be equal
// bit for bit (direct == lockstep == march), for every filter, camera, brick size and step.
#include "base/errors.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cstdlib>
#include <iostream>
#include <random>
#include <string>

using namespace vdbmarch;

namespace {

io::Image renderWith(const openvdb::FloatGrid& grid,
                     render::RenderSettings s,
                     device::Path path,
                     render::RenderStats& stats) {
    s.path = path;
    return render::renderFrame(grid, s, *test::openclContext(), *test::programCache(), stats);
}

// Catmull-Rom, a 48x48 orthographic view `frame` world units across.
render::RenderSettings cubicOrthographic(double frame) {
    render::RenderSettings s;
    s.brickSize = test::kSeveralBricks;
    s.filter = filters::FilterKind::CatmullRom;
    s.camera.width = s.camera.height = 48;
    s.camera.orthographic = true;
    s.camera.frame = frame;
    return s;
}

void expectIdentical(const io::Image& a, const io::Image& b, const std::string& what) {
    const test::ImageDiff d = test::compareImages(a, b);
    EXPECT_EQ(d.maxAbs, 0.0) << what << ": " << test::describe(d);
    EXPECT_FALSE(d.nonFinite) << what;
}

void agreeBitForBitFromRandomViews(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(48, 5);
    const int bricks[] = {8, 16, 24, 32, 64};
    const double steps[] = {0.25, 0.5, 1.0, 1.25, 2.0};
    int view = 0;
    for (const auto& f : filters::allFilters()) {
        for (bool ortho : {false, true}) {
            for (int rep = 0; rep < 3; ++rep, ++view) {
                render::RenderSettings s;
                s.filter = f.kind;
                s.camera.width = 45 + view % 7;  // not tile multiples
                s.camera.height = 38 + view % 5;
                s.camera.orthographic = ortho;
                openvdb::Vec3d dir(u(rng), u(rng), u(rng));
                dir.normalize();
                const openvdb::Vec3d centre(24, 24, 24);
                s.camera.translate = centre + dir * (rep == 2 ? 30.0 : 80.0);  // rep 2: close up
                s.camera.lookat = centre;
                s.camera.frame = 50.0;
                s.brickSize = bricks[view % 5];
                s.step = steps[(view / 2) % 5];
                s.tile = rep == 1 ? 4 : 8;
                s.densityScale = 0.3;
                s.cutoff = 1e-3;
                const std::string what =
                    "seed " + std::to_string(seed) + " " + f.name + (ortho ? " ortho" : " persp") +
                    " B=" + std::to_string(s.brickSize) + " step " + std::to_string(s.step);
                render::RenderStats sd, sl, sm;
                const io::Image direct = renderWith(*grid, s, device::Path::Direct, sd);
                const io::Image lockstep = renderWith(*grid, s, device::Path::Lockstep, sl);
                const io::Image march = renderWith(*grid, s, device::Path::March, sm);
                expectIdentical(lockstep, direct, what + " lockstep");
                expectIdentical(march, direct, what + " march");
                // The copy layout this device does not use by default gives the same ring and
                // image (a CPU device checks the GPU's layout here and vice versa). Three filters
                // (each layout is another program build): Catmull-Rom, whose march both copies
                // slices and forms plane sums of the values; ambient occlusion, whose copies
                // also classify the voxels and whose plane sums are of their extinctions; and
                // bilateral, whose march filters slices of the ring.
                if (f.kind == filters::FilterKind::CatmullRom ||
                    f.kind == filters::FilterKind::AmbientOcclusion ||
                    f.kind == filters::FilterKind::Bilateral) {
                    render::RenderSettings other = s;
                    other.marchCopies = sm.marchCopies == "rows" ? device::MarchCopies::Elements
                                                                 : device::MarchCopies::Rows;
                    render::RenderStats so;
                    const io::Image marchOther = renderWith(*grid, other, device::Path::March, so);
                    expectIdentical(marchOther, direct,
                                    what + " march, " + so.marchCopies + " copies");
                    EXPECT_NE(so.marchCopies, sm.marchCopies) << what;
                    EXPECT_EQ(so.globalVoxelReads, sm.globalVoxelReads) << what;
                }
                EXPECT_EQ(sl.samples, sd.samples) << what;
                EXPECT_EQ(sm.samples, sd.samples) << what;
                EXPECT_GT(sd.samples, 0u) << what;
                EXPECT_EQ(sd.globalVoxelReads, sd.samples * f.taps() * f.taps() * f.taps()) << what;
                if (f.taps() >= 4) {
                    EXPECT_LT(sm.globalVoxelReads, sd.globalVoxelReads) << what;
                }
            }
        }
    }
}

TEST(KernelPaths, AgreeBitForBitFromRandomViews) {
    MC_REQUIRE_OPENCL();
    for (const unsigned seed : test::seeds({1})) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        agreeBitForBitFromRandomViews(seed);
    }
}

TEST(KernelPaths, TestOnlyFilterAgreesBitForBitAndWithTheReference) {
    MC_REQUIRE_OPENCL();
    // Mitchell-Netravali, added by the recipe of docs/ARCHITECTURE.md (its header and one row
    // of filters/filter_table_shared.h) and not offered by --filter: the three paths give the
    // same image bit for bit in every mode, in both copy layouts of the march, and the image
    // is the double-precision reference renderer's (which evaluates the same row's weights
    // straight from the VDB tree).
    const filters::FilterInfo& mitchell =
        filters::filterInfo(filters::FilterKind::MitchellNetravali);
    ASSERT_FALSE(mitchell.listed);
    ASSERT_TRUE(mitchell.separable);
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(40, 7);
    const openvdb::Vec3d eyes[] = {{75, 52, 90}, {-30, 18, 61}, {20, 95, -40}};
    const render::RenderMode modes[] = {render::RenderMode::Dvr, render::RenderMode::Mip,
                                        render::RenderMode::Iso};
    int view = 0;
    for (const openvdb::Vec3d& eye : eyes) {
        for (bool ortho : {false, true}) {
            for (render::RenderMode mode : modes) {
                render::RenderSettings s;
                s.filter = filters::FilterKind::MitchellNetravali;
                s.mode = mode;
                s.camera.width = 41 + view % 5;  // not tile multiples
                s.camera.height = 37 + view % 3;
                s.camera.orthographic = ortho;
                s.camera.translate = eye;
                s.camera.lookat = openvdb::Vec3d(20, 20, 20);
                s.camera.frame = 45.0;
                s.brickSize = 8 * (1 + view % 3);
                s.step = view % 2 ? 0.75 : 1.0;
                s.densityScale = 0.3;
                s.cutoff = 0.0;  // the reference takes every sample too
                const std::string what =
                    std::string(mitchell.name) + (ortho ? " ortho" : " persp") + " mode " +
                    std::to_string(static_cast<int>(mode)) + " B=" + std::to_string(s.brickSize);
                render::RenderStats sd, sl, sm, so;
                const io::Image direct = renderWith(*grid, s, device::Path::Direct, sd);
                const io::Image lockstep = renderWith(*grid, s, device::Path::Lockstep, sl);
                const io::Image march = renderWith(*grid, s, device::Path::March, sm);
                expectIdentical(lockstep, direct, what + " lockstep");
                expectIdentical(march, direct, what + " march");
                render::RenderSettings other = s;
                other.marchCopies = sm.marchCopies == "rows" ? device::MarchCopies::Elements
                                                             : device::MarchCopies::Rows;
                expectIdentical(renderWith(*grid, other, device::Path::March, so), direct,
                                what + " march, " + so.marchCopies + " copies");
                EXPECT_EQ(sm.samples, sd.samples) << what;
                EXPECT_GT(sd.samples, 0u) << what;
                if (mode != render::RenderMode::Iso) {  // iso reads a previous sample's taps too
                    EXPECT_EQ(sd.globalVoxelReads, sd.samples * 64u) << what;  // 4^3 taps
                }
                EXPECT_LT(sm.globalVoxelReads, sd.globalVoxelReads) << what;
                if (mode == render::RenderMode::Dvr) {
                    const test::ImageDiff d =
                        test::compareImages(direct, render::renderReferenceFrame(*grid, s));
                    EXPECT_FALSE(d.nonFinite) << what;
                    EXPECT_LE(d.maxAbs, 2e-4)
                        << what << " against the reference: " << test::describe(d);
                }
                ++view;
            }
        }
    }
}

TEST(KernelPaths, CombinedComponentsAgreeBitForBit) {
    MC_REQUIRE_OPENCL();
    // The march's local memory holds up to four parts at once: the ring of taps, the ring of
    // extinctions and the occlusion's plane sums, and the bilateral's filtered slices. Renders
    // that use them together (with the gradient's taps from the ring) give the direct image,
    // in both copy layouts, perspective and orthographic, for each occlusion radius.
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(40, 3);
    struct Combination {
        filters::FilterKind filter;
        filters::Shading shading;
        int aoRadius;
    };
    const Combination combinations[] = {
        {filters::FilterKind::Bilateral, filters::Shading::Phong, 1},
        {filters::FilterKind::Bilateral, filters::Shading::None, 3},
        {filters::FilterKind::FilteredGradient, filters::Shading::Auto, 2},
    };
    for (const Combination& c : combinations) {
        for (bool ortho : {false, true}) {
            render::RenderSettings s;
            s.filter = c.filter;
            s.shading = c.shading;
            s.ao = true;
            s.aoRadius = c.aoRadius;
            s.brickSize = 16;
            s.camera.width = 43;
            s.camera.height = 37;
            s.camera.orthographic = ortho;
            s.camera.translate = openvdb::Vec3d(55, 35, 80);
            s.camera.lookat = openvdb::Vec3d(20, 20, 20);
            s.camera.frame = 40.0;
            s.densityScale = 0.3;
            const std::string what = std::string(filters::filterInfo(c.filter).name) +
                                     " R=" + std::to_string(c.aoRadius) +
                                     (ortho ? " ortho" : " persp");
            render::RenderStats sd, sm, so;
            const io::Image direct = renderWith(*grid, s, device::Path::Direct, sd);
            const io::Image march = renderWith(*grid, s, device::Path::March, sm);
            expectIdentical(march, direct, what + " march");
            render::RenderSettings other = s;
            other.marchCopies = sm.marchCopies == "rows" ? device::MarchCopies::Elements
                                                         : device::MarchCopies::Rows;
            const io::Image marchOther = renderWith(*grid, other, device::Path::March, so);
            expectIdentical(marchOther, direct, what + " march, " + so.marchCopies + " copies");
            EXPECT_EQ(sm.samples, sd.samples) << what;
            EXPECT_GT(sd.samples, 0u) << what;
            EXPECT_LT(sm.globalVoxelReads, sd.globalVoxelReads) << what;
        }
    }
}

TEST(KernelPaths, MarchCutsGlobalReadsForCubicFilters) {
    MC_REQUIRE_OPENCL();
    // About one voxel per pixel, head-on: the cache should serve most taps.
    const openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(64);
    render::RenderSettings s;
    s.filter = filters::FilterKind::CatmullRom;
    s.camera.width = 64;
    s.camera.height = 64;
    s.camera.orthographic = true;
    s.camera.rotate = openvdb::Vec3d(20, 20, 0);
    s.camera.translate = openvdb::Vec3d(0.6, -0.6, 3.0);
    s.camera.frame = 2.0;
    s.brickSize = 32;
    s.cutoff = 0.0;
    render::RenderStats sd, sm;
    const io::Image direct = renderWith(*grid, s, device::Path::Direct, sd);
    const io::Image march = renderWith(*grid, s, device::Path::March, sm);
    expectIdentical(march, direct, "march");
    const double ratio = static_cast<double>(sd.globalVoxelReads) / sm.globalVoxelReads;
    std::cout << "reads direct " << sd.globalVoxelReads << " march " << sm.globalVoxelReads
              << " ratio " << ratio << "\n";
    EXPECT_GT(ratio, 8.0);
    EXPECT_EQ(sm.tilesFallback, 0u);
}

TEST(KernelPaths, MarchGroupLeavesWhenItsRaysHaveStopped) {
    MC_REQUIRE_OPENCL();
    // One brick along the view: in an opaque volume every ray stops a few voxels in, and the
    // march group stops loading slices then. Its counted loads fall far below those of a
    // transparent volume with the same bricks and windows; the image is still direct's.
    const openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(64);
    render::RenderSettings s = cubicOrthographic(2.0);
    s.camera.translate = openvdb::Vec3d(0.0, 0.0, 3.0);
    s.brickSize = 128;
    s.cutoff = 1e-3;
    s.cullOccluded = false;
    std::uint64_t reads[2] = {0, 0};
    for (int opaque = 0; opaque < 2; ++opaque) {
        s.densityScale = opaque ? 1000.0 : 1e-4;
        render::RenderStats sd, sm;
        const io::Image direct = renderWith(*grid, s, device::Path::Direct, sd);
        const io::Image march = renderWith(*grid, s, device::Path::March, sm);
        expectIdentical(march, direct, opaque ? "opaque" : "transparent");
        EXPECT_EQ(sm.bricksRendered, sd.bricksRendered);
        reads[opaque] = sm.globalVoxelReads;
    }
    std::cout << "march reads: transparent " << reads[0] << ", opaque " << reads[1] << "\n";
    // Measured: 3.7x fewer with the group leaving, 2.0x without (the transparent rays also take
    // every sample, and the few whose taps rounding puts outside the window read globally).
    EXPECT_LT(reads[1] * 3, reads[0]);
}

TEST(KernelPaths, AutoSendsWideMarchTilesToDirectWhereLocalMemoryIsRam) {
    MC_REQUIRE_OPENCL();
    // Catmull-Rom alone: auto's device rule picks march. Zoomed out (about four voxels a
    // pixel) a tile's window is many voxels a ray; on a device whose local memory is RAM those
    // tiles go to direct. Same image either way; an explicit --path march keeps every tile.
    const openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(64);
    render::RenderSettings s = cubicOrthographic(6.0);
    s.camera.rotate = openvdb::Vec3d(20, 20, 0);
    s.cutoff = 0.0;
    const bool ram = !test::openclContext()->info().localMemoryOnChip;
    render::RenderStats sa, sd, sm;
    const io::Image autoImage =
        render::renderFrame(*grid, s, *test::openclContext(), *test::programCache(), sa);
    const io::Image direct = renderWith(*grid, s, device::Path::Direct, sd);
    const io::Image march = renderWith(*grid, s, device::Path::March, sm);
    EXPECT_EQ(sa.path, "march");
    EXPECT_EQ(sa.pathSource, "device");
    expectIdentical(autoImage, direct, "auto, zoomed out");
    expectIdentical(march, direct, "march, zoomed out");
    EXPECT_EQ(sa.samples, sd.samples);
    std::cout << "zoomed out: tiles " << sa.tiles << ", wide to direct " << sa.tilesWideDirect
              << "\n";
    if (ram) {
        EXPECT_GT(sa.tilesWideDirect, sa.tiles / 2);
    } else {
        EXPECT_EQ(sa.tilesWideDirect, 0u);
    }
    EXPECT_EQ(sm.tilesWideDirect, 0u);  // asked for march: no choice made

    // Closer in (about two thirds of a voxel a pixel) every tile marches.
    s.camera.frame = 1.0;
    const io::Image closeAuto =
        render::renderFrame(*grid, s, *test::openclContext(), *test::programCache(), sa);
    expectIdentical(closeAuto, renderWith(*grid, s, device::Path::Direct, sd), "auto, close");
    EXPECT_EQ(sa.tilesWideDirect, 0u);
    EXPECT_GT(sa.tiles, 0u);
}

TEST(KernelPaths, ZoomedOutMarchFallsBackAndStillMatches) {
    MC_REQUIRE_OPENCL();
    // Far away: each pixel covers many voxels, so a tile's footprint exceeds the local memory
    // (limited here to 16 KiB, a GPU's order of magnitude); those tiles fall back to lockstep
    // and the image is unchanged.
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(128, 2);
    render::RenderSettings s;
    s.camera.width = 24;
    s.camera.height = 24;
    s.camera.orthographic = true;
    s.camera.frame = 600.0;
    s.brickSize = 128;
    s.tile = 16;
    s.filter = filters::FilterKind::CatmullRom;
    s.localMemoryLimit = 16384;
    render::RenderStats sd, sm;
    const io::Image direct = renderWith(*grid, s, device::Path::Direct, sd);
    const io::Image march = renderWith(*grid, s, device::Path::March, sm);
    expectIdentical(march, direct, "zoomed-out march");
    std::cout << "tiles " << sm.tiles << " fallback " << sm.tilesFallback << " local bytes "
              << sm.localBytesPerGroup << "\n";
    EXPECT_LE(sm.localBytesPerGroup, s.localMemoryLimit);
    EXPECT_GT(sm.tilesFallback, 0u);
    EXPECT_GT(sd.samples, 0u);

    // Closer in, the same limit fits every tile: no fallback.
    s.camera.frame = 200.0;
    s.camera.width = s.camera.height = 128;
    s.brickSize = 32;
    s.tile = 8;
    const io::Image direct2 = renderWith(*grid, s, device::Path::Direct, sd);
    const io::Image march2 = renderWith(*grid, s, device::Path::March, sm);
    expectIdentical(march2, direct2, "close march");
    EXPECT_EQ(sm.tilesFallback, 0u);
    EXPECT_GT(sm.localBytesPerGroup, 0u);
}

TEST(KernelPaths, OutliningTheRarePathsChangesNoImage) {
    MC_REQUIRE_OPENCL();
    // A CPU device's programs keep the iso hit, an iso ray leaving a brick and the march's
    // fallback sample as calls, a GPU's inline them (MC_OUTLINE_COLD, device/kernels/ray.cl).
    // Both programs, forced on this device, give the same image bit for bit on every path, in
    // the modes that run those paths. The gradient filter: every one of them evaluates a
    // gradient from taps.
    const device::DeviceInfo& info = test::openclContext()->info();
    {
        const test::ScopedEnv unset("VDBMARCH_OUTLINE_COLD", nullptr);
        EXPECT_EQ(device::outlineColdPaths(info), info.type == "cpu");
    }
    {
        const test::ScopedEnv on("VDBMARCH_OUTLINE_COLD", "1");
        EXPECT_TRUE(device::outlineColdPaths(info));
    }
    {
        const test::ScopedEnv off("VDBMARCH_OUTLINE_COLD", "0");
        EXPECT_FALSE(device::outlineColdPaths(info));
    }
    {
        const test::ScopedEnv bad("VDBMARCH_OUTLINE_COLD", "yes");
        EXPECT_THROW(device::outlineColdPaths(info), InputError);
    }
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(40, 3);
    for (const render::RenderMode mode : {render::RenderMode::Dvr, render::RenderMode::Iso}) {
        for (const device::Path path :
             {device::Path::Direct, device::Path::Lockstep, device::Path::March}) {
            render::RenderSettings s;
            s.filter = filters::FilterKind::Gradient;
            s.mode = mode;
            s.camera.width = 43;
            s.camera.height = 37;
            s.camera.translate = openvdb::Vec3d(70, 45, 85);
            s.camera.lookat = openvdb::Vec3d(20, 20, 20);
            s.brickSize = 16;
            s.densityScale = 0.3;
            const std::string what = std::string(device::pathName(path)) + " mode " +
                                     std::to_string(static_cast<int>(mode));
            render::RenderStats outlined, inlined;
            io::Image a, b;
            {
                const test::ScopedEnv on("VDBMARCH_OUTLINE_COLD", "1");
                a = renderWith(*grid, s, path, outlined);
            }
            {
                const test::ScopedEnv off("VDBMARCH_OUTLINE_COLD", "0");
                b = renderWith(*grid, s, path, inlined);
            }
            expectIdentical(a, b, what);
            if (mode == render::RenderMode::Iso) {  // the hit, the path that changed, ran
                int hits = 0;
                for (int y = 0; y < a.height; ++y)
                    for (int x = 0; x < a.width; ++x)
                        hits += a.pixel(x, y)[3] == 1.0f;
                EXPECT_GT(hits, 0) << what;
            }
            EXPECT_GT(outlined.samples, 0u) << what;
            EXPECT_EQ(outlined.samples, inlined.samples) << what;
        }
    }
}

}  // namespace
