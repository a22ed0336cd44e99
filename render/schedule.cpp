#include "render/schedule.h"

#include "base/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace vdbmarch::render {

namespace {
std::string mib(std::uint64_t bytes) {
    std::ostringstream s;
    s.precision(bytes < (10u << 20) ? 2 : 0);
    s << std::fixed << static_cast<double>(bytes) / (1 << 20) << " MiB";
    return s.str();
}

std::uint64_t workListBytes(int width, int height, int tile) {
    const auto tiles = static_cast<std::uint64_t>((width + tile - 1) / tile) *
                       static_cast<std::uint64_t>((height + tile - 1) / tile);
    return std::max<std::uint64_t>(64 << 10, 2 * tiles * sizeof(McWork));
}
}  // namespace

std::uint64_t frameReserveBytes(int width, int height, int tile, std::size_t tfFloats) {
    return device::frameDeviceBytes(width, height, tile, tfFloats) +
           workListBytes(width, height, tile);
}

BrickSelection selectBricks(brick::BrickSet set,
                            const openvdb::math::Transform& transform,
                            const Camera& camera,
                            const FrameGeometry& geometry) {
    BrickSelection sel;
    sel.set = std::move(set);
    for (std::uint32_t i = 0; i < sel.set.keys.size(); ++i) {
        const PixelRect r =
            brickPixels(camera, transform, geometry, sel.set.ownedCells(sel.set.keys[i]));
        if (r.empty())
            continue;
        sel.visible.push_back(i);
        sel.rects.push_back(r);
    }
    sel.visibleSet.layout = sel.set.layout;
    for (std::uint32_t i : sel.visible) {
        sel.visibleSet.keys.push_back(sel.set.keys[i]);
        sel.visibleSet.keyBounds.expand(sel.set.keys[i]);
    }
    sel.layers = frameLayers(geometry, sel.visibleSet);
    return sel;
}

BrickSelection selectBricks(const openvdb::FloatGrid& grid,
                            const brick::BrickLayout& layout,
                            const Camera& camera,
                            const FrameGeometry& geometry) {
    return selectBricks(brick::coverActiveTopology(grid, layout), grid.transform(), camera,
                        geometry);
}

DeviceBudget planDeviceBudget(std::uint64_t deviceMemory,
                              const device::DeviceInfo& info,
                              int width,
                              int height,
                              int tile,
                              std::size_t tfFloats,
                              const brick::BrickLayout& layout,
                              std::size_t bricks,
                              std::uint64_t hostAvailable,
                              bool streamOnly) {
    DeviceBudget b;
    b.slotBytes = layout.voxels() * sizeof(float);
    b.frameBytes = device::frameDeviceBytes(width, height, tile, tfFloats);
    b.workReserveBytes = workListBytes(width, height, tile);
    const std::uint64_t perSlot = b.slotBytes + sizeof(McBrick);
    const std::uint64_t minimum = b.frameBytes + b.workReserveBytes + perSlot;
    // A --device-memory larger than the device is not taken at its word (deviceWarnings says
    // so): the frame gets the default, as without the option.
    const bool requestFits =
        deviceMemory > 0 && deviceMemoryBudget(deviceMemory, info) == deviceMemory;
    std::uint64_t poolBytes = perSlot * std::max<std::uint64_t>(bricks, 1);
    if (streamOnly && deviceMemoryIsHostMemory(info))
        poolBytes =
            std::min(poolBytes, std::max(perSlot, kHostStreamPoolBytes / perSlot * perSlot));
    b.budgetBytes = requestFits
                        ? deviceMemory
                        : defaultDeviceMemory(info, b.frameBytes + b.workReserveBytes + poolBytes,
                                              minimum, hostAvailable);
    if (b.budgetBytes < minimum) {
        MC_THROW(InputError, requestFits ? "--device-memory " : "the device's memory ",
                 mib(b.budgetBytes), " is too small for this frame: it needs at least ",
                 mib(minimum), " (", mib(b.frameBytes), " of frame buffers for ", width, "x",
                 height, ", ", mib(b.workReserveBytes), " of work lists, ", mib(b.slotBytes),
                 " for one brick of ", layout.dim(), "^3 voxels)");
    }
    std::uint64_t slotsFit = (b.budgetBytes - b.frameBytes - b.workReserveBytes) / perSlot;
    if (info.maxAllocBytes > 0)
        slotsFit = std::min<std::uint64_t>(slotsFit, info.maxAllocBytes / b.slotBytes);
    if (slotsFit == 0) {
        MC_THROW(InputError, "a brick of ", layout.dim(), "^3 voxels (", mib(b.slotBytes),
                 ") is larger than the device's largest buffer (", mib(info.maxAllocBytes),
                 "): use a smaller --brick");
    }
    b.poolSlots = static_cast<std::uint32_t>(
        std::min<std::uint64_t>({slotsFit, std::max<std::uint64_t>(bricks, 1), 0xffffffffu}));
    return b;
}

