// vdbmarch render: options -> render::RenderSettings -> render::renderFrame -> io::writeImage.
#include "brick/brick.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/options.h"
#include "cli/progress_bar.h"
#include "device/context.h"
#include "filters/filter.h"
#include "io/atomic_file.h"
#include "io/errors.h"
#include "io/grid_source.h"
#include "io/image.h"
#include "io/vdb_reader.h"
#include "render/frame.h"
#include "render/renderer.h"
#include "render/stats.h"
#include "render/turntable.h"
#include "samples/synthetic.h"

#include <boost/program_options.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

namespace po = boost::program_options;

namespace vdbmarch::cli {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

const char* kScenes = "cloud, sphere, marschner-lobb, sparse, levelset";

// A dark grey (sRGB 89 of 255): white smoke and dark, dense volumes both show on it, where
// straight alpha showed white smoke as nothing on a white page.
const char* kDefaultBackground = "0.1,0.1,0.1";

openvdb::FloatGrid::Ptr builtinScene(const std::string& name) {
    if (name == "cloud")
        return samples::makeNoiseCloud(128, 7);
    if (name == "sphere")
        return samples::makeFogSphere(48.0, 1.0);
    if (name == "marschner-lobb")
        return samples::makeMarschnerLobb(41);
    if (name == "sparse")
        return samples::makeSparseScene(512, 60, 3);
    if (name == "levelset")
        return samples::makeLevelSetSphere(40.0);
    MC_THROW(InputError, "unknown --scene '", name, "' (accepted: ", kScenes, ")");
}
}  // namespace

