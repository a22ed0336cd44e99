// The scene, transfer-function, camera and device options that render, tune and bench share
// (cli/scene_options.h): each command lists every one with the same words, and a bad value gets
// the same message and exit code 2 from each. Needs no device: help and bad input stop first.
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

using namespace vdbmarch;

namespace {

constexpr int kOk = 0;
constexpr int kUsage = 2;

const char* const kCommands[] = {"render", "tune", "bench"};

// The command with what it needs to stop at its options: render writes nowhere near the
// working folder.
std::string commandLine(const std::string& command, const test::TempDir& dir) {
    return command == "render" ? command + " -o '" + dir.file("out.exr") + "'" : command;
}

// The help entry of an option with its words joined by single spaces (each command's help
// wraps at its own column).
std::string helpWords(const std::string& help, const std::string& option) {
    std::istringstream in(help);
    std::string line, entry;
    bool inside = false;
    while (std::getline(in, line)) {
        if (line.rfind("  -", 0) == 0) {
            if (inside)
                break;
            std::istringstream words(line);
            // "--res arg", or "-t [ --transfer ] arg" for an option with a short name.
            std::string name;
            words >> name;
            if (name.rfind("--", 0) != 0) {
                std::string bracket;
                words >> bracket >> name;
            }
            inside = name == option;
        }
        if (inside)
            entry += line + " ";
    }
    std::istringstream words(entry);
    std::string word, joined;
    while (words >> word)
        joined += (joined.empty() ? "" : " ") + word;
    return joined;
}

TEST(CliSceneOptions, RenderTuneAndBenchDescribeEachSharedOptionTheSame) {
    std::vector<std::string> helps;
    for (const char* command : kCommands) {
        const test::CommandResult r = test::runVdbmarch(std::string(command) + " --help");
        ASSERT_EQ(r.exitCode, kOk) << r.output;
        helps.push_back(r.output);
    }
    // --res and --cutoff differ only in their defaults (bench renders small images to the
    // end of every ray), --device-memory in what the command does with the budget, --scene in
    // its default (bench compares the filters on the Marschner-Lobb function).
    const auto withoutDefault = [](std::string entry) {
        const std::size_t open = entry.find(" (="), close = entry.find(')', open);
        if (open != std::string::npos && close != std::string::npos)
            entry.erase(open, close + 1 - open);
        return entry;
    };
    const std::string scene = withoutDefault(helpWords(helps[0], "--scene"));
    ASSERT_FALSE(scene.empty());
    for (std::size_t i = 1; i < helps.size(); ++i)
        EXPECT_EQ(withoutDefault(helpWords(helps[i], "--scene")), scene) << kCommands[i];
    EXPECT_NE(helps[0].find("--scene arg (=cloud)"), std::string::npos);
    for (const char* option : {"--grid", "--ml-size", "--transfer", "--tf-range", "--density-scale",
                               "--camera", "--translate", "--rotate", "--lookat", "--up", "--fov",
                               "--frame", "--near", "--far", "--device"}) {
        const std::string entry = helpWords(helps[0], option);
        ASSERT_FALSE(entry.empty()) << option << " is not in render --help";
        for (std::size_t i = 1; i < helps.size(); ++i)
            EXPECT_EQ(helpWords(helps[i], option), entry) << kCommands[i] << " " << option;
    }
    for (std::size_t i = 0; i < helps.size(); ++i) {
        for (const char* option : {"--res", "--cutoff", "--device-memory"})
            EXPECT_FALSE(helpWords(helps[i], option).empty()) << kCommands[i] << " " << option;
    }
    EXPECT_NE(
        helpWords(helps[0], "--scene").find("cloud, sphere, marschner-lobb, sparse, levelset"),
        std::string::npos)
        << helpWords(helps[0], "--scene");
}

TEST(CliSceneOptions, EachCommandRefusesAnUnknownSceneNamingTheSameScenes) {
    test::TempDir dir;
    for (const char* command : kCommands) {
        const test::CommandResult r =
            test::runVdbmarch(commandLine(command, dir) + " --scene no-such-scene --res 8x8 -q");
        EXPECT_EQ(r.exitCode, kUsage) << command << ": " << r.output;
        EXPECT_NE(r.output.find("unknown --scene 'no-such-scene' (accepted: cloud, sphere, "
                                "marschner-lobb, sparse, levelset)"),
                  std::string::npos)
            << command << ": " << r.output;
    }
}

TEST(CliSceneOptions, EachCommandRefusesABadCameraAndMarschnerLobbSize) {
    test::TempDir dir;
    for (const char* command : kCommands) {
        const std::string c = commandLine(command, dir);
        const test::CommandResult camera = test::runVdbmarch(c + " --camera fisheye --res 8x8 -q");
        EXPECT_EQ(camera.exitCode, kUsage) << c << ": " << camera.output;
        EXPECT_NE(camera.output.find("--camera 'fisheye' is not known (accepted: persp, "
                                     "perspective, ortho, orthographic)"),
                  std::string::npos)
            << c << ": " << camera.output;
        const test::CommandResult size =
            test::runVdbmarch(c + " --scene marschner-lobb --ml-size 1 --res 8x8 -q");
        EXPECT_EQ(size.exitCode, kUsage) << c << ": " << size.output;
        EXPECT_NE(size.output.find("--ml-size 1 must lie in 2..1024"), std::string::npos)
            << c << ": " << size.output;
    }
}

}  // namespace
