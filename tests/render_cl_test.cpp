// The device path against the C++ reference renderer, bricked against unbricked renders, and an
// analytic slab.
#include "device/raycaster.h"
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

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

render::RenderSettings smallSettings() {
    render::RenderSettings s;
    s.brickSize = test::kSeveralBricks;
    s.camera.width = 77;  // not a multiple of the tile or the axis block
    s.camera.height = 53;
    s.densityScale = 0.2;
    s.cutoff = 0.0;  // no early termination: the reference and the device stop at the same place
    return s;
}

// A smooth blob inside [lo, lo + n)^3, away from the lattice origin.
openvdb::FloatGrid::Ptr blobGrid(int lo, int n) {
    io::initialize();
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    auto acc = g->getAccessor();
    const double c = lo + 0.5 * n, r = 0.45 * n;
    for (int z = lo; z < lo + n; ++z)
        for (int y = lo; y < lo + n; ++y)
            for (int x = lo; x < lo + n; ++x) {
                const double d =
                    std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c)) / r;
                if (d < 1.0) {
                    acc.setValue(
                        openvdb::Coord(x, y, z),
                        static_cast<float>((1 - d * d) *
                                           (0.6 + 0.4 * std::sin(0.4 * x + 0.3 * y - 0.2 * z))));
                }
            }
    return g;
}

void expectClose(const io::Image& device,
                 const io::Image& reference,
                 double tol,
                 const std::string& what) {
    const test::ImageDiff d = test::compareImages(device, reference);
    EXPECT_FALSE(d.nonFinite) << what;
    EXPECT_LE(d.maxAbs, tol) << what << ": " << test::describe(d);
}

TEST(DeviceRender, MatchesReferenceForEveryFilterAndCamera) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grids[] = {samples::makeMarschnerLobb(41),
                                             samples::makeFogSphere(20.0, 1.0),
                                             samples::makeNoiseCloud(48, 3)};
    for (const auto& grid : grids) {
        for (const auto& f : filters::allFilters()) {
            for (bool ortho : {false, true}) {
                render::RenderSettings s = smallSettings();
                s.filter = f.kind;
                s.camera.orthographic = ortho;
                s.brickSize = 16;
                const io::Image dev = renderDevice(*grid, s);
                const io::Image ref = render::renderReferenceFrame(*grid, s);
                expectClose(dev, ref, 2e-4,
                            std::string(f.name) + (ortho ? " ortho" : " persp") + " grid " +
                                grid->getName());
            }
        }
    }
}

void matchesReferenceFromRandomViews(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(40, 9);
    for (int view = 0; view < 6; ++view) {
        render::RenderSettings s = smallSettings();
        s.filter = view % 2 ? filters::FilterKind::CatmullRom : filters::FilterKind::Trilinear;
        s.camera.orthographic = view % 3 == 0;
        const openvdb::Vec3d centre(20, 20, 20);
        openvdb::Vec3d dir(u(rng), u(rng), u(rng));
        dir.normalize();
        s.camera.translate = centre + dir * 90.0;
        s.camera.lookat = centre;
        s.camera.frame = 60.0;
        s.step = std::vector<double>{0.25, 0.5, 1.0, 1.5, 2.0, 0.75}[view];
        s.brickSize = 8 * (1 + view % 4);
        const io::Image dev = renderDevice(*grid, s);
        const io::Image ref = render::renderReferenceFrame(*grid, s);
        expectClose(dev, ref, 3e-4,
                    "seed " + std::to_string(seed) + " view " + std::to_string(view));
    }
}

TEST(DeviceRender, MatchesReferenceFromRandomViews) {
    MC_REQUIRE_OPENCL();
    for (const unsigned seed : test::seeds({1})) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        matchesReferenceFromRandomViews(seed);
    }
}

