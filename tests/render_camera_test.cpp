// Cameras mean what vdb_render's options mean: compared ray for ray with OpenVDB's own cameras
// (openvdb/tools/RayTracer.h), plus the default framing and the transfer functions.
#include "io/errors.h"
#include "render/camera.h"
#include "render/transfer_function.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/tools/RayTracer.h>

#include <cmath>
#include <fstream>

using namespace vdbmarch;
using openvdb::Vec3d;

namespace {

void expectSameRays(const render::Camera& ours, openvdb::tools::BaseCamera& theirs, int w, int h) {
    for (int j = 0; j < h; j += 7) {
        for (int i = 0; i < w; i += 5) {
            const openvdb::math::Ray<double> ray = theirs.getRay(i, j, 0.5, 0.5);
            Vec3d o, d;
            ours.ray(i + 0.5, j + 0.5, o, d);
            d.normalize();
            EXPECT_NEAR((o - ray.eye()).length(), 0.0, 1e-9) << i << "," << j;
            EXPECT_NEAR((d - ray.dir()).length(), 0.0, 1e-9) << i << "," << j;
        }
    }
}

TEST(Camera, PerspectiveRaysMatchOpenVdb) {
    const int w = 64, h = 40;
    for (const Vec3d rot : {Vec3d(0, 0, 0), Vec3d(10, -30, 45), Vec3d(-80, 5, 170)}) {
        render::CameraSettings s;
        s.width = w;
        s.height = h;
        s.translate = Vec3d(1, -2, 30);
        s.rotate = rot;
        s.fovDegrees = 50.0;
        const render::Camera ours = render::resolveCamera(s, openvdb::BBoxd());
        openvdb::tools::Film film(w, h);
        const double focal =
            openvdb::tools::PerspectiveCamera::fieldOfViewToFocalLength(50.0, 41.2136);
        openvdb::tools::PerspectiveCamera theirs(film, rot, *s.translate, focal, 41.2136);
        expectSameRays(ours, theirs, w, h);
    }
}

TEST(Camera, OrthographicRaysAndLookAtMatchOpenVdb) {
    const int w = 48, h = 30;
    render::CameraSettings s;
    s.width = w;
    s.height = h;
    s.orthographic = true;
    s.translate = Vec3d(5, 7, -9);
    s.lookat = Vec3d(0.5, -1, 2);
    s.up = Vec3d(0, 0, 1);
    s.frame = 12.0;
    const render::Camera ours = render::resolveCamera(s, openvdb::BBoxd());
    openvdb::tools::Film film(w, h);
    openvdb::tools::OrthographicCamera theirs(film, Vec3d(0.0), *s.translate, 12.0);
    theirs.lookAt(*s.lookat, s.up);
    expectSameRays(ours, theirs, w, h);
}

TEST(Camera, DefaultFramesTheVolume) {
    const openvdb::BBoxd box(Vec3d(-3, 10, 100), Vec3d(5, 30, 140));
    for (bool ortho : {false, true}) {
        render::CameraSettings s;
        s.width = 200;
        s.height = 100;
        s.orthographic = ortho;
        const render::Camera c = render::resolveCamera(s, box);
        for (int i = 0; i < 8; ++i) {
            const Vec3d p((i & 1) ? box.max().x() : box.min().x(),
                          (i & 2) ? box.max().y() : box.min().y(),
                          (i & 4) ? box.max().z() : box.min().z());
            const Vec3d q = c.project(p);
            EXPECT_GT(q.x(), 0.0) << ortho;
            EXPECT_LT(q.x(), 200.0) << ortho;
            EXPECT_GT(q.y(), 0.0) << ortho;
            EXPECT_LT(q.y(), 100.0) << ortho;
            EXPECT_GT(q.z(), c.nearDepth) << ortho;
        }
        // ... and fills a good part of the narrower image direction.
        const Vec3d top = c.project(Vec3d(1, 30, 120)), bottom = c.project(Vec3d(1, 10, 120));
        EXPECT_GT(std::abs(top.y() - bottom.y()), 30.0) << ortho;
    }
}

TEST(Camera, ImpossibleSettingsAreRefused) {
    render::CameraSettings s;
    s.fovDegrees = 0.0;
    EXPECT_THROW(render::resolveCamera(s, openvdb::BBoxd()), InputError);
    s = render::CameraSettings{};
    s.translate = Vec3d(1, 2, 3);
    s.lookat = Vec3d(1, 2, 3);
    EXPECT_THROW(render::resolveCamera(s, openvdb::BBoxd()), InputError);
    s.lookat = Vec3d(1, 5, 3);  // looking along +y with up +y
    EXPECT_THROW(render::resolveCamera(s, openvdb::BBoxd()), InputError);
    s = render::CameraSettings{};
    s.nearDepth = 5;
    s.farDepth = 1;
    EXPECT_THROW(render::resolveCamera(s, openvdb::BBoxd()), InputError);
}

TEST(TransferFunction, DensityPresetIsLinear) {
    const render::TransferFunction tf = render::makeTransferPreset("density", 0.0, 4.0, 0.25);
    for (double v : {0.0, 0.3, 1.0, 2.5, 4.0}) {
        double out[4];
        tf.lookup(v, out);
        EXPECT_NEAR(out[3], 0.25 * v, 1e-6) << v;
        EXPECT_DOUBLE_EQ(out[0], 1.0);
    }
    double out[4];
    tf.lookup(9.0, out);  // above the range: clamps
    EXPECT_NEAR(out[3], 1.0, 1e-6);
    tf.lookup(std::nan(""), out);  // NaN: the low end
    EXPECT_EQ(out[3], 0.0);
    EXPECT_NEAR(tf.maxSigma(1.0, 2.0), 0.5, 1e-3);
    EXPECT_THROW(render::makeTransferPreset("plasma", 0, 1, 1), InputError);
}

TEST(TransferFunction, FilesAreParsedAndBadFilesNamed) {
    test::TempDir dir;
    const std::string good = dir.file("good.txt");
    std::ofstream(good) << "# comment\n1 1 0 0 0\n\n2 0 1 0 2 # trailing comment\n3 0 0 1 0\n";
    const render::TransferFunction tf = render::loadTransferFunction(good, std::nullopt, 1.0);
    EXPECT_DOUBLE_EQ(tf.lo, 1.0);
    EXPECT_DOUBLE_EQ(tf.hi, 3.0);
    double out[4];
    tf.lookup(2.0, out);
    EXPECT_NEAR(out[3], 2.0, 1e-2);
    EXPECT_NEAR(out[1], 1.0, 1e-2);
    tf.lookup(1.5, out);
    EXPECT_NEAR(out[3], 1.0, 1e-2);
    const std::string bad = dir.file("bad.txt");
    std::ofstream(bad) << "0 1 1 1 0\n0.5 1 1 0\n";
    try {
        render::loadTransferFunction(bad, std::nullopt, 1.0);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
    }
    const std::string unsorted = dir.file("unsorted.txt");
    std::ofstream(unsorted) << "1 1 1 1 0\n0.5 1 1 1 1\n";
    EXPECT_THROW(render::loadTransferFunction(unsorted, std::nullopt, 1.0), InputError);
    EXPECT_THROW(render::loadTransferFunction(dir.file("missing.txt"), std::nullopt, 1.0),
                 InputError);
}

}  // namespace
