/* The ray code that the three kernel paths share: a sample's cell and taps from global memory,
 * its classification, the ray of a pixel within the box a brick owns (McRay, mc_ray_begin), the
 * ownership of a sample and the end of a ray's march in a brick (mc_ray_end). Part of the
 * ray-casting program and of the probes (device/kernels/raycast.cl, probes.cl), included after
 * the shared headers and the program's #pragma. */
#ifndef MC_FILTER_N
#error "a part of the programs device/kernels/raycast.cl and probes.cl: include it from them"
#endif

#define MC_TAPS (MC_FILTER_N * MC_FILTER_N * MC_FILTER_N)

/* Functions on the rare paths of a sample (an isosurface hit, a ray leaving a brick in iso mode,
 * a march sample whose taps the windows miss), each a full gather and gradient. Where the
 * program is built for a CPU device (MC_OUTLINE_COLD, device::Raycaster::setProgram) they stay
 * calls: inlined into every copy of every kernel, they made the filtered gradient's march
 * kernel several times the size of the others, and PoCL's register allocator took minutes over
 * it (docs/BENCHMARKS.md). The arithmetic is the same either way. On a GPU, where a call would
 * move its arguments to the stack, they are inlined. */
#if MC_OUTLINE_COLD
#define MC_COLD_FN static __attribute__((noinline))
#else
#define MC_COLD_FN MC_FN
#endif

/* The cell of sample position p (index space relative to O) and the offset in it. Taken from p
 * itself (floor(p) and p - floor(p) are exact in float), never from a brick-local coordinate,
 * so every brick and path computes the same taps and weights for a sample. */
MC_FN void mc_cell(const float* p, float* cell, float* f) {
    MC_UNROLL
    for (int a = 0; a < 3; ++a) {
        cell[a] = floor(p[a]);
        f[a] = p[a] - cell[a];
    }
}

/* Gathers the MC_FILTER_N^3 taps of a sample from the brick whose core starts at lo (relative
 * to O) in global memory. Block index of voxel v is v - (lo - LO), so the first tap,
 * cell - LO, sits at cell - lo. The loads run in the order the separable sums consume the taps
 * (the ray's sampling axis innermost, separable_shared.h), so that each is used right after
 * its load instead of all of them waiting in registers. Where the axis is a constant (the small
 * programs) the block stays x fastest; where it is known only at run time the block is laid
 * out in the sums' order (MC_TAPS_SUM_ORDERED), so that the sums read it at constant indices
 * and the axis is in the loads' addresses alone; bilateral, which reads the block by position,
 * keeps it x fastest and loads it so. */
MC_FN void mc_gather_global(__global const float* restrict vox,
                            int dim,
                            const float* cell,
                            const int* lo,
                            float* taps,
                            int axis) {
    const int ix = (int)cell[0] - lo[0], iy = (int)cell[1] - lo[1], iz = (int)cell[2] - lo[2];
    const int base = (iz * dim + iy) * dim + ix;
#if MC_TAPS_SUM_ORDERED
    int g[3]; /* the brick's strides in the sums' order */
    mc_sum_strides(dim, axis, g);
    MC_UNROLL
    for (int v = 0; v < MC_FILTER_N; ++v) {
        MC_UNROLL
        for (int u = 0; u < MC_FILTER_N; ++u) {
            MC_UNROLL
            for (int a = 0; a < MC_FILTER_N; ++a)
                taps[(v * MC_FILTER_N + u) * MC_FILTER_N + a] = vox[base + a * g[0] + u * g[1] + v * g[2]];
        }
    }
#else
#if !MC_PLANE_SUMS
    axis = 0; /* a run-time axis would make the tap indices run-time too: keep x innermost */
#endif
    const int uAxis = axis == 0 ? 1 : 0, vAxis = axis == 2 ? 1 : 2;
    const int gstride[3] = {1, dim, dim * dim};
    const int tstride[3] = {1, MC_FILTER_N, MC_FILTER_N * MC_FILTER_N};
    MC_UNROLL
    for (int v = 0; v < MC_FILTER_N; ++v) {
        MC_UNROLL
        for (int u = 0; u < MC_FILTER_N; ++u) {
            MC_UNROLL
            for (int a = 0; a < MC_FILTER_N; ++a) {
                taps[a * tstride[axis] + u * tstride[uAxis] + v * tstride[vAxis]] =
                    vox[base + a * gstride[axis] + u * gstride[uAxis] + v * gstride[vAxis]];
            }
        }
    }
#endif
}

