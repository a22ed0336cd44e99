// Cameras mean what vdb_render's options mean: compared ray for ray with OpenVDB's own cameras
// (openvdb/tools/RayTracer.h), plus the default framing and the transfer functions.
#include "base/errors.h"
#include "render/camera.h"
#include "render/transfer_function.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/tools/RayTracer.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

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

TEST(Camera, RotateWithoutTranslateFramesTheVolumeAlongTheRotatedView) {
    // A fire whose origin lies at its base: the world origin is on the box's bottom face, so a
    // camera placed at the origin (vdb_render's meaning of --rotate alone) would be inside it.
    const openvdb::BBoxd box(Vec3d(-10, 0, -12), Vec3d(10, 45, 8));
    const Vec3d centre = 0.5 * (box.min() + box.max());
    const double radius = 0.5 * (box.max() - box.min()).length();
    const int w = 64, h = 48;
    for (bool ortho : {false, true}) {
        render::CameraSettings framed;
        framed.width = w;
        framed.height = h;
        framed.orthographic = ortho;
        const double defaultDistance = (render::resolveCamera(framed, box).eye - centre).length();
        for (const Vec3d rot : {Vec3d(0, 0, 0), Vec3d(-30, 40, 0), Vec3d(80, -120, 25)}) {
            SCOPED_TRACE(::testing::Message() << (ortho ? "ortho " : "persp ") << rot);
            render::CameraSettings s = framed;
            s.rotate = rot;
            const render::Camera c = render::resolveCamera(s, box);
            // Outside the bounding sphere, at the default camera's distance.
            EXPECT_GT((c.eye - centre).length(), radius);
            EXPECT_NEAR((c.eye - centre).length(), defaultDistance, 1e-9 * defaultDistance);
            // The view direction is OpenVDB's rotated -z for the same rotation ...
            openvdb::tools::Film film(w, h);
            openvdb::tools::PerspectiveCamera theirs(film, rot, Vec3d(0.0));
            const Vec3d viewDir = theirs.getRay(w / 2, h / 2, 0.0, 0.0).dir();
            EXPECT_NEAR((-c.back - viewDir).length(), 0.0, 1e-12);
            // ... and the ray through the image's centre passes through the box's centre.
            Vec3d o, d;
            c.ray(0.5 * w, 0.5 * h, o, d);
            d.normalize();
            const Vec3d toCentre = centre - o;
            EXPECT_GT(toCentre.dot(d), radius);
            EXPECT_NEAR((toCentre - d * toCentre.dot(d)).length(), 0.0, 1e-9 * radius);
            // Every corner of the box is in view, in front of the near plane.
            for (int i = 0; i < 8; ++i) {
                const Vec3d p((i & 1) ? box.max().x() : box.min().x(),
                              (i & 2) ? box.max().y() : box.min().y(),
                              (i & 4) ? box.max().z() : box.min().z());
                const Vec3d q = c.project(p);
                EXPECT_GT(q.x(), 0.0) << i;
                EXPECT_LT(q.x(), w) << i;
                EXPECT_GT(q.y(), 0.0) << i;
                EXPECT_LT(q.y(), h) << i;
                EXPECT_GT(q.z(), c.nearDepth) << i;
            }
            // What --print-camera prints for it is the same rotation from the same eye.
            EXPECT_FALSE(c.byLookat);
            EXPECT_EQ(c.rotateDegrees, rot);
        }
    }
    // With --translate, --rotate keeps vdb_render's meaning: the camera is where it is told.
    render::CameraSettings placed;
    placed.translate = Vec3d(0.0);
    placed.rotate = Vec3d(-30, 40, 0);
    EXPECT_EQ(render::resolveCamera(placed, box).eye, Vec3d(0.0));
}

// The values of `--name a,b,c` options in an asOptions string, as the texts printed.
std::map<std::string, std::vector<std::string>> printedValues(const std::string& options) {
    std::map<std::string, std::vector<std::string>> out;
    std::istringstream in(options);
    std::string name, value;
    while (in >> name >> value) {
        std::vector<std::string>& parts = out[name];
        std::size_t start = 0;
        while (true) {
            const std::size_t comma = value.find(',', start);
            parts.push_back(
                value.substr(start, comma == std::string::npos ? comma : comma - start));
            if (comma == std::string::npos)
                break;
            start = comma + 1;
        }
    }
    return out;
}

