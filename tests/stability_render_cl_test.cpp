// Stiff and extreme values through the device: extinction per step from 1e-8 to 1e6 and
// infinite against the analytic slab, convergence as the step shrinks (order measured),
// Catmull-Rom overshoot next to an edge, NaN / Inf / denormal / 1e38 voxels under the voxel
// policy (filters/voxel_policy.h), transfer functions with zero and infinite extinction.
#include "base/expm1_shared.h"
#include "device/opencl.h"
#include "filters/filter.h"
#include "filters/voxel_policy.h"
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>

using namespace vdbmarch;

namespace {

io::Image renderDevice(const openvdb::FloatGrid& grid,
                       const render::RenderSettings& s,
                       render::RenderStats* statsOut = nullptr) {
    render::RenderStats stats;
    io::Image img =
        render::renderFrame(grid, s, *test::openclContext(), *test::programCache(), stats);
    if (statsOut)
        *statsOut = stats;
    return img;
}

// Density 1 on x, y in [-12, 12), z in [0, L), seen head-on along -z by an orthographic camera
// whose pixel centres fall inside the slab's x, y extent.
constexpr int kSlabL = 20;
openvdb::FloatGrid::Ptr slabGrid() {
    io::initialize();
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    g->tree().fill(
        openvdb::CoordBBox(openvdb::Coord(-12, -12, 0), openvdb::Coord(11, 11, kSlabL - 1)), 1.0f,
        true);
    return g;
}
render::RenderSettings headOn() {
    render::RenderSettings s;
    s.camera.width = s.camera.height = 8;
    s.camera.orthographic = true;
    s.camera.translate = openvdb::Vec3d(0.3, -0.2, 100.0);
    s.camera.rotate = openvdb::Vec3d(0.0);
    s.camera.frame = 12.0;
    s.tfRange = std::make_pair(0.0, 1.0);
    s.cutoff = 0.0;
    s.brickSize = 8;
    return s;
}

void expectFiniteInRange(const io::Image& img, double maxColour, const std::string& what) {
    for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
        const float a = img.rgba[i + 3];
        ASSERT_TRUE(std::isfinite(a)) << what;
        ASSERT_GE(a, 0.0f) << what;
        ASSERT_LE(a, 1.0f) << what;
        for (int c = 0; c < 3; ++c) {
            ASSERT_TRUE(std::isfinite(img.rgba[i + c])) << what;
            ASSERT_GE(img.rgba[i + c], 0.0f) << what;
            // Premultiplied colour cannot exceed the brightest emission times the opacity.
            ASSERT_LE(img.rgba[i + c], maxColour * a * (1 + 1e-5) + 1e-7) << what;
        }
    }
}

TEST(StabilityRender, StiffExtinctionFrom1em8To1e6PerStepAndInfinite) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr slab = slabGrid();
    // sigma * step per sample, with step 1: L samples of optical depth x each.
    for (double x : {1e-8, 1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6, 1e300}) {
        for (device::Path path :
             {device::Path::Direct, device::Path::Lockstep, device::Path::March}) {
            render::RenderSettings s = headOn();
            s.densityScale = x;  // white emission, sigma = x * value
            s.path = path;
            const io::Image img = renderDevice(*slab, s);
            const std::string what = "x " + std::to_string(x) + " " + device::pathName(path);
            expectFiniteInRange(img, 1.0, what);
            // Infinite extinction is capped at kSigmaOpaque: opaque at the first sample.
            const double tau = std::min(x, render::kSigmaOpaque) * kSlabL;
            const double expected = -std::expm1(-tau);
            for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
                // Relative error: for x = 1e-8 the opacity is 2e-7 and must keep its digits.
                ASSERT_NEAR(img.rgba[i + 3], expected, 2e-6 * expected + 1e-12) << what;
                // White emission: colour equals opacity.
                ASSERT_NEAR(img.rgba[i + 0], expected, 2e-6 * expected + 1e-12) << what;
            }
        }
    }
}

// Convergence of the device image to a finely stepped reference as the step halves, on a
// smooth field (fog sphere, heat preset: colour varies along the ray). Prints the errors and
// the observed order; expects close to second order (1.5 at least; about 2 is measured) and a
// monotone decrease.
TEST(StabilityRender, ImageConvergesAsTheStepShrinks) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr sphere = samples::makeFogSphere(10.0, 1.0);
    render::RenderSettings s;
    s.camera.width = s.camera.height = 24;
    s.camera.translate = openvdb::Vec3d(30.0, 20.0, 35.0);
    s.camera.lookat = openvdb::Vec3d(0.0);
    s.transfer = "heat";
    s.densityScale = 0.3;
    s.cutoff = 0.0;
    s.brickSize = 8;
    s.step = 1.0 / 64;
    const io::Image fine = render::renderReferenceFrame(*sphere, s);
    double previous = 0.0;
    std::vector<double> errors;
    for (double h : {1.0, 0.5, 0.25, 0.125}) {
        s.step = h;
        const io::Image img = renderDevice(*sphere, s);
        const test::ImageDiff d = test::compareImages(img, fine);
        ASSERT_FALSE(d.nonFinite);
        errors.push_back(d.meanAbs);
        std::cout << "step " << h << " mean abs error " << d.meanAbs << " max " << d.maxAbs;
        if (previous > 0.0)
            std::cout << " order " << std::log2(previous / d.meanAbs);
        std::cout << "\n";
        if (previous > 0.0) {
            EXPECT_LT(d.meanAbs, previous) << "step " << h;
            EXPECT_GT(std::log2(previous / d.meanAbs), 1.5) << "step " << h;
        }
        previous = d.meanAbs;
    }
    EXPECT_GT(errors.front(), 1e-4);  // the coarse step is visibly wrong: the test can fail
}

