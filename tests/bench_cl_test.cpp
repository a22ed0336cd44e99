// The bench tool on the device against the analytic Marschner-Lobb reference: error falls as
// the step falls until the filter's own error dominates, Catmull-Rom beats trilinear once the
// step is fine, and the paths agree.
#include "base/errors.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"
#include "tools/bench.h"

#include <gtest/gtest.h>

#include <map>

using namespace vdbmarch;

namespace {

tools::BenchOptions mlOptions() {
    tools::BenchOptions o;
    o.scene = "marschner-lobb 41^3";
    o.base.transfer = std::string(MC_SOURCE_DIR) + "/samples/tf_ml_band.txt";
    o.base.densityScale = 1.0;
    o.base.camera.width = 40;
    o.base.camera.height = 40;
    o.base.camera.orthographic = true;
    o.base.camera.frame = 1.6;
    o.base.cutoff = 0.0;
    o.paths = {device::Path::Lockstep};
    o.repeats = 1;
    o.analytic = tools::marschnerLobbField(41);
    return o;
}

// rmse by filter and step.
std::map<std::pair<filters::FilterKind, double>, double> rmseOf(const tools::BenchReport& r) {
    std::map<std::pair<filters::FilterKind, double>, double> m;
    for (const tools::BenchRun& run : r.runs)
        m[{run.filter, run.step}] = run.error.rmse;
    return m;
}

}  // namespace

TEST(Bench, ErrorFallsWithTheStepUntilTheFilterDominates) {
    MC_REQUIRE_OPENCL();
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(41);
    tools::BenchOptions o = mlOptions();
    o.filters = {filters::FilterKind::Trilinear, filters::FilterKind::CatmullRom,
                 filters::FilterKind::BSpline};
    o.steps = {2.0, 1.0, 0.5, 0.25, 0.125, 0.0625};
    const tools::BenchReport r =
        tools::runBench(*grid, o, *test::openclContext(), *test::programCache());
    ASSERT_EQ(r.runs.size(), 18u);
    EXPECT_LT(r.referenceChange, tools::kAnalyticTolerance);
    const auto e = rmseOf(r);
    for (filters::FilterKind f : o.filters) {
        const char* name = filters::filterInfo(f).name;
        // Step error first: each halving of a coarse step cuts the error by more than 2x.
        EXPECT_GT(e.at({f, 2.0}), 2.0 * e.at({f, 1.0})) << name;
        EXPECT_GT(e.at({f, 1.0}), 2.0 * e.at({f, 0.5})) << name;
        EXPECT_GT(e.at({f, 0.5}), e.at({f, 0.25})) << name;
        EXPECT_GT(e.at({f, 0.25}), e.at({f, 0.125})) << name;
        // Then the filter's error: the last halving changes it by less than 15 %.
        EXPECT_LT(e.at({f, 0.125}), 1.15 * e.at({f, 0.0625})) << name;
        EXPECT_LE(e.at({f, 0.0625}), e.at({f, 0.125}) * 1.01) << name;
    }
    // Once the step is fine, the interpolating cubic beats trilinear; the approximating cubic
    // B-spline (not prefiltered) smooths the rings and loses to both (docs/TOOLS.md).
    for (double step : {0.25, 0.125, 0.0625}) {
        EXPECT_LT(e.at({filters::FilterKind::CatmullRom, step}),
                  0.9 * e.at({filters::FilterKind::Trilinear, step}))
            << step;
        EXPECT_GT(e.at({filters::FilterKind::BSpline, step}),
                  e.at({filters::FilterKind::Trilinear, step}))
            << step;
    }
}

TEST(Bench, PathsGiveTheSameErrorAndTheFigureHasItsLayout) {
    MC_REQUIRE_OPENCL();
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(41);
    tools::BenchOptions o = mlOptions();
    o.filters = {filters::FilterKind::Trilinear, filters::FilterKind::CatmullRom};
    o.paths = {device::Path::Direct, device::Path::Lockstep, device::Path::March};
    o.steps = {1.0};
    const tools::BenchReport r =
        tools::runBench(*grid, o, *test::openclContext(), *test::programCache());
    ASSERT_EQ(r.runs.size(), 6u);
    for (std::size_t i = 0; i < r.runs.size(); i += 3) {
        EXPECT_EQ(r.runs[i].error.rmse, r.runs[i + 1].error.rmse);
        EXPECT_EQ(r.runs[i].error.rmse, r.runs[i + 2].error.rmse);
        EXPECT_GT(r.runs[i].error.rmse, 0.0);
        EXPECT_EQ(r.runs[i].times.size(), 1u);
    }
    const io::Image fig = tools::benchFigure(r, 1.0, 10.0);
    // Three columns and the plot (two panels high, square); under them four lines of labels.
    EXPECT_EQ(fig.width, 3 * (40 + 4) + (2 * 40 + 4));
    EXPECT_EQ(fig.height, 2 * 40 + 4 + 4 * (7 + 3) + 4);
    // The top-right tile is the Catmull-Rom render itself.
    const io::Image& cr = r.images.back().image;
    EXPECT_EQ(fig.pixel(2 * 44 + 7, 9)[1], cr.pixel(7, 9)[1]);
    EXPECT_THROW(tools::benchFigure(r, 0.5, 10.0), InputError);
}

TEST(Bench, RefusesGradientFiltersAndBadLists) {
    MC_REQUIRE_OPENCL();
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(9);
    tools::BenchOptions o = mlOptions();
    o.filters = {filters::FilterKind::Gradient};
    EXPECT_THROW(tools::runBench(*grid, o, *test::openclContext(), *test::programCache()),
                 InputError);
    o = mlOptions();
    o.steps = {};
    EXPECT_THROW(tools::runBench(*grid, o, *test::openclContext(), *test::programCache()),
                 InputError);
}
