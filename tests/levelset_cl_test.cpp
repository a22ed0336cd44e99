// Level sets render as surfaces: a level-set sphere (openvdb::tools::createLevelSetSphere) has
// the silhouette, hit depth and normals of the analytic sphere; the paths agree bit for bit and
// bricking changes nothing, with the sphere's inactive inside tiles in the tree.
#include "base/errors.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstring>
#include <iostream>

using namespace vdbmarch;
using openvdb::Vec3d;

namespace {

io::Image renderDevice(const openvdb::FloatGrid& grid,
                       render::RenderSettings s,
                       std::optional<device::Path> path = std::nullopt) {
    if (path)
        s.path = path;
    render::RenderStats stats;
    return render::renderFrame(grid, s, *test::openclContext(), *test::programCache(), stats);
}

struct Sphere {
    Vec3d centre;
    double radius;
};

// Depth t (along the view axis) of the first intersection of the camera ray of pixel (px, py)
// with the sphere, or NaN; `miss` gets the distance of the ray from the sphere's rim (signed:
// positive outside), in world units.
double analyticHit(const render::Camera& cam, const Sphere& s, int px, int py, double* rim) {
    Vec3d o, d;
    cam.ray(px + 0.5, py + 0.5, o, d);
    const double dd = d.dot(d);
    const Vec3d oc = o - s.centre;
    const double b = oc.dot(d) / dd;
    const Vec3d closest = oc - d * b;
    *rim = closest.length() - s.radius;
    const double disc = b * b - (oc.dot(oc) - s.radius * s.radius) / dd;
    if (disc < 0.0)
        return std::nan("");
    return -b - std::sqrt(disc);
}

bool hasInsideTiles(const openvdb::FloatGrid& grid) {
    for (auto it = grid.tree().cbeginValueOff(); it; ++it) {
        if (!it.isVoxelValue() && *it < 0.0f)
            return true;
    }
    return false;
}

TEST(LevelSet, SphereHasTheAnalyticSilhouetteDepthAndNormals) {
    MC_REQUIRE_OPENCL();
    // Radius 12 world units in voxels of 0.5 (24 voxels), off the lattice.
    const Sphere sphere{Vec3d(1.3, -0.7, 0.45), 12.0};
    const double voxel = 0.5;
    const openvdb::FloatGrid::Ptr grid =
        samples::makeLevelSetSphere(sphere.radius, sphere.centre, voxel);
    ASSERT_EQ(grid->getGridClass(), openvdb::GRID_LEVEL_SET);
    ASSERT_TRUE(hasInsideTiles(*grid)) << "the test is meant to cover inside tiles";

    for (bool ortho : {false, true}) {
        for (filters::FilterKind kind :
             {filters::FilterKind::Trilinear, filters::FilterKind::CatmullRom}) {
            render::RenderSettings s;
            s.brickSize = test::kSeveralBricks;
            s.shader = render::SurfaceShader::Normal;
            s.filter = kind;
            s.camera.width = 64;
            s.camera.height = 56;
            s.camera.orthographic = ortho;
            s.camera.frame = 30.0;
            s.camera.translate = Vec3d(20.0, 14.0, 35.0);
            s.camera.lookat = sphere.centre;
            const render::FramePlan plan = render::planFrame(*grid, s);
            ASSERT_EQ(plan.mode.mode, render::RenderMode::Iso) << "level sets default to iso";
            const io::Image img = renderDevice(*grid, s);
            const std::string what =
                std::string(ortho ? "ortho " : "persp ") + filters::filterInfo(kind).name;

            // Tolerances: the silhouette may differ only for rays passing within 0.3 voxel of
            // the rim; hit depths within 0.05 voxel and normals within 0.5 degree where the ray
            // meets the surface at more than 25 degrees from grazing (nearer the rim, depth
            // within 0.5 voxel).
            int hits = 0, silhouetteOff = 0;
            double worstDepth = 0.0, worstAngle = 0.0;
            for (int py = 0; py < img.height; ++py) {
                for (int px = 0; px < img.width; ++px) {
                    double rim;
                    const double t = analyticHit(plan.camera, sphere, px, py, &rim);
                    const std::size_t i = static_cast<std::size_t>(py) * img.width + px;
                    const bool devHit = std::isfinite(img.depth[i]);
                    const float* rgba = img.pixel(px, py);
                    EXPECT_EQ(rgba[3], devHit ? 1.0f : 0.0f) << what;
                    if (std::abs(rim) < 0.3 * voxel)
                        continue;
                    if (devHit != !std::isnan(t)) {
                        ++silhouetteOff;
                        continue;
                    }
                    if (!devHit)
                        continue;
                    ++hits;
                    Vec3d o, d;
                    plan.camera.ray(px + 0.5, py + 0.5, o, d);
                    const Vec3d hit = o + d * t;
                    const Vec3d n = (hit - sphere.centre) / sphere.radius;
                    const double cosIncidence = std::abs(n.dot(d)) / d.length();
                    const double depthErr = std::abs(img.depth[i] - t);
                    // The normal shader: colour = (n + 1) / 2 with a white surface.
                    Vec3d nd(2.0 * rgba[0] - 1.0, 2.0 * rgba[1] - 1.0, 2.0 * rgba[2] - 1.0);
                    const double angle =
                        std::acos(std::clamp(nd.dot(n) / nd.length(), -1.0, 1.0)) * 180.0 / M_PI;
                    if (cosIncidence > std::sin(25.0 * M_PI / 180.0)) {
                        EXPECT_LE(depthErr, 0.05 * voxel) << what << " " << px << "," << py;
                        EXPECT_LE(angle, 0.5) << what << " " << px << "," << py;
                        worstDepth = std::max(worstDepth, depthErr);
                        worstAngle = std::max(worstAngle, angle);
                    } else {
                        EXPECT_LE(depthErr, 0.5 * voxel) << what << " " << px << "," << py;
                    }
                }
            }
            std::cout << what << ": " << hits << " hits, silhouette off " << silhouetteOff
                      << ", worst depth error " << worstDepth / voxel << " voxel, worst normal "
                      << worstAngle << " degrees\n";
            EXPECT_GT(hits, 500) << what;
            EXPECT_EQ(silhouetteOff, 0) << what;
        }
    }
}

TEST(LevelSet, PathsAgreeAndBrickingChangesNothingForEveryShader) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr grid = samples::makeLevelSetSphere(10.0, Vec3d(0.4, 0.2, -0.3));
    for (int shader = 0; shader < 5; ++shader) {
        render::RenderSettings s;
        s.shader = static_cast<render::SurfaceShader>(shader);
        s.filter =
            shader % 2 ? filters::FilterKind::FilteredGradient : filters::FilterKind::Trilinear;
        s.camera.width = 33;
        s.camera.height = 29;
        s.camera.translate = Vec3d(14.0 - 7.0 * shader, 9.0, 22.0);
        s.camera.lookat = Vec3d(0.0);
        s.brickSize = 8;
        const std::string what = render::shaderName(s.shader);
        const io::Image direct = renderDevice(*grid, s, device::Path::Direct);
        const io::Image lockstep = renderDevice(*grid, s, device::Path::Lockstep);
        const io::Image march = renderDevice(*grid, s, device::Path::March);
        s.brickSize = 64;
        const io::Image unbricked = renderDevice(*grid, s, device::Path::Direct);
        const io::Image* others[] = {&lockstep, &march, &unbricked};
        int hits = 0;
        for (float z : direct.depth)
            hits += std::isfinite(z) ? 1 : 0;
        EXPECT_GT(hits, 100) << what;
        for (const io::Image* o : others) {
            ASSERT_EQ(o->rgba.size(), direct.rgba.size());
            EXPECT_EQ(std::memcmp(o->rgba.data(), direct.rgba.data(), 4 * direct.rgba.size()), 0)
                << what;
            EXPECT_EQ(std::memcmp(o->depth.data(), direct.depth.data(), 4 * direct.depth.size()), 0)
                << what;
        }
    }
}

