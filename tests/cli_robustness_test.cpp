// Corrupt input through the vdbmarch executable: many truncated and bit-flipped copies of small
// real and synthetic .vdb files, wrong grid types and files without grids. Each run must end
// under a timeout (no hang) with exit 0 (a flip OpenVDB cannot notice: a valid render with
// finite pixels) or exit 2 with one short message; never a signal, and a failed render leaves
// the previous output untouched.
#include "io/image.h"
#include "io/vdb_reader.h"
#include "samples/synthetic.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>
#include <sys/wait.h>

using namespace vdbmarch;

namespace {

// Seconds after which a run counts as hung.
constexpr int kTimeoutSeconds = 20;

struct CommandRun {
    int exitCode = -1;
    std::string output;
    double seconds = 0.0;
};

CommandRun runWithTimeout(const std::string& args) {
    const std::string cmd = "timeout -s KILL " + std::to_string(kTimeoutSeconds) + " \"" +
                            MC_VDBMARCH_EXE + "\" " + args + " 2>&1";
    CommandRun r;
    const auto start = std::chrono::steady_clock::now();
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe)
        return r;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) {
        if (r.output.size() < (1u << 20))
            r.output.append(buf.data(), n);
    }
    const int status = ::pclose(pipe);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
}

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}
void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

// Sources: small real files when present, plus synthetic ones written here.
std::vector<std::string> sourceFiles(const test::TempDir& dir) {
    io::initialize();
    std::vector<std::string> out;
    for (const char* name : {"smoke_blender_openusd_000003.vdb"}) {
        const std::string p = test::realDataFile(name);  // a missing file fails the test
        if (!p.empty())
            out.push_back(p);
    }
    openvdb::FloatGrid::Ptr sphere = samples::makeFogSphere(6.0, 1.0);
    sphere->setName("density");
    const std::string plain = dir.file("sphere_plain.vdb");
    openvdb::io::File p(plain);
    p.setCompression(openvdb::io::COMPRESS_NONE);
    p.write({sphere});
    out.push_back(plain);
    // OpenVDB writes fog volumes and level sets without zip; a grid of no class gets it.
    openvdb::FloatGrid::Ptr unclassed = test::copyGrid(*sphere);
    unclassed->setGridClass(openvdb::GRID_UNKNOWN);
    const std::string zipped = dir.file("sphere_zip.vdb");
    openvdb::io::File z(zipped);
    z.setCompression(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
    z.write({unclassed});
    out.push_back(zipped);
    return out;
}

struct Tally {
    int runs = 0, ok = 0, refused = 0;
    double maxSeconds = 0.0;
};

// The outcome rules shared by every variant.
void expectCleanOutcome(const CommandRun& r, bool mayRender, const std::string& what, Tally& t) {
    ++t.runs;
    t.maxSeconds = std::max(t.maxSeconds, r.seconds);
    ASSERT_NE(r.exitCode, 128 + 9) << what << ": killed after " << kTimeoutSeconds << " s (hang)";
    ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 2) << what << ": exit " << r.exitCode << "\n"
                                                    << r.output.substr(0, 2000);
    if (r.exitCode == 2) {
        ++t.refused;
        EXPECT_NE(r.output.find("vdbmarch"), std::string::npos) << what;
        EXPECT_LT(r.output.size(), 600u) << what << ": " << r.output.substr(0, 600);
    } else {
        ++t.ok;
        EXPECT_TRUE(mayRender) << what << ": accepted\n" << r.output;
    }
}

// The brick memory `vdbmarch info` reports ("bricks ... : 5411.3 MiB"), 0 when absent.
double brickMebibytes(const std::string& infoOutput) {
    const std::size_t line = infoOutput.find("bricks ");
    if (line == std::string::npos)
        return 0.0;
    const std::size_t colon = infoOutput.find(": ", line);
    if (colon == std::string::npos)
        return 0.0;
    return std::strtod(infoOutput.c_str() + colon + 2, nullptr);
}

void expectFiniteImage(const std::string& path, const std::string& what) {
    const io::Image img = io::readExr(path);
    for (float v : img.rgba)
        ASSERT_TRUE(std::isfinite(v)) << what;
}

