// The scene and camera options the tools (tune, bench) share with `vdbmarch render`: the same
// names, meanings and defaults, a subset of render's (the tools vary the rest themselves).
#pragma once

#include "render/renderer.h"

#include <boost/program_options.hpp>
#include <openvdb/openvdb.h>

#include <string>

namespace vdbmarch::cli {

struct SceneOptions {
    std::string input;  ///< the positional FILE.vdb (parseWithInput fills it)
    std::string grid, scene, transfer, tfRange, res, camera, translate, rotate, lookat, up, device,
        deviceMemory;
    double densityScale = 0.1, cutoff = 1e-3, fov = 44.8, frame = 0.0, nearDepth = 1e-3,
           farDepth = 3.4e38;
    int mlSize = 41;

    /// Adds the options to `opts`, with the given defaults for --res and --cutoff.
    void add(boost::program_options::options_description& opts,
             const std::string& defaultRes,
             double defaultCutoff);
    /// Fills the camera, transfer function and cutoff of `s` (after notify). Throws
    /// InputError naming a bad option.
    void apply(const boost::program_options::variables_map& vm, render::RenderSettings& s) const;
    /// The grid: the file's, or the built-in scene's.
    openvdb::FloatGrid::Ptr load() const;
    /// The file name or the built-in scene's name, for reports.
    std::string name() const;
    bool isMarschnerLobb() const { return input.empty() && scene == "marschner-lobb"; }
};

}  // namespace vdbmarch::cli
