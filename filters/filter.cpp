#include "filters/filter.h"

#include "base/cl_compat.h"  // before the namespaces below: it includes <cmath>
#include "io/errors.h"

#include <algorithm>

namespace vdbmarch::filters {

// The shared filter sources, compiled twice: in float (bit-compatible with the device) and in
// double (the reference renderer).
namespace f32 {
typedef float mc_real;
#include "filters/all_filters_shared.h"
}  // namespace f32
namespace f64 {
typedef double mc_real;
#include "filters/all_filters_shared.h"
}  // namespace f64

static_assert(kMaxOcclusionRadius == MC_AO_MAX_RADIUS, "keep filter.h in step");

const std::vector<FilterInfo>& allFilters() {
    static const std::vector<FilterInfo> table = {
        {FilterKind::Trilinear, "trilinear", MC_TRILINEAR_LO, MC_TRILINEAR_HI},
        {FilterKind::CatmullRom, "catmull-rom", MC_CATMULL_ROM_LO, MC_CATMULL_ROM_HI},
        {FilterKind::BSpline, "bspline", MC_BSPLINE_LO, MC_BSPLINE_HI},
        {FilterKind::Gradient, "gradient", MC_GRADIENT_LO, MC_GRADIENT_HI},
        {FilterKind::FilteredGradient, "filtered-gradient", MC_FILTERED_GRADIENT_LO,
         MC_FILTERED_GRADIENT_HI},
        {FilterKind::Bilateral, "bilateral", MC_BILATERAL_LO, MC_BILATERAL_HI},
        {FilterKind::AmbientOcclusion, "ambient-occlusion", 2, 3},
    };
    return table;
}

const FilterInfo& filterInfo(FilterKind kind) {
    for (const FilterInfo& f : allFilters()) {
        if (f.kind == kind)
            return f;
    }
    MC_CHECK(false && "filter kind missing from the table");
    return allFilters().front();
}

std::string filterNames() {
    std::string s;
    for (const FilterInfo& f : allFilters()) {
        if (!s.empty())
            s += ", ";
        s += f.name;
    }
    return s;
}

const FilterInfo& parseFilter(const std::string& name) {
    for (const FilterInfo& f : allFilters()) {
        if (name == f.name)
            return f;
    }
    MC_THROW(InputError, "--filter '", name, "' is not known (accepted: ", filterNames(), ")");
}

int valueFilterOf(FilterKind kind) {
    switch (kind) {
        case FilterKind::CatmullRom:
            return MC_VALUE_CATMULL_ROM;
        case FilterKind::BSpline:
            return MC_VALUE_BSPLINE;
        case FilterKind::Bilateral:
            return MC_VALUE_BILATERAL;
        default:
            return MC_VALUE_TRILINEAR;
    }
}

double overshootBound(int value) {
    if (value != MC_VALUE_CATMULL_ROM)
        return 0.0;
    // Per axis the negative weights sum to at most 1/8 (at f = 1/2), so sum |w| <= 1.25.
    const double l1 = 1.25 * 1.25 * 1.25;
    return 0.5 * (l1 - 1.0);
}

namespace {
// The support of the value filter c.value (MC_VALUE_*), indexed by its id.
void setValueSupport(FilterConfig& c) {
    const int lo[] = {MC_TRILINEAR_LO, MC_CATMULL_ROM_LO, MC_BSPLINE_LO, MC_BILATERAL_LO};
    const int hi[] = {MC_TRILINEAR_HI, MC_CATMULL_ROM_HI, MC_BSPLINE_HI, MC_BILATERAL_HI};
    c.lo = lo[c.value];
    c.hi = hi[c.value];
}
}  // namespace

std::string FilterConfig::programOptions() const {
    // The march kernel's layout is decided here only, so host and device cannot disagree.
    return "-D MC_VALUE_FILTER=" + std::to_string(value) +
           " -D MC_GRADIENT=" + std::to_string(gradient) +
           " -D MC_AO_RADIUS=" + std::to_string(aoRadius) +
           " -D MC_PLANE_SUMS=" + std::to_string(planeSums() ? 1 : 0);
}

FilterConfig configureFilters(FilterKind filter, Shading shading, bool ao, int aoRadius) {
    FilterConfig c;
    c.value = valueFilterOf(filter);
    const bool gradientFilter =
        filter == FilterKind::Gradient || filter == FilterKind::FilteredGradient;
    const bool shade = shading == Shading::Phong || (shading == Shading::Auto && gradientFilter);
    if (shade) {
        c.gradient =
            filter == FilterKind::FilteredGradient ? MC_GRADIENT_FILTERED : MC_GRADIENT_CENTRAL;
    }
    if (ao || filter == FilterKind::AmbientOcclusion) {
        if (aoRadius < 1 || aoRadius > MC_AO_MAX_RADIUS) {
            MC_THROW(InputError, "--ao-radius ", aoRadius, " is out of range (1 to ",
                     MC_AO_MAX_RADIUS, " voxels)");
        }
        c.aoRadius = aoRadius;
    }
    setValueSupport(c);
    if (c.gradient == MC_GRADIENT_CENTRAL) {
        c.lo = std::max(c.lo, MC_GRADIENT_LO);
        c.hi = std::max(c.hi, MC_GRADIENT_HI);
    } else if (c.gradient == MC_GRADIENT_FILTERED) {
        c.lo = std::max(c.lo, MC_FILTERED_GRADIENT_LO);
        c.hi = std::max(c.hi, MC_FILTERED_GRADIENT_HI);
    }
    if (c.aoRadius > 0) {
        c.lo = std::max(c.lo, c.aoRadius);
        c.hi = std::max(c.hi, c.aoRadius + 1);
    }
    return c;
}

void tfLookup(const TfTable& tf, double v, double* out) {
    f64::mc_tf_lookup(tf.table, tf.lo, tf.scale, tf.size, v, out);
}

void classify(const FilterConfig& c,
              const double* taps,
              const double* f,
              const TfTable& tf,
              const McShading& shading,
              const double* view,
              double* rgbs,
              int axis) {
    f64::mc_classify(taps, c.taps(), c.lo, c.value, c.gradient, c.aoRadius, f, tf.table, tf.lo,
                     tf.scale, tf.size, &shading, view, axis, rgbs);
}

void classify(const FilterConfig& c,
              const float* taps,
              const float* f,
              const TfTable& tf,
              const McShading& shading,
              const float* view,
              float* rgbs,
              int axis) {
    f32::mc_classify(taps, c.taps(), c.lo, c.value, c.gradient, c.aoRadius, f, tf.table,
                     static_cast<float>(tf.lo), static_cast<float>(tf.scale), tf.size, &shading,
                     view, axis, rgbs);
}

double valueFromTaps(const FilterConfig& c,
                     const double* taps,
                     const double* f,
                     const McShading& shading,
                     int axis) {
    return f64::mc_value_eval(taps, c.taps(), c.lo, c.value, &shading, f, axis);
}

void gradientFromTaps(
    const FilterConfig& c, const double* taps, const double* f, double* g, int axis) {
    if (c.gradient == MC_GRADIENT_NONE) {
        g[0] = g[1] = g[2] = 0.0;
        return;
    }
    f64::mc_gradient_select(taps, c.taps(), c.lo, c.gradient, f, axis, g);
}

bool isoInside(double v, double iso, double insideSign) {
    return f64::mc_iso_inside(v, iso, insideSign) != 0;
}

double isoWeight(double vPrev, double v, double iso) {
    return f64::mc_iso_weight(vPrev, v, iso);
}

void shadeSurface(const McShading& shading,
                  const double* g,
                  double insideSign,
                  const double* p,
                  const double* view,
                  const double* base,
                  double* rgb) {
    f64::mc_surface_shade(&shading, g, insideSign, p, view, base, rgb);
}

void mipColour(const TfTable& tf, double alphaScale, double v, double* rgba) {
    f64::mc_mip_colour(tf.table, tf.lo, tf.scale, tf.size, alphaScale, v, rgba);
}

namespace {
constexpr int kMaxTaps = 8 * 8 * 8;

struct Cell {
    int b[3];
    double f[3];
};
Cell cellOf(double x, double y, double z) {
    Cell c;
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
        const double fl = std::floor(p[a]);
        c.b[a] = static_cast<int>(fl);
        c.f[a] = p[a] - fl;
    }
    return c;
}
}  // namespace

