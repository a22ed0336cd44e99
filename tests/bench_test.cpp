// The bench tool's reference and metrics without a device: the analytic Marschner-Lobb
// reference converges as its quadrature step halves, agrees with the C++ reference renderer
// on a finely sampled grid of the same function, and the image metrics are what they say.
#include "tools/bench.h"

#include "base/errors.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"
#include "tools/analytic_reference.h"
#include "tools/figure_text.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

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

// The Pareto front against its definition, checked pair by pair: on random runs (ties in time
// and in error included) a run is on the front exactly when no run is at most as slow and at
// most as wrong and strictly better in one.
TEST(BenchFigure, ParetoFrontIsTheRunsNoOtherRunBeats) {
    for (unsigned seed : test::seeds({1, 2, 3})) {
        std::mt19937 rng(seed);
        std::uniform_int_distribution<int> coarse(1, 6);  // few values: many ties
        std::vector<tools::BenchRun> runs(25);
        for (tools::BenchRun& r : runs) {
            r.median = 0.1 * coarse(rng);
            r.error.rmse = 0.01 * coarse(rng);
        }
        const std::vector<std::size_t> front = tools::paretoFront(runs);
        for (std::size_t i = 0; i < runs.size(); ++i) {
            bool dominated = false;
            for (const tools::BenchRun& o : runs) {
                if ((o.median < runs[i].median && o.error.rmse <= runs[i].error.rmse) ||
                    (o.median <= runs[i].median && o.error.rmse < runs[i].error.rmse))
                    dominated = true;
            }
            const bool onFront = std::find(front.begin(), front.end(), i) != front.end();
            EXPECT_EQ(onFront, !dominated) << "seed " << seed << " run " << i;
        }
        for (std::size_t k = 1; k < front.size(); ++k) {
            EXPECT_LE(runs[front[k - 1]].median, runs[front[k]].median) << "seed " << seed;
            // Along the front, slower runs are more accurate.
            EXPECT_GE(runs[front[k - 1]].error.rmse, runs[front[k]].error.rmse) << "seed " << seed;
        }
    }
}

TEST(BenchFigure, EveryCharacterHasItsOwnGlyph) {
    const std::string drawn = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ .,-+:=/()%^_?";
    for (std::size_t i = 0; i < drawn.size(); ++i) {
        EXPECT_TRUE(tools::hasGlyph(drawn[i])) << drawn[i];
        for (std::size_t j = 0; j < i; ++j) {
            EXPECT_NE(std::memcmp(tools::glyphRows(drawn[i]), tools::glyphRows(drawn[j]),
                                  tools::kGlyphHeight),
                      0)
                << drawn[i] << " and " << drawn[j];
        }
    }
    EXPECT_TRUE(tools::hasGlyph('e'));  // as its capital
    EXPECT_EQ(std::memcmp(tools::glyphRows('e'), tools::glyphRows('E'), tools::kGlyphHeight), 0);
    EXPECT_FALSE(tools::hasGlyph('#'));
    EXPECT_EQ(std::memcmp(tools::glyphRows('#'), tools::glyphRows('?'), tools::kGlyphHeight), 0);
    EXPECT_EQ(tools::textWidth("RMSE", 2), 4 * 12 - 2);
    EXPECT_EQ(tools::textWidth("", 3), 0);
}

