// `mpirun -n N vdbmarch render ...` against the same command in one process, the independent
// reference: 1, 2, 3, 4 and 7 ranks (oversubscribed on one machine), dvr, mip and iso, several
// filters, perspective and orthographic views from seeded random directions (the seed is
// printed; MC_MPI_TEST_SEED repeats one), the eye inside the volume, a rank with no bricks,
// host budgets below the file's size, and ranks that fail. Without MPI in the build, or
// without mpirun, every test fails: it is never a skip.
//
// Tolerances (docs/ARCHITECTURE.md, "Sort-last rendering"): mip and iso bit for bit, colour,
// alpha and depth; dvr colour and alpha within 1e-5 of one process with --cutoff 0 (the float
// rounding of compositing, measured up to 1.2e-6), within the cutoff plus that with a cutoff. The
// dvr depth is not compared: a rank takes it at its own optical depth (distributed/composite.h).
#include "io/image.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {

#ifndef MC_MPIEXEC
#define MC_MPIEXEC ""
#endif

#define MC_REQUIRE_MPI()                                                                    \
    do {                                                                                    \
        if (!MC_TEST_HAVE_MPI)                                                              \
            FAIL() << "vdbmarch was built without MPI (MC_MPI off; Debian: libopenmpi-dev " \
                      "openmpi-bin)";                                                       \
        if (std::string(MC_MPIEXEC).empty() || !fs::exists(MC_MPIEXEC))                     \
            FAIL() << "mpirun not found ('" << MC_MPIEXEC << "')";                          \
    } while (0)

const char* kEnv =
    "VDBMARCH_TUNED_PATHS= OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
    "OMPI_MCA_rmaps_base_oversubscribe=1";

// `mpirun -n ranks vdbmarch render args`, ended after five minutes whatever happens (a cold kernel
// cache on a loaded machine takes minutes).
test::CommandResult mpiRender(int ranks, const std::string& args) {
    return test::runShell(std::string(kEnv) + " timeout 300 \"" + MC_MPIEXEC +
                          "\" --oversubscribe -n " + std::to_string(ranks) + " \"" +
                          MC_VDBMARCH_EXE + "\" render " + args);
}

test::CommandResult oneRender(const std::string& args) {
    return test::runVdbmarch("render " + args);
}

unsigned testSeed() {
    if (const char* s = std::getenv("MC_MPI_TEST_SEED"))
        return static_cast<unsigned>(std::strtoul(s, nullptr, 10));
    return std::random_device{}();
}

struct Difference {
    double rgba = 0.0;             ///< largest channel difference
    std::size_t depthUnequal = 0;  ///< pixels whose depth differs in any bit
    std::size_t rgbaUnequal = 0;   ///< channels that differ in any bit
};

bool sameBits(float a, float b) {
    std::uint32_t x = 0;
    std::uint32_t y = 0;
    static_assert(sizeof x == sizeof a, "a float is 32 bits");
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    return x == y;
}

Difference difference(const io::Image& a, const io::Image& b) {
    Difference d;
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.rgba.size() != b.rgba.size() || a.depth.size() != b.depth.size()) {
        d.rgba = INFINITY;
        d.depthUnequal = d.rgbaUnequal = 1;
        return d;
    }
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        const double e = std::abs(static_cast<double>(a.rgba[i]) - b.rgba[i]);
        d.rgba = std::max(d.rgba, std::isnan(e) ? INFINITY : e);
        d.rgbaUnequal += !sameBits(a.rgba[i], b.rgba[i]);
    }
    for (std::size_t i = 0; i < a.depth.size(); ++i)
        d.depthUnequal += !sameBits(a.depth[i], b.depth[i]);
    return d;
}