/* Classification and shading of one sample of value v from its taps
 * (filters/classify_shared.h; without gradient and occlusion the taps are not read). fromSums:
 * null, or the occlusion factor and gradient evaluated already (the march path's plane sums);
 * axis: the ray's sampling axis. */
MC_FN void mc_sample_rgbs(__constant const McFrame* f,
                          __global const float* tf,
                          float v,
                          const float* taps,
                          const McFromSums* fromSums,
                          const float* frac,
                          const float* view,
                          int axis,
                          float* rgbs) {
    mc_classify_value(v, taps, fromSums, MC_FILTER_N, MC_FILTER_LO, MC_GRADIENT, MC_AO_RADIUS, frac,
                      tf, f->tfLo, f->tfScale, f->tfSize, &f->shading, view, axis, rgbs);
}

/* mc_sample_rgbs after the transfer function, on its r, g, b, sigma in rgbs. */
MC_FN void mc_sample_shade(__constant const McFrame* f,
                           __global const float* tf,
                           const float* taps,
                           const McFromSums* fromSums,
                           const float* frac,
                           const float* view,
                           int axis,
                           float* rgbs) {
    mc_classify_shade(taps, fromSums, MC_FILTER_N, MC_FILTER_LO, MC_GRADIENT, MC_AO_RADIUS, frac,
                      tf, f->tfLo, f->tfScale, f->tfSize, &f->shading, view, axis, rgbs);
}

/* Conservative range of planes [k0, k1] on which ray (o, d) can be inside the box
 * [lo, hi), from a slab test in t clipped to [tnear, tfar]; returns 0 when it misses. The
 * box is grown by a hundredth of a voxel and the range by one plane, so rounding can only make
 * the range too wide: the ownership test of each sample decides exactly. On a miss, k0 = 0 and
 * k1 = -1. Straight-line code: every axis is computed and selected (mc_ray_begin says why). */
MC_FN int mc_plane_range(__constant const McFrame* f,
                         const float* o,
                         const float* d,
                         int axis,
                         const float* lo,
                         const float* hi,
                         int* k0,
                         int* k1) {
    const float eps = 0.01f;
    float t0 = f->tnear, t1 = f->tfar;
    int miss = 0;
    MC_UNROLL
    for (int a = 0; a < 3; ++a) {
        const int across = d[a] != 0.0f;
        const float inv = 1.0f / d[a];
        const float ta = (lo[a] - eps - o[a]) * inv, tb = (hi[a] + eps - o[a]) * inv;
        t0 = across ? fmax(t0, fmin(ta, tb)) : t0;
        t1 = across ? fmin(t1, fmax(ta, tb)) : t1;
        miss |= !across & ((o[a] < lo[a]) | (o[a] >= hi[a]));
    }
    miss |= !(t0 <= t1);
    const float oa = mc_axis_f(o, axis), da = mc_axis_f(d, axis);
    const float s0 = oa + t0 * da, s1 = oa + t1 * da;
    const float sMin = fmin(s0, s1), sMax = fmax(s0, s1);
    /* Planes owned by the brick also satisfy lo <= s < hi along the axis. */
    const float kLo = ceil((fmax(sMin, mc_axis_f(lo, axis)) - f->c0) / f->dz) - 1.0f;
    const float kHi = floor((fmin(sMax, mc_axis_f(hi, axis)) - f->c0) / f->dz) + 1.0f;
    *k0 = miss ? 0 : (int)kLo;
    *k1 = miss ? -1 : (int)kHi;
    return !miss & (*k0 <= *k1);
}

/* The prologue of every path's work-group: its work item (a screen tile in one brick), the
 * brick, and the box [lo, hi) the brick owns (McBrick). */
