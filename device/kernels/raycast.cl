/* Ray-casting kernels. Each launch renders one front-to-back layer of bricks: a work-group is
 * one screen tile inside one brick (McWork), continuing the per-pixel accumulators in the
 * frame's mode (McFrame.mode: emission-absorption, maximum intensity or first isosurface hit;
 * device/frame_shared.h). Built with -D MC_FILTER_ID=... (see filters/).
 *
 * The host guarantees: no two bricks of a launch own samples of the same ray, so each pixel has
 * at most one writer per launch; and launches run in layer order, so along a ray the bricks are
 * composited front to back. */

#include "base/cl_compat.h"
#include "device/frame_shared.h"
#include "filters/all_filters_shared.h"

/* Asks for no contraction into fma in the kernels below, which a compiler might apply in one
 * place and not another. It follows the shared headers, which are compiled with the
 * implementation's default (the program has always been built so, and moving the pragma above
 * them changes the images). PoCL's code generator fuses regardless, so the sums that must agree
 * between differently shaped code (the separable filters and the plane sums of the march path)
 * are written as explicit fma (filters/separable_shared.h). */
#pragma OPENCL FP_CONTRACT OFF

#define MC_TAPS (MC_FILTER_N * MC_FILTER_N * MC_FILTER_N)

/* How a march group shares out the copying of slices into its ring and the plane sums (set by
 * the host from the device, device::MarchCopies; the ring holds the same values either way):
 *   0  element e to work-item e % groupSize, so that neighbouring work-items touch neighbouring
 *      voxels (coalesced on a GPU);
 *   1  row r of the window to work-item r % groupSize. A CPU device runs a group's work-items
 *      one after another, so with 0 each work-item's loop strides over the window; a whole row
 *      is one inner loop over consecutive ring (and, unless the sampling axis is x, brick)
 *      addresses, which its compiler vectorises (docs/BENCHMARKS.md). */
#ifndef MC_ROW_COPIES
#define MC_ROW_COPIES 0
#endif
/* The inner loop of a row copy or a row of plane sums stores into one slice of __local memory
 * (the entering slot, or the sums) and loads from others or from the brick, never the same
 * addresses, which the pragma asserts: the compiler otherwise checked the overlap at run time
 * and mostly ran its scalar loop (docs/BENCHMARKS.md). */
#define MC_ALONG_ROW _Pragma("clang loop vectorize(assume_safety) vectorize_width(16)")

/* Rays a work-item of the march kernel marches (device::marchRaysPerItem, which sizes the
 * groups of every launch of this program; test probes that launch no march leave it out). */
#ifndef MC_MARCH_RAYS
#define MC_MARCH_RAYS 1
#endif

/* A march work-item with many rays runs on a CPU device (device::marchRaysPerItem), whose
 * compiler vectorises only innermost loops and, in PoCL, not the loops over work-items of these
 * kernels (docs/BENCHMARKS.md). Its own loops over rays carry no dependence from one ray to the
 * next (each touches its own ray; the ring, sums and table are only read), which is what the
 * pragma asserts, and are written as straight-line code so that they vectorise across rays,
 * sixteen float lanes (AVX-512; two halves on narrower vector units). */
#if MC_MARCH_RAYS >= 16
#define MC_ACROSS_RAYS _Pragma("clang loop vectorize(assume_safety) vectorize_width(16)")
#else
#define MC_ACROSS_RAYS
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
 * its load instead of all of them waiting in registers; the block layout does not change.
 * (Only in the small programs, where the axis is a constant.) */
MC_FN void mc_gather_global(__global const float* restrict vox,
                            int dim,
                            const float* cell,
                            const int* lo,
                            float* taps,
                            int axis) {
    const int ix = (int)cell[0] - lo[0], iy = (int)cell[1] - lo[1], iz = (int)cell[2] - lo[2];
    const int base = (iz * dim + iy) * dim + ix;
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
 * the range too wide: the ownership test of each sample decides exactly. */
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
    for (int a = 0; a < 3; ++a) {
        if (d[a] != 0.0f) {
            const float inv = 1.0f / d[a];
            const float ta = (lo[a] - eps - o[a]) * inv, tb = (hi[a] + eps - o[a]) * inv;
            t0 = fmax(t0, fmin(ta, tb));
            t1 = fmin(t1, fmax(ta, tb));
        } else if (o[a] < lo[a] || o[a] >= hi[a]) {
            return 0;
        }
    }
    if (!(t0 <= t1))
        return 0;
    const float s0 = o[axis] + t0 * d[axis], s1 = o[axis] + t1 * d[axis];
    const float sMin = fmin(s0, s1), sMax = fmax(s0, s1);
    /* Planes owned by the brick also satisfy lo <= s < hi along the axis. */
    const float kLo = ceil((fmax(sMin, lo[axis]) - f->c0) / f->dz) - 1.0f;
    const float kHi = floor((fmin(sMax, hi[axis]) - f->c0) / f->dz) + 1.0f;
    *k0 = (int)kLo;
    *k1 = (int)kHi;
    return *k0 <= *k1;
}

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

/* Sets up the ray of pixel (px, py) for the box [lo, hi) a brick owns: inactive when the pixel is
 * outside the image, the ray misses the brick or is already opaque, or (lockstep and march)
 * when it does not run in the group's direction `step` (the host routes such tiles to the
 * direct kernel, so this never drops a sample). */
