// The tune tool on the device: the recommendation is the fastest measured configuration,
// impossible configurations are skipped with their reason (and the device keeps working), and
// the early-stop rule drops configurations far slower than the best.
#include "base/errors.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"
#include "tools/tune.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

using namespace vdbmarch;

namespace {
// The median of `times`, computed here rather than read from the result: the middle value, or
// the mean of the two middle ones.
double medianOf(std::vector<double> times) {
    std::sort(times.begin(), times.end());
    const std::size_t n = times.size();
    return n % 2 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
}

tools::TuneOptions smallOptions() {
    tools::TuneOptions o;
    o.base.camera.width = 40;
    o.base.camera.height = 32;
    o.base.densityScale = 0.2;
    o.repeats = 2;
    return o;
}
}  // namespace

TEST(Tune, RecommendsTheFastestMeasuredConfiguration) {
    MC_REQUIRE_OPENCL();
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(33);
    tools::TuneOptions o = smallOptions();
    o.bricks = {8, 16, 32};
    o.tiles = {4, 8};
    o.paths = {device::Path::Lockstep, device::Path::March};
    o.earlyStopFactor = 0.0;  // every configuration measured fully
    o.repeats = 3;            // an odd count: the median is one of the times, not a mean
    int calls = 0;
    o.progress = [&](const tools::TuneProgress& p) {
        ++calls;
        EXPECT_EQ(p.done, calls);
        EXPECT_EQ(p.total, 12);
    };
    const tools::TuneReport r =
        tools::runTune(*grid, o, *test::openclContext(), *test::programCache());
    EXPECT_EQ(calls, 12);
    ASSERT_EQ(r.results.size(), 12u);
    ASSERT_TRUE(r.best.has_value());
    const tools::TuneResult& best = r.results[*r.best];
    EXPECT_EQ(best.outcome, tools::TuneOutcome::Measured);
    // The statistics are recomputed from the times each configuration measured, and the
    // recommendation is the configuration of the smallest recomputed median.
    std::vector<double> medians;
    for (const tools::TuneResult& x : r.results) {
        ASSERT_EQ(x.outcome, tools::TuneOutcome::Measured);
        ASSERT_EQ(x.times.size(), 3u);
        medians.push_back(medianOf(x.times));
        EXPECT_EQ(x.median, medians.back()) << tools::configPathName(x.config);
        EXPECT_EQ(x.minimum, *std::min_element(x.times.begin(), x.times.end()));
        EXPECT_EQ(x.maximum, *std::max_element(x.times.begin(), x.times.end()));
        EXPECT_GT(x.counts.bytesUploaded, 0u);
        EXPECT_GT(x.counts.tiles, 0u);
        // Local memory is used by march launches only.
        EXPECT_EQ(x.counts.localBytesPerGroup > 0, x.config.path == device::Path::March)
            << tools::configPathName(x.config);
    }
    const std::size_t fastest = static_cast<std::size_t>(
        std::min_element(medians.begin(), medians.end()) - medians.begin());
    EXPECT_EQ(medians[*r.best], medians[fastest])
        << "recommended " << *r.best << ", fastest " << fastest;
    // Best first, by the recomputed medians.
    for (std::size_t i = 1; i < medians.size(); ++i)
        EXPECT_LE(medians[i - 1], medians[i]) << i;
    // Smaller bricks carry more halo per core voxel.
    auto halo = [&](int brick) {
        for (const tools::TuneResult& x : r.results)
            if (x.config.brickSize == brick)
                return x.counts.haloOverhead;
        return -1.0;
    };
    EXPECT_GT(halo(8), halo(16));
    EXPECT_GT(halo(16), halo(32));
    EXPECT_NE(
        tools::tuneTable(r).find("recommended: --brick " + std::to_string(best.config.brickSize)),
        std::string::npos);
}

