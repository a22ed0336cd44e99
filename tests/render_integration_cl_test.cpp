// Whole frames through the device (render::renderFrame) against the C++ reference renderer
// (render::renderReferenceFrame) on synthetic and real volumes, with the default camera, two
// filters and two kernel paths; and a non-uniform, rotated index-to-world transform whose
// silhouette must land where the world geometry puts it.
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Count.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

using namespace vdbmarch;

namespace {

// Largest channel difference allowed between the device (float) and the reference (double).
// Measured on PoCL: well below this (see the printed "max |diff|" lines).
constexpr double kTolerance = 3e-4;

// Small images keep the reference renderer fast.
constexpr int kWidth = 64;
constexpr int kHeight = 48;

struct Variant {
    filters::FilterKind filter;
    device::Path path;
    const char* name;
};

const Variant kVariants[] = {
    {filters::FilterKind::Trilinear, device::Path::March, "trilinear/march"},
    {filters::FilterKind::Trilinear, device::Path::Lockstep, "trilinear/lockstep"},
    {filters::FilterKind::CatmullRom, device::Path::March, "catmull-rom/march"},
    {filters::FilterKind::CatmullRom, device::Path::Lockstep, "catmull-rom/lockstep"},
};

render::RenderSettings baseSettings() {
    render::RenderSettings s;  // default camera: frames the volume
    s.brickSize = test::kSeveralBricks;
    s.camera.width = kWidth;
    s.camera.height = kHeight;
    // No early ray termination: with a cutoff, float and double optical depths can cross the
    // threshold one sample apart, which is a legitimate difference of up to about the cutoff.
    s.cutoff = 0.0;
    return s;
}

double maxAlpha(const io::Image& img) {
    double m = 0.0;
    for (std::size_t i = 3; i < img.rgba.size(); i += 4)
        m = std::max(m, static_cast<double>(img.rgba[i]));
    return m;
}

// Renders every variant on the device and compares it with the reference of its filter.
void expectDeviceMatchesReference(const openvdb::FloatGrid& grid,
                                  render::RenderSettings s,
                                  const std::string& what,
                                  double tolerance = kTolerance) {
    for (const Variant& v : kVariants) {
        SCOPED_TRACE(what + " " + v.name);
        s.filter = v.filter;
        s.path = v.path;
        render::RenderStats stats;
        io::Image dev;
        ASSERT_NO_THROW(dev = render::renderFrame(grid, s, *test::openclContext(),
                                                  *test::programCache(), stats));
        const io::Image ref = render::renderReferenceFrame(grid, s);
        ASSERT_EQ(dev.width, kWidth);
        ASSERT_EQ(dev.height, kHeight);
        EXPECT_EQ(stats.path, device::pathName(v.path));
        EXPECT_GT(stats.samples, 0u);
        EXPECT_GT(stats.bricksRendered, 0u);
        EXPECT_GT(maxAlpha(dev), 0.05) << "device image is empty";
        EXPECT_GT(maxAlpha(ref), 0.05) << "reference image is empty";
        const test::ImageDiff d = test::compareImages(dev, ref);
        std::cout << what << " " << v.name << ": " << test::describe(d) << "\n";
        EXPECT_FALSE(d.nonFinite);
        EXPECT_LE(d.maxAbs, tolerance) << test::describe(d);
    }
}

openvdb::FloatGrid::Ptr readReal(const std::string& path) {
    return io::readFloatGrid(path, "");
}

TEST(RenderIntegration, SparseSceneWithActiveTiles) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeSparseScene(256, 20, 3);
    // The scene must exercise tiles as well as leaves (one of them a 128^3 tile).
    ASSERT_GT(grid->tree().activeTileCount(), 0u);
    ASSERT_GT(grid->tree().leafCount(), 0u);
    render::RenderSettings s = baseSettings();
    s.densityScale = 0.5;
    expectDeviceMatchesReference(*grid, s, "sparse scene");
}

TEST(RenderIntegration, FogSphere) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeFogSphere(24.0, 1.0);
    render::RenderSettings s = baseSettings();
    s.densityScale = 0.2;
    expectDeviceMatchesReference(*grid, s, "fog sphere");
    s.camera.orthographic = true;
    expectDeviceMatchesReference(*grid, s, "fog sphere ortho");
}

