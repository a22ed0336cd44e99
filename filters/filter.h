// The host side of the filters: what each filter is (its row of filters/filter_table_shared.h:
// name, component, support, separability, overshoot), how a render combines them (FilterConfig:
// value reconstruction, gradient for shading, ambient occlusion), and the C++ reference
// evaluation, compiled from the same *_shared.h sources as the OpenCL program.
#pragma once

#include "filters/filter_ids_shared.h"
#include "filters/filter_table_shared.h"
#include "filters/shading_params_shared.h"

#include <cmath>
#include <string>
#include <vector>

namespace vdbmarch::filters {

/// Every filter of the table, in its order: the paper's seven, as the user names them with
/// --filter, then those only the tests select.
enum class FilterKind {
#define MC_ROW_KIND(kind, ...) kind,
    MC_FILTER_TABLE(MC_ROW_KIND)
#undef MC_ROW_KIND
};

/// The component a filter sets (the table's `part`).
enum class FilterPart { Value, Gradient, Occlusion };

/// A row of the table (filters/filter_table_shared.h says what each field means).
struct FilterInfo {
    FilterKind kind;
    const char* name;  ///< the --filter value
    FilterPart part;
    int id;  ///< MC_VALUE_* or MC_GRADIENT_* of the component (0 for occlusion)
    int lo;  ///< taps before the sample's cell along each axis
    int hi;  ///< taps after the cell's base voxel
    bool separable;
    double overshoot;  ///< value filters: bound of the result outside its taps' range
    bool listed;       ///< offered by --filter (false: a filter only tests select)
    int taps() const { return lo + hi + 1; }
};

/// The filters --filter offers, in the table's order.
const std::vector<FilterInfo>& allFilters();
/// Every row of the table, the filters only tests select included.
const std::vector<FilterInfo>& filterTable();
const FilterInfo& filterInfo(FilterKind kind);
/// The row of value filter `value` (MC_VALUE_*); throws InputError for an id with no row.
const FilterInfo& valueFilterInfo(int value);
/// Throws InputError naming the accepted values (the listed filters).
const FilterInfo& parseFilter(const std::string& name);
/// "trilinear, catmull-rom, ..." for help texts and messages.
std::string filterNames();

enum class Shading { Auto, None, Phong };

/// Largest ambient-occlusion radius (MC_AO_MAX_RADIUS of filters/ambient_occlusion_shared.h).
constexpr int kMaxOcclusionRadius = 3;

/// What a render computes per sample, and the support that sizes its halo.
struct FilterConfig {
    int value = MC_VALUE_TRILINEAR;   ///< MC_VALUE_*
    int gradient = MC_GRADIENT_NONE;  ///< MC_GRADIENT_*
    int aoRadius = 0;                 ///< 0: no ambient occlusion
    int lo = 0, hi = 1;               ///< union of the components' supports
    int taps() const { return lo + hi + 1; }
    /// Whether the value filter is separable and the only component (no gradient, no
    /// occlusion): then the march needs nothing but the value's plane sums, and the program is
    /// built in one copy per sampling axis (MC_PLANE_SUMS of filters/filter_select_shared.h).
    bool planeSums() const {
        return gradient == MC_GRADIENT_NONE && aoRadius == 0 && valueFilterInfo(value).separable;
    }
    /// Slices of local memory a march group holds: the ring of taps() slices; one of plane
    /// sums of a separable value; with ambient occlusion, a second ring (the voxels'
    /// extinctions) and one of the occlusion's plane sums; with a gradient, two of its plane
    /// sums; with the bilateral value (the value filter that is not separable), a ring of
    /// bilaterally filtered slices (device/kernels/raycast.cl).
    int marchSlices() const {
        const bool bilateral = !valueFilterInfo(value).separable;
        return taps() + (bilateral ? taps() : 1) + (aoRadius > 0 ? taps() + 1 : 0) +
               (gradient != MC_GRADIENT_NONE ? 2 : 0);
    }
    /// -D options of the OpenCL program.
    std::string programOptions() const;
    /// The most registers a work-item of this program may take on a GPU whose compiler takes
    /// a cap (NVIDIA's -cl-nv-maxrregcount, device::programBuildOptions); 0: the compiler's
    /// choice. Only trilinear alone (with plane sums) has one: uncapped, ptxas gives its march
    /// more registers than it needs, which lowers the warps an SM holds, and under the cap no
    /// kernel of the program spills (clang and ptxas; scripts/gpu_resources.sh applies the
    /// same cap). The four-tap filters spill under a cap of 96 and a cap between raises their
    /// direct and lockstep kernels to it; the programs with a gradient, occlusion or the
    /// bilateral value spill under any cap that would help (docs/BENCHMARKS.md, "GPU
    /// resources").
    int gpuRegisterCap() const;
};

/// The components of a render: the filter's own (a gradient filter shades with its gradient,
/// ambient-occlusion adds the occlusion term over trilinear values), plus central-difference
/// gradients when shading is asked for with a non-gradient filter, plus occlusion with --ao.
/// Shading::Auto shades exactly when the filter is a gradient filter. Throws InputError for an
/// occlusion radius outside 1..3.
FilterConfig configureFilters(FilterKind filter, Shading shading, bool ao, int aoRadius);

/// Gathers the n^3 taps around the cell base (bx, by, bz): taps[(z*n + y)*n + x] =
/// fetch(bx - lo + x, by - lo + y, bz - lo + z).
template <typename Real, typename Fetch>
void gatherTaps(const Fetch& fetch, int bx, int by, int bz, int lo, int n, Real* taps) {
    for (int k = 0; k < n; ++k) {
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                taps[(k * n + j) * n + i] =
                    static_cast<Real>(fetch(bx - lo + i, by - lo + j, bz - lo + k));
            }
        }
    }
}

