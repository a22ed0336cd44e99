// The statistics list (render/stats.h). The JSON keys are an interface, so they are checked
// against the keys written out here (the keys of --stats-json before the list existed); the
// merge and the --stats text against values worked out by hand.
#include "render/stats.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace vdbmarch::render {
namespace {

TEST(RenderStats, JsonKeysAreTheInterfaceInTheirOrder) {
    const std::vector<std::string> expected{"device",
                                            "path",
                                            "path_source",
                                            "filter",
                                            "brick_size",
                                            "halo_lo",
                                            "halo_hi",
                                            "open_seconds",
                                            "brick_seconds",
                                            "build_seconds",
                                            "program_cache",
                                            "upload_seconds",
                                            "kernel_seconds",
                                            "read_seconds",
                                            "render_seconds",
                                            "overlap_seconds",
                                            "write_seconds",
                                            "total_seconds",
                                            "samples",
                                            "bricks_total",
                                            "bricks_culled_empty",
                                            "bricks_culled_frustum",
                                            "bricks_culled_transparent",
                                            "bricks_culled_occluded",
                                            "bricks_rendered",
                                            "bricks_extracted",
                                            "bricks_constant",
                                            "bricks_uploaded",
                                            "bricks_reused",
                                            "batches",
                                            "pool_slots",
                                            "peak_pool_bytes",
                                            "device_budget_bytes",
                                            "device_reserve_bytes",
                                            "host_budget_bytes",
                                            "peak_host_bytes",
                                            "peak_rss_bytes",
                                            "grid_releases",
                                            "layers",
                                            "launches",
                                            "work_groups",
                                            "bytes_uploaded",
                                            "control_bytes_uploaded",
                                            "global_voxel_reads",
                                            "tiles",
                                            "tiles_fallback",
                                            "tiles_wide_direct",
                                            "local_bytes_per_group",
                                            "march_copies",
                                            "march_rays_per_item",
                                            "halo_overhead"};
    const nlohmann::ordered_json j =
        nlohmann::ordered_json::parse(statsJson(RenderStats{}, OuterTimes{}));
    std::vector<std::string> keys;
    for (const auto& item : j.items())
        keys.push_back(item.key());
    EXPECT_EQ(keys, expected);
}

TEST(RenderStats, JsonValuesKeepTheirTypes) {
    RenderStats s;
    s.device = "a device";
    s.samples = 12345678901234ull;
    s.marchRaysPerItem = 64;
    s.haloOverhead = 0.25;
    OuterTimes o;
    o.totalSeconds = 1.5;
    const nlohmann::json j = nlohmann::json::parse(statsJson(s, o));
    EXPECT_EQ(j["device"], "a device");
    EXPECT_TRUE(j["samples"].is_number_unsigned());
    EXPECT_EQ(j["samples"].get<std::uint64_t>(), 12345678901234ull);
    EXPECT_TRUE(j["march_rays_per_item"].is_number_integer());
    EXPECT_EQ(j["march_rays_per_item"].get<int>(), 64);
    EXPECT_TRUE(j["halo_overhead"].is_number_float());
    EXPECT_EQ(j["halo_overhead"].get<double>(), 0.25);
    EXPECT_EQ(j["total_seconds"].get<double>(), 1.5);
    EXPECT_EQ(j["path"], "");
}

TEST(RenderStats, MergeSumsCountsAndTimesKeepsPeaksAndProperties) {
    RenderStats a, b;
    a.device = b.device = "d";
    a.brickSize = b.brickSize = 32;
    a.haloOverhead = b.haloOverhead = 0.5;
    a.samples = 10;
    b.samples = 5;
    a.renderSeconds = 1.0;
    b.renderSeconds = 2.5;
    a.peakPoolBytes = 300;
    b.peakPoolBytes = 100;
    a.localBytesPerGroup = 16;
    b.localBytesPerGroup = 64;
    a.bricksCulledOccluded = 2;
    b.bricksCulledOccluded = 3;
    RenderStats total;
    mergeStats(total, a);
    mergeStats(total, b);
    EXPECT_EQ(total.device, "d");
    EXPECT_EQ(total.brickSize, 32);
    EXPECT_EQ(total.haloOverhead, 0.5);
    EXPECT_EQ(total.samples, 15u);
    EXPECT_EQ(total.renderSeconds, 3.5);
    EXPECT_EQ(total.peakPoolBytes, 300u);
    EXPECT_EQ(total.localBytesPerGroup, 64u);
    EXPECT_EQ(total.bricksCulledOccluded, 5u);
}

TEST(RenderStats, TextShowsEachLineInItsUnits) {
    RenderStats s;
    s.device = "dev";
    s.path = "march";
    s.pathSource = "tuned";
    s.filter = "bspline";
    s.brickSize = 32;
    s.haloLo = 1;
    s.haloHi = 2;
    s.bricksTotal = 10;
    s.bricksCulledEmpty = 3;
    s.bricksCulledFrustum = 2;
    s.bricksCulledTransparent = 1;
    s.bricksRendered = 7;
    s.layers = 4;
    s.peakHostBytes = 3 * 1048576;
    s.peakRssBytes = 1048576 / 2;
    s.gridReleases = 1;
    s.localBytesPerGroup = 1536;
    s.haloOverhead = 0.125;
    s.brickSeconds = 0.25;
    OuterTimes o;
    o.openSeconds = 0.012;
    const std::string text = statsText(s, o);
    EXPECT_NE(text.find("device   dev\n"), std::string::npos) << text;
    EXPECT_NE(text.find("path     march (auto: measured by tune --store), filter bspline, bricks "
                        "32^3 + halo 1/2\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("time     open 0.012 s, bricks 0.250 s, build 0.000 s"), std::string::npos)
        << text;
    EXPECT_NE(text.find("bricks   10 total (3 empty left out), 2 outside the view, 1 "
                        "transparent, 0 occluded, 7 rendered in 4 layers\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("host     budget none, 3.0 MiB peak voxels and staging, peak RSS 0.5 "
                        "MiB, 1 grid releases\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find(", 1536 B local a group"), std::string::npos) << text;
    EXPECT_NE(text.find(", halo overhead 12.5 %"), std::string::npos) << text;
    // The lines in their order, each once.
    std::vector<std::string> labels;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
        labels.push_back(line.substr(0, line.find(' ')));
    EXPECT_EQ(labels, (std::vector<std::string>{"device", "path", "time", "bricks", "pool", "host",
                                                "work", "reads"}));
}

TEST(RenderStats, EveryRowHasAUniqueKeyItsTextAndAHeader) {
    std::set<std::string> keys;
    for (const StatInfo& info : kStats) {
        EXPECT_TRUE(keys.insert(info.key).second) << info.key;
        EXPECT_NE(std::string(info.text).find("{}"), std::string::npos) << info.key;
        EXPECT_GT(std::string(info.header).size(), 0u) << info.key;
        EXPECT_EQ(&statInfo(info.id), &info) << info.key;
    }
    EXPECT_EQ(keys.size(), kStatCount);
}

}  // namespace
}  // namespace vdbmarch::render
