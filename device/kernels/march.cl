/* The march path: lockstep plus the marching cache in __local memory. Part of
 * device/kernels/raycast.cl. */
#ifndef MC_FILTER_N
#error "a part of device/kernels/raycast.cl: include it from there, after the shared headers"
#endif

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
 * groups of every launch of this program; the probes, which launch no march, leave it out). */
#ifndef MC_MARCH_RAYS
#define MC_MARCH_RAYS 1
#endif

/* A march work-item with many rays runs on a CPU device (device::marchRaysPerItem), whose
 * compiler vectorises only innermost loops and, in PoCL, not the loops over work-items of these
 * kernels (docs/BENCHMARKS.md). Its own loops over rays carry no dependence from one ray to the
 * next (each touches its own ray; the ring, sums and table are only read), which is what the
 * pragma asserts, and are written as straight-line code so that they vectorise across rays,
 * sixteen float lanes (AVX-512; two halves on narrower vector units). */
/* In some variants (trilinear with plane sums among them) clang cannot widen the two loops
 * that sample and shade, and says so with a warning per axis copy, which a driver prints to the
 * user's terminal on every cold build. The request stays (other variants are widened); the
 * warning is silenced, as it changes nothing in the code. */
#ifdef __clang__
#pragma clang diagnostic ignored "-Wpass-failed"
#endif
#if MC_MARCH_RAYS >= 16
#define MC_ACROSS_RAYS _Pragma("clang loop vectorize(assume_safety) vectorize_width(16)")
#else
#define MC_ACROSS_RAYS
#endif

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
