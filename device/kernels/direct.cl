/* The direct path: a work-item per ray. Part of device/kernels/raycast.cl. */
#ifndef MC_FILTER_N
#error "a part of device/kernels/raycast.cl: include it from there, after the shared headers"
#endif

/* direct: one work-item per ray, every tap read from global memory. The baseline. */
MC_FN void mc_render_direct_axis(__global const float* restrict pool,
                                 __global const McBrick* restrict bricks,
                                 __global const McWork* restrict work,
                                 __constant McFrame* frame,
                                 __global const float* restrict tf,
                                 __global float4* restrict accum,
                                 __global uint* restrict counters,
                                 const int axis) {
    McWork w;
    McBrick b;
    float lo[3], hi[3];
    mc_group_begin(bricks, work, &w, &b, lo, hi);
    int px, py;
    mc_tile_pixel(frame, &w, (int)get_local_id(0), &px, &py);
    McRay r;
    mc_ray_begin(frame, accum, px, py, axis, 0, lo, hi, &r);
    if (!r.active)
        return;

    const int dim = frame->brickDim;
    __global const float* vox = mc_brick_voxels(frame, pool, &b);
    const int step = r.invDa > 0.0f ? 1 : -1;
    const int kFirst = step > 0 ? r.k0 : r.k1;
    const int count = r.k1 - r.k0 + 1;
    int taken = 0;
    for (int i = 0; i < count && r.active; ++i) {
        float p[3], t;
        const int k = kFirst + step * i;
        if (!mc_ray_owns(frame, &r, axis, k, lo, hi, p, &t))
            continue;
        mc_ray_sample_global(frame, tf, vox, dim, b.coreMin, p, t, k, r.axis, &r);
        ++taken;
    }
    mc_iso_leave(frame, vox, dim, b.coreMin, &r);
    mc_ray_end(accum, counters, &r, taken, (uint)(taken * MC_TAPS));
}

__kernel void mc_render_direct(__global const float* restrict pool,
                               __global const McBrick* restrict bricks,
                               __global const McWork* restrict work,
                               __constant McFrame* frame,
                               __global const float* restrict tf,
                               __global float4* restrict accum,
                               __global uint* restrict counters) {
    const int axis = mc_work_axis(work[get_group_id(0)].march);
    /* Small programs (MC_PLANE_SUMS) come in one copy per sampling axis. */
#define MC_DIRECT(a) mc_render_direct_axis(pool, bricks, work, frame, tf, accum, counters, a)
    MC_AXIS_DISPATCH(MC_PLANE_SUMS, axis, MC_DIRECT);
#undef MC_DIRECT
}