int runRender(int argc, char** argv) {
    std::vector<std::string> outputs;
    std::string input, grid, filter, transfer, tfRange, res, camera, translate, rotate, lookat, up,
        deviceSel, path, scene, statsJson, shading, light, deviceMemory, hostMemory, config, mode,
        shader, background, exrCompression;
    double densityScale{}, step{}, fov{}, frame{}, nearDepth{}, farDepth{}, cutoff{}, aoStrength{},
        ambient{}, diffuse{}, specular{}, shininess{}, bilateralSigma{}, orbit{}, isovalue{},
        depthOpacity{};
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
        ("half", "write EXR colour channels as 16-bit half floats (default: 32-bit float)")
        ("grid", po::value(&grid), "name of the grid to render (default: the first float grid)")
        ("scene", po::value(&scene)->default_value("cloud"),
            (std::string("built-in scene rendered when no FILE is given: ") + kScenes).c_str())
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
            "bilateral filter range sigma, as a fraction of the transfer function range")
        ("transfer,t", po::value(&transfer)->default_value("density"),
            "transfer function: a preset (density, heat, ct, mri) or a file "
            "(lines 'value r g b sigma')")
        ("tf-range", po::value(&tfRange),
            "LO,HI value range of the transfer function (default: the grid's value range "
            "[min(0, min), max])")
        ("density-scale", po::value(&densityScale)->default_value(0.1, "0.1"),
            "extinction per voxel of path length per unit of value (presets; multiplies file "
            "sigmas)")
        ("step", po::value(&step)->default_value(1.0, "1"), "distance between sample planes, in voxels")
        ("cutoff", po::value(&cutoff)->default_value(1e-3, "0.001"),
            "transmittance below which a ray stops (0: never)")
        ("res", po::value(&res)->default_value("1920x1080"), "image size WxH in pixels")
        ("camera", po::value(&camera)->default_value("persp"), "persp[ective] or ortho[graphic]")
        ("translate", po::value(&translate),
            "X,Y,Z camera position in world units (default: framing the volume)")
        ("rotate", po::value(&rotate),
            "X,Y,Z camera rotation in degrees, applied about x, then y, then z (default: look "
            "at the centre of the volume); without --translate the camera frames the volume "
            "along the rotated view direction (-z), looking at its centre from the default "
            "camera's distance")
        ("lookat", po::value(&lookat), "X,Y,Z world point the camera looks at (default: none; see --rotate)")
        ("up", po::value(&up)->default_value("0,1,0"), "X,Y,Z up vector used with --lookat")
        ("fov", po::value(&fov)->default_value(44.8, "44.8"),
            "horizontal field of view of the perspective camera, in degrees")
        ("frame", po::value(&frame)->default_value(0.0, "0"),
            "width of the orthographic camera's frame in world units (0: frame the volume)")
        ("near", po::value(&nearDepth)->default_value(1e-3, "0.001"),
            "near clipping depth along the view axis, world units")
        ("far", po::value(&farDepth)->default_value(3.4e38, "3.4e38"),
            "far clipping depth along the view axis, world units")
        ("brick", po::value(&brick)->default_value(brick::kDefaultBrickSize),
            "brick core edge in voxels (a multiple of 8, 8 to 512)")
        ("tile", po::value(&tile)->default_value(8),
            "work-group tile edge in pixels (1, 2, 4, 8 or 16)")
        ("device", po::value(&deviceSel)->default_value(""),
            "OpenCL device: index or name substring (default: first GPU, else first device; "
            "see 'vdbmarch info --devices')")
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
        ("device-memory", po::value(&deviceMemory),
            "device memory for the brick pool, frame buffers and work lists, e.g. 512M or 2G "
            "(default: on a GPU 3/4 of its global memory; where the device's memory is host "
            "memory, a CPU device, what the frame's bricks need, at most 512M and a quarter of "
            "the free memory); bricks stream through the pool in batches and stay resident "
            "while it has room")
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
    po::variables_map vm = parseWithInput(argc, argv, opts, input);
    if (vm.count("config") && !vm.count("help"))
        storeConfigFile(vm["config"].as<std::string>(), opts, vm);
    if (vm.count("help")) {
        printHelp(opts);
        return kExitOk;
    }
    po::notify(vm);
    const auto start = Clock::now();
    const bool quiet = vm.count("quiet") > 0;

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
    s.transfer = transfer;
    if (vm.count("tf-range"))
        s.tfRange = parseRange("tf-range", tfRange);
    s.densityScale = densityScale;
    if (vm.count("mode"))
        s.mode = render::parseMode(mode);
    if (vm.count("isovalue"))
        s.isovalue = isovalue;
    s.shader = render::parseShader(shader);
    s.depthOpacity = depthOpacity;
    s.step = step;
    s.cutoff = cutoff;
    s.brickSize = brick;
    s.tile = tile;
    const auto [w, h] = parseResolution("res", res);
    s.camera.width = w;
    s.camera.height = h;
    if (camera == "persp" || camera == "perspective") {
        s.camera.orthographic = false;
    } else if (camera == "ortho" || camera == "orthographic") {
        s.camera.orthographic = true;
    } else {
        MC_THROW(InputError, "--camera '", camera,
                 "' is not known (accepted: persp, perspective, ortho, orthographic)");
    }
    if (vm.count("translate"))
        s.camera.translate = parseVec3("translate", translate);
    if (vm.count("rotate"))
        s.camera.rotate = parseVec3("rotate", rotate);
    if (vm.count("lookat"))
        s.camera.lookat = parseVec3("lookat", lookat);
    s.camera.up = parseVec3("up", up);
    s.camera.fovDegrees = fov;
    s.camera.frame = frame;
    s.camera.nearDepth = nearDepth;
    s.camera.farDepth = farDepth;
    if (path != "auto")
        s.path = device::parsePath(path);
    s.tunedPaths = tunedPathsFile();
    if (vm.count("device-memory"))
        s.deviceMemory = parseSize("device-memory", deviceMemory);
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
    for (const std::string& warning : render::settingsWarnings(s))
        std::cerr << "vdbmarch render: warning: " << warning << "\n";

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
    for (int i = 0; i < frames; ++i) {
        for (const std::string& output : outputs)
            io::checkWritable(outputOf(output, i));
        if (vm.count("stats-json"))
            io::checkCanCreate(outputOf(statsJson, i));
    }

    render::OuterTimes outer;
    const auto openStart = Clock::now();
    // Under a host budget a file is opened with delayed loading: voxels are read as needed.
    io::GridSource source = input.empty()      ? io::GridSource(builtinScene(scene))
                            : s.hostMemory > 0 ? io::GridSource::openDelayed(input, grid)
                                               : io::GridSource(io::readFloatGrid(input, grid));
    outer.openSeconds = secondsSince(openStart);

    std::vector<render::CameraSettings> cameras{s.camera};
    if (frames > 1)
        cameras = render::orbitCameras(s.camera, source.grid(), frames, orbit);

    device::Context context(deviceSel);
    for (const std::string& warning : render::deviceWarnings(s, context.info()))
        std::cerr << "vdbmarch render: warning: " << warning << "\n";
    device::ProgramCache programs(context, vm.count("no-program-cache") ? "" : programCacheFolder(),
                                  programCacheAlways());
    render::Renderer renderer(context, programs);
    for (int i = 0; i < frames; ++i) {
        const auto frameStart = Clock::now();
        s.camera = cameras[i];
        if (vm.count("print-camera")) {
            const openvdb::FloatGrid& g = source.grid();
            const openvdb::BBoxd bounds =
                render::worldBounds(g.transform(), g.evalActiveVoxelBoundingBox());
            std::cout << render::resolveCamera(s.camera, bounds).asOptions() << std::endl;
        }
        render::RenderStats stats;
        ProgressBar bar(!quiet);
        io::Image image = renderer.render(source, s, stats,
                                          [&](const render::RenderProgress& p) { bar.update(p); });
        bar.done();
        image.attributes["vdbmarch:input"] = input.empty() ? "built-in scene " + scene : input;

        const auto writeStart = Clock::now();
        std::vector<std::string> files;
        for (const std::string& o : outputs)
            files.push_back(outputOf(o, i));
        io::writeImages(files, image, writeOptions);
        outer.writeSeconds = secondsSince(writeStart);
        std::string out;
        for (const std::string& f : files)
            out += (out.empty() ? "" : ", ") + f;
        outer.totalSeconds = secondsSince(i == 0 ? start : frameStart);
        if (vm.count("stats"))
            std::cerr << render::statsText(stats, outer);
        if (vm.count("stats-json"))
            io::writeTextAtomically(outputOf(statsJson, i), render::statsJson(stats, outer));
        if (!quiet && !vm.count("stats")) {
            std::cerr << "vdbmarch render: wrote " << out << " (" << w << "x" << h << ", "
                      << stats.samples << " samples, " << outer.totalSeconds << " s)\n";
        }
        outer.openSeconds = 0.0;  // the file was opened once, for the first frame
    }
    return kExitOk;
}

}  // namespace vdbmarch::cli
