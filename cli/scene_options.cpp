#include "cli/scene_options.h"

#include "cli/options.h"
#include "io/errors.h"
#include "io/vdb_reader.h"
#include "samples/synthetic.h"

#include <sstream>

namespace po = boost::program_options;

namespace vdbmarch::cli {

namespace {
const char* kScenes = "cloud, sphere, marschner-lobb, sparse";
}

void SceneOptions::add(po::options_description& opts,
                       const std::string& defaultRes,
                       double defaultCutoff) {
    std::ostringstream cutoffText;
    cutoffText << defaultCutoff;
    // clang-format off
    opts.add_options()
        ("grid", po::value(&grid), "name of the grid to use (default: the first float grid)")
        ("scene", po::value(&scene)->default_value("cloud"),
            (std::string("built-in scene used when no FILE is given: ") + kScenes).c_str())
        ("ml-size", po::value(&mlSize)->default_value(41),
            "voxels per side of the marschner-lobb scene")
        ("transfer,t", po::value(&transfer)->default_value("density"),
            "transfer function: a preset (density, heat, ct, mri) or a file "
            "(lines 'value r g b sigma')")
        ("tf-range", po::value(&tfRange),
            "LO,HI value range of the transfer function (default: the grid's value range)")
        ("density-scale", po::value(&densityScale)->default_value(0.1, "0.1"),
            "extinction per voxel of path length per unit of value")
        ("cutoff", po::value(&cutoff)->default_value(defaultCutoff, cutoffText.str()),
            "transmittance below which a ray stops (0: never)")
        ("res", po::value(&res)->default_value(defaultRes), "image size WxH in pixels")
        ("camera", po::value(&camera)->default_value("persp"), "persp[ective] or ortho[graphic]")
        ("translate", po::value(&translate),
            "X,Y,Z camera position in world units (default: framing the volume)")
        ("rotate", po::value(&rotate),
            "X,Y,Z camera rotation in degrees (x, then y, then z); without --translate the "
            "camera frames the volume along the rotated view direction")
        ("lookat", po::value(&lookat), "X,Y,Z world point the camera looks at")
        ("up", po::value(&up)->default_value("0,1,0"), "X,Y,Z up vector used with --lookat")
        ("fov", po::value(&fov)->default_value(44.8, "44.8"),
            "horizontal field of view of the perspective camera, in degrees")
        ("frame", po::value(&frame)->default_value(0.0, "0"),
            "width of the orthographic camera's frame in world units (0: frame the volume)")
        ("near", po::value(&nearDepth)->default_value(1e-3, "0.001"),
            "near clipping depth along the view axis, world units")
        ("far", po::value(&farDepth)->default_value(3.4e38, "3.4e38"),
            "far clipping depth along the view axis, world units")
        ("device", po::value(&device)->default_value(""),
            "OpenCL device: index or name substring (see 'vdbmarch info --devices')")
        ("device-memory", po::value(&deviceMemory),
            "device memory budget for every configuration, e.g. 512M (default: 3/4 of the "
            "device's memory); configurations it cannot hold are skipped");
    // clang-format on
}

void SceneOptions::apply(const po::variables_map& vm, render::RenderSettings& s) const {
    s.transfer = transfer;
    if (vm.count("tf-range"))
        s.tfRange = parseRange("tf-range", tfRange);
    if (vm.count("device-memory"))
        s.deviceMemory = parseSize("device-memory", deviceMemory);
    s.densityScale = densityScale;
    s.cutoff = cutoff;
    const auto [w, h] = parseResolution("res", res);
    s.camera.width = w;
    s.camera.height = h;
    if (camera == "persp" || camera == "perspective") {
        s.camera.orthographic = false;
    } else if (camera == "ortho" || camera == "orthographic") {
        s.camera.orthographic = true;
    } else {
        MC_THROW(InputError, "--camera '", camera, "' is not persp or ortho");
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
    if (mlSize < 2 || mlSize > 1024)
        MC_THROW(InputError, "--ml-size ", mlSize, " must lie in 2..1024");
}

openvdb::FloatGrid::Ptr SceneOptions::load() const {
    if (!input.empty())
        return io::readFloatGrid(input, grid);
    if (scene == "cloud")
        return samples::makeNoiseCloud(128, 7);
    if (scene == "sphere")
        return samples::makeFogSphere(48.0, 1.0);
    if (scene == "marschner-lobb")
        return samples::makeMarschnerLobb(mlSize);
    if (scene == "sparse")
        return samples::makeSparseScene(512, 60, 3);
    MC_THROW(InputError, "unknown --scene '", scene, "' (accepted: ", kScenes, ")");
}

std::string SceneOptions::name() const {
    if (!input.empty())
        return input;
    if (scene == "marschner-lobb")
        return "marschner-lobb " + std::to_string(mlSize) + "^3";
    return scene;
}

}  // namespace vdbmarch::cli
