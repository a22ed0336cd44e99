// The local memory that the march's parts take, how many rays a march work-item marches, and
// the register cap of a GPU build.
// What `--path auto` picks without a stored measurement is checked end to end, through the
// statistics of renders: CliRender.AutoPathMarchesEveryFilterByTheDeviceRule and
// KernelPaths.AutoSendsWideMarchTilesToDirectWhereLocalMemoryIsRam.
#include "base/errors.h"
#include "render/renderer.h"

#include <gtest/gtest.h>

#include <cstdlib>

using namespace vdbmarch;
using filters::FilterKind;
using filters::Shading;

namespace {

TEST(AutoPath, PlaneSumsCostOneMoreSlice) {
    const auto cubic = filters::configureFilters(FilterKind::CatmullRom, Shading::None, false, 2);
    EXPECT_TRUE(cubic.planeSums());
    EXPECT_EQ(cubic.marchSlices(), cubic.taps() + 1);
    const auto shaded = filters::configureFilters(FilterKind::CatmullRom, Shading::Phong, false, 2);
    EXPECT_FALSE(shaded.planeSums());
    // The value's plane sums and two slices of the gradient's.
    EXPECT_EQ(shaded.marchSlices(), shaded.taps() + 3);
    // Occlusion: a second ring of extinctions and one slice of their plane sums, beside the
    // value's.
    const auto occluded = filters::configureFilters(FilterKind::Trilinear, Shading::None, true, 2);
    EXPECT_FALSE(occluded.planeSums());
    EXPECT_EQ(occluded.marchSlices(), 2 * occluded.taps() + 2);
    // Bilateral: a ring of filtered slices beside the ring of taps.
    const auto bilateral =
        filters::configureFilters(FilterKind::Bilateral, Shading::Auto, false, 2);
    EXPECT_FALSE(bilateral.planeSums());
    EXPECT_EQ(bilateral.marchSlices(), 2 * bilateral.taps());
    // Bilateral with shading and occlusion: the filtered slices, the extinctions and their
    // sums, and two slices of the gradient's sums.
    const auto shadedBilateral =
        filters::configureFilters(FilterKind::Bilateral, Shading::Phong, true, 1);
    EXPECT_EQ(shadedBilateral.marchSlices(), 3 * shadedBilateral.taps() + 1 + 2);
}

TEST(AutoPath, MarchRaysAnItemFollowTheCopies) {
    // A whole 8x8 tile where copies go by rows (a CPU device), one ray where they go by
    // elements (a GPU), whatever the filter.
    EXPECT_EQ(device::marchRaysPerItem(device::MarchCopies::Rows), 64);
    EXPECT_EQ(device::marchRaysPerItem(device::MarchCopies::Elements), 1);
}

TEST(AutoPath, LoopsOverRaysAreAsWideAsTheDevicesVectors) {
    // The native float vector width, as a power of two from 4 to 16 (MC_ACROSS_WIDTH).
    const auto widthFor = [](std::uint32_t native) {
        device::DeviceInfo info;
        info.nativeFloatWidth = native;
        return device::acrossRaysWidth(info);
    };
    EXPECT_EQ(widthFor(0), 4);
    EXPECT_EQ(widthFor(1), 4);
    EXPECT_EQ(widthFor(4), 4);
    EXPECT_EQ(widthFor(6), 4);
    EXPECT_EQ(widthFor(8), 8);    // AVX2
    EXPECT_EQ(widthFor(16), 16);  // AVX-512
    EXPECT_EQ(widthFor(32), 16);
}

TEST(AutoPath, OnlyTrilinearAloneHasARegisterCap) {
    const auto cap = [](FilterKind kind, Shading shading, bool ao) {
        return filters::configureFilters(kind, shading, ao, 1).gpuRegisterCap();
    };
    EXPECT_EQ(cap(FilterKind::Trilinear, Shading::None, false), 96);
    EXPECT_EQ(cap(FilterKind::CatmullRom, Shading::None, false), 0);
    EXPECT_EQ(cap(FilterKind::BSpline, Shading::None, false), 0);
    EXPECT_EQ(cap(FilterKind::Trilinear, Shading::Phong, false), 0);
    EXPECT_EQ(cap(FilterKind::CatmullRom, Shading::None, true), 0);
    EXPECT_EQ(cap(FilterKind::Gradient, Shading::Auto, false), 0);
    EXPECT_EQ(cap(FilterKind::Bilateral, Shading::None, false), 0);
}

TEST(AutoPath, TheRegisterCapReachesOnlyNvidiasCompilerWithCopiesByElements) {
    // MC_OUTLINE_COLD follows the device type here, not a value forced for a comparison.
    ASSERT_EQ(::unsetenv("VDBMARCH_OUTLINE_COLD"), 0);
    device::DeviceInfo nvidia;
    nvidia.type = "gpu";
    nvidia.nvidiaCompilerOptions = true;
    device::DeviceInfo other = nvidia;
    other.nvidiaCompilerOptions = false;
    using device::MarchCopies;
    const std::string base = "-D MC_VALUE_FILTER=0";
    EXPECT_EQ(device::programBuildOptions(base, 1, MarchCopies::Elements, 96, nvidia),
              base + " -D MC_MARCH_RAYS=1 -D MC_ROW_COPIES=0 -D MC_OUTLINE_COLD=0" +
                  " -cl-nv-maxrregcount=96");
    EXPECT_EQ(device::programBuildOptions(base, 1, MarchCopies::Elements, 96, other),
              base + " -D MC_MARCH_RAYS=1 -D MC_ROW_COPIES=0 -D MC_OUTLINE_COLD=0");
    EXPECT_EQ(device::programBuildOptions(base, 1, MarchCopies::Elements, 0, nvidia),
              base + " -D MC_MARCH_RAYS=1 -D MC_ROW_COPIES=0 -D MC_OUTLINE_COLD=0");
    EXPECT_EQ(
        device::programBuildOptions(base, 64, MarchCopies::Rows, 96, nvidia).find("maxrregcount"),
        std::string::npos);
}

TEST(AutoPath, TheEnvironmentOverridesTheRegisterCap) {
    ASSERT_EQ(::unsetenv("VDBMARCH_REGISTER_CAP"), 0);
    EXPECT_EQ(device::registerCap(96), 96);
    ASSERT_EQ(::setenv("VDBMARCH_REGISTER_CAP", "0", 1), 0);
    EXPECT_EQ(device::registerCap(96), 0);
    ASSERT_EQ(::setenv("VDBMARCH_REGISTER_CAP", "128", 1), 0);
    EXPECT_EQ(device::registerCap(0), 128);
    for (const char* bad : {"-1", "256", "96x", "1000", " 96"}) {
        ASSERT_EQ(::setenv("VDBMARCH_REGISTER_CAP", bad, 1), 0);
        EXPECT_THROW(device::registerCap(96), InputError) << bad;
    }
    ASSERT_EQ(::unsetenv("VDBMARCH_REGISTER_CAP"), 0);
}

}  // namespace
