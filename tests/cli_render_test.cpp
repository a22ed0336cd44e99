// End-to-end behaviour of the vdbmarch executable: every bad input gives a message naming the
// problem, the documented exit code, and leaves the output folder exactly as it was (no new
// file, an existing output untouched); good runs write readable images and statistics.
#include "io/image.h"
#include "io/vdb_reader.h"
#include "tests/support/grids.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace vdbmarch;
namespace fs = std::filesystem;

namespace {

// The documented exit codes (README, cli/exit_codes.h), spelled out: the test checks the
// documentation, not the header.
constexpr int kOk = 0;
constexpr int kRuntime = 1;
constexpr int kUsage = 2;
constexpr int kNoDevice = 3;

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good()) << path;
}

// Relative path -> contents of every file under a folder (folders map to "<dir>").
std::map<std::string, std::string> snapshot(const std::string& dir) {
    std::map<std::string, std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        const std::string rel = fs::relative(entry.path(), dir).string();
        files[rel] = entry.is_directory() ? std::string("<dir>") : readBytes(entry.path().string());
    }
    return files;
}

std::string listing(const std::map<std::string, std::string>& files) {
    std::string s;
    for (const auto& [name, bytes] : files)
        s += "  " + name + " (" + std::to_string(bytes.size()) + " bytes)\n";
    return s;
}

std::string quote(const std::string& s) {
    return "'" + s + "'";
}

// A .vdb with a vector grid "velocity" and, optionally, a float grid "density".
void writeVectorVdb(const std::string& path, bool withDensity) {
    io::initialize();
    openvdb::GridPtrVec grids;
    openvdb::Vec3SGrid::Ptr v = test::makeGrid<openvdb::Vec3SGrid>(openvdb::Vec3s(0.0f));
    v->setName("velocity");
    v->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1.0f, 0.0f, 0.0f));
    v->tree().setValue(openvdb::Coord(4, 5, 6), openvdb::Vec3s(0.0f, 1.0f, 0.0f));
    grids.push_back(v);
    if (withDensity) {
        openvdb::FloatGrid::Ptr d = test::makeGrid<openvdb::FloatGrid>(0.0f);
        d->setName("density");
        d->tree().setValue(openvdb::Coord(1, 2, 3), 1.0f);
        grids.push_back(d);
    }
    openvdb::io::File(path).write(grids);
}

// A copy of a file cut to its first `bytes` bytes.
void writeTruncatedCopy(const std::string& from, const std::string& to, std::size_t bytes) {
    const std::string all = readBytes(from);
    ASSERT_GT(all.size(), bytes) << from;
    writeBytes(to, all.substr(0, bytes));
}

class CliRender : public ::testing::Test {
  protected:
    void SetUp() override {
        writeBytes(existing(), kPreviousImage);
        writeBytes(existingStats(), kPreviousStats);
    }

    std::string existing() const { return dir.file("existing.exr"); }
    std::string existingStats() const { return dir.file("existing.json"); }

    // Runs `vdbmarch render ARGS` twice, once towards new output files and once towards
    // existing ones, and checks the exit code, the message and that the folder is unchanged.
    void expectFailure(const std::string& args,
                       int expectedCode,
                       const std::vector<std::string>& keywords) {
        const std::vector<std::pair<std::string, std::string>> targets = {
            {dir.file("new.exr"), dir.file("new.json")}, {existing(), existingStats()}};
        for (const auto& [image, stats] : targets) {
            const std::string cmd = "render " + args + " --res 32x32 -o " + quote(image) +
                                    " --stats-json " + quote(stats);
            SCOPED_TRACE("vdbmarch " + cmd);
            const auto before = snapshot(dir.path());
            const test::CommandResult r = test::runVdbmarch(cmd);
            EXPECT_EQ(r.exitCode, expectedCode) << r.output;
            EXPECT_NE(r.output.find("vdbmarch render: error: "), std::string::npos) << r.output;
            for (const std::string& k : keywords)
                EXPECT_NE(r.output.find(k), std::string::npos)
                    << "message lacks '" << k << "': " << r.output;
            const auto after = snapshot(dir.path());
            EXPECT_TRUE(after == before) << "folder before:\n"
                                         << listing(before) << "after:\n"
                                         << listing(after);
            EXPECT_EQ(readBytes(existing()), kPreviousImage) << "existing image was changed";
            EXPECT_EQ(readBytes(existingStats()), kPreviousStats) << "existing stats changed";
        }
    }

