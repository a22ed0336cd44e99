// The mip and iso modes and the depth channel: the three kernel paths agree bit for bit, a
// bricked render equals an unbricked one (crossings bracketed by two bricks included), MIP
// equals the maximum of the reference sampler along each ray, iso and mip match the C++
// reference renderer, and the depth of an opaque slab is its distance from the camera.
#include "filters/filter.h"
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <iostream>
#include <random>

using namespace vdbmarch;

namespace {

io::Image renderDevice(const openvdb::FloatGrid& grid,
                       render::RenderSettings s,
                       std::optional<device::Path> path = std::nullopt,
                       render::RenderStats* statsOut = nullptr) {
    if (path)
        s.path = path;
    render::RenderStats stats;
    io::Image img =
        render::renderFrame(grid, s, *test::openclContext(), *test::programCache(), stats);
    if (statsOut)
        *statsOut = stats;
    return img;
}

// Colour, alpha and depth equal bit for bit (infinite depths included).
void expectIdentical(const io::Image& a, const io::Image& b, const std::string& what) {
    ASSERT_EQ(a.rgba.size(), b.rgba.size()) << what;
    ASSERT_EQ(a.depth.size(), b.depth.size()) << what;
    ASSERT_EQ(a.depth.size(), static_cast<std::size_t>(a.width) * a.height) << what;
    const test::ImageDiff d = test::compareImages(a, b);
    EXPECT_EQ(d.maxAbs, 0.0) << what << ": " << test::describe(d);
    std::size_t firstDiff = 0;
    EXPECT_EQ(test::depthBitsDiffering(a, b, &firstDiff), 0u)
        << what << ": first at pixel " << firstDiff << " (" << a.depth[firstDiff] << " vs "
        << b.depth[firstDiff] << ")";
}

std::size_t finiteDepths(const io::Image& img) {
    std::size_t n = 0;
    for (float z : img.depth)
        n += std::isfinite(z) ? 1 : 0;
    return n;
}

void pathsAgreeBitForBitAndBrickingChangesNothing(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(40, 4);
    const filters::FilterKind kinds[] = {filters::FilterKind::Trilinear,
                                         filters::FilterKind::CatmullRom,
                                         filters::FilterKind::FilteredGradient};
    int view = 0;
    for (render::RenderMode mode : {render::RenderMode::Mip, render::RenderMode::Iso}) {
        for (filters::FilterKind kind : kinds) {
            for (bool ortho : {false, true}) {
                ++view;
                render::RenderSettings s;
                s.mode = mode;
                s.isovalue = 0.35;
                s.shader = static_cast<render::SurfaceShader>(view % 5);
                s.filter = kind;
                s.camera.width = 37 + view % 5;
                s.camera.height = 31 + view % 3;
                s.camera.orthographic = ortho;
                s.camera.frame = 46.0;
                openvdb::Vec3d dir(u(rng), u(rng), u(rng));
                dir.normalize();
                const openvdb::Vec3d centre(20, 20, 20);
                s.camera.translate = centre + dir * (view % 3 == 0 ? 28.0 : 70.0);
                s.camera.lookat = centre;
                s.step = view % 2 ? 0.75 : 1.0;
                s.brickSize = 8;
                const std::string what =
                    "seed " + std::to_string(seed) + " " + render::modeName(mode) + " " +
                    filters::filterInfo(kind).name + (ortho ? " ortho" : " persp");
                render::RenderStats sd;
                const io::Image direct = renderDevice(*grid, s, device::Path::Direct, &sd);
                const io::Image lockstep = renderDevice(*grid, s, device::Path::Lockstep);
                const io::Image march = renderDevice(*grid, s, device::Path::March);
                expectIdentical(lockstep, direct, what + " lockstep");
                expectIdentical(march, direct, what + " march");
                EXPECT_GT(sd.samples, 0u) << what;
                EXPECT_GT(finiteDepths(direct), direct.depth.size() / 10) << what;
                // One brick holds the whole grid: every crossing and maximum is then found
                // within a brick; with B = 8 many lie across bricks.
                s.brickSize = 64;
                const io::Image unbricked = renderDevice(*grid, s, device::Path::Direct);
                expectIdentical(unbricked, direct, what + " B=64 vs B=8");
            }
        }
    }
}

TEST(RenderModes, PathsAgreeBitForBitAndBrickingChangesNothing) {
    MC_REQUIRE_OPENCL();
    for (const unsigned seed : test::seeds({1})) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        pathsAgreeBitForBitAndBrickingChangesNothing(seed);
    }
}

