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