TEST(DeviceRender, BrickedEqualsUnbrickedBitForBit) {
    MC_REQUIRE_OPENCL();
    // The grid lies inside one 256^3 brick: that render is the unbricked one.
    const openvdb::FloatGrid::Ptr grid = blobGrid(90, 40);
    for (const auto& f : filters::allFilters()) {
        for (bool ortho : {false, true}) {
            render::RenderSettings s = smallSettings();
            s.filter = f.kind;
            s.camera.orthographic = ortho;
            s.camera.translate = openvdb::Vec3d(150, 160, 190);
            s.camera.lookat = openvdb::Vec3d(110, 110, 110);
            s.camera.frame = 50.0;
            s.brickSize = 256;
            render::RenderStats one;
            const io::Image whole = renderDevice(*grid, s, &one);
            ASSERT_EQ(one.bricksTotal, 1u);
            for (int b : {8, 16, 24, 32}) {  // 40 holds the whole region in one brick
                s.brickSize = b;
                render::RenderStats st;
                const io::Image bricked = renderDevice(*grid, s, &st);
                EXPECT_GT(st.bricksTotal, 1u) << "B=" << b;
                const test::ImageDiff d = test::compareImages(bricked, whole);
                EXPECT_EQ(d.maxAbs, 0.0)
                    << f.name << " B=" << b << (ortho ? " ortho " : " persp ") << test::describe(d);
            }
        }
    }
}

// An eye a rounding error below a brick face: -16.8 / 0.3 is -56.000000000000007 in double and
// -56 in float, the kernels' eye. Layers from the double eye put the brick above the face,
// where the rays start, after the one below for B = 8 and 16 (faces at -56), and brick sizes
// changed the image. Every brick size and path must give the unbricked image bit for bit, in
// every mode.
TEST(DeviceRender, EyeARoundingErrorBelowABrickFaceDoesNotChangeTheImage) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    openvdb::FloatGrid::Ptr grid = test::makeGrid<openvdb::FloatGrid>(0.0f);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.3));
    auto acc = grid->getAccessor();
    for (int z = -64; z < 64; ++z)
        for (int y = -64; y < 64; ++y)
            for (int x = -64; x < 64; ++x)
                acc.setValue(
                    openvdb::Coord(x, y, z),
                    static_cast<float>(0.3 + 0.7 * (0.5 + 0.5 * std::sin(0.37 * x + 0.23 * y) *
                                                              std::cos(0.19 * z))));
    ASSERT_NE(static_cast<float>(-16.8 / 0.3), -16.8 / 0.3);
    for (render::RenderMode mode :
         {render::RenderMode::Dvr, render::RenderMode::Mip, render::RenderMode::Iso}) {
        render::RenderSettings s;
        s.camera.translate = openvdb::Vec3d(-11.4, 13.4, -16.8);
        s.camera.rotate = openvdb::Vec3d(352, 70, 0);
        s.camera.width = 48;
        s.camera.height = 32;
        s.camera.nearDepth = 0.0;
        s.transfer = "heat";
        s.mode = mode;
        s.brickSize = 256;
        render::RenderStats one;
        s.path = device::Path::Direct;
        const io::Image whole = renderDevice(*grid, s, &one);
        ASSERT_EQ(one.bricksTotal, 1u);
        for (device::Path path :
             {device::Path::Direct, device::Path::Lockstep, device::Path::March}) {
            for (int b = 8; b <= 64; b += 8) {
                s.brickSize = b;
                s.path = path;
                const io::Image bricked = renderDevice(*grid, s);
                const test::ImageDiff d = test::compareImages(bricked, whole);
                EXPECT_EQ(d.maxAbs, 0.0) << render::modeName(mode) << " " << device::pathName(path)
                                         << " B=" << b << " " << test::describe(d);
            }
        }
    }
}

// Where the transfer function gives the background an extinction, what is sampled matters: the
// device samples exactly the region the reference does (the active box grown by the filter
// support, brick/brick.h), whatever the brick size, rather than the whole core of every brick.
TEST(DeviceRender, SampledRegionDoesNotDependOnTheBricksWhenTheBackgroundIsNotTransparent) {
    MC_REQUIRE_OPENCL();
    // A fully active box off the brick lattice (inside one 256^3 brick, the unbricked render):
    // every brick owning part of the region exists.
    io::initialize();
    openvdb::FloatGrid::Ptr grid = test::makeGrid<openvdb::FloatGrid>(0.3f);  // absorbs
    grid->setName("box");
    auto acc = grid->getAccessor();
    for (int z = 105; z < 134; ++z)
        for (int y = 103; y < 130; ++y)
            for (int x = 106; x < 137; ++x)
                acc.setValue(
                    openvdb::Coord(x, y, z),
                    static_cast<float>(0.5 + 0.4 * std::sin(0.3 * x + 0.2 * y - 0.25 * z)));
    for (const auto& f : filters::allFilters()) {
        render::RenderSettings s = smallSettings();
        s.filter = f.kind;
        s.tfRange = std::pair<double, double>{0.0, 1.0};
        s.densityScale = 0.05;
        s.camera.translate = openvdb::Vec3d(170, 150, 190);
        s.camera.lookat = openvdb::Vec3d(120, 116, 119);
        s.brickSize = 256;
        render::RenderStats one;
        const io::Image whole = renderDevice(*grid, s, &one);
        ASSERT_EQ(one.bricksRendered, 1u) << f.name;
        expectClose(whole, render::renderReferenceFrame(*grid, s), 2e-4, f.name);
        for (int b : {8, 16, 32}) {
            s.brickSize = b;
            render::RenderStats st;
            const io::Image bricked = renderDevice(*grid, s, &st);
            EXPECT_EQ(st.samples, one.samples) << f.name << " B=" << b;
            const test::ImageDiff d = test::compareImages(bricked, whole);
            EXPECT_EQ(d.maxAbs, 0.0) << f.name << " B=" << b << " " << test::describe(d);
        }
    }
}