    // Runs `vdbmarch ARGS` as given (the output path is part of ARGS) and checks the folder.
    void expectFailureAsGiven(const std::string& args,
                              int expectedCode,
                              const std::vector<std::string>& keywords) {
        SCOPED_TRACE("vdbmarch " + args);
        const auto before = snapshot(dir.path());
        const test::CommandResult r = test::runVdbmarch(args);
        EXPECT_EQ(r.exitCode, expectedCode) << r.output;
        EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
        for (const std::string& k : keywords)
            EXPECT_NE(r.output.find(k), std::string::npos)
                << "message lacks '" << k << "': " << r.output;
        const auto after = snapshot(dir.path());
        EXPECT_TRUE(after == before) << "folder before:\n"
                                     << listing(before) << "after:\n"
                                     << listing(after);
    }

    static constexpr const char* kPreviousImage = "an image from an earlier run\n";
    static constexpr const char* kPreviousStats = "{\"from\": \"an earlier run\"}\n";
    test::TempDir dir;
};

TEST_F(CliRender, MissingInputFile) {
    const std::string missing = dir.file("no-such-file.vdb");
    expectFailure(quote(missing), kUsage, {"no-such-file.vdb", "no such file"});
}

TEST_F(CliRender, TextFileIsNotAVdb) {
    const std::string text = dir.file("notes.vdb");
    writeBytes(text, "this is a text file, not a VDB\n");
    expectFailure(quote(text), kUsage, {"notes.vdb", "not a VDB file"});
}

TEST_F(CliRender, TruncatedRealFiles) {
    MC_REQUIRE_REAL_FILE(houdini, "smoke_houdini_gaffer.vdb");
    MC_REQUIRE_REAL_FILE(ct, "ct_head_invesalius_cranium.vdb");
    const std::string half = dir.file("smoke_half.vdb");
    writeTruncatedCopy(houdini, half, fs::file_size(houdini) / 2);
    expectFailure(quote(half), kUsage, {"smoke_half.vdb", "truncated"});
    const std::string oneKb = dir.file("ct_1k.vdb");
    writeTruncatedCopy(ct, oneKb, 1024);
    expectFailure(quote(oneKb), kUsage, {"ct_1k.vdb", "truncated"});
}

TEST_F(CliRender, UnknownGridNameListsTheGrids) {
    MC_REQUIRE_REAL_FILE(file, "smoke_blender_openusd_000003.vdb");
    expectFailure(quote(file) + " --grid temperature", kUsage,
                  {"no grid named 'temperature'", "density"});
}

TEST_F(CliRender, VectorGridWhereAScalarIsNeeded) {
    const std::string both = dir.file("vel_and_density.vdb");
    writeVectorVdb(both, true);
    expectFailure(quote(both) + " --grid velocity", kUsage, {"velocity", "vec3s", "float"});
    const std::string onlyVector = dir.file("vel_only.vdb");
    writeVectorVdb(onlyVector, false);
    expectFailure(quote(onlyVector), kUsage, {"no float grid", "velocity", "vec3s"});
}

TEST_F(CliRender, BadOptionValues) {
    struct Case {
        const char* args;
        std::vector<std::string> keywords;
    };
    // The built-in scene is the input: a value that slipped through would render and write.
    const std::vector<Case> cases = {
        {"--step 0", {"--step", "positive"}},
        {"--step -1", {"--step", "-1", "positive"}},
        {"--step abc", {"--step", "abc"}},
        {"--brick 12", {"brick", "12", "multiple of 8"}},
        {"--tile 3", {"--tile", "3", "1, 2, 4, 8, 16"}},
        {"--filter cubic", {"cubic", "trilinear", "catmull-rom"}},
        {"--camera fisheye", {"--camera", "fisheye", "persp", "ortho"}},
        {"--fov 0", {"--fov", "0"}},
        {"--translate 1,2", {"--translate", "1,2", "X,Y,Z"}},
        {"--cutoff 1.5", {"--cutoff", "1.5"}},
        {"--path warp", {"--path", "warp", "lockstep", "march"}},
        {"--ao --ao-radius 9", {"--ao-radius", "9", "1 to 3"}},
        {"--tf-range 1,0", {"--tf-range", "1,0"}},
        {"--no-such-option", {"--no-such-option"}},
    };
    for (const Case& c : cases)
        expectFailure(c.args, kUsage, c.keywords);
}

