// Helpers shared by the tests: the OpenCL context (skipping when there is none), image
// comparison, temporary folders, the real data files, and running the vdbmarch executable.
#pragma once

#include "device/context.h"
#include "device/program.h"
#include "io/image.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace vdbmarch::test {

/// The brick size of tests that do not choose one: the test grids (tens of voxels to 128 a
/// side) span several bricks of 32, where the default of 64 would often make one.
inline constexpr int kSeveralBricks = 32;

/// The first OpenCL device (or the one named by $MC_TEST_DEVICE), shared by all tests of a
/// process; nullptr when there is none.
device::Context* openclContext();
device::ProgramCache* programCache();

/// Use at the top of a device test: skips it when no OpenCL device exists.
#define MC_REQUIRE_OPENCL()                     \
    do {                                        \
        if (!::vdbmarch::test::openclContext()) \
            GTEST_SKIP() << "no OpenCL device"; \
    } while (0)

struct ImageDiff {
    double maxAbs = 0.0;   ///< largest channel difference
    double meanAbs = 0.0;  ///< mean over all channels
    int worstX = -1, worstY = -1, worstChannel = -1;
    bool nonFinite = false;
};
ImageDiff compareImages(const io::Image& a, const io::Image& b);
std::string describe(const ImageDiff& d);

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

/// Path of a file of the shared real data set, or "" when it is not there.
std::string realDataFile(const std::string& name);

struct CommandResult {
    int exitCode = -1;
    std::string output;  ///< stdout and stderr together
};
/// Runs `vdbmarch <args>` through the shell; args are passed as written. `env` are shell
/// assignments for the command; by default no tuned paths file (render/tuned_paths.h) is read,
/// so a user's stored measurements do not change what the tests run.
CommandResult runVdbmarch(const std::string& args,
                          const std::string& env = "VDBMARCH_TUNED_PATHS=");

}  // namespace vdbmarch::test
