// Extreme values on the host: the voxel policy (filters/voxel_policy.h) at brick extraction,
// filters and shading fed with the largest values the policy lets through, transfer functions
// with zero and infinite extinction, Catmull-Rom overshoot against the clamped lookup, and the
// accepted --step range. Each check states the expected value, not only "no crash".
#include "base/errors.h"
#include "base/expm1_shared.h"
#include "brick/brick.h"
#include "filters/filter.h"
#include "filters/voxel_policy.h"
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "render/transfer_function.h"
#include "tests/support/grids.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

using namespace vdbmarch;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kDenormal = 1e-40f;

TEST(VoxelPolicy, MapsEveryKindOfValue) {
    const float nan = filters::nanReplacement(0.25f);
    EXPECT_EQ(nan, 0.25f);
    EXPECT_EQ(filters::sanitizeVoxel(kNaN, nan), 0.25f);
    EXPECT_EQ(filters::sanitizeVoxel(kInf, nan), filters::kVoxelLimit);
    EXPECT_EQ(filters::sanitizeVoxel(-kInf, nan), -filters::kVoxelLimit);
    EXPECT_EQ(filters::sanitizeVoxel(1e38f, nan), filters::kVoxelLimit);
    EXPECT_EQ(filters::sanitizeVoxel(-3e38f, nan), -filters::kVoxelLimit);
    EXPECT_EQ(filters::sanitizeVoxel(kDenormal, nan), 0.0f);
    EXPECT_EQ(filters::sanitizeVoxel(-kDenormal, nan), 0.0f);
    for (float v : {0.0f, 1.0f, -2.5f, 1e-37f, 1e37f, -1e37f, 1.2e-38f}) {
        EXPECT_EQ(filters::sanitizeVoxel(v, nan), v) << v;
        EXPECT_FALSE(filters::needsSanitizing(v)) << v;
    }
    // A background the filters could not take is not used for NaN either.
    EXPECT_EQ(filters::nanReplacement(kNaN), 0.0f);
    EXPECT_EQ(filters::nanReplacement(kInf), 0.0f);
    EXPECT_EQ(filters::nanReplacement(kDenormal), 0.0f);
}

TEST(VoxelPolicy, BrickExtractionAppliesIt) {
    io::initialize();
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.5f);
    auto acc = g->getAccessor();
    const openvdb::Coord c[5] = {{1, 2, 3}, {4, 4, 4}, {5, 1, 0}, {2, 6, 7}, {7, 7, 7}};
    const float v[5] = {kNaN, kInf, -kInf, kDenormal, 1e38f};
    const float want[5] = {0.5f, filters::kVoxelLimit, -filters::kVoxelLimit, 0.0f,
                           filters::kVoxelLimit};
    for (int i = 0; i < 5; ++i)
        acc.setValue(c[i], v[i]);
    acc.setValue(openvdb::Coord(0, 0, 0), 2.0f);
    const brick::BrickLayout layout{8, 1, 2};
    std::vector<float> dst(layout.voxels());
    const brick::BrickRange r = brick::extractBrick(*g, layout, openvdb::Coord(0), dst.data());
    const int d = layout.dim();
    for (int i = 0; i < 5; ++i) {
        const openvdb::Coord b = c[i] - layout.paddedBox(openvdb::Coord(0)).min();
        EXPECT_EQ(dst[(static_cast<std::size_t>(b.z()) * d + b.y()) * d + b.x()], want[i]) << i;
    }
    for (float x : dst)
        EXPECT_TRUE(std::isfinite(x));
    EXPECT_TRUE(r.nonFinite);
    EXPECT_EQ(r.min, -filters::kVoxelLimit);
    EXPECT_EQ(r.max, filters::kVoxelLimit);

    // A brick of ordinary values is not marked.
    openvdb::FloatGrid::Ptr plain = test::makeGrid<openvdb::FloatGrid>(0.0f);
    plain->getAccessor().setValue(openvdb::Coord(3), 1.0f);
    const brick::BrickRange p = brick::extractBrick(*plain, layout, openvdb::Coord(0), dst.data());
    EXPECT_FALSE(p.nonFinite);
    EXPECT_EQ(p.max, 1.0f);
}

McShading whiteLightAlongX() {
    McShading sh{};
    for (int r = 0; r < 3; ++r)
        sh.gradToWorld[4 * r + r] = 1.0f;
    sh.light[0] = 1.0f;
    sh.light[3] = 1.0f;
    sh.ka = 0.0f;
    sh.kd = 1.0f;
    sh.ks = 0.0f;
    sh.shininess = 1.0f;
    sh.minGradient = 1e-6f;
    sh.aoStrength = 1.0f;
    return sh;
}

