#include "device/context.h"

#include "base/errors.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace vdbmarch::device {

std::string errorName(cl_int code) {
    const char* name = "unknown OpenCL error";
    switch (code) {
#define MC_CASE(c) \
    case c:        \
        name = #c; \
        break;
        MC_CASE(CL_DEVICE_NOT_FOUND)
        MC_CASE(CL_DEVICE_NOT_AVAILABLE)
        MC_CASE(CL_COMPILER_NOT_AVAILABLE)
        MC_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
        MC_CASE(CL_OUT_OF_RESOURCES)
        MC_CASE(CL_OUT_OF_HOST_MEMORY)
        MC_CASE(CL_BUILD_PROGRAM_FAILURE)
        MC_CASE(CL_INVALID_VALUE)
        MC_CASE(CL_INVALID_DEVICE)
        MC_CASE(CL_INVALID_BINARY)
        MC_CASE(CL_INVALID_BUILD_OPTIONS)
        MC_CASE(CL_INVALID_PROGRAM)
        MC_CASE(CL_INVALID_KERNEL_NAME)
        MC_CASE(CL_INVALID_KERNEL_ARGS)
        MC_CASE(CL_INVALID_ARG_INDEX)
        MC_CASE(CL_INVALID_ARG_VALUE)
        MC_CASE(CL_INVALID_ARG_SIZE)
        MC_CASE(CL_INVALID_WORK_DIMENSION)
        MC_CASE(CL_INVALID_WORK_GROUP_SIZE)
        MC_CASE(CL_INVALID_WORK_ITEM_SIZE)
        MC_CASE(CL_INVALID_GLOBAL_WORK_SIZE)
        MC_CASE(CL_INVALID_BUFFER_SIZE)
        MC_CASE(CL_INVALID_MEM_OBJECT)
        MC_CASE(CL_INVALID_COMMAND_QUEUE)
        MC_CASE(CL_INVALID_CONTEXT)
        MC_CASE(CL_PLATFORM_NOT_FOUND_KHR)
#undef MC_CASE
        default:
            break;
    }
    return std::string(name) + " (" + std::to_string(code) + ")";
}

namespace {
std::string typeName(cl_device_type t) {
    if (t & CL_DEVICE_TYPE_GPU)
        return "gpu";
    if (t & CL_DEVICE_TYPE_CPU)
        return "cpu";
    if (t & CL_DEVICE_TYPE_ACCELERATOR)
        return "accelerator";
    return "other";
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

struct Found {
    DeviceInfo info;
    cl::Device device;
};

// A test-only setting of applyTestMemory: $name=yes sets `field`, =no clears it, unset or empty
// leaves it as the device reports.
void applyTestSetting(const char* name, const char* yes, const char* no, bool& field) {
    const char* value = std::getenv(name);
    if (!value || !*value)
        return;
    if (std::strcmp(value, yes) == 0)
        field = true;
    else if (std::strcmp(value, no) == 0)
        field = false;
    else
        MC_THROW(NoDeviceError, name, "='", value, "' is neither '", yes, "' nor '", no,
                 "' (a test-only setting)");
}

// Test-only: $MC_TEST_LOCAL_MEMORY=on-chip (or =global) makes every device report its local
// memory as on chip (CL_LOCAL) or as global memory, and $MC_TEST_HOST_MEMORY=separate (or
// =unified) its memory as apart from the host's or not (CL_DEVICE_HOST_UNIFIED_MEMORY), so that
// tests run a GPU's choices (the march copy layout and rays per work-item, auto's tile routing,
// the read-back of the accumulators) on a CPU device. The device itself is unchanged. For the
// tests only; no option of vdbmarch sets them.
void applyTestMemory(DeviceInfo& info) {
    applyTestSetting("MC_TEST_LOCAL_MEMORY", "on-chip", "global", info.localMemoryOnChip);
    applyTestSetting("MC_TEST_HOST_MEMORY", "unified", "separate", info.hostUnifiedMemory);
}

std::vector<Found> findDevices() {
    std::vector<Found> out;
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error&) {
        return out;  // the ICD loader found no platform
    }
    for (cl::Platform& p : platforms) {
        std::vector<cl::Device> devices;
        try {
            p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
        } catch (const cl::Error&) {
            continue;
        }
        for (cl::Device& d : devices) {
            DeviceInfo i;
            i.index = static_cast<int>(out.size());
            i.platform = p.getInfo<CL_PLATFORM_NAME>();
            i.name = d.getInfo<CL_DEVICE_NAME>();
            i.version = d.getInfo<CL_DEVICE_VERSION>();
            i.driverVersion = d.getInfo<CL_DRIVER_VERSION>();
            i.platformVersion = p.getInfo<CL_PLATFORM_VERSION>();
            i.type = typeName(d.getInfo<CL_DEVICE_TYPE>());
            i.localMemoryOnChip = d.getInfo<CL_DEVICE_LOCAL_MEM_TYPE>() == CL_LOCAL;
            i.hostUnifiedMemory = d.getInfo<CL_DEVICE_HOST_UNIFIED_MEMORY>() == CL_TRUE;
            i.localMemoryBytes = d.getInfo<CL_DEVICE_LOCAL_MEM_SIZE>();
            i.globalMemoryBytes = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
            i.maxAllocBytes = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
            i.computeUnits = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
            i.nativeFloatWidth = d.getInfo<CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT>();
            i.maxWorkGroupSize = d.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
            i.nvidiaCompilerOptions = d.getInfo<CL_DEVICE_EXTENSIONS>().find(
                                          "cl_nv_compiler_options") != std::string::npos;
            applyTestMemory(i);
            // The C strings OpenCL returns may carry a trailing NUL.
            for (std::string* s :
                 {&i.platform, &i.name, &i.version, &i.driverVersion, &i.platformVersion}) {
                while (!s->empty() && s->back() == '\0')
                    s->pop_back();
            }
            out.push_back({i, d});
        }
    }
    return out;
}
}  // namespace

