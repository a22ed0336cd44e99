// Builds the ray-casting program at run time from the sources embedded in the binary (or, for a
// developer loop, from $MC_KERNEL_DIR/raycast.cl plus the shared headers beside it).
#pragma once

#include "device/context.h"

#include <map>
#include <string>

namespace vdbmarch::device {

/// The embedded OpenCL C source of the ray-casting program (all shared headers inlined).
const char* raycastSource();

/// Builds programs once per option string. Throws NoDeviceError with the build log when the
/// device compiler rejects the program.
class ProgramCache {
  public:
    explicit ProgramCache(Context& context) : mContext(context) {}
    cl::Program& get(const std::string& options);
    /// Seconds spent in clBuildProgram so far.
    double buildSeconds() const { return mBuildSeconds; }

  private:
    Context& mContext;
    std::map<std::string, cl::Program> mPrograms;
    double mBuildSeconds = 0.0;
};

}  // namespace vdbmarch::device
