// The tune and bench subcommands end to end: outputs, the recommendation file and its use by
// 'render --config' (the same image as the explicit options; the command line wins), and bad
// input with exit code 2 and nothing written.
#include "io/image.h"
#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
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

constexpr int kOk = 0;
constexpr int kUsage = 2;

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string quote(const std::string& s) {
    return "'" + s + "'";
}

// "key = value" lines of a config file.
std::map<std::string, std::string> configValues(const std::string& text) {
    std::map<std::string, std::string> m;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        const std::size_t eq = line.find(" = ");
        if (eq != std::string::npos)
            m[line.substr(0, eq)] = line.substr(eq + 3);
    }
    return m;
}

}  // namespace

TEST(CliTune, WritesTablesAndAConfigThatRenderUses) {
    test::TempDir dir;
    const std::string csv = dir.file("t.csv"), json = dir.file("t.json"),
                      cfg = dir.file("best.cfg");
    const test::CommandResult r = test::runVdbmarch(
        "tune --scene marschner-lobb --res 40x32 --bricks 8,16 --tiles 4,8 --steps 1,2 "
        "--paths lockstep,direct --repeats 1 --csv " +
        quote(csv) + " --json " + quote(json) + " --write-config " + quote(cfg));
    MC_ASSERT_RAN_ON_DEVICE(r);
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    EXPECT_NE(r.output.find("recommended: --brick"), std::string::npos) << r.output;

    const nlohmann::json j = nlohmann::json::parse(readText(json));
    ASSERT_EQ(j["results"].size(), 16u);
    const nlohmann::json& rec = j["recommended"];
    // The recommendation is the first result and the fastest measured one, by the medians of
    // the times the file holds (recomputed here, not read from median_s).
    EXPECT_EQ(rec["brick"], j["results"][0]["brick"]);
    const auto medianOf = [](std::vector<double> t) {
        std::sort(t.begin(), t.end());
        return t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
    };
    const double recommended = medianOf(j["results"][0]["times_s"].get<std::vector<double>>());
    EXPECT_EQ(rec["median_s"].get<double>(), recommended);
    for (const auto& e : j["results"]) {
        if (e["outcome"] == "measured") {
            const double m = medianOf(e["times_s"].get<std::vector<double>>());
            EXPECT_EQ(e["median_s"].get<double>(), m) << e.dump();
            EXPECT_LE(recommended, m) << e.dump();
        }
    }
    const std::string csvText = readText(csv);
    EXPECT_EQ(std::count(csvText.begin(), csvText.end(), '\n'), 17) << csvText;

    const std::map<std::string, std::string> values = configValues(readText(cfg));
    ASSERT_EQ(values.size(), 4u) << readText(cfg);
    EXPECT_EQ(values.at("brick"), std::to_string(rec["brick"].get<int>()));
    EXPECT_EQ(values.at("path"), rec["path"].get<std::string>());

    // render --config gives the image of the explicit options.
    const std::string a = dir.file("config.exr"), b = dir.file("explicit.exr");
    const std::string scene = "render --scene marschner-lobb --res 40x32 -q ";
    const test::CommandResult ra =
        test::runVdbmarch(scene + "--config " + quote(cfg) + " -o " + quote(a));
    ASSERT_EQ(ra.exitCode, kOk) << ra.output;
    const test::CommandResult rb = test::runVdbmarch(
        scene + "--brick " + values.at("brick") + " --tile " + values.at("tile") + " --step " +
        values.at("step") + " --path " + values.at("path") + " -o " + quote(b));
    ASSERT_EQ(rb.exitCode, kOk) << rb.output;
    const io::Image ia = io::readExr(a), ib = io::readExr(b);
    EXPECT_EQ(ia.rgba, ib.rgba);
    for (const char* key : {"vdbmarch:brick", "vdbmarch:step", "vdbmarch:path"})
        EXPECT_EQ(ia.attributes.at(key), ib.attributes.at(key)) << key;
    EXPECT_EQ(ia.attributes.at("vdbmarch:brick"), values.at("brick"));

    // The command line wins over the file.
    const std::string other = values.at("brick") == "8" ? "16" : "8";
    const std::string c = dir.file("override.exr");
    const test::CommandResult rc = test::runVdbmarch(scene + "--config " + quote(cfg) +
                                                     " --brick " + other + " -o " + quote(c));
    ASSERT_EQ(rc.exitCode, kOk) << rc.output;
    EXPECT_EQ(io::readExr(c).attributes.at("vdbmarch:brick"), other);
    EXPECT_EQ(io::readExr(c).attributes.at("vdbmarch:path"), values.at("path"));
}