// The figure of a made-up report: its layout, the renders and error maps where they belong,
// labels under every column inside it, and each run's point in its filter's colour where the
// log scales put it (the fastest, most wrong run at the left, the slowest, most accurate at
// the right).
TEST(BenchFigure, LabelsAndThePlotOfErrorAgainstTime) {
    const int w = 192, h = 160;
    auto image = [&](float v) {
        io::Image im;
        im.width = w;
        im.height = h;
        im.rgba.assign(4u * w * h, v);
        return im;
    };
    tools::BenchReport r;
    r.referenceStep = 0.125;
    r.referenceChange = 1e-4;
    r.references.push_back({filters::FilterKind::Trilinear, image(0.5f)});
    const filters::FilterKind kinds[] = {filters::FilterKind::Trilinear,
                                         filters::FilterKind::CatmullRom};
    const double medians[2][2] = {{0.1, 0.2}, {0.4, 0.8}},
                 errors[2][2] = {{0.1, 0.05}, {0.04, 0.01}};
    const double steps[2] = {1.0, 0.5};
    for (int f = 0; f < 2; ++f) {
        for (int s = 0; s < 2; ++s) {
            tools::BenchRun run;
            run.filter = kinds[f];
            run.step = steps[s];
            run.path = device::Path::March;
            run.median = medians[f][s];
            run.error.rmse = errors[f][s];
            r.runs.push_back(run);
            r.images.push_back({kinds[f], steps[s], image(f == 0 ? 0.3f : 0.52f)});
        }
    }
    const io::Image fig = tools::benchFigure(r, 0.5, 10.0);
    const int gap = 4, scale = 2, line = (tools::kGlyphHeight + 3) * scale;
    const int plotX = 3 * (w + gap), plotW = 2 * h + gap;
    ASSERT_EQ(fig.width, plotX + plotW);
    ASSERT_EQ(fig.height, 2 * h + gap + 4 * line + gap);
    EXPECT_EQ(fig.pixel(5, 5)[0], 0.5f);                   // the reference
    EXPECT_EQ(fig.pixel(w + gap + 5, 5)[0], 0.3f);         // trilinear
    EXPECT_EQ(fig.pixel(2 * (w + gap) + 5, 5)[0], 0.52f);  // Catmull-Rom
    // Error maps on the black-red-yellow-white ramp: |0.3 - 0.5| x 10 is past its top (white),
    // |0.52 - 0.5| x 10 = 0.2 in its red third.
    EXPECT_EQ(fig.pixel(w + gap + 5, h + gap + 5)[2], 1.0f);
    EXPECT_NEAR(fig.pixel(2 * (w + gap) + 5, h + gap + 5)[0], 0.6f, 1e-5f);
    EXPECT_EQ(fig.pixel(2 * (w + gap) + 5, h + gap + 5)[1], 0.0f);
    // Every column's label strip has text in it, and none leaks into the next column.
    auto lit = [&](int x0, int x1, int y0, int y1, const float* rgb) {
        int n = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
                n += rgb ? (fig.pixel(x, y)[0] == rgb[0] && fig.pixel(x, y)[1] == rgb[1] &&
                            fig.pixel(x, y)[2] == rgb[2])
                         : (fig.pixel(x, y)[0] > 0.0f);
        return n;
    };
    const int labelY = 2 * h + 2 * gap;
    for (int col = 0; col < 3; ++col) {
        EXPECT_GT(lit(col * (w + gap), col * (w + gap) + w, labelY, fig.height, nullptr), 0)
            << "column " << col;
        EXPECT_EQ(lit(col * (w + gap) + w, (col + 1) * (w + gap), labelY, fig.height, nullptr), 0)
            << "gap after column " << col;
    }
    // The filters' names in their colours: Catmull-Rom's under its column.
    const float* cr = tools::benchFilterColour(filters::FilterKind::CatmullRom);
    const float* tri = tools::benchFilterColour(filters::FilterKind::Trilinear);
    EXPECT_GT(lit(2 * (w + gap), 3 * (w + gap), labelY, labelY + line, cr), 0);
    EXPECT_EQ(lit(w + gap, 2 * (w + gap), labelY, labelY + line, cr), 0);
    // In the plot (above the strip), the trilinear points lie left of the Catmull-Rom ones
    // (faster) and the right-most point is the lowest (most accurate).
    auto centroidX = [&](const float* rgb) {
        double sx = 0.0;
        int n = 0;
        for (int y = 0; y < 2 * h + gap; ++y)
            for (int x = plotX; x < fig.width; ++x)
                if (fig.pixel(x, y)[0] == rgb[0] && fig.pixel(x, y)[1] == rgb[1] &&
                    fig.pixel(x, y)[2] == rgb[2]) {
                    sx += x;
                    ++n;
                }
        return n ? sx / n : -1.0;
    };
    const double triX = centroidX(tri), crX = centroidX(cr);
    ASSERT_GT(triX, 0.0);
    ASSERT_GT(crX, 0.0);
    EXPECT_LT(triX, crX);
    int rightX = -1, rightY = -1, leftX = fig.width, leftY = -1;
    for (int y = 0; y < 2 * h + gap; ++y)
        for (int x = plotX; x < fig.width; ++x) {
            const float* p = fig.pixel(x, y);
            const bool marker = (p[0] == cr[0] && p[1] == cr[1] && p[2] == cr[2]) ||
                                (p[0] == tri[0] && p[1] == tri[1] && p[2] == tri[2]);
            if (marker && x > rightX) {
                rightX = x;
                rightY = y;
            }
            if (marker && x < leftX) {
                leftX = x;
                leftY = y;
            }
        }
    EXPECT_GT(rightY, leftY);  // image rows grow downwards: the accurate run is lower
    EXPECT_THROW(tools::benchFigure(r, 0.25, 10.0), InputError);
}
