// One frame through the device: plan (render/plan.h), schedule (render/schedule.h) and execute
// on device::Raycaster. The entry point the CLI and the tools call.
#pragma once

#include "brick/brick.h"
#include "device/context.h"
#include "device/program.h"
#include "device/raycaster.h"
#include "filters/filter.h"
#include "io/grid_source.h"
#include "io/image.h"
#include "render/plan.h"
#include "render/schedule.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vdbmarch::render {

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
    /// How the frame's program was obtained: "hit" (the disk cache), "miss" (built and stored),
    /// "off" (built, no disk cache), "driver" (built; the driver caches programs itself, PoCL) or
    /// "memory" (built earlier in this run).
    std::string programCache;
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
    /// Rendered bricks whose voxels are all one value: read from a slot shared by that value
    /// (filled on the device once), neither extracted nor uploaded.
    std::uint64_t bricksConstant = 0;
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

/// Renders the frame with the C++ reference renderer (double precision, no bricks).
io::Image renderReferenceFrame(const openvdb::FloatGrid& grid, const RenderSettings& settings);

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
