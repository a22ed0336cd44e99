#include "device/program.h"

#include "base/errors.h"
#include "base/user_cache.h"
#include "io/atomic_file.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace vdbmarch::kernels {
extern const SourceFile kProgramFiles[];
extern const std::size_t kProgramFilesCount;
}  // namespace vdbmarch::kernels

namespace vdbmarch::device {

namespace {
const char* mainFile(ProgramFile file) {
    return file == ProgramFile::Probes ? "device/kernels/probes.cl" : "device/kernels/raycast.cl";
}

// The file named by an #include "..." line, if the line is one.
std::optional<std::string> includedFile(const std::string& line) {
    std::size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line[i] != '#')
        return std::nullopt;
    i = line.find_first_not_of(" \t", i + 1);
    if (i == std::string::npos || line.compare(i, 7, "include") != 0)
        return std::nullopt;
    const std::size_t open = line.find_first_not_of(" \t", i + 7);
    if (open == std::string::npos || line[open] != '"')
        return std::nullopt;
    const std::size_t close = line.find('"', open + 1);
    if (close == std::string::npos)
        return std::nullopt;
    return line.substr(open + 1, close - open - 1);
}

void expand(const std::string& path,
            const ReadSourceFile& read,
            std::vector<std::string>& stack,
            std::string& out) {
    if (std::find(stack.begin(), stack.end(), path) != stack.end())
        MC_THROW(NoDeviceError, "the OpenCL program includes '", path, "' from itself");
    const std::optional<std::string> text = read(path);
    if (!text) {
        MC_THROW(NoDeviceError, "the OpenCL program's file '", path, "' is missing",
                 stack.empty() ? "" : " (included from '", stack.empty() ? "" : stack.back(),
                 stack.empty() ? "" : "')");
    }
    stack.push_back(path);
    out += "#line 1 \"" + path + "\"\n";
    std::istringstream in(*text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        if (const auto included = includedFile(line)) {
            expand(*included, read, stack, out);
            out += "#line " + std::to_string(n + 1) + " \"" + path + "\"\n";
        } else {
            out += line;
            out += '\n';
        }
    }
    stack.pop_back();
}
}  // namespace

std::string expandIncludes(const std::string& path, const ReadSourceFile& read) {
    std::vector<std::string> stack;
    std::string out;
    expand(path, read, stack, out);
    return out;
}

std::string programSource(ProgramFile file) {
    const char* top = mainFile(file);
    // With MC_KERNEL_DIR set, the files are read from that source tree.
    if (const char* dir = std::getenv("MC_KERNEL_DIR")) {
        return expandIncludes(top, [dir](const std::string& path) -> std::optional<std::string> {
            std::ifstream in(std::string(dir) + "/" + path);
            if (!in)
                return std::nullopt;
            std::ostringstream s;
            s << in.rdbuf();
            return s.str();
        });
    }
    return expandIncludes(top, [](const std::string& path) -> std::optional<std::string> {
        for (std::size_t i = 0; i < kernels::kProgramFilesCount; ++i) {
            if (path == kernels::kProgramFiles[i].path)
                return std::string(kernels::kProgramFiles[i].text);
        }
        return std::nullopt;
    });
}

namespace {
std::uint64_t fnv1a64(const std::string& text) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    return h;
}

std::string hex64(std::uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

constexpr const char* kEntryMagic = "vdbmarch program binary 1\n";

// A decimal number ending in a newline at `pos`, advancing past it.
std::optional<std::uint64_t> readNumberLine(const std::string& s, std::size_t& pos) {
    const std::size_t end = s.find('\n', pos);
    if (end == std::string::npos || end == pos || end - pos > 19)
        return std::nullopt;
    std::uint64_t v = 0;
    for (std::size_t i = pos; i < end; ++i) {
        if (s[i] < '0' || s[i] > '9')
            return std::nullopt;
        v = v * 10 + static_cast<std::uint64_t>(s[i] - '0');
    }
    pos = end + 1;
    return v;
}

std::optional<std::string> readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return std::nullopt;
    std::ostringstream s;
    s << in.rdbuf();
    if (!in && !in.eof())
        return std::nullopt;
    return s.str();
}
}  // namespace