MC_FN void mc_group_begin(__global const McBrick* restrict bricks,
                          __global const McWork* restrict work,
                          McWork* w,
                          McBrick* b,
                          float* lo,
                          float* hi) {
    *w = work[get_group_id(0)];
    *b = bricks[w->brick];
    for (int a = 0; a < 3; ++a) {
        lo[a] = (float)b->ownMin[a];
        hi[a] = (float)b->ownMax[a];
    }
}

/* The voxels of brick b: its slot of the pool, a block of brickDim^3. */
MC_FN __global const float* mc_brick_voxels(__constant const McFrame* f,
                                            __global const float* restrict pool,
                                            const McBrick* b) {
    const int dim = f->brickDim;
    return pool + (ulong)b->slot * (ulong)(dim * dim * dim);
}

/* Pixel (px, py) of ray `index` of tile w, row by row. */
MC_FN void mc_tile_pixel(
    __constant const McFrame* f, const McWork* w, int index, int* px, int* py) {
    *px = w->tileX + index % f->tile;
    *py = w->tileY + index / f->tile;
}

/* The kernels' one dispatch on the sampling axis. Where `copies` is set, the path's body
 * CALL(axis) comes in one copy per axis, so that the axis and everything that depends on it
 * (tap order, strides, which coordinate is fast) are constants in each; otherwise one copy
 * takes it at run time. `copies` is a constant of the program (each path says when it makes
 * copies), so the compiler emits only the branches it takes. */
#define MC_AXIS_DISPATCH(copies, axis, CALL) \
    do {                                     \
        if (!(copies))                       \
            CALL(axis);                      \
        else if ((axis) == 0)                \
            CALL(0);                         \
        else if ((axis) == 1)                \
            CALL(1);                         \
        else                                 \
            CALL(2);                         \
    } while (0)

/* Per-ray state shared by the three kernels. */
typedef struct McRay {
    float o[3], d[3];
    float invDa; /* 1 / d[axis] */
    float len;   /* index-space length of the segment between two planes */
    int k0, k1;  /* planes that may hold samples of this ray in this brick */
    int axis;    /* sampling axis */
    int step;    /* +1 or -1: the direction of the ray's march along the axis */
    int pixel;
    int active;    /* the ray still takes samples in this brick */
    int prevHere;  /* iso: the previous sample was taken in this brick */
    uint reads;    /* iso: voxels read from global memory for previous samples' gradients */
    float acc[4];  /* the pixel's accumulators (device/frame_shared.h, per mode) */
    float aux[4];  /* aux[0] in dvr: Kahan compensation of acc[3] (mc_composite) */
    float view[3]; /* unit world-space direction towards the eye (shading only) */
} McRay;

/* The direction of a ray's march along its axis, from 1 / d[axis]. */
MC_FN int mc_ray_step(float invDa) {
    return invDa > 0.0f ? 1 : -1;
}

/* Sets up the ray of pixel (px, py) for the box [lo, hi) a brick owns: inactive when the pixel is
 * outside the image, the ray misses the brick or is already opaque, or (lockstep and march)
 * when it does not run in the group's direction `step` (the host routes such tiles to the
 * direct kernel, so this never drops a sample). Straight-line code (selects, and a load of
 * pixel 0's accumulators that is not used where the ray is inactive), as mc_plane_range, so
 * that the march's loop over its rays vectorises (mc_march_rays_begin). */
