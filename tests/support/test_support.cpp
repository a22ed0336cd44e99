#include "tests/support/test_support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace vdbmarch::test {

namespace {
struct SharedContext {
    std::unique_ptr<device::Context> context;
    std::string error;
};

const SharedContext& sharedContext() {
    static const SharedContext shared = [] {
        SharedContext s;
        const char* want = std::getenv("MC_TEST_DEVICE");
        try {
            s.context = std::make_unique<device::Context>(want ? want : "");
        } catch (const std::exception& e) {
            s.error = e.what();
            while (!s.error.empty() && s.error.back() == '\n')
                s.error.pop_back();
            if (want)
                s.error += " (MC_TEST_DEVICE='" + std::string(want) + "')";
        }
        return s;
    }();
    return shared;
}
}  // namespace

device::Context* openclContext() {
    return sharedContext().context.get();
}

const std::string& openclContextError() {
    return sharedContext().error;
}

ScopedEnv::ScopedEnv(const char* name, const char* value) : mName(name) {
    if (const char* was = std::getenv(name))
        mWas = was;
    if (value)
        ::setenv(name, value, 1);
    else
        ::unsetenv(name);
}

ScopedEnv::~ScopedEnv() {
    if (mWas)
        ::setenv(mName, mWas->c_str(), 1);
    else
        ::unsetenv(mName);
}

std::unique_ptr<device::Context> openclContextWithLocalMemory(bool onChip,
                                                              std::optional<bool> hostUnified) {
    // The variables are read by the constructor.
    const ScopedEnv local("MC_TEST_LOCAL_MEMORY", onChip ? "on-chip" : "global");
    const char* hostMemory = nullptr;  // unset: as the device reports
    if (hostUnified)
        hostMemory = *hostUnified ? "unified" : "separate";
    const ScopedEnv host("MC_TEST_HOST_MEMORY", hostMemory);
    const char* want = std::getenv("MC_TEST_DEVICE");
    return std::make_unique<device::Context>(want ? want : "");
}

device::ProgramCache* programCache() {
    // With the user's cache folder (ctest points XDG_CACHE_HOME into the build folder): each test
    // runs in a process of its own, and where the driver keeps no built programs itself (Intel's
    // runtime) the tests that build the same program share one build. PoCL keeps its own.
    static std::unique_ptr<device::ProgramCache> cache =
        openclContext() ? std::make_unique<device::ProgramCache>(*openclContext(),
                                                                 device::userProgramCacheFolder())
                        : nullptr;
    return cache.get();
}

std::vector<unsigned> seeds(std::initializer_list<unsigned> fixed) {
    static const unsigned drawn = [] {
        const char* given = std::getenv("MC_TEST_SEED");
        if (given && *given) {
            char* end = nullptr;
            const unsigned long v = std::strtoul(given, &end, 10);
            if (*end != '\0' || v > 0xffffffffUL)
                throw std::runtime_error("MC_TEST_SEED='" + std::string(given) +
                                         "' is not an unsigned 32-bit number");
            return static_cast<unsigned>(v);
        }
        return static_cast<unsigned>(std::random_device{}());
    }();
    std::vector<unsigned> out(fixed);
    out.push_back(drawn);
    std::cout << "seeds:";
    for (unsigned s : fixed)
        std::cout << " " << s;
    std::cout << " (fixed), " << drawn
              << (std::getenv("MC_TEST_SEED") && *std::getenv("MC_TEST_SEED")
                      ? " (from MC_TEST_SEED)"
                      : " (random; MC_TEST_SEED=" + std::to_string(drawn) + " repeats it)")
              << std::endl;
    return out;
}

