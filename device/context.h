// OpenCL platforms and devices: listing them, choosing one, and the context and queue a render
// runs on. Failures to find or use a device throw NoDeviceError (exit code 3).
#pragma once

#include "device/opencl.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch::device {

struct DeviceInfo {
    int index = 0;  ///< position in the flat list over all platforms (--device N)
    std::string platform;
    std::string name;
    std::string version;             ///< CL_DEVICE_VERSION
    std::string driverVersion;       ///< CL_DRIVER_VERSION
    std::string platformVersion;     ///< CL_PLATFORM_VERSION
    std::string type;                ///< "cpu", "gpu", "accelerator", "other"
    bool localMemoryOnChip = false;  ///< CL_DEVICE_LOCAL_MEM_TYPE is CL_LOCAL
    bool hostUnifiedMemory = false;  ///< CL_DEVICE_HOST_UNIFIED_MEMORY
    std::uint64_t localMemoryBytes = 0;
    std::uint64_t globalMemoryBytes = 0;
    std::uint64_t maxAllocBytes = 0;
    std::uint32_t computeUnits = 0;
    std::uint32_t nativeFloatWidth = 1;  ///< CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT
    bool nvidiaCompilerOptions = false;  ///< lists cl_nv_compiler_options (-cl-nv-*)
    std::size_t maxWorkGroupSize = 0;
};

/// Every device of every platform the ICD loader finds (empty when there is none).
std::vector<DeviceInfo> listDevices();

/// A readable table of the devices, for `vdbmarch info --devices` and error messages.
std::string describeDevices(const std::vector<DeviceInfo>& devices);

/// The device, context and in-order profiling queue of a render.
class Context {
  public:
    /// `selector`: empty (first GPU, else first device), a decimal index into listDevices(),
    /// or a case-insensitive substring of the platform or device name. Throws NoDeviceError
    /// listing the devices found when nothing matches.
    explicit Context(const std::string& selector);

    const DeviceInfo& info() const { return mInfo; }
    cl::Context& context() { return mContext; }
    cl::Device& device() { return mDevice; }
    cl::CommandQueue& queue() { return mQueue; }

  private:
    DeviceInfo mInfo;
    cl::Device mDevice;
    cl::Context mContext;
    cl::CommandQueue mQueue;
};

}  // namespace vdbmarch::device
