/* Every filter's shared source, in dependency order. The OpenCL program includes this header
 * (its includes expanded from the embedded files, device/program.cpp); C++ includes it once per
 * mc_real inside a namespace (filters/filter.cpp). No include guard, on purpose: the filter
 * headers below have none either, since C++ compiles them twice. The order matters, so the
 * formatter must not sort these includes. Each filter of filters/filter_table_shared.h has its
 * header here, before classify_shared.h and filter_select_shared.h, which call its functions
 * through its row. */
// clang-format off
#include "base/cl_compat.h"
#include "filters/filter_ids_shared.h"
// clang-format on
/* The layout of a sample's gathered taps (filters/separable_shared.h): in the sums' order in
 * the device's programs whose sampling axis is known only at run time (no plane sums) and whose
 * value filter is separable (all but bilateral, which reads the block by position), as
 * device/kernels/ray.cl gathers them there; x fastest elsewhere and in C++. Defined before the
 * filters' functions, which read it; filter_select_shared.h checks it against the table. */
#ifndef MC_TAPS_SUM_ORDERED
#if defined(MC_OPENCL) && defined(MC_VALUE_FILTER)
#define MC_TAPS_SUM_ORDERED (!MC_PLANE_SUMS && MC_VALUE_FILTER != MC_VALUE_BILATERAL)
#else
#define MC_TAPS_SUM_ORDERED 0
#endif
#endif
// clang-format off
#include "filters/filter_table_shared.h"
#include "filters/shading_params_shared.h"
#include "filters/separable_shared.h"
#include "filters/trilinear_shared.h"
#include "filters/catmull_rom_shared.h"
#include "filters/bspline_shared.h"
#include "filters/mitchell_netravali_shared.h"
#include "filters/gradient_shared.h"
#include "filters/bilateral_shared.h"
#include "filters/transfer_shared.h"
#include "filters/ambient_occlusion_shared.h"
#include "filters/shading_shared.h"
#include "filters/surface_shared.h"
#include "filters/classify_shared.h"
#include "filters/filter_select_shared.h"
// clang-format on
