// Geometry at the extremes through the device, against analytic answers or the double-precision
// reference renderer: index coordinates around 2^30, non-uniform and rotated transforms,
// grazing rays on brick faces and edges, the eye inside the volume and inside a brick, the near
// plane through bricks, 1x1 and 16384x16 images, empty, single-voxel and tiles-only grids.
#include "io/vdb_reader.h"
#include "render/renderer.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>

using namespace vdbmarch;
using openvdb::Coord;
using openvdb::CoordBBox;
using openvdb::Vec3d;

namespace {

const device::Path kPaths[] = {device::Path::Direct, device::Path::Lockstep, device::Path::March};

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

openvdb::FloatGrid::Ptr boxGrid(const CoordBBox& box, float value = 1.0f) {
    io::initialize();
    openvdb::FloatGrid::Ptr g = test::makeGrid<openvdb::FloatGrid>(0.0f);
    g->tree().fill(box, value, true);
    return g;
}

render::RenderSettings base() {
    render::RenderSettings s;
    s.camera.width = s.camera.height = 16;
    s.tfRange = std::make_pair(0.0, 1.0);
    s.densityScale = 0.05;
    s.cutoff = 0.0;
    s.brickSize = 8;
    return s;
}

void expectMatchesReference(const openvdb::FloatGrid& g,
                            render::RenderSettings s,
                            const std::string& what,
                            double tol = 2e-4) {
    const io::Image ref = render::renderReferenceFrame(g, s);
    for (device::Path path : kPaths) {
        s.path = path;
        const io::Image dev = renderDevice(g, s);
        const test::ImageDiff d = test::compareImages(dev, ref);
        EXPECT_FALSE(d.nonFinite) << what;
        EXPECT_LE(d.maxAbs, tol) << what << " " << device::pathName(path) << ": "
                                 << test::describe(d);
    }
}

// Every pixel of `img` has opacity and (white) colour 1 - exp(-tau).
void expectUniformOpacity(const io::Image& img, double tau, const std::string& what) {
    const double expected = -std::expm1(-tau);
    for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
        ASSERT_NEAR(img.rgba[i + 3], expected, 3e-6) << what << " pixel " << i / 4;
        ASSERT_NEAR(img.rgba[i + 0], expected, 3e-6) << what << " pixel " << i / 4;
    }
}

TEST(StabilityGeometry, VolumeTranslatedBy2To30RendersTheSame) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr near0 = samples::makeNoiseCloud(24, 5);
    const Coord shift(1 << 30, -(1 << 30), (1 << 30) - 8 * 3);
    openvdb::FloatGrid::Ptr far = test::makeGrid<openvdb::FloatGrid>(0.0f);
    {
        auto acc = far->getAccessor();
        for (auto it = near0->cbeginValueOn(); it; ++it)
            acc.setValue(it.getCoord() + shift, *it);
    }
    ASSERT_EQ(far->activeVoxelCount(), near0->activeVoxelCount());
    for (bool ortho : {false, true}) {
        render::RenderSettings s = base();
        s.camera.orthographic = ortho;
        s.filter = filters::FilterKind::Gradient;
        s.camera.frame = 40.0;
        s.camera.translate = Vec3d(40.0, 25.0, 50.0);
        s.camera.lookat = Vec3d(12.0);
        const io::Image a = renderDevice(*near0, s);
        s.camera.translate = *s.camera.translate + shift.asVec3d();
        s.camera.lookat = *s.camera.lookat + shift.asVec3d();
        const io::Image b = renderDevice(*far, s);
        const test::ImageDiff d = test::compareImages(a, b);
        EXPECT_FALSE(d.nonFinite);
        // Positions are relative to the frame origin: only the rounding of the camera's
        // double-precision ray model to float differs.
        EXPECT_LE(d.maxAbs, 1e-5) << (ortho ? "ortho " : "persp ") << test::describe(d);
        double sum = 0.0;
        for (float v : a.rgba)
            sum += v;
        EXPECT_GT(sum, 1.0);  // the view sees the cloud
        expectMatchesReference(*far, s, "translated");
    }
}

