// The filters' C++ reference (the shared sources compiled as C++): the properties each filter
// must have, checked against exact answers.
#include "filters/filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

using namespace vdbmarch::filters;

namespace {

double linearField(int i, int j, int k) {
    return 0.5 + 0.25 * i - 0.125 * j + 2.0 * k;
}
double quadraticField(int i, int j, int k) {
    return 1.0 + 0.5 * i * i - 0.25 * j * k + 0.75 * k * k + 0.3 * i * j - j;
}

struct Random3 {
    std::mt19937 rng;
    std::uniform_real_distribution<double> u;
    Random3(unsigned seed, double r) : rng(seed), u(-r, r) {}
    double operator()() { return u(rng); }
};

TEST(TrilinearFilter, ReproducesLinearFieldsExactly) {
    Random3 r(11, 20.0);
    for (int n = 0; n < 1000; ++n) {
        const double x = r(), y = r(), z = r();
        EXPECT_NEAR(sampleValueWith(MC_VALUE_TRILINEAR, linearField, x, y, z),
                    0.5 + 0.25 * x - 0.125 * y + 2.0 * z, 1e-12);
    }
}

TEST(CatmullRomFilter, InterpolatesVoxelValues) {
    auto noise = [](int i, int j, int k) {
        return std::sin(1.7 * i + 0.3) * std::cos(0.9 * j - 1.1 * k) + 0.1 * k;
    };
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j)
            for (int k = -3; k <= 3; ++k)
                EXPECT_NEAR(sampleValueWith(MC_VALUE_CATMULL_ROM, noise, i, j, k), noise(i, j, k),
                            1e-13);
}

TEST(CatmullRomFilter, ReproducesQuadratics) {
    Random3 r(13, 10.0);
    for (int n = 0; n < 1000; ++n) {
        const double x = r(), y = r(), z = r();
        const double expected = 1.0 + 0.5 * x * x - 0.25 * y * z + 0.75 * z * z + 0.3 * x * y - y;
        EXPECT_NEAR(sampleValueWith(MC_VALUE_CATMULL_ROM, quadraticField, x, y, z), expected,
                    1e-10);
    }
}

TEST(CatmullRomFilter, DoesNotReproduceCubics) {
    // The test above can fail: x^3 is outside Catmull-Rom's exact space.
    auto cubic = [](int i, int, int) { return static_cast<double>(i) * i * i; };
    EXPECT_GT(std::abs(sampleValueWith(MC_VALUE_CATMULL_ROM, cubic, 0.25, 0, 0) - 0.015625), 1e-3);
}

TEST(BSplineFilter, ReproducesLinearFieldsAndBiasesQuadraticsByAThird) {
    Random3 r(15, 10.0);
    auto square = [](int i, int, int) { return static_cast<double>(i) * i; };
    for (int n = 0; n < 500; ++n) {
        const double x = r(), y = r(), z = r();
        EXPECT_NEAR(sampleValueWith(MC_VALUE_BSPLINE, linearField, x, y, z),
                    0.5 + 0.25 * x - 0.125 * y + 2.0 * z, 1e-12);
        // The cubic B-spline kernel has variance 1/3: it smooths x^2 into x^2 + 1/3.
        EXPECT_NEAR(sampleValueWith(MC_VALUE_BSPLINE, square, x, y, z), x * x + 1.0 / 3.0, 1e-10);
    }
    // It does not interpolate: at a voxel of a spike it gives 2/3 of the spike.
    auto spike = [](int i, int j, int k) { return (i == 0 && j == 0 && k == 0) ? 1.0 : 0.0; };
    EXPECT_NEAR(sampleValueWith(MC_VALUE_BSPLINE, spike, 0, 0, 0), 8.0 / 27.0, 1e-12);
}

TEST(Filters, ValueWeightsSumToOne) {
    for (const FilterInfo& filter : filterTable()) {
        if (filter.part != FilterPart::Value)
            continue;
        Random3 r(14, 5.0);
        auto one = [](int, int, int) { return 1.0; };
        for (int n = 0; n < 200; ++n) {
            EXPECT_NEAR(sampleValueWith(filter.id, one, r(), r(), r(), 50.0), 1.0, 1e-12)
                << filter.name;
        }
    }
}

