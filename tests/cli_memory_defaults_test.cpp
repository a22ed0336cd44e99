// The default device memory end to end on the test device: where its memory is host memory
// (PoCL, a CPU device), the frame's pool holds what the frame needs, not three quarters of
// RAM, and a batch extracts only a share of the pool; the image is the one rendered with a
// generous --device-memory.
#include "device/frame_shared.h"
#include "io/image.h"
#include "render/plan.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

using namespace vdbmarch;

namespace {
std::string quote(const std::string& s) {
    return "'" + s + "'";
}

nlohmann::json renderStats(const test::TempDir& dir,
                           const std::string& name,
                           const std::string& extra) {
    const std::string json = dir.file(name + ".json");
    const test::CommandResult r =
        test::runVdbmarch("render --res 64x48 -q -o " + quote(dir.file(name + ".exr")) +
                          " --stats-json " + quote(json) + " " + extra);
    EXPECT_EQ(test::deviceFailure(r), "");
    EXPECT_EQ(r.exitCode, 0) << r.output;
    std::ifstream in(json);
    return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}
}  // namespace

TEST(CliMemoryDefaults, HostMemoryDevicePoolIsWhatTheFrameNeeds) {
    MC_REQUIRE_OPENCL();
    const device::DeviceInfo& info = test::openclContext()->info();
    ASSERT_TRUE(render::deviceMemoryIsHostMemory(info))
        << "this test checks the host-memory rule; the test device is " << info.type;
    test::TempDir dir;
    const nlohmann::json d = renderStats(dir, "default", "--scene cloud --brick 32");
    const nlohmann::json big =
        renderStats(dir, "big", "--scene cloud --brick 32 --device-memory 2G");
    ASSERT_TRUE(d.contains("device_budget_bytes")) << d.dump();
    const std::uint64_t bricks = d["bricks_total"], slots = d["pool_slots"];
    const std::uint64_t budget = d["device_budget_bytes"], reserve = d["device_reserve_bytes"];
    EXPECT_EQ(slots, bricks);
    // The noise cloud of 128^3 in bricks of 32 with the trilinear halo (0/1): 33^3 floats.
    const std::uint64_t perSlot = 33ull * 33 * 33 * 4 + sizeof(McBrick);
    EXPECT_EQ(budget, reserve + bricks * perSlot);
    EXPECT_LT(budget, info.globalMemoryBytes / 4 * 3);
    EXPECT_EQ(big["device_budget_bytes"].get<std::uint64_t>(), 2ull << 30);
    const io::Image a = io::readExr(dir.file("default.exr"));
    const io::Image b = io::readExr(dir.file("big.exr"));
    EXPECT_TRUE(a.rgba == b.rgba) << test::describe(test::compareImages(a, b));
}

TEST(CliMemoryDefaults, HostMemoryDeviceExtractsAShareOfThePoolABatch) {
    MC_REQUIRE_OPENCL();
    const device::DeviceInfo& info = test::openclContext()->info();
    ASSERT_TRUE(render::deviceMemoryIsHostMemory(info))
        << "this test checks the host-memory rule; the test device is " << info.type;
    test::TempDir dir;
    // Marschner-Lobb 256^3 in bricks of 128 (27 of them, 129^3 floats with the trilinear
    // halo): large enough bricks that the share of the pool, not kHostStagingBytes, bounds a
    // batch. Each batch that launches uploads at most that many.
    const std::string scene = "--scene marschner-lobb --ml-size 256 --brick 128 ";
    const nlohmann::json d = renderStats(dir, "default", scene);
    const nlohmann::json big = renderStats(dir, "big", scene + "--device-memory 2G");
    ASSERT_TRUE(d.contains("pool_slots")) << d.dump();
    const std::uint64_t slotBytes = 129ull * 129 * 129 * 4;
    const std::uint64_t slots = d["pool_slots"], uploaded = d["bricks_uploaded"];
    const std::uint64_t share = std::max<std::uint64_t>(
        {1, slots / render::kHostStagingShareDivisor, render::kHostStagingBytes / slotBytes});
    ASSERT_LT(share, uploaded) << d.dump();
    EXPECT_GE(d["batches"].get<std::uint64_t>(), (uploaded + share - 1) / share) << d.dump();
    // A single frame on a host-memory device: a pool of kHostStreamPoolBytes at most.
    EXPECT_LE(slots * slotBytes, render::kHostStreamPoolBytes);
    EXPECT_GT(big["pool_slots"].get<std::uint64_t>(), slots);
    const io::Image a = io::readExr(dir.file("default.exr"));
    const io::Image b = io::readExr(dir.file("big.exr"));
    EXPECT_TRUE(a.rgba == b.rgba) << test::describe(test::compareImages(a, b));
}
