#include "io/atomic_file.h"

#include "base/errors.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace vdbmarch::io {

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
    static std::atomic<unsigned> counter{0};
    const std::string temp =
        path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    try {
        write(temp);
    } catch (...) {
        std::remove(temp.c_str());
        throw;
    }
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        const int err = errno;
        std::remove(temp.c_str());
        MC_THROW(IoError, "cannot write '", path, "': ", std::strerror(err));
    }
}

void checkCanCreate(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        MC_THROW(IoError, "cannot write '", path, "': it is a folder");
    }
    const std::string probe = path + ".probe-" + std::to_string(::getpid());
    std::FILE* f = std::fopen(probe.c_str(), "wb");
    if (!f) {
        const int err = errno;
        MC_THROW(IoError, "cannot write '", path, "': ", std::strerror(err));
    }
    std::fclose(f);
    std::remove(probe.c_str());
}

void writeTextAtomically(const std::string& path, const std::string& text) {
    writeAtomically(path, [&](const std::string& temp) {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out)
            MC_THROW(IoError, "cannot write '", path, "': ", std::strerror(errno));
        out << text;
        out.flush();
        if (!out)
            MC_THROW(IoError, "cannot write '", path, "': write failed");
    });
}

}  // namespace vdbmarch::io
