#include "device/program.h"

#include "io/errors.h"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace vdbmarch::kernels {
extern const char* const kRaycastCl;
}

namespace vdbmarch::device {

const char* raycastSource() {
    return kernels::kRaycastCl;
}

namespace {
// With MC_KERNEL_DIR set, the program is read from disk: edit a .cl, rerun, no rebuild. The
// directory is the project root, so the program's #include "..." lines resolve with -I.
std::string sourceFromDisk(const char* dir) {
    const std::string path = std::string(dir) + "/device/kernels/raycast.cl";
    std::ifstream in(path);
    if (!in)
        MC_THROW(NoDeviceError, "MC_KERNEL_DIR is set but '", path, "' cannot be read");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}
}  // namespace

cl::Program& ProgramCache::get(const std::string& options) {
    auto it = mPrograms.find(options);
    if (it != mPrograms.end())
        return it->second;

    const char* dir = std::getenv("MC_KERNEL_DIR");
    const std::string source = dir ? sourceFromDisk(dir) : std::string(raycastSource());
    const std::string fullOptions =
        options + " -cl-std=CL1.2" + (dir ? std::string(" -I") + dir : std::string());
    cl::Program program(mContext.context(), source);
    const auto start = std::chrono::steady_clock::now();
    try {
        program.build({mContext.device()}, fullOptions.c_str());
    } catch (const cl::Error& e) {
        std::string log;
        try {
            log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(mContext.device());
        } catch (const cl::Error&) {
            log = "(no build log)";
        }
        MC_THROW(NoDeviceError, "OpenCL program build failed on '", mContext.info().name,
                 "' with options '", fullOptions, "': ", errorName(e.err()), "\nbuild log:\n", log);
    }
    mBuildSeconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return mPrograms.emplace(options, std::move(program)).first->second;
}

}  // namespace vdbmarch::device