// Renders `args` in one process and on `ranks` ranks, and checks the mode's tolerance.
void expectSameImage(int ranks, const std::string& args, const std::string& what) {
    test::TempDir dir;
    const std::string one = dir.file("one.exr"), many = dir.file("many.exr");
    const test::CommandResult r1 = oneRender(args + " -q -o " + one);
    MC_ASSERT_RAN_ON_DEVICE(r1);
    ASSERT_EQ(r1.exitCode, 0) << r1.output;
    const test::CommandResult rn = mpiRender(ranks, args + " -q -o " + many);
    MC_ASSERT_RAN_ON_DEVICE(rn);
    ASSERT_EQ(rn.exitCode, 0) << what << " on " << ranks << " ranks: " << rn.output;
    const io::Image a = io::readExr(one), b = io::readExr(many);
    const Difference d = difference(a, b);
    const bool dvr = args.find("--mode mip") == std::string::npos &&
                     args.find("--mode iso") == std::string::npos;
    if (!dvr) {
        EXPECT_EQ(d.rgbaUnequal, 0u)
            << what << " on " << ranks << " ranks: largest difference " << d.rgba;
        EXPECT_EQ(d.depthUnequal, 0u) << what << " on " << ranks << " ranks";
    } else {
        const double cutoff = args.find("--cutoff 0 ") != std::string::npos ? 0.0 : 1e-3;
        EXPECT_LE(d.rgba, cutoff + 1e-5) << what << " on " << ranks << " ranks";
    }
    std::printf("%s, %d ranks: largest difference %.3g, %zu channels and %zu depths not equal\n",
                what.c_str(), ranks, d.rgba, d.rgbaUnequal, d.depthUnequal);
}

std::string randomView(std::mt19937& rng, bool ortho) {
    std::uniform_real_distribution<double> angle(-180.0, 180.0);
    std::ostringstream s;
    s.precision(6);
    s << "--rotate " << angle(rng) << "," << angle(rng) << "," << angle(rng)
      << (ortho ? " --camera ortho" : "");
    return s.str();
}

nlohmann::json readJson(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

}  // namespace

TEST(Mpi, OneToSevenRanksGiveTheImageOfOneProcess) {
    MC_REQUIRE_MPI();
    const unsigned seed = testSeed();
    std::printf("seed %u (MC_MPI_TEST_SEED=%u repeats it)\n", seed, seed);
    std::mt19937 rng(seed);
    const char* filters[] = {"trilinear", "catmull-rom", "gradient", "bspline"};
    int i = 0;
    for (int ranks : {1, 2, 3, 4, 7}) {
        for (const char* mode : {"dvr", "mip", "iso"}) {
            const bool ortho = (i % 2) == 1;
            const std::string view = randomView(rng, ortho);
            const std::string args = std::string("--scene cloud --res 96x72 --brick 32 --mode ") +
                                     mode + " --filter " + filters[i % 4] + " --cutoff 0 " + view;
            SCOPED_TRACE(args);
            expectSameImage(ranks, args, args);
            ++i;
        }
    }
}

TEST(Mpi, DvrWithACutoffIsWithinTheCutoff) {
    MC_REQUIRE_MPI();
    expectSameImage(4, "--scene cloud --res 96x72 --brick 32 --density-scale 0.5 --rotate 20,30,0",
                    "dvr, default cutoff");
}

TEST(Mpi, EyeInsideTheVolumeAndBetweenDomains) {
    MC_REQUIRE_MPI();
    // The cloud spans index (and world) 0..127; the k-d cuts of 2 and 4 ranks lie at 64 (bricks
    // of 32 from 0), so an eye at 64 is on a face shared by domains.
    for (const char* mode : {"dvr", "mip", "iso"}) {
        for (const char* eye : {"60,70,50", "64,64,64"}) {
            const std::string args =
                std::string("--scene cloud --res 96x72 --brick 32 --cutoff 0 --fov 90 --mode ") +
                mode + " --translate " + eye + " --lookat 10,20,120";
            SCOPED_TRACE(args);
            expectSameImage(4, args, std::string(mode) + ", eye at " + eye);
        }
    }
}

