// The choices only a GPU makes today, forced on the CPU device: a device whose local memory is on
// chip (CL_LOCAL, reported through the test-only $MC_TEST_LOCAL_MEMORY, never assumed) shares
// out march copies by elements, marches 1 ray a work-item, and auto's device rule sends no wide
// tile to direct; one whose memory is apart from the host's (a discrete GPU's,
// $MC_TEST_HOST_MEMORY) reads the accumulators back in pieces where the CPU's are mapped. For
// all seven filters and the three modes, its images equal the CPU's default ones and direct's
// bit for bit.
#include "base/errors.h"
#include "filters/filter.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <iostream>
#include <memory>
#include <string>

using namespace vdbmarch;

namespace {

// Colour, alpha and depth equal bit for bit (infinite depths included).
void expectIdentical(const io::Image& a, const io::Image& b, const std::string& what) {
    ASSERT_EQ(a.rgba.size(), b.rgba.size()) << what;
    ASSERT_EQ(a.depth.size(), b.depth.size()) << what;
    const test::ImageDiff d = test::compareImages(a, b);
    EXPECT_EQ(d.maxAbs, 0.0) << what << ": " << test::describe(d);
    EXPECT_FALSE(d.nonFinite) << what;
    EXPECT_EQ(test::depthBitsDiffering(a, b), 0u) << what << ": depth differs at that many pixels";
}

TEST(GpuPaths, TheTestHooksReportLocalAndHostMemoryAsAsked) {
    MC_REQUIRE_OPENCL();
    const device::DeviceInfo& real = test::openclContext()->info();
    const std::unique_ptr<device::Context> onChip = test::openclContextWithLocalMemory(true);
    const std::unique_ptr<device::Context> global = test::openclContextWithLocalMemory(false);
    EXPECT_TRUE(onChip->info().localMemoryOnChip);
    EXPECT_FALSE(global->info().localMemoryOnChip);
    // The same device, and nothing else changed.
    for (const device::DeviceInfo* i : {&onChip->info(), &global->info()}) {
        EXPECT_EQ(i->name, real.name);
        EXPECT_EQ(i->platform, real.platform);
        EXPECT_EQ(i->localMemoryBytes, real.localMemoryBytes);
    }
    // Memory apart from the host's, or the host's, where asked; as the device reports otherwise.
    const std::unique_ptr<device::Context> separate =
        test::openclContextWithLocalMemory(true, false);
    const std::unique_ptr<device::Context> unified = test::openclContextWithLocalMemory(true, true);
    EXPECT_FALSE(separate->info().hostUnifiedMemory);
    EXPECT_TRUE(unified->info().hostUnifiedMemory);
    EXPECT_EQ(onChip->info().hostUnifiedMemory, real.hostUnifiedMemory);
    EXPECT_TRUE(separate->info().localMemoryOnChip);
    // A value that is neither is refused, naming the variable.
    for (const char* name : {"MC_TEST_LOCAL_MEMORY", "MC_TEST_HOST_MEMORY"}) {
        const test::ScopedEnv bad(name, "sometimes");
        try {
            device::Context context(std::getenv("MC_TEST_DEVICE") ? std::getenv("MC_TEST_DEVICE")
                                                                  : "");
            ADD_FAILURE() << name << "=sometimes was accepted";
        } catch (const NoDeviceError& e) {
            EXPECT_NE(std::string(e.what()).find(std::string(name) + "='sometimes'"),
                      std::string::npos)
                << e.what();
        }
    }
    // The settings were for the construction only: a context opened now reports the device.
    EXPECT_EQ(std::getenv("MC_TEST_LOCAL_MEMORY"), nullptr);
    EXPECT_EQ(std::getenv("MC_TEST_HOST_MEMORY"), nullptr);
    EXPECT_EQ(device::Context(std::getenv("MC_TEST_DEVICE") ? std::getenv("MC_TEST_DEVICE") : "")
                  .info()
                  .localMemoryOnChip,
              real.localMemoryOnChip);
    // The CPU devices of the tests keep local memory in global memory, and their memory is the
    // host's: otherwise this file would not test anything a GPU alone does.
    EXPECT_FALSE(real.localMemoryOnChip) << real.name << " reports local memory on chip";
    EXPECT_TRUE(real.hostUnifiedMemory) << real.name << " reports memory apart from the host's";
}

// Every mode of one filter (one test a filter, each building two programs: ctest runs them side
// by side).
void checkEveryMode(filters::FilterKind kind) {
    const filters::FilterInfo& f = filters::filterInfo(kind);
    device::Context& cpu = *test::openclContext();
    ASSERT_FALSE(cpu.info().localMemoryOnChip);
    ASSERT_TRUE(cpu.info().hostUnifiedMemory);
    const std::unique_ptr<device::Context> gpu = test::openclContextWithLocalMemory(true, false);
    device::ProgramCache gpuPrograms(*gpu);
    const openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(64);
    struct View {
        const char* name;
        bool orthographic;
        double frame;  // world units across (orthographic)
        openvdb::Vec3d translate;
        bool wide;  // about four voxels a pixel: the CPU's auto sends most tiles to direct
    };
    const View views[] = {
        {"ortho zoomed out", true, 6.0, openvdb::Vec3d(0.6, -0.6, 3.0), true},
        {"persp close", false, 0.0, openvdb::Vec3d(0.9, 0.5, 1.6), false},
    };
    for (render::RenderMode mode :
         {render::RenderMode::Dvr, render::RenderMode::Mip, render::RenderMode::Iso}) {
        for (const View& v : views) {
            render::RenderSettings s;
            s.filter = f.kind;
            s.mode = mode;
            s.isovalue = 0.5;
            s.brickSize = test::kSeveralBricks;
            s.camera.width = 45;  // not a tile multiple
            s.camera.height = 40;
            s.camera.orthographic = v.orthographic;
            if (v.orthographic)
                s.camera.frame = v.frame;
            s.camera.rotate = openvdb::Vec3d(20, 20, 0);
            s.camera.translate = v.translate;
            s.densityScale = 2.0;
            const std::string what =
                std::string(f.name) + " " + render::modeName(mode) + " " + v.name;
            render::RenderStats sa, sd, sg;
            const io::Image cpuAuto = render::renderFrame(*grid, s, cpu, *test::programCache(), sa);
            render::RenderSettings direct = s;
            direct.path = device::Path::Direct;
            const io::Image cpuDirect =
                render::renderFrame(*grid, direct, cpu, *test::programCache(), sd);
            // A GPU's local memory: 48 KiB, where a CPU reports hundreds.
            render::RenderSettings g = s;
            g.localMemoryLimit = 48 * 1024;
            const io::Image gpuAuto = render::renderFrame(*grid, g, *gpu, gpuPrograms, sg);
            expectIdentical(cpuAuto, cpuDirect, what + ": auto vs direct");
            expectIdentical(gpuAuto, cpuDirect, what + ": auto with on-chip local memory");
            EXPECT_GT(sd.samples, 0u) << what;
            EXPECT_EQ(sg.samples, sd.samples) << what;

            // What each device rule chose.
            EXPECT_EQ(sa.path, "march") << what;
            EXPECT_EQ(sg.path, "march") << what;
            EXPECT_EQ(sa.pathSource, "device") << what;
            EXPECT_EQ(sg.pathSource, "device") << what;
            EXPECT_EQ(sa.marchCopies, "rows") << what;
            EXPECT_EQ(sg.marchCopies, "elements") << what;
            EXPECT_EQ(sa.marchRaysPerItem, 64) << what;
            EXPECT_EQ(sg.marchRaysPerItem, 1) << what;
            EXPECT_EQ(sg.tilesWideDirect, 0u) << what;
            if (v.wide) {
                EXPECT_GT(sa.tilesWideDirect, sa.tiles / 2) << what;
            } else {
                // Close in, most tiles march; the widest windows (ambient occlusion's radius)
                // still send a few to direct.
                EXPECT_LT(sa.tilesWideDirect, sa.tiles / 2) << what;
            }
            // Close in, on-chip march tiles, not only fallbacks to lockstep (zoomed out, the
            // windows of the wider filters exceed a GPU's local memory: all tiles fall back).
            if (!v.wide) {
                EXPECT_LT(sg.tilesFallback, sg.tiles) << what;
            }
            std::cout << what << ": tiles " << sa.tiles << ", CPU wide to direct "
                      << sa.tilesWideDirect << ", on-chip fallback " << sg.tilesFallback
                      << ", rays per item " << sg.marchRaysPerItem << "\n";
        }
    }
}

TEST(GpuPaths, EveryModeOfTrilinearGivesTheDefaultImagesBitForBit) {
    MC_REQUIRE_OPENCL();
    checkEveryMode(filters::FilterKind::Trilinear);
}

TEST(GpuPaths, EveryModeOfCatmullRomGivesTheDefaultImagesBitForBit) {
    MC_REQUIRE_OPENCL();
    checkEveryMode(filters::FilterKind::CatmullRom);
}

TEST(GpuPaths, EveryModeOfBSplineGivesTheDefaultImagesBitForBit) {
    MC_REQUIRE_OPENCL();
    checkEveryMode(filters::FilterKind::BSpline);
}

TEST(GpuPaths, EveryModeOfGradientGivesTheDefaultImagesBitForBit) {
    MC_REQUIRE_OPENCL();
    checkEveryMode(filters::FilterKind::Gradient);
}

TEST(GpuPaths, EveryModeOfFilteredGradientGivesTheDefaultImagesBitForBit) {
    MC_REQUIRE_OPENCL();
    checkEveryMode(filters::FilterKind::FilteredGradient);
}

TEST(GpuPaths, EveryModeOfBilateralGivesTheDefaultImagesBitForBit) {
    MC_REQUIRE_OPENCL();
    checkEveryMode(filters::FilterKind::Bilateral);
}

TEST(GpuPaths, EveryModeOfAmbientOcclusionGivesTheDefaultImagesBitForBit) {
    MC_REQUIRE_OPENCL();
    checkEveryMode(filters::FilterKind::AmbientOcclusion);
}

TEST(GpuPaths, TheTestsCoverEveryFilter) {
    EXPECT_EQ(filters::allFilters().size(), 7u) << "a filter was added: give it a test above";
}

}  // namespace