TEST(StabilityGeometry, NonUniformRotatedTransformKeepsIndexSpaceOpticalDepth) {
    MC_REQUIRE_OPENCL();
    // A slab of L voxels along index z with voxels 1 x 1.5 x 2.5 world units, rotated 30
    // degrees about y then 20 about x. Seen along index z, a ray takes L samples of index length 1.
    const int L = 20;
    openvdb::FloatGrid::Ptr g = boxGrid(CoordBBox(Coord(-30, -30, 0), Coord(29, 29, L - 1)));
    openvdb::math::Transform::Ptr xf =
        openvdb::math::Transform::createLinearTransform(openvdb::math::Mat4d::identity());
    xf->preScale(Vec3d(1.0, 1.5, 2.5));
    xf->postRotate(M_PI / 6, openvdb::math::Y_AXIS);
    xf->postRotate(M_PI / 9, openvdb::math::X_AXIS);
    g->setTransform(xf);
    const Vec3d centre = xf->indexToWorld(Vec3d(0.0, 0.0, 0.5 * L));
    Vec3d axis = xf->indexToWorld(Vec3d(0, 0, 1)) - xf->indexToWorld(Vec3d(0.0));
    axis.normalize();
    Vec3d up = xf->indexToWorld(Vec3d(0, 1, 0)) - xf->indexToWorld(Vec3d(0.0));
    up.normalize();
    render::RenderSettings s = base();
    s.camera.orthographic = true;
    s.camera.translate = centre + axis * 200.0;
    s.camera.lookat = centre;
    s.camera.up = up;
    s.camera.frame = 20.0;
    for (device::Path path : kPaths) {
        s.path = path;
        expectUniformOpacity(renderDevice(*g, s), 0.05 * L, device::pathName(path));
    }
    // A textured volume under the same transform, perspective, against the reference.
    openvdb::FloatGrid::Ptr cloud = samples::makeNoiseCloud(24, 6);
    cloud->setTransform(xf);
    render::RenderSettings p = base();
    p.filter = filters::FilterKind::FilteredGradient;
    p.camera.translate = xf->indexToWorld(Vec3d(60.0, 40.0, -30.0));
    p.camera.lookat = xf->indexToWorld(Vec3d(12.0));
    expectMatchesReference(*cloud, p, "non-uniform rotated");
}

TEST(StabilityGeometry, GrazingRaysOnBrickFacesAndEdges) {
    MC_REQUIRE_OPENCL();
    // Bricks of 8: faces at multiples of 8. One voxel per pixel and pixel centres on integer
    // coordinates x in [-7, 8], y in [-7, 8]: rays run inside the faces x = 0, x = 8, y = 0,
    // y = 8 and along their edges. Every ray crosses the same L voxels of density 1.
    const int L = 20;
    const openvdb::FloatGrid::Ptr g = boxGrid(CoordBBox(Coord(-40, -40, 0), Coord(39, 39, L - 1)));
    render::RenderSettings s = base();
    s.camera.orthographic = true;
    s.camera.frame = 16.0;
    s.camera.translate = Vec3d(0.5, 0.5, 100.0);
    s.camera.rotate = Vec3d(0.0);
    for (device::Path path : kPaths) {
        s.path = path;
        expectUniformOpacity(renderDevice(*g, s), 0.05 * L,
                             std::string("head-on ") + device::pathName(path));
    }
    // Tilted 30 degrees about y: the rays stay exactly parallel to the faces y = 0 and y = 8
    // (no y component) and cross the slab's planes with index length 1 / cos(30 degrees).
    const double a = M_PI / 6;
    s.camera.rotate.reset();
    s.camera.lookat = Vec3d(0.5, 0.5, 10.0);
    s.camera.translate = Vec3d(0.5 + 100.0 * std::sin(a), 0.5, 10.0 + 100.0 * std::cos(a));
    for (device::Path path : kPaths) {
        s.path = path;
        expectUniformOpacity(renderDevice(*g, s), 0.05 * L / std::cos(a),
                             std::string("tilted ") + device::pathName(path));
    }
}