std::vector<DeviceInfo> listDevices() {
    std::vector<DeviceInfo> out;
    for (const Found& f : findDevices())
        out.push_back(f.info);
    return out;
}

std::string describeDevices(const std::vector<DeviceInfo>& devices) {
    if (devices.empty()) {
        return "no OpenCL device found (is an ICD installed? on Debian: pocl-opencl-icd)\n";
    }
    std::ostringstream s;
    for (const DeviceInfo& d : devices) {
        s << "  [" << d.index << "] " << d.name << " (" << d.type << ", " << d.platform << ", "
          << d.version << ", " << d.computeUnits << " compute units, "
          << (d.globalMemoryBytes >> 20) << " MiB global, " << (d.localMemoryBytes >> 10)
          << " KiB local " << (d.localMemoryOnChip ? "on chip" : "in global memory") << ")\n";
    }
    return s.str();
}

Context::Context(const std::string& selector) {
    std::vector<Found> found = findDevices();
    if (found.empty()) {
        MC_THROW(NoDeviceError, describeDevices({}));
    }
    const Found* chosen = nullptr;
    if (selector.empty()) {
        for (const Found& f : found) {
            if (f.info.type == "gpu") {
                chosen = &f;
                break;
            }
        }
        if (!chosen)
            chosen = &found.front();
    } else if (std::all_of(selector.begin(), selector.end(),
                           [](unsigned char c) { return std::isdigit(c); })) {
        const unsigned long idx = std::stoul(selector);
        if (idx < found.size())
            chosen = &found[idx];
    } else {
        const std::string want = lower(selector);
        for (const Found& f : found) {
            if (lower(f.info.name).find(want) != std::string::npos ||
                lower(f.info.platform).find(want) != std::string::npos) {
                chosen = &f;
                break;
            }
        }
    }
    if (!chosen) {
        std::vector<DeviceInfo> infos;
        infos.reserve(found.size());
        for (const Found& f : found)
            infos.push_back(f.info);
        MC_THROW(NoDeviceError, "no OpenCL device matches '", selector, "'; devices:\n",
                 describeDevices(infos));
    }
    mInfo = chosen->info;
    mDevice = chosen->device;
    try {
        mContext = cl::Context(mDevice);
        mQueue = cl::CommandQueue(mContext, mDevice, CL_QUEUE_PROFILING_ENABLE);
    } catch (const cl::Error& e) {
        MC_THROW(NoDeviceError, "cannot use OpenCL device '", mInfo.name, "': ", e.what(), " ",
                 errorName(e.err()));
    }
}

}  // namespace vdbmarch::device