// The planes, positions and ownership of the reference renderer, walked here independently:
// the largest value reconstructed by the OpenVDB-tree sampler along each ray.
TEST(RenderModes, MipEqualsTheMaximumOfTheReferenceSamplerAlongEachRay) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(40, 9);
    for (filters::FilterKind kind :
         {filters::FilterKind::Trilinear, filters::FilterKind::CatmullRom}) {
        render::RenderSettings s;
        s.mode = render::RenderMode::Mip;
        s.filter = kind;
        s.camera.width = 41;
        s.camera.height = 35;
        s.camera.translate = openvdb::Vec3d(55, 40, 75);
        s.camera.lookat = openvdb::Vec3d(20, 20, 20);
        s.brickSize = 16;
        const render::FramePlan plan = render::planFrame(*grid, s);
        const render::FrameGeometry& g = plan.geometry;
        const io::Image img = renderDevice(*grid, s);

        openvdb::FloatGrid::ConstAccessor acc = grid->getConstAccessor();
        auto fetch = [&](int i, int j, int k) {
            return acc.getValue(openvdb::Coord(i, j, k) + g.origin);
        };
        const double peak = plan.tf.maxSigma(plan.tf.lo, plan.tf.hi);
        ASSERT_GT(peak, 0.0);
        int checked = 0, lit = 0;
        double worst = 0.0;
        // Beyond the filter support around the active voxels every value is the background 0.
        openvdb::CoordBBox active = grid->evalActiveVoxelBoundingBox();
        active.expand(4);
        const openvdb::BBoxd region(active.min().asVec3d(), active.max().asVec3d());
        for (int py = 0; py < g.height; ++py) {
            for (int px = 0; px < g.width; ++px) {
                openvdb::Vec3d o, d;
                g.ray(px, py, o, d);
                const int axis = g.axisAt(px, py);
                double best = -INFINITY;
                // Every plane through the grid (40^3 voxels; O near its centre).
                for (int k = -400; k <= 400; ++k) {
                    const double sp = g.c0 + k * g.dz;
                    const double t = (sp - o[axis]) / d[axis];
                    if (t < g.tnear || t > g.tfar)
                        continue;
                    openvdb::Vec3d p = o + d * t;
                    p[axis] = sp;
                    if (!region.isInside(p + g.origin.asVec3d()))
                        continue;
                    best = std::max(best, filters::sampleValueWith(plan.filters.value, fetch, p.x(),
                                                                   p.y(), p.z()));
                }
                if (!(best > 0.0))
                    continue;  // misses the cloud: transparent either way
                double rgbs[4];
                plan.tf.lookup(best, rgbs);
                const double alpha = std::clamp(rgbs[3] / peak, 0.0, 1.0);
                const float* out = img.pixel(px, py);
                worst = std::max(worst, std::abs(out[3] - alpha));
                EXPECT_NEAR(out[3], alpha, 2e-5) << px << "," << py;
                EXPECT_NEAR(out[0], rgbs[0] * alpha, 2e-5) << px << "," << py;
                ++checked;
                lit += alpha > 0.2 ? 1 : 0;
            }
        }
        std::cout << filters::filterInfo(kind).name << ": " << checked << " rays, " << lit
                  << " with alpha > 0.2, worst alpha error " << worst << "\n";
        EXPECT_GT(lit, 100);
    }
}

TEST(RenderModes, IsoAndMipMatchTheReferenceRenderer) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(40, 2);
    for (render::RenderMode mode : {render::RenderMode::Mip, render::RenderMode::Iso}) {
        for (render::SurfaceShader shader :
             {render::SurfaceShader::Phong, render::SurfaceShader::Normal,
              render::SurfaceShader::Position, render::SurfaceShader::Diffuse}) {
            if (mode == render::RenderMode::Mip && shader != render::SurfaceShader::Phong)
                continue;  // shaders are for surfaces only
            render::RenderSettings s;
            s.mode = mode;
            s.shader = shader;
            s.isovalue = 0.4;
            s.filter = filters::FilterKind::Gradient;
            s.camera.width = 45;
            s.camera.height = 39;
            s.camera.translate = openvdb::Vec3d(-30, 50, 70);
            s.camera.lookat = openvdb::Vec3d(20, 20, 20);
            s.brickSize = 16;
            const io::Image dev = renderDevice(*grid, s);
            const io::Image ref = render::renderReferenceFrame(*grid, s);
            // Float against double: rays that graze the surface or meet two near-equal maxima
            // may take the neighbouring sample; everywhere else colours agree to 1e-3.
            int colourOff = 0, depthOff = 0, hits = 0;
            for (std::size_t i = 0; i < dev.depth.size(); ++i) {
                double e = 0.0;
                for (int c = 0; c < 4; ++c)
                    e = std::max(e, std::abs(double(dev.rgba[4 * i + c]) - ref.rgba[4 * i + c]));
                colourOff += e > 1e-3 ? 1 : 0;
                const bool a = std::isfinite(dev.depth[i]), b = std::isfinite(ref.depth[i]);
                hits += a ? 1 : 0;
                depthOff += (a != b || (a && std::abs(dev.depth[i] - ref.depth[i]) > 1e-3)) ? 1 : 0;
            }
            const std::string what =
                std::string(render::modeName(mode)) + " " + render::shaderName(shader);
            std::cout << what << ": " << hits << " pixels with depth, colour off " << colourOff
                      << ", depth off " << depthOff << "\n";
            EXPECT_GT(hits, 150) << what;
            EXPECT_LE(colourOff, static_cast<int>(dev.depth.size() / 200)) << what;
            EXPECT_LE(depthOff, static_cast<int>(dev.depth.size() / 200)) << what;
        }
    }
}

