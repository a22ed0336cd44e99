// What a bug report needs: `vdbmarch --version` and `vdbmarch version` name the version, the
// git commit (embedded at configure time by cmake/VdbmarchVersion.cmake, "unknown" outside a
// checkout) and the OpenVDB, OpenEXR and OpenCL platform versions, also on a machine without
// an OpenCL platform. And the top-level usage: no command is a usage error (exit 2), and the
// command list lines up without tabs.
#include "tests/support/test_support.h"

#include <OpenEXR/OpenEXRConfig.h>
#include <gtest/gtest.h>
#include <openvdb/version.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace vdbmarch;

namespace {

constexpr int kOk = 0;
constexpr int kUsage = 2;

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
    return s;
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
        out.push_back(line);
    return out;
}

// The value after "LABEL " at the start of a line of the version report ("" if none).
std::string field(const std::string& report, const std::string& label) {
    for (const std::string& line : lines(report)) {
        if (line.rfind(label + " ", 0) == 0)
            return trimmed(line.substr(line.find_first_not_of(' ', label.size())));
    }
    return "";
}

bool haveTool(const char* tool) {
    return test::runShell(std::string("command -v ") + tool + " >/dev/null").exitCode == 0;
}

// What cmake/VdbmarchVersion.cmake finds for a folder, run as a script.
std::string commitOf(const std::string& dir) {
    return trimmed(test::runShell("cmake -DMC_COMMIT_OF='" + dir +
                                  "' -P '" MC_SOURCE_DIR "/cmake/VdbmarchVersion.cmake'")
                       .output);
}

TEST(CliVersion, ReportsVersionCommitAndLibraries) {
    const test::CommandResult flag = test::runVdbmarch("--version");
    ASSERT_EQ(flag.exitCode, kOk) << flag.output;
    const test::CommandResult command = test::runVdbmarch("version");
    ASSERT_EQ(command.exitCode, kOk) << command.output;
    EXPECT_EQ(flag.output, command.output);

    const std::string& report = flag.output;
    const std::string self = field(report, "vdbmarch");
    // The project's version (CMakeLists.txt: project(vdbmarch VERSION ...)), then the commit.
    std::ifstream top(MC_SOURCE_DIR "/CMakeLists.txt");
    std::stringstream cmake;
    cmake << top.rdbuf();
    const std::string text = cmake.str();
    const std::size_t at = text.find("project(vdbmarch VERSION ");
    ASSERT_NE(at, std::string::npos);
    const std::string version = text.substr(at + 25, text.find(' ', at + 25) - (at + 25));
    EXPECT_EQ(self.rfind(version + " (commit ", 0), 0u) << report;
    const std::size_t open = self.find("(commit ");
    ASSERT_NE(open, std::string::npos) << report;
    const std::string commit = self.substr(open + 8, self.find(')', open) - open - 8);
    if (commit == "unknown") {
        // Only when the source tree is not a git checkout of its own.
        EXPECT_EQ(commitOf(MC_SOURCE_DIR), "unknown") << report;
    } else {
        EXPECT_EQ(commit.size(), 40u) << commit;
        EXPECT_EQ(commit.find_first_not_of("0123456789abcdef"), std::string::npos) << commit;
        if (haveTool("git")) {
            // A commit of this repository (HEAD may have moved on since the build).
            const test::CommandResult known =
                test::runShell("git -C '" MC_SOURCE_DIR "' cat-file -e " + commit + "^{commit}");
            EXPECT_EQ(known.exitCode, 0) << commit << " is not a commit here: " << known.output;
        }
    }

    EXPECT_EQ(field(report, "OpenVDB").rfind(OPENVDB_LIBRARY_VERSION_STRING, 0), 0u) << report;
    EXPECT_EQ(field(report, "OpenEXR"), OPENEXR_VERSION_STRING) << report;
    EXPECT_FALSE(field(report, "build").empty()) << report;
    // One line per platform: "name: version", and the version is OpenCL's own.
    const std::string opencl = field(report, "OpenCL");
    ASSERT_FALSE(opencl.empty()) << report;
    MC_REQUIRE_OPENCL();
    const std::string& platform = test::openclContext()->info().platform;
    EXPECT_NE(report.find(platform + ": OpenCL "), std::string::npos) << platform << " in\n"
                                                                      << report;
}