TEST(Filters, SupportMatchesTheTaps) {
    // A unit impulse at the origin influences exactly the samples whose cell base lies in
    // [-hi, lo]: that is what sizes the halo. (Every value filter of the table; the bilateral
    // one without its range term, a plain blur.)
    auto impulse = [](int i, int j, int k) { return (i == 0 && j == 0 && k == 0) ? 1.0 : 0.0; };
    for (const FilterInfo& c : filterTable()) {
        if (c.part != FilterPart::Value)
            continue;
        for (int base = -c.hi - 2; base <= c.lo + 2; ++base) {
            const double v = sampleValueWith(c.id, impulse, base + 0.37, 0.21, 0.13);
            if (base >= -c.hi && base <= c.lo) {
                EXPECT_NE(v, 0.0) << c.name << " base " << base;
            } else {
                EXPECT_EQ(v, 0.0) << c.name << " base " << base;
            }
        }
    }
}

TEST(Filters, ValuesStayWithinTheOvershootBoundWhichIsTight) {
    // The culling widens a brick's value range by the row's overshoot: no value may leave it.
    // Taps of 1 where a sample's weight is positive and 0 elsewhere give the largest value,
    // (L + 1) / 2 for L the sum of |weights|: at the centre of a cell that is the bound itself
    // for Catmull-Rom and Mitchell-Netravali (their negative lobes are deepest there).
    Random3 r(19, 6.0);
    std::mt19937 rng(20);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const FilterInfo& filter : filterTable()) {
        if (filter.part != FilterPart::Value)
            continue;
        const double bound = overshootBound(filter.id);
        EXPECT_EQ(bound, filter.overshoot) << filter.name;
        for (int n = 0; n < 300; ++n) {
            const unsigned salt = static_cast<unsigned>(rng());
            auto noise = [salt](int i, int j, int k) {
                std::uint32_t h =
                    static_cast<std::uint32_t>(i * 73856093 ^ j * 19349663 ^ k * 83492791) ^ salt;
                h = (h ^ (h >> 13)) * 0x5bd1e995u;
                return static_cast<double>(h >> 8 & 1);  // 0 or 1
            };
            const double v = sampleValueWith(filter.id, noise, r(), r(), r(), 50.0);
            EXPECT_GE(v, -bound - 1e-12) << filter.name;
            EXPECT_LE(v, 1.0 + bound + 1e-12) << filter.name;
        }
        if (!filter.separable || bound == 0.0)
            continue;
        // The sign of the weight of tap t along an axis at f = 1/2, from an impulse there (the
        // two other axes' weights of tap 0 at f = 1/2 are positive); then 1 under every
        // positive weight of the 3D product.
        auto sign = [&](int t) {
            auto impulse = [t](int i, int j, int k) {
                return (i == t && j == 0 && k == 0) ? 1.0 : 0.0;
            };
            return sampleValueWith(filter.id, impulse, 0.5, 0.5, 0.5) > 0.0 ? 1 : -1;
        };
        auto positive = [&](int i, int j, int k) {
            const bool inside = i >= -filter.lo && i <= filter.hi && j >= -filter.lo &&
                                j <= filter.hi && k >= -filter.lo && k <= filter.hi;
            return inside && sign(i) * sign(j) * sign(k) > 0 ? 1.0 : 0.0;
        };
        EXPECT_NEAR(sampleValueWith(filter.id, positive, 0.5, 0.5, 0.5) - 1.0, bound, 1e-12)
            << filter.name;
    }
}

TEST(MitchellNetravaliFilter, WeightsAreTheBCSplineKernel) {
    // Mitchell & Netravali's cubic for B = C = 1/3, written out from the paper's two pieces:
    // an impulse at voxel (i, j, k) gives the product of the kernel at the three distances.
    const double B = 1.0 / 3.0, C = 1.0 / 3.0;
    auto kernel = [&](double x) {
        x = std::abs(x);
        if (x < 1.0)
            return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x +
                    (6 - 2 * B)) /
                   6;
        if (x < 2.0) {
            return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
                    (8 * B + 24 * C)) /
                   6;
        }
        return 0.0;
    };
    const int id = valueFilterOf(FilterKind::MitchellNetravali);
    Random3 r(21, 4.0);
    for (int n = 0; n < 300; ++n) {
        const double x = r(), y = r(), z = r();
        const int i = static_cast<int>(std::floor(x)) + n % 4 - 1;
        const int j = static_cast<int>(std::floor(y)) + (n / 4) % 4 - 1;
        const int k = static_cast<int>(std::floor(z)) + (n / 16) % 4 - 1;
        auto impulse = [&](int a, int b, int c) {
            return (a == i && b == j && c == k) ? 1.0 : 0.0;
        };
        EXPECT_NEAR(sampleValueWith(id, impulse, x, y, z),
                    kernel(x - i) * kernel(y - j) * kernel(z - k), 1e-14);
    }
}