TEST(CliRobustness, TruncatedAndBitFlippedFilesFailCleanlyOrRender) {
    test::TempDir dir;
    const std::vector<std::string> sources = sourceFiles(dir);
    std::mt19937 rng(20240611u);  // fixed: the same variants every run
    Tally info, render;
    const std::string out = dir.file("out.exr");
    const std::string previous = "previous output";
    int variant = 0, hugeButValid = 0;
    for (const std::string& src : sources) {
        const std::string bytes = readBytes(src);
        ASSERT_GT(bytes.size(), 200u) << src;
        struct Variant {
            std::string bytes;
            bool mayBeValid;
            std::string how;
        };
        std::vector<Variant> variants;
        // Truncations: inside the header, the descriptors, and spread over the data.
        for (std::size_t n : {std::size_t{0}, std::size_t{7}, std::size_t{40}, std::size_t{150}}) {
            variants.push_back({bytes.substr(0, n), false, "cut at " + std::to_string(n)});
        }
        for (int i = 1; i <= 8; ++i)
            variants.push_back({bytes.substr(0, bytes.size() * i / 9), false, "cut"});
        variants.push_back({bytes.substr(0, bytes.size() - 1), false, "cut"});
        // Bit flips: a third in the first 512 bytes (header, metadata, descriptors), the rest
        // anywhere.
        for (int i = 0; i < 18; ++i) {
            std::string b = bytes;
            const std::size_t limit = i % 3 == 0 ? std::min<std::size_t>(512, b.size()) : b.size();
            const std::size_t at = std::uniform_int_distribution<std::size_t>(0, limit - 1)(rng);
            b[at] = static_cast<char>(b[at] ^ (1 << (i % 8)));
            variants.push_back({std::move(b), true,
                                "bit " + std::to_string(i % 8) + " of byte " + std::to_string(at)});
        }
        for (const Variant& v : variants) {
            const std::string& b = v.bytes;
            const bool mayBeValid = v.mayBeValid;
            const std::string path = dir.file("v" + std::to_string(variant) + ".vdb");
            writeBytes(path, b);
            const std::string what = src + " variant " + std::to_string(variant) + " (" +
                                     std::to_string(b.size()) + " bytes, " + v.how + ")";
            const CommandRun listed = runWithTimeout("info \"" + path + "\"");
            expectCleanOutcome(listed, mayBeValid, "info " + what, info);
            // A flipped bit can turn a tile active and the small grid into a valid huge one
            // (seen: 8.8e8 active voxels, 5.4 GB of bricks). Rendering that takes as long as
            // rendering any such grid; it is counted, not rendered.
            const double brickMiB = brickMebibytes(listed.output);
            if (brickMiB > 256.0)
                ++hugeButValid;
            // Rendering loads the device: every fourth variant only, keeping the test short.
            if (variant % 4 == 0 && brickMiB <= 256.0) {
                writeBytes(out, previous);
                const CommandRun r = runWithTimeout("render \"" + path + "\" -o \"" + out +
                                                    "\" --res 16x12 --quiet");
                expectCleanOutcome(r, mayBeValid, "render " + what, render);
                if (r.exitCode == 0) {
                    expectFiniteImage(out, what);
                } else {
                    EXPECT_EQ(readBytes(out), previous) << what << ": output replaced";
                }
            }
            std::remove(path.c_str());
            ++variant;
        }
    }
    std::cout << "info: " << info.runs << " runs, " << info.ok << " read, " << info.refused
              << " refused, slowest " << info.maxSeconds << " s\n"
              << "render: " << render.runs << " runs, " << render.ok << " rendered, "
              << render.refused << " refused, slowest " << render.maxSeconds << " s\n"
              << "valid after the flip but huge (not rendered): " << hugeButValid << "\n";
    EXPECT_GT(info.refused, 0);
}