std::size_t stagingBatchBricks(const device::DeviceInfo& info, const DeviceBudget& budget) {
    if (!deviceMemoryIsHostMemory(info) || budget.slotBytes == 0)
        return std::numeric_limits<std::size_t>::max();
    return static_cast<std::size_t>(std::max<std::uint64_t>(
        {1, budget.poolSlots / kHostStagingShareDivisor, kHostStagingBytes / budget.slotBytes}));
}

std::size_t hostBatchBricks(std::uint64_t hostBudget,
                            std::uint64_t baseBytes,
                            bool delayed,
                            std::uint64_t slotBytes,
                            std::uint64_t leafBytes) {
    if (hostBudget == 0)
        return std::numeric_limits<std::size_t>::max();
    const std::uint64_t minimum = baseBytes + slotBytes + leafBytes;
    if (hostBudget < minimum) {
        MC_THROW(InputError, "--host-memory ", mib(hostBudget), " is too small: it needs at least ",
                 mib(minimum), " (", mib(baseBytes),
                 delayed ? " for the grid's topology, " : " for the grid, ",
                 mib(slotBytes + leafBytes), " for one brick)");
    }
    return static_cast<std::size_t>((hostBudget - baseBytes) / (slotBytes + leafBytes));
}

std::uint64_t leafBytesPerBrick(const brick::BrickLayout& layout) {
    // An interval of n voxels overlaps at most (n - 2) / 8 + 2 leaves of 8 along an axis.
    const std::uint64_t leaves = static_cast<std::uint64_t>(layout.dim() - 2) / 8 + 2;
    return leaves * leaves * leaves *
           (sizeof(openvdb::FloatTree::LeafNodeType) +
            openvdb::FloatTree::LeafNodeType::SIZE * sizeof(float));
}

TileFlags::TileFlags(int width, int height, int tile)
    : mTile(tile),
      mTilesX((width + tile - 1) / tile),
      mStopped(static_cast<std::size_t>(mTilesX) * ((height + tile - 1) / tile), 0) {}

void TileFlags::assign(std::vector<std::uint8_t> stopped) {
    MC_CHECK(stopped.size() == mStopped.size());
    mStopped = std::move(stopped);
}

std::uint64_t TileFlags::live(const PixelRect& r) const {
    std::uint64_t n = 0;
    forLive(r, [&](int, int) { ++n; });
    return n;
}

BrickCulling::BrickCulling(const TransferFunction& tf,
                           const filters::FilterConfig& filters,
                           bool enabled)
    : mTf(tf), mOvershoot(filters::overshootBound(filters.value)), mEnabled(enabled) {}

bool BrickCulling::transparentValues(double lo, double hi) const {
    const double span = hi - lo;
    return std::isfinite(span) &&
           mTf.maxSigma(lo - mOvershoot * span, hi + mOvershoot * span) <= 0.0;
}

bool BrickCulling::transparent(const brick::BrickRange& range) const {
    return mEnabled && !range.nonFinite && transparentValues(range.min, range.max);
}

openvdb::CoordBBox BrickCulling::cellsToSample(const brick::BrickSet& set,
                                               const openvdb::Coord& key,
                                               const brick::BrickRange& range,
                                               const brick::CellRanges& cells) const {
    if (!mEnabled || range.nonFinite)
        return set.ownedCells(key);
    return brick::ownedCellsWhere(set, key, cells,
                                  [&](float mn, float mx) { return !transparentValues(mn, mx); });
}

Batch nextBatch(const std::vector<std::uint32_t>& candidates,
                std::size_t& next,
                const BatchLimits& limits,
                const std::function<bool(std::uint32_t)>& resident,
                const std::function<std::uint64_t(std::uint32_t)>& work) {
    Batch batch;
    std::uint64_t items = 0;
    while (next < candidates.size() && batch.bricks.size() < limits.poolSlots) {
        const std::uint32_t b = candidates[next];
        const bool isResident = resident(b);
        const std::uint64_t w = work(b);
        if (!batch.bricks.empty() &&
            (items + w > limits.workItems ||
             (!isResident && batch.toExtract.size() >= limits.extractions)))
            break;
        batch.bricks.push_back(b);
        if (!isResident)
            batch.toExtract.push_back(b);
        items += w;
        ++next;
    }
    return batch;
}

