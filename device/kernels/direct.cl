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
    const McWork w = work[get_group_id(0)];
    const int lid = (int)get_local_id(0);
    const int px = w.tileX + lid % frame->tile, py = w.tileY + lid / frame->tile;
    const McBrick b = bricks[w.brick];
    /* The box the brick owns (McBrick). */
    const float lo[3] = {(float)b.ownMin[0], (float)b.ownMin[1], (float)b.ownMin[2]};
    const float hi[3] = {(float)b.ownMax[0], (float)b.ownMax[1], (float)b.ownMax[2]};
    McRay r;
    mc_ray_begin(frame, accum, px, py, axis, 0, lo, hi, &r);
    if (!r.active)
        return;

    const int dim = frame->brickDim;
    __global const float* vox = pool + (ulong)b.slot * (ulong)(dim * dim * dim);
    const int step = r.invDa > 0.0f ? 1 : -1;
    const int kFirst = step > 0 ? r.k0 : r.k1;
    const int count = r.k1 - r.k0 + 1;
    int taken = 0;
    for (int i = 0; i < count && r.active; ++i) {
        float p[3], t;
        const int k = kFirst + step * i;
        if (!mc_ray_owns(frame, &r, axis, k, lo, hi, p, &t))
            continue;
        mc_ray_sample_global(frame, tf, vox, dim, b.coreMin, p, t, k, &r);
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
#if MC_PLANE_SUMS
    /* Small programs: one copy per sampling axis, so that the axis and everything that
     * depends on it (tap order, strides) are constants in each. */
    if (axis == 0)
        mc_render_direct_axis(pool, bricks, work, frame, tf, accum, counters, 0);
    else if (axis == 1)
        mc_render_direct_axis(pool, bricks, work, frame, tf, accum, counters, 1);
    else
        mc_render_direct_axis(pool, bricks, work, frame, tf, accum, counters, 2);
#else
    mc_render_direct_axis(pool, bricks, work, frame, tf, accum, counters, axis);
#endif
}