TEST_F(CliRender, AoRadiusOutOfRangeWithoutAo) {
    const std::string out = dir.file("ao.exr");
    const test::CommandResult r =
        test::runVdbmarch("render --ao-radius 9 --res 32x32 -o " + quote(out));
    // The radius is checked with or without --ao: the same exit 2 and message as
    // `--ao --ao-radius 9`, and no output file.
    EXPECT_EQ(r.exitCode, kUsage) << r.output;
    EXPECT_NE(r.output.find("--ao-radius 9 is out of range (1 to 3 voxels)"), std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliRender, BadResolution) {
    // --res is given here instead of the helper's 32x32 (a repeated option is itself an error).
    for (const auto& [res, keyword] :
         std::vector<std::pair<std::string, std::string>>{{"0x10", "1 to 65536"}, {"100", "WxH"}}) {
        const std::string out = dir.file("res.exr");
        expectFailureAsGiven("render --res " + res + " -o " + quote(out), kUsage,
                             {"--res", "'" + res + "'", keyword});
    }
}

TEST_F(CliRender, UnwritableOutputPaths) {
    // A folder that does not exist.
    const std::string inMissingFolder = dir.file("no-such-folder/out.exr");
    expectFailureAsGiven("render --res 32x32 -o " + quote(inMissingFolder), kRuntime,
                         {"cannot write", "no-such-folder/out.exr"});
    // A path under a regular file.
    const std::string underFile = existing() + "/out.exr";
    expectFailureAsGiven("render --res 32x32 -o " + quote(underFile), kRuntime,
                         {"cannot write", "existing.exr/out.exr"});
    // The statistics cannot be written: the image must not be written either.
    expectFailureAsGiven("render --res 32x32 -o " + quote(dir.file("fine.exr")) + " --stats-json " +
                             quote(dir.file("no-such-folder/stats.json")),
                         kRuntime, {"cannot write", "stats.json"});
    EXPECT_EQ(readBytes(existing()), kPreviousImage);
}

TEST_F(CliRender, UnknownImageExtension) {
    expectFailureAsGiven("render --res 32x32 -o " + quote(dir.file("out.jpg")), kUsage,
                         {".jpg", ".exr", ".png"});
}

// Checks the PNG signature and IHDR chunk of an opaque 8-bit RGB image; returns false with a
// reason when they are wrong.
::testing::AssertionResult isPng(const std::string& bytes, int width, int height) {
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 33)
        return ::testing::AssertionFailure() << "only " << bytes.size() << " bytes";
    for (int i = 0; i < 8; ++i) {
        if (static_cast<unsigned char>(bytes[i]) != kSignature[i])
            return ::testing::AssertionFailure() << "no PNG signature";
    }
    if (bytes.compare(12, 4, "IHDR") != 0)
        return ::testing::AssertionFailure() << "first chunk is not IHDR";
    auto be32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i)
            v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
        return v;
    };
    const std::uint32_t w = be32(16), h = be32(20);
    const int bitDepth = static_cast<unsigned char>(bytes[24]);
    const int colourType = static_cast<unsigned char>(bytes[25]);
    if (static_cast<int>(w) != width || static_cast<int>(h) != height)
        return ::testing::AssertionFailure() << "size " << w << "x" << h;
    if (bitDepth != 8 || colourType != 2)  // 8-bit RGB: opaque over the default --background
        return ::testing::AssertionFailure()
               << "bit depth " << bitDepth << ", colour type " << colourType;
    return ::testing::AssertionSuccess();
}

