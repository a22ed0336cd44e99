// `vdbmarch view` refuses what it cannot serve before it listens: a clear message naming the
// option and exit code 2 (bad usage or input), 1 when the port is taken (README "Exit codes").
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <string>

using namespace vdbmarch;

namespace {

constexpr int kUsage = 2;

void expectRefused(const std::string& args, const std::string& message) {
    const test::CommandResult r = test::runVdbmarch("view " + args);
    EXPECT_EQ(r.exitCode, kUsage) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
}

}  // namespace

TEST(CliView, RefusesBadOptionsWithAMessage) {
    const std::string vdb = "\"" + test::realDataFile("mri_head_unc_brainsmall.vdb") + "\"";
    test::TempDir dir;
    const std::string notAFolder = dir.file("file");
    test::runShell("echo x > " + notAFolder);
    expectRefused("", "no input file");
    expectRefused(dir.file("missing.vdb"), "no such file");
    expectRefused(notAFolder, "not a VDB file");
    expectRefused(vdb + " --grid nope", "no float grid 'nope'");
    expectRefused(vdb + " --bind 0.0.0.0", "--token");
    expectRefused(vdb + " --bind 192.168.0.1 --token 'two words'", "--token");
    expectRefused(vdb + " --port 70000", "--port");
    expectRefused(vdb + " --save-dir " + dir.file("missing"), "--save-dir");
    expectRefused(vdb + " --save-dir " + notAFolder, "--save-dir");
    expectRefused(vdb + " --transfer-file " + notAFolder, notAFolder);
    expectRefused(vdb + " --device-memory lots", "--device-memory");
    expectRefused(vdb + " --nosuch", "nosuch");
}

TEST(CliView, APortInUseIsARunTimeFailure) {
    const std::string vdb = "\"" + test::realDataFile("mri_head_unc_brainsmall.vdb") + "\"";
    test::TempDir dir;
    // The first viewer takes a free port; a second one on that port must fail, not share it
    // (or wait: `timeout` ends it with 124 then).
    // In a subshell, so that runShell's 2>&1 applies to all of it.
    const test::CommandResult first = test::runShell(
        std::string("(VDBMARCH_TUNED_PATHS= \"") + MC_VDBMARCH_EXE + "\" view " + vdb +
        " --port 0 > " + dir.file("first.out") +
        " 2>&1 & pid=$!; "
        "for i in $(seq 600); do grep -q http: " +
        dir.file("first.out") +
        " && break; sleep 0.1; done; "
        "port=$(sed -n 's|.*http://127.0.0.1:\\([0-9]*\\)/.*|\\1|p' " +
        dir.file("first.out") + "); VDBMARCH_TUNED_PATHS= timeout 120 \"" + MC_VDBMARCH_EXE +
        "\" view " + vdb + " --port $port; rc=$?; kill $pid; wait $pid; echo first=$?; exit $rc)");
    MC_ASSERT_RAN_ON_DEVICE(first);
    EXPECT_EQ(first.exitCode, 1) << first.output;
    EXPECT_NE(first.output.find("cannot listen"), std::string::npos) << first.output;
    // The first viewer stopped cleanly on SIGTERM.
    EXPECT_NE(first.output.find("first=0"), std::string::npos) << first.output;
}