// Taps of the largest magnitudes the policy lets through, mixed in sign, through the float
// classification the device runs: every filter, gradient, occlusion and the shading must give
// finite results (the bilateral range constant of a range of 2e37 underflows to 0).
TEST(VoxelPolicy, FiltersStayFiniteAtTheLimit) {
    const float L = filters::kVoxelLimit;
    const std::vector<float> table = {0, 0, 0, 0, 1, 1, 1, 1};
    const filters::TfTable tf{table.data(), -static_cast<double>(L), 1.0 / (2.0 * L), 2};
    McShading sh = whiteLightAlongX();
    sh.minGradient = static_cast<float>(1e-4 * 2 * L);
    sh.bilateralRangeK = static_cast<float>(1.0 / (2.0 * (0.2 * L) * (0.2 * L)));
    EXPECT_EQ(sh.bilateralRangeK, 0.0f);
    const float view[3] = {0.0f, 0.0f, 1.0f};
    for (const auto& f : filters::allFilters()) {
        for (bool ao : {false, true}) {
            const filters::FilterConfig config =
                filters::configureFilters(f.kind, filters::Shading::Phong, ao, 2);
            const int n = config.taps();
            std::vector<float> taps(static_cast<std::size_t>(n) * n * n);
            for (std::size_t i = 0; i < taps.size(); ++i)
                taps[i] = (i * 2654435761u) % 3 == 0 ? -L : L;
            for (float fx : {0.0f, 0.3f, 0.999f}) {
                const float frac[3] = {fx, 0.5f, 0.25f};
                float rgbs[4];
                filters::classify(config, taps.data(), frac, tf, sh, view, rgbs);
                for (float c : rgbs)
                    EXPECT_TRUE(std::isfinite(c)) << f.name << " ao " << ao << " f " << fx;
            }
        }
    }
}

TEST(VoxelPolicy, ShadingOfHugeGradientsHasAFiniteDirection) {
    // A ramp along x of slope m: the gradient is (m, 0, 0), its square overflows a float for
    // m above 1.8e19; the normal must still be +x (n . l = 1, colour 1 with kd = 1).
    const std::vector<float> table = {1, 1, 1, 1, 1, 1, 1, 1};
    const filters::TfTable tf{table.data(), 0.0, 1.0, 2};
    const McShading sh = whiteLightAlongX();
    const float view[3] = {1.0f, 0.0f, 0.0f};
    const filters::FilterConfig config =
        filters::configureFilters(filters::FilterKind::Gradient, filters::Shading::Auto, false, 2);
    const int n = config.taps();
    for (float m : {1e-3f, 1.0f, 1e30f, 2e36f}) {
        std::vector<float> taps(static_cast<std::size_t>(n) * n * n);
        for (std::size_t i = 0; i < taps.size(); ++i)
            taps[i] = m * static_cast<float>(static_cast<int>(i % n) - config.lo);
        const float frac[3] = {0.5f, 0.5f, 0.5f};
        float rgbs[4];
        filters::classify(config, taps.data(), frac, tf, sh, view, rgbs);
        EXPECT_NEAR(rgbs[0], 1.0f, 1e-5f) << m;
        EXPECT_NEAR(rgbs[3], 1.0f, 1e-6f) << m;
    }
}

TEST(TransferFunction, InfiniteExtinctionIsCappedAndFinite) {
    // A density scale of 1e300 makes sigma = inf in float; the table caps it.
    const render::TransferFunction tf = render::makeTransferPreset("heat", 0.0, 1.0, 1e300);
    for (float x : tf.table)
        EXPECT_TRUE(std::isfinite(x));
    double out[4];
    for (double v : {-1.0, 0.0, 1e-9, 0.5, 1.0, 2.0}) {
        tf.lookup(v, out);
        for (double c : out)
            EXPECT_TRUE(std::isfinite(c)) << v;
        EXPECT_GE(out[3], 0.0);
        EXPECT_LE(out[3], static_cast<double>(static_cast<float>(render::kSigmaOpaque)));
    }
    tf.lookup(1.0, out);
    EXPECT_EQ(out[3], static_cast<double>(static_cast<float>(render::kSigmaOpaque)));
    // Zero extinction: every lookup is transparent.
    const render::TransferFunction zero = render::makeTransferPreset("density", 0.0, 1.0, 0.0);
    for (double v : {-1.0, 0.0, 0.5, 1.0, 2.0}) {
        zero.lookup(v, out);
        EXPECT_EQ(out[3], 0.0) << v;
    }
    EXPECT_EQ(zero.maxSigma(-1e30, 1e30), 0.0);
}

