/* The filter table: one row per filter a render can name, read by the host (filters/filter.h:
 * FilterKind, FilterInfo, --filter, the halo, the culling's overshoot, the C++ reference) and by
 * the OpenCL program (filters/filter_select_shared.h: the support, the separability and the
 * plane-sum weights of the components it was built with). Whatever depends on the filter a
 * render uses reads it. docs/ARCHITECTURE.md ("Add a filter") gives the recipe for a new one.
 *
 * A row is X(kind, name, part, id, lo, hi, separable, weights, eval, overshoot, listed):
 *   kind       its enumerator in filters::FilterKind
 *   name       its --filter value
 *   part       the component it sets: VALUE, the value reconstruction (id an MC_VALUE_*);
 *              GRADIENT, gradient shading over trilinear values (id an MC_GRADIENT_*); or
 *              OCCLUSION, ambient occlusion over trilinear values (id unused)
 *   lo, hi     taps before the sample's cell and after its base voxel along each axis (the
 *              brick halo); for the occlusion at the default radius 2 (R and R + 1)
 *   separable  1 where it is a tensor product of 1D weights, summed along the sampling axis
 *              first (separable_shared.h), so that the march forms each plane's sums along the
 *              axis once for the tile; a literal 0 or 1 (macro names are pasted from it)
 *   weights    a separable value filter's 1D weights, void weights(mc_real f, mc_real* w),
 *              lo + hi + 1 of them at offset f in the cell: its value on every path, in the C++
 *              reference and in the march's plane sums come from them. (The gradients' and the
 *              occlusion's own weights, named for the reader: their headers use them.)
 *   eval       a value filter that is not separable: mc_real eval(taps, n, o, f, param, axis),
 *              its value from an n^3 block of taps whose first is at block index o, param the
 *              filter's parameter (McShading.bilateralRangeK), summed along axis first; else 0
 *   overshoot  how far a value filter's result can leave its taps' range [min, max], as a
 *              fraction of max - min on each side (0 for non-negative weights). It widens the
 *              range that culls transparent bricks, so it must be an upper bound (host only).
 *   listed     1 where --filter offers it; 0 for a filter that only the tests select
 *
 * The macros a row names come from the filter's own header, included by
 * filters/all_filters_shared.h; a row's fields are expanded only where it is used, after those
 * headers. Macros only, and guarded: the host headers include it as well as the program. */
#ifndef MC_FILTER_TABLE_SHARED_H
#define MC_FILTER_TABLE_SHARED_H

/* clang-format off */
#define MC_FILTER_TABLE(X)                                                                        \
    X(Trilinear, "trilinear", VALUE, MC_VALUE_TRILINEAR, MC_TRILINEAR_LO, MC_TRILINEAR_HI, 1,      \
      mc_trilinear_weights, 0, 0.0, 1)                                                            \
    X(CatmullRom, "catmull-rom", VALUE, MC_VALUE_CATMULL_ROM, MC_CATMULL_ROM_LO,                  \
      MC_CATMULL_ROM_HI, 1, mc_catmull_rom_weights, 0, MC_CATMULL_ROM_OVERSHOOT, 1)               \
    X(BSpline, "bspline", VALUE, MC_VALUE_BSPLINE, MC_BSPLINE_LO, MC_BSPLINE_HI, 1,                \
      mc_bspline_weights, 0, 0.0, 1)                                                              \
    X(Gradient, "gradient", GRADIENT, MC_GRADIENT_CENTRAL, MC_GRADIENT_LO, MC_GRADIENT_HI, 1,      \
      mc_gradient_weights, 0, 0.0, 1)                                                             \
    X(FilteredGradient, "filtered-gradient", GRADIENT, MC_GRADIENT_FILTERED,                       \
      MC_FILTERED_GRADIENT_LO, MC_FILTERED_GRADIENT_HI, 1, mc_gradient_weights, 0, 0.0, 1)         \
    X(Bilateral, "bilateral", VALUE, MC_VALUE_BILATERAL, MC_BILATERAL_LO, MC_BILATERAL_HI, 0,      \
      0, mc_bilateral_value, 0.0, 1)                                                              \
    X(AmbientOcclusion, "ambient-occlusion", OCCLUSION, 0, 2, 3, 1, mc_ao_weights, 0, 0.0, 1)      \
    X(MitchellNetravali, "mitchell-netravali", VALUE, MC_VALUE_MITCHELL_NETRAVALI,                 \
      MC_MITCHELL_NETRAVALI_LO, MC_MITCHELL_NETRAVALI_HI, 1, mc_mitchell_netravali_weights, 0,     \
      MC_MITCHELL_NETRAVALI_OVERSHOOT, 0)
/* clang-format on */

/* For the macros that read rows: MC_IF_<P>_<part>(x) is x in a row whose part is P and nothing
 * in the others; MC_IF_SEPARABLE_<separable>(yes, no) is yes or no. */
#define MC_IF_VALUE_VALUE(x) x
#define MC_IF_VALUE_GRADIENT(x)
#define MC_IF_VALUE_OCCLUSION(x)
#define MC_IF_GRADIENT_VALUE(x)
#define MC_IF_GRADIENT_GRADIENT(x) x
#define MC_IF_GRADIENT_OCCLUSION(x)
#define MC_IF_OCCLUSION_VALUE(x)
#define MC_IF_OCCLUSION_GRADIENT(x)
#define MC_IF_OCCLUSION_OCCLUSION(x) x
#define MC_IF_SEPARABLE_1(yes, no) yes
#define MC_IF_SEPARABLE_0(yes, no) no

#endif