std::string userProgramCacheFolder() {
    const std::string folder = userCacheFolder();
    return folder.empty() ? "" : folder + "/programs";
}

bool driverCachesPrograms(const DeviceInfo& info) {
    return info.platform.find("Portable Computing Language") != std::string::npos;
}

ProgramCache::ProgramCache(Context& context, std::string cacheFolder, bool evenWhereDriverCaches)
    : mContext(context), mCacheFolder(std::move(cacheFolder)) {
    if (!mCacheFolder.empty() && !evenWhereDriverCaches && driverCachesPrograms(context.info())) {
        mCacheFolder.clear();
        mDriverCaches = true;
    }
}

const char* programSourceName(ProgramSource source) {
    switch (source) {
        case ProgramSource::Memory:
            return "memory";
        case ProgramSource::Hit:
            return "hit";
        case ProgramSource::Miss:
            return "miss";
        case ProgramSource::Driver:
            return "driver";
        case ProgramSource::Off:
            break;
    }
    return "off";
}

std::string programIdentity(const DeviceInfo& info,
                            const std::string& options,
                            const std::string& source) {
    std::ostringstream s;
    s << "platform: " << info.platform << "\nplatform version: " << info.platformVersion
      << "\ndevice: " << info.name << "\ndevice version: " << info.version
      << "\ndriver version: " << info.driverVersion << "\noptions: " << options
      << "\nsource: " << hex64(fnv1a64(source)) << " " << source.size() << " bytes\n";
    return s.str();
}

std::string programEntryName(const std::string& identity) {
    return hex64(fnv1a64(identity)) + ".clbin";
}

std::string encodeProgramEntry(const std::string& identity, const std::string& binary) {
    std::string out = kEntryMagic;
    out += std::to_string(identity.size()) + "\n" + identity;
    out += std::to_string(binary.size()) + "\n" + hex64(fnv1a64(binary)) + "\n";
    out += binary;
    return out;
}

std::optional<std::string> decodeProgramEntry(const std::string& entry,
                                              const std::string& identity) {
    const std::string magic = kEntryMagic;
    if (entry.compare(0, magic.size(), magic) != 0)
        return std::nullopt;
    std::size_t pos = magic.size();
    const auto idSize = readNumberLine(entry, pos);
    if (!idSize || *idSize > entry.size() - pos)
        return std::nullopt;
    if (entry.compare(pos, *idSize, identity) != 0 || *idSize != identity.size())
        return std::nullopt;
    pos += *idSize;
    const auto binSize = readNumberLine(entry, pos);
    if (!binSize || pos + 17 > entry.size() || entry[pos + 16] != '\n')
        return std::nullopt;
    const std::string checksum = entry.substr(pos, 16);
    pos += 17;
    if (*binSize == 0 || *binSize != entry.size() - pos)
        return std::nullopt;
    std::string binary = entry.substr(pos);
    if (hex64(fnv1a64(binary)) != checksum)
        return std::nullopt;
    return binary;
}

std::optional<cl::Program> ProgramCache::loadCached(const std::string& path,
                                                    const std::string& identity,
                                                    const std::string& fullOptions) {
    const std::optional<std::string> entry = readFile(path);
    if (!entry)
        return std::nullopt;
    const std::optional<std::string> binary = decodeProgramEntry(*entry, identity);
    if (!binary)
        return std::nullopt;
    const auto start = std::chrono::steady_clock::now();
    try {
        const cl::Program::Binaries binaries{
            std::vector<unsigned char>(binary->begin(), binary->end())};
        std::vector<cl_int> status;
        cl::Program program(mContext.context(), {mContext.device()}, binaries, &status);
        program.build({mContext.device()}, fullOptions.c_str());
        mBuildSeconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return program;
    } catch (const cl::Error&) {
        // The driver rejected the binary (another driver build with the same version string,
        // say): build from source and replace the entry.
        mBuildSeconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return std::nullopt;
    }
}

