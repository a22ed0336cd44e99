// The plan of a frame: the settings validated once and resolved against the grid into what a
// frame samples (filters, transfer function, camera, geometry, mode), and the McFrame the device
// renders it with. The device renderer and the C++ reference both start from a FramePlan, so
// they take the same samples.
#pragma once

#include "brick/brick.h"
#include "device/context.h"
#include "device/raycaster.h"
#include "filters/filter.h"
#include "io/grid_source.h"
#include "render/camera.h"
#include "render/frame.h"
#include "render/modes.h"
#include "render/transfer_function.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vdbmarch::render {

struct FramePlan;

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
    /// 0: defaultDeviceMemory (three quarters of a GPU's memory; on a device whose memory is
    /// host memory, what the frame needs, capped).
    std::uint64_t deviceMemory = 0;
    /// Host memory for voxels: the loaded part of a delayed-loading grid plus brick staging,
    /// bytes; 0: no limit.
    std::uint64_t hostMemory = 0;
    /// Skip the tiles, bricks and launches behind screen tiles whose rays have all stopped
    /// (off only to compare images).
    bool cullOccluded = true;
    /// Render bricks whose voxels are all one value from a pool slot shared by that value,
    /// neither extracted nor uploaded (off only to compare images and costs).
    bool constantBricks = true;
    /// Keep the brick pool and the bricks it holds after the frame, for this Renderer's next
    /// frame; false frees the pool once the frame is read back, before the image is made (a
    /// run's last frame: nothing reuses it, and on a device whose memory is host memory it
    /// would stay in RAM while the image is converted and written).
    bool keepBricks = true;
    /// Render mode; empty: iso for level sets, dvr otherwise (render/modes.h).
    std::optional<RenderMode> mode;
    /// iso: the surface's value; empty: 0 for level sets, the middle of the TF range for fog.
    std::optional<double> isovalue;
    SurfaceShader shader = SurfaceShader::Phong;  ///< iso: how hits are shaded
    double depthOpacity = kDefaultDepthOpacity;   ///< dvr: opacity at which the depth is taken
    /// Sort-last rendering over several processes (distributed/): removes from `set` (every
    /// brick of the frame's topology) the bricks this process does not render. Empty: every
    /// brick, as one process renders.
    std::function<void(brick::BrickSet& set, const FramePlan& plan)> brickDomain;
};

/// Where local memory is ordinary RAM, `auto`'s march sends a tile to direct when its ring
/// window (voxels a slice, render/frame.h marchWindow) exceeds this many per ray of the tile:
/// the loads and plane sums then cost more than the taps they save. The threshold comes from
/// PoCL with row copies (device::MarchCopies): docs/BENCHMARKS.md, "The wide-window threshold".
inline constexpr double kMarchWindowPerRay = 12.0;

/// The path `auto` picks where no measurement is stored for the device and program (the
/// "device" rule of RenderStats::pathSource): march, for every device and filter configuration.
device::Path autoPath();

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
/// planFrame of settings already checked by validateSettings.
FramePlan planCheckedFrame(const openvdb::FloatGrid& grid, const RenderSettings& settings);

/// The value range of a grid's active values and tiles, read in pieces that keep a
/// delayed-loading source within `hostBytes` (0: no limit): for presets over a file larger
/// than the host budget. Empty when nothing is active.
std::optional<std::pair<double, double>> streamedValueRange(io::GridSource& source,
                                                            std::uint64_t hostBytes);

/// streamedValueRange of every active tile and of part `part` of `parts` of the leaves, in the
/// tree's order: processes that each take a part read each leaf once between them.
std::optional<std::pair<double, double>> streamedValueRange(io::GridSource& source,
                                                            std::uint64_t hostBytes,
                                                            std::size_t part,
                                                            std::size_t parts);

/// A transfer preset's range from the grid's value range [min, max]: [min(0, min), max], made
/// finite and non-empty.
std::pair<double, double> presetRange(double min, double max);

/// Whether settingsForSource reads the grid's value range: a preset without --tf-range over a
/// delayed-loading source.
bool streamsValueRange(const RenderSettings& settings, const io::GridSource& source);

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