// Two flips that OpenVDB alone turns into runs of 10 to 20+ s: bit 7 of byte 332 of the
// uncompressed fog sphere (the high bit of the leaf count in its delayed-load metadata: OpenVDB
// sizes two per-leaf arrays by 2^31 + 8 leaves, 18 GB, before it reads them) and bit 4 of byte 130
// of the Blender smoke (the grid metadata's entry count: OpenVDB reads a million entries, with
// strings of garbage lengths, from the tree's bytes). The pre-check refuses both at once.
TEST(CliRobustness, UncompressedFileWithAFlippedHeaderBit) {
    test::TempDir dir;
    io::initialize();
    openvdb::FloatGrid::Ptr sphere = samples::makeFogSphere(6.0, 1.0);
    sphere->setName("density");
    const std::string plain = dir.file("sphere.vdb");
    openvdb::io::File f(plain);
    f.setCompression(openvdb::io::COMPRESS_NONE);
    f.write({sphere});
    std::string b = readBytes(plain);
    b[332] = static_cast<char>(b[332] ^ 0x80);
    const std::string path = dir.file("flipped.vdb");
    writeBytes(path, b);
    Tally t;
    const CommandRun sphereRun = runWithTimeout("info \"" + path + "\"");
    expectCleanOutcome(sphereRun, false, "info flipped", t);
    EXPECT_NE(sphereRun.output.find("delayed-load metadata claims 2147483656 leaves"),
              std::string::npos)
        << sphereRun.output;
    const std::string smoke = test::realDataFile("smoke_blender_openusd_000003.vdb");
    if (!smoke.empty()) {  // a missing file has failed the test
        std::string s = readBytes(smoke);
        s[130] = static_cast<char>(s[130] ^ 0x10);
        writeBytes(path, s);
        const CommandRun r = runWithTimeout("info \"" + path + "\"");
        expectCleanOutcome(r, false, "info flipped smoke", t);
        EXPECT_NE(r.output.find("metadata claims"), std::string::npos) << r.output;
    }
}

TEST(CliRobustness, WrongGridTypesAndFilesWithoutGrids) {
    test::TempDir dir;
    io::initialize();
    openvdb::Vec3SGrid::Ptr vel = test::makeGrid<openvdb::Vec3SGrid>(openvdb::Vec3s(0.0f));
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(1), openvdb::Vec3s(1.0f));
    const std::string vecPath = dir.file("vel.vdb");
    openvdb::io::File(vecPath).write({vel});
    const std::string nonePath = dir.file("none.vdb");
    openvdb::io::File(nonePath).write(openvdb::GridCPtrVec{});
    openvdb::FloatGrid::Ptr sphere = samples::makeFogSphere(4.0, 1.0);
    sphere->setName("density");
    openvdb::Int32Grid::Ptr ids = test::makeGrid<openvdb::Int32Grid>(0);
    ids->setName("ids");
    const std::string mixedPath = dir.file("mixed.vdb");
    openvdb::io::File(mixedPath).write({ids, sphere});

    const std::string out = dir.file("o.exr");
    struct Case {
        std::string args;
        int exit;
        std::vector<std::string> words;
    } cases[] = {
        {"render \"" + vecPath + "\" -o \"" + out + "\"", 2, {"no float grid", "vel (vec3s)"}},
        {"render \"" + vecPath + "\" --grid vel -o \"" + out + "\"", 2, {"vec3s", "float"}},
        {"render \"" + nonePath + "\" -o \"" + out + "\"", 2, {"no float grid"}},
        {"info \"" + nonePath + "\"", 0, {}},
        {"render \"" + mixedPath + "\" --grid ids -o \"" + out + "\"", 2, {"int32"}},
        {"render \"" + mixedPath + "\" --res 8x8 --quiet -o \"" + out + "\"", 0, {}},
    };
    for (const Case& c : cases) {
        const CommandRun r = runWithTimeout(c.args);
        EXPECT_EQ(r.exitCode, c.exit) << c.args << "\n" << r.output;
        for (const std::string& w : c.words)
            EXPECT_NE(r.output.find(w), std::string::npos) << c.args << "\n" << r.output;
        EXPECT_LT(r.output.size(), 600u) << r.output;
    }
}

TEST(CliRobustness, StepLimits) {
    test::TempDir dir;
    const std::string out = dir.file("s.exr");
    for (const char* bad : {"0", "-1", "1e-5", "2e6"}) {
        const CommandRun r = runWithTimeout(std::string("render --scene sphere --res 8x8 --step ") +
                                            bad + " -o \"" + out + "\"");
        EXPECT_EQ(r.exitCode, 2) << bad << "\n" << r.output;
        EXPECT_NE(r.output.find("--step"), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("0.001 to 1e+06"), std::string::npos) << r.output;
    }
    const CommandRun large =
        runWithTimeout("render --scene sphere --res 8x8 --quiet --step 50 -o \"" + out + "\"");
    EXPECT_EQ(large.exitCode, 0) << large.output;
    EXPECT_NE(large.output.find("warning: --step 50"), std::string::npos) << large.output;
    expectFiniteImage(out, "--step 50");
}

}  // namespace
