// The executor of a frame's schedule (render/schedule.h) on a device::Raycaster: per layer, front
// to back, in batches that fit the pool and the host budget, it extracts the bricks the pool
// lacks, uploads them, routes their tiles and launches the work lists; after each layer it reads
// back which screen tiles have stopped. What the pool holds stays between frames (Residency).
#pragma once

#include "brick/slot_cache.h"
#include "device/raycaster.h"
#include "io/grid_source.h"
#include "render/renderer.h"
#include "render/schedule.h"

#include <chrono>
#include <map>
#include <vector>

namespace vdbmarch::render {

/// The bricks in the device pool and what is known of the bricks extracted so far, for one
/// source and one brick layout.
struct Residency {
    brick::SlotCache slots;
    std::uint64_t sourceId = 0;
    brick::BrickLayout layout{0, 0, 0};
    /// The value range of every brick extracted, with its cell ranges moved out: those are kept
    /// only for the bricks in the pool (`slotCells`, by slot), so that what is remembered of a
    /// volume far larger than the pool stays small a brick.
    std::map<openvdb::Coord, brick::BrickRange> ranges;
    std::vector<brick::CellRanges> slotCells;

    /// The SlotCache key of the slot shared by the constant bricks of `value` (by its bits):
    /// outside any brick key (a key is a voxel coordinate divided by at least 8).
    static openvdb::Coord constantKey(float value);

    /// Forgets everything unless `source` and `layout` are those of the resident bricks, and
    /// (re)sizes the pool to `poolSlots` of `layout`.
    void prepare(const io::GridSource& source,
                 const brick::BrickLayout& layout,
                 std::uint32_t poolSlots,
                 device::Raycaster& raycaster);
};

/// A frame's schedule as the executor runs it.
struct FrameSchedule {
    const BrickSelection& bricks;
    const Camera& camera;
    /// A copy of the grid's: a delayed-loading source replaces its grid when it drops voxels.
    const openvdb::math::Transform& transform;
    const FrameGeometry& geometry;
    DeviceBudget device;
    std::uint64_t hostBudget = 0;  ///< 0: no limit
    std::size_t hostBatch = 0;     ///< bricks a batch may extract (hostBatchBricks)
    std::uint64_t leafBytesPerBrick = 0;
    BrickCulling culling;
    bool cullOccluded = false;
    TileRouting routing;
    /// Bricks of one value share a slot and are neither extracted nor uploaded
    /// (RenderSettings::constantBricks).
    bool constantBricks = true;
};

/// Runs every layer of `schedule` on `raycaster` (whose frame has begun) and counts into `stats`
/// what it did; `brickSeconds` gains the host's extraction time.
void executeFrame(const FrameSchedule& schedule,
                  io::GridSource& source,
                  Residency& residency,
                  device::Raycaster& raycaster,
                  RenderStats& stats,
                  double& brickSeconds,
                  const ProgressCallback& progress,
                  std::chrono::steady_clock::time_point frameStart);

}  // namespace vdbmarch::render