TEST(StabilityGeometry, EyeInsideTheVolumeAndNearPlaneThroughBricks) {
    MC_REQUIRE_OPENCL();
    // A cube of density 1 over [-24, 24)^3 (values 1 on planes z = -24 ... 23).
    const openvdb::FloatGrid::Ptr g = boxGrid(CoordBBox(Coord(-24), Coord(23)));
    struct Case {
        const char* name;
        Vec3d eye;
        double nearDepth;
        int firstPlane;  // first plane z the centre ray samples
    } cases[] = {
        {"eye inside a brick", Vec3d(1.3, 0.7, 5.2), 1e-3, 5},
        {"eye on a brick corner", Vec3d(0.0, 8.0, 8.0), 1e-3, 7},
        {"near plane through bricks", Vec3d(0.5, 0.5, 60.0), 50.5, 9},
    };
    for (const Case& c : cases) {
        render::RenderSettings s = base();
        s.camera.width = s.camera.height = 17;  // odd: the centre pixel's ray is the view axis
        s.camera.translate = c.eye;
        s.camera.lookat = c.eye - Vec3d(0.0, 0.0, 10.0);
        s.camera.nearDepth = c.nearDepth;
        expectMatchesReference(*g, s, c.name);
        for (device::Path path : kPaths) {
            s.path = path;
            const io::Image img = renderDevice(*g, s);
            // The centre ray runs along -z: planes firstPlane down to -24, index length 1 each.
            const int samples = c.firstPlane + 24 + 1;
            EXPECT_NEAR(img.pixel(8, 8)[3], -std::expm1(-0.05 * samples), 3e-6)
                << c.name << " " << device::pathName(path);
        }
    }
}

TEST(StabilityGeometry, ImagesOf1x1And16384x16) {
    MC_REQUIRE_OPENCL();
    const openvdb::FloatGrid::Ptr cloud = samples::makeNoiseCloud(24, 7);
    render::RenderSettings s = base();
    s.camera.width = 16384;
    s.camera.height = 16;
    s.camera.fovDegrees = 90.0;
    expectMatchesReference(*cloud, s, "16384x16");
    // A single pixel whose ray crosses the voxel (5, -3, 7) of a one-voxel grid head-on: the
    // trilinear hat gives samples 0, 1, 0 on planes 6, 7, 8, so tau = sigma.
    openvdb::FloatGrid::Ptr one = test::makeGrid<openvdb::FloatGrid>(0.0f);
    one->getAccessor().setValue(Coord(5, -3, 7), 1.0f);
    render::RenderSettings p = base();
    p.camera.width = p.camera.height = 1;
    p.camera.orthographic = true;
    p.camera.frame = 1.0;
    p.camera.translate = Vec3d(5.0, -3.0, 50.0);
    p.camera.rotate = Vec3d(0.0);
    for (device::Path path : kPaths) {
        p.path = path;
        const io::Image img = renderDevice(*one, p);
        ASSERT_EQ(img.rgba.size(), 4u);
        EXPECT_NEAR(img.rgba[3], -std::expm1(-0.05), 1e-7) << device::pathName(path);
    }
    // The one-voxel grid from a perspective view, against the reference.
    render::RenderSettings q = base();
    q.camera.translate = Vec3d(8.0, -1.0, 10.0);
    q.camera.lookat = Vec3d(5.0, -3.0, 7.0);
    q.densityScale = 2.0;
    expectMatchesReference(*one, q, "single voxel");
}

TEST(StabilityGeometry, EmptyAndTilesOnlyGrids) {
    MC_REQUIRE_OPENCL();
    io::initialize();
    const openvdb::FloatGrid::Ptr empty = test::makeGrid<openvdb::FloatGrid>(0.0f);
    render::RenderSettings s = base();
    render::RenderStats st;
    const io::Image img = renderDevice(*empty, s, &st);
    EXPECT_EQ(st.bricksTotal, 0u);
    ASSERT_EQ(img.rgba.size(), 16u * 16u * 4u);
    for (float v : img.rgba)
        ASSERT_EQ(v, 0.0f);
    for (float v : render::renderReferenceFrame(*empty, s).rgba)
        ASSERT_EQ(v, 0.0f);

    // A 128^3 box of density 1 stored as one internal-node tile: no leaf nodes at all.
    const openvdb::FloatGrid::Ptr tiles = boxGrid(CoordBBox(Coord(0), Coord(127)));
    ASSERT_EQ(tiles->tree().leafCount(), 0u);
    ASSERT_GT(tiles->tree().activeTileCount(), 0u);
    s.densityScale = 0.01;
    s.camera.orthographic = true;
    s.camera.frame = 40.0;
    s.camera.translate = Vec3d(64.3, 63.8, 300.0);
    s.camera.rotate = Vec3d(0.0);
    s.brickSize = 32;
    for (device::Path path : kPaths) {
        s.path = path;
        expectUniformOpacity(renderDevice(*tiles, s), 0.01 * 128,
                             std::string("tiles ") + device::pathName(path));
    }
}

}  // namespace