TEST_F(CliRender, BuiltInSceneToExrAndPng) {
    MC_REQUIRE_OPENCL();
    const std::string exr = dir.file("scene.exr"), png = dir.file("scene.png");
    const test::CommandResult a = test::runVdbmarch("render --res 64x48 -o " + quote(exr));
    ASSERT_EQ(a.exitCode, kOk) << a.output;
    const test::CommandResult b = test::runVdbmarch("render --res 64x48 -o " + quote(png));
    ASSERT_EQ(b.exitCode, kOk) << b.output;

    const io::Image img = io::readExr(exr);
    ASSERT_EQ(img.width, 64);
    ASSERT_EQ(img.height, 48);
    ASSERT_EQ(img.rgba.size(), 4u * 64 * 48);
    float maxAlpha = 0.0f;
    for (std::size_t i = 0; i < img.rgba.size(); ++i) {
        ASSERT_TRUE(std::isfinite(img.rgba[i])) << "value " << i;
        ASSERT_GE(img.rgba[i], 0.0f) << "value " << i;
        if (i % 4 == 3) {
            ASSERT_LE(img.rgba[i], 1.0f);
            maxAlpha = std::max(maxAlpha, img.rgba[i]);
        }
    }
    EXPECT_GT(maxAlpha, 0.05f) << "the built-in scene rendered empty";
    EXPECT_TRUE(isPng(readBytes(png), 64, 48));

    // --half writes an EXR that reads back with the same size.
    const std::string half = dir.file("half.exr");
    const test::CommandResult c = test::runVdbmarch("render --res 40x24 --half -o " + quote(half));
    ASSERT_EQ(c.exitCode, kOk) << c.output;
    const io::Image h = io::readExr(half);
    EXPECT_EQ(h.width, 40);
    EXPECT_EQ(h.height, 24);

    // Nothing but the three images is left in the folder (no temporary or probe files).
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir.path()))
        names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"existing.exr", "existing.json", "half.exr",
                                               "scene.exr", "scene.png"}));
}

TEST_F(CliRender, ReplacesAnExistingOutputOnSuccess) {
    MC_REQUIRE_OPENCL();
    const test::CommandResult r = test::runVdbmarch("render --res 32x32 -o " + quote(existing()));
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    const io::Image img = io::readExr(existing());
    EXPECT_EQ(img.width, 32);
    EXPECT_EQ(img.height, 32);
}

// The help entry of an option: its first line up to the next option's line.
std::string helpEntry(const std::string& help, const std::string& option) {
    std::istringstream in(help);
    std::string line, entry;
    bool inside = false;
    while (std::getline(in, line)) {
        const bool starts = line.rfind("  -", 0) == 0;
        if (starts) {
            if (inside)
                break;
            // "--step arg (=1)", "-o [ --output ] arg": the option name followed by a space.
            const std::size_t at = line.find(option + " ");
            inside = at != std::string::npos && line.find("  ", 2) > at;
        }
        if (inside)
            entry += line + "\n";
    }
    return entry;
}

TEST(CliRenderHelp, ListsEveryOptionWithItsDefault) {
    const test::CommandResult r = test::runVdbmarch("render --help");
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    // Options with a default value: the entry shows it, as "(=VALUE)".
    const std::vector<std::pair<std::string, std::string>> withDefault = {
        {"--output", "vdbmarch.exr"},
        {"--scene", "cloud"},
        {"--filter", "trilinear"},
        {"--shading", "auto"},
        {"--ao-radius", "2"},
        {"--ao-strength", "1"},
        {"--transfer", "density"},
        {"--density-scale", ""},
        {"--step", "1"},
        {"--cutoff", "0.001"},
        {"--res", "1920x1080"},
        {"--camera", "persp"},
        {"--up", "0,1,0"},
        {"--fov", ""},
        {"--frame", "0"},
        {"--near", "0.001"},
        {"--far", ""},
        {"--brick", "64"},
        {"--tile", "8"},
        {"--path", "auto"},
        {"--ambient", ""},
        {"--diffuse", ""},
        {"--specular", ""},
        {"--shininess", "24"},
        {"--bilateral-sigma", ""},
    };
    for (const auto& [option, value] : withDefault) {
        const std::string entry = helpEntry(r.output, option);
        ASSERT_FALSE(entry.empty()) << option << " is not in the help:\n" << r.output;
        if (value.empty()) {
            EXPECT_NE(entry.find("(="), std::string::npos) << entry;
        } else {
            EXPECT_NE(entry.find("(=" + value + ")"), std::string::npos) << entry;
        }
    }
    // The field of view's default is 44.8 degrees (shown with whatever precision).
    const std::string fov = helpEntry(r.output, "--fov");
    const std::size_t at = fov.find("(=");
    ASSERT_NE(at, std::string::npos) << fov;
    EXPECT_NEAR(std::stod(fov.substr(at + 2)), 44.8, 1e-9) << fov;
    EXPECT_NE(fov.find("degrees"), std::string::npos) << fov;
    // Options whose default depends on the input say what it is in words.
    for (const char* option : {"--grid", "--light", "--tf-range", "--translate", "--rotate"}) {
        const std::string entry = helpEntry(r.output, option);
        ASSERT_FALSE(entry.empty()) << option << " is not in the help";
        EXPECT_NE(entry.find("default"), std::string::npos) << entry;
    }
    // Flags and options without a default are listed too.
    for (const char* option : {"--help", "--half", "--ao", "--lookat", "--device", "--stats",
                               "--stats-json", "--quiet"}) {
        EXPECT_FALSE(helpEntry(r.output, option).empty()) << option << " is not in the help";
    }
    EXPECT_NE(r.output.find("Exit codes"), std::string::npos);
}