TEST(CatmullRom, OvershootNextToAStepEdgeClampsIntoTheTransferDomain) {
    // A step from 0 to 1 at x = 0: the cubic leaves [0, 1] on both sides of the edge.
    auto step = [](int i, int, int) { return i >= 0 ? 1.0 : 0.0; };
    double lowest = 1.0, highest = 0.0;
    for (double x = -2.0; x <= 2.0; x += 1.0 / 64) {
        const double v = filters::sampleValueWith(MC_VALUE_CATMULL_ROM, step, x, 0.0, 0.0);
        lowest = std::min(lowest, v);
        highest = std::max(highest, v);
    }
    EXPECT_LT(lowest, -0.05);  // Keys' kernel: about -0.074 one cell before the edge
    EXPECT_GT(highest, 1.05);
    // A table with distinct ends: red at 0, green at 1. Overshoot maps to the ends exactly.
    render::TransferFunction tf = render::makeTransferPreset("density", 0.0, 1.0, 1.0);
    for (int i = 0; i < tf.size(); ++i) {
        const double u = static_cast<double>(i) / (tf.size() - 1);
        tf.table[4 * i + 0] = static_cast<float>(1.0 - u);
        tf.table[4 * i + 1] = static_cast<float>(u);
    }
    double lo[4], hi[4], atLo[4], atHi[4];
    tf.lookup(lowest, lo);
    tf.lookup(highest, hi);
    tf.lookup(0.0, atLo);
    tf.lookup(1.0, atHi);
    for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(lo[c], atLo[c]);
        EXPECT_EQ(hi[c], atHi[c]);
    }
    double nanOut[4];
    tf.lookup(std::numeric_limits<double>::quiet_NaN(), nanOut);
    for (int c = 0; c < 4; ++c)
        EXPECT_EQ(nanOut[c], atLo[c]);
}

TEST(StepLimits, ZeroNegativeAndTinyAreRefusedLargeIsAcceptedWithAWarning) {
    render::RenderSettings s;
    for (double bad :
         {0.0, -1.0, -1e-9, 1e-4, 2e6, static_cast<double>(kInf), static_cast<double>(kNaN)}) {
        s.step = bad;
        try {
            render::validateSettings(s);
            ADD_FAILURE() << "step " << bad << " accepted";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find("--step"), std::string::npos) << m;
            EXPECT_NE(m.find("0.001 to 1e+06"), std::string::npos) << m;
        }
    }
    for (double ok : {1e-3, 0.5, 1.0, 8.0}) {
        s.step = ok;
        EXPECT_NO_THROW(render::validateSettings(s)) << ok;
        EXPECT_TRUE(render::settingsWarnings(s).empty()) << ok;
    }
    for (double large : {8.5, 1e3, 1e6}) {
        s.step = large;
        EXPECT_NO_THROW(render::validateSettings(s)) << large;
        const std::vector<std::string> w = render::settingsWarnings(s);
        ASSERT_EQ(w.size(), 1u) << large;
        EXPECT_NE(w[0].find("--step"), std::string::npos);
    }
}

TEST(TransferRange, NonFiniteVoxelsDoNotStretchThePresetRange) {
    io::initialize();
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    auto acc = g->getAccessor();
    acc.setValue(openvdb::Coord(0), 2.0f);
    acc.setValue(openvdb::Coord(1), kInf);
    acc.setValue(openvdb::Coord(2), kNaN);
    acc.setValue(openvdb::Coord(3), -kInf);
    render::RenderSettings s;
    const render::TransferFunction tf = render::resolveTransferFunction(s, *g);
    EXPECT_EQ(tf.lo, 0.0);
    EXPECT_EQ(tf.hi, 2.0);
    // A finite value beyond the voxel limit is clamped first, like the voxel itself.
    acc.setValue(openvdb::Coord(4), 3e38f);
    const render::TransferFunction big = render::resolveTransferFunction(s, *g);
    EXPECT_EQ(big.hi, static_cast<double>(filters::kVoxelLimit));
}

// Error of got against the exact value, in ulps of the exact value's float rounding.
double ulpsOff(float got, double exact) {
    const float rounded = static_cast<float>(exact);
    const double ulp = std::nextafter(std::fabs(rounded), kInf) - std::fabs(rounded);
    return std::fabs(static_cast<double>(got) - exact) / ulp;
}

struct UlpSweep {
    double worst = 0.0;
    float worstAt = 0.0f;
    std::uint32_t visited = 0;
};

