/* The support of the filter components the OpenCL program was built with (device only; the
 * host computes the same in filters/filter.cpp):
 *   MC_FILTER_LO, MC_FILTER_HI  taps before / after the sample's cell (the brick halo)
 *   MC_FILTER_N                 taps per axis gathered for a sample, lo + hi + 1
 *   MC_PLANE_SUMS, MC_MARCH_RAYS  the march kernel's layout, from the host (below) */
#if defined(MC_OPENCL)
#define MC_SUPPORT_MAX(a, b) ((a) > (b) ? (a) : (b))
#if MC_VALUE_FILTER == MC_VALUE_TRILINEAR
#define MC_VALUE_LO MC_TRILINEAR_LO
#define MC_VALUE_HI MC_TRILINEAR_HI
#elif MC_VALUE_FILTER == MC_VALUE_CATMULL_ROM
#define MC_VALUE_LO MC_CATMULL_ROM_LO
#define MC_VALUE_HI MC_CATMULL_ROM_HI
#elif MC_VALUE_FILTER == MC_VALUE_BSPLINE
#define MC_VALUE_LO MC_BSPLINE_LO
#define MC_VALUE_HI MC_BSPLINE_HI
#elif MC_VALUE_FILTER == MC_VALUE_BILATERAL
#define MC_VALUE_LO MC_BILATERAL_LO
#define MC_VALUE_HI MC_BILATERAL_HI
#else
#error "unknown MC_VALUE_FILTER"
#endif
#if MC_GRADIENT == MC_GRADIENT_NONE
#define MC_GRAD_LO 0
#define MC_GRAD_HI 0
#elif MC_GRADIENT == MC_GRADIENT_CENTRAL
#define MC_GRAD_LO MC_GRADIENT_LO
#define MC_GRAD_HI MC_GRADIENT_HI
#elif MC_GRADIENT == MC_GRADIENT_FILTERED
#define MC_GRAD_LO MC_FILTERED_GRADIENT_LO
#define MC_GRAD_HI MC_FILTERED_GRADIENT_HI
#else
#error "unknown MC_GRADIENT"
#endif
#if MC_AO_RADIUS < 0 || MC_AO_RADIUS > MC_AO_MAX_RADIUS
#error "MC_AO_RADIUS out of range"
#endif
#define MC_AO_LO (MC_AO_RADIUS)
#define MC_AO_HI (MC_AO_RADIUS > 0 ? MC_AO_RADIUS + 1 : 0)
#define MC_FILTER_LO MC_SUPPORT_MAX(MC_VALUE_LO, MC_SUPPORT_MAX(MC_GRAD_LO, MC_AO_LO))
#define MC_FILTER_HI MC_SUPPORT_MAX(MC_VALUE_HI, MC_SUPPORT_MAX(MC_GRAD_HI, MC_AO_HI))
#define MC_FILTER_N (MC_FILTER_LO + MC_FILTER_HI + 1)
/* Set by the host (FilterConfig::programOptions), which alone decides it:
 *   MC_PLANE_SUMS  1 where the value filter is separable and alone: the march path sums each
 *                  plane's taps along the sampling axis once for the tile (planeSums)
 * (The rays a march work-item marches, MC_MARCH_RAYS, depend on the device as well and come
 * from device::Raycaster::setProgram; device/kernels/raycast.cl.) */
#if !defined(MC_PLANE_SUMS)
#error "MC_PLANE_SUMS comes from FilterConfig::programOptions"
#endif
#endif