TEST_F(CliRender, StatsJsonHasTheDocumentedKeys) {
    MC_REQUIRE_OPENCL();
    const std::string json = dir.file("stats.json"), out = dir.file("stats.png");
    const test::CommandResult r = test::runVdbmarch("render --scene sparse --res 64x48 -o " +
                                                    quote(out) + " --stats-json " + quote(json));
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(readBytes(json))) << readBytes(json);
    ASSERT_TRUE(j.is_object());
    for (const char* key : {"open_seconds", "brick_seconds", "upload_seconds", "kernel_seconds",
                            "write_seconds", "samples", "bricks_total", "global_voxel_reads",
                            "tiles", "tiles_fallback", "local_bytes_per_group"}) {
        ASSERT_TRUE(j.contains(key)) << key << " missing in " << j.dump(2);
        EXPECT_TRUE(j[key].is_number()) << key;
        EXPECT_GE(j[key].get<double>(), 0.0) << key;
    }
    for (const char* key : {"device", "path"}) {
        ASSERT_TRUE(j.contains(key)) << key << " missing in " << j.dump(2);
        ASSERT_TRUE(j[key].is_string()) << key;
        EXPECT_FALSE(j[key].get<std::string>().empty()) << key;
    }
    const std::string path = j["path"].get<std::string>();
    EXPECT_TRUE(path == "direct" || path == "lockstep" || path == "march") << path;
    ASSERT_TRUE(j.contains("march_copies")) << j.dump(2);
    const std::string copies = j["march_copies"].get<std::string>();
    EXPECT_TRUE(copies == "rows" || copies == "elements") << copies;
    // Rays a march work-item marches follow the same device split (device::marchRaysPerItem):
    // a whole 8x8 tile where copies go by rows, one ray on a GPU.
    ASSERT_TRUE(j.contains("march_rays_per_item")) << j.dump(2);
    EXPECT_EQ(j["march_rays_per_item"].get<int>(), copies == "rows" ? 64 : 1) << copies;
    EXPECT_GT(j["samples"].get<double>(), 0.0);
    EXPECT_GT(j["bricks_total"].get<double>(), 0.0);
    EXPECT_GT(j["global_voxel_reads"].get<double>(), 0.0);
    EXPECT_GT(j["tiles"].get<double>(), 0.0);
    EXPECT_LE(j["tiles_fallback"].get<double>(), j["tiles"].get<double>());
    EXPECT_GT(j["kernel_seconds"].get<double>(), 0.0);

    // The march path uses local memory per work-group.
    const test::CommandResult m =
        test::runVdbmarch("render --scene sparse --res 64x48 --path march -o " + quote(out) +
                          " --stats-json " + quote(json));
    ASSERT_EQ(m.exitCode, kOk) << m.output;
    const nlohmann::json jm = nlohmann::json::parse(readBytes(json));
    EXPECT_EQ(jm["path"], "march");
    EXPECT_GT(jm["local_bytes_per_group"].get<double>(), 0.0);
}

