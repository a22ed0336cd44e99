// One frame through the device: bricks the grid, orders the bricks front to back, uploads them
// and launches a kernel per layer. The entry point the CLI and the tools call.
#pragma once

#include "brick/brick.h"
#include "device/context.h"
#include "device/program.h"
#include "device/raycaster.h"
#include "filters/filter.h"
#include "io/grid_source.h"
#include "io/image.h"
#include "render/camera.h"
#include "render/frame.h"
#include "render/modes.h"
#include "render/transfer_function.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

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
    int brickSize = brick::kDefaultBrickSize;
    int tile = 8;          ///< work-group tile edge in pixels (divides MC_AXIS_BLOCK)
    double cutoff = 1e-3;  ///< transmittance below which a ray stops
    /// Skip bricks whose values classify as transparent (off only to compare images).
    bool cullTransparent = true;
    /// Local memory a march work-group may use, bytes; 0: the device's local memory size.
    std::uint64_t localMemoryLimit = 0;
    /// Kernel path; empty: `auto`, the path stored for this device and filter program in
    /// `tunedPaths` if any, else the device rule (autoPath).
    std::optional<device::Path> path;
    /// File of paths measured by `vdbmarch tune --store` (render/tuned_paths.h); empty: none.
    std::string tunedPaths;
    /// How march groups share out their copies; empty: by the device (defaultMarchCopies). The
    /// image is the same either way (set only to compare them).
    std::optional<device::MarchCopies> marchCopies;
    /// Device memory the frame may use (brick pool, frame buffers, work lists), bytes;
    /// 0: three quarters of the device's global memory.
    std::uint64_t deviceMemory = 0;
    /// Host memory for voxels: the loaded part of a delayed-loading grid plus brick staging,
    /// bytes; 0: no limit.
    std::uint64_t hostMemory = 0;
    /// Skip the tiles, bricks and launches behind screen tiles whose rays have all stopped
    /// (off only to compare images).
    bool cullOccluded = true;
    /// Render mode; empty: iso for level sets, dvr otherwise (render/modes.h).
    std::optional<RenderMode> mode;
    /// iso: the surface's value; empty: 0 for level sets, the middle of the TF range for fog.
    std::optional<double> isovalue;
    SurfaceShader shader = SurfaceShader::Phong;  ///< iso: how hits are shaded
    double depthOpacity = kDefaultDepthOpacity;   ///< dvr: opacity at which the depth is taken
};

/// Where local memory is ordinary RAM, `auto`'s march sends a tile to direct when its ring
/// window (voxels a slice, render/frame.h marchWindow) exceeds this many per ray of the tile:
/// the loads and plane sums then cost more than the taps they save. On PoCL, with row copies
/// (device::MarchCopies), Catmull-Rom's march beat direct up to about 2.2 voxels a pixel, was
/// level at 3.1 and lost at 6.2 (ML 512^3, docs/BENCHMARKS.md). The windows (which span the
/// four planes that use a slice) exceed 12 voxels a ray in 3 % of the tiles at 2.2, 41 % at
/// 2.65 and 89 % at 3.1.
inline constexpr double kMarchWindowPerRay = 12.0;

/// The path `auto` picks where no measurement is stored for the device and program (the
/// "device" rule of RenderStats::pathSource): march, for every device and filter configuration.
device::Path autoPath();