TEST(DeviceRender, TransparentBricksAreSkippedWithoutChangingTheImage) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    // Two boxes: values 0.2 (left) and 0.8 (right), far enough apart to be in other bricks.
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    g->tree().fill(openvdb::CoordBBox(openvdb::Coord(-60, -10, -10), openvdb::Coord(-20, 10, 10)),
                   0.2f, true);
    g->tree().fill(openvdb::CoordBBox(openvdb::Coord(20, -10, -10), openvdb::Coord(60, 10, 10)),
                   0.8f, true);
    test::TempDir dir;
    const std::string tfPath = dir.file("tf.txt");
    {
        std::ofstream tf(tfPath);
        tf << "# transparent below 0.5\n0 1 1 1 0\n0.5 1 1 1 0\n0.6 1 0.5 0.2 0.5\n1 1 1 1 1\n";
    }
    for (const auto& f : filters::allFilters()) {
        render::RenderSettings s = smallSettings();
        s.filter = f.kind;
        s.transfer = tfPath;
        s.brickSize = 16;
        render::RenderStats culled, all;
        const io::Image a = renderDevice(*g, s, &culled);
        s.cullTransparent = false;
        const io::Image b = renderDevice(*g, s, &all);
        EXPECT_GT(culled.bricksCulledTransparent, 0u) << f.name;
        EXPECT_EQ(all.bricksCulledTransparent, 0u);
        EXPECT_LT(culled.bricksRendered, all.bricksRendered) << f.name;
        const test::ImageDiff d = test::compareImages(a, b);
        EXPECT_EQ(d.maxAbs, 0.0) << f.name << ": " << test::describe(d);
    }
}

// Within a brick that is not transparent, the cells whose taps read only transparent values
// are left out (brick::ownedCellsWhere): fewer samples, and the same image bit for bit, since
// a sample of zero extinction adds nothing.
TEST(DeviceRender, TransparentCellsOfABrickAreSkippedWithoutChangingTheImage) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    // A 48^3 box of 0.2 (transparent) holding a smaller, varying one of 0.7 to 0.9 near a corner.
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    g->tree().fill(openvdb::CoordBBox(openvdb::Coord(-24), openvdb::Coord(23)), 0.2f, true);
    auto acc = g->getAccessor();
    for (int z = 5; z < 17; ++z)
        for (int y = -20; y < -9; ++y)
            for (int x = 2; x < 14; ++x)
                acc.setValue(openvdb::Coord(x, y, z),
                             static_cast<float>(0.8 + 0.1 * std::sin(0.5 * x - 0.3 * y + 0.2 * z)));
    test::TempDir dir;
    const std::string tfPath = dir.file("tf.txt");
    {
        std::ofstream tf(tfPath);
        tf << "# transparent below 0.5\n0 1 1 1 0\n0.5 1 1 1 0\n0.6 1 0.5 0.2 0.5\n1 1 1 1 1\n";
    }
    for (const auto& f : filters::allFilters()) {
        for (const bool ortho : {false, true}) {
            for (const device::Path path : {device::Path::Direct, device::Path::March}) {
                const std::string what =
                    std::string(f.name) + (ortho ? " ortho " : " persp ") + device::pathName(path);
                render::RenderSettings s = smallSettings();
                s.filter = f.kind;
                s.transfer = tfPath;
                s.path = path;
                s.camera.orthographic = ortho;
                s.camera.frame = 70.0;
                s.camera.translate = openvdb::Vec3d(60, 45, 80);
                s.camera.lookat = openvdb::Vec3d(0, 0, 0);
                s.brickSize = 32;
                render::RenderStats culled, all, small;
                const io::Image a = renderDevice(*g, s, &culled);
                s.brickSize = 8;  // a brick is a cell: the same samples as culling bricks
                const io::Image c = renderDevice(*g, s, &small);
                s.brickSize = 32;
                s.cullTransparent = false;
                const io::Image b = renderDevice(*g, s, &all);
                EXPECT_GT(culled.samples, 0u) << what;
                EXPECT_LT(culled.samples, all.samples) << what;
                EXPECT_LE(small.samples, culled.samples) << what;
                const test::ImageDiff d = test::compareImages(a, b);
                EXPECT_EQ(d.maxAbs, 0.0) << what << ": " << test::describe(d);
                const test::ImageDiff e = test::compareImages(c, b);
                EXPECT_EQ(e.maxAbs, 0.0) << what << " B=8: " << test::describe(e);
            }
        }
    }
}

