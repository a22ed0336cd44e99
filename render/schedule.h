// The schedule of a frame, on the host alone: which bricks the frame needs and in what order
// (selectBricks), what the device pool and the host budget hold (planDeviceBudget,
// hostBatchBricks), which bricks are left out (BrickCulling, TileFlags), which go together in a
// batch (nextBatch), and which kernel path each screen tile of a brick takes (routeTiles). The
// renderer executes it on a device::Raycaster; tests/render_schedule_test.cpp checks it without
// OpenCL.
#pragma once

#include "brick/brick.h"
#include "brick/order.h"
#include "device/context.h"
#include "device/frame_shared.h"
#include "device/raycaster.h"
#include "filters/filter.h"
#include "render/camera.h"
#include "render/frame.h"
#include "render/plan.h"
#include "render/transfer_function.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <functional>
#include <map>
#include <utility>
#include <vector>

namespace vdbmarch::render {

/// The bricks of a frame in view, in front-to-back layers.
struct BrickSelection {
    brick::BrickSet set;                 ///< every brick covering the active topology
    std::vector<std::uint32_t> visible;  ///< indices into set.keys of the bricks in view
    std::vector<PixelRect> rects;        ///< per visible brick: the pixels it can cover
    brick::BrickSet visibleSet;          ///< the visible bricks' keys, in the order of `visible`
    brick::Layers layers;                ///< indices into `visible`, front to back
};

/// Drops the bricks of `set` that no ray of the frame samples (brickPixels) and orders the rest
/// in layers (frameLayers).
BrickSelection selectBricks(brick::BrickSet set,
                            const openvdb::math::Transform& transform,
                            const Camera& camera,
                            const FrameGeometry& geometry);
/// selectBricks of the bricks of `layout` that cover the grid's active topology.
BrickSelection selectBricks(const openvdb::FloatGrid& grid,
                            const brick::BrickLayout& layout,
                            const Camera& camera,
                            const FrameGeometry& geometry);

/// Device memory of a frame: the frame buffers and work lists, and a pool of brick slots in
/// what is left.
struct DeviceBudget {
    std::uint64_t budgetBytes = 0;       ///< --device-memory, or defaultDeviceMemory
    std::uint64_t frameBytes = 0;        ///< frame buffers (device::frameDeviceBytes)
    std::uint64_t workReserveBytes = 0;  ///< work lists of two batches in flight
    std::uint64_t slotBytes = 0;         ///< one brick's dense block
    std::uint32_t poolSlots = 0;         ///< bricks the pool holds (at most one per brick)
};

/// Device bytes a frame needs besides its brick slots: frame buffers, and work lists for two
/// batches in flight. The smallest workable --device-memory is this plus one brick slot (a
/// slot: (B + halo)^3 floats and a 32-byte descriptor).
std::uint64_t frameReserveBytes(int width, int height, int tile, std::size_t tfFloats);

/// Throws InputError when the budget cannot hold the frame and one brick, or a brick is larger
/// than the device's largest buffer. `deviceMemory`: as deviceMemoryBudget takes it; without it
/// (0) defaultDeviceMemory of what `bricks` need, with `hostAvailable` bytes of host memory
/// available (0: unknown). A frame whose bricks only stream through (`streamOnly`: no pool
/// from a frame before it, none kept after it) needs on a device whose memory is host memory
/// a pool of at most kHostStreamPoolBytes.
DeviceBudget planDeviceBudget(std::uint64_t deviceMemory,
                              const device::DeviceInfo& info,
                              int width,
                              int height,
                              int tile,
                              std::size_t tfFloats,
                              const brick::BrickLayout& layout,
                              std::size_t bricks,
                              std::uint64_t hostAvailable = availableHostMemory(),
                              bool streamOnly = false);

/// Bricks one batch may extract by the device: where its memory is host memory, the batch's
/// staging is RAM beside the pool, so at most a share of the pool (kHostStagingShareDivisor,
/// kHostStagingBytes); elsewhere no limit.
std::size_t stagingBatchBricks(const device::DeviceInfo& info, const DeviceBudget& budget);

/// Bricks one batch may extract within a host budget (0: no limit) beside `baseBytes` (the grid
/// as loaded, or its topology when it loads voxels on demand), each taking its slot's staging
/// and at most `leafBytes` of leaves. Throws InputError when not even one fits.
std::size_t hostBatchBricks(std::uint64_t hostBudget,
                            std::uint64_t baseBytes,
                            bool delayed,
                            std::uint64_t slotBytes,
                            std::uint64_t leafBytes);

/// Upper bound of the leaf bytes one brick's extraction loads from a delayed-loading grid:
/// every leaf node its dense block can touch.
std::uint64_t leafBytesPerBrick(const brick::BrickLayout& layout);

/// The screen tiles whose rays have all stopped (flags read back from the device after each
/// layer): nothing behind them needs to be extracted, uploaded or launched.
class TileFlags {
  public:
    TileFlags(int width, int height, int tile);
    int tile() const { return mTile; }
    std::size_t count() const { return mStopped.size(); }
    /// Replaces the flags (one byte a tile, row-major, non-zero: stopped).
    void assign(std::vector<std::uint8_t> stopped);
    /// Calls fn(tileX, tileY) with the first pixel of every live tile that meets the rect.
    template <class Fn>
    void forLive(const PixelRect& r, Fn&& fn) const {
        for (int ty = (r.y0 / mTile) * mTile; ty < r.y1; ty += mTile) {
            for (int tx = (r.x0 / mTile) * mTile; tx < r.x1; tx += mTile) {
                if (!mStopped[static_cast<std::size_t>(ty / mTile) * mTilesX + tx / mTile])
                    fn(tx, ty);
            }
        }
    }
    std::uint64_t live(const PixelRect& r) const;

