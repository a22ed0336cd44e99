// Builds the ray-casting program at run time from the sources embedded in the binary (or, for a
// developer loop, from the source tree at $MC_KERNEL_DIR: edit a .cl, rerun, no rebuild).
#pragma once

#include "device/context.h"

#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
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

/// How a program was obtained (RenderStats::programCache, statistics key `program_cache`).
enum class ProgramSource {
    Memory,  ///< built or loaded earlier in this process
    Hit,     ///< loaded from the disk cache
    Miss,    ///< built from source and stored in the disk cache
    Off,     ///< built from source; no disk cache (--no-program-cache, or no cache folder)
    Driver,  ///< built from source; the driver keeps built programs itself (driverCachesPrograms)
};
const char* programSourceName(ProgramSource source);

/// Whether the device's driver keeps built programs between runs by itself, so that a disk
/// cache of ours adds nothing: PoCL (its kernel cache, on by default), which moreover compiles
/// every kernel of a program when asked for its binary (minutes for this program on 2 cores).
bool driverCachesPrograms(const DeviceInfo& info);

/// The user's folder for the program binary cache: $XDG_CACHE_HOME/vdbmarch/programs, else
/// $HOME/.cache/vdbmarch/programs; empty when neither is set.
std::string userProgramCacheFolder();

/// What identifies a built program: the device (name and version), its driver and platform
/// versions, the build options and the source text. Any change to one of them is another
/// program.
std::string programIdentity(const DeviceInfo& info,
                            const std::string& options,
                            const std::string& source);
/// The file name of the disk cache entry for an identity: a 64-bit hash in hex, ".clbin".
std::string programEntryName(const std::string& identity);

/// A disk cache entry: a header naming the format, the identity in full and the binary's size
/// and checksum, then the binary. The identity is compared in full, so a hash collision or a
/// file copied from another machine is a foreign entry, not a wrong program.
std::string encodeProgramEntry(const std::string& identity, const std::string& binary);
/// The binary of an entry, or nothing when the entry is damaged (truncated, wrong format or
/// checksum) or belongs to another identity.
std::optional<std::string> decodeProgramEntry(const std::string& entry,
                                              const std::string& identity);

/// Builds programs once per file and option string. With a cache folder, a built program's binary
/// (CL_PROGRAM_BINARIES) is kept there, one file per identity (programIdentity), written
/// atomically, and a later run loads it instead of compiling the source: the Intel CPU runtime
/// spends seconds a run compiling. A damaged, foreign or rejected entry is ignored and
/// replaced; failing to store an entry only costs the next run a build. Throws NoDeviceError
/// with the build log when the device compiler rejects the program.
class ProgramCache {
  public:
    /// `cacheFolder`: where binaries are kept (created when needed); empty: none. It is not used
    /// where the driver caches programs itself (driverCachesPrograms) unless
    /// `evenWhereDriverCaches`.
    explicit ProgramCache(Context& context,
                          std::string cacheFolder = "",
                          bool evenWhereDriverCaches = false);
    /// Safe to call from several threads (Raycaster::setProgram builds on a thread of its own).
    /// The statistics below are for a time when no call is in flight.
    cl::Program& get(const std::string& options, ProgramFile file = ProgramFile::Raycast);
    /// Seconds spent in clBuildProgram so far (from source or from a binary).
    double buildSeconds() const { return mBuildSeconds; }
    /// How the program of the last get() was obtained.
    ProgramSource lastSource() const { return mLastSource; }
    const std::string& cacheFolder() const { return mCacheFolder; }

  private:
    std::optional<cl::Program> loadCached(const std::string& path,
                                          const std::string& identity,
                                          const std::string& fullOptions);
    void store(const std::string& path, const std::string& identity, cl::Program& program);

    Context& mContext;
    std::mutex mMutex;  // guards the programs and the statistics
    std::string mCacheFolder;
    std::map<std::pair<ProgramFile, std::string>, cl::Program> mPrograms;
    double mBuildSeconds = 0.0;
    ProgramSource mLastSource = ProgramSource::Off;
    bool mDriverCaches = false;  // a folder was given, and the driver caches programs itself
};

}  // namespace vdbmarch::device