TEST(StabilityRender, CatmullRomOvershootAtAnEdgeStaysInTheTransferDomain) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    // A box of value 1 in background 0: the cubic overshoots above 1 inside the edges (and
    // below 0 outside). The transfer function spans exactly [0, 1]: transparent except an
    // opaque green top end, so the overshoot must look up that end entry. (The background must
    // classify as transparent: bricks and the reference sample different stretches of it.)
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    g->tree().fill(openvdb::CoordBBox(openvdb::Coord(-6), openvdb::Coord(5)), 1.0f, true);
    test::TempDir dir;
    const std::string tfPath = dir.file("top.txt");
    {
        std::ofstream tf(tfPath);
        tf << "0 0 0 0 0\n0.97 0 0 0 0\n1 0 1 0 2\n";
    }
    render::RenderSettings s;
    s.camera.width = s.camera.height = 24;
    s.camera.translate = openvdb::Vec3d(15.0, 11.0, 24.0);
    s.camera.lookat = openvdb::Vec3d(0.0);
    s.transfer = tfPath;
    s.tfRange = std::make_pair(0.0, 1.0);
    s.filter = filters::FilterKind::CatmullRom;
    s.cutoff = 0.0;
    s.brickSize = 8;
    s.step = 0.5;
    const io::Image dev = renderDevice(*g, s);
    const io::Image ref = render::renderReferenceFrame(*g, s);
    expectFiniteInRange(dev, 1.0, "catmull-rom");
    const test::ImageDiff d = test::compareImages(dev, ref);
    EXPECT_LE(d.maxAbs, 2e-4) << test::describe(d);
    // Only the green end emits: the inside and its overshoot above 1 show, nothing else.
    double green = 0.0, other = 0.0;
    for (std::size_t i = 0; i < dev.rgba.size(); i += 4) {
        green += dev.rgba[i + 1];
        other += dev.rgba[i] + dev.rgba[i + 2];
    }
    EXPECT_GT(green, 1.0);
    EXPECT_EQ(other, 0.0);
}

// A blob with special values planted inside it.
openvdb::FloatGrid::Ptr blobWith(float special, int count) {
    io::initialize();
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    auto acc = g->getAccessor();
    for (int z = -7; z < 7; ++z)
        for (int y = -7; y < 7; ++y)
            for (int x = -7; x < 7; ++x) {
                const double r2 = (x * x + y * y + z * z) / 49.0;
                if (r2 < 1.0)
                    acc.setValue(openvdb::Coord(x, y, z), static_cast<float>(1.0 - r2));
            }
    for (int i = 0; i < count; ++i)
        acc.setValue(openvdb::Coord(-4 + 3 * (i % 3), -3 + 2 * (i % 4), -2 + i % 5), special);
    return g;
}

render::RenderSettings policySettings(filters::FilterKind f) {
    render::RenderSettings s;
    s.camera.width = s.camera.height = 20;
    s.camera.translate = openvdb::Vec3d(18.0, 10.0, 22.0);
    s.camera.lookat = openvdb::Vec3d(0.0);
    s.filter = f;
    s.tfRange = std::make_pair(0.0, 1.0);
    s.densityScale = 0.5;
    s.cutoff = 0.0;
    s.brickSize = 8;
    return s;
}

TEST(StabilityRender, NaNInfDenormalAndHugeVoxelsFollowThePolicy) {
    MC_REQUIRE_OPENCL();
    const float inf = std::numeric_limits<float>::infinity();
    struct Case {
        const char* name;
        float value;
        float equivalent;  // what the policy turns it into
    } cases[] = {{"NaN", std::numeric_limits<float>::quiet_NaN(), 0.0f},
                 {"+Inf", inf, filters::kVoxelLimit},
                 {"-Inf", -inf, -filters::kVoxelLimit},
                 {"denormal", 1e-40f, 0.0f},
                 {"1e38", 1e38f, filters::kVoxelLimit}};
    for (const Case& c : cases) {
        const openvdb::FloatGrid::Ptr special = blobWith(c.value, 6);
        const openvdb::FloatGrid::Ptr same = blobWith(c.equivalent, 6);
        for (const auto& f : filters::allFilters()) {
            const render::RenderSettings s = policySettings(f.kind);
            const std::string what = std::string(c.name) + " " + f.name;
            const io::Image dev = renderDevice(*special, s);
            const io::Image ref = render::renderReferenceFrame(*special, s);
            // Phong shading emits at most (ka + kd + ks) = 1.3 times the white emission.
            expectFiniteInRange(dev, 1.3, what);
            expectFiniteInRange(ref, 1.3, what);
            // The policy's meaning: the same image as the grid holding the replacement.
            const test::ImageDiff eq = test::compareImages(dev, renderDevice(*same, s));
            EXPECT_EQ(eq.maxAbs, 0.0) << what << ": " << test::describe(eq);
            const test::ImageDiff d = test::compareImages(dev, ref);
            EXPECT_LE(d.maxAbs, 5e-4) << what << ": " << test::describe(d);
        }
    }
}