TEST(LevelSet, IsovalueOverridesTheZeroCrossing) {
    MC_REQUIRE_OPENCL();
    // The isovalue is a signed distance in world units: -1 is the sphere of radius r - 1.
    const double radius = 10.0;
    const openvdb::FloatGrid::Ptr grid = samples::makeLevelSetSphere(radius);
    render::RenderSettings s;
    s.brickSize = test::kSeveralBricks;
    s.isovalue = -1.0;
    s.camera.width = 16;
    s.camera.height = 16;
    s.camera.orthographic = true;
    s.camera.frame = 8.0;
    s.camera.translate = Vec3d(0.0, 0.0, 30.0);
    s.camera.rotate = Vec3d(0.0);
    const io::Image img = renderDevice(*grid, s);
    const render::Camera cam = render::planFrame(*grid, s).camera;
    for (int py = 0; py < img.height; ++py) {
        for (int px = 0; px < img.width; ++px) {
            double rim;
            const double t = analyticHit(cam, Sphere{Vec3d(0.0), radius - 1.0}, px, py, &rim);
            EXPECT_NEAR(img.depth[static_cast<std::size_t>(py) * img.width + px], t, 0.05);
        }
    }
    s.isovalue = 5.0;  // beyond the background (3 voxels): every ray would start inside
    EXPECT_THROW(renderDevice(*grid, s), vdbmarch::InputError);
}

}  // namespace