  private:
    int mTile = 1, mTilesX = 0;
    std::vector<std::uint8_t> mStopped;
};

/// What a frame leaves out of the bricks it can see: those whose values classify as
/// transparent (dvr only: mip and iso read every sample's value) and, inside the others, their
/// transparent 8^3 cells.
class BrickCulling {
  public:
    /// The range a filter can reconstruct from a brick's taps is its value range widened by
    /// the filter's overshoot (cubic interpolation leaves the data range).
    BrickCulling(const TransferFunction& tf, const filters::FilterConfig& filters, bool enabled);
    bool transparentValues(double lo, double hi) const;
    bool transparent(const brick::BrickRange& range) const;
    /// The cells of brick `key` to sample: the bounding box of the cells that are not
    /// transparent (their samples of zero extinction add nothing to the image); everything it
    /// owns where culling is off, the range is not finite or there are no cell ranges.
    openvdb::CoordBBox cellsToSample(const brick::BrickSet& set,
                                     const openvdb::Coord& key,
                                     const brick::BrickRange& range,
                                     const brick::CellRanges& cells) const;

  private:
    const TransferFunction& mTf;
    double mOvershoot = 0.0;
    bool mEnabled = false;
};

/// The limits of one batch: no more bricks than the pool holds, than the host budget extracts
/// at once, or than the work lists take.
struct BatchLimits {
    std::uint32_t poolSlots = 0;
    std::size_t extractions = 0;  ///< bricks not resident
    std::uint64_t workItems = 0;  ///< tiles (work-groups)
};

struct Batch {
    std::vector<std::uint32_t> bricks;     ///< in the order of the candidates
    std::vector<std::uint32_t> toExtract;  ///< those not resident, in the same order
};

/// The next batch of `candidates` from `next` (advanced past it): bricks in order while they fit
/// the limits, and always at least one.
Batch nextBatch(const std::vector<std::uint32_t>& candidates,
                std::size_t& next,
                const BatchLimits& limits,
                const std::function<bool(std::uint32_t)>& resident,
                const std::function<std::uint64_t(std::uint32_t)>& work);

/// What decides the path of a screen tile.
struct TileRouting {
    device::Path path = device::Path::March;
    int tile = 8;
    int brickSize = 0, lo = 0, hi = 0;
    int sideCap = 0;  ///< largest march window side that fits the local memory
    /// Where local memory is RAM and `auto` chose march by the device rule: march tiles whose
    /// window holds more than `wideWindow` voxels a slice go to direct.
    bool wideTilesDirect = false;
    std::int64_t wideWindow = 0;
};

/// The routing of a frame on `path` (and whether `auto` chose it by the device rule), for the
/// device's local memory (bounded by `localMemoryLimit` bytes where non-zero).
TileRouting tileRouting(const PathChoice& path,
                        const device::DeviceInfo& info,
                        std::uint64_t localMemoryLimit,
                        const filters::FilterConfig& filters,
                        int tile,
                        const brick::BrickLayout& layout);

/// The work lists of one batch, per kernel path, and what routing counted over the frame.
struct WorkLists {
    std::vector<McWork> direct, lockstep;
    std::map<std::pair<int, int>, std::vector<McWork>> march;  ///< by rounded window size
    std::uint64_t tiles = 0;                                   ///< RenderStats::tiles
    std::uint64_t fallback = 0;                                ///< RenderStats::tilesFallback
    std::uint64_t wideDirect = 0;                              ///< RenderStats::tilesWideDirect
    /// Empties the lists for the next batch; the counts go on.
    void clearLists();
};

/// Routes the live tiles of `rect` of the brick with descriptor `desc` (core at `coreMin`,
/// relative to O) to a path: direct for the direct path and for tiles whose rays run both ways
/// along the sampling axis; lockstep for the lockstep path and for march tiles whose window does
/// not fit the local memory; direct for wide march tiles where routing says so; march otherwise,
/// grouped by the window size rounded up to 8.
void routeTiles(const FrameGeometry& g,
                const TileRouting& routing,
                const TileFlags& flags,
                const PixelRect& rect,
                mc_u32 desc,
                const openvdb::Coord& coreMin,
                WorkLists& out);

/// The descriptor of brick `key` in pool slot `slot`, owning the cells `owned`.
McBrick brickDescriptor(const brick::BrickLayout& layout,
                        const openvdb::Coord& key,
                        const openvdb::CoordBBox& owned,
                        const openvdb::Coord& frameOrigin,
                        std::uint32_t slot);

}  // namespace vdbmarch::render