TEST(CliTune, BadInputIsAUsageErrorAndWritesNothing) {
    test::TempDir dir;
    const std::string cfg = dir.file("best.cfg"), csv = dir.file("t.csv");
    const test::CommandResult none = test::runVdbmarch(
        "tune --scene sphere --res 16x16 --bricks 12 --tiles 8 --repeats 1 --write-config " +
        quote(cfg));
    MC_ASSERT_RAN_ON_DEVICE(none);
    EXPECT_EQ(none.exitCode, kUsage) << none.output;
    EXPECT_NE(none.output.find("no configuration could be measured"), std::string::npos)
        << none.output;
    EXPECT_NE(none.output.find("skipped: --brick 12"), std::string::npos) << none.output;
    EXPECT_FALSE(fs::exists(cfg));

    for (const std::string& args :
         {std::string("tune --bricks 8,x"), std::string("tune --repeats 0"),
          std::string("tune --paths auto,march"), std::string("tune --paths sideways"),
          std::string("tune --views 0 --res 8x8"), std::string("tune --early-stop 0.5")}) {
        const test::CommandResult r = test::runVdbmarch(args + " --csv " + quote(csv));
        EXPECT_EQ(r.exitCode, kUsage) << args << "\n" << r.output;
        EXPECT_FALSE(fs::exists(csv)) << args;
    }

    // render --config: a missing file and an unknown key name the file.
    const std::string missing = dir.file("missing.cfg"), bad = dir.file("bad.cfg");
    std::ofstream(bad) << "brick = 16\ncolour = red\n";
    for (const std::string& file : {missing, bad}) {
        const std::string out = dir.file("x.exr");
        const test::CommandResult r =
            test::runVdbmarch("render --res 8x8 --config " + quote(file) + " -o " + quote(out));
        EXPECT_EQ(r.exitCode, kUsage) << r.output;
        EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out));
    }
}