double sampleValue(int value,
                   double x,
                   double y,
                   double z,
                   double (*fetch)(void*, int, int, int),
                   void* user,
                   double bilateralRangeK) {
    FilterConfig c;
    c.value = value;
    setValueSupport(c);
    const Cell cell = cellOf(x, y, z);
    double taps[kMaxTaps];
    gatherTaps<double>([&](int i, int j, int k) { return fetch(user, i, j, k); }, cell.b[0],
                       cell.b[1], cell.b[2], c.lo, c.taps(), taps);
    const int n = c.taps();
    switch (value) {
        case MC_VALUE_CATMULL_ROM:
            return f64::mc_catmull_rom_eval(taps, n, 0, cell.f[0], cell.f[1], cell.f[2], 0);
        case MC_VALUE_BSPLINE:
            return f64::mc_bspline_eval(taps, n, 0, cell.f[0], cell.f[1], cell.f[2], 0);
        case MC_VALUE_BILATERAL:
            return f64::mc_bilateral_eval(taps, n, 0, cell.f[0], cell.f[1], cell.f[2],
                                          bilateralRangeK, 0);
        default:
            return f64::mc_trilinear_eval(taps, n, 0, cell.f[0], cell.f[1], cell.f[2], 0);
    }
}

void sampleGradient(int gradient,
                    double x,
                    double y,
                    double z,
                    double (*fetch)(void*, int, int, int),
                    void* user,
                    double* g) {
    const int lo = f64::mc_gradient_lo(gradient);
    const int n = f64::mc_gradient_taps(gradient);
    const Cell cell = cellOf(x, y, z);
    double taps[kMaxTaps];
    gatherTaps<double>([&](int i, int j, int k) { return fetch(user, i, j, k); }, cell.b[0],
                       cell.b[1], cell.b[2], lo, n, taps);
    f64::mc_gradient_eval(gradient, taps, n, 0, cell.f, 0, g);
}

double sampleOcclusion(int radius,
                       double strength,
                       const TfTable& tf,
                       double x,
                       double y,
                       double z,
                       double (*fetch)(void*, int, int, int),
                       void* user) {
    const int n = 2 * radius + 2;
    const Cell cell = cellOf(x, y, z);
    double taps[kMaxTaps];
    gatherTaps<double>([&](int i, int j, int k) { return fetch(user, i, j, k); }, cell.b[0],
                       cell.b[1], cell.b[2], radius, n, taps);
    return f64::mc_ao_eval(taps, n, 0, radius, cell.f[0], cell.f[1], cell.f[2], tf.table, tf.lo,
                           tf.scale, tf.size, strength, 0);
}

}  // namespace vdbmarch::filters
