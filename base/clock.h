// The clock of every timing the statistics report: steady, so that a timing never jumps with
// the wall clock.
#pragma once

#include <chrono>

namespace vdbmarch {

using Clock = std::chrono::steady_clock;

/// Seconds from `start` to now.
inline double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace vdbmarch