double parsed(const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    EXPECT_EQ(end, text.c_str() + text.size()) << "'" << text << "' is not a number";
    return v;
}

// Significant digits of a printed number: "-0.0125" -> 3, "1e+21" -> 1, "100" -> 1.
int significantDigits(const std::string& text) {
    std::string digits;
    for (char ch : text.substr(0, text.find_first_of("eE"))) {
        if (ch >= '0' && ch <= '9')
            digits += ch;
    }
    const std::size_t first = digits.find_first_not_of('0');
    if (first == std::string::npos)
        return 1;
    const std::size_t last = digits.find_last_not_of('0');
    return static_cast<int>(last - first + 1);
}

TEST(Camera, PrintedNumbersAreShortestAndReadBackAsTheSameDoubles) {
    const openvdb::BBoxd box(Vec3d(-3.3, 10.1, 100.7), Vec3d(5.2, 30.9, 140.3));
    std::vector<render::CameraSettings> cases(5);
    cases[1].rotate = Vec3d(3.3, -7.1, 12.9);
    cases[1].nearDepth = 0.1;
    cases[2].translate = Vec3d(31.7, -20.2, 90.1);
    cases[3].translate = Vec3d(60, 35, 70);
    cases[3].lookat = Vec3d(1.5, -2, 3.25);
    cases[3].up = Vec3d(0.1, 1, 0.2);
    cases[3].fovDegrees = 31.3;
    cases[4].orthographic = true;
    for (const render::CameraSettings& s : cases) {
        const render::Camera c = render::resolveCamera(s, box);
        const std::string options = c.asOptions();
        SCOPED_TRACE(options);
        auto values = printedValues(options);
        auto numbers = [&](const std::string& name) {
            std::vector<double> out;
            for (const std::string& t : values[name])
                out.push_back(parsed(t));
            return out;
        };
        auto vec = [&](const std::string& name) {
            const std::vector<double> v = numbers(name);
            EXPECT_EQ(v.size(), 3u) << name;
            return v.size() == 3 ? Vec3d(v[0], v[1], v[2]) : Vec3d(std::nan(""));
        };
        // Bit for bit the doubles the camera holds.
        EXPECT_EQ(vec("--translate"), c.eye);
        if (c.byLookat) {
            EXPECT_EQ(vec("--lookat"), c.lookat);
            EXPECT_EQ(vec("--up"), c.up);
        } else {
            EXPECT_EQ(vec("--rotate"), c.rotateDegrees);
        }
        if (c.orthographic) {
            EXPECT_EQ(numbers("--frame"), std::vector<double>{2.0 * c.halfWidth});
        } else {
            EXPECT_EQ(numbers("--fov"), std::vector<double>{c.fovDegrees});
        }
        EXPECT_EQ(numbers("--near"), std::vector<double>{c.nearDepth});
        EXPECT_EQ(numbers("--far"), std::vector<double>{c.farDepth});
        // And each in its shortest form: no fewer significant digits read back the same.
        for (const auto& [name, texts] : values) {
            if (name == "--camera" || name == "--res")
                continue;
            for (const std::string& t : texts) {
                const double v = parsed(t);
                for (int digits = 1; digits < significantDigits(t); ++digits) {
                    std::ostringstream shorter;
                    shorter << std::setprecision(digits) << v;
                    EXPECT_NE(std::strtod(shorter.str().c_str(), nullptr), v)
                        << name << " " << t << " could be " << shorter.str();
                }
            }
        }
    }
    // The defaults, as a person would write them.
    const std::string defaults = render::resolveCamera(cases[0], box).asOptions();
    EXPECT_NE(defaults.find(" --fov 44.8 "), std::string::npos) << defaults;
    EXPECT_NE(defaults.find(" --near 0.001 "), std::string::npos) << defaults;
    EXPECT_NE(defaults.find(" --far 3.4e+38"), std::string::npos) << defaults;
    EXPECT_NE(render::resolveCamera(cases[1], box).asOptions().find(" --rotate 3.3,-7.1,12.9 "),
              std::string::npos);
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
