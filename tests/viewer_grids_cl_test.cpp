// `vdbmarch view` of a file with several float grids: the page's grid list, each grid's own
// default view and range, frames of the chosen grid, and a saved view whose command names the
// grid and reproduces the EXR byte for byte. Talks HTTP to a `vdbmarch view` process.
#include "io/image.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

using namespace vdbmarch;
using json = nlohmann::json;

namespace {

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// A `vdbmarch view` in the background, stopped with SIGTERM when the object dies.
class ViewProcess {
  public:
    ViewProcess(const test::TempDir& dir, const std::string& args) {
        const std::string out = dir.file("view.out");
        const test::CommandResult r =
            test::runShell(std::string("VDBMARCH_TUNED_PATHS= \"") + MC_VDBMARCH_EXE + "\" view " +
                           args + " > " + out + " 2>&1 & echo $!");
        mPid = std::stoi(r.output);
        for (int i = 0; i < 1200 && mPort == 0; ++i) {
            const std::string text = readFile(out);
            const std::size_t at = text.find("http://127.0.0.1:");
            if (at != std::string::npos && text.find('/', at + 17) != std::string::npos)
                mPort = std::stoi(text.substr(at + 17));
            else
                std::this_thread::sleep_for(std::chrono::milliseconds(100));
            mOutput = text;
        }
    }
    ~ViewProcess() {
        ::kill(mPid, SIGTERM);
        for (int i = 0; i < 300 && ::kill(mPid, 0) == 0; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    int port() const { return mPort; }
    const std::string& output() const { return mOutput; }

  private:
    int mPid = 0;
    int mPort = 0;
    std::string mOutput;
};

}  // namespace

TEST(ViewerGrids, EachGridOfTheFileHasItsViewAndItsCommand) {
    test::TempDir dir;
    openvdb::initialize();
    // Two float grids of different sizes and places, and one of another type the viewer skips.
    openvdb::FloatGrid::Ptr sphere = samples::makeFogSphere(20.0, 1.0);
    sphere->setName("sphere");
    openvdb::FloatGrid::Ptr cloud = samples::makeNoiseCloud(48, 3);
    cloud->setName("cloud");
    cloud->setTransform(openvdb::math::Transform::createLinearTransform(0.5));
    openvdb::Vec3SGrid::Ptr velocity = test::makeGrid<openvdb::Vec3SGrid>();
    velocity->setName("velocity");
    const std::string file = dir.file("two grids.vdb");
    openvdb::io::File(file).write({velocity, sphere, cloud});
    const std::string saveDir = dir.file("saved");
    std::filesystem::create_directory(saveDir);

    ViewProcess view(dir, "'" + file + "' --port 0 --save-dir " + saveDir);
    ASSERT_NE(view.port(), 0) << view.output();
    httplib::Client client("127.0.0.1", view.port());
    client.set_read_timeout(120, 0);

    auto info = [&](const std::string& query) {
        auto r = client.Get("/info" + query);
        EXPECT_TRUE(r);
        EXPECT_EQ(r->status, 200) << r->body;
        return json::parse(r->body);
    };
    const json first = info("");
    EXPECT_EQ(first["grids"], json::array({"sphere", "cloud"}));
    EXPECT_EQ(first["grid"], "sphere");
    const json other = info("?grid=cloud");
    EXPECT_EQ(other["grid"], "cloud");
    // Each grid's own bounds (the cloud's voxels are half as large) and default camera.
    EXPECT_NE(first["bounds"], other["bounds"]);
    EXPECT_NE(first["camera"]["eye"], other["camera"]["eye"]);
    auto bad = client.Get("/info?grid=velocity");
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->status, 400);
    EXPECT_NE(bad->body.find("velocity"), std::string::npos) << bad->body;

    auto frame = [&](const std::string& grid) {
        auto r = client.Get("/render?res=64x48&grid=" + grid);
        EXPECT_TRUE(r);
        EXPECT_EQ(r->status, 200) << r->body;
        return r->body;
    };
    EXPECT_NE(frame("sphere"), frame("cloud"));

    auto saved = client.Post("/save?res=64x48&grid=cloud&transfer=heat", "", "text/plain");
    ASSERT_TRUE(saved);
    ASSERT_EQ(saved->status, 200) << saved->body;
    const json s = json::parse(saved->body);
    const std::string command = s["command"];
    EXPECT_NE(command.find("--grid cloud"), std::string::npos) << command;
    // The command as shown, with this build's executable and another output.
    const std::string again = dir.file("again.exr");
    std::string args = command.substr(std::string("vdbmarch ").size());
    const std::string savedExr = s["exr"];
    args.replace(args.find(savedExr), savedExr.size(), again);
    const test::CommandResult r = test::runVdbmarch(args + " --quiet");
    MC_ASSERT_RAN_ON_DEVICE(r);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(readFile(again), readFile(savedExr)) << command;
}