// The worst error of fn against exact (in double) over the negative floats from -0 down to the
// one with bits lastBits, every 97th by bit pattern (all binades, all mantissa regions), and
// `near` floats each side of the argument reduction's switch points -(k - 1/2) ln2 for
// k = 1 .. kMax (beyond them stepping by `step`).
template <class Fn, class Exact>
UlpSweep sweepNegativeFloats(
    Fn fn, Exact exact, std::uint32_t lastBits, int kMax, int near, float step) {
    const auto error = [&](float x) { return ulpsOff(fn(x), exact(static_cast<double>(x))); };
    UlpSweep sweep;
    for (std::uint32_t bits = 0x80000000u; bits <= lastBits; bits += 97u) {
        float x;
        std::memcpy(&x, &bits, sizeof x);
        const double e = error(x);
        if (e > sweep.worst) {
            sweep.worst = e;
            sweep.worstAt = x;
        }
        ++sweep.visited;
    }
    for (int k = 1; k <= kMax; ++k) {
        const float at = static_cast<float>(-(k - 0.5) * std::log(2.0));
        float x = at;
        for (int i = 0; i < near; ++i, x = std::nextafter(x, 0.0f)) {
            sweep.worst = std::max(sweep.worst, error(x));
            sweep.worst = std::max(sweep.worst, error(std::nextafter(at, -kInf) - i * step));
        }
    }
    return sweep;
}

// The compositing's expm1 (base/expm1_shared.h) against double expm1: floats of [-20, 0],
// the boundaries of the argument reduction (k = -1 .. -26), and the special values. (An
// exhaustive run over every float found 0.88 ulp at worst for x <= 0.)
TEST(Expm1, WithinAnUlpOfDoubleExpm1AndExactAtTheLimits) {
    const UlpSweep sweep =
        sweepNegativeFloats([](float x) { return mc_expm1f(x); },
                            [](double x) { return std::expm1(x); }, 0xC1A00000u, 26, 64, 1e-7f);
    EXPECT_GT(sweep.visited, 10000000u);
    EXPECT_LE(sweep.worst, 1.0) << "at " << sweep.worstAt;
    // Tiny arguments keep their precision (the reason for expm1), large ones reach -1.
    EXPECT_EQ(mc_expm1f(0.0f), 0.0f);
    EXPECT_EQ(mc_expm1f(-1e-30f), -1e-30f);
    EXPECT_EQ(mc_expm1f(kDenormal * -1.0f), -kDenormal);
    EXPECT_EQ(mc_expm1f(-17.5f), -1.0f);
    EXPECT_EQ(mc_expm1f(-1e30f), -1.0f);
    EXPECT_EQ(mc_expm1f(-kInf), -1.0f);
    EXPECT_TRUE(std::isnan(mc_expm1f(kNaN)));
    EXPECT_EQ(mc_expm1f(1e30f), kInf);
    // Positive arguments (not used by the compositing): 1.44 ulp at worst over every float.
    for (float x = 1e-6f; x < 88.0f; x *= 1.001f)
        EXPECT_LE(ulpsOff(mc_expm1f(x), std::expm1(static_cast<double>(x))), 1.5) << x;
}

// The compositing's transmittance exp (base/expm1_shared.h) against double exp: floats of
// [-87, 0], both sides of the reduction's switch points (k = -1 .. -125), and the limits of
// its range. (An exhaustive run over every float of [-87, 0] found 0.99 ulp at worst.)
TEST(Exp, WithinAnUlpOfDoubleExpAndExactAtTheLimits) {
    const UlpSweep sweep =
        sweepNegativeFloats([](float x) { return mc_expf(x); },
                            [](double x) { return std::exp(x); }, 0xC2AE0000u, 125, 16, 1e-6f);
    EXPECT_GT(sweep.visited, 10000000u);
    EXPECT_LE(sweep.worst, 1.0) << "at " << sweep.worstAt;
    EXPECT_EQ(mc_expf(0.0f), 1.0f);
    EXPECT_EQ(mc_expf(-0.0f), 1.0f);
    EXPECT_EQ(mc_expf(-kDenormal), 1.0f);
    EXPECT_EQ(mc_expf(-87.5f), 0.0f);
    EXPECT_EQ(mc_expf(-kInf), 0.0f);
    EXPECT_TRUE(std::isnan(mc_expf(kNaN)));
    EXPECT_EQ(mc_expf(1e30f), kInf);
    EXPECT_EQ(mc_expf(kInf), kInf);
}

}  // namespace
