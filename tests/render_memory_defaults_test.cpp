// The default device memory by device kind, on the host: a GPU's is three quarters of its
// memory; where the device's memory is host memory, what the frame needs, capped by a share of
// the free memory and kHostPoolCapBytes (a frame that keeps no bricks: a pool to stream them
// through), never below the frame and one brick.
#include "device/frame_shared.h"
#include "render/plan.h"
#include "render/schedule.h"

#include <gtest/gtest.h>

#include <limits>

using namespace vdbmarch;

namespace {
constexpr std::uint64_t MiB = 1ull << 20, GiB = 1ull << 30;

device::DeviceInfo gpu() {
    device::DeviceInfo d;
    d.type = "gpu";
    d.globalMemoryBytes = 80 * GiB;
    return d;
}
device::DeviceInfo cpu() {
    device::DeviceInfo d;
    d.type = "cpu";
    d.globalMemoryBytes = 30 * GiB;
    d.hostUnifiedMemory = true;
    return d;
}
}  // namespace

TEST(MemoryDefaults, WhichDevicesUseHostMemory) {
    EXPECT_FALSE(render::deviceMemoryIsHostMemory(gpu()));
    EXPECT_TRUE(render::deviceMemoryIsHostMemory(cpu()));
    device::DeviceInfo integrated = gpu();
    integrated.hostUnifiedMemory = true;  // an integrated GPU
    EXPECT_TRUE(render::deviceMemoryIsHostMemory(integrated));
    device::DeviceInfo cpuNotSaying = cpu();
    cpuNotSaying.hostUnifiedMemory = false;
    EXPECT_TRUE(render::deviceMemoryIsHostMemory(cpuNotSaying));
}

TEST(MemoryDefaults, GpuKeepsThreeQuartersOfItsMemory) {
    for (std::uint64_t need : {1 * MiB, 3 * GiB, 200 * GiB})
        EXPECT_EQ(render::defaultDeviceMemory(gpu(), need, MiB, 16 * GiB), 60 * GiB);
}

TEST(MemoryDefaults, HostMemoryDeviceTakesWhatTheFrameNeedsWithinTheCap) {
    const std::uint64_t cap = render::kHostPoolCapBytes;
    // A small frame: exactly what it needs.
    EXPECT_EQ(render::defaultDeviceMemory(cpu(), 100 * MiB, 2 * MiB, 16 * GiB), 100 * MiB);
    // A big one: the cap.
    EXPECT_EQ(render::defaultDeviceMemory(cpu(), 3 * GiB, 2 * MiB, 16 * GiB), cap);
    // Little free memory: a quarter of it.
    EXPECT_EQ(render::defaultDeviceMemory(cpu(), 3 * GiB, 2 * MiB, 1 * GiB), 256 * MiB);
    // Free memory unknown: the cap.
    EXPECT_EQ(render::defaultDeviceMemory(cpu(), 3 * GiB, 2 * MiB, 0), cap);
    // Never below the frame and one brick.
    EXPECT_EQ(render::defaultDeviceMemory(cpu(), 3 * GiB, 700 * MiB, 1 * GiB), 700 * MiB);
    // Never above three quarters of what the device says it has.
    device::DeviceInfo tiny = cpu();
    tiny.globalMemoryBytes = 400 * MiB;
    EXPECT_EQ(render::defaultDeviceMemory(tiny, 3 * GiB, 2 * MiB, 16 * GiB), 300 * MiB);
}

