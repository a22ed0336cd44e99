#include "render/execute.h"

#include "base/clock.h"
#include "base/errors.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

namespace vdbmarch::render {

namespace {

bool sameLayout(const brick::BrickLayout& a, const brick::BrickLayout& b) {
    return a.size == b.size && a.lo == b.lo && a.hi == b.hi && a.origin == b.origin;
}

// The state of one frame's execution.
class FrameRun {
  public:
    FrameRun(const FrameSchedule& schedule,
             io::GridSource& source,
             Residency& residency,
             device::Raycaster& raycaster,
             RenderStats& stats)
        : mSchedule(schedule),
          mSel(schedule.bricks),
          mSource(source),
          mRes(residency),
          mRaycaster(raycaster),
          mStats(stats),
          mFlags(schedule.geometry.width, schedule.geometry.height, schedule.routing.tile),
          mSampledBox(schedule.bricks.visible.size()) {
        // Leaf bytes a delayed grid may have loaded: what it holds already (the value range of
        // a preset reads leaves, and a previous frame may have left some), then an upper bound
        // a brick.
        const std::uint64_t held = source.delayed() ? source.memoryBytes() : 0;
        mLoadedEstimate = held > source.baseBytes() ? held - source.baseBytes() : 0;
    }

    const WorkLists& work() const { return mWork; }
    /// Renders one layer; true when it launched anything.
    bool layer(const std::vector<std::uint32_t>& layer, RenderProgress& prog, double& brickSeconds);

  private:
    bool occluded(std::uint32_t b) const {
        return mSchedule.cullOccluded && mFlags.live(mSel.rects[b]) == 0;
    }
    // A known constant brick's voxels are in its value's slot, if anywhere.
    const brick::BrickRange* knownConstant(std::uint32_t b) const {
        if (!mSchedule.constantBricks)
            return nullptr;
        const auto r = mRes.ranges.find(mSel.visibleSet.keys[b]);
        return r != mRes.ranges.end() && r->second.constant ? &r->second : nullptr;
    }
    openvdb::Coord slotKey(std::uint32_t b) const {
        const brick::BrickRange* c = knownConstant(b);
        return c ? Residency::constantKey(c->min) : mSel.visibleSet.keys[b];
    }
    bool resident(std::uint32_t b) const { return mRes.slots.find(slotKey(b)).has_value(); }
    // Neither resident nor known to be constant: its voxels must be read from the grid.
    bool needsExtraction(std::uint32_t b) const { return !knownConstant(b) && !resident(b); }
    void makeRoomOnHost(std::size_t bricks);
    void extract(const Batch& batch);
    std::vector<std::uint32_t> keep(const Batch& batch);
    void launch(const std::vector<std::uint32_t>& kept);

