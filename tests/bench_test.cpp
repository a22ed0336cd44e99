// The bench tool's reference and metrics without a device: the analytic Marschner-Lobb
// reference converges as its quadrature step halves, agrees with the C++ reference renderer
// on a finely sampled grid of the same function, and the image metrics are what they say.
#include "tools/bench.h"

#include "base/errors.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"
#include "tools/analytic_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace vdbmarch;

namespace {

// The bench's Marschner-Lobb setting (docs/TOOLS.md): an opaque band around the iso-value 0.5
// (samples/tf_ml_band.txt), seen from above through an orthographic frame inside the cube, so
// no ray meets the cube's sides and none reaches its bottom face.
render::RenderSettings mlSettings(int width, int height) {
    render::RenderSettings s;
    s.transfer = std::string(MC_SOURCE_DIR) + "/samples/tf_ml_band.txt";
    s.densityScale = 1.0;
    s.camera.width = width;
    s.camera.height = height;
    s.camera.orthographic = true;
    s.camera.frame = 1.6;
    s.cutoff = 0.0;
    return s;
}

double maxChannelDiff(const io::Image& a, const io::Image& b) {
    const tools::ImageError e = tools::compareImages(a, b);
    return std::max(e.maxAbs, e.alphaMaxAbs);
}

}  // namespace

TEST(AnalyticReference, HalvingTheStepChangesItLessThanItsTolerance) {
    const int n = 41;
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(n);
    const render::FramePlan plan = render::planFrame(*grid, mlSettings(40, 40));
    const tools::AnalyticField field = tools::marschnerLobbField(n);
    const io::Image coarse = tools::renderAnalytic(plan, grid->transform(), field, 0.5);
    const io::Image mid = tools::renderAnalytic(plan, grid->transform(), field, 0.25);
    const io::Image h = tools::renderAnalytic(plan, grid->transform(), field, tools::kAnalyticStep);
    const io::Image h2 =
        tools::renderAnalytic(plan, grid->transform(), field, tools::kAnalyticStep / 2);
    const double dCoarse = maxChannelDiff(coarse, mid), dFine = maxChannelDiff(h, h2);
    EXPECT_LT(dFine, tools::kAnalyticTolerance);
    // The quadrature is second order: a step 8x smaller shrinks the change far more than 8x.
    EXPECT_LT(dFine, dCoarse / 16) << "coarse " << dCoarse << ", fine " << dFine;
    // The picture is not empty: the band is crossed by every ray.
    EXPECT_GT(
        tools::compareImages(
            h2, io::Image{h2.width, h2.height, std::vector<float>(h2.rgba.size(), 0.0f), {}, {}})
            .alphaRmse,
        0.5);
}

TEST(AnalyticReference, AgreesWithTheReferenceRendererOnAFineGrid) {
    // On a grid 4x finer than the usual 41^3, trilinear reconstruction at a small step is
    // close to the function itself; the analytic reference takes the same rays.
    const int n = 161;
    openvdb::FloatGrid::Ptr grid = samples::makeMarschnerLobb(n);
    render::RenderSettings s = mlSettings(32, 32);
    s.step = 0.25;
    const render::FramePlan plan = render::planFrame(*grid, s);
    const io::Image analytic =
        tools::renderAnalytic(plan, grid->transform(), tools::marschnerLobbField(n), 0.125);
    const io::Image reference = render::renderReferenceFrame(*grid, s);
    const tools::ImageError e = tools::compareImages(reference, analytic);
    EXPECT_LT(e.rmse, 2.5e-4) << "max " << e.maxAbs;  // measured: 6.5e-5
    EXPECT_LT(e.maxAbs, 1e-3);
    EXPECT_LT(e.alphaRmse, 5e-3) << "max " << e.alphaMaxAbs;
}

TEST(ImageMetrics, RmseMaxAndPsnrOfAKnownDifference) {
    io::Image a{2, 1, {0.5f, 0.5f, 0.5f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f}, {}, {}};
    io::Image b = a;
    b.rgba[0] = 0.6f;   // one colour channel off by 0.1
    b.rgba[7] = 0.25f;  // one alpha off by 0.25
    const tools::ImageError e = tools::compareImages(b, a);
    EXPECT_NEAR(e.maxAbs, 0.1, 1e-6);
    EXPECT_NEAR(e.rmse, std::sqrt(0.01 / 6.0), 1e-6);
    EXPECT_NEAR(e.psnr, 10.0 * std::log10(6.0 / 0.01), 1e-4);
    EXPECT_NEAR(e.alphaMaxAbs, 0.25, 1e-6);
    EXPECT_NEAR(e.alphaRmse, std::sqrt(0.0625 / 2.0), 1e-6);
    EXPECT_TRUE(std::isinf(tools::compareImages(a, a).psnr));
    io::Image small{1, 1, {0, 0, 0, 0}, {}, {}};
    EXPECT_THROW(tools::compareImages(a, small), InputError);
}
