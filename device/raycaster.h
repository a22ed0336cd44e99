// Runs the ray-casting kernels of one frame: uploads the bricks into a device pool, launches one
// kernel per front-to-back layer and reads back the per-pixel accumulators.
#pragma once

#include "device/context.h"
#include "device/frame_shared.h"
#include "device/program.h"

#include <cstdint>
#include <future>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace vdbmarch::device {

static_assert(sizeof(McShading) == 36 * 4, "McShading layout changed: update the device");
static_assert(sizeof(McFrame) == 6 * 16 + 16 * 4 + 12 * 4 + 8 * 4 + sizeof(McShading),
              "McFrame layout changed: update the device");
static_assert(sizeof(McBrick) == 64, "McBrick layout changed");
static_assert(sizeof(McWork) == 16, "McWork layout changed");

/// Which kernel renders the tiles (see device/kernels/raycast.cl).
enum class Path { Direct, Lockstep, March };

/// How a march work-group shares out copying slices into its ring and forming the plane sums
/// (MC_ROW_COPIES in device/kernels/raycast.cl). The ring and the image are the same either way.
enum class MarchCopies {
    Elements,  ///< consecutive voxels to consecutive work-items: coalesced on a GPU
    Rows,      ///< whole rows to a work-item: one inner loop a row where items run in turn (CPU)
};

/// Rows where local memory is ordinary RAM (a CPU device), else Elements.
MarchCopies defaultMarchCopies(const DeviceInfo& info);
const char* marchCopiesName(MarchCopies copies);

/// Whether the program keeps its rare per-sample paths as calls (MC_OUTLINE_COLD in
/// device/kernels/ray.cl): on a CPU device, where PoCL took minutes over the kernels with them
/// inlined. $VDBMARCH_OUTLINE_COLD, 0 or 1, overrides it (the image is the same either way; set
/// only to compare them). Throws InputError on another value.
bool outlineColdPaths(const DeviceInfo& info);

/// Rays a work-item of the march kernel marches (MC_MARCH_RAYS), which sizes its work-groups.
/// With copies by rows (a CPU device): 64, a whole 8x8 tile. A CPU compiler vectorises only
/// innermost loops, so the work-item's own loops over its rays are what run across rays in
/// vector lanes, and the group's per-plane work (window set-up, barriers) is paid once a tile
/// instead of once a ray. With copies by elements (a GPU): 1, a work-item a ray. Four rays a
/// work-item, the rule before for the plane-sum programs, left the group of an 8x8 tile 16
/// work-items, half a warp, and the four rays' state took about twice the registers
/// (docs/BENCHMARKS.md, "GPU resources").
int marchRaysPerItem(MarchCopies copies);

/// How many rays the march's loops over a work-item's rays run at once where a CPU compiler
/// vectorises them (MC_ACROSS_WIDTH, copies by rows): the device's native float vector width,
/// a power of two from 4 to 16. Wider than the registers, each vector operation is several
/// (two on AVX2 at 16), which was slower (docs/BENCHMARKS.md).
int acrossRaysWidth(const DeviceInfo& info);

/// The register cap a program is built with: `programCap` (FilterConfig::gpuRegisterCap), or
/// $VDBMARCH_REGISTER_CAP where set, a count from 0 (none) to 255, so that a GPU can time the
/// program with and without it (scripts/gpu_bench.sh). Throws InputError on another value.
int registerCap(int programCap);

/// The options a program is built with: a filter program's -D `options` and those of the march
/// layout (MC_MARCH_RAYS, MC_ROW_COPIES, MC_ACROSS_WIDTH, MC_OUTLINE_COLD), plus, on a device
/// that takes NVIDIA's compiler options, `cap` (registerCap(), 0 for none) as
/// -cl-nv-maxrregcount, with copies by elements only: the cap was measured for that
/// layout, one ray a march work-item, where 64 rays a work-item would spill under it.
std::string programBuildOptions(const std::string& options,
                                int marchRaysPerItem,
                                MarchCopies copies,
                                int cap,
                                const DeviceInfo& info);

const char* pathName(Path path);
/// Throws InputError unless name is direct, lockstep or march.
Path parsePath(const std::string& name);

struct RaycastStats {
    double uploadSeconds = 0.0;  ///< host time enqueueing copies of bricks, tables, work lists
    double kernelSeconds = 0.0;  ///< sum of the kernels' device execution times
    double readSeconds = 0.0;    ///< accumulators (into two new halves) and tile flags back
    std::uint64_t launches = 0;
    std::uint64_t workGroups = 0;
    std::uint64_t brickBytesUploaded = 0;    ///< voxels of bricks copied into the pool
    std::uint64_t controlBytesUploaded = 0;  ///< frame constants, TF, descriptors, work lists
    std::uint64_t localBytesPerGroup = 0;    ///< largest __local allocation of a march launch
};

/// Device bytes a frame needs besides the brick pool: accumulators, counters, tile flags and the
/// TF table (work lists and descriptors are budgeted by the caller).
std::uint64_t frameDeviceBytes(int width, int height, int tile, std::size_t tfFloats);

class Raycaster {
  public:
    Raycaster(Context& context, ProgramCache& programs);

