// Render modes (--mode dvr|mip|iso), surface shaders (--shader) and what a finished frame's
// accumulators mean in each: the conversion from the device's per-pixel accumulators to the
// image (colour, alpha, depth). The per-sample maths is in device/kernels/raycast.cl and
// filters/surface_shared.h; docs/MODES.md describes the modes.
#pragma once

#include "device/frame_shared.h"
#include "io/image.h"

#include <openvdb/openvdb.h>

#include <optional>
#include <string>
#include <vector>

namespace vdbmarch::render {

enum class RenderMode { Dvr = MC_MODE_DVR, Mip = MC_MODE_MIP, Iso = MC_MODE_ISO };
enum class SurfaceShader {
    Phong = MC_SHADER_PHONG,
    Diffuse = MC_SHADER_DIFFUSE,
    Matte = MC_SHADER_MATTE,
    Normal = MC_SHADER_NORMAL,
    Position = MC_SHADER_POSITION
};

const char* modeName(RenderMode mode);
/// Throws InputError naming --mode and the accepted values.
RenderMode parseMode(const std::string& name);
const char* shaderName(SurfaceShader shader);
/// Throws InputError naming --shader and the accepted values.
SurfaceShader parseShader(const std::string& name);

/// Default opacity at which the dvr depth channel is taken (--depth-opacity).
constexpr double kDefaultDepthOpacity = 0.1;

/// What a frame's mode needs, resolved from the settings and the grid (see planMode).
struct ModePlan {
    RenderMode mode = RenderMode::Dvr;
    bool levelSet = false;    ///< the grid is of class level set
    double isovalue = 0.0;    ///< iso: the surface's value
    double insideSign = 1.0;  ///< +1: inside where value >= isovalue (fog); -1: <= (level sets)
    double background = 0.0;  ///< the grid's background value
    double depthOpacity = kDefaultDepthOpacity;  ///< dvr: opacity at which the depth is taken
    double mipAlphaScale = 1.0;  ///< mip: 1 / the transfer function's peak sigma (0: none)
    SurfaceShader shader = SurfaceShader::Phong;

    /// Optical depth at which the dvr depth is taken: -log(1 - depthOpacity).
    double depthTau() const;
};

/// Resolves the mode of a frame: `mode` empty means iso for level sets, dvr otherwise; an
/// empty `isovalue` means 0 for level sets and the middle of [tfLo, tfHi] for fog volumes.
/// Throws InputError when the isovalue is not finite, when the background lies inside the
/// surface (no ray could start outside it), or when depthOpacity is not in (0, 1).
ModePlan planMode(const openvdb::FloatGrid& grid,
                  std::optional<RenderMode> mode,
                  std::optional<double> isovalue,
                  SurfaceShader shader,
                  double depthOpacity,
                  double tfLo,
                  double tfHi,
                  double tfPeakSigma);

/// Fills the surface fields of McShading: the shader and the affine map of the position
/// shader, from index space relative to `origin` to (world - box min) / box extent over
/// `worldBox` (the world bounds of the active voxels, as vdb_render uses).
void setSurfaceShading(McShading& shading,
                       SurfaceShader shader,
                       const openvdb::math::Transform& transform,
                       const openvdb::Coord& origin,
                       const openvdb::BBoxd& worldBox);

/// Writes the mode's fields into the device frame, tauMax included (call after toDeviceFrame):
/// a ray has stopped once acc[3] > tauMax in every mode, so whatever tests that (the kernels,
/// occlusion between layers) needs no mode of its own.
void setDeviceMode(McFrame& frame, const ModePlan& plan);

/// The image of a finished frame from the two accumulators of each pixel (4 floats each, in
/// pixel order; device/frame_shared.h): premultiplied RGBA and the depth channel (depth along
/// the view axis in world units; +infinity where a ray found no depth). The image's RGBA takes
/// over the storage of `acc` (pass it moved where it is not needed after).
io::Image imageFromAccumulators(std::vector<float> acc,
                                const std::vector<float>& aux,
                                int width,
                                int height,
                                const ModePlan& plan);

/// Adds the mode's settings to the image's EXR header attributes (vdbmarch:mode, ...).
void addModeAttributes(io::Image& image, const ModePlan& plan);

}  // namespace vdbmarch::render
