#include "cli/scene_options.h"

#include "base/errors.h"
#include "cli/options.h"
#include "io/vdb_reader.h"
#include "render/transfer_function.h"
#include "samples/synthetic.h"

#include <sstream>

namespace po = boost::program_options;

namespace vdbmarch::cli {

const std::vector<BuiltinScene>& builtinScenes() {
    static const std::vector<BuiltinScene> scenes{
        {"cloud", [](int) { return samples::makeNoiseCloud(128, 7); }},
        {"sphere", [](int) { return samples::makeFogSphere(48.0, 1.0); }},
        {"marschner-lobb", [](int size) { return samples::makeMarschnerLobb(size); }},
        {"sparse", [](int) { return samples::makeSparseScene(512, 60, 3); }},
        {"levelset", [](int) { return samples::makeLevelSetSphere(40.0); }},
    };
    return scenes;
}

std::string builtinSceneNames() {
    std::string names;
    for (const BuiltinScene& scene : builtinScenes())
        names += (names.empty() ? "" : ", ") + std::string(scene.name);
    return names;
}

openvdb::FloatGrid::Ptr makeBuiltinScene(const std::string& name, int size) {
    for (const BuiltinScene& scene : builtinScenes()) {
        if (name == scene.name)
            return scene.make(size);
    }
    MC_THROW(InputError, "unknown --scene '", name, "' (accepted: ", builtinSceneNames(), ")");
}

SceneOptions::SceneOptions(SceneDefaults defaults) : mDefaults(std::move(defaults)) {}

void SceneOptions::addInput(po::options_description& opts) {
    // clang-format off
    opts.add_options()
        ("grid", po::value(&mGrid), "name of the grid to render (default: the first float grid)")
        ("scene", po::value(&mScene)->default_value(mDefaults.scene),
            ("built-in scene rendered when no FILE is given: " + builtinSceneNames()).c_str())
        ("ml-size", po::value(&mMlSize)->default_value(41),
            "voxels per side of the marschner-lobb scene (2 to 1024)");
    // clang-format on
}

void SceneOptions::addTransfer(po::options_description& opts) {
    // clang-format off
    opts.add_options()
        ("transfer,t", po::value(&mTransfer)->default_value("density"),
            ("transfer function: a preset (" + render::transferPresetNames() +
             ") or a file (lines 'value r g b sigma')").c_str())
        ("tf-range", po::value(&mTfRange),
            "LO,HI value range of the transfer function (default: the grid's value range "
            "[min(0, min), max])")
        ("density-scale", po::value(&mDensityScale)->default_value(0.1, "0.1"),
            "extinction per voxel of path length per unit of value (presets; multiplies file "
            "sigmas)");
    // clang-format on
}

void SceneOptions::addCutoff(po::options_description& opts) {
    std::ostringstream cutoffText;
    cutoffText << mDefaults.cutoff;
    opts.add_options()("cutoff",
                       po::value(&mCutoff)->default_value(mDefaults.cutoff, cutoffText.str()),
                       "transmittance below which a ray stops (0: never)");
}

void SceneOptions::addCamera(po::options_description& opts) {
    // clang-format off
    opts.add_options()
        ("res", po::value(&mRes)->default_value(mDefaults.res), "image size WxH in pixels")
        ("camera", po::value(&mCamera)->default_value("persp"), "persp[ective] or ortho[graphic]")
        ("translate", po::value(&mTranslate),
            "X,Y,Z camera position in world units (default: framing the volume)")
        ("rotate", po::value(&mRotate),
            "X,Y,Z camera rotation in degrees, applied about x, then y, then z (default: look "
            "at the centre of the volume); without --translate the camera frames the volume "
            "along the rotated view direction (-z), looking at its centre from the default "
            "camera's distance")
        ("lookat", po::value(&mLookat), "X,Y,Z world point the camera looks at (default: none; see --rotate)")
        ("up", po::value(&mUp)->default_value("0,1,0"), "X,Y,Z up vector used with --lookat")
        ("fov", po::value(&mFov)->default_value(44.8, "44.8"),
            "horizontal field of view of the perspective camera, in degrees")
        ("frame", po::value(&mFrame)->default_value(0.0, "0"),
            "width of the orthographic camera's frame in world units (0: frame the volume)")
        ("near", po::value(&mNear)->default_value(1e-3, "0.001"),
            "near clipping depth along the view axis, world units")
        ("far", po::value(&mFar)->default_value(3.4e38, "3.4e38"),
            "far clipping depth along the view axis, world units");
    // clang-format on
}

void SceneOptions::addDevice(po::options_description& opts) {
    // clang-format off
    opts.add_options()
        ("device", po::value(&mDevice)->default_value(""),
            "OpenCL device: index or name substring (default: first GPU, else first device; "
            "see 'vdbmarch info --devices')")
        ("device-memory", po::value(&mDeviceMemory),
            ("device memory for the brick pool, frame buffers and work lists, e.g. 512M or 2G "
             "(default: on a GPU 3/4 of its global memory; where the device's memory is host "
             "memory, a CPU device, what the frame's bricks need, at most 512M and a quarter of "
             "the free memory; for a single frame, at most 64M of bricks streamed through)" +
             mDefaults.deviceMemoryNote).c_str());
    // clang-format on
}

void SceneOptions::add(po::options_description& opts) {
    addInput(opts);
    addTransfer(opts);
    addCutoff(opts);
    addCamera(opts);
    addDevice(opts);
}

void SceneOptions::apply(const po::variables_map& vm, render::RenderSettings& s) const {
    if (mMlSize < 2 || mMlSize > 1024)
        MC_THROW(InputError, "--ml-size ", mMlSize, " must lie in 2..1024");
    s.transfer = mTransfer;
    if (vm.count("tf-range"))
        s.tfRange = parseRange("tf-range", mTfRange);
    s.densityScale = mDensityScale;
    s.cutoff = mCutoff;
    const auto [w, h] = parseResolution("res", mRes);
    s.camera.width = w;
    s.camera.height = h;
    if (mCamera == "persp" || mCamera == "perspective") {
        s.camera.orthographic = false;
    } else if (mCamera == "ortho" || mCamera == "orthographic") {
        s.camera.orthographic = true;
    } else {
        MC_THROW(InputError, "--camera '", mCamera,
                 "' is not known (accepted: persp, perspective, ortho, orthographic)");
    }
    if (vm.count("translate"))
        s.camera.translate = parseVec3("translate", mTranslate);
    if (vm.count("rotate"))
        s.camera.rotate = parseVec3("rotate", mRotate);
    if (vm.count("lookat"))
        s.camera.lookat = parseVec3("lookat", mLookat);
    s.camera.up = parseVec3("up", mUp);
    s.camera.fovDegrees = mFov;
    s.camera.frame = mFrame;
    s.camera.nearDepth = mNear;
    s.camera.farDepth = mFar;
    if (vm.count("device-memory"))
        s.deviceMemory = parseSize("device-memory", mDeviceMemory);
}

openvdb::FloatGrid::Ptr SceneOptions::load() const {
    if (!input.empty())
        return io::readFloatGrid(input, mGrid);
    return makeBuiltinScene(mScene, mMlSize);
}

std::string SceneOptions::name() const {
    if (!input.empty())
        return input;
    if (mScene == "marschner-lobb")
        return "marschner-lobb " + std::to_string(mMlSize) + "^3";
    return mScene;
}

}  // namespace vdbmarch::cli