TEST(DeviceRender, HomogeneousSlabTransmittanceIsExponential) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    // Density 1 on x, y in [-40, 40), z in [0, L): seen head-on along -z.
    const int L = 20;
    openvdb::FloatGrid::Ptr slab = test::makeGrid<openvdb::FloatGrid>(0.0f);
    slab->tree().fill(
        openvdb::CoordBBox(openvdb::Coord(-40, -40, 0), openvdb::Coord(39, 39, L - 1)), 1.0f, true);
    for (double sigma : {0.01, 0.05, 0.2}) {
        for (double step : {1.0, 0.5, 0.25}) {
            render::RenderSettings s = smallSettings();
            s.camera.orthographic = true;
            s.camera.translate = openvdb::Vec3d(0.3, -0.2, 100.0);
            s.camera.rotate = openvdb::Vec3d(0.0);
            s.camera.frame = 30.0;
            s.tfRange = std::make_pair(0.0, 1.0);
            s.densityScale = sigma;
            s.step = step;
            const io::Image img = renderDevice(*slab, s);
            const double expected = 1.0 - std::exp(-sigma * L);
            for (int y = 0; y < img.height; y += 7) {
                for (int x = 0; x < img.width; x += 7) {
                    const float* p = img.pixel(x, y);
                    ASSERT_NEAR(p[3], expected, 2e-6 * L) << "sigma " << sigma << " step " << step;
                    ASSERT_NEAR(p[0], expected, 2e-6 * L);
                }
            }
        }
    }
}

}  // namespace

namespace {

TEST(DeviceRender, ManyTinyStepsKeepTheTransmittance) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    // A 96-voxel slab of density 1 seen head-on, sigma 0.02 per voxel: optical depth 1.92,
    // sampled with steps of 1e-3 voxel (96,000 samples a ray, 3,000 per 32-voxel brick).
    const int L = 96;
    openvdb::FloatGrid::Ptr slab = test::makeGrid<openvdb::FloatGrid>(0.0f);
    slab->tree().fill(openvdb::CoordBBox(openvdb::Coord(-8, -8, 0), openvdb::Coord(7, 7, L - 1)),
                      1.0f, true);
    render::RenderSettings s;
    s.brickSize = test::kSeveralBricks;
    s.camera.width = s.camera.height = 4;
    s.camera.orthographic = true;
    s.camera.translate = openvdb::Vec3d(0.25, 0.25, 200.0);
    s.camera.rotate = openvdb::Vec3d(0.0);
    s.camera.frame = 4.0;
    s.tfRange = std::make_pair(0.0, 1.0);
    s.densityScale = 0.02;
    s.step = 1e-3;
    s.cutoff = 0.0;
    for (device::Path path : {device::Path::Direct, device::Path::Lockstep}) {
        s.path = path;
        const io::Image img = renderDevice(*slab, s);
        const double expected = -std::expm1(-0.02 * L);
        for (int i = 0; i < 16; ++i) {
            // Without compensation a float sum of 96,000 terms drifts by about 1e-3.
            EXPECT_NEAR(img.rgba[4 * i + 3], expected, 2e-5) << device::pathName(path);
        }
    }
}

}  // namespace