struct RenderStats {
    std::string device;
    std::string path;
    std::string pathSource;    ///< "option", "tuned" (a stored measurement) or "device" (autoPath)
    std::string marchCopies;   ///< "rows" or "elements" (device::MarchCopies)
    int marchRaysPerItem = 1;  ///< rays a march work-item marches (device::marchRaysPerItem)
    std::string filter;
    int brickSize = 0;
    int haloLo = 0, haloHi = 0;
    double brickSeconds = 0.0;  ///< covering the topology and extracting voxels
    double buildSeconds = 0.0;  ///< OpenCL program builds
    double uploadSeconds = 0.0;
    double kernelSeconds = 0.0;
    double readSeconds = 0.0;
    double renderSeconds = 0.0;  ///< wall time of the whole frame
    /// Seconds of host bricking and device kernels that overlapped (their sum past the wall
    /// time of the frame).
    double overlapSeconds = 0.0;
    std::uint64_t samples = 0;      ///< counted on the device
    std::uint64_t bricksTotal = 0;  ///< bricks covering the active topology
    /// Bricks of the topology's bounding lattice box that cover no active topology.
    std::uint64_t bricksCulledEmpty = 0;
    std::uint64_t bricksCulledFrustum = 0;
    std::uint64_t bricksCulledTransparent = 0;  ///< value range classifies as transparent
    std::uint64_t bricksCulledOccluded = 0;     ///< every ray through the brick had stopped
    std::uint64_t bricksRendered = 0;
    std::uint64_t bricksExtracted = 0;  ///< dense blocks copied out of the grid
    std::uint64_t bricksUploaded = 0;   ///< bricks copied into the device pool
    std::uint64_t bricksReused = 0;     ///< rendered from the pool without an upload
    std::uint64_t batches = 0;          ///< groups of bricks that fit the pool at once
    std::uint64_t poolSlots = 0;        ///< bricks the device pool holds
    std::uint64_t peakPoolBytes = 0;    ///< most pool bytes holding bricks at once
    std::uint64_t deviceBudgetBytes = 0;
    std::uint64_t deviceReserveBytes = 0;  ///< of the budget: frame buffers and work lists
    std::uint64_t hostBudgetBytes = 0;     ///< 0: no limit
    /// Most host bytes of voxels at once: the grid as loaded (OpenVDB's count) plus staging.
    std::uint64_t peakHostBytes = 0;
    std::uint64_t peakRssBytes = 0;  ///< the process's peak resident set size so far
    std::uint64_t gridReleases = 0;  ///< times a delayed-loading grid dropped its loaded voxels
    std::uint64_t controlBytesUploaded = 0;  ///< frame constants, TF, descriptors, work lists
    std::uint64_t layers = 0;
    std::uint64_t launches = 0;
    std::uint64_t workGroups = 0;
    std::uint64_t bytesUploaded = 0;     ///< brick voxels copied to the device
    std::uint64_t globalVoxelReads = 0;  ///< counted on the device
    std::uint64_t tiles = 0;             ///< work-groups (a screen tile inside a brick)
    std::uint64_t tilesFallback = 0;     ///< tiles the chosen path could not take
    /// Tiles `auto` sent from march to direct: window wider than kMarchWindowPerRay a ray.
    std::uint64_t tilesWideDirect = 0;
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

/// The value range of a grid's active values and tiles, read in pieces that keep a
/// delayed-loading source within `hostBytes` (0: no limit): for presets over a file larger
/// than the host budget. Empty when nothing is active.
std::optional<std::pair<double, double>> streamedValueRange(io::GridSource& source,
                                                            std::uint64_t hostBytes);

/// Renders the frame with the C++ reference renderer (double precision, no bricks).
io::Image renderReferenceFrame(const openvdb::FloatGrid& grid, const RenderSettings& settings);

/// Accepted --step range in voxels. Below kMinStep float sample positions and the kernels'
/// 32-bit plane indices stop resolving the step; above kMaxStep the optical depth of a
/// segment could overflow.
constexpr double kMinStep = 1e-3, kMaxStep = 1e6;
/// Steps above this many voxels are accepted with a warning.
constexpr double kLargeStep = 8.0;

/// Checks the settings that do not depend on the grid; throws InputError naming the option.
void validateSettings(const RenderSettings& settings);

/// Settings that are valid but likely not what the user wants (e.g. a very large --step), one
/// line each, for the CLI to print.
std::vector<std::string> settingsWarnings(const RenderSettings& settings);

/// Device bytes a frame needs besides its brick slots: frame buffers, and work lists for two
/// batches in flight. The smallest workable --device-memory is this plus one brick slot (a
/// slot: (B + halo)^3 floats and a 32-byte descriptor).
std::uint64_t frameReserveBytes(int width, int height, int tile, std::size_t tfFloats);

/// Where a frame is, for a progress display.
struct RenderProgress {
    std::uint64_t layersDone = 0, layers = 0;
    std::uint64_t bricksDone = 0, bricks = 0;  ///< visible bricks dealt with (any outcome)
    std::uint64_t bytesUploaded = 0;
    double seconds = 0.0;  ///< since the frame started
};
using ProgressCallback = std::function<void(const RenderProgress&)>;

/// Renders frames on one device, keeping bricks resident in the device pool between frames of
/// the same source (least recently used bricks make room first), so that a second frame of
/// the same view uploads nothing.
class Renderer {
  public:
    Renderer(device::Context& context, device::ProgramCache& programs);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Renders one frame of `source` (a delayed-loading source may drop its loaded voxels to
    /// stay within the host budget). Throws InputError for bad settings or budgets,
    /// DeviceError / NoDeviceError for device failures.
    io::Image render(io::GridSource& source,
                     const RenderSettings& settings,
                     RenderStats& stats,
                     const ProgressCallback& progress = {});

  private:
    struct State;
    device::Context& mContext;
    device::ProgramCache& mPrograms;
    std::unique_ptr<State> mState;
};

/// Renders one frame with a fresh Renderer (nothing resident before or after).
io::Image renderFrame(const openvdb::FloatGrid& grid,
                      const RenderSettings& settings,
                      device::Context& context,
                      device::ProgramCache& programs,
                      RenderStats& stats);

}  // namespace vdbmarch::render
