// vdbmarch tune: options -> tools::TuneOptions -> tools::runTune -> table, CSV, JSON, config.
#include "base/errors.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/options.h"
#include "cli/scene_options.h"
#include "device/context.h"
#include "filters/filter.h"
#include "io/atomic_file.h"
#include "render/renderer.h"
#include "render/tuned_paths.h"
#include "tools/tune.h"

#include <boost/program_options.hpp>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace po = boost::program_options;

namespace vdbmarch::cli {

int runTune(int argc, char** argv) {
    SceneOptions scene(
        {"1920x1080", 1e-3,
         "; every configuration renders within it, and those it cannot hold are skipped"});
    std::string filter, bricks, tiles, steps, paths, csv, json, configOut;
    double step = 1.0, earlyStop = 2.0;
    int views = 1, repeats = 3;
    po::options_description opts(
        "vdbmarch tune [FILE.vdb] [options]\n\n"
        "Renders a scene with every combination of brick size, tile size (and, if asked, step "
        "and kernel path), each several times, and prints a table, fastest first, with the "
        "recommendation. After the first run of a configuration, one slower than "
        "--early-stop times the best median so far is not run again. Configurations the "
        "renderer refuses are listed as skipped, with the reason.\n\n"
        "How long: configurations (paths x steps x tiles x bricks) x --repeats renders (each an "
        "orbit of --views views) after one warm-up, each taking about the render time that "
        "'vdbmarch render --stats' reports for the scene with those options; the defaults sweep 15 "
        "configurations x 3 repeats = 45 "
        "renders. The count is printed before the sweep starts (unless -q); progress shows on "
        "a terminal only.\n\nOptions");
    opts.add_options()("help,h", "print this help and exit");
    scene.add(opts);
    // clang-format off
    opts.add_options()
        ("filter", po::value(&filter)->default_value("trilinear"),
            ("reconstruction filter: " + filters::filterNames()).c_str())
        ("step", po::value(&step)->default_value(1.0, "1"),
            "distance between sample planes, in voxels, when --steps is not given")
        ("bricks", po::value(&bricks)->default_value("8,16,32,64,128"),
            "brick core edges to try, voxels (multiples of 8, 8 to 512)")
        ("tiles", po::value(&tiles)->default_value("4,8,16"), "tile edges to try, pixels")
        ("steps", po::value(&steps),
            "steps to try, voxels (a larger step is faster and less accurate: see bench)")
        ("paths", po::value(&paths)->default_value("auto"),
            "kernel paths to try: direct, lockstep, march, or auto (the device's default)")
        ("views", po::value(&views)->default_value(1),
            "orbit of N views about the volume's vertical axis; a frame renders them all")
        ("repeats", po::value(&repeats)->default_value(3), "renders per configuration")
        ("early-stop", po::value(&earlyStop)->default_value(2.0, "2"),
            "do not repeat a configuration whose first run is slower than this times the best "
            "median (0: repeat all)")
        ("csv", po::value(&csv), "write the results as CSV to this file")
        ("json", po::value(&json), "write the results as JSON to this file")
        ("write-config", po::value(&configOut),
            "write the recommendation to this file, for 'vdbmarch render --config FILE'")
        ("store",
            "store the fastest path for this device and filter, for 'vdbmarch render --path "
            "auto' (needs --paths with two or more paths; the file is $VDBMARCH_TUNED_PATHS, "
            "else tuned-paths.tsv in the user's cache folder)")
        ("quiet,q", "print nothing but errors");
    // clang-format on
    po::variables_map vm = parseWithInput(argc, argv, opts, scene.input);
    if (vm.count("help")) {
        printHelp(opts);
        return kExitOk;
    }
    po::notify(vm);
    const bool quiet = vm.count("quiet") > 0;

    tools::TuneOptions o;
    scene.apply(vm, o.base);
    o.base.filter = filters::parseFilter(filter).kind;
    o.base.step = step;
    o.bricks.clear();
    for (double b : parseNumberList("bricks", bricks, true))
        o.bricks.push_back(static_cast<int>(b));
    o.tiles.clear();
    for (double t : parseNumberList("tiles", tiles, true))
        o.tiles.push_back(static_cast<int>(t));
    if (vm.count("steps"))
        o.steps = parseNumberList("steps", steps);
    for (const std::string& p : parseNameList("paths", paths)) {
        if (p == "auto") {
            if (parseNameList("paths", paths).size() > 1)
                MC_THROW(InputError, "--paths: 'auto' cannot be combined with other paths");
            break;
        }
        o.paths.push_back(device::parsePath(p));
    }
    const bool store = vm.count("store") > 0;
    const std::string storeFile = tunedPathsFile();
    if (store && o.paths.size() < 2)
        MC_THROW(InputError,
                 "--store needs --paths with at least two paths to compare (e.g. "
                 "--paths direct,lockstep,march)");
    if (store && storeFile.empty())
        MC_THROW(InputError,
                 "--store: no file for tuned paths: set VDBMARCH_TUNED_PATHS, "
                 "XDG_CACHE_HOME or HOME");
    if (store)  // a corrupt store fails now, not after the sweep
        render::checkTunedPaths(storeFile);
    o.views = views;
    o.repeats = repeats;
    o.earlyStopFactor = earlyStop;
    render::validateSettings(o.base);
    for (const std::string* out : {&csv, &json, &configOut}) {
        if (!out->empty())
            io::checkCanCreate(*out);
    }

    if (!quiet)
        std::cerr << "tune: " << tools::describeEstimate(tools::estimateTune(o)) << "\n";
    const bool progress = !quiet && ::isatty(STDERR_FILENO);
    if (progress) {
        o.progress = [](const tools::TuneProgress& p) {
            const tools::TuneConfig& c = p.last->config;
            std::fprintf(stderr, "\rtune: %d/%d  %s brick %d tile %d step %g: %s   ", p.done,
                         p.total, tools::configPathName(c), c.brickSize, c.tile, c.step,
                         p.last->outcome == tools::TuneOutcome::Skipped ? "skipped" : "done");
            if (p.done == p.total)
                std::fprintf(stderr, "\n");
            std::fflush(stderr);
        };
    }

    const openvdb::FloatGrid::Ptr grid = scene.load();
    device::Context context(scene.device());
    device::ProgramCache programs(context);
    const tools::TuneReport report = tools::runTune(*grid, o, context, programs);

    if (!quiet)
        std::cout << "scene " << scene.name() << "\n" << tools::tuneTable(report);
    if (!csv.empty())
        io::writeTextAtomically(csv, tools::tuneCsv(report));
    if (!json.empty())
        io::writeTextAtomically(json, tools::tuneJson(report));
    if (!report.best)
        MC_THROW(InputError, "no configuration could be measured: every one was skipped");
    if (!configOut.empty())
        io::writeTextAtomically(configOut, tools::recommendationConfig(report));
    if (store) {
        const tools::TuneResult& best = report.results[*report.best];
        // The program the scene's frames build (a level set's surfaces add a gradient).
        const filters::FilterConfig config = render::planFrame(*grid, o.base).filters;
        std::ostringstream note;
        note << "median " << best.median << " s on " << scene.name() << " at brick "
             << best.config.brickSize << " tile " << best.config.tile;
        // --store needs two or more --paths: every configuration has its path.
        const device::Path bestPath = best.config.path.value();
        render::storeTunedPath(storeFile, render::tunedPathKey(context.info(), config), bestPath,
                               note.str());
        if (!quiet)
            std::cout << "stored path " << device::pathName(bestPath) << " for "
                      << context.info().name << ", filter " << filter << " in " << storeFile
                      << "\n";
    }
    return kExitOk;
}

}  // namespace vdbmarch::cli