    /// Selects the program of a filter configuration (`options`: its -D defines;
    /// `marchSlices`: FilterConfig::marchSlices, which sizes the march kernel's __local
    /// memory; `marchRaysPerItem`: marchRaysPerItem(), which sizes its work-groups;
    /// `copies`: how march groups share out their copies; `programRegisterCap`:
    /// FilterConfig::gpuRegisterCap, registerCap and programBuildOptions). Returns at once: the
    /// program is obtained (built on first use) on another thread, so that the frame's bricks are
    /// scheduled and extracted while the device compiles. The first launch waits for it.
    void setProgram(const std::string& options,
                    int marchSlices,
                    int marchRaysPerItem,
                    MarchCopies copies,
                    int programRegisterCap);
    /// Waits for the program of the last setProgram and makes its kernels; rethrows what its
    /// build threw (NoDeviceError with the build log). Launches call it; a frame that launched
    /// nothing calls it too, to report the build.
    void awaitProgram();

    /// Starts a frame: uploads the frame constants and the TF table (4 floats an entry) and
    /// clears width * height accumulators.
    void beginFrame(const McFrame& frame, const std::vector<float>& tfTable);

    /// Makes the brick pool hold `slots` bricks of `brickVoxels` floats. The pool and its
    /// contents survive frames while its shape does not change; a new shape starts empty (the
    /// return value says so). Throws DeviceError when the device cannot hold it.
    bool ensurePool(std::uint32_t slots, std::size_t brickVoxels);

    /// Copies one brick (`brickVoxels` floats at staging->data() + offset) into a slot,
    /// asynchronously: the raycaster keeps `staging` alive until the copy is done.
    void uploadBrick(std::uint32_t slot,
                     const std::shared_ptr<const std::vector<float>>& staging,
                     std::size_t offset);

    /// Sets every voxel of a slot to `value` on the device (a constant brick's shared slot):
    /// nothing is copied from the host.
    void fillBrick(std::uint32_t slot, float value);

    /// The brick descriptors the following launches index (McWork::brick).
    void setBrickDescs(const std::vector<McBrick>& descs);

    /// One launch of `path` over work-groups; returns immediately (in-order queue). March
    /// launches give the ring's window size (voxels along the fast and slow axes).
    void launch(Path path, const std::vector<McWork>& work, int wFast = 0, int wSlow = 0);

    /// Enqueues the tile-flag kernel after the launches so far: per screen tile of the frame's
    /// tile size (row-major), whether every ray in it has stopped. Read with readStoppedTiles.
    void enqueueStoppedTiles();
    /// Waits for the flags of the last enqueueStoppedTiles.
    std::vector<std::uint8_t> readStoppedTiles();

    /// Waits for every brick copy queued so far and releases their staging.
    void finishUploads();
    /// Host bytes of staging buffers whose copies have not finished yet.
    std::uint64_t stagingBytesInFlight();

    /// Device bytes that work lists and descriptor tables of queued launches may hold: a launch
    /// past it waits for earlier ones to finish. 0: no limit.
    void setControlBudget(std::uint64_t bytes) { mControlBudget = bytes; }

    /// Waits for the frame and returns the first accumulator of each pixel (4 floats: in dvr
    /// premultiplied rgb and optical depth); `aux`, when given, receives the second (4 floats a
    /// pixel; device/frame_shared.h describes both per mode).
    /// The frame's device buffers are released.
    std::vector<float> finish(std::vector<float>* aux = nullptr);

    /// Slots of the brick pool (0: none, as before the first frame or after releasePool).
    std::uint32_t poolSlots() const { return mPoolSlots; }
    /// Gives up the brick pool (the next ensurePool allocates a new, empty one). Queued
    /// launches still read it: the device frees it once they are done.
    void releasePool();

    const RaycastStats& stats() const { return mStats; }
    /// Samples the kernels took and voxels they read from global memory in this frame
    /// (counted on the device; valid after finish()).
    std::uint64_t samples() const { return mSamples; }
    std::uint64_t globalVoxelReads() const { return mReads; }

  private:
    // Pixels read back at a time by finish().
    static constexpr std::size_t kReadbackPixels = std::size_t{1} << 17;

    void addEventTime(cl::Event& e, double& seconds);
    // finish()'s read-back of the accumulators into their two halves (acc, aux).
    void readAccumulatorsMapped(std::size_t pixels,
                                std::vector<float>& out,
                                std::vector<float>* aux);
    void readAccumulatorsInPieces(std::size_t pixels,
                                  std::vector<float>& out,
                                  std::vector<float>* aux);
    void dropFinished();
    std::uint64_t controlBytesInFlight() const;

    Context& mContext;
    ProgramCache& mPrograms;
    std::future<cl::Program*> mPendingProgram;  // of the last setProgram, until awaited
    cl::Kernel mKernels[3];                     // indexed by Path
    cl::Kernel mStoppedKernel;
    int mMarchRays = 1;    ///< rays a work-item of the march kernel marches
    int mMarchSlices = 0;  ///< slices of wFast x wSlow floats in a march group's __local memory
    McFrame mFrame{};
    cl::Buffer mFrameBuffer, mTf, mAccum, mPool, mBricks, mCounters, mStopped;
    std::uint32_t mPoolSlots = 0;
    std::size_t mBrickVoxels = 0;
    int mTilesX = 0, mTilesY = 0;
    // Work lists and descriptor tables, each with the last launch that reads it: released once
    // that launch is done, so that a frame's control data stays within its budget.
    std::vector<std::pair<cl::Event, cl::Buffer>> mWorkBuffers;
    cl::Event mLastLaunch;
    std::uint64_t mControlBudget = 0;
    std::vector<cl::Event> mKernelEvents;
    // Host staging of asynchronous brick copies, released once their copy is complete.
    std::vector<std::pair<cl::Event, std::shared_ptr<const std::vector<float>>>> mStaging;
    RaycastStats mStats;
    std::uint64_t mSamples = 0;
    std::uint64_t mReads = 0;
};

}  // namespace vdbmarch::device
