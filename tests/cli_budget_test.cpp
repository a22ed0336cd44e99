// Memory budgets through the executable: sizes parse, budgets too small are refused with the
// smallest that works (exit 2, nothing written), a file renders under a host budget smaller
// than it, and the statistics carry the out-of-core keys.
#include "samples/synthetic.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {
constexpr int kOk = 0;
constexpr int kUsage = 2;

std::string quote(const std::string& s) {
    return "'" + s + "'";
}
}  // namespace

TEST(CliBudget, BadSizesAndTooSmallBudgetsAreRefused) {
    test::TempDir dir;
    const std::string out = dir.file("out.png");
    struct Case {
        std::string args, expect;
    };
    const Case cases[] = {
        {"--device-memory lots", "--device-memory 'lots'"},
        {"--device-memory 12Q", "unknown unit"},
        {"--device-memory -5M", "--device-memory '-5M'"},
        {"--host-memory 0", "--host-memory '0'"},
        {"--device-memory 4K", "at least"},
        {"--host-memory 2K", "at least"},
    };
    for (const Case& c : cases) {
        const test::CommandResult r =
            test::runVdbmarch("render --res 64x48 " + c.args + " -o " + quote(out));
        EXPECT_EQ(r.exitCode, kUsage) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
        EXPECT_FALSE(fs::exists(out)) << c.args;
    }
}

// A device budget larger than the device is not taken at its word: a warning names the device
// and what is used instead: the default, as without the option.
TEST(CliBudget, ADeviceBudgetLargerThanTheDeviceWarnsAndUsesTheDefault) {
    test::TempDir dir;
    const std::string out = dir.file("out.exr"), json = dir.file("stats.json");
    // Renders a small frame with `options`; its output and the device budget it used.
    auto render = [&](const std::string& options) {
        const test::CommandResult r =
            test::runVdbmarch("render --scene sphere --res 24x16 -q " + options + " --stats-json " +
                              quote(json) + " -o " + quote(out));
        EXPECT_EQ(r.exitCode, kOk) << options << "\n" << r.output;
        std::ifstream in(json);
        const std::uint64_t budget = nlohmann::json::parse(in)["device_budget_bytes"];
        return std::make_pair(r.output, budget);
    };
    const auto [plainOutput, fallback] = render("");
    ASSERT_GT(fallback, 0u) << plainOutput;
    const auto [hugeOutput, hugeBudget] = render("--device-memory 1000000T");
    EXPECT_NE(hugeOutput.find("warning: --device-memory"), std::string::npos) << hugeOutput;
    EXPECT_NE(hugeOutput.find("using the default instead"), std::string::npos) << hugeOutput;
    EXPECT_EQ(hugeBudget, fallback);
    // A budget the device has is used as given, without a word.
    const auto [fitsOutput, fitsBudget] = render("--device-memory 64M");
    EXPECT_EQ(fitsOutput.find("warning"), std::string::npos) << fitsOutput;
    EXPECT_EQ(fitsBudget, 64ull << 20);
}

TEST(CliBudget, AFileRendersUnderAHostBudgetSmallerThanIt) {
    test::TempDir dir;
    const std::string vdb = dir.file("ml.vdb");
    {
        openvdb::FloatGrid::Ptr g = samples::makeMarschnerLobb(96);
        g->setName("density");
        openvdb::io::File(vdb).write({g});
    }
    const auto fileBytes = fs::file_size(vdb);
    const std::string budget = std::to_string(fileBytes / 2);
    const test::CommandResult full = test::runVdbmarch(
        "render " + quote(vdb) + " --res 64x48 --brick 16 -o " + quote(dir.file("full.exr")));
    ASSERT_EQ(full.exitCode, kOk) << full.output;
    const test::CommandResult r =
        test::runVdbmarch("render " + quote(vdb) + " --res 64x48 --brick 16 --host-memory " +
                          budget + " --device-memory 8M -o " + quote(dir.file("budget.exr")) +
                          " --stats-json " + quote(dir.file("stats.json")));
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    std::ifstream in(dir.file("stats.json"));
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const char* key :
         {"bricks_total", "bricks_culled_empty", "bricks_culled_transparent",
          "bricks_culled_occluded", "bricks_uploaded", "bricks_reused", "bytes_uploaded",
          "halo_overhead", "peak_pool_bytes", "peak_host_bytes"}) {
        EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_LE(j["peak_host_bytes"].get<std::uint64_t>(), fileBytes / 2);
    EXPECT_LE(j["peak_pool_bytes"].get<std::uint64_t>(), 8u << 20);
    EXPECT_GT(j["grid_releases"].get<std::uint64_t>(), 0u);
    // The same pixels as the unbudgeted run (the image files differ only in no byte).
    std::ifstream a(dir.file("full.exr"), std::ios::binary),
        b(dir.file("budget.exr"), std::ios::binary);
    const std::string bytesA((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
    const std::string bytesB((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytesA, bytesB);
}