MC_FN void mc_ray_begin(__constant const McFrame* f,
                        __global const float4* accum,
                        int px,
                        int py,
                        int axis,
                        int step,
                        const float* lo,
                        const float* hi,
                        McRay* r) {
    r->active = 0;
    r->k0 = 0;
    r->k1 = -1;
    r->pixel = 0;
    r->prevHere = 0;
    r->reads = 0;
    r->acc[0] = r->acc[1] = r->acc[2] = r->acc[3] = 0.0f;
    r->aux[0] = r->aux[1] = r->aux[2] = r->aux[3] = 0.0f;
    const int inside = px < f->width && py < f->height;
    mc_frame_ray(f, inside ? px : 0, inside ? py : 0, r->o, r->d);
    r->axis = axis;
    r->invDa = 1.0f / r->d[axis];
    r->step = r->invDa > 0.0f ? 1 : -1;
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
    if (!inside || !(fabs(r->d[axis]) >= 1e-12f))
        return;
    if (step != 0 && (r->invDa > 0.0f) != (step > 0))
        return;
    if (!mc_plane_range(f, r->o, r->d, axis, lo, hi, &r->k0, &r->k1))
        return;
    r->pixel = py * f->width + px;
    const float4 a4 = accum[2 * r->pixel];
    r->acc[0] = a4.x;
    r->acc[1] = a4.y;
    r->acc[2] = a4.z;
    r->acc[3] = a4.w;
    const float4 b4 = accum[2 * r->pixel + 1];
    r->aux[0] = b4.x;
    r->aux[1] = b4.y;
    r->aux[2] = b4.z;
    r->aux[3] = b4.w;
    /* One rule for every mode (the host sets tauMax per mode, device/frame_shared.h): dvr stops
     * at the cutoff, iso at the hit (acc[3] = 1), mip never. */
    r->active = r->acc[3] <= f->tauMax;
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

/* The gradient of the previous sample of an iso ray (plane aux[0], taken in this brick), from
 * its taps in global memory: the same taps, whichever path gathered them first. */
MC_FN void mc_iso_previous_gradient(__constant const McFrame* f,
                                    __global const float* restrict vox,
                                    int dim,
                                    const int* lo,
                                    McRay* r,
                                    float* g) {
    float p[3], cell[3], frac[3], taps[MC_TAPS];
    mc_sample_position(f, r->o, r->d, r->invDa, r->axis, (int)r->aux[0], p);
    mc_cell(p, cell, frac);
    mc_gather_global(vox, dim, cell, lo, taps, r->axis);
    r->reads += MC_TAPS;
    mc_sample_gradient(taps, frac, r->axis, g);
}

/* One sample of iso mode at plane k (position p, depth t). Outside the surface it becomes the
 * previous sample; inside it is the hit: the crossing is placed between the previous sample
 * and this one by linear interpolation of their values (mc_iso_weight), with the gradient
 * interpolated alike, shaded, and the ray stops.
 *
 * Gradients are evaluated only where needed: at the hit, and for the previous sample either
 * now (taken in this brick: its taps are here) or, when it was the last sample the ray took in
 * an earlier brick, when the ray left that brick (mc_iso_leave keeps it in acc). When the
 * previous plane's sample was not taken at all (it lies in no brick, so all its taps are the
 * background) it is evaluated from background taps, exactly as a brick holding it would have.
 * So the hit does not depend on the bricks. fromSums: as for mc_sample_rgbs (its gradient, which
 * is the one of the taps). */
MC_FN void mc_ray_iso(__constant const McFrame* f,
                      __global const float* tf,
                      __global const float* restrict vox,
                      int dim,
                      const int* lo,
                      float v,
                      const float* taps,
                      const McFromSums* fromSums,
                      const float* frac,
                      const float* p,
                      float t,
                      int k,
                      McRay* r) {
    if (!mc_iso_inside(v, f->isovalue, f->insideSign)) {
        r->aux[0] = (float)k;
        r->aux[2] = 1.0f;
        r->aux[3] = v;
        r->prevHere = 1;
        return;
    }
    float g[3];
    if (fromSums) {
        g[0] = fromSums->g[0];
        g[1] = fromSums->g[1];
        g[2] = fromSums->g[2];
    } else {
        mc_sample_gradient(taps, frac, r->axis, g);
    }
    const int kPrev = k - r->step;
    float pPrev[3], gPrev[3], vPrev;
    const float tPrev = mc_sample_position(f, r->o, r->d, r->invDa, r->axis, kPrev, pPrev);
    if (r->aux[2] != 0.0f && r->aux[0] == (float)kPrev) {
        vPrev = r->aux[3];
        if (r->prevHere) {
            mc_iso_previous_gradient(f, vox, dim, lo, r, gPrev);
        } else {
            gPrev[0] = r->acc[0];
            gPrev[1] = r->acc[1];
            gPrev[2] = r->acc[2];
        }
    } else {
        float cell[3], fracPrev[3], bg[MC_TAPS];
        mc_cell(pPrev, cell, fracPrev);
        for (int i = 0; i < MC_TAPS; ++i)
            bg[i] = f->background;
        vPrev = mc_sample_value(f, bg, fracPrev, r->axis);
        mc_sample_gradient(bg, fracPrev, r->axis, gPrev);
    }
    const float w = mc_iso_weight(vPrev, v, f->isovalue);
    float pHit[3], gHit[3], base[4], rgb[3];
    for (int a = 0; a < 3; ++a) {
        pHit[a] = pPrev[a] + w * (p[a] - pPrev[a]);
        gHit[a] = gPrev[a] + w * (g[a] - gPrev[a]);
    }
    mc_tf_lookup(tf, f->tfLo, f->tfScale, f->tfSize, f->isovalue, base);
    mc_surface_shade(&f->shading, gHit, f->insideSign, pHit, r->view, base, rgb);
    r->acc[0] = rgb[0];
    r->acc[1] = rgb[1];
    r->acc[2] = rgb[2];
    r->acc[3] = 1.0f;
    r->aux[0] = 0.0f;
    r->aux[1] = tPrev + w * (t - tPrev);
    r->aux[2] = 1.0f;
    r->aux[3] = 0.0f;
    r->active = 0;
}

/* An iso ray leaving a brick without a hit keeps the gradient of the last sample it took here
 * (the colour slots of acc), for a crossing that the next brick's first sample may close. */
MC_FN void mc_iso_leave(__constant const McFrame* f,
                        __global const float* restrict vox,
                        int dim,
                        const int* lo,
                        McRay* r) {
    if (f->mode != MC_MODE_ISO || !r->active || !r->prevHere)
        return;
    float g[3];
    mc_iso_previous_gradient(f, vox, dim, lo, r, g);
    r->acc[0] = g[0];
    r->acc[1] = g[1];
    r->acc[2] = g[2];
}

/* The compositing of a dvr sample: its colour and extinction rgbs at depth t, over a segment
 * of length len; the depth is recorded where the optical depth first reaches depthTau, and the
 * ray stops when it turns opaque. The march calls it on its arrays over rays. */
MC_FN void mc_dvr_composite(__constant const McFrame* f,
                            const float* rgbs,
                            float t,
                            float len,
                            float* acc,
                            float* aux,
                            int* active) {
    mc_composite(acc, &aux[0], rgbs, len);
    const int depthNow = aux[2] == 0.0f && acc[3] >= f->depthTau;
    aux[1] = depthNow ? t : aux[1];
    aux[2] = depthNow ? 1.0f : aux[2];
    *active = acc[3] > f->tauMax ? 0 : *active;
}

/* One sample of dvr mode (depth t) of value v, with its taps (read only for gradients and
 * occlusion): classified, shaded and composited (mc_dvr_composite). Straight-line code apart
 * from the classification's own tests, so that a loop over rays can be vectorised. */
MC_FN void mc_ray_dvr(__constant const McFrame* f,
                      __global const float* tf,
                      float v,
                      const float* taps,
                      const McFromSums* fromSums,
                      const float* frac,
                      float t,
                      McRay* r) {
    float rgbs[4];
    mc_sample_rgbs(f, tf, v, taps, fromSums, frac, r->view, r->axis, rgbs);
    mc_dvr_composite(f, rgbs, t, r->len, r->acc, r->aux, &r->active);
}

/* One sample at plane k (position p, depth t) of value v, with its taps (read only for
 * gradients and occlusion; fromSums as for mc_sample_rgbs), in the frame's mode. dvr:
 * mc_ray_dvr; mip keeps the largest value (the first of equal ones) with its colour and depth;
 * iso: mc_ray_iso. */
MC_FN void mc_ray_shade(__constant const McFrame* f,
                        __global const float* tf,
                        __global const float* restrict vox,
                        int dim,
                        const int* lo,
                        float v,
                        const float* taps,
                        const McFromSums* fromSums,
                        const float* frac,
                        const float* p,
                        float t,
                        int k,
                        McRay* r) {
    if (f->mode == MC_MODE_DVR) {
        mc_ray_dvr(f, tf, v, taps, fromSums, frac, t, r);
    } else if (f->mode == MC_MODE_MIP) {
        if (r->aux[2] == 0.0f || v > r->aux[3] || r->aux[3] != r->aux[3]) {
            mc_mip_colour(tf, f->tfLo, f->tfScale, f->tfSize, f->mipAlphaScale, v, r->acc);
            r->aux[1] = t;
            r->aux[2] = 1.0f;
            r->aux[3] = v;
        }
    } else {
        mc_ray_iso(f, tf, vox, dim, lo, v, taps, fromSums, frac, p, t, k, r);
    }
}

/* One sample of the direct and lockstep paths: taps from global memory. */
MC_FN void mc_ray_sample_global(__constant const McFrame* f,
                                __global const float* tf,
                                __global const float* restrict vox,
                                int dim,
                                const int* lo,
                                const float* p,
                                float t,
                                int k,
                                McRay* r) {
    float cell[3], frac[3], taps[MC_TAPS];
    mc_cell(p, cell, frac);
    mc_gather_global(vox, dim, cell, lo, taps, r->axis);
    const float v = mc_sample_value(f, taps, frac, r->axis);
    mc_ray_shade(f, tf, vox, dim, lo, v, taps, 0, frac, p, t, k, r);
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

/* Planes of the loop that every work-item of a group runs for the owned box [lo, hi) along the
 * axis: uniform, from the brick and the frame alone, with one plane of margin each side. */
MC_FN void mc_group_planes(
    __constant const McFrame* f, const float* lo, const float* hi, int axis, int* kA, int* kB) {
    *kA = (int)ceil((lo[axis] - f->c0) / f->dz) - 1;
    *kB = (int)floor((hi[axis] - f->c0) / f->dz) + 1;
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
    const McWork w = work[get_group_id(0)];
    const int lid = (int)get_local_id(0);
    const int px = w.tileX + lid % frame->tile, py = w.tileY + lid / frame->tile;
    const McBrick b = bricks[w.brick];
    const int step = mc_work_step(w.march);
    /* The box the brick owns (McBrick). */
    const float lo[3] = {(float)b.ownMin[0], (float)b.ownMin[1], (float)b.ownMin[2]};
    const float hi[3] = {(float)b.ownMax[0], (float)b.ownMax[1], (float)b.ownMax[2]};
    McRay r;
    mc_ray_begin(frame, accum, px, py, axis, step, lo, hi, &r);

    const int dim = frame->brickDim;
    __global const float* vox = pool + (ulong)b.slot * (ulong)(dim * dim * dim);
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
            mc_ray_sample_global(frame, tf, vox, dim, b.coreMin, p, t, k, &r);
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
#if MC_PLANE_SUMS
    /* Small programs: one copy per sampling axis, so that the axis and everything that
     * depends on it (tap order, strides) are constants in each. */
    if (axis == 0)
        mc_render_lockstep_axis(pool, bricks, work, frame, tf, accum, counters, live, 0);
    else if (axis == 1)
        mc_render_lockstep_axis(pool, bricks, work, frame, tf, accum, counters, live, 1);
    else
        mc_render_lockstep_axis(pool, bricks, work, frame, tf, accum, counters, live, 2);
#else
    mc_render_lockstep_axis(pool, bricks, work, frame, tf, accum, counters, live, axis);
#endif
}

/* march: lockstep plus the marching cache. A ring of MC_FILTER_N slices of the brick, each a
 * window of W[0] x W[1] voxels of the two other axes (the lower-numbered one fastest), lives in
 * __local memory and moves with the tile's ray front: each step loads only the slices that
 * enter, cooperatively and contiguously, and every tap is read from the ring.
 *
 * The window of a slice covers the footprint of the tile's four corner rays (which bound all
 * its rays) over the planes that use the slice, grown by the filter support; the host sizes W
 * from the same bound. A sample whose taps still fall outside (only
 * by rounding) reads them from global memory, so the image never depends on the bound. */
/* Programs with ambient occlusion keep a second ring after the first, of the same slots and
 * windows: the extinction sigma(v) of each voxel under the transfer function, classified once
 * as its slice enters. Like the value of a separable filter alone (MC_PLANE_SUMS), the
 * occlusion's sum then runs along the sampling axis once a plane for the tile, over its
 * 2R + 2 slices of extinctions, and each sample adds the plane's sums over its (2R + 2)^2
 * window: the other paths classify and weight every one of its (2R + 2)^3 taps. The order and
 * the fused multiply-adds are those of mc_ao_eval, so the factor is the same.
 * (FilterConfig::marchSlices counts the slices.) */
#if MC_AO_RADIUS > 0
#define MC_AO_N (2 * MC_AO_RADIUS + 2)
#endif
/* Programs with a gradient keep two more slices of plane sums: a gradient is separable
 * (filters/gradient_shared.h), its component along the sampling axis weighted along the axis by
 * the derivative's weights and the two others by the smoothing's. So the plane's taps are summed
 * along the axis once with each set for the tile, and a sample's gradient is three 2D sums over
 * its m x m window of those (3 m^2 multiply-adds, where the other paths spend 3 (m^3 + m^2 + m)
 * on its m^3 taps). Same sums, same order, same fused multiply-adds: the same gradient. */
#define MC_GRAD_SUMS (MC_GRADIENT != MC_GRADIENT_NONE)
#define MC_GRAD_N (MC_GRAD_LO + MC_GRAD_HI + 1)
/* A separable value filter has plane sums of its own, whatever else the render computes (their
 * weights mc_plane_weights, filters/filter_select_shared.h). */
#define MC_VALUE_SUMS MC_VALUE_SEPARABLE
#define MC_VALUE_N (MC_VALUE_LO + MC_VALUE_HI + 1)
/* Whether the march kernel comes in one copy per sampling axis (mc_render_march says why):
 * in every program with at most one of the bilateral value, a gradient and occlusion. The
 * programs that combine them take the axis at run time: with three copies they took about three
 * times as long to build (the test that renders three of them in both copy layouts ran 862 s
 * against 218-312 s). */
#define MC_MARCH_AXIS_COPIES \
    ((!MC_VALUE_SEPARABLE) + (MC_GRADIENT != MC_GRADIENT_NONE) + (MC_AO_RADIUS > 0) <= 1)
/* Whether the march forms plane sums (of the value, of the occlusion or of the gradient). */
#define MC_MARCH_SUMS (MC_VALUE_SUMS || MC_AO_RADIUS > 0 || MC_GRAD_SUMS)
/* Bilateral programs keep a ring of filtered slices too, in slots of their own after the other
 * slices: the bilateral value B of each voxel (mc_bilateral_voxel), a function of its 3^3
 * neighbourhood alone, computed once when the three slices around it are in the ring. A sample
 * interpolates the 8 B of its cell's corners from there, where the other paths filter all 8
 * corners of every sample (8 x 27 exponentials). Same function, same order: the same value. */
#define MC_BILATERAL_RING (MC_VALUE_FILTER == MC_VALUE_BILATERAL)
#if !MC_VALUE_SEPARABLE && !MC_BILATERAL_RING
#error "a value filter that is not separable needs a march of its own: only bilateral has one"
#endif
/* The march's __local slices, each wFast x wSlow, in order (FilterConfig::marchSlices counts
 * the same): the ring of taps, MC_FILTER_N; with occlusion its extinctions, MC_FILTER_N; the
 * plane sums of a separable value, 1; of the occlusion, 1; of the gradient, 2 (derivative's
 * weights, then smoothing's); with the bilateral value the filtered slices, MC_FILTER_N. Each
 * macro is the first slice of its part. A sample reads no tap from the ring itself: every part
 * of it comes from the sums or the filtered slices. */
#define MC_SLICES_SIGMA MC_FILTER_N
#define MC_SLICES_SUMS (MC_FILTER_N + (MC_AO_RADIUS > 0 ? MC_FILTER_N : 0))
#define MC_SLICES_AO_SUMS (MC_SLICES_SUMS + (MC_VALUE_SUMS ? 1 : 0))
#define MC_SLICES_GRAD (MC_SLICES_AO_SUMS + (MC_AO_RADIUS > 0 ? 1 : 0))
#define MC_SLICES_FILTERED (MC_SLICES_GRAD + (MC_GRAD_SUMS ? 2 : 0))

/* The march kernel's own __local state (declared in the kernel, as OpenCL requires). */
typedef struct McMarchShared {
    int origin[MC_FILTER_N][2]; /* window origin (fast, slow) of each slot, block coords */
    int extent[MC_FILTER_N][2]; /* voxels loaded from the origin, <= (wFast, wSlow) */
    int planeRange[2];          /* planes any ray of the tile samples in this brick */
    int sumsWindow[4];          /* MC_MARCH_SUMS: origin (fast, slow) and extent of the sums */
    int live[2]; /* plane i may be marched: live[i & 1] (some ray has samples left) */
#if MC_BILATERAL_RING
    int filteredWindow[MC_FILTER_N][4]; /* origin (fast, slow) and extent of each filtered slot */
#endif
} McMarchShared;

/* A plane's sums along the sampling axis, once for the tile: sums[(slow, fast)] over the
 * window at `org` (fast, slow, block coordinates) of `ext` voxels is the sum over t < count of
 * wa[t] times voxel (fast, slow) of slice jFirst + t of `src` (a ring of MC_FILTER_N slots of
 * sliceSize, slot windows at origin), in the order of mc_separable_sum's innermost loop. The
 * rows (MC_ROW_COPIES) or elements of the window are shared out over the group as the copies
 * are. */
MC_FN void mc_plane_sums(__local const float* restrict src,
                         __local const int (*origin)[2],
                         int sliceSize,
                         int wFast,
                         int jFirst,
                         const int count,
                         const float* wa,
                         const int* org,
                         const int* ext,
                         int lid,
                         int groupSize,
                         __local float* restrict sums) {
    int slotBase[MC_FILTER_N]; /* ring address of window voxel (0, 0) of each slice */
    for (int t = 0; t < count; ++t) {
        const int slot = (jFirst + t) % MC_FILTER_N;
        slotBase[t] = slot * sliceSize - origin[slot][0] - origin[slot][1] * wFast;
    }
#if MC_ROW_COPIES
    /* The window's rows lie wFast apart in every slot and in the sums, so one run from its
     * first voxel to its last covers them all, a contiguous loop that vectorises whole; a loop a
     * row (of some ten voxels here) would run mostly in its scalar remainder. The run's columns
     * past the window stay within the slot, and the sums there are never read. Each work-item
     * takes one stretch of the run. */
    const int first = org[1] * wFast + org[0];
    const int size = (ext[1] - 1) * wFast + ext[0];
    const int chunk = (size + groupSize - 1) / groupSize;
    const int eEnd = min(size, (lid + 1) * chunk);
    MC_ALONG_ROW
    for (int e = lid * chunk; e < eEnd; ++e) {
        float line = 0.0f;
        /* Bounded by the program's constant MC_FILTER_N (>= count), so that the loop is
         * unrolled whatever the call: bounded by count it stayed a loop in programs that sum
         * more than one part, and the loop around it was not vectorised. */
        MC_UNROLL
        for (int t = 0; t < MC_FILTER_N; ++t) {
            if (t < count)
                line = mc_fma(wa[t], src[slotBase[t] + first + e], line);
        }
        sums[e] = line;
    }
#else
    const int size = ext[0] * ext[1];
    const int df = groupSize % ext[0], ds = groupSize / ext[0];
    int ef = lid % ext[0], es = lid / ext[0];
    for (int e = lid; e < size; e += groupSize) {
        const int at = (org[1] + es) * wFast + org[0] + ef;
        float line = 0.0f;
        MC_UNROLL
        for (int t = 0; t < count; ++t)
            line = mc_fma(wa[t], src[slotBase[t] + at], line);
        sums[es * wFast + ef] = line;
        ef += df;
        es += ds;
        if (ef >= ext[0]) {
            ef -= ext[0];
            ++es;
        }
    }
#endif
}

/* A sample's sum over its m x m window of a plane's sums (`row`: the window's first, rows wFast
 * apart), weights wu along the fast axis and wv along the slow: the outer two loops of
 * mc_separable_sum, in their order. */
MC_FN float mc_window_sum(
    __local const float* row, int wFast, const int m, const float* wu, const float* wv) {
    float sum = 0.0f;
    /* Loops bounded by MC_FILTER_N (>= m), as in mc_plane_sums. */
    MC_UNROLL
    for (int iv = 0; iv < MC_FILTER_N; ++iv) {
        if (iv < m) {
            float plane = 0.0f;
            MC_UNROLL
            for (int iu = 0; iu < MC_FILTER_N; ++iu) {
                if (iu < m)
                    plane = mc_fma(wu[iu], row[iv * wFast + iu], plane);
            }
            sum = mc_fma(wv[iv], plane, sum);
        }
    }
    return sum;
}

#if MC_BILATERAL_RING
/* B of voxel (fast, slow) of slice j (block coordinates), from its 3^3 neighbourhood in the
 * ring, gathered in the order of the taps of the other paths (x fastest). */
MC_FN float mc_bilateral_from_ring(__local const float* restrict ring,
                                   __local const int (*origin)[2],
                                   int sliceSize,
                                   int wFast,
                                   int j,
                                   int f,
                                   int sl,
                                   int axis,
                                   int fastAxis,
                                   int slowAxis,
                                   float rangeK) {
    float taps[27];
    for (int z = 0; z < 3; ++z) {
        for (int y = 0; y < 3; ++y) {
            for (int x = 0; x < 3; ++x) {
                int d[3];
                d[0] = x - 1;
                d[1] = y - 1;
                d[2] = z - 1;
                const int slot = (j + d[axis]) % MC_FILTER_N;
                taps[(z * 3 + y) * 3 + x] =
                    ring[slot * sliceSize + (sl + d[slowAxis] - origin[slot][1]) * wFast +
                         (f + d[fastAxis] - origin[slot][0])];
            }
        }
    }
    return mc_bilateral_voxel(taps, 3, 1, 1, 1, rangeK);
}
#endif

/* The work-item's rays as the march's loops over rays read and change them, a field an array
 * over the rays: the position along the ray's path (o, d, invDa), its planes, its segment length
 * and view, copied once from rays[q]; and the state a sample changes (acc, aux, active), kept
 * here and not in rays[q] while the group marches. The loops then load and store each field
 * contiguously (vector loads, and blends for the lanes without a sample), where a field of
 * rays[q] is 29 words from the next ray's: a load there is one per lane, and a store under a
 * condition a branch per lane. The calls that take a McRay get a ray's state copied into
 * rays[q] (mc_march_state_get) and back (mc_march_state_put). */
typedef struct McMarchRays {
    float o[3][MC_MARCH_RAYS], d[3][MC_MARCH_RAYS], view[3][MC_MARCH_RAYS];
    float invDa[MC_MARCH_RAYS], len[MC_MARCH_RAYS];
    int k0[MC_MARCH_RAYS], k1[MC_MARCH_RAYS];
    float acc[4][MC_MARCH_RAYS], aux[4][MC_MARCH_RAYS];
    int active[MC_MARCH_RAYS];
} McMarchRays;

MC_FN void mc_march_state_put(const McRay* r, int q, McMarchRays* m) {
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        m->acc[c][q] = r->acc[c];
        m->aux[c][q] = r->aux[c];
    }
    m->active[q] = r->active;
}

MC_FN void mc_march_state_get(const McMarchRays* m, int q, McRay* r) {
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        r->acc[c] = m->acc[c][q];
        r->aux[c] = m->aux[c][q];
    }
    r->active = m->active[q];
}

