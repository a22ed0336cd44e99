// The viewer's request parameters (viewer/params.h): what a page may ask for becomes the same
// RenderSettings the render command line gives, anything else is refused with a message that
// names the parameter, and the saved command survives a shell.
#include "base/errors.h"
#include "render/camera.h"
#include "tests/support/test_support.h"
#include "viewer/params.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

using namespace vdbmarch;
using viewer::Query;

namespace {

viewer::Session session() {
    viewer::Session s;
    s.file = "/data/volume.vdb";
    s.grids = {"density", "temperature"};
    s.transferFiles = {"/tf/bone band.txt"};
    s.tunedPaths = "tuned.tsv";
    s.deviceMemory = 1 << 20;
    return s;
}

// The InputError message of a request, or "" when it is accepted.
std::string refusal(const Query& q) {
    try {
        viewer::parseViewRequest(q, session());
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// What /bin/sh makes of a word: the independent check of the quoting.
std::string throughShell(const std::string& quoted) {
    FILE* p = popen(("printf '%s' " + quoted).c_str(), "r");
    std::string out;
    char buf[256];
    while (std::size_t n = fread(buf, 1, sizeof buf, p))
        out.append(buf, n);
    pclose(p);
    return out;
}

}  // namespace

TEST(ViewerParams, DefaultsAreRendersButTheImageSize) {
    const viewer::ViewRequest r = viewer::parseViewRequest({}, session());
    const render::RenderSettings d;
    EXPECT_EQ(r.grid, "density");
    EXPECT_EQ(r.divisor, 1);
    EXPECT_EQ(r.settings.camera.width, 960);
    EXPECT_EQ(r.settings.camera.height, 540);
    EXPECT_FALSE(r.settings.camera.translate);
    EXPECT_EQ(r.settings.transfer, d.transfer);
    EXPECT_EQ(r.settings.densityScale, d.densityScale);
    EXPECT_EQ(r.settings.step, d.step);
    EXPECT_EQ(r.settings.filter, d.filter);
    EXPECT_EQ(r.settings.tunedPaths, "tuned.tsv");
    EXPECT_EQ(r.settings.deviceMemory, 1u << 20);
}

TEST(ViewerParams, EveryParameterReachesTheSettingsExactly) {
    const Query q = {{"grid", "temperature"},
                     {"res", "640x360"},
                     {"div", "2"},
                     {"eye", "0.1,-2.5e-3,300.25"},
                     {"lookat", "1,2,3"},
                     {"up", "0,0,1"},
                     {"fov", "30.5"},
                     {"transfer", "bone band.txt"},
                     {"tfrange", "-0.5,0.75"},
                     {"density", "0.3"},
                     {"filter", "catmull-rom"},
                     {"shading", "phong"},
                     {"mode", "iso"},
                     {"isovalue", "0.45"},
                     {"step", "0.5"},
                     {"client", "page-1_a"},
                     {"token", "ignored-here"}};
    const viewer::ViewRequest r = viewer::parseViewRequest(q, session());
    const render::RenderSettings& s = r.settings;
    EXPECT_EQ(r.grid, "temperature");
    EXPECT_EQ(r.client, "page-1_a");
    EXPECT_EQ(r.divisor, 2);
    EXPECT_EQ(s.camera.width, 640);
    EXPECT_EQ(s.camera.height, 360);
    // Doubles as strtod reads them: the page's shortest texts reproduce its camera.
    EXPECT_EQ(*s.camera.translate, openvdb::Vec3d(0.1, -2.5e-3, 300.25));
    EXPECT_EQ(*s.camera.lookat, openvdb::Vec3d(1, 2, 3));
    EXPECT_EQ(s.camera.up, openvdb::Vec3d(0, 0, 1));
    EXPECT_EQ(s.camera.fovDegrees, 30.5);
    EXPECT_EQ(s.transfer, "/tf/bone band.txt");
    EXPECT_EQ(r.transferLabel, "bone band.txt");
    EXPECT_EQ(s.tfRange->first, -0.5);
    EXPECT_EQ(s.tfRange->second, 0.75);
    EXPECT_EQ(s.densityScale, 0.3);
    EXPECT_EQ(s.filter, filters::FilterKind::CatmullRom);
    EXPECT_EQ(s.shading, filters::Shading::Phong);
    EXPECT_EQ(*s.mode, render::RenderMode::Iso);
    EXPECT_EQ(*s.isovalue, 0.45);
    EXPECT_EQ(s.step, 0.5);

    const render::RenderSettings f = viewer::frameSettings(r);
    EXPECT_EQ(f.camera.width, 320);
    EXPECT_EQ(f.camera.height, 180);
    EXPECT_EQ(f.camera.fovDegrees, 30.5);
}

TEST(ViewerParams, BadParametersAreRefusedByName) {
    const std::pair<Query, std::string> cases[] = {
        {{{"nosuch", "1"}}, "nosuch"},
        {{{"res", "64x36"}, {"res", "96x54"}}, "more than once"},
        {{{"grid", "missing"}}, "grid"},
        {{{"res", "abc"}}, "res"},
        {{{"res", "15x100"}}, "res"},
        {{{"res", "4097x100"}}, "res"},
        {{{"res", "100.5x100"}}, "res"},
        {{{"res", "100x100x3"}}, "res"},
        {{{"div", "0"}}, "div"},
        {{{"div", "9"}}, "div"},
        {{{"eye", "1,2,3"}}, "lookat"},
        {{{"eye", "1,2"}, {"lookat", "0,0,0"}}, "eye"},
        {{{"eye", "1,2,nan"}, {"lookat", "0,0,0"}}, "eye"},
        {{{"eye", "1,2,inf"}, {"lookat", "0,0,0"}}, "eye"},
        {{{"eye", "1,2,3x"}, {"lookat", "0,0,0"}}, "eye"},
        {{{"eye", " 1,2,3"}, {"lookat", "0,0,0"}}, "eye"},
        {{{"eye", "1,1,1"}, {"lookat", "1,1,1"}}, "looks at itself"},
        {{{"up", "0,0,0"}}, "up"},
        {{{"fov", "0"}}, "fov"},
        {{{"fov", "180"}}, "fov"},
        {{{"transfer", "/etc/passwd"}}, "transfer"},
        {{{"transfer", "../bone band.txt"}}, "transfer"},
        {{{"tfrange", "1,0"}}, "tfrange"},
        {{{"tfrange", "1"}}, "tfrange"},
        {{{"density", "-1"}}, "density"},
        {{{"density", "1e7"}}, "density"},
        {{{"filter", "nope"}}, "filter"},
        {{{"shading", "flat"}}, "shading"},
        {{{"mode", "xray"}}, "mode"},
        {{{"isovalue", "big"}}, "isovalue"},
        {{{"step", "0.01"}}, "step"},
        {{{"step", "9"}}, "step"},
        {{{"client", ""}}, "client"},
        {{{"client", "a b"}}, "client"},
        {{{"client", std::string(65, 'a')}}, "client"},
    };
    for (const auto& [query, word] : cases) {
        const std::string message = refusal(query);
        EXPECT_NE(message.find(word), std::string::npos)
            << query.begin()->first << "=" << query.begin()->second << ": '" << message << "'";
    }
}

TEST(ViewerParams, ShellQuotingSurvivesTheShell) {
    for (const std::string word :
         {"plain-name_1.vdb", "/a b/c", "it's", "$HOME", "a\"b", "`x`", "-o", "x;rm y", ""}) {
        EXPECT_EQ(throughShell(viewer::shellQuote(word)), word) << word;
    }
    EXPECT_EQ(viewer::shellQuote("/data/v.vdb"), "/data/v.vdb");
}

TEST(ViewerParams, TheCommandHoldsTheCameraAndEveryOptionThatChangesThePicture) {
    const Query q = {{"eye", "0.1,-2.5,300.25"}, {"lookat", "1,2,3"},
                     {"tfrange", "-0.5,0.75"},   {"density", "0.3"},
                     {"filter", "bspline"},      {"mode", "iso"},
                     {"isovalue", "-0.25"},      {"step", "0.5"},
                     {"shading", "none"},        {"div", "4"}};
    const viewer::ViewRequest r = viewer::parseViewRequest(q, session());
    const render::Camera camera = render::resolveCamera(
        r.settings.camera, openvdb::BBoxd(openvdb::Vec3d(-10), openvdb::Vec3d(10)));
    const std::string c = viewer::renderCommand(r, session(), camera, "/out dir/view_0001.exr");
    EXPECT_EQ(
        c.rfind("vdbmarch render /data/volume.vdb --grid density -o '/out dir/view_0001.exr' ", 0),
        0u)
        << c;
    // The full size, not the preview's: a saved view is always the full image.
    EXPECT_NE(c.find(camera.asOptions()), std::string::npos) << c;
    EXPECT_NE(c.find("--res 960x540"), std::string::npos) << c;
    for (const char* part : {" --transfer density", " --tf-range -0.5,0.75", " --density-scale 0.3",
                             " --filter bspline", " --mode iso", " --isovalue -0.25", " --step 0.5",
                             " --shading none"}) {
        EXPECT_NE(c.find(part), std::string::npos) << part << " in " << c;
    }
    EXPECT_EQ(c.find("--device "), std::string::npos) << c;
}

TEST(ViewerParams, SaveNamesSkipEveryExistingFile) {
    test::TempDir dir;
    EXPECT_EQ(viewer::nextSaveStem(dir.path()), dir.file("view_0001"));
    std::ofstream(dir.file("view_0001.png")) << "x";
    std::ofstream(dir.file("view_0002.exr")) << "x";
    EXPECT_EQ(viewer::nextSaveStem(dir.path()), dir.file("view_0003"));
}

TEST(ViewerParams, LoopbackAndTokens) {
    for (const char* a : {"127.0.0.1", "127.1.2.3", "localhost", "::1", "[::1]"})
        EXPECT_TRUE(viewer::isLoopback(a)) << a;
    for (const char* a : {"0.0.0.0", "192.168.1.2", "::", "example.com", "127.0.0.1.evil",
                          "128.0.0.1", "127.0.0.256", ""})
        EXPECT_FALSE(viewer::isLoopback(a)) << a;
    EXPECT_TRUE(viewer::tokensEqual("s3cret", "s3cret"));
    EXPECT_FALSE(viewer::tokensEqual("s3cret", "s3cre"));
    EXPECT_FALSE(viewer::tokensEqual("s3cre", "s3cret"));
    EXPECT_FALSE(viewer::tokensEqual("", "s3cret"));
    EXPECT_FALSE(viewer::tokensEqual("s3creT", "s3cret"));
}