TEST(RenderModes, MipAndIsoDoNotDependOnTheCutoff) {
    MC_REQUIRE_OPENCL();
    // The cutoff stops dvr rays only: mip reads every sample, iso stops at its hit.
    const openvdb::FloatGrid::Ptr grid = samples::makeNoiseCloud(32, 5);
    for (render::RenderMode mode : {render::RenderMode::Mip, render::RenderMode::Iso}) {
        render::RenderSettings s;
        s.mode = mode;
        s.isovalue = 0.3;
        s.camera.width = 29;
        s.camera.height = 23;
        s.brickSize = 8;
        s.cutoff = 0.0;
        const io::Image never = renderDevice(*grid, s);
        s.cutoff = 0.9;  // optical depth 0.105: below the alpha of most pixels
        const io::Image early = renderDevice(*grid, s);
        expectIdentical(early, never, render::modeName(mode));
        EXPECT_GT(finiteDepths(never), never.depth.size() / 10) << render::modeName(mode);
    }
}

// A slab of density 1 filling index z in [zLo, zHi] (x, y in [-20, 20]), seen along -z by an
// orthographic camera at world z = eyeZ: its front face (the last voxel centre zHi, where the
// trilinear density falls from 1 to 0 over the next voxel) lies at depth eyeZ - zHi - 1 to
// eyeZ - zHi. The depth channel of dvr (opacity 0.1 reached within a voxel at this density),
// iso (isovalue 0.5: the middle of that voxel) and mip (the first sample of value 1) must say
// so, within a sample spacing.
TEST(RenderModes, DepthOfASlabIsItsDistance) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    openvdb::FloatGrid::Ptr grid = test::makeGrid<openvdb::FloatGrid>(0.0f);
    const int zLo = -6, zHi = 5;
    grid->tree().fill(
        openvdb::CoordBBox(openvdb::Coord(-20, -20, zLo), openvdb::Coord(20, 20, zHi)), 1.0f, true);
    grid->tree().voxelizeActiveTiles();
    const double eyeZ = 60.0;
    for (render::RenderMode mode :
         {render::RenderMode::Dvr, render::RenderMode::Iso, render::RenderMode::Mip}) {
        for (double step : {1.0, 0.5}) {
            render::RenderSettings s;
            s.mode = mode;
            s.isovalue = 0.5;
            s.densityScale = 20.0;
            s.step = step;
            s.camera.orthographic = true;
            s.camera.frame = 30.0;
            s.camera.width = 24;
            s.camera.height = 20;
            s.camera.translate = openvdb::Vec3d(0.3, -0.2, eyeZ);
            s.camera.rotate = openvdb::Vec3d(0.0);
            s.brickSize = 8;
            const io::Image img = renderDevice(*grid, s);
            const io::Image ref = render::renderReferenceFrame(*grid, s);
            // Where along the front voxel the depth lies: dvr at the first sample past the face
            // whose density gives opacity 0.1 (density 0.005 at scale 20, so at the face), iso
            // half-way, mip where the density first reaches 1.
            const double expected = mode == render::RenderMode::Iso   ? eyeZ - zHi - 0.5
                                    : mode == render::RenderMode::Mip ? eyeZ - zHi
                                                                      : eyeZ - zHi - 1.0;
            // iso interpolates linearly between the two samples around the crossing: exact on
            // the ramp, off by up to half a spacing where the previous sample lies beyond it.
            const double tol = (mode == render::RenderMode::Iso ? 0.5 * step : step) + 0.01;
            for (std::size_t i = 0; i < img.depth.size(); ++i) {
                ASSERT_TRUE(std::isfinite(img.depth[i])) << render::modeName(mode) << " " << i;
                EXPECT_NEAR(img.depth[i], expected, tol) << render::modeName(mode) << " " << i;
                EXPECT_NEAR(img.depth[i], ref.depth[i], 1e-4) << render::modeName(mode) << " " << i;
            }
        }
    }
}

}  // namespace
