#include "device/program.h"

#include "io/errors.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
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

cl::Program& ProgramCache::get(const std::string& options, ProgramFile file) {
    auto it = mPrograms.find({file, options});
    if (it != mPrograms.end())
        return it->second;

    const std::string source = programSource(file);
    const std::string fullOptions = options + " -cl-std=CL1.2";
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
    return mPrograms.emplace(std::make_pair(file, options), std::move(program)).first->second;
}

}  // namespace vdbmarch::device