    const FrameSchedule& mSchedule;
    const BrickSelection& mSel;
    io::GridSource& mSource;
    Residency& mRes;
    device::Raycaster& mRaycaster;
    RenderStats& mStats;
    TileFlags mFlags;
    bool mFlagsPending = false;
    std::vector<openvdb::CoordBBox> mSampledBox;  // of the kept bricks, by visible index
    std::uint64_t mLoadedEstimate = 0;
    // The batch being executed: its voxels, and the cell ranges extracted for it.
    std::shared_ptr<std::vector<float>> mStaging;
    std::map<std::uint32_t, std::size_t> mStagingOffset;
    std::map<std::uint32_t, brick::CellRanges> mFreshCells;
    WorkLists mWork;
};

// Within the host budget: a delayed grid drops its loaded voxels, and uploads still holding
// their staging finish, until the batch's bricks fit.
void FrameRun::makeRoomOnHost(std::size_t bricks) {
    const std::uint64_t budget = mSchedule.hostBudget;
    if (budget == 0 || bricks == 0)
        return;
    const std::uint64_t need = bricks * (mSchedule.device.slotBytes + mSchedule.leafBytesPerBrick);
    const std::uint64_t base = mSource.baseBytes();
    if (base + mLoadedEstimate + mRaycaster.stagingBytesInFlight() + need <= budget)
        return;
    if (mSource.delayed() && mLoadedEstimate > 0) {
        mStats.peakHostBytes = std::max(mStats.peakHostBytes,
                                        mSource.memoryBytes() + mRaycaster.stagingBytesInFlight());
        mSource.releaseVoxels();
        ++mStats.gridReleases;
        mLoadedEstimate = 0;
    }
    while (mRaycaster.stagingBytesInFlight() > 0 &&
           base + mRaycaster.stagingBytesInFlight() + need > budget) {
        mRaycaster.finishUploads();
    }
}

// Extracts what the pool lacks (in parallel) into one staging buffer. Bricks whose voxels are
// all one value are found first from the tree's nodes (a delayed-loading grid's leaves are not
// read for it) and are not extracted: their value's shared slot is filled on the device.
void FrameRun::extract(const Batch& batch) {
    const std::size_t voxels = mSchedule.bricks.set.layout.voxels();
    mStagingOffset.clear();
    mFreshCells.clear();
    std::vector<std::uint32_t> dense = batch.toExtract;
    if (mSchedule.constantBricks && !dense.empty()) {
        std::vector<std::uint32_t> keys;
        keys.reserve(dense.size());
        for (std::uint32_t b : dense)
            keys.push_back(mSel.visible[b]);
        const std::vector<std::optional<brick::ConstantBlock>> constants =
            brick::constantBlocks(mSource.grid(), mSel.set, keys, !mSource.delayed());
        dense.clear();
        for (std::size_t i = 0; i < keys.size(); ++i) {
            const std::uint32_t b = batch.toExtract[i];
            if (constants[i])
                mRes.ranges[mSel.visibleSet.keys[b]] = brick::constantRange(*constants[i]);
            else
                dense.push_back(b);
        }
    }
    // The previous batch's staging first: its copies are queued, and the raycaster holds it
    // until they are done.
    mStaging.reset();
    mStaging = std::make_shared<std::vector<float>>(dense.size() * voxels);
    if (dense.empty())
        return;
    std::vector<std::uint32_t> keys;
    for (std::size_t i = 0; i < dense.size(); ++i) {
        keys.push_back(mSel.visible[dense[i]]);
        mStagingOffset[dense[i]] = i * voxels;
    }
    std::vector<brick::BrickRange> ranges =
        brick::extractBricks(mSource.grid(), mSel.set, keys, mStaging->data());
    for (std::size_t i = 0; i < dense.size(); ++i) {
        mFreshCells[dense[i]] = std::exchange(ranges[i].cells, {});
        mRes.ranges[mSel.visibleSet.keys[dense[i]]] = std::move(ranges[i]);
    }
    mStats.bricksExtracted += dense.size();
    mLoadedEstimate += dense.size() * mSchedule.leafBytesPerBrick;
    const std::uint64_t held = (mSource.delayed() ? mSource.memoryBytes() : mSource.baseBytes()) +
                               mRaycaster.stagingBytesInFlight() + mStaging->size() * sizeof(float);
    mStats.peakHostBytes = std::max(mStats.peakHostBytes, held);
}

// What of the batch is not transparent and not behind stopped tiles; resident bricks first, so
// that they take their slots before the uploads of this batch could evict them.
std::vector<std::uint32_t> FrameRun::keep(const Batch& batch) {
    std::vector<std::uint32_t> kept;
    for (std::uint32_t b : batch.bricks) {
        const openvdb::Coord& key = mSel.visibleSet.keys[b];
        const brick::BrickRange& range = mRes.ranges.at(key);
        const bool wholeTransparent = mSchedule.culling.transparent(range);
        if (!wholeTransparent) {
            // Its cells' ranges: extracted now, or kept with its pool slot.
            static const brick::CellRanges none;
            const brick::CellRanges* cells = &none;
            if (const auto fresh = mFreshCells.find(b); fresh != mFreshCells.end())
                cells = &fresh->second;
            else if (const auto slot = mRes.slots.find(key))
                cells = &mRes.slotCells[*slot];
            mSampledBox[b] = mSchedule.culling.cellsToSample(mSel.set, key, range, *cells);
        }
        if (wholeTransparent || mSampledBox[b].empty()) {
            ++mStats.bricksCulledTransparent;
        } else if (occluded(b)) {
            ++mStats.bricksCulledOccluded;
        } else {
            kept.push_back(b);
        }
    }
    std::stable_partition(kept.begin(), kept.end(), [&](std::uint32_t b) { return resident(b); });
    return kept;
}

// Slots, uploads, descriptors and work lists of the kept bricks, and the launches.
void FrameRun::launch(const std::vector<std::uint32_t>& kept) {
    const brick::BrickLayout& layout = mSel.set.layout;
    const FrameGeometry& g = mSchedule.geometry;
    mRes.slots.beginBatch();
    std::vector<McBrick> descs;
    mWork.clearLists();
    for (std::uint32_t b : kept) {
        const openvdb::Coord& key = mSel.visibleSet.keys[b];
        const brick::BrickRange* constant = knownConstant(b);
        const auto lookup = mRes.slots.acquire(slotKey(b));
        MC_CHECK(lookup.has_value());
        if (constant) {
            // The slot of its value: filled once on the device, then shared.
            if (!lookup->resident) {
                mRaycaster.fillBrick(lookup->slot, constant->min);
                mRes.slotCells[lookup->slot] = brick::CellRanges{};
            }
            ++mStats.bricksConstant;
        } else if (lookup->resident) {
            ++mStats.bricksReused;
        } else {
            mRaycaster.uploadBrick(lookup->slot, mStaging, mStagingOffset.at(b));
            const auto fresh = mFreshCells.find(b);
            mRes.slotCells[lookup->slot] =
                fresh != mFreshCells.end() ? std::move(fresh->second) : brick::CellRanges{};
            ++mStats.bricksUploaded;
        }
        const auto descIndex = static_cast<mc_u32>(descs.size());
        const openvdb::CoordBBox& owned = mSampledBox[b];
        descs.push_back(brickDescriptor(layout, key, owned, g.origin, lookup->slot));
        // Within the brick's rectangle: `owned` is a sub-box of what it owns.
        PixelRect rect = brickPixels(mSchedule.camera, mSchedule.transform, g, owned);
        const PixelRect& whole = mSel.rects[b];
        rect.x0 = std::max(rect.x0, whole.x0);
        rect.y0 = std::max(rect.y0, whole.y0);
        rect.x1 = std::min(rect.x1, whole.x1);
        rect.y1 = std::min(rect.y1, whole.y1);
        routeTiles(g, mSchedule.routing, mFlags, rect, descIndex, layout.coreOrigin(key) - g.origin,
                   mWork);
    }
    mStats.peakPoolBytes = std::max<std::uint64_t>(mStats.peakPoolBytes,
                                                   mRes.slots.used() * mSchedule.device.slotBytes);
    if (descs.empty())
        return;
    mRaycaster.setBrickDescs(descs);
    mRaycaster.launch(device::Path::Direct, mWork.direct);
    mRaycaster.launch(device::Path::Lockstep, mWork.lockstep);
    for (const auto& [size, items] : mWork.march)
        mRaycaster.launch(device::Path::March, items, size.first, size.second);
    mStats.bricksRendered += descs.size();
    ++mStats.batches;
}

bool FrameRun::layer(const std::vector<std::uint32_t>& layer,
                     RenderProgress& prog,
                     double& brickSeconds) {
    // Bricks known to be transparent, or behind stopped tiles, need no extraction.
    std::vector<std::uint32_t> candidates;
    for (std::uint32_t b : layer) {
        const auto known = mRes.ranges.find(mSel.visibleSet.keys[b]);
        if (known != mRes.ranges.end() && mSchedule.culling.transparent(known->second)) {
            ++mStats.bricksCulledTransparent;
        } else if (occluded(b)) {
            ++mStats.bricksCulledOccluded;
        } else {
            candidates.push_back(b);
            continue;
        }
        ++prog.bricksDone;
    }
    const BatchLimits limits{mSchedule.device.poolSlots, mSchedule.hostBatch,
                             mSchedule.device.workReserveBytes / sizeof(McWork) / 2};
    bool launched = false;
    std::size_t next = 0;
    while (next < candidates.size()) {
        const Batch batch = nextBatch(
            candidates, next, limits, [&](std::uint32_t b) { return !needsExtraction(b); },
            [&](std::uint32_t b) { return mFlags.live(mSel.rects[b]); });
        prog.bricksDone += batch.bricks.size();
        const auto extractStart = Clock::now();
        makeRoomOnHost(batch.toExtract.size());
        extract(batch);
        brickSeconds += secondsSince(extractStart);
        // The flags of the previous layer: read now, so that the extraction above ran while the
        // device finished that layer.
        if (mFlagsPending) {
            mFlags.assign(mRaycaster.readStoppedTiles());
            mFlagsPending = false;
        }
        const std::uint64_t batchesBefore = mStats.batches;
        launch(keep(batch));
        launched |= mStats.batches != batchesBefore;
    }
    if (launched && mSchedule.cullOccluded) {
        mRaycaster.enqueueStoppedTiles();
        mFlagsPending = true;
    }
    return launched;
}
}  // namespace

openvdb::Coord Residency::constantKey(float value) {
    std::int32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    const std::int32_t outside = std::numeric_limits<std::int32_t>::min();
    return openvdb::Coord(outside, outside, bits);
}

void Residency::prepare(const io::GridSource& source,
                        const brick::BrickLayout& newLayout,
                        std::uint32_t poolSlots,
                        device::Raycaster& raycaster) {
    if (sourceId != source.identity() || !sameLayout(layout, newLayout)) {
        slots = brick::SlotCache(0);
        slotCells.clear();
        ranges.clear();
        sourceId = source.identity();
        layout = newLayout;
    }
    if (raycaster.ensurePool(poolSlots, newLayout.voxels()) || slots.capacity() != poolSlots) {
        slots = brick::SlotCache(poolSlots);
        slotCells.assign(poolSlots, brick::CellRanges{});
    }
}

void executeFrame(const FrameSchedule& schedule,
                  io::GridSource& source,
                  Residency& residency,
                  device::Raycaster& raycaster,
                  RenderStats& stats,
                  double& brickSeconds,
                  const ProgressCallback& progress,
                  Clock::time_point frameStart) {
    FrameRun run(schedule, source, residency, raycaster, stats);
    RenderProgress prog;
    prog.layers = schedule.bricks.layers.size();
    prog.bricks = schedule.bricks.visible.size();
    for (const auto& layer : schedule.bricks.layers) {
        if (run.layer(layer, prog, brickSeconds))
            ++stats.layers;
        ++prog.layersDone;
        if (progress) {
            prog.bytesUploaded = raycaster.stats().brickBytesUploaded;
            prog.seconds = secondsSince(frameStart);
            progress(prog);
        }
    }
    stats.tiles = run.work().tiles;
    stats.tilesFallback = run.work().fallback;
    stats.tilesWideDirect = run.work().wideDirect;
}

}  // namespace vdbmarch::render
