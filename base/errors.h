// Error types of the whole project. base/ is the bottom of the include graph, so every folder
// can include this. Library code throws these and never terminates the process; the CLI maps
// them to the documented exit codes (see cli/exit_codes.h).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace vdbmarch {

/// Bad input from the user: a file that is missing, not a VDB, corrupt, a wrong grid name or
/// type, an option value out of range. Exit code 2.
class InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A run-time failure that is not the input's fault: a write that failed, a read error.
/// Exit code 1.
class IoError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// No usable OpenCL platform or device, or a kernel build failure. Exit code 3.
class NoDeviceError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// An OpenCL call failed at run time (out of resources, launch failure). Exit code 1.
class DeviceError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

namespace detail {
template <typename... Args>
std::string concat(const Args&... args) {
    std::ostringstream s;
    (s << ... << args);
    return s.str();
}
}  // namespace detail

}  // namespace vdbmarch

/// Throws `Type` with a message built from stream-able parts: MC_THROW(InputError, "bad ", x).
#define MC_THROW(Type, ...) throw ::vdbmarch::Type(::vdbmarch::detail::concat(__VA_ARGS__))

/// Always-on check of an internal invariant (never for bad input): prints and aborts.
#define MC_CHECK(cond)                                                  \
    do {                                                                \
        if (!(cond))                                                    \
            ::vdbmarch::detail::checkFailed(#cond, __FILE__, __LINE__); \
    } while (0)

namespace vdbmarch::detail {
[[noreturn]] void checkFailed(const char* what, const char* file, int line);
}