ImageDiff compareImages(const io::Image& a, const io::Image& b) {
    ImageDiff d;
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.rgba.size() != b.rgba.size()) {
        d.maxAbs = INFINITY;
        return d;
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        if (!std::isfinite(a.rgba[i]) || !std::isfinite(b.rgba[i]))
            d.nonFinite = true;
        const double e = std::abs(static_cast<double>(a.rgba[i]) - b.rgba[i]);
        sum += e;
        if (e > d.maxAbs || std::isnan(e)) {
            d.maxAbs = std::isnan(e) ? INFINITY : e;
            const std::size_t px = i / 4;
            d.worstX = static_cast<int>(px % a.width);
            d.worstY = static_cast<int>(px / a.width);
            d.worstChannel = static_cast<int>(i % 4);
        }
    }
    d.meanAbs = a.rgba.empty() ? 0.0 : sum / a.rgba.size();
    return d;
}

std::size_t depthBitsDiffering(const io::Image& a, const io::Image& b, std::size_t* first) {
    EXPECT_EQ(a.depth.size(), b.depth.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < std::min(a.depth.size(), b.depth.size()); ++i) {
        std::uint32_t x = 0;
        std::uint32_t y = 0;
        static_assert(sizeof x == sizeof(float), "a float is 32 bits");
        std::memcpy(&x, &a.depth[i], sizeof x);
        std::memcpy(&y, &b.depth[i], sizeof y);
        if (x != y && differing++ == 0 && first)
            *first = i;
    }
    return differing;
}

std::string describe(const ImageDiff& d) {
    std::ostringstream s;
    s << "max |diff| " << d.maxAbs << " at pixel (" << d.worstX << ", " << d.worstY << ") channel "
      << d.worstChannel << ", mean |diff| " << d.meanAbs
      << (d.nonFinite ? ", NON-FINITE values" : "");
    return s.str();
}

TempDir::TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "vdbmarch-test-XXXXXX").string();
    char* made = ::mkdtemp(pattern.data());
    if (!made)
        throw std::runtime_error("cannot create a temporary folder");
    mPath = made;
}

TempDir::~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(mPath, ec);
}

std::string realDataDir() {
    const char* dir = std::getenv("MC_REAL_DATA_DIR");
    return dir && *dir ? std::string(dir) : std::string(MC_SOURCE_DIR) + "/../shared/data/real";
}

std::string realDataPath(const std::string& name) {
    return realDataDir() + "/" + name;
}

std::string realDataFile(const std::string& name) {
    std::string path = realDataPath(name);
    if (std::filesystem::exists(path))
        return path;
    ADD_FAILURE() << "shared real data missing: " << path
                  << " (the tests need the shared data set: ../shared/data/real/ next to the "
                     "repository root, or $MC_REAL_DATA_DIR)";
    return std::string();
}

CommandResult runShell(const std::string& command) {
    CommandResult r;
    // In a group, so that a redirection the command makes of its own (say 2>/dev/null) is
    // applied after this one and wins.
    FILE* pipe = ::popen(("{ " + command + "\n} 2>&1").c_str(), "r");
    if (!pipe)
        return r;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0)
        r.output.append(buf.data(), n);
    const int status = ::pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
}

CommandResult runVdbmarch(const std::string& args, const std::string& env) {
    return runShell(env + " \"" + MC_VDBMARCH_EXE + "\" " + args);
}

std::string deviceFailure(const CommandResult& r) {
    if (r.exitCode != 3)
        return std::string();
    const auto has = [&](const char* text) { return r.output.find(text) != std::string::npos; };
    // The messages of device/program.cpp (the build failed, or the program's source could not
    // be put together: "OpenCL program ...", "MC_KERNEL_DIR ...") and of device/context.cpp (no
    // device, none matching --device, or one that cannot be used).
    if (has("OpenCL program") || has("MC_KERNEL_DIR"))
        return "kernel build failed (exit 3): " + r.output;
    if (has("no OpenCL device") || has("cannot use OpenCL device"))
        return "no OpenCL device (exit 3): " + r.output;
    return "exit 3 (no device or a failed kernel build) with neither message: " + r.output;
}

}  // namespace vdbmarch::test