TEST(RenderIntegration, RealCtHead) {
    MC_REQUIRE_OPENCL();
    MC_REQUIRE_REAL_FILE(path, "ct_head_invesalius_cranium.vdb");
    const openvdb::FloatGrid::Ptr grid = readReal(path);
    render::RenderSettings s = baseSettings();
    s.transfer = "ct";
    expectDeviceMatchesReference(*grid, s, "CT head (ct preset)");
}

TEST(RenderIntegration, RealHoudiniSmokeHalfFloatsAboveOne) {
    MC_REQUIRE_OPENCL();
    MC_REQUIRE_REAL_FILE(path, "smoke_houdini_gaffer.vdb");
    const openvdb::FloatGrid::Ptr grid = readReal(path);
    // The file is stored as half floats and its density goes above 1.
    const openvdb::math::MinMax<float> mm = test::minMax(grid->tree());
    ASSERT_GT(mm.max(), 1.0f);
    render::RenderSettings s = baseSettings();
    expectDeviceMatchesReference(*grid, s, "Houdini smoke");
    // A fixed transfer range below the maximum: values above it saturate, not wrap.
    s.tfRange = std::make_pair(0.0, 1.5);
    s.densityScale = 0.3;
    expectDeviceMatchesReference(*grid, s, "Houdini smoke tf-range 0,1.5");
}

TEST(RenderIntegration, RealBlenderSmokeNonCubicVoxels) {
    MC_REQUIRE_OPENCL();
    MC_REQUIRE_REAL_FILE(path, "smoke_blender_openusd_000003.vdb");
    const openvdb::FloatGrid::Ptr grid = readReal(path);
    // vdb_render refuses this file: its voxels are not cubes.
    ASSERT_FALSE(grid->hasUniformVoxels());
    render::RenderSettings s = baseSettings();
    s.densityScale = 0.3;
    expectDeviceMatchesReference(*grid, s, "Blender smoke");
}

TEST(RenderIntegration, RealMriHead) {
    MC_REQUIRE_OPENCL();
    MC_REQUIRE_REAL_FILE(path, "mri_head_unc_brainsmall.vdb");
    const openvdb::FloatGrid::Ptr grid = readReal(path);
    render::RenderSettings s = baseSettings();
    s.transfer = "mri";
    expectDeviceMatchesReference(*grid, s, "MRI head (mri preset)");
}

// The default cutoff stops rays once their transmittance falls below 1e-3: what a ray would
// still have added after that is at most the remaining transmittance (colours are at most 1), so
// the image may differ from one without a cutoff by at most the cutoff, and it must still match
// the reference (whose rays stop at the same optical depth).
TEST(RenderIntegration, DefaultCutoffStopsRaysWithinTheCutoff) {
    MC_REQUIRE_OPENCL();
    MC_REQUIRE_REAL_FILE(file, "smoke_houdini_gaffer.vdb");
    const openvdb::FloatGrid::Ptr grid = readReal(file);
    render::RenderSettings s = baseSettings();
    s.densityScale = 1.0;  // dense enough that many rays terminate
    s.cutoff = 1e-3;
    expectDeviceMatchesReference(*grid, s, "Houdini smoke cutoff 1e-3");
    for (device::Path path : {device::Path::Lockstep, device::Path::March}) {
        SCOPED_TRACE(device::pathName(path));
        s.path = path;
        render::RenderStats cut, full;
        s.cutoff = 1e-3;
        const io::Image withCutoff =
            render::renderFrame(*grid, s, *test::openclContext(), *test::programCache(), cut);
        s.cutoff = 0.0;
        const io::Image without =
            render::renderFrame(*grid, s, *test::openclContext(), *test::programCache(), full);
        EXPECT_LT(cut.samples, full.samples) << "no ray stopped early";
        const test::ImageDiff d = test::compareImages(withCutoff, without);
        std::cout << "cutoff 1e-3 vs none (" << device::pathName(path) << "): " << test::describe(d)
                  << "\n";
        EXPECT_LE(d.maxAbs, 1e-3 + 1e-6) << test::describe(d);
    }
}

// A solid ball of radius R voxels around the index origin, under an affine map with rotation
// and non-uniform scale: in world space it is an ellipsoid.
struct Ellipsoid {
    openvdb::FloatGrid::Ptr grid;
    int radius = 0;
};

