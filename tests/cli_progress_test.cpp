// The progress bar: drawn on a terminal (here a pseudo-terminal from util-linux `script`),
// never when stderr is a pipe or with --quiet.
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace vdbmarch;

namespace {
// Runs vdbmarch with its output on a pseudo-terminal; returns what the terminal showed.
std::string onTerminal(const std::string& args) {
    const std::string inner = std::string("'") + MC_VDBMARCH_EXE + "' " + args;
    const std::string cmd = "script -qec \"" + inner + "\" /dev/null 2>&1";
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe)
        return "";
    std::string out;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0)
        out.append(buf.data(), n);
    ::pclose(pipe);
    return out;
}
}  // namespace

TEST(CliProgress, ABarOnATerminalNoneOnAPipeOrWhenQuiet) {
    if (std::system("command -v script > /dev/null 2>&1") != 0)
        FAIL() << "util-linux 'script' is not installed (scripts/setup.sh installs util-linux)";
    test::TempDir dir;
    const std::string args = "render --res 64x48 -o '" + dir.file("a.exr") + "'";
    const std::string shown = onTerminal(args);
    EXPECT_NE(shown.find("] layer "), std::string::npos) << shown;
    EXPECT_NE(shown.find("MiB up"), std::string::npos) << shown;
    const std::string quiet = onTerminal(args + " --quiet");
    EXPECT_EQ(quiet.find("layer"), std::string::npos) << quiet;
    const test::CommandResult piped = test::runVdbmarch(args);
    ASSERT_EQ(piped.exitCode, 0) << piped.output;
    EXPECT_EQ(piped.output.find("layer"), std::string::npos) << piped.output;
}
