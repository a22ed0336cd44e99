/* The components the OpenCL program was built with, read from their rows of
 * filters/filter_table_shared.h (device only; the host reads the same rows in
 * filters/filter.cpp):
 *   MC_VALUE_LO, MC_VALUE_HI     support of the value filter MC_VALUE_FILTER
 *   MC_VALUE_SEPARABLE           whether it is separable (the march forms its plane sums)
 *   mc_plane_weights(f, w)       its 1D weights (separable filters)
 *   MC_GRAD_LO, MC_GRAD_HI       support of the gradient MC_GRADIENT (0 without one)
 *   MC_FILTER_LO, MC_FILTER_HI   taps before / after the sample's cell (the brick halo)
 *   MC_FILTER_N                  taps per axis gathered for a sample, lo + hi + 1
 * Each is an integer constant expression that #if can evaluate: the sum over the rows of the
 * matching row's field (the rows' other fields are not expanded).
 *   MC_PLANE_SUMS, MC_MARCH_RAYS  the march kernel's layout, from the host (below) */
#if defined(MC_OPENCL)
#define MC_SUPPORT_MAX(a, b) ((a) > (b) ? (a) : (b))

#define MC_ROW_VALUE_COUNT(kind, name, part, id, ...) MC_IF_VALUE_##part(+(MC_VALUE_FILTER == (id)))
#define MC_ROW_VALUE_LO(kind, name, part, id, lo, ...) \
    MC_IF_VALUE_##part(+(MC_VALUE_FILTER == (id) ? (lo) : 0))
#define MC_ROW_VALUE_HI(kind, name, part, id, lo, hi, ...) \
    MC_IF_VALUE_##part(+(MC_VALUE_FILTER == (id) ? (hi) : 0))
#define MC_ROW_VALUE_SEPARABLE(kind, name, part, id, lo, hi, sep, ...) \
    MC_IF_VALUE_##part(+(MC_VALUE_FILTER == (id) ? (sep) : 0))
#define MC_ROW_GRAD_COUNT(kind, name, part, id, ...) MC_IF_GRADIENT_##part(+(MC_GRADIENT == (id)))
#define MC_ROW_GRAD_LO(kind, name, part, id, lo, ...) \
    MC_IF_GRADIENT_##part(+(MC_GRADIENT == (id) ? (lo) : 0))
#define MC_ROW_GRAD_HI(kind, name, part, id, lo, hi, ...) \
    MC_IF_GRADIENT_##part(+(MC_GRADIENT == (id) ? (hi) : 0))

#if (0 MC_FILTER_TABLE(MC_ROW_VALUE_COUNT)) != 1
#error "MC_VALUE_FILTER is not the id of a value filter of filters/filter_table_shared.h"
#endif
#define MC_VALUE_LO (0 MC_FILTER_TABLE(MC_ROW_VALUE_LO))
#define MC_VALUE_HI (0 MC_FILTER_TABLE(MC_ROW_VALUE_HI))
#define MC_VALUE_SEPARABLE (0 MC_FILTER_TABLE(MC_ROW_VALUE_SEPARABLE))

#if MC_GRADIENT != MC_GRADIENT_NONE && (0 MC_FILTER_TABLE(MC_ROW_GRAD_COUNT)) != 1
#error "MC_GRADIENT is not the id of a gradient of filters/filter_table_shared.h"
#endif
#define MC_GRAD_LO (0 MC_FILTER_TABLE(MC_ROW_GRAD_LO))
#define MC_GRAD_HI (0 MC_FILTER_TABLE(MC_ROW_GRAD_HI))

#if MC_AO_RADIUS < 0 || MC_AO_RADIUS > MC_AO_MAX_RADIUS
#error "MC_AO_RADIUS out of range"
#endif
#define MC_AO_LO (MC_AO_RADIUS)
#define MC_AO_HI (MC_AO_RADIUS > 0 ? MC_AO_RADIUS + 1 : 0)
#define MC_FILTER_LO MC_SUPPORT_MAX(MC_VALUE_LO, MC_SUPPORT_MAX(MC_GRAD_LO, MC_AO_LO))
#define MC_FILTER_HI MC_SUPPORT_MAX(MC_VALUE_HI, MC_SUPPORT_MAX(MC_GRAD_HI, MC_AO_HI))
#define MC_FILTER_N (MC_FILTER_LO + MC_FILTER_HI + 1)

/* The 1D weights of the separable value filter: the call of its row's weights (the other rows'
 * calls fold away, the filter being a constant). */
#define MC_ROW_PLANE_WEIGHTS(kind, name, part, id, lo, hi, sep, weights, ...) \
    MC_IF_VALUE_##part(MC_IF_SEPARABLE_##sep(if (MC_VALUE_FILTER == (id)) weights(f, w);, ))
MC_FN void mc_plane_weights(mc_real f, mc_real* w) {
    MC_FILTER_TABLE(MC_ROW_PLANE_WEIGHTS)
}

/* Set by the host (FilterConfig::programOptions), which alone decides it:
 *   MC_PLANE_SUMS  1 where the value filter is separable and alone: the march path sums each
 *                  plane's taps along the sampling axis once for the tile (planeSums)
 * (The rays a march work-item marches, MC_MARCH_RAYS, depend on the device as well and come
 * from device::Raycaster::setProgram; device/kernels/raycast.cl.) */
#if !defined(MC_PLANE_SUMS)
#error "MC_PLANE_SUMS comes from FilterConfig::programOptions"
#endif
#if MC_TAPS_SUM_ORDERED != (!MC_PLANE_SUMS && MC_VALUE_SEPARABLE)
#error "MC_TAPS_SUM_ORDERED (filters/all_filters_shared.h) disagrees with the filter table"
#endif
#endif
