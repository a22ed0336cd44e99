// Runs the ray-casting kernels of one frame: uploads the bricks into a device pool, launches one
// kernel per front-to-back layer and reads back the per-pixel accumulators.
#pragma once

#include "device/context.h"
#include "device/frame_shared.h"
#include "device/program.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch::device {

static_assert(sizeof(McShading) == 36 * 4, "McShading layout changed: update the device");
static_assert(sizeof(McFrame) == 6 * 16 + 16 * 4 + 12 * 4 + 8 * 4 + sizeof(McShading),
              "McFrame layout changed: update the device");
static_assert(sizeof(McBrick) == 32, "McBrick layout changed");
static_assert(sizeof(McWork) == 16, "McWork layout changed");

/// Which kernel renders the tiles (see device/kernels/raycast.cl).
enum class Path { Direct, Lockstep, March };

const char* pathName(Path path);
/// Throws InputError unless name is direct, lockstep or march.
Path parsePath(const std::string& name);

struct RaycastStats {
    double uploadSeconds = 0.0;  ///< host to device copies of bricks, tables and accumulators
    double kernelSeconds = 0.0;  ///< sum of the kernels' device execution times
    double readSeconds = 0.0;    ///< accumulators back to the host
    std::uint64_t launches = 0;
    std::uint64_t workGroups = 0;
    std::uint64_t bytesUploaded = 0;
    std::uint64_t localBytesPerGroup = 0;  ///< largest __local allocation of a march launch
};

class Raycaster {
  public:
    Raycaster(Context& context, ProgramCache& programs);

    /// Selects the program of a filter configuration (`options`: its -D defines; `taps` per
    /// axis gathered for a sample); builds it on first use.
    void setProgram(const std::string& options, int taps);

    /// Starts a frame: uploads the frame constants and the TF table (4 floats an entry) and
    /// clears width * height accumulators.
    void beginFrame(const McFrame& frame, const std::vector<float>& tfTable);

    /// Uploads `count` bricks of `brickVoxels` floats each into slots 0..count-1 and their
    /// descriptors. Throws DeviceError when the device cannot hold them.
    void setBricks(const std::vector<McBrick>& descs,
                   const float* voxels,
                   std::size_t count,
                   std::size_t brickVoxels);

    /// One launch of `path` over work-groups; returns immediately (in-order queue). March
    /// launches give the ring's window size (voxels along the fast and slow axes).
    void launch(Path path, const std::vector<McWork>& work, int wFast = 0, int wSlow = 0);

    /// Waits for the frame and returns the first accumulator of each pixel (4 floats: in dvr
    /// premultiplied rgb and optical depth); `aux`, when given, receives the second (4 floats a
    /// pixel; device/frame_shared.h describes both per mode).
    std::vector<float> finish(std::vector<float>* aux = nullptr);

    const RaycastStats& stats() const { return mStats; }
    /// Samples the kernels took and voxels they read from global memory in this frame
    /// (counted on the device; valid after finish()).
    std::uint64_t samples() const { return mSamples; }
    std::uint64_t globalVoxelReads() const { return mReads; }

  private:
    void addEventTime(cl::Event& e, double& seconds);

    Context& mContext;
    ProgramCache& mPrograms;
    cl::Kernel mKernels[3];  // indexed by Path
    int mTaps = 0;
    McFrame mFrame{};
    cl::Buffer mFrameBuffer, mTf, mAccum, mPool, mBricks, mCounters;
    std::vector<cl::Buffer> mWorkBuffers;  // kept alive until finish()
    std::vector<cl::Event> mKernelEvents;
    RaycastStats mStats;
    std::uint64_t mSamples = 0;
    std::uint64_t mReads = 0;
};

}  // namespace vdbmarch::device
