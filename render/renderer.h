// One frame through the device: bricks the grid, orders the bricks front to back, uploads them
// and launches a kernel per layer. The entry point the CLI and the tools call.
#pragma once

#include "device/context.h"
#include "device/program.h"
#include "device/raycaster.h"
#include "filters/filter.h"
#include "io/image.h"
#include "render/camera.h"
#include "render/frame.h"
#include "render/modes.h"
#include "render/transfer_function.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace vdbmarch::render {

struct RenderSettings {
    CameraSettings camera;
    filters::FilterKind filter = filters::FilterKind::Trilinear;
    filters::Shading shading = filters::Shading::Auto;
    bool ao = false;          ///< ambient-occlusion term with any filter
    int aoRadius = 2;         ///< voxels
    double aoStrength = 1.0;  ///< multiplies the local optical depth
    /// World direction towards the light; empty: from the upper left behind the camera.
    std::optional<openvdb::Vec3d> light;
    double ambient = 0.3, diffuse = 0.7, specular = 0.3, shininess = 24.0;
    double bilateralSigma = 0.1;  ///< range sigma, as a fraction of the transfer function range
    std::string transfer = "density";  ///< preset name or file path
    std::optional<std::pair<double, double>> tfRange;
    double densityScale = 0.1;  ///< sigma per voxel per unit of value (presets)
    double step = 1.0;          ///< plane spacing in voxels
    int brickSize = 32;
    int tile = 8;          ///< work-group tile edge in pixels (divides MC_AXIS_BLOCK)
    double cutoff = 1e-3;  ///< transmittance below which a ray stops
    /// Skip bricks whose values classify as transparent (off only to compare images).
    bool cullTransparent = true;
    /// Local memory a march work-group may use, bytes; 0: the device's local memory size.
    std::uint64_t localMemoryLimit = 0;
    /// Kernel path; empty: chosen per device (march where local memory is on chip, else
    /// lockstep).
    std::optional<device::Path> path;
    /// Render mode; empty: iso for level sets, dvr otherwise (render/modes.h).
    std::optional<RenderMode> mode;
    /// iso: the surface's value; empty: 0 for level sets, the middle of the TF range for fog.
    std::optional<double> isovalue;
    SurfaceShader shader = SurfaceShader::Phong;  ///< iso: how hits are shaded
    double depthOpacity = kDefaultDepthOpacity;   ///< dvr: opacity at which the depth is taken
};

/// The path `auto` picks for a device.
device::Path autoPath(const device::DeviceInfo& info);

struct RenderStats {
    std::string device;
    std::string path;
    std::string filter;
    int brickSize = 0;
    int haloLo = 0, haloHi = 0;
    double brickSeconds = 0.0;  ///< covering the topology and extracting voxels
    double buildSeconds = 0.0;  ///< OpenCL program builds
    double uploadSeconds = 0.0;
    double kernelSeconds = 0.0;
    double readSeconds = 0.0;
    double renderSeconds = 0.0;     ///< wall time of the whole frame
    std::uint64_t samples = 0;      ///< counted on the device
    std::uint64_t bricksTotal = 0;  ///< bricks covering the active topology
    std::uint64_t bricksCulledFrustum = 0;
    std::uint64_t bricksCulledTransparent = 0;  ///< value range classifies as transparent
    std::uint64_t bricksRendered = 0;
    std::uint64_t layers = 0;
    std::uint64_t launches = 0;
    std::uint64_t workGroups = 0;
    std::uint64_t bytesUploaded = 0;
    std::uint64_t globalVoxelReads = 0;  ///< counted on the device
    std::uint64_t tiles = 0;             ///< work-groups (a screen tile inside a brick)
    std::uint64_t tilesFallback = 0;     ///< tiles the chosen path could not take
    std::uint64_t localBytesPerGroup = 0;
    double haloOverhead = 0.0;  ///< dense voxels per core voxel, minus one
};

/// The transfer function of a render: a preset over the grid's value range (or --tf-range),
/// or a file.
TransferFunction resolveTransferFunction(const RenderSettings& settings,
                                         const openvdb::FloatGrid& grid);

/// What a frame samples, derived from the grid and the settings: the device path and the
/// reference renderer both start from this, so they take the same samples.
struct FramePlan {
    filters::FilterConfig filters;
    McShading shading{};
    TransferFunction tf;
    Camera camera;
    FrameGeometry geometry;
    double tauMax = 0.0;  ///< optical depth at which rays stop (from --cutoff)
    ModePlan mode;
};
FramePlan planFrame(const openvdb::FloatGrid& grid, const RenderSettings& settings);

/// Renders the frame with the C++ reference renderer (double precision, no bricks).
io::Image renderReferenceFrame(const openvdb::FloatGrid& grid, const RenderSettings& settings);

/// Checks the settings that do not depend on the grid; throws InputError naming the option.
void validateSettings(const RenderSettings& settings);

/// Renders one frame. Throws InputError for bad settings, DeviceError / NoDeviceError for
/// device failures.
io::Image renderFrame(const openvdb::FloatGrid& grid,
                      const RenderSettings& settings,
                      device::Context& context,
                      device::ProgramCache& programs,
                      RenderStats& stats);

}  // namespace vdbmarch::render
