/* The lockstep path: a tile marches plane by plane. Part of device/kernels/raycast.cl. */
#ifndef MC_FILTER_N
#error "a part of device/kernels/raycast.cl: include it from there, after the shared headers"
#endif

/* Planes of the loop that every work-item of a group runs for the owned box [lo, hi) along the
 * axis: uniform, from the brick and the frame alone, with one plane of margin each side. */
MC_FN void mc_group_planes(
    __constant const McFrame* f, const float* lo, const float* hi, int axis, int* kA, int* kB) {
    *kA = (int)ceil((mc_axis_f(lo, axis) - f->c0) / f->dz) - 1;
    *kB = (int)floor((mc_axis_f(hi, axis) - f->c0) / f->dz) + 1;
}

/* lockstep: the work-group of a tile marches plane by plane, with a barrier per step; taps from
 * global memory. On a CPU device the barrier splits the kernel into regions whose innermost
 * loop runs over the work-items, which a compiler can vectorise across rays; PoCL 3.1 does not
 * do so for this kernel yet (docs/BENCHMARKS.md). */
MC_FN void mc_render_lockstep_axis(__global const float* restrict pool,
                                   __global const McBrick* restrict bricks,
                                   __global const McWork* restrict work,
                                   __constant McFrame* frame,
                                   __global const float* restrict tf,
                                   __global float4* restrict accum,
                                   __global uint* restrict counters,
                                   __local int* live,
                                   const int axis) {
    McWork w;
    McBrick b;
    float lo[3], hi[3];
    mc_group_begin(bricks, work, &w, &b, lo, hi);
    const int lid = (int)get_local_id(0);
    int px, py;
    mc_tile_pixel(frame, &w, lid, &px, &py);
    const int step = mc_work_step(w.march);
    McRay r;
    mc_ray_begin(frame, accum, px, py, axis, step, lo, hi, &r);

    const int dim = frame->brickDim;
    __global const float* vox = mc_brick_voxels(frame, pool, &b);
    int kA, kB;
    mc_group_planes(frame, lo, hi, axis, &kA, &kB);
    const int count = kB - kA + 1;
    int taken = 0;
    /* The group leaves when none of its rays has samples left. Plane i may be marched when
     * live[i % 3] is set: by the samples of plane i - 1, read at the loop's head after that
     * plane's barrier (a uniform exit). Three flags, because the one region of a plane both
     * sets the next plane's flag and clears the one after it. */
    if (lid == 0) {
        live[0] = 1;
        live[1] = 0;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    for (int i = 0; i < count && live[i % 3]; ++i) {
        const int k = step > 0 ? kA + i : kB - i;
        if (lid == 0)
            live[(i + 2) % 3] = 0;
        float p[3], t;
        if (r.active && k >= r.k0 && k <= r.k1 && mc_ray_owns(frame, &r, axis, k, lo, hi, p, &t)) {
            mc_ray_sample_global(frame, tf, vox, dim, b.coreMin, p, t, k, r.axis, &r);
            ++taken;
        }
        if (r.active && (step > 0 ? k < r.k1 : k > r.k0))
            live[(i + 1) % 3] = 1; /* this ray has planes left */
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    mc_iso_leave(frame, vox, dim, b.coreMin, &r);
    mc_ray_end(accum, counters, &r, taken, (uint)(taken * MC_TAPS));
}

__kernel void mc_render_lockstep(__global const float* restrict pool,
                                 __global const McBrick* restrict bricks,
                                 __global const McWork* restrict work,
                                 __constant McFrame* frame,
                                 __global const float* restrict tf,
                                 __global float4* restrict accum,
                                 __global uint* restrict counters) {
    __local int live[3];
    const int axis = mc_work_axis(work[get_group_id(0)].march);
    /* Small programs (MC_PLANE_SUMS) come in one copy per sampling axis. */
#define MC_LOCKSTEP(a) \
    mc_render_lockstep_axis(pool, bricks, work, frame, tf, accum, counters, live, a)
    MC_AXIS_DISPATCH(MC_PLANE_SUMS, axis, MC_LOCKSTEP);
#undef MC_LOCKSTEP
}