/* Ray q as it begins: its fixed fields and its state. */
MC_FN void mc_march_ray_put(const McRay* r, int q, McMarchRays* m) {
    MC_UNROLL
    for (int c = 0; c < 3; ++c) {
        m->o[c][q] = r->o[c];
        m->d[c][q] = r->d[c];
        m->view[c][q] = r->view[c];
    }
    m->invDa[q] = r->invDa;
    m->len[q] = r->len;
    m->k0[q] = r->k0;
    m->k1[q] = r->k1;
    mc_march_state_put(r, q, m);
}

MC_FN void mc_render_march_axis(__global const float* restrict pool,
                                __global const McBrick* restrict bricks,
                                __global const McWork* restrict work,
                                __constant McFrame* frame,
                                __global const float* restrict tf,
                                __global float4* restrict accum,
                                __global uint* restrict counters,
                                __local float* restrict ring,
                                int wFast,
                                int wSlow,
                                __local McMarchShared* shared,
                                const int axis) {
    __local int(*origin)[2] = shared->origin;
    __local int(*extent)[2] = shared->extent;
    __local int* planeRange = shared->planeRange;
#if MC_AO_RADIUS > 0
    /* The extinctions of the ring's voxels, in the same slots after it. */
    __local float* sigmaRing = ring + MC_SLICES_SIGMA * wFast * wSlow;
#endif
#if MC_BILATERAL_RING
    __local float* filtered = ring + MC_SLICES_FILTERED * wFast * wSlow;
    __local int(*filteredWindow)[4] = shared->filteredWindow;
#endif
#if MC_MARCH_SUMS
    __local int* sumsWindow = shared->sumsWindow;
    /* The sums of the current plane along the axis, wFast x wSlow: of the value; of the
     * occlusion; of the gradient (with the derivative's weights, and after it the smoothing's). */
#if MC_VALUE_SUMS
    __local float* sums = ring + MC_SLICES_SUMS * wFast * wSlow;
#endif
#if MC_AO_RADIUS > 0
    __local float* aoSums = ring + MC_SLICES_AO_SUMS * wFast * wSlow;
#endif
#if MC_GRAD_SUMS
    __local float* gradSums = ring + MC_SLICES_GRAD * wFast * wSlow;
#endif
#endif
    const McWork w = work[get_group_id(0)];
    const int lid = (int)get_local_id(0);
    /* Work-items of the group: each marches MC_MARCH_RAYS rays of the tile (pixels
     * lid * MC_MARCH_RAYS + q), so the per-plane work of the group is paid per item, not per ray.
     */
    const int groupSize = (int)get_local_size(0);
    const McBrick b = bricks[w.brick];
    const int step = mc_work_step(w.march);
    const int fastAxis = axis == 0 ? 1 : 0, slowAxis = axis == 2 ? 1 : 2;
    /* The box the brick owns (McBrick). */
    const float lo[3] = {(float)b.ownMin[0], (float)b.ownMin[1], (float)b.ownMin[2]};
    const float hi[3] = {(float)b.ownMax[0], (float)b.ownMax[1], (float)b.ownMax[2]};
    McRay rays[MC_MARCH_RAYS];
    McMarchRays lanes;
    int taken[MC_MARCH_RAYS];
    for (int q = 0; q < MC_MARCH_RAYS; ++q) {
        const int idx = lid * MC_MARCH_RAYS + q;
        const int inTile = idx < frame->tile * frame->tile;
        /* A ray past the tile starts outside the image: inactive. */
        const int px = inTile ? w.tileX + idx % frame->tile : frame->width;
        const int py = inTile ? w.tileY + idx / frame->tile : frame->height;
        mc_ray_begin(frame, accum, px, py, axis, step, lo, hi, &rays[q]);
        mc_march_ray_put(&rays[q], q, &lanes);
        taken[q] = 0;
    }

    const int dim = frame->brickDim;
    __global const float* vox = pool + (ulong)b.slot * (ulong)(dim * dim * dim);
    int stride[3];
    stride[0] = 1;
    stride[1] = dim;
    stride[2] = dim * dim;
    const int sliceSize = wFast * wSlow;

    /* Footprint of the tile on a plane s: p_b(s) = o_b + (s - o_a) * d_b / d_a for the four
     * corner rays (uniform values; every work-item computes the same). */
    float cornerO[4][2], cornerSlope[4][2], cornerOa[4];
    for (int c = 0; c < 4; ++c) {
        float co[3], cd[3];
        mc_frame_ray(frame, w.tileX + (c & 1) * (frame->tile - 1),
                     w.tileY + (c >> 1) * (frame->tile - 1), co, cd);
        cornerOa[c] = co[axis];
        cornerO[c][0] = co[fastAxis];
        cornerO[c][1] = co[slowAxis];
        cornerSlope[c][0] = cd[fastAxis] / cd[axis];
        cornerSlope[c][1] = cd[slowAxis] / cd[axis];
    }
    /* Block coordinates: voxel v (relative to O) sits at v - (lo - LO). */
    const int blockLo[3] = {b.coreMin[0] - MC_FILTER_LO, b.coreMin[1] - MC_FILTER_LO,
                            b.coreMin[2] - MC_FILTER_LO};
    const int wSize[2] = {wFast, wSlow};
    const int ab[2] = {fastAxis, slowAxis};
    /* The voxels the taps of the owned samples can reach, in block coordinates along the fast
     * and slow axes: [ownMin - LO, ownMax - 1 + HI] relative to blockLo. Windows are clipped to
     * them (within the block; narrower where the brick owns only part of its core). */
    int tapFirst[2], tapLast[2];
    for (int q = 0; q < 2; ++q) {
        tapFirst[q] = b.ownMin[ab[q]] - b.coreMin[ab[q]];
        tapLast[q] = b.ownMax[ab[q]] - 1 + MC_FILTER_HI + MC_FILTER_LO - b.coreMin[ab[q]];
    }

    /* The planes the group marches over: the union of its rays' ranges (a local reduction),
     * so that no slice is loaded for planes where no ray of the tile is inside the brick. */
    if (lid == 0) {
        planeRange[0] = INT_MAX;
        planeRange[1] = INT_MIN;
        shared->live[0] = 1;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    for (int q = 0; q < MC_MARCH_RAYS; ++q) {
        if (rays[q].active) {
            atomic_min(&planeRange[0], rays[q].k0);
            atomic_max(&planeRange[1], rays[q].k1);
        }
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    const int kA = planeRange[0], kB = planeRange[1];
    const int count = kB >= kA ? kB - kA + 1 : 0;
    /* Slices (block index along the axis) held by the ring: [ringLo, ringHi]. */
    int ringLo = 1 << 30, ringHi = -(1 << 30);
#if MC_BILATERAL_RING
    /* Filtered slices held: [filteredLo, filteredHi]. */
    int filteredLo = 1 << 30, filteredHi = -(1 << 30);
#endif
    uint reads = 0;
    /* The group leaves when none of its rays has samples left (stopped rays, or all past their
     * planes): no more loads or sums for it. The flag of plane i is set by the samples of plane
     * i - 1 and read after the barrier that ends that plane, so the exit is uniform. */
    for (int i = 0; i < count && shared->live[i & 1]; ++i) {
        const int k = step > 0 ? kA + i : kB - i;
        const float s = frame->c0 + (float)k * frame->dz;
        /* Slices the plane's taps need, clamped to the block. */
        const int j0 = (int)floor(s) - MC_FILTER_LO - blockLo[axis];
        const int jLo = max(j0, 0), jHi = min(j0 + MC_FILTER_N - 1, dim - 1);
        /* The windows of the entering slices are uniform: one work-item computes them (a CPU
         * device runs this region once per work-item, so every redundant copy would cost). */
        if (lid == 0) {
            /* Everyone has read live[(i + 1) & 1] for plane i - 1: clear it for the samples of
             * this plane to set. */
            shared->live[(i + 1) & 1] = 0;
            for (int j = jLo; j <= jHi; ++j) {
                if (j >= ringLo && j <= ringHi)
                    continue; /* already in the ring */
                const int slot = j % MC_FILTER_N;
                /* Planes that use slice j: floor(s') in [j - HI, j + LO] (block coords along
                 * a). The footprint of the corner rays over those planes, grown by the support
                 * and clipped to the owned samples' taps, is the part of the window that is
                 * loaded. (A ray whose taps rounding puts a voxel outside reads them from global
                 * memory.) */
                const float sLo = (float)(j + blockLo[axis] - MC_FILTER_HI);
                const float sHi = (float)(j + blockLo[axis] + MC_FILTER_LO + 1);
                for (int q = 0; q < 2; ++q) {
                    float mn = INFINITY, mx = -INFINITY;
                    for (int c = 0; c < 4; ++c) {
                        const float pLo = cornerO[c][q] + (sLo - cornerOa[c]) * cornerSlope[c][q];
                        const float pHi = cornerO[c][q] + (sHi - cornerOa[c]) * cornerSlope[c][q];
                        mn = fmin(mn, fmin(pLo, pHi));
                        mx = fmax(mx, fmax(pLo, pHi));
                    }
                    const int first =
                        max((int)floor(mn) - MC_FILTER_LO - blockLo[ab[q]], tapFirst[q]);
                    const int last =
                        min((int)floor(mx) + MC_FILTER_HI - blockLo[ab[q]], tapLast[q]);
                    const int org = min(first, max(dim - wSize[q], 0));
                    origin[slot][q] = org;
                    extent[slot][q] = clamp(last - org + 1, 0, wSize[q]);
                }
            }
#if MC_BILATERAL_RING
            /* The filtered slices the plane's cell corners use, j0 + LO and the next (whose
             * three slices of neighbours the ring holds now): each one's window is where the
             * neighbourhood is in all three slices' windows. */
            for (int j = j0 + MC_FILTER_LO; j <= j0 + MC_FILTER_LO + 1; ++j) {
                if (j < 1 || j > dim - 2 || (j >= filteredLo && j <= filteredHi))
                    continue;
                for (int q = 0; q < 2; ++q) {
                    int first = 0, last = dim - 1;
                    for (int d = -1; d <= 1; ++d) {
                        const int slot = (j + d) % MC_FILTER_N;
                        first = max(first, origin[slot][q] + 1);
                        last = min(last, origin[slot][q] + extent[slot][q] - 2);
                    }
                    filteredWindow[j % MC_FILTER_N][q] = first;
                    filteredWindow[j % MC_FILTER_N][2 + q] = max(last - first + 1, 0);
                }
            }
#endif
#if MC_MARCH_SUMS
            /* The window of the plane's sums: the corner rays' footprint on this plane grown
             * by the support, within the window of every slice it sums over. Empty where the
             * plane's taps leave the block (no ray of the brick samples it). */
            for (int q = 0; q < 2; ++q) {
                int first = 0, last = -1;
                if (jLo == j0 && jHi == j0 + MC_FILTER_N - 1) {
                    float mn = INFINITY, mx = -INFINITY;
                    for (int c = 0; c < 4; ++c) {
                        const float pc = cornerO[c][q] + (s - cornerOa[c]) * cornerSlope[c][q];
                        mn = fmin(mn, pc);
                        mx = fmax(mx, pc);
                    }
                    first = max((int)floor(mn) - MC_FILTER_LO - blockLo[ab[q]], tapFirst[q]);
                    last = min((int)floor(mx) + MC_FILTER_HI - blockLo[ab[q]], tapLast[q]);
                    for (int t = 0; t < MC_FILTER_N; ++t) {
                        const int slot = (j0 + t) % MC_FILTER_N;
                        first = max(first, origin[slot][q]);
                        last = min(last, origin[slot][q] + extent[slot][q] - 1);
                    }
                }
                sumsWindow[q] = first;
                sumsWindow[2 + q] = max(last - first + 1, 0);
            }
#endif
        }
        barrier(CLK_LOCAL_MEM_FENCE); /* the windows are set */
        for (int j = jLo; j <= jHi; ++j) {
            if (j >= ringLo && j <= ringHi)
                continue;
            const int slot = j % MC_FILTER_N;
            const int org[2] = {origin[slot][0], origin[slot][1]};
            const int ext0 = extent[slot][0];
            __local float* dst = ring + slot * sliceSize;
            const int base =
                j * stride[axis] + org[0] * stride[fastAxis] + org[1] * stride[slowAxis];
#if MC_ROW_COPIES
            /* Row es of the window to work-item es % groupSize: one inner loop a row. */
            const int sf = stride[fastAxis], ss = stride[slowAxis];
            for (int es = lid; es < extent[slot][1]; es += groupSize) {
                __local float* row = dst + es * wFast;
                __global const float* src = vox + base + es * ss;
                MC_ALONG_ROW
                for (int ef = 0; ef < ext0; ++ef)
                    row[ef] = src[ef * sf];
#if MC_AO_RADIUS > 0
                __local float* sigmaRow = sigmaRing + slot * sliceSize + es * wFast;
                MC_ALONG_ROW
                for (int ef = 0; ef < ext0; ++ef) {
                    sigmaRow[ef] =
                        mc_tf_sigma(tf, frame->tfLo, frame->tfScale, frame->tfSize, row[ef]);
                }
#endif
                reads += (uint)ext0;
            }
#else
            const int loadSize = ext0 * extent[slot][1];
            if (loadSize > 0) {
                /* Element e = lid + i groupSize at (e % ext0, e / ext0), stepped without a
                 * division per element. */
                const int df = groupSize % ext0, ds = groupSize / ext0;
                int ef = lid % ext0, es = lid / ext0;
                for (int e = lid; e < loadSize; e += groupSize) {
                    const float v = vox[base + ef * stride[fastAxis] + es * stride[slowAxis]];
                    dst[es * wFast + ef] = v;
#if MC_AO_RADIUS > 0
                    sigmaRing[slot * sliceSize + es * wFast + ef] =
                        mc_tf_sigma(tf, frame->tfLo, frame->tfScale, frame->tfSize, v);
#endif
                    ef += df;
                    es += ds;
                    if (ef >= ext0) {
                        ef -= ext0;
                        ++es;
                    }
                }
            }
            reads += (uint)((loadSize - lid + groupSize - 1) / groupSize);
#endif
        }
        if (jLo <= jHi) { /* the ring now holds exactly the slices this plane needs */
            ringLo = jLo;
            ringHi = jHi;
        }
        barrier(CLK_LOCAL_MEM_FENCE); /* the entering slices are in */

#if MC_MARCH_SUMS
        /* The plane's sums along the axis, once for the tile: every sample on the plane shares
         * the axis weights (its coordinate along the axis is the plane), and its value,
         * occlusion and gradient are 2D sums of these over the other two axes, in the order of
         * mc_separable_sum. Each component's slices start where its taps do among the plane's
         * MC_FILTER_N (at LO minus its own lo). */
        const int sumsOrg[2] = {sumsWindow[0], sumsWindow[1]};
        const int sumsExt[2] = {sumsWindow[2], sumsWindow[3]};
        if (sumsExt[0] * sumsExt[1] > 0) {
#if MC_VALUE_SUMS
            float wa[MC_VALUE_N];
            mc_plane_weights(s - floor(s), wa);
            mc_plane_sums(ring, origin, sliceSize, wFast, j0 + MC_FILTER_LO - MC_VALUE_LO,
                          MC_VALUE_N, wa, sumsOrg, sumsExt, lid, groupSize, sums);
#endif
#if MC_AO_RADIUS > 0
            /* Of the extinctions. */
            float wo[MC_AO_N];
            mc_ao_weights(s - floor(s), MC_AO_RADIUS, wo);
            mc_plane_sums(sigmaRing, origin, sliceSize, wFast, j0 + MC_FILTER_LO - MC_AO_RADIUS,
                          MC_AO_N, wo, sumsOrg, sumsExt, lid, groupSize, aoSums);
#endif
#if MC_GRAD_SUMS
            float wd[MC_GRAD_N], ws[MC_GRAD_N];
            mc_gradient_weights(MC_GRADIENT, s - floor(s), wd, ws);
            const int gradFirst = j0 + MC_FILTER_LO - MC_GRAD_LO;
            mc_plane_sums(ring, origin, sliceSize, wFast, gradFirst, MC_GRAD_N, wd, sumsOrg,
                          sumsExt, lid, groupSize, gradSums);
            mc_plane_sums(ring, origin, sliceSize, wFast, gradFirst, MC_GRAD_N, ws, sumsOrg,
                          sumsExt, lid, groupSize, gradSums + sliceSize);
#endif
        }
#endif
#if MC_BILATERAL_RING
        /* The filtered slices that enter, their rows (or elements) shared out over the group as
         * the copies are. */
        for (int j = j0 + MC_FILTER_LO; j <= j0 + MC_FILTER_LO + 1; ++j) {
            if (j < 1 || j > dim - 2 || (j >= filteredLo && j <= filteredHi))
                continue;
            const int slot = j % MC_FILTER_N;
            const int fo = filteredWindow[slot][0], so = filteredWindow[slot][1];
            const int fe = filteredWindow[slot][2], se = filteredWindow[slot][3];
            __local float* dst = filtered + slot * sliceSize;
            const float rangeK = frame->shading.bilateralRangeK;
#if MC_ROW_COPIES
            for (int es = lid; es < se; es += groupSize) {
                for (int ef = 0; ef < fe; ++ef) {
                    dst[es * wFast + ef] =
                        mc_bilateral_from_ring(ring, origin, sliceSize, wFast, j, fo + ef, so + es,
                                               axis, fastAxis, slowAxis, rangeK);
                }
            }
#else
            for (int e = lid; e < fe * se; e += groupSize) {
                const int ef = e % fe, es = e / fe;
                dst[es * wFast + ef] =
                    mc_bilateral_from_ring(ring, origin, sliceSize, wFast, j, fo + ef, so + es,
                                           axis, fastAxis, slowAxis, rangeK);
            }
#endif
        }
        filteredLo = j0 + MC_FILTER_LO;
        filteredHi = j0 + MC_FILTER_LO + 1;
#endif
#if MC_MARCH_SUMS || MC_BILATERAL_RING
        barrier(CLK_LOCAL_MEM_FENCE); /* the plane's sums and filtered slices are in */
#endif

        /* The plane's samples in passes over the work-item's rays, the first two straight-line
         * code that a CPU compiler vectorises across rays (MC_ACROSS_RAYS): each sample this
         * brick owns, from the plane's sums (its value, occlusion and gradient) or the filtered
         * slices (the bilateral value); its dvr shading; then, one ray at a time, the other modes
         * and the samples whose taps the windows miss (only by rounding), from global memory. The
         * samples and their order along each ray are those of the other paths: a ray has at most
         * one sample on a plane. */
        float value[MC_MARCH_RAYS], depth[MC_MARCH_RAYS];
        /* The occlusion factor and gradient from the sums, a field an array over the rays, as
         * in McMarchRays (in an array of McFromSums the four stores of a ray are merged into a
         * vector store, which keeps the loop from being vectorised). */
        float givenAo[MC_MARCH_RAYS], givenG[3][MC_MARCH_RAYS];
        float looked[4][MC_MARCH_RAYS]; /* the transfer function's r, g, b, sigma of value */
        int source[MC_MARCH_RAYS];      /* 0 no sample here, 1 the sums, 2 global memory */
#if MC_MARCH_SUMS
        /* The sums' window relative to O, as scalars: uniform across the loop. */
        const int winFast = b.coreMin[fastAxis] + sumsOrg[0];
        const int winSlow = b.coreMin[slowAxis] + sumsOrg[1];
        const int extFast = sumsExt[0], extSlow = sumsExt[1];
#endif
        MC_ACROSS_RAYS
        for (int q = 0; q < MC_MARCH_RAYS; ++q) {
            const float o[3] = {lanes.o[0][q], lanes.o[1][q], lanes.o[2][q]};
            const float d[3] = {lanes.d[0][q], lanes.d[1][q], lanes.d[2][q]};
            float p[3], t;
            const int owned = lanes.active[q] & (k >= lanes.k0[q]) & (k <= lanes.k1[q]) &
                              mc_owns(frame, o, d, lanes.invDa[q], axis, k, lo, hi, p, &t);
            /* A ray without a sample here takes the corner of the owned box instead of its
             * position (which may not be finite), so that every lane's cell is a valid integer. */
            float at[3], cell[3], frac[3];
            MC_UNROLL
            for (int a = 0; a < 3; ++a)
                at[a] = owned ? p[a] : lo[a];
            mc_cell(at, cell, frac);
            /* Along the sampling, fast and slow axes, as selects on the axis (a constant in
             * each copy of this function, so they fold). */
            const float fracFast = axis == 0 ? frac[1] : frac[0];
            const float fracSlow = axis == 2 ? frac[1] : frac[2];
            const int cellFast = (int)(axis == 0 ? cell[1] : cell[0]);
            const int cellSlow = (int)(axis == 2 ? cell[1] : cell[2]);
            int inWindow = 1;
#if MC_MARCH_SUMS
            /* First tap (block coordinate cell - coreMin) relative to the sums' window along
             * the fast and slow axes. */
            const int uf = cellFast - winFast, us = cellSlow - winSlow;
            inWindow = (uf >= 0) & (uf + MC_FILTER_N <= extFast) & (us >= 0) &
                       (us + MC_FILTER_N <= extSlow);
            /* A ray outside reads the window's first taps (the window is at least N x N), so
             * that every lane's loads stay in bounds; what it reads is not used. */
            const int row0 = inWindow ? us * wFast + uf : 0;
#endif
#if MC_VALUE_SUMS
            float wu[MC_VALUE_N], wv[MC_VALUE_N];
            mc_plane_weights(fracFast, wu);
            mc_plane_weights(fracSlow, wv);
            const int vo = MC_FILTER_LO - MC_VALUE_LO;
            value[q] = mc_window_sum(sums + row0 + vo * wFast + vo, wFast, MC_VALUE_N, wu, wv);
#else
            /* The bilateral value: the cell's corners in the filtered slices (block coordinates
             * cj along the axis, cf and cs across), interpolated in the order of
             * mc_trilinear_eval (separable_shared.h): the corners laid out axis fastest, then
             * the fast axis, then the slow, and summed in that order. */
            const float fracAxis = axis == 0 ? frac[0] : (axis == 1 ? frac[1] : frac[2]);
            const int cellAxis = (int)(axis == 0 ? cell[0] : (axis == 1 ? cell[1] : cell[2]));
            const int cj = cellAxis - blockLo[axis];
            const int cf = cellFast - blockLo[fastAxis], cs = cellSlow - blockLo[slowAxis];
            inWindow &= (cj >= 1) & (cj + 1 <= dim - 2);
            /* Slices cj and cj + 1: their slots, and the corners' first address in each. */
            const int slot0 = (inWindow ? cj : 0) % MC_FILTER_N;
            const int slot1 = (inWindow ? cj + 1 : 1) % MC_FILTER_N;
            __local const int* win0 = filteredWindow[slot0];
            __local const int* win1 = filteredWindow[slot1];
            inWindow &= (cf >= win0[0]) & (cf + 2 <= win0[0] + win0[2]) & (cs >= win0[1]) &
                        (cs + 2 <= win0[1] + win0[3]) & (cf >= win1[0]) &
                        (cf + 2 <= win1[0] + win1[2]) & (cs >= win1[1]) &
                        (cs + 2 <= win1[1] + win1[3]);
            const int base0 =
                slot0 * sliceSize + (inWindow ? (cs - win0[1]) * wFast + (cf - win0[0]) : 0);
            const int base1 =
                slot1 * sliceSize + (inWindow ? (cs - win1[1]) * wFast + (cf - win1[0]) : 0);
            float corner[8];
            MC_UNROLL
            for (int c = 0; c < 4; ++c) {
                const int e = (c >> 1) * wFast + (c & 1);
                corner[2 * c] = filtered[base0 + e];
                corner[2 * c + 1] = filtered[base1 + e];
            }
            float wa[2], wu[2], wv[2];
            mc_trilinear_weights(fracAxis, wa);
            mc_trilinear_weights(fracFast, wu);
            mc_trilinear_weights(fracSlow, wv);
            value[q] = mc_separable_sum(corner, 0, 2, 1, 2, 4, wa, wu, wv);
#endif
#if MC_AO_RADIUS > 0
            float au[MC_AO_N], av[MC_AO_N];
            mc_ao_weights(fracFast, MC_AO_RADIUS, au);
            mc_ao_weights(fracSlow, MC_AO_RADIUS, av);
            const int ao = MC_FILTER_LO - MC_AO_RADIUS;
            givenAo[q] =
                mc_ao_factor(mc_window_sum(aoSums + row0 + ao * wFast + ao, wFast, MC_AO_N, au, av),
                             MC_AO_RADIUS, frame->shading.aoStrength);
#else
            givenAo[q] = 1.0f;
#endif
#if MC_GRAD_SUMS
            /* Component a: the derivative's weights along axis a, the smoothing's along the
             * others (mc_gradient_eval). */
            float du[MC_GRAD_N], su[MC_GRAD_N], dv[MC_GRAD_N], sv[MC_GRAD_N];
            mc_gradient_weights(MC_GRADIENT, fracFast, du, su);
            mc_gradient_weights(MC_GRADIENT, fracSlow, dv, sv);
            const int go = MC_FILTER_LO - MC_GRAD_LO;
            __local const float* dRow = gradSums + row0 + go * wFast + go;
            __local const float* sRow = dRow + sliceSize;
            const float gAxis = mc_window_sum(dRow, wFast, MC_GRAD_N, su, sv);
            const float gFast = mc_window_sum(sRow, wFast, MC_GRAD_N, du, sv);
            const float gSlow = mc_window_sum(sRow, wFast, MC_GRAD_N, su, dv);
            givenG[0][q] = axis == 0 ? gAxis : gFast;
            givenG[1][q] = axis == 1 ? gAxis : (axis == 0 ? gFast : gSlow);
            givenG[2][q] = axis == 2 ? gAxis : gSlow;
#else
            givenG[0][q] = givenG[1][q] = givenG[2][q] = 0.0f;
#endif
            /* The transfer function here, where every lane runs, and not in the dvr pass:
             * there the loads from the table would be under each lane's condition, a branch per
             * lane. A lane without a sample looks up a value that is not used (any value, NaN
             * included, gives an entry of the table). */
            float rgbs[4];
            mc_tf_lookup(tf, frame->tfLo, frame->tfScale, frame->tfSize, value[q], rgbs);
            MC_UNROLL
            for (int c = 0; c < 4; ++c)
                looked[c][q] = rgbs[c];
            depth[q] = t;
            source[q] = owned ? (inWindow ? 1 : 2) : 0;
            taken[q] += owned;
        }
        const int dvr = frame->mode == MC_MODE_DVR;
        if (dvr) {
            /* The taps are not read (value stands in): the sums gave the rest. */
            MC_ACROSS_RAYS
            for (int q = 0; q < MC_MARCH_RAYS; ++q) {
                if (source[q] != 1)
                    continue;
                float acc[4], aux[4];
                MC_UNROLL
                for (int c = 0; c < 4; ++c) {
                    acc[c] = lanes.acc[c][q];
                    aux[c] = lanes.aux[c][q];
                }
                int active = lanes.active[q];
                const float view[3] = {lanes.view[0][q], lanes.view[1][q], lanes.view[2][q]};
                float rgbs[4] = {looked[0][q], looked[1][q], looked[2][q], looked[3][q]};
                const McFromSums given = {givenAo[q], {givenG[0][q], givenG[1][q], givenG[2][q]}};
                mc_sample_shade(frame, tf, &value[q], &given, &value[q], view, axis, rgbs);
                mc_dvr_composite(frame, rgbs, depth[q], lanes.len[q], acc, aux, &active);
                MC_UNROLL
                for (int c = 0; c < 4; ++c) {
                    lanes.acc[c][q] = acc[c];
                    lanes.aux[c][q] = aux[c];
                }
                lanes.active[q] = active;
            }
        }
        /* In dvr, the rest is only the samples from global memory: mostly none. */
        int scalarSamples = !dvr;
        MC_ACROSS_RAYS
        for (int q = 0; q < MC_MARCH_RAYS; ++q)
            scalarSamples |= source[q] == 2;
        for (int q = 0; q < MC_MARCH_RAYS && scalarSamples; ++q) {
            if (source[q] == 0 || (source[q] == 1 && dvr))
                continue;
            McRay* r = &rays[q];
            mc_march_state_get(&lanes, q, r);
            float p[3], cell[3], frac[3];
            const float t = mc_sample_position(frame, r->o, r->d, r->invDa, axis, k, p);
            if (source[q] == 2) {
                float taps[MC_TAPS];
                mc_cell(p, cell, frac);
                mc_gather_global(vox, dim, cell, b.coreMin, taps, axis);
                reads += MC_TAPS;
                const float v = mc_sample_value(frame, taps, frac, axis);
                mc_ray_shade(frame, tf, vox, dim, b.coreMin, v, taps, 0, frac, p, t, k, r);
            } else {
                const McFromSums given = {givenAo[q], {givenG[0][q], givenG[1][q], givenG[2][q]}};
                mc_ray_shade(frame, tf, vox, dim, b.coreMin, value[q], &value[q], &given, &value[q],
                             p, t, k, r);
            }
            mc_march_state_put(r, q, &lanes);
        }
        int anyLive = 0;
        MC_ACROSS_RAYS
        for (int q = 0; q < MC_MARCH_RAYS; ++q)
            anyLive |= lanes.active[q] & (step > 0 ? k < lanes.k1[q] : k > lanes.k0[q]);
        if (anyLive)
            shared->live[(i + 1) & 1] = 1; /* some ray has planes left */
        barrier(CLK_LOCAL_MEM_FENCE); /* everyone is done with the slots and has set the flag */
    }
    for (int q = 0; q < MC_MARCH_RAYS; ++q) {
        mc_march_state_get(&lanes, q, &rays[q]);
        mc_iso_leave(frame, vox, dim, b.coreMin, &rays[q]);
        /* The group's loads are counted once, with the first ray. */
        mc_ray_end(accum, counters, &rays[q], taken[q], q == 0 ? reads : 0u);
    }
}

__kernel void mc_render_march(__global const float* restrict pool,
                              __global const McBrick* restrict bricks,
                              __global const McWork* restrict work,
                              __constant McFrame* frame,
                              __global const float* restrict tf,
                              __global float4* restrict accum,
                              __global uint* restrict counters,
                              __local float* restrict ring,
                              int wFast,
                              int wSlow) {
    __local McMarchShared shared;
    const int axis = mc_work_axis(work[get_group_id(0)].march);
#if MC_MARCH_AXIS_COPIES
    /* One copy per sampling axis: the axis and everything that depends on it (tap order,
     * strides, which coordinate is fast) are then constants. With the axis known only at run
     * time, the selects of the loops over rays were merged into short vector operations
     * before those loops were vectorised, and a loop holding one is not vectorised: the
     * occlusion, bilateral and gradient programs marched ray by ray (docs/BENCHMARKS.md). */
    if (axis == 0)
        mc_render_march_axis(pool, bricks, work, frame, tf, accum, counters, ring, wFast, wSlow,
                             &shared, 0);
    else if (axis == 1)
        mc_render_march_axis(pool, bricks, work, frame, tf, accum, counters, ring, wFast, wSlow,
                             &shared, 1);
    else
        mc_render_march_axis(pool, bricks, work, frame, tf, accum, counters, ring, wFast, wSlow,
                             &shared, 2);
#else
    mc_render_march_axis(pool, bricks, work, frame, tf, accum, counters, ring, wFast, wSlow,
                         &shared, axis);
#endif
}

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

/* Occlusion between layers: one work-item per screen tile of `frame->tile` pixels writes 1
 * when every ray of the tile has stopped (its optical depth passed tauMax), so the host can
 * leave out the tiles, bricks, uploads and launches behind it. A stopped ray takes no further
 * samples, so leaving those tiles out does not change the image. */
__kernel void mc_stopped_tiles(__global const float4* restrict accum,
                               __constant McFrame* frame,
                               int tilesX,
                               int tilesY,
                               __global uchar* restrict stopped) {
    const int t = (int)get_global_id(0);
    if (t >= tilesX * tilesY)
        return;
    const int tile = frame->tile;
    const int x0 = (t % tilesX) * tile, y0 = (t / tilesX) * tile;
    const int x1 = min(x0 + tile, frame->width), y1 = min(y0 + tile, frame->height);
    uchar all = 1;
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            if (!(accum[2 * (y * frame->width + x)].w > frame->tauMax))
                all = 0;
        }
    }
    stopped[t] = all;
}
