// The filters' C++ reference: exactness properties every filter must have.
#include "filters/filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using vdbmarch::filters::FilterKind;
using vdbmarch::filters::sampleAt;

namespace {

double linearField(int i, int j, int k) {
    return 0.5 + 0.25 * i - 0.125 * j + 2.0 * k;
}
double quadraticField(int i, int j, int k) {
    return 1.0 + 0.5 * i * i - 0.25 * j * k + 0.75 * k * k + 0.3 * i * j - j;
}

TEST(TrilinearFilter, ReproducesLinearFieldsExactly) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-20.0, 20.0);
    for (int n = 0; n < 1000; ++n) {
        const double x = u(rng), y = u(rng), z = u(rng);
        const double expected = 0.5 + 0.25 * x - 0.125 * y + 2.0 * z;
        EXPECT_NEAR(sampleAt<double>(FilterKind::Trilinear, linearField, x, y, z), expected, 1e-12)
            << x << "," << y << "," << z;
    }
}

TEST(CatmullRomFilter, InterpolatesVoxelValues) {
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto noise = [&](int i, int j, int k) {
        return std::sin(1.7 * i + 0.3) * std::cos(0.9 * j - 1.1 * k) + 0.1 * k;
    };
    for (int i = -3; i <= 3; ++i) {
        for (int j = -3; j <= 3; ++j) {
            for (int k = -3; k <= 3; ++k) {
                EXPECT_NEAR(sampleAt<double>(FilterKind::CatmullRom, noise, i, j, k),
                            noise(i, j, k), 1e-13);
            }
        }
    }
}

TEST(CatmullRomFilter, ReproducesQuadratics) {
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> u(-10.0, 10.0);
    for (int n = 0; n < 1000; ++n) {
        const double x = u(rng), y = u(rng), z = u(rng);
        const double expected = 1.0 + 0.5 * x * x - 0.25 * y * z + 0.75 * z * z + 0.3 * x * y - y;
        EXPECT_NEAR(sampleAt<double>(FilterKind::CatmullRom, quadraticField, x, y, z), expected,
                    1e-10)
            << x << "," << y << "," << z;
    }
}

TEST(CatmullRomFilter, DoesNotReproduceCubics) {
    // A sanity check that the test above can fail: x^3 is not in Catmull-Rom's exact space.
    auto cubic = [](int i, int, int) { return static_cast<double>(i) * i * i; };
    EXPECT_GT(std::abs(sampleAt<double>(FilterKind::CatmullRom, cubic, 0.25, 0, 0) - 0.015625),
              1e-3);
}

TEST(Filters, WeightsSumToOne) {
    for (const auto& f : vdbmarch::filters::allFilters()) {
        std::mt19937 rng(14);
        std::uniform_real_distribution<double> u(-5.0, 5.0);
        auto one = [](int, int, int) { return 1.0; };
        for (int n = 0; n < 200; ++n) {
            const double x = u(rng), y = u(rng), z = u(rng);
            EXPECT_NEAR(sampleAt<double>(f.kind, one, x, y, z), 1.0, 1e-12) << f.name;
            EXPECT_NEAR(sampleAt<float>(f.kind, one, x, y, z), 1.0f, 1e-6f) << f.name;
        }
    }
}

TEST(Filters, SupportMatchesTheTaps) {
    // A unit impulse at the origin must influence exactly the positions whose cell base lies in
    // [-hi, lo]: that is what sizes the halo.
    for (const auto& f : vdbmarch::filters::allFilters()) {
        auto impulse = [](int i, int j, int k) { return (i == 0 && j == 0 && k == 0) ? 1.0 : 0.0; };
        for (int base = -f.hi - 2; base <= f.lo + 2; ++base) {
            const double v = sampleAt<double>(f.kind, impulse, base + 0.37, 0.21, 0.13);
            const bool inside = base >= -f.hi && base <= f.lo;
            if (inside) {
                EXPECT_NE(v, 0.0) << f.name << " base " << base;
            } else {
                EXPECT_EQ(v, 0.0) << f.name << " base " << base;
            }
        }
    }
}

TEST(Filters, UnknownNameListsTheFilters) {
    try {
        vdbmarch::filters::parseFilter("cubic");
        FAIL() << "no exception";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("catmull-rom"), std::string::npos) << e.what();
    }
}

}  // namespace