TEST(CliVersion, AMachineWithoutAnOpenClPlatformSaysSo) {
    // The ICD loader reads the platforms from this folder: an empty one has none.
    test::TempDir noVendors;
    const test::CommandResult r =
        test::runVdbmarch("--version", "OCL_ICD_VENDORS='" + noVendors.path() + "'");
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    EXPECT_EQ(field(r.output, "OpenCL"), "no OpenCL platform") << r.output;
    EXPECT_NE(field(r.output, "vdbmarch"), "") << r.output;
    // And the same loader setting takes the device away from a render: the test means it.
    const test::CommandResult render =
        test::runVdbmarch("render --scene sphere --res 8x8 -q -o '" + noVendors.file("x.exr") + "'",
                          "OCL_ICD_VENDORS='" + noVendors.path() + "'");
    EXPECT_EQ(render.exitCode, 3) << render.output;
}

TEST(CliVersion, HelpAndStrayArgumentsFollowTheCommandStyle) {
    const test::CommandResult help = test::runVdbmarch("version --help");
    EXPECT_EQ(help.exitCode, kOk) << help.output;
    EXPECT_NE(help.output.find("commit"), std::string::npos) << help.output;
    const test::CommandResult stray = test::runVdbmarch("version please");
    EXPECT_EQ(stray.exitCode, kUsage) << stray.output;
    EXPECT_NE(stray.output.find("vdbmarch version: error: "), std::string::npos) << stray.output;
    EXPECT_EQ(test::runVdbmarch("version --verbose").exitCode, kUsage);
}

TEST(CliVersion, TheCommitIsUnknownOutsideTheSourceTreesOwnCheckout) {
    if (!haveTool("cmake") || !haveTool("git"))
        FAIL() << "needs cmake and git (scripts/setup.sh installs them)";
    test::TempDir plain;
    EXPECT_EQ(commitOf(plain.path()), "unknown");
    // A checkout of its own gives its HEAD; a folder inside a checkout is not one.
    test::TempDir repo;
    const std::string git = "git -C '" + repo.path() + "' ";
    ASSERT_EQ(
        test::runShell(git + "init -q && " + git +
                       "-c user.name=test -c user.email=test@example.org commit -q --allow-empty "
                       "-m first")
            .exitCode,
        0);
    const std::string head = trimmed(test::runShell(git + "rev-parse HEAD").output);
    ASSERT_EQ(head.size(), 40u) << head;
    EXPECT_EQ(commitOf(repo.path()), head);
    ASSERT_EQ(test::runShell("mkdir '" + repo.file("sub") + "'").exitCode, 0);
    EXPECT_EQ(commitOf(repo.file("sub")), "unknown");
}

TEST(CliUsage, NoCommandIsAUsageError) {
    const test::CommandResult none = test::runVdbmarch("");
    EXPECT_EQ(none.exitCode, kUsage) << none.output;
    EXPECT_NE(none.output.find("usage: vdbmarch <command>"), std::string::npos) << none.output;
    const test::CommandResult unknown = test::runVdbmarch("rendre");
    EXPECT_EQ(unknown.exitCode, kUsage) << unknown.output;
    EXPECT_NE(unknown.output.find("unknown command 'rendre'"), std::string::npos);
    // Asked for, the usage is no error.
    for (const char* ask : {"--help", "-h", "help"}) {
        const test::CommandResult r = test::runVdbmarch(ask);
        EXPECT_EQ(r.exitCode, kOk) << ask << ": " << r.output;
        EXPECT_NE(r.output.find("usage: vdbmarch <command>"), std::string::npos) << ask;
    }
}

TEST(CliUsage, TheCommandListLinesUpWithoutTabs) {
    const test::CommandResult r = test::runVdbmarch("--help");
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    EXPECT_EQ(r.output.find('\t'), std::string::npos) << r.output;
    const std::vector<std::string> all = lines(r.output);
    std::size_t i = 0;
    while (i < all.size() && all[i] != "commands:")
        ++i;
    ASSERT_LT(i, all.size()) << r.output;
    std::vector<std::string> names;
    std::size_t column = std::string::npos;
    for (++i; i < all.size() && !all[i].empty(); ++i) {
        const std::string& line = all[i];
        ASSERT_EQ(line.rfind("  ", 0), 0u) << line;
        const std::size_t nameEnd = line.find(' ', 2);
        ASSERT_NE(nameEnd, std::string::npos) << line;
        const std::size_t summary = line.find_first_not_of(' ', nameEnd);
        ASSERT_NE(summary, std::string::npos) << line;
        EXPECT_GE(summary - nameEnd, 2u) << line;
        if (column == std::string::npos)
            column = summary;
        EXPECT_EQ(summary, column) << "summary out of line: '" << line << "'\n" << r.output;
        names.push_back(line.substr(2, nameEnd - 2));
    }
    for (const char* expected : {"render", "info", "tune", "bench", "version"}) {
        EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end())
            << expected << " is not listed:\n"
            << r.output;
    }
    // Every listed command exists.
    for (const std::string& name : names)
        EXPECT_EQ(test::runVdbmarch(name + " --help").exitCode, kOk) << name;
}

}  // namespace
