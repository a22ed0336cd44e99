#include "filters/filter.h"

#include "device/cl_compat.h"  // before the namespaces below: it includes <cmath>
#include "io/errors.h"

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

const std::vector<FilterInfo>& allFilters() {
    static const std::vector<FilterInfo> table = {
        {FilterKind::Trilinear, MC_FILTER_ID_TRILINEAR, "trilinear", MC_TRILINEAR_LO,
         MC_TRILINEAR_HI, "linear interpolation of the cell's 8 corners"},
        {FilterKind::CatmullRom, MC_FILTER_ID_CATMULL_ROM, "catmull-rom", MC_CATMULL_ROM_LO,
         MC_CATMULL_ROM_HI, "tricubic interpolating spline (C1, 4^3 taps)"},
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
    MC_THROW(InputError, "unknown filter '", name, "' (accepted: ", filterNames(), ")");
}

namespace {
template <typename Real, typename Trilinear, typename CatmullRom>
Real dispatch(
    FilterKind kind, const Real* taps, Real fx, Real fy, Real fz, Trilinear tri, CatmullRom cr) {
    switch (kind) {
        case FilterKind::Trilinear:
            return tri(taps, fx, fy, fz);
        case FilterKind::CatmullRom:
            return cr(taps, fx, fy, fz);
    }
    MC_CHECK(false && "unhandled filter kind");
    return Real(0);
}
}  // namespace

float evalTaps(FilterKind kind, const float* taps, float fx, float fy, float fz) {
    return dispatch<float>(kind, taps, fx, fy, fz, f32::mc_trilinear_eval,
                           f32::mc_catmull_rom_eval);
}

double evalTaps(FilterKind kind, const double* taps, double fx, double fy, double fz) {
    return dispatch<double>(kind, taps, fx, fy, fz, f64::mc_trilinear_eval,
                            f64::mc_catmull_rom_eval);
}

}  // namespace vdbmarch::filters