// The device rule of `--path auto` without a stored measurement, end to end through the
// statistics: march for every filter and mode (path_source "device"); where local memory is RAM
// (march_copies "rows") the tiles of a zoomed-out frame, a pixel covering several voxels, go to
// direct, and none of a close one; with on-chip local memory none ever do.
TEST_F(CliRender, AutoPathMarchesEveryFilterByTheDeviceRule) {
    MC_REQUIRE_OPENCL();
    const std::string json = dir.file("auto.json"), out = dir.file("auto.exr");
    const auto statsOf = [&](const std::string& args) {
        const test::CommandResult r =
            test::runVdbmarch("render --scene sphere -q " + args + " -o " + quote(out) +
                              " --stats-json " + quote(json));
        if (r.exitCode == 3)
            ADD_FAILURE() << args << ": " << test::deviceFailure(r);
        else
            EXPECT_EQ(r.exitCode, kOk) << args << "\n" << r.output;
        return r.exitCode == kOk ? nlohmann::json::parse(readBytes(json)) : nlohmann::json();
    };
    const std::vector<std::string> cases = {"--filter trilinear",         "--filter catmull-rom",
                                            "--filter bspline",           "--filter gradient",
                                            "--filter filtered-gradient", "--filter bilateral",
                                            "--filter ambient-occlusion", "--mode mip",
                                            "--mode iso --isovalue 0.5"};
    for (const std::string& c : cases) {
        const nlohmann::json far = statsOf("--res 16x16 " + c);
        ASSERT_FALSE(far.is_null()) << c;
        EXPECT_EQ(far["path"], "march") << c;
        EXPECT_EQ(far["path_source"], "device") << c;
        const bool ram = far["march_copies"] == "rows";
        const double tiles = far["tiles"].get<double>();
        const double wide = far["tiles_wide_direct"].get<double>();
        const double fallback = far["tiles_fallback"].get<double>();
        EXPECT_GT(tiles, 0.0) << c;
        // A tile whose ring does not fit the device's local memory at all falls back before
        // the wide-window rule is asked (occlusion's two rings on Intel's CPU runtime, whose
        // local memory is smaller than PoCL's).
        if (ram)
            EXPECT_GT(wide + fallback, tiles / 2) << c;
        else
            EXPECT_EQ(wide, 0.0) << c;
    }
    const nlohmann::json close = statsOf("--res 128x128 --filter catmull-rom");
    ASSERT_FALSE(close.is_null());
    EXPECT_EQ(close["path"], "march");
    EXPECT_EQ(close["path_source"], "device");
    EXPECT_EQ(close["tiles_wide_direct"].get<double>(), 0.0);
    EXPECT_GT(close["tiles"].get<double>(), 0.0);
}

TEST(CliInfo, RealFileShowsGridVoxelSizeAndBrickMemory) {
    MC_REQUIRE_REAL_FILE(file, "smoke_houdini_gaffer.vdb");
    const test::CommandResult r = test::runVdbmarch("info " + quote(file));
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    EXPECT_NE(r.output.find("'density'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("float"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("voxel size"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("0.47619"), std::string::npos) << r.output;  // the voxel size
    EXPECT_NE(r.output.find("bricks"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("MiB"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("not cubic"), std::string::npos) << r.output;

    MC_REQUIRE_REAL_FILE(blender, "smoke_blender_openusd_000003.vdb");
    const test::CommandResult b = test::runVdbmarch("info " + quote(blender));
    ASSERT_EQ(b.exitCode, kOk) << b.output;
    EXPECT_NE(b.output.find("not cubic"), std::string::npos) << b.output;
}

TEST(CliInfo, BadFilesAreUsageErrors) {
    test::TempDir dir;
    const test::CommandResult missing = test::runVdbmarch("info " + quote(dir.file("nope.vdb")));
    EXPECT_EQ(missing.exitCode, kUsage) << missing.output;
    EXPECT_NE(missing.output.find("nope.vdb"), std::string::npos) << missing.output;
    const std::string text = dir.file("text.vdb");
    writeBytes(text, "plain text\n");
    const test::CommandResult notVdb = test::runVdbmarch("info " + quote(text));
    EXPECT_EQ(notVdb.exitCode, kUsage) << notVdb.output;
    EXPECT_NE(notVdb.output.find("not a VDB file"), std::string::npos) << notVdb.output;
}

TEST(CliInfo, DevicesListsTheDevice) {
    MC_REQUIRE_OPENCL();
    const test::CommandResult r = test::runVdbmarch("info --devices");
    EXPECT_EQ(r.exitCode, kOk) << r.output;
    EXPECT_NE(r.output.find("OpenCL devices"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("[0]"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(test::openclContext()->info().name), std::string::npos) << r.output;
    // With no platform (an empty folder of ICD files) it says so and exits 3.
    test::TempDir noVendors;
    const test::CommandResult none =
        test::runVdbmarch("info --devices", "OCL_ICD_VENDORS='" + noVendors.path() + "'");
    EXPECT_EQ(none.exitCode, kNoDevice) << none.output;
    EXPECT_NE(none.output.find("no OpenCL device found"), std::string::npos) << none.output;
}

}  // namespace