TEST(MitchellNetravaliFilter, ReproducesLinearFieldsAndDoesNotInterpolate) {
    const int id = valueFilterOf(FilterKind::MitchellNetravali);
    Random3 r(22, 10.0);
    for (int n = 0; n < 500; ++n) {
        const double x = r(), y = r(), z = r();
        EXPECT_NEAR(sampleValueWith(id, linearField, x, y, z), 0.5 + 0.25 * x - 0.125 * y + 2.0 * z,
                    1e-12);
    }
    // At a voxel the weights are 1/18, 16/18, 1/18 along each axis: a spike keeps (8/9)^3.
    auto spike = [](int i, int j, int k) { return (i == 0 && j == 0 && k == 0) ? 1.0 : 0.0; };
    EXPECT_NEAR(sampleValueWith(id, spike, 0, 0, 0), 512.0 / 729.0, 1e-14);
}

TEST(Filters, TheTableListsWhatFilterOffers) {
    // --filter offers the listed rows, in the table's order; a filter only the tests select
    // is in the table but not accepted by name.
    std::vector<std::string> listed;
    for (const FilterInfo& f : filterTable()) {
        if (f.listed)
            listed.push_back(f.name);
        EXPECT_EQ(filterInfo(f.kind).name, std::string(f.name));
        if (f.part == FilterPart::Value) {
            EXPECT_EQ(valueFilterInfo(f.id).kind, f.kind) << f.name;
        }
    }
    ASSERT_EQ(allFilters().size(), listed.size());
    for (std::size_t i = 0; i < listed.size(); ++i) {
        EXPECT_EQ(allFilters()[i].name, listed[i]);
        EXPECT_EQ(parseFilter(listed[i]).name, listed[i]);
    }
    EXPECT_EQ(filterNames(),
              "trilinear, catmull-rom, bspline, gradient, filtered-gradient, bilateral, "
              "ambient-occlusion");
    EXPECT_FALSE(filterInfo(FilterKind::MitchellNetravali).listed);
    EXPECT_THROW(parseFilter("mitchell-netravali"), std::exception);
    // Its configuration is a separable value filter alone, with plane sums.
    const FilterConfig c = configureFilters(FilterKind::MitchellNetravali, Shading::Auto, false, 2);
    EXPECT_EQ(c.lo, 1);
    EXPECT_EQ(c.hi, 2);
    EXPECT_TRUE(c.planeSums());
    EXPECT_EQ(c.marchSlices(), c.taps() + 1);
}

TEST(GradientFilters, AreExactForLinearFields) {
    Random3 r(16, 15.0);
    for (int kind : {MC_GRADIENT_CENTRAL, MC_GRADIENT_FILTERED}) {
        for (int n = 0; n < 300; ++n) {
            double g[3];
            sampleGradientWith(kind, linearField, r(), r(), r(), g);
            EXPECT_NEAR(g[0], 0.25, 1e-12) << kind;
            EXPECT_NEAR(g[1], -0.125, 1e-12) << kind;
            EXPECT_NEAR(g[2], 2.0, 1e-12) << kind;
        }
    }
}

TEST(GradientFilters, FilteredGradientSmoothsNoise) {
    // On a linear ramp with alternating noise, smoothing shrinks the gradient error.
    auto noisy = [](int i, int j, int k) {
        std::uint32_t h = static_cast<std::uint32_t>(i * 73856093 ^ j * 19349663 ^ k * 83492791);
        h = (h ^ (h >> 13)) * 0x5bd1e995u;
        return 0.5 * i + 0.2 * (static_cast<double>(h & 0xffff) / 65535.0 - 0.5);
    };
    double errCentral = 0.0, errFiltered = 0.0;
    Random3 r(17, 10.0);
    for (int n = 0; n < 200; ++n) {
        const double x = r(), y = r(), z = r();
        double gc[3], gf[3];
        sampleGradientWith(MC_GRADIENT_CENTRAL, noisy, x, y, z, gc);
        sampleGradientWith(MC_GRADIENT_FILTERED, noisy, x, y, z, gf);
        errCentral += std::abs(gc[0] - 0.5) + std::abs(gc[1]) + std::abs(gc[2]);
        errFiltered += std::abs(gf[0] - 0.5) + std::abs(gf[1]) + std::abs(gf[2]);
    }
    EXPECT_LT(errFiltered, 0.5 * errCentral);
}