TEST(Mpi, RanksWithoutBricksAndOneRankWithEverything) {
    MC_REQUIRE_MPI();
    // The fog sphere of radius 48 in one brick of 128: two of three ranks own nothing.
    expectSameImage(3, "--scene sphere --res 64x48 --brick 128 --cutoff 0 ", "one brick");
    test::TempDir dir;
    const test::CommandResult r =
        mpiRender(3, "--scene sphere --res 64x48 --brick 128 -q -o " + dir.file("a.exr") +
                         " --stats-json " + dir.file("s.json"));
    MC_ASSERT_RAN_ON_DEVICE(r);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json j = readJson(dir.file("s.json"));
    ASSERT_EQ(j.at("ranks").size(), 3u);
    int empty = 0;
    for (const auto& rank : j.at("ranks"))
        empty += rank.at("domain_bricks").get<int>() == 0;
    EXPECT_EQ(empty, 2) << j.dump(2);
    EXPECT_GE(j.at("mpi").at("load_imbalance_bricks").get<double>(), 2.9);
}

TEST(Mpi, RealFileWithAHostBudgetBelowItsSizeOnEveryRank) {
    MC_REQUIRE_MPI();
    MC_REQUIRE_REAL_FILE(ct, "ct_head_invesalius_cranium.vdb");
    const std::uintmax_t fileBytes = fs::file_size(ct);
    const std::uint64_t budget = 8u << 20;
    ASSERT_LT(budget, fileBytes);
    const std::string view = "\"" + ct +
                             "\" --transfer ct --tf-range 0,1 --res 96x96 --brick 32 --cutoff 0 " +
                             "--translate 0,-420,0 --lookat 0,0,0 --up 0,0,1";
    // One process without a budget is the reference; each rank renders within 8 MiB.
    expectSameImage(4, view + " --host-memory 8M", "CT head, 8 MiB a rank");
    test::TempDir dir;
    const test::CommandResult r =
        mpiRender(4, view + " --host-memory 8M -q -o " + dir.file("a.exr") + " --stats-json " +
                         dir.file("s.json"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const nlohmann::json j = readJson(dir.file("s.json"));
    ASSERT_EQ(j.at("ranks").size(), 4u);
    for (const auto& rank : j.at("ranks")) {
        EXPECT_LE(rank.at("peak_host_bytes").get<std::uint64_t>(), budget) << rank.dump(2);
        EXPECT_GT(rank.at("bricks_extracted").get<std::uint64_t>(), 0u);
    }
}

TEST(Mpi, PresetRangeOfADelayedFileReadInPartsMatchesOneProcess) {
    MC_REQUIRE_MPI();
    MC_REQUIRE_REAL_FILE(mri, "mri_head_unc_brainsmall.vdb");
    // No --tf-range: the density preset spans the grid's value range, which the ranks read in
    // parts under a budget below the file's size (1 MiB, the file 1.1 MB) and combine.
    expectSameImage(3, "\"" + mri + "\" --res 64x64 --brick 32 --cutoff 0 --host-memory 1M",
                    "MRI head, preset range read in parts");
}

TEST(Mpi, TurntableFramesMatchOneProcess) {
    MC_REQUIRE_MPI();
    test::TempDir dir;
    const std::string args =
        "--scene cloud --res 64x48 --brick 32 --mode mip --frames 2 --orbit 90";
    const test::CommandResult r1 = oneRender(args + " -q -o " + dir.file("one.exr"));
    ASSERT_EQ(r1.exitCode, 0) << r1.output;
    const test::CommandResult rn = mpiRender(3, args + " -q -o " + dir.file("many.exr"));
    ASSERT_EQ(rn.exitCode, 0) << rn.output;
    for (const char* n : {"_0000", "_0001"}) {
        const Difference d = difference(io::readExr(dir.file(std::string("one") + n + ".exr")),
                                        io::readExr(dir.file(std::string("many") + n + ".exr")));
        EXPECT_EQ(d.rgbaUnequal + d.depthUnequal, 0u) << n;
    }
}

TEST(Mpi, AFailingRankEndsEveryRankWithTheMessageOfOneProcess) {
    MC_REQUIRE_MPI();
    test::TempDir dir;
    const std::string out = dir.file("a.exr");
    const std::string missing = dir.file("missing.vdb");
    const test::CommandResult single = oneRender("\"" + missing + "\" -q -o " + out);
    ASSERT_EQ(single.exitCode, 2) << single.output;
    // Rank 1 of 3 opens a file that is not there (its own command line: an MPMD launch).
    const std::string good = "--scene cloud --res 64x48 -q -o " + out;
    const auto start = std::chrono::steady_clock::now();
    const test::CommandResult r = test::runShell(
        std::string(kEnv) + " timeout 300 \"" + MC_MPIEXEC + "\" --oversubscribe -n 1 \"" +
        MC_VDBMARCH_EXE + "\" render " + good + " : -n 1 \"" + MC_VDBMARCH_EXE + "\" render \"" +
        missing + "\" -q -o " + out + " : -n 1 \"" + MC_VDBMARCH_EXE + "\" render " + good);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_LT(seconds, 60.0);
    // The message of one process, once (rank 0 prints it), naming the rank.
    const std::string message = single.output.substr(0, single.output.find('\n'));
    const std::string text = message.substr(message.find("error: ") + 7);
    EXPECT_NE(r.output.find(text), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("(rank 1 of 3)"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find(text), r.output.rfind(text)) << "printed more than once:\n" << r.output;
    EXPECT_FALSE(fs::exists(out));
}

TEST(Mpi, ABudgetTooSmallOnOneRankEndsEveryRankAndWritesNothing) {
    MC_REQUIRE_MPI();
    MC_REQUIRE_REAL_FILE(mri, "mri_head_unc_brainsmall.vdb");
    test::TempDir dir;
    const std::string out = dir.file("a.exr");
    fs::copy_file(MC_SOURCE_DIR "/docs/images/cloud.png", dir.file("keep.png"));
    const std::string common = "\"" + mri + "\" --res 64x48 -q -o " + out;
    const test::CommandResult single = oneRender(common + " --host-memory 1K");
    ASSERT_EQ(single.exitCode, 2) << single.output;
    const test::CommandResult r = test::runShell(
        std::string(kEnv) + " timeout 300 \"" + MC_MPIEXEC + "\" --oversubscribe -n 2 \"" +
        MC_VDBMARCH_EXE + "\" render " + common + " : -n 1 \"" + MC_VDBMARCH_EXE + "\" render " +
        common + " --host-memory 1K");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--host-memory"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("(rank 2 of 3)"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::exists(dir.file("keep.png")));
}

TEST(Mpi, StatisticsPerRankAndTotals) {
    MC_REQUIRE_MPI();
    test::TempDir dir;
    const test::CommandResult r =
        mpiRender(2, "--scene cloud --res 64x48 --brick 32 -o " + dir.file("a.exr") +
                         " --stats --stats-json " + dir.file("s.json"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("load imbalance"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("rank 1 "), std::string::npos) << r.output;
    const nlohmann::json j = readJson(dir.file("s.json"));
    const auto& ranks = j.at("ranks");
    ASSERT_EQ(ranks.size(), 2u);
    EXPECT_EQ(
        j.at("samples").get<std::uint64_t>(),
        ranks[0].at("samples").get<std::uint64_t>() + ranks[1].at("samples").get<std::uint64_t>());
    EXPECT_EQ(j.at("mpi").at("ranks").get<int>(), 2);
    EXPECT_EQ(ranks[1].at("composite_bytes_sent").get<std::uint64_t>(), 64u * 48u * 32u);
    EXPECT_GE(j.at("mpi").at("load_imbalance").get<double>(), 1.0);
}