MC_FN void mc_ray_begin(__constant const McFrame* f,
                        __global const float4* accum,
                        int px,
                        int py,
                        int axis,
                        int step,
                        const float* lo,
                        const float* hi,
                        McRay* r) {
    r->prevHere = 0;
    r->reads = 0;
    const int inside = px < f->width && py < f->height;
    mc_frame_ray(f, inside ? px : 0, inside ? py : 0, r->o, r->d);
    r->axis = axis;
    const float da = mc_axis_f(r->d, axis);
    r->invDa = 1.0f / da;
    r->step = mc_ray_step(r->invDa);
    r->len =
        f->dz * sqrt(r->d[0] * r->d[0] + r->d[1] * r->d[1] + r->d[2] * r->d[2]) * fabs(r->invDa);
#if MC_GRADIENT != MC_GRADIENT_NONE
    float vw[3];
    for (int a = 0; a < 3; ++a) {
        vw[a] = -(f->indexToWorld[4 * a] * r->d[0] + f->indexToWorld[4 * a + 1] * r->d[1] +
                  f->indexToWorld[4 * a + 2] * r->d[2]);
    }
    const float vl = 1.0f / sqrt(vw[0] * vw[0] + vw[1] * vw[1] + vw[2] * vw[2]);
    for (int a = 0; a < 3; ++a)
        r->view[a] = vw[a] * vl;
#else
    r->view[0] = r->view[1] = r->view[2] = 0.0f;
#endif
    const int starts = inside & (fabs(da) >= 1e-12f) &
                       ((step == 0) | ((r->invDa > 0.0f) == (step > 0)));
    int k0, k1;
    const int hits = mc_plane_range(f, r->o, r->d, axis, lo, hi, &k0, &k1);
    r->k0 = starts ? k0 : 0;
    r->k1 = starts ? k1 : -1;
    const int in = starts & hits;
    r->pixel = in ? py * f->width + px : 0;
    /* As floats, not a float4: a loop over rays vectorises loads of scalars, not of vectors. */
    __global const float* stored = (__global const float*)accum + 8 * r->pixel;
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        r->acc[c] = in ? stored[c] : 0.0f;
        r->aux[c] = in ? stored[4 + c] : 0.0f;
    }
    /* One rule for every mode (the host sets tauMax per mode, device/frame_shared.h): dvr stops
     * at the cutoff, iso at the hit (acc[3] = 1), mip never. */
    r->active = in & (r->acc[3] <= f->tauMax);
}

/* The reconstructed value (summed along the ray's sampling axis first) and (where the program
 * has one) the gradient of a sample. */
MC_FN float mc_sample_value(__constant const McFrame* f,
                            const float* taps,
                            const float* frac,
                            int axis) {
    return mc_value_eval(taps, MC_FILTER_N, MC_FILTER_LO, MC_VALUE_FILTER, &f->shading, frac, axis);
}
MC_FN void mc_sample_gradient(const float* taps, const float* frac, int axis, float* g) {
#if MC_GRADIENT != MC_GRADIENT_NONE
    mc_gradient_select(taps, MC_FILTER_N, MC_FILTER_LO, MC_GRADIENT, frac, axis, g);
#else
    g[0] = g[1] = g[2] = 0.0f;
#endif
}

/* Whether sample k of the ray (o, d) exists and belongs to this brick; p and t are its
 * position. */
MC_FN int mc_owns(__constant const McFrame* f,
                  const float* o,
                  const float* d,
                  float invDa,
                  int axis,
                  int k,
                  const float* lo,
                  const float* hi,
                  float* p,
                  float* t) {
    *t = mc_sample_position(f, o, d, invDa, axis, k, p);
    return (*t >= f->tnear) & (*t <= f->tfar) & mc_in_box(p, lo, hi);
}

/* mc_owns of ray r. */
MC_FN int mc_ray_owns(__constant const McFrame* f,
                      const McRay* r,
                      int axis,
                      int k,
                      const float* lo,
                      const float* hi,
                      float* p,
                      float* t) {
    return mc_owns(f, r->o, r->d, r->invDa, axis, k, lo, hi, p, t);
}

MC_FN void mc_ray_end(
    __global float4* accum, __global uint* counters, const McRay* r, int taken, uint reads) {
    const int slot = (int)(get_group_id(0) % MC_COUNTER_SLOTS);
    /* Only a ray that took samples here writes: another brick of the same launch may own
     * this pixel's samples in other tiles. */
    if (taken) {
        accum[2 * r->pixel] = (float4)(r->acc[0], r->acc[1], r->acc[2], r->acc[3]);
        accum[2 * r->pixel + 1] = (float4)(r->aux[0], r->aux[1], r->aux[2], r->aux[3]);
        atomic_add(&counters[slot], (uint)taken);
    }
    reads += r->reads;
    if (reads) {
        atomic_add(&counters[MC_COUNTER_SLOTS + slot], reads);
    }
}