TEST(CliBench, WritesTableCsvJsonAndFigure) {
    test::TempDir dir;
    const std::string csv = dir.file("b.csv"), json = dir.file("b.json"), fig = dir.file("f.png");
    const test::CommandResult r = test::runVdbmarch(
        "bench --scene marschner-lobb --ml-size 21 --res 24x24 --steps 1,0.5 --paths lockstep "
        "--repeats 1 --transfer " +
        quote(std::string(MC_SOURCE_DIR) + "/samples/tf_ml_band.txt") +
        " --density-scale 1 --camera ortho --frame 1.6 --csv " + quote(csv) + " --json " +
        quote(json) + " --figure " + quote(fig) + " --figure-step 0.5");
    MC_ASSERT_RAN_ON_DEVICE(r);
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    EXPECT_NE(r.output.find("analytic"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("catmull-rom"), std::string::npos) << r.output;
    const nlohmann::json j = nlohmann::json::parse(readText(json));
    EXPECT_EQ(j["runs"].size(), 6u);
    EXPECT_LT(j["reference_change_on_halving"].get<double>(), 1e-3);
    const std::string csvText = readText(csv);
    EXPECT_EQ(std::count(csvText.begin(), csvText.end(), '\n'), 7) << csvText;
    EXPECT_GT(fs::file_size(fig), 100u);
}

// With no scene and no transfer or camera options, bench runs the paper's Figure-1
// comparison: the Marschner-Lobb function behind the ml-band transfer function, where
// Catmull-Rom is more accurate than trilinear (with the density preset the two were alike).
TEST(CliBench, TheDefaultIsTheFigureOneComparisonWhereCatmullRomWins) {
    test::TempDir dir;
    const std::string json = dir.file("b.json"), fig = dir.file("f.png");
    const test::CommandResult r = test::runVdbmarch(
        "bench --res 48x48 --steps 0.5 --paths lockstep --filters trilinear,catmull-rom "
        "--repeats 1 -q --json " +
        quote(json) + " --figure " + quote(fig) + " --figure-step 0.5");
    MC_ASSERT_RAN_ON_DEVICE(r);
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    const nlohmann::json j = nlohmann::json::parse(readText(json));
    EXPECT_EQ(j["scene"], "marschner-lobb 41^3");
    ASSERT_EQ(j["runs"].size(), 2u);
    EXPECT_EQ(j["runs"][0]["filter"], "trilinear");
    EXPECT_EQ(j["runs"][1]["filter"], "catmull-rom");
    const double trilinear = j["runs"][0]["rmse"], catmullRom = j["runs"][1]["rmse"];
    EXPECT_LT(catmullRom, 0.9 * trilinear) << trilinear << " " << catmullRom;
    EXPECT_GT(fs::file_size(fig), 100u);
    // The setting is what the help says it is.
    const test::CommandResult help = test::runVdbmarch("bench --help");
    EXPECT_NE(help.output.find("--transfer ml-band --tf-range 0,1 --density-scale 1"),
              std::string::npos)
        << help.output;
}

// The ml-band preset is the sample file's band, bit for bit.
TEST(CliBench, TheMlBandPresetIsTheSampleFile) {
    test::TempDir dir;
    const std::string a = dir.file("a.exr"), b = dir.file("b.exr");
    const std::string common =
        "render --scene marschner-lobb --ml-size 21 --res 24x24 --density-scale 1 -q ";
    const test::CommandResult preset =
        test::runVdbmarch(common + "-t ml-band --tf-range 0,1 -o " + quote(a));
    MC_ASSERT_RAN_ON_DEVICE(preset);
    ASSERT_EQ(preset.exitCode, kOk) << preset.output;
    const test::CommandResult file = test::runVdbmarch(
        common + "-t " + quote(std::string(MC_SOURCE_DIR) + "/samples/tf_ml_band.txt") + " -o " +
        quote(b));
    ASSERT_EQ(file.exitCode, kOk) << file.output;
    const io::Image ia = io::readExr(a), ib = io::readExr(b);
    ASSERT_EQ(ia.rgba.size(), ib.rgba.size());
    EXPECT_EQ(ia.rgba, ib.rgba);
    double alpha = 0.0;
    for (std::size_t i = 3; i < ia.rgba.size(); i += 4)
        alpha += ia.rgba[i];
    EXPECT_GT(alpha, 1.0);  // the band is in the picture
}

TEST(CliBench, BadInputIsAUsageError) {
    test::TempDir dir;
    const std::string fig = dir.file("f.png");
    for (const std::string& args :
         {std::string("bench --filters gradient"), std::string("bench --steps 1 --figure-step 2"),
          std::string("bench --scene cloud --reference analytic"),
          std::string("bench --reference nope"), std::string("bench --paths warp"),
          std::string("bench --supersample 0 --scene sphere --reference grid")}) {
        const test::CommandResult r =
            test::runVdbmarch(args + " --res 8x8 --repeats 1 --figure " + quote(fig));
        MC_ASSERT_RAN_ON_DEVICE(r);
        EXPECT_EQ(r.exitCode, kUsage) << args << "\n" << r.output;
        EXPECT_FALSE(fs::exists(fig)) << args;
    }
}

// tune --store: the fastest path measured is what 'render --path auto' then runs, and the
// statistics say it came from the measurement; --path still wins; a corrupt store is a usage
// error that writes no image; --store without paths to compare is refused.
TEST(CliTune, StoredPathIsWhatAutoRuns) {
    test::TempDir dir;
    const std::string store = dir.file("cache/tuned-paths.tsv"), json = dir.file("t.json");
    const std::string env = "VDBMARCH_TUNED_PATHS=" + quote(store);
    const test::CommandResult t = test::runVdbmarch(
        "tune --scene marschner-lobb --res 40x32 --bricks 16 --tiles 8 --filter bspline "
        "--paths direct,lockstep,march --repeats 1 --early-stop 0 --store --json " +
            quote(json),
        env);
    MC_ASSERT_RAN_ON_DEVICE(t);
    ASSERT_EQ(t.exitCode, kOk) << t.output;
    const std::string best =
        nlohmann::json::parse(readText(json))["recommended"]["path"].get<std::string>();
    EXPECT_NE(t.output.find("stored path " + best), std::string::npos) << t.output;

    const std::string render = "render --scene marschner-lobb --res 40x32 -q ";
    const auto statsOf = [&](const std::string& args, const std::string& environment) {
        const std::string stats = dir.file("s.json");
        const test::CommandResult r = test::runVdbmarch(
            render + args + " -o " + quote(dir.file("r.exr")) + " --stats-json " + quote(stats),
            environment);
        EXPECT_EQ(r.exitCode, kOk) << r.output;
        return nlohmann::json::parse(readText(stats));
    };
    const nlohmann::json tuned = statsOf("--filter bspline", env);
    EXPECT_EQ(tuned["path"], best);
    EXPECT_EQ(tuned["path_source"], "tuned");
    // Another filter has no entry: the device rule.
    const nlohmann::json other = statsOf("--filter trilinear", env);
    EXPECT_EQ(other["path_source"], "device");
    const std::string forced = best == "direct" ? "march" : "direct";
    const nlohmann::json option = statsOf("--filter bspline --path " + forced, env);
    EXPECT_EQ(option["path"], forced);
    EXPECT_EQ(option["path_source"], "option");
    // No store: the device rule.
    EXPECT_EQ(statsOf("--filter bspline", "VDBMARCH_TUNED_PATHS=")["path_source"], "device");

    // A corrupt store: exit 2, the file named, no image.
    std::ofstream(store, std::ios::app) << "not an entry\n";
    const std::string out = dir.file("corrupt.exr");
    const test::CommandResult bad =
        test::runVdbmarch(render + "--filter bspline -o " + quote(out), env);
    EXPECT_EQ(bad.exitCode, kUsage) << bad.output;
    EXPECT_NE(bad.output.find(store), std::string::npos) << bad.output;
    EXPECT_FALSE(fs::exists(out));
    // tune refuses it before sweeping, and leaves it as it was.
    const std::string corrupt = readText(store);
    const test::CommandResult badTune = test::runVdbmarch(
        "tune --scene sphere --res 16x16 --bricks 16 --tiles 8 --repeats 1 "
        "--paths direct,march --store",
        env);
    EXPECT_EQ(badTune.exitCode, kUsage) << badTune.output;
    EXPECT_EQ(badTune.output.find("rank"), std::string::npos) << badTune.output;  // no table
    EXPECT_EQ(readText(store), corrupt);

    const test::CommandResult single = test::runVdbmarch(
        "tune --scene sphere --res 16x16 --bricks 16 --tiles 8 --repeats 1 --store", env);
    EXPECT_EQ(single.exitCode, kUsage) << single.output;
    EXPECT_NE(single.output.find("--store needs --paths"), std::string::npos) << single.output;
}

// How long a sweep takes: --help says configurations x repeats, and the count of renders is
// printed before the sweep starts, also on a pipe (progress shows on a terminal only); the
// renders it names are the renders the results hold.
TEST(CliTune, SaysHowManyRendersBeforeTheSweep) {
    const test::CommandResult help = test::runVdbmarch("tune --help");
    ASSERT_EQ(help.exitCode, kOk) << help.output;
    EXPECT_NE(help.output.find("configurations (paths x steps x tiles x bricks) x --repeats"),
              std::string::npos)
        << help.output;
    EXPECT_NE(help.output.find("15 configurations x 3 repeats = 45 renders"), std::string::npos)
        << help.output;

    test::TempDir dir;
    const std::string json = dir.file("t.json");
    const std::string sweep =
        "tune --scene sphere --res 8x8 --bricks 8,16 --tiles 4,8 --repeats 2 --views 2 "
        "--early-stop 0 --json " +
        quote(json);
    const test::CommandResult r = test::runVdbmarch(sweep);
    MC_ASSERT_RAN_ON_DEVICE(r);
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    const std::string line =
        "tune: 4 configurations x 2 repeats x 2 views = 16 renders, plus a warm-up frame of 2: "
        "18 in all";
    const std::size_t at = r.output.find(line);
    ASSERT_NE(at, std::string::npos) << r.output;
    EXPECT_LT(at, r.output.find("scene sphere")) << "the count comes before the table";
    // What the sweep rendered: every timed frame of every configuration, of 2 views each.
    const nlohmann::json j = nlohmann::json::parse(readText(json));
    std::size_t frames = 0;
    for (const auto& e : j["results"])
        frames += e["times_s"].size();
    EXPECT_EQ(frames * 2, 16u);

    const test::CommandResult quiet = test::runVdbmarch(sweep + " -q");
    ASSERT_EQ(quiet.exitCode, kOk) << quiet.output;
    EXPECT_EQ(quiet.output.find("tune: "), std::string::npos) << quiet.output;
}

TEST(CliBench, SaysHowManyRendersBeforeTheRun) {
    const test::CommandResult help = test::runVdbmarch("bench --help");
    ASSERT_EQ(help.exitCode, kOk) << help.output;
    EXPECT_NE(help.output.find("configurations (filters x steps x paths) x (--repeats + 1 "
                               "untimed)"),
              std::string::npos)
        << help.output;

    test::TempDir dir;
    const std::string json = dir.file("b.json");
    const test::CommandResult r = test::runVdbmarch(
        "bench --scene marschner-lobb --ml-size 9 --res 8x8 --steps 1,2 --paths lockstep "
        "--filters trilinear,catmull-rom --repeats 2 --json " +
        quote(json));
    MC_ASSERT_RAN_ON_DEVICE(r);
    ASSERT_EQ(r.exitCode, kOk) << r.output;
    EXPECT_NE(r.output.find("bench: 4 configurations (filters x steps x paths) x (2 repeats + 1 "
                            "untimed) = 12 device renders, plus 2 analytic reference renders on "
                            "the host"),
              std::string::npos)
        << r.output;
    const nlohmann::json j = nlohmann::json::parse(readText(json));
    std::size_t renders = 0;
    for (const auto& run : j["runs"])
        renders += run["times_s"].size() + 1;  // the untimed first render
    EXPECT_EQ(renders, 12u);

    // A grid reference is one host render a filter, supersampled.
    const test::CommandResult g = test::runVdbmarch(
        "bench --scene sphere --res 8x8 --steps 2 --paths lockstep --filters trilinear "
        "--repeats 1 --reference grid --supersample 2");
    ASSERT_EQ(g.exitCode, kOk) << g.output;
    EXPECT_NE(g.output.find("bench: 1 configuration (filters x steps x paths) x (1 repeat + 1 "
                            "untimed) = 2 device renders, plus 1 reference render on the host "
                            "(the C++ reference renderer, one a filter, 2x2 rays a pixel)"),
              std::string::npos)
        << g.output;
}
