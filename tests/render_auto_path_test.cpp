// What `--path auto` picks: the marching cache where local memory is on chip; elsewhere (CPU
// devices, local memory in RAM) only where the march computes part of every sample once for
// the tile: for a separable value filter alone, whose plane sums and whole-tile work-items
// vectorise across rays; for ambient occlusion, whose plane sums of extinctions replace
// classifying every tap; and for the bilateral value, filtered once a voxel. One ray per
// work-item otherwise (docs/BENCHMARKS.md).
#include "render/renderer.h"

#include <gtest/gtest.h>

using namespace vdbmarch;
using filters::FilterKind;
using filters::Shading;

namespace {

device::DeviceInfo deviceWithLocalMemory(bool onChip) {
    device::DeviceInfo info;
    info.type = onChip ? "gpu" : "cpu";
    info.localMemoryOnChip = onChip;
    info.localMemoryBytes = onChip ? 48 * 1024 : 512 * 1024;
    return info;
}

TEST(AutoPath, OnChipLocalMemoryAlwaysMarches) {
    const device::DeviceInfo gpu = deviceWithLocalMemory(true);
    for (const auto& f : filters::allFilters()) {
        for (Shading shading : {Shading::Auto, Shading::Phong}) {
            const auto config = filters::configureFilters(f.kind, shading, false, 2);
            EXPECT_EQ(render::autoPath(gpu, config), device::Path::March) << f.name;
        }
    }
}

TEST(AutoPath, CpuMarchesOnlyWhereTheMarchSharesWorkBetweenRaysElseDirect) {
    const device::DeviceInfo cpu = deviceWithLocalMemory(false);
    auto pick = [&](FilterKind kind, Shading shading, bool ao) {
        return render::autoPath(cpu, filters::configureFilters(kind, shading, ao, 2));
    };
    EXPECT_EQ(pick(FilterKind::CatmullRom, Shading::Auto, false), device::Path::March);
    EXPECT_EQ(pick(FilterKind::BSpline, Shading::None, false), device::Path::March);
    EXPECT_EQ(pick(FilterKind::Trilinear, Shading::Auto, false), device::Path::March);
    // Occlusion: plane sums of extinctions, whatever else the render computes.
    EXPECT_EQ(pick(FilterKind::AmbientOcclusion, Shading::Auto, false), device::Path::March);
    EXPECT_EQ(pick(FilterKind::CatmullRom, Shading::Auto, true), device::Path::March);
    EXPECT_EQ(pick(FilterKind::Gradient, Shading::Auto, true), device::Path::March);
    // Bilateral: each voxel filtered once, with or without shading.
    EXPECT_EQ(pick(FilterKind::Bilateral, Shading::Auto, false), device::Path::March);
    EXPECT_EQ(pick(FilterKind::Bilateral, Shading::Phong, false), device::Path::March);
    // Gradients alone read every tap of every sample: nothing shared.
    EXPECT_EQ(pick(FilterKind::CatmullRom, Shading::Phong, false), device::Path::Direct);
    EXPECT_EQ(pick(FilterKind::Gradient, Shading::Auto, false), device::Path::Direct);
    EXPECT_EQ(pick(FilterKind::FilteredGradient, Shading::Auto, false), device::Path::Direct);
}

TEST(AutoPath, PlaneSumsCostOneMoreSliceAndMarchSeveralRaysAnItem) {
    const auto cubic = filters::configureFilters(FilterKind::CatmullRom, Shading::None, false, 2);
    EXPECT_TRUE(cubic.planeSums());
    EXPECT_EQ(cubic.marchSlices(), cubic.taps() + 1);
    EXPECT_EQ(device::marchRaysPerItem(device::MarchCopies::Rows, cubic.planeSums()), 64);
    EXPECT_EQ(device::marchRaysPerItem(device::MarchCopies::Elements, cubic.planeSums()), 4);
    const auto shaded = filters::configureFilters(FilterKind::CatmullRom, Shading::Phong, false, 2);
    EXPECT_FALSE(shaded.planeSums());
    // The value's plane sums and two slices of the gradient's.
    EXPECT_EQ(shaded.marchSlices(), shaded.taps() + 3);
    EXPECT_EQ(device::marchRaysPerItem(device::MarchCopies::Rows, shaded.planeSums()), 64);
    EXPECT_EQ(device::marchRaysPerItem(device::MarchCopies::Elements, shaded.planeSums()), 1);
    // Occlusion: a second ring of extinctions and one slice of their plane sums.
    const auto occluded = filters::configureFilters(FilterKind::Trilinear, Shading::None, true, 2);
    EXPECT_FALSE(occluded.planeSums());
    EXPECT_TRUE(occluded.marchSharesWork());
    EXPECT_EQ(occluded.marchSlices(), 2 * occluded.taps() + 2);
    // Bilateral: a ring of filtered slices beside the ring of taps.
    const auto bilateral =
        filters::configureFilters(FilterKind::Bilateral, Shading::Auto, false, 2);
    EXPECT_FALSE(bilateral.planeSums());
    EXPECT_TRUE(bilateral.marchSharesWork());
    EXPECT_EQ(bilateral.marchSlices(), 2 * bilateral.taps());
}

}  // namespace
