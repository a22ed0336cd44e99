// vdbmarch tune: sweeps the settings that change speed but not the image's meaning (brick
// size, tile size, kernel path; optionally the step, which trades accuracy, see tools/bench.h)
// over one scene, renders each configuration several times and reports what each cost.
//
// Early-stop rule: after its first render, a configuration whose time exceeds
// `earlyStopFactor` times the best median measured so far is not rendered again (it cannot
// become the fastest by its median unless its first run was an outlier that large); it is
// reported as "stopped early" and is never recommended.
//
// Impossible configurations (the renderer throws InputError or DeviceError: a brick size it
// refuses, a tile that does not divide the axis block, a device that cannot hold the bricks)
// are reported as skipped with the error's text. Each render owns its device buffers, so a
// failed configuration leaves nothing behind on the device.
#pragma once

#include "brick/brick.h"
#include "device/context.h"
#include "device/program.h"
#include "device/raycaster.h"
#include "render/renderer.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vdbmarch::tools {

struct TuneConfig {
    int brickSize = brick::kDefaultBrickSize;
    int tile = 8;
    double step = 1.0;
    /// Empty: left to the renderer's `auto` (no --paths, no base path), what a default render
    /// runs, per-tile choices included; reported as "auto".
    std::optional<device::Path> path;
};

/// The path's name, or "auto" for a configuration that left the path to the renderer.
const char* configPathName(const TuneConfig& config);

/// The statistics of a configuration that its CSV and JSON rows report, in their order
/// (render/stats.h names each; the keys are those of --stats-json).
inline constexpr render::Stat kTuneCountStats[] = {render::Stat::bytesUploaded,
                                                   render::Stat::haloOverhead,
                                                   render::Stat::bricksTotal,
                                                   render::Stat::bricksCulledFrustum,
                                                   render::Stat::bricksCulledTransparent,
                                                   render::Stat::bricksRendered,
                                                   render::Stat::localBytesPerGroup,
                                                   render::Stat::tiles,
                                                   render::Stat::tilesFallback,
                                                   render::Stat::bricksCulledOccluded,
                                                   render::Stat::bricksUploaded,
                                                   render::Stat::batches,
                                                   render::Stat::peakPoolBytes};
/// The statistics the readable table shows, after the times.
inline constexpr render::Stat kTuneTableStats[] = {render::Stat::bytesUploaded,
                                                   render::Stat::peakPoolBytes,
                                                   render::Stat::haloOverhead,
                                                   render::Stat::bricksCulledFrustum,
                                                   render::Stat::bricksCulledTransparent,
                                                   render::Stat::bricksCulledOccluded,
                                                   render::Stat::localBytesPerGroup,
                                                   render::Stat::tilesFallback};

enum class TuneOutcome { Measured, StoppedEarly, Skipped };

struct TuneResult {
    TuneConfig config;
    TuneOutcome outcome = TuneOutcome::Measured;
    std::string reason;         ///< why it was skipped
    std::vector<double> times;  ///< seconds per repeat: wall time of the frame(s)
    double median = 0.0, minimum = 0.0, maximum = 0.0;
    /// Statistics of its last render, merged over the orbit's views (render::mergeStats).
    render::RenderStats counts;
};

struct TuneProgress {
    int done = 0, total = 0;
    const TuneResult* last = nullptr;  ///< the configuration just finished
};

struct TuneOptions {
    render::RenderSettings base;  ///< the scene's settings; brick, tile, step, path are swept
    std::vector<int> bricks{8, 16, 32, 64, 128};
    std::vector<int> tiles{4, 8, 16};
    std::vector<double> steps;        ///< empty: base.step only
    std::vector<device::Path> paths;  ///< empty: base.path (empty: the renderer's auto)
    int views = 1;                    ///< orbit of N views around the volume (1: base camera)
    int repeats = 3;
    double earlyStopFactor = 2.0;  ///< 0: every configuration gets all its repeats
    std::function<void(const TuneProgress&)> progress;
};

struct TuneReport {
    std::string device;
    int views = 1, repeats = 0;
    double earlyStopFactor = 0.0;
    /// Best first: measured by median time, then stopped early by their one time, then
    /// skipped in sweep order.
    std::vector<TuneResult> results;
    /// Index into results of the recommendation (the fastest measured), if any was measured.
    std::optional<std::size_t> best;
};

/// Camera settings of an orbit of `views` views: the resolved camera of `base` rotated about
/// the vertical axis (world y) through the centre of the grid's active box, in equal steps.
/// views = 1 returns `base` unchanged. Throws InputError for views < 1.
std::vector<render::CameraSettings> orbitCameras(const openvdb::FloatGrid& grid,
                                                 const render::CameraSettings& base,
                                                 int views);

/// The size of a sweep, known before it starts (`vdbmarch tune` prints it first): every
/// combination of path, step, tile and brick, rendered `repeats` times, each render a frame of
/// `views` views, after one untimed warm-up frame. Early stops and skipped configurations only
/// make it smaller.
struct TuneEstimate {
    int configurations = 0;  ///< paths x steps x tiles x bricks
    int repeats = 0;
    int views = 1;
    long long frames = 0;   ///< configurations x repeats + 1 warm-up
    long long renders = 0;  ///< frames x views
};
TuneEstimate estimateTune(const TuneOptions& options);
/// One line, e.g. "16 configurations x 3 repeats = 48 renders, plus 1 warm-up: 49 in all".
std::string describeEstimate(const TuneEstimate& estimate);

/// Runs the sweep. Throws InputError for bad sweep options (empty lists, repeats < 1); errors
/// of single configurations become skipped results. NoDeviceError (no device, kernel build
/// failure) propagates: no configuration could run.
TuneReport runTune(const openvdb::FloatGrid& grid,
                   const TuneOptions& options,
                   device::Context& context,
                   device::ProgramCache& programs);

/// The readable table, best first, with the recommendation underneath.
std::string tuneTable(const TuneReport& report);
std::string tuneCsv(const TuneReport& report);
std::string tuneJson(const TuneReport& report);

/// The recommendation as a config file `vdbmarch render --config FILE` reads: `key = value`
/// lines with render's option names (brick, tile, step, path) and '#' comments. Throws
/// InputError when nothing was measured.
std::string recommendationConfig(const TuneReport& report);

}  // namespace vdbmarch::tools
