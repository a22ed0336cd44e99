// vdbmarch bench: options -> tools::BenchOptions -> tools::runBench -> table, CSV, JSON, figure.
#include "base/errors.h"
#include "brick/brick.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/options.h"
#include "cli/scene_options.h"
#include "device/context.h"
#include "filters/filter.h"
#include "io/atomic_file.h"
#include "io/image.h"
#include "tools/bench.h"

#include <boost/program_options.hpp>

#include <algorithm>
#include <iostream>
#include <unistd.h>

namespace po = boost::program_options;

namespace vdbmarch::cli {

namespace {

// The paper's Figure-1 comparison on the Marschner-Lobb function (docs/TOOLS.md): a band
// around its iso-value 0.5 made opaque, seen from above through an orthographic frame inside
// the cube, where the filters' errors differ; with the density preset they are all alike.
// Only what the user left at its default changes.
void useFigureOneSetting(const po::variables_map& vm, render::RenderSettings& s) {
    const auto given = [&](const char* name) { return vm.count(name) && !vm[name].defaulted(); };
    if (!given("transfer")) {
        s.transfer = "ml-band";
        if (!given("tf-range"))
            s.tfRange = std::make_pair(0.0, 1.0);
    }
    if (!given("density-scale"))
        s.densityScale = 1.0;
    if (!given("cutoff"))
        s.cutoff = 1e-6;
    for (const char* camera : {"camera", "frame", "translate", "rotate", "lookat", "up", "fov"}) {
        if (given(camera))
            return;
    }
    s.camera.orthographic = true;
    s.camera.frame = 0.9;
    s.camera.translate = openvdb::Vec3d(0.0, 1.69, 3.63);
    s.camera.lookat = openvdb::Vec3d(0.0, 0.0, 0.0);
}

}  // namespace

int runBench(int argc, char** argv) {
    SceneOptions scene(
        {"256x256", 0.0,
         "; every configuration renders within it, and those it cannot hold are skipped",
         "marschner-lobb"});
    std::string filterList, pathList, stepList, reference, csv, json, figure;
    double referenceStep{}, figureStep{}, gain{};
    int repeats{}, supersample{}, brick{}, tile{};
    po::options_description opts(
        "vdbmarch bench [FILE.vdb] [options]\n\n"
        "Renders a scene with each value filter, kernel path and step and prints, side by "
        "side, the error against a reference (RMSE, max abs, PSNR of colour and alpha) and the "
        "median run time. The marschner-lobb scene is compared with its analytic function "
        "integrated along the same rays; any other scene with the C++ reference renderer at a "
        "fine step.\n\n"
        "How long: configurations (filters x steps x paths) x (--repeats + 1 untimed) renders "
        "on the device, the defaults 36 x (3 + 1) = 144, plus the references on the host (two "
        "analytic renders, or one C++ reference render a filter at the reference step with "
        "--supersample^2 rays a pixel, which can take longer than the device renders). The "
        "count is printed before the run starts (unless -q); progress shows on a terminal "
        "only.\n\n"
        "On the marschner-lobb scene (the default), the options below that are not given take "
        "the setting of the paper's Figure 1, where the filters differ (docs/TOOLS.md): "
        "--transfer ml-band --tf-range 0,1 --density-scale 1 --cutoff 1e-6, and, unless a "
        "camera option is given, --camera ortho --frame 0.9 --translate 0,1.69,3.63 --lookat "
        "0,0,0.\n\nOptions");
    opts.add_options()("help,h", "print this help and exit");
    scene.add(opts);
    // clang-format off
    opts.add_options()
        ("filters", po::value(&filterList)->default_value("trilinear,catmull-rom,bspline"),
            "value filters to compare (trilinear, catmull-rom, bspline, bilateral)")
        ("paths", po::value(&pathList)->default_value("direct,lockstep,march"),
            "kernel paths to time")
        ("steps", po::value(&stepList)->default_value("2,1,0.5,0.25"),
            "steps to try, voxels")
        ("repeats", po::value(&repeats)->default_value(3), "timed renders per configuration")
        ("brick", po::value(&brick)->default_value(brick::kDefaultBrickSize),
            "brick core edge in voxels")
        ("tile", po::value(&tile)->default_value(8), "work-group tile edge in pixels")
        ("reference", po::value(&reference)->default_value("auto"),
            "analytic (marschner-lobb only), grid (the C++ reference renderer), or auto "
            "(analytic where the scene has it)")
        ("reference-step", po::value(&referenceStep)->default_value(0.0, "0"),
            "reference step in voxels: analytic, its quadrature step h (0: 1/16; it is also "
            "computed at h/2, which is used, and the change is reported); grid, its sampling "
            "step (0: the smallest step / 4)")
        ("supersample", po::value(&supersample)->default_value(1),
            "grid reference: S x S rays per pixel, averaged")
        ("csv", po::value(&csv), "write the results as CSV to this file")
        ("json", po::value(&json), "write the results as JSON to this file")
        ("figure", po::value(&figure),
            "write a PNG: the reference and each filter's render (top), error maps (middle), "
            "labels (the filter, step, RMSE and time), and RMSE against time with its Pareto "
            "front (right)")
        ("figure-step", po::value(&figureStep)->default_value(0.25, "0.25"),
            "the step the figure shows (one of --steps)")
        ("error-gain", po::value(&gain)->default_value(10.0, "10"),
            "error maps show the largest channel error times this")
        ("quiet,q", "print nothing but errors");
    // clang-format on
    po::variables_map vm = parseWithInput(argc, argv, opts, scene.input);
    if (vm.count("help")) {
        printHelp(opts);
        return kExitOk;
    }
    po::notify(vm);
    const bool quiet = vm.count("quiet") > 0;

    tools::BenchOptions o;
    scene.apply(vm, o.base);
    if (scene.isMarschnerLobb())
        useFigureOneSetting(vm, o.base);
    o.scene = scene.name();
    o.base.brickSize = brick;
    o.base.tile = tile;
    o.filters.clear();
    for (const std::string& f : parseNameList("filters", filterList))
        o.filters.push_back(filters::parseFilter(f).kind);
    o.paths.clear();
    for (const std::string& p : parseNameList("paths", pathList))
        o.paths.push_back(device::parsePath(p));
    o.steps = parseNumberList("steps", stepList);
    o.repeats = repeats;
    o.referenceStep = referenceStep;
    o.supersample = supersample;
    if (reference == "analytic" || (reference == "auto" && scene.isMarschnerLobb())) {
        if (!scene.isMarschnerLobb())
            MC_THROW(InputError, "--reference analytic needs --scene marschner-lobb and no FILE");
        o.analytic = tools::marschnerLobbField(scene.mlSize());
    } else if (reference != "grid" && reference != "auto") {
        MC_THROW(InputError, "--reference '", reference,
                 "' is not known (accepted: auto, analytic, grid)");
    }
    if (!(gain > 0.0))
        MC_THROW(InputError, "--error-gain ", gain, " must be positive");
    if (vm.count("figure")) {
        if (std::find(o.steps.begin(), o.steps.end(), figureStep) == o.steps.end())
            MC_THROW(InputError, "--figure-step ", figureStep, " is not one of --steps");
        io::checkWritable(figure);
    }
    for (const std::string* out : {&csv, &json}) {
        if (!out->empty())
            io::checkCanCreate(*out);
    }
    if (!quiet)
        std::cerr << "bench: " << tools::describeEstimate(tools::estimateBench(o)) << "\n";
    if (!quiet && ::isatty(STDERR_FILENO))
        o.progress = [](const std::string& what) {
            std::cerr << "\rbench: " << what << "        ";
        };

    const openvdb::FloatGrid::Ptr grid = scene.load();
    device::Context context(scene.device());
    device::ProgramCache programs(context);
    const tools::BenchReport report = tools::runBench(*grid, o, context, programs);
    if (o.progress)
        std::cerr << "\n";

    if (!quiet)
        std::cout << tools::benchTable(report);
    if (!csv.empty())
        io::writeTextAtomically(csv, tools::benchCsv(report));
    if (!json.empty())
        io::writeTextAtomically(json, tools::benchJson(report));
    if (vm.count("figure"))
        io::writeImage(figure, tools::benchFigure(report, figureStep, gain));
    return kExitOk;
}

}  // namespace vdbmarch::cli