/// The settings a frame of `source` renders with: a transfer preset over a delayed-loading grid
/// gets the grid's value range as --tf-range, read in pieces within the host budget (reading
/// it whole would load every voxel) and kept in `streamedRange` for the next frames of the
/// same source.
RenderSettings settingsForSource(const RenderSettings& settings,
                                 io::GridSource& source,
                                 std::optional<std::pair<double, double>>& streamedRange);

/// The kernel path of a frame and what chose it.
struct PathChoice {
    device::Path path = device::Path::March;
    const char* source = "device";  ///< RenderStats::pathSource: "option", "tuned" or "device"
    bool byDeviceRule = true;       ///< neither --path nor a stored measurement chose it
};
/// --path, else the path `vdbmarch tune --store` measured fastest for this device and filter
/// program (settings.tunedPaths), else autoPath().
PathChoice choosePath(const RenderSettings& settings,
                      const device::DeviceInfo& info,
                      const filters::FilterConfig& filters);

/// The device memory a frame may use: --device-memory (`requested`), or three quarters of the
/// device's memory when it is not given (0) or is more than the device has.
std::uint64_t deviceMemoryBudget(std::uint64_t requested, const device::DeviceInfo& info);

/// Whether the device's global memory is the host's RAM: a CPU device, or one that reports
/// CL_DEVICE_HOST_UNIFIED_MEMORY (an integrated GPU).
bool deviceMemoryIsHostMemory(const device::DeviceInfo& info);

/// Of the host memory available, the share a default pool on a device whose memory is host
/// memory may take, and the most it takes whatever is available (docs/BENCHMARKS.md, "Memory
/// defaults on CPU devices").
inline constexpr std::uint64_t kHostPoolShareDivisor = 4;
inline constexpr std::uint64_t kHostPoolCapBytes = 512ull << 20;
/// On such a device, the most pool a frame that keeps no bricks takes by default: its bricks
/// stream through it (docs/BENCHMARKS.md, "A streaming pool for a single frame").
inline constexpr std::uint64_t kHostStreamPoolBytes = 64ull << 20;
/// On such a device, the bricks one batch extracts (its host staging) are at most the pool's
/// slots divided by kHostStagingShareDivisor, or kHostStagingBytes of bricks if that is more
/// (so that a small frame's layers are not split into more batches).
inline constexpr std::uint32_t kHostStagingShareDivisor = 4;
inline constexpr std::uint64_t kHostStagingBytes = 24ull << 20;

/// The device memory of a frame without --device-memory. On a device whose memory is host
/// memory (deviceMemoryIsHostMemory): what the frame needs (`needBytes`: its frame buffers and
/// work lists and a slot for every brick it can render), capped by a quarter of the host memory
/// available (`hostAvailableBytes`, 0: unknown) and kHostPoolCapBytes, and never less than
/// `minimumBytes` (the frame and one brick): there every byte of the pool is a page of RAM that
/// its first upload faults in, and bricks that do not fit stream through the pool in batches
/// while the next batch is extracted. On other devices three quarters of the device's memory,
/// as deviceMemoryBudget(0, info).
std::uint64_t defaultDeviceMemory(const device::DeviceInfo& info,
                                  std::uint64_t needBytes,
                                  std::uint64_t minimumBytes,
                                  std::uint64_t hostAvailableBytes);

/// The host memory available now (Linux: MemAvailable of /proc/meminfo); 0 when unknown.
std::uint64_t availableHostMemory();

/// Settings the device cannot honour as given, one line each, for the CLI to print: a
/// --device-memory larger than the device's memory, and what is used instead.
std::vector<std::string> deviceWarnings(const RenderSettings& settings,
                                        const device::DeviceInfo& info);

/// The McFrame the device renders the plan with: the frame geometry, the transfer function's
/// lookup, the mode, the shading and the brick block edge, in one place.
McFrame deviceFrame(const FramePlan& plan, int tile, int brickDim);

}  // namespace vdbmarch::render
