// The image of a finished frame from its accumulators (render::imageFromAccumulators), which
// converts in place and in parallel: every pixel of a frame large enough to be split among
// threads, against the definitions of each mode pixel by pixel, and dvr's alpha against its
// closed form 1 - exp(-tau).
#include "render/modes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace vdbmarch;

namespace {

struct Frame {
    int width = 0, height = 0;
    std::vector<float> acc, aux;
};

// Accumulators of every kind a mode leaves: optical depths from 0 to far past opaque, a few
// exactly 0, and depths found at some pixels only (aux[2] != 0).
Frame randomFrame(int width, int height, std::uint32_t seed) {
    Frame f;
    f.width = width;
    f.height = height;
    const std::size_t n = static_cast<std::size_t>(width) * height;
    f.acc.resize(4 * n);
    f.aux.resize(4 * n);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::uniform_real_distribution<float> tau(0.0f, 40.0f);
    for (std::size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c)
            f.acc[4 * i + c] = unit(rng);
        f.acc[4 * i + 3] = i % 7 == 0 ? 0.0f : (i % 11 == 0 ? 1e-7f * unit(rng) : tau(rng));
        f.aux[4 * i] = unit(rng) * 1e-9f;
        f.aux[4 * i + 1] = 100.0f * unit(rng);
        f.aux[4 * i + 2] = i % 3 == 0 ? 0.0f : 1.0f;
        f.aux[4 * i + 3] = unit(rng);
    }
    return f;
}

bool sameBits(float a, float b) {
    std::uint32_t x = 0, y = 0;
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    return x == y;
}

// Each pixel as the mode defines it (render/modes.h, device/frame_shared.h), one at a time.
void expectEveryPixel(const Frame& f, const io::Image& image, render::RenderMode mode) {
    ASSERT_EQ(image.width, f.width);
    ASSERT_EQ(image.height, f.height);
    const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
    ASSERT_EQ(image.rgba.size(), 4 * n);
    ASSERT_EQ(image.depth.size(), n);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const float* a = &f.acc[4 * i];
        float want[4] = {a[0], a[1], a[2], a[3]};
        if (mode == render::RenderMode::Dvr)
            want[3] = static_cast<float>(-std::expm1(-static_cast<double>(a[3])));
        else if (mode == render::RenderMode::Iso && a[3] == 0.0f)
            want[0] = want[1] = want[2] = 0.0f;
        const bool shows = mode == render::RenderMode::Dvr || want[3] > 0.0f;
        const float depth = f.aux[4 * i + 2] != 0.0f && shows
                                ? f.aux[4 * i + 1]
                                : std::numeric_limits<float>::infinity();
        bool ok = sameBits(image.depth[i], depth);
        for (int c = 0; c < 4; ++c)
            ok = ok && sameBits(image.rgba[4 * i + c], want[c]);
        if (!ok && ++wrong <= 5)
            ADD_FAILURE() << "pixel " << i << " of " << n;
    }
    EXPECT_EQ(wrong, 0u);
}

TEST(FrameImage, EveryPixelOfEveryModeAsItsDefinitionSays) {
    // More pixels than one thread's share, not a multiple of any chunk.
    const Frame f = randomFrame(1031, 517, 20261225u);
    for (render::RenderMode mode :
         {render::RenderMode::Dvr, render::RenderMode::Mip, render::RenderMode::Iso}) {
        render::ModePlan plan;
        plan.mode = mode;
        // A copy each: the image takes over the storage of the accumulators it is given.
        const io::Image image =
            render::imageFromAccumulators(f.acc, f.aux, f.width, f.height, plan);
        SCOPED_TRACE(render::modeName(mode));
        expectEveryPixel(f, image, mode);
    }
}

TEST(FrameImage, DvrAlphaIsOneMinusExpOfTheOpticalDepth) {
    const Frame f = randomFrame(640, 480, 7u);
    render::ModePlan plan;
    const io::Image image = render::imageFromAccumulators(f.acc, f.aux, f.width, f.height, plan);
    const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double tau = f.acc[4 * i + 3];
        // 1 - exp(-tau), by its series where the difference would cancel in double.
        const double closed = tau < 1e-3
                                  ? tau * (1.0 - tau / 2.0 * (1.0 - tau / 3.0 * (1.0 - tau / 4.0)))
                                  : 1.0 - std::exp(-tau);
        const float alpha = image.rgba[4 * i + 3];
        ASSERT_GE(alpha, 0.0f) << i;
        ASSERT_LE(alpha, 1.0f) << i;
        // Within a float's rounding of the closed form: half an ulp, 2^-24 relative (relative,
        // as tau may be tiny); the closed form's own error in double is far below that.
        worst = std::max(worst, std::abs(alpha - closed) / std::max(closed, 1e-30));
        if (tau == 0.0) {
            EXPECT_EQ(alpha, 0.0f) << i;
        }
    }
    EXPECT_LE(worst, std::ldexp(1.0, -24) * (1.0 + 1e-9));
}

TEST(FrameImage, WithoutTheSecondAccumulatorNoPixelHasADepth) {
    Frame f = randomFrame(300, 200, 3u);
    render::ModePlan plan;
    const io::Image image = render::imageFromAccumulators(f.acc, {}, f.width, f.height, plan);
    for (float d : image.depth)
        ASSERT_TRUE(std::isinf(d) && d > 0.0f);
}

}  // namespace
