/* Identifiers of the filter components a render combines, shared by the host
 * (filters/filter.h) and the OpenCL program, which is built with
 *   -D MC_VALUE_FILTER=<MC_VALUE_*> -D MC_GRADIENT=<MC_GRADIENT_*> -D MC_AO_RADIUS=<0..3>
 *   -D MC_PLANE_SUMS=<0|1> -D MC_MARCH_RAYS=<n> (filters/filter_select_shared.h)
 * so that only what a render uses is compiled (dead branches fold away) and only its halo is
 * paid for. What each filter is comes from its row of filters/filter_table_shared.h; the ids
 * here are those that host code names, a new filter's id comes with its header
 * (docs/ARCHITECTURE.md, "Add a filter"). */
#ifndef MC_FILTER_IDS_SHARED_H
#define MC_FILTER_IDS_SHARED_H

/* Value reconstruction */
#define MC_VALUE_TRILINEAR 0
#define MC_VALUE_CATMULL_ROM 1
#define MC_VALUE_BSPLINE 2
#define MC_VALUE_BILATERAL 3

/* Gradient for shading */
#define MC_GRADIENT_NONE 0
#define MC_GRADIENT_CENTRAL 1
#define MC_GRADIENT_FILTERED 2

#endif
