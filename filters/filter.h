// The host side of the filters: a table of what each filter is (name, support) and the C++
// reference evaluation, compiled from the same *_shared.h sources as the OpenCL program.
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace vdbmarch::filters {

enum class FilterKind { Trilinear, CatmullRom };

struct FilterInfo {
    FilterKind kind;
    int deviceId;         ///< MC_FILTER_ID_* of filters/filter_ids_shared.h
    const char* name;     ///< the --filter value
    int lo;               ///< taps before the sample's cell along each axis (halo before a brick)
    int hi;               ///< taps after the cell's base voxel (halo after a brick)
    const char* summary;  ///< one line for --help
    int taps() const { return lo + hi + 1; }
};

const std::vector<FilterInfo>& allFilters();
const FilterInfo& filterInfo(FilterKind kind);
/// Throws InputError naming the accepted values.
const FilterInfo& parseFilter(const std::string& name);
/// "trilinear, catmull-rom, ..." for help texts and messages.
std::string filterNames();

/// Reconstructs from gathered taps (layout of filters/separable_shared.h), in float exactly as
/// the device does, or in double for the reference renderer.
float evalTaps(FilterKind kind, const float* taps, float fx, float fy, float fz);
double evalTaps(FilterKind kind, const double* taps, double fx, double fy, double fz);

/// Reconstructs the field at index-space position (x, y, z); fetch(i, j, k) returns the voxel
/// value at integer coordinates. Real is float or double.
template <typename Real, typename Fetch>
Real sampleAt(FilterKind kind, const Fetch& fetch, double x, double y, double z) {
    const FilterInfo& f = filterInfo(kind);
    const int n = f.taps();
    Real taps[6 * 6 * 6];
    const double bx = std::floor(x), by = std::floor(y), bz = std::floor(z);
    const int ix = static_cast<int>(bx) - f.lo, iy = static_cast<int>(by) - f.lo,
              iz = static_cast<int>(bz) - f.lo;
    for (int k = 0; k < n; ++k) {
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                taps[(k * n + j) * n + i] = static_cast<Real>(fetch(ix + i, iy + j, iz + k));
            }
        }
    }
    return evalTaps(kind, taps, static_cast<Real>(x - bx), static_cast<Real>(y - by),
                    static_cast<Real>(z - bz));
}

}  // namespace vdbmarch::filters
