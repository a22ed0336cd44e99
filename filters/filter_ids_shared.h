/* Filter identifiers shared by the host (filters/filter.h) and the OpenCL program, which is
 * built with -D MC_FILTER_ID=<one of these> so that only the filter a render uses is compiled.
 * To add a filter: add an id here, a <name>_shared.h with its weights / eval and its LO/HI
 * support, a case in filters/filter_select_shared.h and a row in filters/filter.cpp. */
#ifndef MC_FILTER_IDS_SHARED_H
#define MC_FILTER_IDS_SHARED_H

#define MC_FILTER_ID_TRILINEAR 0
#define MC_FILTER_ID_CATMULL_ROM 1

/* In C++ every filter is available; on the device only the selected one. */
#if defined(__OPENCL_C_VERSION__) || defined(__OPENCL_VERSION__)
#define MC_FILTER_ENABLED(id) (MC_FILTER_ID == (id))
#else
#define MC_FILTER_ENABLED(id) 1
#endif

#endif
