/* Maps the generic filter interface the kernels use onto the filter selected by MC_FILTER_ID
 * (device only; the host dispatches at run time in filters/filter.cpp):
 *   MC_FILTER_LO, MC_FILTER_HI  support before / after the sample's cell (sizes the halo)
 *   MC_FILTER_N                 taps per axis, lo + hi + 1
 *   mc_filter_eval(taps, fx, fy, fz) -> reconstructed value */
#if defined(MC_OPENCL)
#if MC_FILTER_ID == MC_FILTER_ID_TRILINEAR
#define MC_FILTER_LO MC_TRILINEAR_LO
#define MC_FILTER_HI MC_TRILINEAR_HI
#define mc_filter_eval mc_trilinear_eval
#elif MC_FILTER_ID == MC_FILTER_ID_CATMULL_ROM
#define MC_FILTER_LO MC_CATMULL_ROM_LO
#define MC_FILTER_HI MC_CATMULL_ROM_HI
#define mc_filter_eval mc_catmull_rom_eval
#else
#error "unknown MC_FILTER_ID"
#endif
#define MC_FILTER_N (MC_FILTER_LO + MC_FILTER_HI + 1)
#endif
