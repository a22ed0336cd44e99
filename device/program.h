// Builds the ray-casting program at run time from the sources embedded in the binary (or, for a
// developer loop, from the source tree at $MC_KERNEL_DIR: edit a .cl, rerun, no rebuild).
#pragma once

#include "device/context.h"

#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace vdbmarch::kernels {
/// A file of the OpenCL program, by its path relative to the project root (cmake/EmbedOpenCL).
struct SourceFile {
    const char* path;
    const char* text;
};
}  // namespace vdbmarch::kernels

namespace vdbmarch::device {

/// The text of a program file by its path relative to the project root; empty when missing.
using ReadSourceFile = std::function<std::optional<std::string>(const std::string& path)>;

/// `path` with its #include "..." lines replaced by the files they name (by path relative to the
/// project root, recursively, each occurrence, as the preprocessor with -I at the root would:
/// guarded headers expand to nothing the second time), with #line directives so that build
/// logs name the real files and lines. Throws NoDeviceError for a missing file or an include
/// cycle.
std::string expandIncludes(const std::string& path, const ReadSourceFile& read);

/// The OpenCL programs of device/kernels/: the ray-casting kernels a render launches
/// (raycast.cl), and the test probes (probes.cl), which evaluate the same shared code on given
/// inputs for the tests and are not part of the production program.
enum class ProgramFile { Raycast, Probes };

/// The OpenCL C source of a program, its includes expanded: from the files embedded in the
/// binary, or from the source tree at $MC_KERNEL_DIR when that is set.
std::string programSource(ProgramFile file);

/// Builds programs once per file and option string. Throws NoDeviceError with the build log
/// when the device compiler rejects the program.
class ProgramCache {
  public:
    explicit ProgramCache(Context& context) : mContext(context) {}
    cl::Program& get(const std::string& options, ProgramFile file = ProgramFile::Raycast);
    /// Seconds spent in clBuildProgram so far.
    double buildSeconds() const { return mBuildSeconds; }

  private:
    Context& mContext;
    std::map<std::pair<ProgramFile, std::string>, cl::Program> mPrograms;
    double mBuildSeconds = 0.0;
};

}  // namespace vdbmarch::device
