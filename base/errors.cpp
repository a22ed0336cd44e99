#include "base/errors.h"

#include <cstdio>
#include <cstdlib>

namespace vdbmarch::detail {

void checkFailed(const char* what, const char* file, int line) {
    std::fprintf(stderr, "vdbmarch: internal check failed: %s at %s:%d\n", what, file, line);
    std::fflush(stderr);
    std::abort();
}

}  // namespace vdbmarch::detail