TEST(StabilityRender, InfiniteVoxelsWithTheDensityPresetAreOpaque) {
    MC_REQUIRE_OPENCL();
    // A box of +Inf: the preset's range comes from the finite values (the blob's [0, 1]) and
    // +Inf classifies as its top: sigma = density-scale per voxel; with scale 50 a ray through
    // the 6-voxel box is opaque to float precision.
    openvdb::FloatGrid::Ptr g = blobWith(0.0f, 0);
    g->tree().fill(openvdb::CoordBBox(openvdb::Coord(-3), openvdb::Coord(2)),
                   std::numeric_limits<float>::infinity(), true);
    render::RenderSettings s = policySettings(filters::FilterKind::Trilinear);
    s.tfRange.reset();
    s.densityScale = 50.0;
    s.camera.orthographic = true;
    s.camera.translate = openvdb::Vec3d(0.0, 0.0, 40.0);
    s.camera.rotate = openvdb::Vec3d(0.0);
    s.camera.frame = 2.0;  // every pixel crosses the box
    const io::Image dev = renderDevice(*g, s);
    for (std::size_t i = 0; i < dev.rgba.size(); i += 4)
        ASSERT_EQ(dev.rgba[i + 3], 1.0f);
}

TEST(StabilityRender, ZeroExtinctionIsTransparentAndCulled) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr g = samples::makeNoiseCloud(24, 4);
    render::RenderSettings s = policySettings(filters::FilterKind::CatmullRom);
    s.densityScale = 0.0;
    render::RenderStats st;
    const io::Image dev = renderDevice(*g, s, &st);
    for (float v : dev.rgba)
        ASSERT_EQ(v, 0.0f);
    EXPECT_EQ(st.bricksRendered, 0u);
    EXPECT_GT(st.bricksCulledTransparent, 0u);
    EXPECT_EQ(st.bricksCulledTransparent, st.bricksTotal - st.bricksCulledFrustum);
    const io::Image ref = render::renderReferenceFrame(*g, s);
    for (float v : ref.rgba)
        ASSERT_EQ(v, 0.0f);
}

// The compositing's expm1 and exp on the device give the bits of their C++ build (the same
// source, explicit multiply-adds): arguments from -100 to 0 by bit pattern, and the special
// values.
TEST(StabilityRender, DeviceExpm1AndExpEqualTheHostBuildBitForBit) {
    MC_REQUIRE_OPENCL();
    std::vector<float> x;
    for (std::uint32_t bits = 0x80000000u; bits <= 0xC2C80000u; bits += 4099u) {
        float v;
        std::memcpy(&v, &bits, sizeof v);
        x.push_back(v);
    }
    for (float v :
         {0.0f, -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
          1e30f, 1.0f, 10.0f, -17.5f, -87.0f, 88.0f})
        x.push_back(v);
    device::Context& ctx = *test::openclContext();
    const filters::FilterConfig config =
        filters::configureFilters(filters::FilterKind::Trilinear, filters::Shading::Auto, false, 2);
    cl::Kernel kernel(
        test::programCache()->get(config.programOptions(), device::ProgramFile::Probes),
        "mc_probe_exp");
    cl::Buffer in(ctx.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, x.size() * 4, x.data());
    cl::Buffer out(ctx.context(), CL_MEM_WRITE_ONLY, x.size() * 8);
    kernel.setArg(0, in);
    kernel.setArg(1, out);
    ctx.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(x.size()));
    std::vector<float> got(2 * x.size());
    ctx.queue().enqueueReadBuffer(out, CL_TRUE, 0, got.size() * 4, got.data());
    int mismatches = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const float want[2] = {mc_expm1f(x[i]), mc_expf(x[i])};
        for (int f = 0; f < 2; ++f) {
            const bool same = std::memcmp(&want[f], &got[2 * i + f], sizeof(float)) == 0;
            if (!same && ++mismatches <= 5) {
                ADD_FAILURE() << (f ? "exp(" : "expm1(") << x[i] << "): device " << got[2 * i + f]
                              << ", host " << want[f];
            }
        }
    }
    EXPECT_EQ(mismatches, 0) << "of " << x.size();
}

}  // namespace
