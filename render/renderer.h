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
#include "render/stats.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vdbmarch::render {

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

/// A frame's per-pixel accumulators before they become an image (device/frame_shared.h: acc and
/// aux, 4 floats each, in pixel order), for compositing the parts of a frame.
struct FrameAccumulators {
    std::vector<float> acc, aux;
};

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
    /// DeviceError / NoDeviceError for device failures. With `accumulators`, the frame's
    /// accumulators are moved there instead, and the image returned has the frame's attributes
    /// and no pixels (the caller composites them).
    io::Image render(io::GridSource& source,
                     const RenderSettings& settings,
                     RenderStats& stats,
                     const ProgressCallback& progress = {},
                     FrameAccumulators* accumulators = nullptr);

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
