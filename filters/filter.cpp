#include "filters/filter.h"

#include "base/cl_compat.h"  // before the namespaces below: it includes <cmath>
#include "base/errors.h"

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

namespace {
#define MC_PART_VALUE FilterPart::Value
#define MC_PART_GRADIENT FilterPart::Gradient
#define MC_PART_OCCLUSION FilterPart::Occlusion
// clang-format off
#define MC_ROW_INFO(kind, name, part, id, lo, hi, sep, weights, eval, overshoot, listed) \
    FilterInfo{FilterKind::kind, name, MC_PART_##part, id, lo, hi, sep != 0, overshoot,  \
               listed != 0},
// clang-format on
const std::vector<FilterInfo>& table() {
    static const std::vector<FilterInfo> rows = {MC_FILTER_TABLE(MC_ROW_INFO)};
    return rows;
}
#undef MC_ROW_INFO

// The table's ids of each component, and their supports, checked when it compiles.
#define MC_ROW_ITEM(x) x,
#define MC_ROW_VALUE_ID(kind, name, part, id, ...) MC_IF_VALUE_##part(MC_ROW_ITEM(id))
#define MC_ROW_GRADIENT_ID(kind, name, part, id, ...) MC_IF_GRADIENT_##part(MC_ROW_ITEM(id))
#define MC_ROW_TAPS(kind, name, part, id, lo, hi, ...) MC_ROW_ITEM((lo) + (hi) + 1)
constexpr int kValueIds[] = {MC_FILTER_TABLE(MC_ROW_VALUE_ID)};
constexpr int kGradientIds[] = {MC_FILTER_TABLE(MC_ROW_GRADIENT_ID)};
constexpr int kRowTaps[] = {MC_FILTER_TABLE(MC_ROW_TAPS)};
#undef MC_ROW_ITEM
#undef MC_ROW_VALUE_ID
#undef MC_ROW_GRADIENT_ID
#undef MC_ROW_TAPS

template <std::size_t N>
constexpr bool distinct(const int (&ids)[N]) {
    for (std::size_t i = 0; i < N; ++i) {
        for (std::size_t j = i + 1; j < N; ++j) {
            if (ids[i] == ids[j])
                return false;
        }
    }
    return true;
}
template <std::size_t N>
constexpr bool atMost(const int (&taps)[N], int most) {
    for (std::size_t i = 0; i < N; ++i) {
        if (taps[i] > most)
            return false;
    }
    return true;
}
static_assert(distinct(kValueIds),
              "two value filters of filters/filter_table_shared.h share an id");
static_assert(distinct(kGradientIds), "two gradients of filters/filter_table_shared.h share an id");
static_assert(atMost(kRowTaps, MC_SEPARABLE_MAX_TAPS),
              "a filter of filters/filter_table_shared.h has more taps than a separable sum takes");

const FilterInfo& gradientInfo(int gradient) {
    for (const FilterInfo& f : table()) {
        if (f.part == FilterPart::Gradient && f.id == gradient)
            return f;
    }
    MC_THROW(InputError, "gradient ", gradient, " is not in the filter table");
}
}  // namespace

const std::vector<FilterInfo>& filterTable() {
    return table();
}

const std::vector<FilterInfo>& allFilters() {
    static const std::vector<FilterInfo> listed = [] {
        std::vector<FilterInfo> l;
        for (const FilterInfo& f : table()) {
            if (f.listed)
                l.push_back(f);
        }
        return l;
    }();
    return listed;
}

const FilterInfo& filterInfo(FilterKind kind) {
    for (const FilterInfo& f : table()) {
        if (f.kind == kind)
            return f;
    }
    MC_CHECK(false && "filter kind missing from the table");
    return table().front();
}

const FilterInfo& valueFilterInfo(int value) {
    for (const FilterInfo& f : table()) {
        if (f.part == FilterPart::Value && f.id == value)
            return f;
    }
    MC_THROW(InputError, "value filter ", value, " is not in the filter table");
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
    const FilterInfo& f = filterInfo(kind);
    return f.part == FilterPart::Value ? f.id : MC_VALUE_TRILINEAR;
}

double overshootBound(int value) {
    return valueFilterInfo(value).overshoot;
}

std::string FilterConfig::programOptions() const {
    // The march kernel's layout is decided here only, so host and device cannot disagree.
    return "-D MC_VALUE_FILTER=" + std::to_string(value) +
           " -D MC_GRADIENT=" + std::to_string(gradient) +
           " -D MC_AO_RADIUS=" + std::to_string(aoRadius) +
           " -D MC_PLANE_SUMS=" + std::to_string(planeSums() ? 1 : 0);
}

int FilterConfig::gpuRegisterCap() const {
    return planeSums() && value == MC_VALUE_TRILINEAR ? 96 : 0;
}

FilterConfig configureFilters(FilterKind filter, Shading shading, bool ao, int aoRadius) {
    const FilterInfo& info = filterInfo(filter);
    FilterConfig c;
    c.value = valueFilterOf(filter);
    const bool gradientFilter = info.part == FilterPart::Gradient;
    const bool shade = shading == Shading::Phong || (shading == Shading::Auto && gradientFilter);
    if (shade)
        c.gradient = gradientFilter ? info.id : MC_GRADIENT_CENTRAL;
    if (ao || info.part == FilterPart::Occlusion) {
        if (aoRadius < 1 || aoRadius > MC_AO_MAX_RADIUS) {
            MC_THROW(InputError, "--ao-radius ", aoRadius, " is out of range (1 to ",
                     MC_AO_MAX_RADIUS, " voxels)");
        }
        c.aoRadius = aoRadius;
    }
    const FilterInfo& value = valueFilterInfo(c.value);
    c.lo = value.lo;
    c.hi = value.hi;
    if (c.gradient != MC_GRADIENT_NONE) {
        const FilterInfo& g = gradientInfo(c.gradient);
        c.lo = std::max(c.lo, g.lo);
        c.hi = std::max(c.hi, g.hi);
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
    const FilterInfo& filter = valueFilterInfo(value);
    const Cell cell = cellOf(x, y, z);
    double taps[kMaxTaps];
    gatherTaps<double>([&](int i, int j, int k) { return fetch(user, i, j, k); }, cell.b[0],
                       cell.b[1], cell.b[2], filter.lo, filter.taps(), taps);
    return f64::mc_value_eval_with(taps, filter.taps(), filter.lo, value, bilateralRangeK, cell.f,
                                   0);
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
    f64::mc_gradient_eval(gradient, taps, n, 0, cell.f, 0, 0, g);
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
                           tf.scale, tf.size, strength, 0, 0);
}

}  // namespace vdbmarch::filters