Ellipsoid makeRotatedEllipsoid() {
    io::initialize();
    Ellipsoid e;
    e.radius = 16;
    e.grid = test::makeGrid<openvdb::FloatGrid>(0.0f);
    auto acc = e.grid->getAccessor();
    const int r = e.radius;
    for (int z = -r; z <= r; ++z)
        for (int y = -r; y <= r; ++y)
            for (int x = -r; x <= r; ++x)
                if (x * x + y * y + z * z <= r * r)
                    acc.setValue(openvdb::Coord(x, y, z), 1.0f);
    // Row-vector convention: world = index * M, so scale first, then rotate, then translate.
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    m.postScale(openvdb::Vec3d(1.3, 0.55, 0.9));
    m.postRotate(openvdb::math::X_AXIS, 0.6);
    m.postRotate(openvdb::math::Y_AXIS, -0.35);
    m.postRotate(openvdb::math::Z_AXIS, 0.45);
    m.postTranslate(openvdb::Vec3d(5.0, -3.0, 2.0));
    e.grid->setTransform(openvdb::math::Transform::createLinearTransform(m));
    e.grid->setName("ellipsoid");
    return e;
}

TEST(RenderIntegration, RotatedNonUniformTransformMatchesReference) {
    MC_REQUIRE_OPENCL();
    const Ellipsoid e = makeRotatedEllipsoid();
    const openvdb::math::Transform& xform = e.grid->transform();
    ASSERT_EQ(xform.mapType(), openvdb::math::AffineMap::mapType());
    ASSERT_FALSE(xform.hasUniformScale());
    render::RenderSettings s = baseSettings();
    s.densityScale = 0.3;
    expectDeviceMatchesReference(*e.grid, s, "rotated ellipsoid persp");
    s.camera.orthographic = true;
    expectDeviceMatchesReference(*e.grid, s, "rotated ellipsoid ortho");
}

