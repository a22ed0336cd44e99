// The documented exit codes of vdbmarch (README, `vdbmarch --help`).
#pragma once

namespace vdbmarch::cli {
constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;   ///< I/O or device failure at run time
constexpr int kExitUsage = 2;     ///< bad usage or input (options, files, grids)
constexpr int kExitNoDevice = 3;  ///< no usable OpenCL device, or the kernel build failed
}  // namespace vdbmarch::cli
