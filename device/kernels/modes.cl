/* The frame's modes (McFrame.mode, device/frame_shared.h): one sample of emission-absorption
 * (dvr), maximum intensity (mip) or first isosurface hit (iso) on a ray, from its value and
 * taps, and the sample of the direct and lockstep paths from global memory. Part of
 * device/kernels/raycast.cl. */
#ifndef MC_FILTER_N
#error "a part of device/kernels/raycast.cl: include it from there, after the shared headers"
#endif

/* The gradient of the previous sample of an iso ray (plane aux[0], taken in this brick), from
 * its taps in global memory: the same taps, whichever path gathered them first. */
MC_COLD_FN void mc_iso_previous_gradient(__constant const McFrame* f,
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

/* The hit of an iso sample (mc_ray_iso) at plane k (position p, depth t): the crossing is
 * placed between the previous sample and this one by linear interpolation of their values
 * (mc_iso_weight), with the gradient interpolated alike, shaded, and the ray stops.
 *
 * Gradients are evaluated only where needed: at the hit, and for the previous sample either
 * now (taken in this brick: its taps are here) or, when it was the last sample the ray took in
 * an earlier brick, when the ray left that brick (mc_iso_leave keeps it in acc). When the
 * previous plane's sample was not taken at all (it lies in no brick, so all its taps are the
 * background) it is evaluated from background taps, exactly as a brick holding it would have.
 * So the hit does not depend on the bricks. fromSums: as for mc_sample_rgbs (its gradient, which
 * is the one of the taps). */
MC_COLD_FN void mc_iso_hit(__constant const McFrame* f,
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
        /* Unrolled, so that the filters read constants: a private array indexed in a loop is
         * kept in memory, on a GPU off chip (the stack of docs/BENCHMARKS.md, GPU resources). */
        MC_UNROLL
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

/* One sample of iso mode at plane k: outside the surface it becomes the previous sample;
 * inside, it is the hit (mc_iso_hit). */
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
    mc_iso_hit(f, tf, vox, dim, lo, v, taps, fromSums, frac, p, t, k, r);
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

/* One sample from taps in global memory, as the direct and lockstep paths take every sample;
 * axis is r->axis (a constant where the caller has one). */
MC_FN void mc_ray_sample_global(__constant const McFrame* f,
                                __global const float* tf,
                                __global const float* restrict vox,
                                int dim,
                                const int* lo,
                                const float* p,
                                float t,
                                int k,
                                int axis,
                                McRay* r) {
    float cell[3], frac[3], taps[MC_TAPS];
    mc_cell(p, cell, frac);
    mc_gather_global(vox, dim, cell, lo, taps, axis);
    const float v = mc_sample_value(f, taps, frac, axis);
    mc_ray_shade(f, tf, vox, dim, lo, v, taps, 0, frac, p, t, k, r);
}