// Orthographic camera looking down -z with no rotation: world (x, y) maps to pixels by a scale
// and an offset that this test computes itself, independently of the renderer's camera code.
TEST(RenderIntegration, RotatedNonUniformTransformSilhouetteIsTheProjectedEllipsoid) {
    MC_REQUIRE_OPENCL();
    const Ellipsoid e = makeRotatedEllipsoid();
    const openvdb::math::Transform& xform = e.grid->transform();
    const int W = 96, H = 80;
    const double frame = 80.0;  // world units across the image
    const double pxPerWorld = W / frame;
    const openvdb::Vec3d eye(9.0, -6.0, 300.0);  // off the ellipsoid's centre on purpose

    render::RenderSettings s;
    s.brickSize = test::kSeveralBricks;
    s.camera.width = W;
    s.camera.height = H;
    s.camera.orthographic = true;
    s.camera.translate = eye;
    s.camera.rotate = openvdb::Vec3d(0.0);
    s.camera.frame = frame;
    s.cutoff = 0.0;
    s.tfRange = std::make_pair(0.0, 1.0);
    s.densityScale = 4.0;  // nearly opaque a fraction of a voxel inside the surface

    // World ellipsoid: w = c + A u with |u| <= R (index units); A's columns are the images of
    // the index axes. Trilinear reconstruction puts the value-0.5 surface of a ball of voxels
    // with |i| <= R at about R + 0.5.
    const openvdb::Vec3d c = xform.indexToWorld(openvdb::Vec3d(0.0));
    openvdb::Vec3d a[3];
    for (int i = 0; i < 3; ++i) {
        openvdb::Vec3d unit(0.0);
        unit[i] = 1.0;
        a[i] = xform.indexToWorld(unit) - c;
    }
    const double R = e.radius + 0.5;
    // Projected ellipse: q = c_xy + B u, B the first two rows of A; q is inside when
    // (q - c)^T (B B^T)^-1 (q - c) <= R^2.
    double bbt[2][2] = {{0, 0}, {0, 0}};
    for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 2; ++k)
            for (int i = 0; i < 3; ++i)
                bbt[r][k] += a[i][r] * a[i][k];
    const double det = bbt[0][0] * bbt[1][1] - bbt[0][1] * bbt[1][0];
    ASSERT_GT(det, 0.0);
    const double inv[2][2] = {{bbt[1][1] / det, -bbt[0][1] / det},
                              {-bbt[1][0] / det, bbt[0][0] / det}};
    const double tr = bbt[0][0] + bbt[1][1];
    const double lambdaMax = 0.5 * (tr + std::sqrt(tr * tr - 4.0 * det));
    const double lambdaMin = det / lambdaMax;
    const double semiMajorPx = R * std::sqrt(lambdaMax) * pxPerWorld;
    const double semiMinorPx = R * std::sqrt(lambdaMin) * pxPerWorld;
    // The transform must make a clear ellipse, not a circle.
    ASSERT_GT(semiMajorPx - semiMinorPx, 6.0);

    auto toPixelX = [&](double wx) { return 0.5 * W + (wx - eye.x()) * pxPerWorld; };
    auto toPixelY = [&](double wy) { return 0.5 * H - (wy - eye.y()) * pxPerWorld; };
    const double halfX = R * std::sqrt(bbt[0][0]), halfY = R * std::sqrt(bbt[1][1]);
    const double expLeft = toPixelX(c.x() - halfX), expRight = toPixelX(c.x() + halfX);
    const double expTop = toPixelY(c.y() + halfY), expBottom = toPixelY(c.y() - halfY);
    // The ellipse must lie well inside the image for the edges to be measurable.
    ASSERT_GT(expLeft, 4.0);
    ASSERT_LT(expRight, W - 4.0);
    ASSERT_GT(expTop, 4.0);
    ASSERT_LT(expBottom, H - 4.0);
    // Normalised elliptic radius of a pixel centre: < 1 inside the silhouette.
    auto rho = [&](int x, int y) {
        const double dx = (x + 0.5 - 0.5 * W) / pxPerWorld + eye.x() - c.x();
        const double dy = (0.5 * H - (y + 0.5)) / pxPerWorld + eye.y() - c.y();
        return std::sqrt(dx * (inv[0][0] * dx + inv[0][1] * dy) +
                         dy * (inv[1][0] * dx + inv[1][1] * dy)) /
               R;
    };
    // A band of 2 pixels either side of the boundary, measured along the major axis (so at most
    // 2 pixels wide anywhere along the boundary).
    const double band = 2.0 / semiMajorPx;

    auto check = [&](const io::Image& img, const std::string& what) {
        SCOPED_TRACE(what);
        ASSERT_EQ(img.width, W);
        ASSERT_EQ(img.height, H);
        int left = W, right = -1, top = H, bottom = -1, wrongInside = 0, wrongOutside = 0;
        for (int y = 0; y < H; ++y) {
            for (int x = 0; x < W; ++x) {
                const bool opaque = img.pixel(x, y)[3] > 0.5f;
                if (opaque) {
                    left = std::min(left, x);
                    right = std::max(right, x + 1);
                    top = std::min(top, y);
                    bottom = std::max(bottom, y + 1);
                }
                const double r = rho(x, y);
                if (r < 1.0 - band && !opaque)
                    ++wrongInside;
                if (r > 1.0 + band && opaque)
                    ++wrongOutside;
            }
        }
        std::cout << what << ": silhouette x " << left << ".." << right << " (expected " << expLeft
                  << ".." << expRight << "), y " << top << ".." << bottom << " (expected " << expTop
                  << ".." << expBottom << ")\n";
        EXPECT_NEAR(left, expLeft, 2.0);
        EXPECT_NEAR(right, expRight, 2.0);
        EXPECT_NEAR(top, expTop, 2.0);
        EXPECT_NEAR(bottom, expBottom, 2.0);
        EXPECT_EQ(wrongInside, 0) << "pixels well inside the ellipse that are not opaque";
        EXPECT_EQ(wrongOutside, 0) << "pixels well outside the ellipse that are opaque";
    };

    const io::Image ref = render::renderReferenceFrame(*e.grid, s);
    check(ref, "reference");
    for (device::Path path : {device::Path::Lockstep, device::Path::March}) {
        s.path = path;
        render::RenderStats stats;
        const io::Image dev =
            render::renderFrame(*e.grid, s, *test::openclContext(), *test::programCache(), stats);
        check(dev, std::string("device ") + device::pathName(path));
        const test::ImageDiff d = test::compareImages(dev, ref);
        EXPECT_LE(d.maxAbs, kTolerance) << test::describe(d);
    }
}

}  // namespace