void ProgramCache::store(const std::string& path,
                         const std::string& identity,
                         cl::Program& program) {
    try {
        const std::vector<std::vector<unsigned char>> binaries =
            program.getInfo<CL_PROGRAM_BINARIES>();
        if (binaries.size() != 1 || binaries[0].empty())
            return;
        const std::string binary(binaries[0].begin(), binaries[0].end());
        std::error_code ec;
        std::filesystem::create_directories(mCacheFolder, ec);
        io::writeTextAtomically(path, encodeProgramEntry(identity, binary));
    } catch (const std::exception&) {
        // A cache that cannot be written (read-only home, full disk) costs the next run a
        // build, not this render.
    }
}

namespace {
// Options added to every build from $VDBMARCH_EXTRA_BUILD_OPTIONS, such as a driver's own
// (NVIDIA's -cl-nv-verbose, which puts its ptxas figures in the build log; scripts/gpu_bench.sh).
// They are part of the program's identity, so a cached program built without them is not taken.
std::string extraBuildOptions() {
    const char* extra = std::getenv("VDBMARCH_EXTRA_BUILD_OPTIONS");
    return extra && *extra ? std::string(" ") + extra : std::string();
}

std::string buildLog(cl::Program& program, const cl::Device& device) {
    try {
        return program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device);
    } catch (const cl::Error&) {
        return "(no build log)";
    }
}

// $VDBMARCH_BUILD_LOG: a file each build from source appends its options and its log to.
void appendBuildLog(const std::string& options, cl::Program& program, const cl::Device& device) {
    const char* file = std::getenv("VDBMARCH_BUILD_LOG");
    if (!file || !*file)
        return;
    std::ofstream out(file, std::ios::app);
    out << "options: " << options << "\n" << buildLog(program, device) << "\n";
    out.close();
    if (!out)
        MC_THROW(IoError, "VDBMARCH_BUILD_LOG '", file, "': cannot append the build log");
}
}  // namespace

cl::Program& ProgramCache::get(const std::string& options, ProgramFile file) {
    const std::lock_guard<std::mutex> lock(mMutex);
    auto it = mPrograms.find({file, options});
    if (it != mPrograms.end()) {
        mLastSource = ProgramSource::Memory;
        return it->second;
    }

    const std::string source = programSource(file);
    const std::string fullOptions = options + " -cl-std=CL1.2" + extraBuildOptions();
    std::string identity, entryPath;
    if (!mCacheFolder.empty()) {
        identity = programIdentity(mContext.info(), fullOptions, source);
        entryPath = mCacheFolder + "/" + programEntryName(identity);
        if (std::optional<cl::Program> cached = loadCached(entryPath, identity, fullOptions)) {
            mLastSource = ProgramSource::Hit;
            return mPrograms.emplace(std::make_pair(file, options), std::move(*cached))
                .first->second;
        }
    }
    cl::Program program(mContext.context(), source);
    const auto start = std::chrono::steady_clock::now();
    try {
        program.build({mContext.device()}, fullOptions.c_str());
    } catch (const cl::Error& e) {
        MC_THROW(NoDeviceError, "OpenCL program build failed on '", mContext.info().name,
                 "' with options '", fullOptions, "': ", errorName(e.err()), "\nbuild log:\n",
                 buildLog(program, mContext.device()));
    }
    mBuildSeconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    appendBuildLog(fullOptions, program, mContext.device());
    if (mCacheFolder.empty()) {
        mLastSource = mDriverCaches ? ProgramSource::Driver : ProgramSource::Off;
    } else {
        store(entryPath, identity, program);
        mLastSource = ProgramSource::Miss;
    }
    return mPrograms.emplace(std::make_pair(file, options), std::move(program)).first->second;
}

}  // namespace vdbmarch::device
