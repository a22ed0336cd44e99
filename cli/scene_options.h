// The options that say what a command renders and from where, shared by every command that
// renders (render, tune, bench): the input (a file's grid or a built-in scene), the transfer
// function, the camera and the device. One definition, so that the commands accept the same
// names with the same meanings, defaults and help.
#pragma once

#include "render/renderer.h"

#include <boost/program_options.hpp>
#include <openvdb/openvdb.h>

#include <string>
#include <vector>

namespace vdbmarch::cli {

/// A built-in scene: what `--scene NAME` renders when no file is given.
struct BuiltinScene {
    const char* name;
    /// Makes the grid; `size` is --ml-size (only the marschner-lobb scene reads it).
    openvdb::FloatGrid::Ptr (*make)(int size);
};

/// Every built-in scene, in the order help texts list them.
const std::vector<BuiltinScene>& builtinScenes();
/// "cloud, sphere, ..." for help texts and messages.
std::string builtinSceneNames();
/// The scene's grid. Throws InputError naming the scene and the accepted names.
openvdb::FloatGrid::Ptr makeBuiltinScene(const std::string& name, int size);

/// What differs between the commands that share the options.
struct SceneDefaults {
    std::string res = "1920x1080";
    double cutoff = 1e-3;
    /// Appended to --device-memory's help: what the command does with the budget.
    std::string deviceMemoryNote;
    /// The built-in scene rendered when no file is given.
    std::string scene = "cloud";
};

/// The shared options. Add them (all with add(), or in groups where a command's help orders
/// them among its own), parse with parseWithInput(..., input), notify, then apply().
class SceneOptions {
  public:
    explicit SceneOptions(SceneDefaults defaults = {});

    /// --grid, --scene, --ml-size.
    void addInput(boost::program_options::options_description& opts);
    /// --transfer, --tf-range, --density-scale.
    void addTransfer(boost::program_options::options_description& opts);
    /// --cutoff.
    void addCutoff(boost::program_options::options_description& opts);
    /// --res, --camera, --translate, --rotate, --lookat, --up, --fov, --frame, --near, --far.
    void addCamera(boost::program_options::options_description& opts);
    /// --device, --device-memory.
    void addDevice(boost::program_options::options_description& opts);
    /// Every group above, in that order.
    void add(boost::program_options::options_description& opts);

    /// Fills the camera, transfer function, cutoff and device memory of `s` from the parsed
    /// options (after notify). Throws InputError naming a bad option.
    void apply(const boost::program_options::variables_map& vm, render::RenderSettings& s) const;

    /// The grid: the file's (read whole), or the built-in scene's.
    openvdb::FloatGrid::Ptr load() const;
    /// The file name, or the built-in scene's name (with its size where it has one).
    std::string name() const;

    std::string input;  ///< the positional FILE.vdb (parseWithInput fills it); empty: a scene
    const std::string& grid() const { return mGrid; }
    const std::string& scene() const { return mScene; }
    int mlSize() const { return mMlSize; }
    const std::string& device() const { return mDevice; }
    bool isMarschnerLobb() const { return input.empty() && mScene == "marschner-lobb"; }

  private:
    SceneDefaults mDefaults;
    std::string mGrid, mScene, mTransfer, mTfRange, mRes, mCamera, mTranslate, mRotate, mLookat,
        mUp, mDevice, mDeviceMemory;
    double mDensityScale = 0.1, mCutoff = 1e-3, mFov = 44.8, mFrame = 0.0, mNear = 1e-3,
           mFar = 3.4e38;
    int mMlSize = 41;
};

}  // namespace vdbmarch::cli
