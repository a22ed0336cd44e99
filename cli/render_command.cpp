// vdbmarch render: options -> render::RenderSettings -> render::Renderer::render (each frame of
// a turntable on one renderer) -> io::writeImage.
#include "base/clock.h"
#include "base/errors.h"
#include "brick/brick.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/options.h"
#include "cli/progress_bar.h"
#include "cli/scene_options.h"
#include "device/context.h"
#include "device/program.h"
#include "distributed/session.h"
#include "filters/filter.h"
#include "io/atomic_file.h"
#include "io/grid_source.h"
#include "io/image.h"
#include "io/vdb_reader.h"
#include "render/frame.h"
#include "render/renderer.h"
#include "render/stats.h"
#include "render/turntable.h"

#include <boost/program_options.hpp>

#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

namespace po = boost::program_options;

namespace vdbmarch::cli {

namespace {

// A dark grey (sRGB 89 of 255): white smoke and dark, dense volumes both show on it, where
// straight alpha showed white smoke as nothing on a white page.
const char* kDefaultBackground = "0.1,0.1,0.1";

}  // namespace

int runRender(int argc, char** argv) {
    // Under mpirun with several processes each renders its part of every frame and rank 0
    // writes (distributed/); otherwise the session does nothing.
    distributed::Session& session = distributed::Session::get();
    SceneOptions scene({"1920x1080", 1e-3,
                        "; bricks stream through the pool in batches and stay resident while it "
                        "has room"});
    std::vector<std::string> outputs;
    std::string filter, path, statsJson, shading, light, hostMemory, config, mode, shader,
        background, exrCompression;
    double step{}, aoStrength{}, ambient{}, diffuse{}, specular{}, shininess{}, bilateralSigma{},
        orbit{}, isovalue{}, depthOpacity{};
    int brick{}, tile{}, aoRadius{}, frames{}, zipLevel{};
    po::options_description opts(
        "vdbmarch render [FILE.vdb] [options]\n\n"
        "Renders a float grid of FILE.vdb (or, with no file, a built-in "
        "scene) by ray casting on an OpenCL device: emission-absorption, maximum intensity "
        "projection or isosurfaces (level sets render as surfaces).\n\nOptions");
    // clang-format off
    opts.add_options()
        ("help,h", "print this help and exit")
        ("output,o",
            po::value(&outputs)->composing()->default_value({"vdbmarch.exr"}, "vdbmarch.exr"),
            "output image: .exr (RGBA float and depth Z, settings in the header), .png or .ppm "
            "(8-bit sRGB previews over --background); give it more than once to write the one "
            "render to several files (written at the same time)")
        ("exr-compression", po::value(&exrCompression)->default_value(
                                io::exrCompressionName(io::kDefaultExrCompression)),
            ("EXR compression: " + io::exrCompressionNames() +
             " (zip, deflate in blocks of 16 scan lines on OpenEXR's threads, is lossless and "
             "fast at --zip-level 1; none, rle, zips and piz are lossless too, the others lossy)")
                .c_str())
        ("zip-level", po::value(&zipLevel)->default_value(io::kDefaultZipLevel),
            "deflate level of EXR zip and zips and of PNG: 0 (store) to 9 (smallest); 1 is the "
            "fastest that compresses")
        ("background", po::value(&background)->default_value(kDefaultBackground),
            "R,G,B linear colour, each 0 to 1, that .png and .ppm images are composited over "
            "(colour + (1 - alpha) * background: opaque; the default is a dark grey, sRGB "
            "89/255), or none: .png keeps its alpha, .ppm is over black; .exr keeps alpha and "
            "ignores it")
        ("half", "write EXR colour channels as 16-bit half floats (default: 32-bit float)");
    // clang-format on
    scene.addInput(opts);
    // clang-format off
    opts.add_options()
        ("mode", po::value(&mode),
            "dvr (emission-absorption), mip (maximum intensity projection) or iso (first "
            "crossing of --isovalue, shaded by --shader) (default: iso for level-set grids, dvr "
            "otherwise)")
        ("isovalue", po::value(&isovalue),
            "iso: the surface's value, in the grid's value units (signed world distance for "
            "level sets; default: 0 for level sets, the middle of the transfer function range "
            "for fog volumes)")
        ("shader", po::value(&shader)->default_value("phong"),
            "iso: phong (Blinn-Phong, --light etc.), diffuse (light at the eye), matte (flat), "
            "normal (world normal as colour) or position (world position in the bounding box "
            "as colour)")
        ("depth-opacity", po::value(&depthOpacity)->default_value(render::kDefaultDepthOpacity,
                                                                   "0.1"),
            "dvr: accumulated opacity (0 to 1, exclusive) at which the EXR depth channel Z is "
            "taken")
        ("print-camera",
            "print the resolved camera to stdout as options that reproduce it, then render")
        ("filter", po::value(&filter)->default_value("trilinear"),
            ("reconstruction filter: " + filters::filterNames()).c_str())
        ("shading", po::value(&shading)->default_value("auto"),
            "phong (Blinn-Phong on the gradient, one directional light), none, or auto (phong "
            "for the gradient filters)")
        ("ao", "add the ambient-occlusion term (any filter)")
        ("ao-radius", po::value(&aoRadius)->default_value(2),
            "ambient-occlusion neighbourhood radius in voxels (1 to 3)")
        ("ao-strength", po::value(&aoStrength)->default_value(1.0, "1"),
            "multiplies the local optical depth of the occlusion term (no unit)")
        ("light", po::value(&light),
            "X,Y,Z world direction towards the light (default: from the upper left behind the "
            "camera)")
        ("ambient", po::value(&ambient)->default_value(0.3, "0.3"), "shading: ambient weight (no unit)")
        ("diffuse", po::value(&diffuse)->default_value(0.7, "0.7"), "shading: diffuse weight (no unit)")
        ("specular", po::value(&specular)->default_value(0.3, "0.3"), "shading: specular weight (no unit)")
        ("shininess", po::value(&shininess)->default_value(24.0, "24"), "shading: specular exponent (no unit)")
        ("bilateral-sigma", po::value(&bilateralSigma)->default_value(0.1, "0.1"),
            "bilateral filter range sigma, as a fraction of the transfer function range");
    // clang-format on
    scene.addTransfer(opts);
    // clang-format off
    opts.add_options()
        ("step", po::value(&step)->default_value(1.0, "1"), "distance between sample planes, in voxels");
    // clang-format on
    scene.addCutoff(opts);
    scene.addCamera(opts);
    // clang-format off
    opts.add_options()
        ("brick", po::value(&brick)->default_value(brick::kDefaultBrickSize),
            "brick core edge in voxels (a multiple of 8, 8 to 512)")
        ("tile", po::value(&tile)->default_value(8),
            "work-group tile edge in pixels (1, 2, 4, 8 or 16)");
    // clang-format on
    scene.addDevice(opts);
    // clang-format off
    opts.add_options()
        ("path", po::value(&path)->default_value("auto"),
            "kernel path: direct (a work-item per ray), lockstep (tile marches plane by plane), "
            "march (lockstep + marching cache in local memory), auto (the path 'vdbmarch tune "
            "--store' measured fastest for this device and filter, else march; where local "
            "memory is RAM, tiles whose window is wide for their rays go to direct)")
        ("frames", po::value(&frames)->default_value(1),
            "turntable: render N frames orbiting the volume, written as NAME_0000.EXT, ... "
            "(bricks stay resident between frames)")
        ("orbit", po::value(&orbit)->default_value(360.0, "360"),
            "turntable: degrees the camera turns over all frames, about its up axis through "
            "the --lookat point (default: the volume's centre)")
        ("host-memory", po::value(&hostMemory),
            "host memory for voxels, e.g. 1G (default: no limit); a FILE is then opened with "
            "delayed loading and its voxels read as bricks need them")
        ("no-constant-bricks",
            "extract and upload every brick, also those whose voxels are all one value (by "
            "default they share one pool slot per value; the image is the same)")
        ("no-program-cache",
            "build the OpenCL program from source, neither loading nor storing its binary in "
            "the program cache ($XDG_CACHE_HOME/vdbmarch/programs, else "
            "~/.cache/vdbmarch/programs; not used on PoCL, which keeps its own kernel cache, "
            "unless VDBMARCH_PROGRAM_CACHE=always)")
        ("stats", "print timings and counts to stderr")
        ("stats-json", po::value(&statsJson), "write the statistics as JSON to this file")
        ("quiet,q", "print nothing but errors (and no progress bar)")
        ("config", po::value(&config),
            "read options from this file ('key = value' lines with these options' names, e.g. "
            "written by 'vdbmarch tune --write-config'); the command line wins");
    // clang-format on
    po::variables_map vm = parseWithInput(argc, argv, opts, scene.input);
    if (vm.count("config") && !vm.count("help"))
        storeConfigFile(vm["config"].as<std::string>(), opts, vm);
    if (vm.count("help")) {
        printHelp(opts);
        return kExitOk;
    }
    po::notify(vm);
    const auto start = Clock::now();
    const bool quiet = vm.count("quiet") > 0 || !session.writes();

    render::RenderSettings s;
    s.filter = filters::parseFilter(filter).kind;
    if (shading == "auto") {
        s.shading = filters::Shading::Auto;
    } else if (shading == "phong") {
        s.shading = filters::Shading::Phong;
    } else if (shading == "none") {
        s.shading = filters::Shading::None;
    } else {
        MC_THROW(InputError, "--shading '", shading,
                 "' is not known (accepted: auto, phong, none)");
    }
    s.ao = vm.count("ao") > 0;
    s.aoRadius = aoRadius;
    s.aoStrength = aoStrength;
    if (vm.count("light"))
        s.light = parseVec3("light", light);
    s.ambient = ambient;
    s.diffuse = diffuse;
    s.specular = specular;
    s.shininess = shininess;
    s.bilateralSigma = bilateralSigma;
    scene.apply(vm, s);
    if (vm.count("mode"))
        s.mode = render::parseMode(mode);
    if (vm.count("isovalue"))
        s.isovalue = isovalue;
    s.shader = render::parseShader(shader);
    s.depthOpacity = depthOpacity;
    s.step = step;
    s.brickSize = brick;
    s.tile = tile;
    if (path != "auto")
        s.path = device::parsePath(path);
    s.tunedPaths = tunedPathsFile();
    if (vm.count("host-memory"))
        s.hostMemory = parseSize("host-memory", hostMemory);
    s.constantBricks = vm.count("no-constant-bricks") == 0;
    io::WriteOptions writeOptions;
    writeOptions.exrType = vm.count("half") ? io::ExrPixelType::Half : io::ExrPixelType::Float;
    if (background != "none")
        writeOptions.background = parseColour("background", background, "none");
    writeOptions.exrCompression = io::parseExrCompression(exrCompression);
    if (zipLevel < 0 || zipLevel > 9)
        MC_THROW(InputError, "--zip-level ", zipLevel, " is not 0 to 9");
    writeOptions.zipLevel = zipLevel;
    render::validateSettings(s);
    for (const std::string& warning : render::settingsWarnings(s)) {
        if (session.writes())
            std::cerr << "vdbmarch render: warning: " << warning << "\n";
    }

    if (frames < 1)
        MC_THROW(InputError, "--frames ", frames, " must be at least 1");
    // Frame i of a turntable goes to NAME_iiii.EXT.
    auto outputOf = [&](const std::string& file, int i) {
        if (frames == 1)
            return file;
        const std::filesystem::path p(file);
        char number[16];
        std::snprintf(number, sizeof number, "_%04d", i);
        return (p.parent_path() / (p.stem().string() + number + p.extension().string())).string();
    };

    // Fail on an unwritable output before the work, not after it.
    session.collective([&] {
        for (int i = 0; session.writes() && i < frames; ++i) {
            for (const std::string& output : outputs)
                io::checkWritable(outputOf(output, i));
            if (vm.count("stats-json"))
                io::checkCanCreate(outputOf(statsJson, i));
        }
    });

    // The device is found while the file is read: neither needs the other.
    std::future<std::unique_ptr<device::Context>> pendingContext =
        std::async(std::launch::async, [&session, selector = scene.device()] {
            return std::make_unique<device::Context>(session.deviceSelector(selector));
        });
    render::OuterTimes outer;
    const auto openStart = Clock::now();
    // Under a host budget a file is opened with delayed loading: voxels are read as needed.
    // So it is under mpirun, where each process reads only what its bricks touch.
    const std::string& input = scene.input;
    std::optional<io::GridSource> opened;
    session.collective([&] {
        opened.emplace(input.empty()
                           ? io::GridSource(makeBuiltinScene(scene.scene(), scene.mlSize()))
                       : s.hostMemory > 0 || session.active()
                           ? io::GridSource::openDelayed(input, scene.grid())
                           : io::GridSource(io::readFloatGrid(input, scene.grid())));
    });
    io::GridSource& source = *opened;
    outer.openSeconds = secondsSince(openStart);

    std::vector<render::CameraSettings> cameras{s.camera};
    if (frames > 1)
        cameras = render::orbitCameras(s.camera, source.grid(), frames, orbit);

    std::unique_ptr<device::Context> contextOwner;
    session.collective([&] { contextOwner = pendingContext.get(); });
    device::Context& context = *contextOwner;
    for (const std::string& warning : render::deviceWarnings(s, context.info())) {
        if (session.writes())
            std::cerr << "vdbmarch render: warning: " << warning << "\n";
    }
    device::ProgramCache programs(
        context, vm.count("no-program-cache") ? "" : device::userProgramCacheFolder(),
        programCacheAlways());
    render::Renderer renderer(context, programs);
    for (int i = 0; i < frames; ++i) {
        const auto frameStart = Clock::now();
        s.camera = cameras[i];
        s.keepBricks = i + 1 < frames;
        if (vm.count("print-camera") && session.writes()) {
            const openvdb::FloatGrid& g = source.grid();
            const openvdb::BBoxd bounds =
                render::worldBounds(g.transform(), g.evalActiveVoxelBoundingBox());
            std::cout << render::resolveCamera(s.camera, bounds).asOptions() << std::endl;
        }
        render::RenderStats stats;
        ProgressBar bar(!quiet);
        io::Image image = session.render(renderer, source, s, stats,
                                         [&](const render::RenderProgress& p) { bar.update(p); });
        bar.done();
        image.attributes["vdbmarch:input"] =
            input.empty() ? "built-in scene " + scene.scene() : input;

        const auto writeStart = Clock::now();
        std::vector<std::string> files;
        files.reserve(outputs.size());
        for (const std::string& o : outputs)
            files.push_back(outputOf(o, i));
        session.collective([&] {
            if (session.writes())
                io::writeImages(files, image, writeOptions);
        });
        outer.writeSeconds = secondsSince(writeStart);
        std::string out;
        for (const std::string& f : files)
            out += (out.empty() ? "" : ", ") + f;
        outer.totalSeconds = secondsSince(i == 0 ? start : frameStart);
        if (vm.count("stats"))
            std::cerr << session.statsText(stats, outer);
        if (vm.count("stats-json")) {
            const std::string json = session.statsJson(stats, outer);
            session.collective([&] {
                if (session.writes())
                    io::writeTextAtomically(outputOf(statsJson, i), json);
            });
        }
        if (!quiet && !vm.count("stats")) {
            std::cerr << "vdbmarch render: wrote " << out << " (" << s.camera.width << "x"
                      << s.camera.height << ", " << stats.samples << " samples, "
                      << outer.totalSeconds << " s)\n";
        }
        outer.openSeconds = 0.0;  // the file was opened once, for the first frame
    }
    return kExitOk;
}

}  // namespace vdbmarch::cli
