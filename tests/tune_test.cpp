// The tune tool without a device: orbit cameras and the recommendation file.
#include "tools/tune.h"

#include "base/errors.h"
#include "render/camera.h"
#include "render/frame.h"
#include "samples/synthetic.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>

using namespace vdbmarch;

TEST(TuneOrbit, ViewsCircleTheVolumeCentreAboutTheVerticalAxis) {
    openvdb::FloatGrid::Ptr grid = samples::makeFogSphere(10.0);
    const openvdb::BBoxd bounds =
        render::worldBounds(grid->transform(), grid->evalActiveVoxelBoundingBox());
    render::CameraSettings base;
    base.width = 64;
    base.height = 48;
    const render::Camera cam0 = render::resolveCamera(base, bounds);
    const std::vector<render::CameraSettings> views = tools::orbitCameras(*grid, base, 4);
    ASSERT_EQ(views.size(), 4u);
    const openvdb::Vec3d c = bounds.getCenter();
    const double radius = (cam0.eye - c).length();
    for (int i = 0; i < 4; ++i) {
        const render::Camera cam = render::resolveCamera(views[i], bounds);
        EXPECT_NEAR((cam.eye - c).length(), radius, 1e-9 * radius) << i;
        EXPECT_NEAR(cam.eye.y(), cam0.eye.y(), 1e-9 * radius) << i;
        // Each view looks at the centre: the centre projects to the image centre.
        const openvdb::Vec3d p = cam.project(c);
        EXPECT_NEAR(p.x(), 32.0, 1e-6) << i;
        EXPECT_NEAR(p.y(), 24.0, 1e-6) << i;
    }
    // The first view is the base camera; the third looks from the opposite side.
    const render::Camera v0 = render::resolveCamera(views[0], bounds);
    const render::Camera v2 = render::resolveCamera(views[2], bounds);
    EXPECT_NEAR((v0.eye - cam0.eye).length(), 0.0, 1e-9 * radius);
    EXPECT_NEAR((v2.eye - c).x(), -(cam0.eye - c).x(), 1e-9 * radius);
    EXPECT_NEAR((v2.eye - c).z(), -(cam0.eye - c).z(), 1e-9 * radius);
    EXPECT_EQ(tools::orbitCameras(*grid, base, 1).size(), 1u);
    EXPECT_THROW(tools::orbitCameras(*grid, base, 0), InputError);
}

TEST(TuneConfigFile, HoldsTheBestConfigurationAndItsStepExactly) {
    tools::TuneReport report;
    report.device = "test device";
    tools::TuneResult best;
    best.config = tools::TuneConfig{24, 4, 1.0 / 3.0, device::Path::March};
    best.median = 0.5;
    report.results.push_back(best);
    report.best = 0;
    const std::string text = tools::recommendationConfig(report);
    std::istringstream in(text);
    std::string line, step;
    int keys = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        ++keys;
        if (line.rfind("step = ", 0) == 0)
            step = line.substr(7);
    }
    EXPECT_EQ(keys, 4) << text;
    EXPECT_NE(text.find("\nbrick = 24\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\ntile = 4\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\npath = march\n"), std::string::npos) << text;
    EXPECT_EQ(std::strtod(step.c_str(), nullptr), 1.0 / 3.0) << step;

    report.best.reset();
    EXPECT_THROW(tools::recommendationConfig(report), InputError);
}