/// The transfer function table as the shared classification reads it.
struct TfTable {
    const float* table = nullptr;  ///< 4 floats an entry: r, g, b, sigma
    double lo = 0.0, scale = 1.0;
    int size = 0;
};

/// mc_tf_lookup of filters/transfer_shared.h, in double: r, g, b, sigma of value v.
void tfLookup(const TfTable& tf, double v, double* out);

/// mc_classify of filters/classify_shared.h: taps of config.taps()^3, f the offset in the cell;
/// axis the ray's sampling axis, which orders the separable sums (0 where there is no ray).
void classify(const FilterConfig& config,
              const double* taps,
              const double* f,
              const TfTable& tf,
              const McShading& shading,
              const double* view,
              double* rgbs,
              int axis = 0);
void classify(const FilterConfig& config,
              const float* taps,
              const float* f,
              const TfTable& tf,
              const McShading& shading,
              const float* view,
              float* rgbs,
              int axis = 0);

/// mc_value_eval of filters/classify_shared.h in double: the value filter of `config` alone.
double valueFromTaps(const FilterConfig& config,
                     const double* taps,
                     const double* f,
                     const McShading& shading,
                     int axis = 0);
/// mc_gradient_select in double: the index-space gradient of `config`'s gradient filter
/// (zero without one), summed along `axis` first.
void gradientFromTaps(
    const FilterConfig& config, const double* taps, const double* f, double* g, int axis = 0);

/// filters/surface_shared.h in double: inside test, crossing weight, surface shading, MIP
/// colour.
bool isoInside(double v, double iso, double insideSign);
double isoWeight(double vPrev, double v, double iso);
void shadeSurface(const McShading& shading,
                  const double* g,
                  double insideSign,
                  const double* p,
                  const double* view,
                  const double* base,
                  double* rgb);
void mipColour(const TfTable& tf, double alphaScale, double v, double* rgba);

/// Value reconstruction alone at index-space position (x, y, z) with value filter `value`
/// (MC_VALUE_*); fetch(i, j, k) returns voxels. For tests and the reference.
double sampleValue(int value,
                   double x,
                   double y,
                   double z,
                   double (*fetch)(void*, int, int, int),
                   void* user,
                   double bilateralRangeK = 0);
/// Index-space gradient alone (MC_GRADIENT_CENTRAL or MC_GRADIENT_FILTERED).
void sampleGradient(int gradient,
                    double x,
                    double y,
                    double z,
                    double (*fetch)(void*, int, int, int),
                    void* user,
                    double* g);
/// Ambient occlusion factor alone, radius R, with a transfer function.
double sampleOcclusion(int radius,
                       double strength,
                       const TfTable& tf,
                       double x,
                       double y,
                       double z,
                       double (*fetch)(void*, int, int, int),
                       void* user);

/// Convenience for lambdas and functions: fetch(i, j, k) returns a voxel value.
template <typename Fetch>
double sampleValueWith(
    int value, const Fetch& fetch, double x, double y, double z, double bilateralRangeK = 0) {
    auto call = [&](int i, int j, int k) { return static_cast<double>(fetch(i, j, k)); };
    auto thunk = [](void* u, int i, int j, int k) {
        return (*static_cast<decltype(call)*>(u))(i, j, k);
    };
    return sampleValue(value, x, y, z, thunk, &call, bilateralRangeK);
}
template <typename Fetch>
void sampleGradientWith(int gradient, const Fetch& fetch, double x, double y, double z, double* g) {
    auto call = [&](int i, int j, int k) { return static_cast<double>(fetch(i, j, k)); };
    auto thunk = [](void* u, int i, int j, int k) {
        return (*static_cast<decltype(call)*>(u))(i, j, k);
    };
    sampleGradient(gradient, x, y, z, thunk, &call, g);
}

/// How far a value filter's result can leave its taps' range [min, max], as a fraction of
/// max - min on each side: its row's overshoot (0 for the convex filters; (L - 1) / 2 with L
/// the largest sum of |weights| for the others, 1.25^3 for Catmull-Rom).
double overshootBound(int value);

/// The value filter (MC_VALUE_*) of a user-facing filter.
int valueFilterOf(FilterKind kind);

}  // namespace vdbmarch::filters
