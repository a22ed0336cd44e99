// The cameras of a turntable orbit: frame 0 is the requested camera, the eye keeps its
// distance to the pivot and turns about the up axis by the stated angle.
#include "base/errors.h"
#include "render/turntable.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace vdbmarch;

namespace {
const openvdb::BBoxd kBounds(openvdb::Vec3d(-10, -5, -20), openvdb::Vec3d(30, 15, 20));

void expectSameCamera(const render::Camera& a, const render::Camera& b) {
    EXPECT_LT((a.eye - b.eye).length(), 1e-9);
    EXPECT_LT((a.right - b.right).length(), 1e-9);
    EXPECT_LT((a.upAxis - b.upAxis).length(), 1e-9);
    EXPECT_LT((a.back - b.back).length(), 1e-9);
    EXPECT_NEAR(a.halfWidth, b.halfWidth, 1e-12);
}
}  // namespace

TEST(Turntable, FrameZeroIsTheRequestedCamera) {
    for (bool ortho : {false, true}) {
        render::CameraSettings first;
        first.orthographic = ortho;
        first.frame = ortho ? 50.0 : 0.0;
        const auto cams = render::orbitCameras(first, kBounds, 5, 360.0);
        ASSERT_EQ(cams.size(), 5u);
        expectSameCamera(render::resolveCamera(cams[0], kBounds),
                         render::resolveCamera(first, kBounds));
        render::CameraSettings aimed = first;
        aimed.translate = openvdb::Vec3d(5, 40, 90);
        aimed.rotate = openvdb::Vec3d(-20, 10, 5);
        const auto cams2 = render::orbitCameras(aimed, kBounds, 2, 90.0);
        expectSameCamera(render::resolveCamera(cams2[0], kBounds),
                         render::resolveCamera(aimed, kBounds));
    }
}

TEST(Turntable, TheEyeTurnsAboutTheUpAxisThroughThePivot) {
    render::CameraSettings first;
    first.translate = openvdb::Vec3d(10, 5, 100);
    first.lookat = openvdb::Vec3d(10, 5, 0);
    const int n = 8;
    const auto cams = render::orbitCameras(first, kBounds, n, 360.0);
    const openvdb::Vec3d pivot = *first.lookat;
    for (int i = 0; i < n; ++i) {
        const render::Camera c = render::resolveCamera(cams[i], kBounds);
        EXPECT_NEAR((c.eye - pivot).length(), 100.0, 1e-9) << i;
        EXPECT_NEAR(c.eye.y(), 5.0, 1e-9) << "the orbit stays in the plane normal to up";
        const double angle = std::atan2(c.eye.x() - pivot.x(), c.eye.z() - pivot.z());
        const double expected = 2.0 * openvdb::math::pi<double>() * i / n;
        EXPECT_NEAR(std::remainder(angle - expected, 2.0 * openvdb::math::pi<double>()), 0.0, 1e-9)
            << i;
        EXPECT_LT((c.back - (c.eye - pivot).unit()).length(), 1e-9) << "looks at the pivot";
    }
}

TEST(Turntable, BadFrameCountsAndAnglesAreRefused) {
    render::CameraSettings first;
    EXPECT_THROW(render::orbitCameras(first, kBounds, 0, 360.0), InputError);
    EXPECT_THROW(render::orbitCameras(first, kBounds, 3, std::nan("")), InputError);
}