TEST(MemoryDefaults, PlanOnAHostMemoryDeviceHoldsEveryBrickOfASmallFrame) {
    const brick::BrickLayout layout{32, 1, 2};
    const std::uint64_t perSlot = 35ull * 35 * 35 * 4 + sizeof(McBrick);
    const std::uint64_t reserve = render::frameReserveBytes(100, 80, 8, 1024);
    const render::DeviceBudget small =
        render::planDeviceBudget(0, cpu(), 100, 80, 8, 1024, layout, 40, 16 * GiB);
    EXPECT_EQ(small.budgetBytes, reserve + 40 * perSlot);
    EXPECT_EQ(small.poolSlots, 40u);
    // 5000 bricks of 168 KiB (820 MiB): capped, streamed through the pool.
    const render::DeviceBudget big =
        render::planDeviceBudget(0, cpu(), 100, 80, 8, 1024, layout, 5000, 16 * GiB);
    EXPECT_EQ(big.budgetBytes, render::kHostPoolCapBytes);
    EXPECT_EQ(big.poolSlots, (render::kHostPoolCapBytes - reserve) / perSlot);
    // The same frame on a GPU: three quarters of its memory, every brick in the pool.
    const render::DeviceBudget onGpu =
        render::planDeviceBudget(0, gpu(), 100, 80, 8, 1024, layout, 5000, 16 * GiB);
    EXPECT_EQ(onGpu.budgetBytes, 60 * GiB);
    EXPECT_EQ(onGpu.poolSlots, 5000u);
    // --device-memory wins on either.
    EXPECT_EQ(render::planDeviceBudget(64 * MiB, cpu(), 100, 80, 8, 1024, layout, 5000, 16 * GiB)
                  .budgetBytes,
              64 * MiB);
}

TEST(MemoryDefaults, AFrameThatKeepsNoBricksStreamsThroughASmallPoolOnAHostMemoryDevice) {
    const brick::BrickLayout layout{32, 1, 2};
    const std::uint64_t perSlot = 35ull * 35 * 35 * 4 + sizeof(McBrick);
    const std::uint64_t reserve = render::frameReserveBytes(100, 80, 8, 1024);
    auto plan = [&](const device::DeviceInfo& info, std::size_t bricks, bool streamOnly) {
        return render::planDeviceBudget(0, info, 100, 80, 8, 1024, layout, bricks, 16 * GiB,
                                        streamOnly);
    };
    // 5000 bricks: a pool of kHostStreamPoolBytes in whole slots, not the cap.
    const std::uint64_t streamSlots = render::kHostStreamPoolBytes / perSlot;
    const render::DeviceBudget streamed = plan(cpu(), 5000, true);
    EXPECT_EQ(streamed.poolSlots, streamSlots);
    EXPECT_EQ(streamed.budgetBytes, reserve + streamSlots * perSlot);
    EXPECT_LT(streamed.budgetBytes, plan(cpu(), 5000, false).budgetBytes);
    // A frame whose bricks fit that pool: every one of them, as when it does not stream.
    EXPECT_EQ(plan(cpu(), 40, true).poolSlots, 40u);
    EXPECT_EQ(plan(cpu(), 40, true).budgetBytes, plan(cpu(), 40, false).budgetBytes);
    // A GPU keeps its share either way; --device-memory wins.
    EXPECT_EQ(plan(gpu(), 5000, true).budgetBytes, 60 * GiB);
    EXPECT_EQ(
        render::planDeviceBudget(64 * MiB, cpu(), 100, 80, 8, 1024, layout, 5000, 16 * GiB, true)
            .budgetBytes,
        64 * MiB);
}

TEST(MemoryDefaults, AHostMemoryDeviceExtractsAShareOfThePoolABatch) {
    render::DeviceBudget b;
    b.slotBytes = 1 * MiB;
    b.poolSlots = 400;
    EXPECT_EQ(render::stagingBatchBricks(cpu(), b), 400u / render::kHostStagingShareDivisor);
    // A small pool: kHostStagingBytes of bricks, not fewer.
    b.poolSlots = 40;
    EXPECT_EQ(render::stagingBatchBricks(cpu(), b), render::kHostStagingBytes / MiB);
    // Bricks larger than kHostStagingBytes in a pool of three: one at a time.
    b.slotBytes = render::kHostStagingBytes * 2;
    b.poolSlots = 3;
    EXPECT_EQ(render::stagingBatchBricks(cpu(), b), 1u);
    // A GPU's staging is not bounded by this.
    EXPECT_EQ(render::stagingBatchBricks(gpu(), b), std::numeric_limits<std::size_t>::max());
}

TEST(MemoryDefaults, AvailableHostMemoryIsKnownHere) {
    const std::uint64_t available = render::availableHostMemory();
    EXPECT_GT(available, 16 * MiB);
    EXPECT_LT(available, 1ull << 50);
}