TEST(Tune, ImpossibleConfigurationsAreSkippedWithTheirReason) {
    MC_REQUIRE_OPENCL();
    openvdb::FloatGrid::Ptr grid = samples::makeFogSphere(8.0);
    tools::TuneOptions o = smallOptions();
    o.bricks = {12, 8};
    o.tiles = {3, 8};
    o.repeats = 1;
    const tools::TuneReport r =
        tools::runTune(*grid, o, *test::openclContext(), *test::programCache());
    ASSERT_EQ(r.results.size(), 4u);
    ASSERT_TRUE(r.best.has_value());
    // The one possible configuration ran after three refused ones, and is recommended.
    EXPECT_EQ(r.results[*r.best].config.brickSize, 8);
    EXPECT_EQ(r.results[*r.best].config.tile, 8);
    int skipped = 0;
    for (const tools::TuneResult& x : r.results) {
        if (x.outcome != tools::TuneOutcome::Skipped)
            continue;
        ++skipped;
        EXPECT_TRUE(x.times.empty());
        if (x.config.tile == 3) {
            EXPECT_NE(x.reason.find("--tile 3"), std::string::npos) << x.reason;
        } else {
            EXPECT_NE(x.reason.find("--brick 12"), std::string::npos) << x.reason;
        }
    }
    EXPECT_EQ(skipped, 3);
    EXPECT_NE(tools::tuneTable(r).find("skipped: --brick 12"), std::string::npos);
    EXPECT_NE(tools::tuneCsv(r).find("skipped"), std::string::npos);

    // Nothing possible: no recommendation.
    o.bricks = {12};
    const tools::TuneReport none =
        tools::runTune(*grid, o, *test::openclContext(), *test::programCache());
    EXPECT_FALSE(none.best.has_value());
    EXPECT_THROW(tools::recommendationConfig(none), InputError);
}

TEST(Tune, StopsEarlyOnConfigurationsFarSlowerThanTheBest) {
    MC_REQUIRE_OPENCL();
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(41);
    tools::TuneOptions o = smallOptions();
    o.base.camera.width = 64;
    o.base.camera.height = 64;
    o.bricks = {16};
    o.tiles = {8};
    o.steps = {4.0, 1.0 / 32.0};  // the second takes 128 times the samples
    o.repeats = 3;
    o.earlyStopFactor = 2.0;
    const tools::TuneReport r =
        tools::runTune(*grid, o, *test::openclContext(), *test::programCache());
    ASSERT_EQ(r.results.size(), 2u);
    EXPECT_EQ(r.results[0].config.step, 4.0);
    EXPECT_EQ(r.results[0].outcome, tools::TuneOutcome::Measured);
    EXPECT_EQ(r.results[0].times.size(), 3u);
    EXPECT_EQ(r.results[1].outcome, tools::TuneOutcome::StoppedEarly);
    EXPECT_EQ(r.results[1].times.size(), 1u);
    EXPECT_GT(r.results[1].times[0], 2.0 * r.results[0].median);
}

// Without --paths the sweep leaves the path to the renderer's auto, so it measures what a
// default render runs (per-tile choices included); the report and the recommendation say
// "auto", and the recommendation file keeps it.
TEST(Tune, WithoutPathsMeasuresWhatAutoRuns) {
    MC_REQUIRE_OPENCL();
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(33);
    tools::TuneOptions o = smallOptions();
    o.base.filter = filters::FilterKind::CatmullRom;
    o.bricks = {16};
    o.tiles = {8};
    o.repeats = 1;
    const tools::TuneReport r =
        tools::runTune(*grid, o, *test::openclContext(), *test::programCache());
    ASSERT_EQ(r.results.size(), 1u);
    const tools::TuneResult& x = r.results[0];
    EXPECT_FALSE(x.config.path.has_value());
    EXPECT_STREQ(tools::configPathName(x.config), "auto");
    EXPECT_NE(tools::recommendationConfig(r).find("\npath = auto\n"), std::string::npos);
    EXPECT_GT(x.counts.tiles, 0u);

    // A path asked for is measured as that path.
    o.paths = {device::Path::Direct};
    const tools::TuneReport d =
        tools::runTune(*grid, o, *test::openclContext(), *test::programCache());
    EXPECT_EQ(d.results[0].config.path, device::Path::Direct);
    EXPECT_STREQ(tools::configPathName(d.results[0].config), "direct");
}