TileRouting tileRouting(const PathChoice& path,
                        const device::DeviceInfo& info,
                        std::uint64_t localMemoryLimit,
                        const filters::FilterConfig& filters,
                        int tile,
                        const brick::BrickLayout& layout) {
    TileRouting r;
    r.path = path.path;
    r.tile = tile;
    r.brickSize = layout.size;
    r.lo = filters.lo;
    r.hi = filters.hi;
    // Local memory a march group may use: the ring, within the device's local memory (less a
    // little for the kernel's own __local arrays). A window side is capped so that any
    // combination of sides fits.
    std::uint64_t localBudget = info.localMemoryBytes > 1024 ? info.localMemoryBytes - 512 : 0;
    if (localMemoryLimit > 0)
        localBudget = std::min(localBudget, localMemoryLimit);
    r.sideCap = static_cast<int>(
        std::sqrt(static_cast<double>(localBudget) / (sizeof(float) * filters.marchSlices())));
    // `auto` by the device rule where local memory is ordinary RAM: a march tile whose window is
    // wide next to its rays (a pixel covering about three voxels or more) costs more in loads
    // and plane sums than it saves, so such tiles go to direct (the same samples and image).
    r.wideTilesDirect =
        path.path == device::Path::March && path.byDeviceRule && !info.localMemoryOnChip;
    r.wideWindow = static_cast<std::int64_t>(kMarchWindowPerRay * tile * tile);
    return r;
}

void WorkLists::clearLists() {
    direct.clear();
    lockstep.clear();
    march.clear();
}

void routeTiles(const FrameGeometry& g,
                const TileRouting& routing,
                const TileFlags& flags,
                const PixelRect& rect,
                mc_u32 desc,
                const openvdb::Coord& coreMin,
                WorkLists& out) {
    flags.forLive(rect, [&](int tx, int ty) {
        const int axis = g.axisAt(tx, ty);
        ++out.tiles;
        if (routing.path == device::Path::Direct) {
            out.direct.push_back(McWork{desc, tx, ty, mc_work_march(axis, 1)});
            return;
        }
        const int dir = tileDirection(g, tx, ty, routing.tile, axis);
        if (dir == 0) {  // rays of the tile run both ways: one ray per work-item
            ++out.fallback;
            out.direct.push_back(McWork{desc, tx, ty, mc_work_march(axis, 1)});
            return;
        }
        const McWork item{desc, tx, ty, mc_work_march(axis, dir)};
        if (routing.path == device::Path::Lockstep) {
            out.lockstep.push_back(item);
            return;
        }
        const MarchWindow w = marchWindow(g, tx, ty, routing.tile, axis, coreMin, routing.brickSize,
                                          routing.lo, routing.hi);
        if (w.fast > routing.sideCap || w.slow > routing.sideCap) {  // footprint too large
            ++out.fallback;
            out.lockstep.push_back(item);
            return;
        }
        if (routing.wideTilesDirect &&
            static_cast<std::int64_t>(w.fast) * w.slow > routing.wideWindow) {
            ++out.wideDirect;
            out.direct.push_back(McWork{desc, tx, ty, mc_work_march(axis, 1)});
            return;
        }
        // Launches share one window size: round up to limit their number.
        auto round8 = [&](int v) { return std::min((v + 7) / 8 * 8, routing.sideCap); };
        out.march[{round8(w.fast), round8(w.slow)}].push_back(item);
    });
}

McBrick brickDescriptor(const brick::BrickLayout& layout,
                        const openvdb::Coord& key,
                        const openvdb::CoordBBox& owned,
                        const openvdb::Coord& frameOrigin,
                        std::uint32_t slot) {
    const openvdb::Coord coreMin = layout.coreOrigin(key) - frameOrigin;
    const openvdb::Coord ownMin = owned.min() - frameOrigin;
    const openvdb::Coord ownMax = owned.max() + openvdb::Coord(1) - frameOrigin;
    return McBrick{{coreMin.x(), coreMin.y(), coreMin.z(), 0},
                   {ownMin.x(), ownMin.y(), ownMin.z(), 0},
                   {ownMax.x(), ownMax.y(), ownMax.z(), 0},
                   slot,
                   0,
                   0,
                   0};
}

}  // namespace vdbmarch::render
