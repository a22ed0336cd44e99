// Helpers shared by the tests: the OpenCL context (a test that needs one fails when there is
// none: a missing device is never a skip), image comparison, temporary folders, the real data
// files (missing ones fail the tests that need them), and running the vdbmarch executable.
#pragma once

#include "device/context.h"
#include "device/program.h"
#include "io/image.h"

#include <gtest/gtest.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vdbmarch::test {

/// The brick size of tests that do not choose one: the test grids (tens of voxels to 128 a
/// side) span several bricks of 32, where the default of 64 would often make one.
inline constexpr int kSeveralBricks = 32;

/// The first OpenCL device (or the one named by $MC_TEST_DEVICE), shared by all tests of a
/// process; nullptr when there is none.
device::Context* openclContext();
/// The programs of openclContext(), built once a process and kept in the user's program cache
/// folder (device::userProgramCacheFolder) where the driver keeps none itself.
device::ProgramCache* programCache();
/// Why openclContext() is nullptr (the device layer's message), or "" when there is a device.
const std::string& openclContextError();

/// A second context on the device of openclContext() whose info() reports local memory on chip
/// (CL_LOCAL, a GPU's) when `onChip`, or in global memory otherwise, and, where `hostUnified`
/// is given, its memory as the host's (CL_DEVICE_HOST_UNIFIED_MEMORY) or apart from it (a
/// discrete GPU's), through the test-only $MC_TEST_LOCAL_MEMORY and $MC_TEST_HOST_MEMORY of
/// device/context.cpp (set for the construction only): a CPU device then takes a GPU's choices
/// (march copies, rays per work-item, auto's routing, the read-back). Throws NoDeviceError when
/// there is no device.
std::unique_ptr<device::Context> openclContextWithLocalMemory(
    bool onChip, std::optional<bool> hostUnified = std::nullopt);

/// Use at the top of a device test: fails it (never skips it) when no OpenCL device is usable.
#define MC_REQUIRE_OPENCL()                                                           \
    do {                                                                              \
        if (!::vdbmarch::test::openclContext())                                       \
            FAIL() << "no OpenCL device: " << ::vdbmarch::test::openclContextError(); \
    } while (0)

/// The seeds a randomised test runs with: `fixed` (the same every run), then one seed drawn at
/// random once per process, or $MC_TEST_SEED in its place to repeat a run. Prints them all
/// (the random one with the variable that repeats it); a test names its seed in its messages.
std::vector<unsigned> seeds(std::initializer_list<unsigned> fixed);

struct ImageDiff {
    double maxAbs = 0.0;   ///< largest channel difference
    double meanAbs = 0.0;  ///< mean over all channels
    int worstX = -1, worstY = -1, worstChannel = -1;
    bool nonFinite = false;
};
ImageDiff compareImages(const io::Image& a, const io::Image& b);
std::string describe(const ImageDiff& d);
/// The pixels whose depths differ in any bit (infinite and NaN depths compared as bits), and
/// the first of them in `first` (unchanged when none); the depth planes must be the same size.
std::size_t depthBitsDiffering(const io::Image& a,
                               const io::Image& b,
                               std::size_t* first = nullptr);

/// A fresh empty folder under the system temp folder, removed when the object dies.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return mPath; }
    std::string file(const std::string& name) const { return mPath + "/" + name; }

  private:
    std::string mPath;
};

/// The folder of the shared real data set: $MC_REAL_DATA_DIR if set, else ../shared/data/real
/// next to the repository root.
std::string realDataDir();
/// Where the file `name` of the shared real data set is expected: realDataDir()/name.
std::string realDataPath(const std::string& name);
/// realDataPath(name) when the file is there; otherwise "" and a test failure that names the
/// missing file (the shared data is part of the test setup: a missing file is never a skip).
std::string realDataFile(const std::string& name);

/// Declares `var`, the path of the shared real data file `name`; fails the test when the file
/// is missing.
#define MC_REQUIRE_REAL_FILE(var, name)                              \
    const std::string var = ::vdbmarch::test::realDataFile(name);    \
    do {                                                             \
        if (var.empty())                                             \
            FAIL() << "stopped: a shared real data file is missing"; \
    } while (0)

struct CommandResult {
    int exitCode = -1;
    std::string output;  ///< stdout and stderr together
};
/// Runs `vdbmarch <args>` through the shell; args are passed as written. `env` are shell
/// assignments for the command; by default no tuned paths file (render/tuned_paths.h) is read,
/// so a user's stored measurements do not change what the tests run.
/// Runs a shell command; stdout and stderr together, and the exit status (128 + the signal when
/// it was killed).
CommandResult runShell(const std::string& command);

/// Sets an environment variable (or unsets it: value null) for a scope and puts back what was
/// there, even on a throw.
class ScopedEnv {
  public:
    ScopedEnv(const char* name, const char* value);
    ~ScopedEnv();
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

  private:
    const char* mName;
    std::optional<std::string> mWas;
};
CommandResult runVdbmarch(const std::string& args,
                          const std::string& env = "VDBMARCH_TUNED_PATHS=");

/// What an exit code 3 of vdbmarch means, told apart by its message (README "Exit codes"):
/// "no OpenCL device (exit 3): ..." or "kernel build failed (exit 3): ...", each with the
/// output; "" for any other exit code.
std::string deviceFailure(const CommandResult& r);

/// Use after a vdbmarch run that needs the device: fails the test, saying which of the two it
/// was, when the run exited 3 (no usable device, or the kernel build failed). Never a skip.
#define MC_ASSERT_RAN_ON_DEVICE(result)                                              \
    do {                                                                             \
        const std::string mcDeviceFailure = ::vdbmarch::test::deviceFailure(result); \
        if (!mcDeviceFailure.empty())                                                \
            FAIL() << mcDeviceFailure;                                               \
    } while (0)

}  // namespace vdbmarch::test