TEST(BilateralFilter, LeavesAConstantFieldUnchanged) {
    auto constant = [](int, int, int) { return 0.7; };
    Random3 r(18, 6.0);
    for (int n = 0; n < 200; ++n) {
        EXPECT_NEAR(sampleValueWith(MC_VALUE_BILATERAL, constant, r(), r(), r(), 50.0), 0.7, 1e-12);
    }
}

TEST(BilateralFilter, KeepsAStepEdge) {
    auto step = [](int i, int, int) { return i >= 0 ? 1.0 : 0.0; };
    // Range sigma 0.1 (rangeK = 50): the other side of the step gets weight exp(-50).
    EXPECT_NEAR(sampleValueWith(MC_VALUE_BILATERAL, step, 0.3, 0.1, 0.2, 50.0), 1.0, 1e-12);
    EXPECT_NEAR(sampleValueWith(MC_VALUE_BILATERAL, step, -0.7, 0.1, 0.2, 50.0), 0.3, 1e-12);
    // Without the range term (rangeK 0) it is a plain Gaussian blur and the step softens.
    EXPECT_LT(sampleValueWith(MC_VALUE_BILATERAL, step, 0.3, 0.1, 0.2, 0.0), 0.9);
}

TEST(AmbientOcclusion, IsOneInEmptySpaceAndFallsInsideDenseRegions) {
    // A transfer function with sigma = 2 * value on [0, 1].
    const float table[8] = {1, 1, 1, 0, 1, 1, 1, 2};
    const TfTable tf{table, 0.0, 1.0, 2};
    auto empty = [](void*, int, int, int) { return 0.0; };
    auto dense = [](void*, int, int, int) { return 1.0; };
    auto ball = [](void*, int i, int j, int k) { return i * i + j * j + k * k <= 9 ? 1.0 : 0.0; };
    for (int R : {1, 2, 3}) {
        EXPECT_DOUBLE_EQ(sampleOcclusion(R, 1.0, tf, 0.3, -0.4, 0.7, empty, nullptr), 1.0);
        // Weights sum to one: tau = R * sigma exactly in a constant medium.
        EXPECT_NEAR(sampleOcclusion(R, 1.0, tf, 0.3, -0.4, 0.7, dense, nullptr), std::exp(-2.0 * R),
                    1e-12);
        const double centre = sampleOcclusion(R, 1.0, tf, 0.1, 0.1, 0.1, ball, nullptr);
        const double edge = sampleOcclusion(R, 1.0, tf, 3.1, 0.1, 0.1, ball, nullptr);
        const double outside = sampleOcclusion(R, 1.0, tf, 9.5, 0.1, 0.1, ball, nullptr);
        EXPECT_LT(centre, edge) << R;
        EXPECT_LT(edge, outside) << R;
        EXPECT_DOUBLE_EQ(outside, 1.0) << R;
    }
}

TEST(Filters, ConfigurationsPayOnlyForWhatTheyUse) {
    const FilterConfig tri = configureFilters(FilterKind::Trilinear, Shading::Auto, false, 2);
    EXPECT_EQ(tri.lo, 0);
    EXPECT_EQ(tri.hi, 1);
    EXPECT_EQ(tri.gradient, MC_GRADIENT_NONE);
    const FilterConfig lit = configureFilters(FilterKind::Trilinear, Shading::Phong, false, 2);
    EXPECT_EQ(lit.gradient, MC_GRADIENT_CENTRAL);
    EXPECT_EQ(lit.lo, 1);
    EXPECT_EQ(lit.hi, 2);
    const FilterConfig fg = configureFilters(FilterKind::FilteredGradient, Shading::Auto, false, 2);
    EXPECT_EQ(fg.gradient, MC_GRADIENT_FILTERED);
    EXPECT_EQ(fg.taps(), 6);
    const FilterConfig ao = configureFilters(FilterKind::AmbientOcclusion, Shading::Auto, false, 3);
    EXPECT_EQ(ao.aoRadius, 3);
    EXPECT_EQ(ao.taps(), 8);
    EXPECT_THROW(configureFilters(FilterKind::Trilinear, Shading::Auto, true, 4), std::exception);
}

TEST(Filters, UnknownNameListsTheFilters) {
    try {
        parseFilter("cubic");
        FAIL() << "no exception";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("ambient-occlusion"), std::string::npos) << e.what();
    }
}

}  // namespace
