/* Test probes, a program of their own (device::ProgramFile::Probes) so that the ray-casting
 * program holds only what a render launches: the device's classification and compositing
 * functions on given inputs, for the tests to compare with the C++ build of the same sources.
 * Built with the ray-casting program's options (FilterConfig::programOptions), its shared
 * headers, #pragma and ray code in the same order, so that a probe computes exactly what the
 * kernels do. */

#include "base/cl_compat.h"
#include "device/frame_shared.h"
#include "filters/all_filters_shared.h"

/* As in device/kernels/raycast.cl: after the shared headers, before the kernel code. */
#pragma OPENCL FP_CONTRACT OFF

#include "device/kernels/ray.cl"

/* Test probe: the configured classification of the device at positions of one brick
 * (float4 xyz in block coordinates: voxel (i, j, k) of the block at (i, j, k)), exactly as the
 * ray-casting kernels compute samples along axis 0; writes r, g, b, sigma per position. `view` is
 * the direction towards the eye for shading. */
__kernel void mc_probe_classify(__global const float* restrict vox,
                                int dim,
                                __global const float4* restrict positions,
                                __constant McFrame* frame,
                                __global const float* restrict tf,
                                float4 view,
                                __global float4* restrict out) {
    const int i = (int)get_global_id(0);
    const float4 q = positions[i];
    const float p[3] = {q.x, q.y, q.z};
    /* A core starting at LO puts voxel v at block index v. */
    const int lo[3] = {MC_FILTER_LO, MC_FILTER_LO, MC_FILTER_LO};
    float cell[3], frac[3], taps[MC_TAPS], rgbs[4];
    mc_cell(p, cell, frac);
    mc_gather_global(vox, dim, cell, lo, taps, 0);
    const float eye[3] = {view.x, view.y, view.z};
    /* No ray, so the sums run in the reference's default order (axis 0). */
    const float v = mc_sample_value(frame, taps, frac, 0);
    mc_sample_rgbs(frame, tf, v, taps, 0, frac, eye, 0, rgbs);
    out[i] = (float4)(rgbs[0], rgbs[1], rgbs[2], rgbs[3]);
}

/* Test probe: the compositing's expm1 and exp (base/expm1_shared.h) of each argument, to
 * compare with the C++ build of the same source: out[2 i] expm1, out[2 i + 1] exp. */
__kernel void mc_probe_exp(__global const float* restrict x, __global float* restrict out) {
    const int i = (int)get_global_id(0);
    out[2 * i] = mc_expm1f(x[i]);
    out[2 * i + 1] = mc_expf(x[i]);
}
