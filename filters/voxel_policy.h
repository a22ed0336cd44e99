// What a voxel value means before any filter sees it: the one place that maps values a filter
// cannot work with (NaN, infinities, values so large that filter sums overflow, denormals) to
// values it can. Brick extraction (brick/) and the C++ reference's sampler (render/) both call
// sanitizeVoxel, so the device and the reference reconstruct from the same numbers.
//
// Policy (docs/STABILITY.md):
//   NaN               -> the grid's background (0 when the background itself is not finite)
//   +Inf, v > limit   -> +kVoxelLimit   (classifies like the top of the transfer function)
//   -Inf, v < -limit  -> -kVoxelLimit
//   |v| < FLT_MIN     -> 0 (denormals flushed: devices differ in whether they keep them)
//   otherwise         -> v
// kVoxelLimit is small enough that no filter's weighted sum, difference or gradient (sum of the
// absolute weights at most ~2.2 for Catmull-Rom) overflows a float, and that a transfer
// function range spanning [-limit, limit] keeps a normal (non-denormal) float scale.
#pragma once

#include <cmath>
#include <limits>

namespace vdbmarch::filters {

constexpr float kVoxelLimit = 1e37f;

/// The value NaN voxels take for a grid with this background.
inline float nanReplacement(float background) {
    return std::isfinite(background) && std::abs(background) <= kVoxelLimit &&
                   !(background != 0.0f && std::abs(background) < std::numeric_limits<float>::min())
               ? background
               : 0.0f;
}

/// Whether a value is changed by sanitizeVoxel (NaN, infinite, beyond the limit, denormal).
inline bool needsSanitizing(float v) {
    const float a = std::abs(v);
    return !(a <= kVoxelLimit) || (a != 0.0f && a < std::numeric_limits<float>::min());
}

/// The policy above; `nan` is nanReplacement(background).
inline float sanitizeVoxel(float v, float nan) {
    if (std::isnan(v))
        return nan;
    const float a = std::abs(v);
    if (a > kVoxelLimit)
        return v > 0.0f ? kVoxelLimit : -kVoxelLimit;
    if (a < std::numeric_limits<float>::min())
        return 0.0f;
    return v;
}

}  // namespace vdbmarch::filters
