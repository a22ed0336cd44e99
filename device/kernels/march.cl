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
 * MC_ACROSS_WIDTH float lanes: the device's native vector width (device::acrossRaysWidth). */
/* In some variants (trilinear with plane sums among them) clang cannot widen the two loops
 * that sample and shade, and says so with a warning per axis copy, which a driver prints to the
 * user's terminal on every cold build. The request stays (other variants are widened); the
 * warning is silenced, as it changes nothing in the code. */
#ifdef __clang__
#pragma clang diagnostic ignored "-Wpass-failed"
#endif
#ifndef MC_ACROSS_WIDTH
#define MC_ACROSS_WIDTH 16
#endif
#define MC_PRAGMA_TEXT(x) _Pragma(#x)
#define MC_PRAGMA(x) MC_PRAGMA_TEXT(x)
#if MC_MARCH_RAYS >= 16
#define MC_ACROSS_RAYS MC_PRAGMA(clang loop vectorize(assume_safety) vectorize_width(MC_ACROSS_WIDTH))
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

/* The footprint of a tile's four corner rays, which bound all its rays: on a plane s along the
 * axis, corner c is at o[c][q] + (s - oa[c]) * slope[c][q] along the fast (q = 0) and slow
 * (q = 1) axes; and the block coordinates the taps of the owned samples can reach along them,
 * [tapFirst, tapLast] (mc_march_footprint). */
typedef struct McMarchFootprint {
    float o[4][2], slope[4][2], oa[4];
    int tapFirst[2], tapLast[2];
} McMarchFootprint;

/* The march kernel's own __local state (declared in the kernel, as OpenCL requires). */
typedef struct McMarchShared {
    /* Written and read by work-item 0 alone, which sets the windows: here rather than in every
     * work-item's registers (or, where a compiler does not keep them there, its stack), since
     * the others never use it. */
    McMarchFootprint footprint;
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
    /* Loops over the slices bounded by MC_FILTER_N (>= count), so that slotBase and wa are read
     * at constant indices (base/cl_compat.h, MC_UNROLL_BOUND). */
    MC_UNROLL
    for (int t = 0; t < MC_FILTER_N; ++t) {
        if (t < count) {
            const int slot = (jFirst + t) % MC_FILTER_N;
            slotBase[t] = slot * sliceSize - origin[slot][0] - origin[slot][1] * wFast;
        }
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
        for (int t = 0; t < MC_FILTER_N; ++t) {
            if (t < count)
                line = mc_fma(wa[t], src[slotBase[t] + at], line);
        }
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

/* A sample's sum over its m x m window of a plane's sums (the window's first tap at base[first],
 * rows wFast apart), weights wu along the fast axis and wv along the slow: the outer two loops
 * of mc_separable_sum, in their order. Each tap is read as (base + its offset)[first]: where the
 * loop over rays is vectorised, base and the offsets are the same in every lane and first is
 * each ray's, so a tap's loads are a gather with one base address and 32-bit indices; with the
 * offsets added to each ray's own address, they were gathers of 64-bit addresses, two a vector
 * on AVX-512 (docs/BENCHMARKS.md). */
MC_FN float mc_window_sum(__local const float* base,
                          int first,
                          int wFast,
                          const int m,
                          const float* wu,
                          const float* wv) {
    float sum = 0.0f;
    /* Loops bounded by MC_FILTER_N (>= m), as in mc_plane_sums. */
    MC_UNROLL
    for (int iv = 0; iv < MC_FILTER_N; ++iv) {
        if (iv < m) {
            float plane = 0.0f;
            MC_UNROLL
            for (int iu = 0; iu < MC_FILTER_N; ++iu) {
                if (iu < m)
                    plane = mc_fma(wu[iu], (base + iv * wFast + iu)[first], plane);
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
    MC_UNROLL
    for (int z = 0; z < 3; ++z) {
        MC_UNROLL
        for (int y = 0; y < 3; ++y) {
            MC_UNROLL
            for (int x = 0; x < 3; ++x) {
                int d[3];
                d[0] = x - 1;
                d[1] = y - 1;
                d[2] = z - 1;
                const int slot = (j + mc_axis_i(d, axis)) % MC_FILTER_N;
                taps[(z * 3 + y) * 3 + x] =
                    ring[slot * sliceSize +
                         (sl + mc_axis_i(d, slowAxis) - origin[slot][1]) * wFast +
                         (f + mc_axis_i(d, fastAxis) - origin[slot][0])];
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

/* Ray q's state in m set to acc, aux and active. */
MC_FN void mc_march_state_set(
    McMarchRays* m, int q, const float* acc, const float* aux, int active) {
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        m->acc[c][q] = acc[c];
        m->aux[c][q] = aux[c];
    }
    m->active[q] = active;
}

MC_FN void mc_march_state_put(const McRay* r, int q, McMarchRays* m) {
    mc_march_state_set(m, q, r->acc, r->aux, r->active);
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

/* Ray q as mc_ray_begin set it up, from its fields in m (the inverse of mc_march_ray_put). */
MC_FN void mc_march_ray_get(const McMarchRays* m, int q, int axis, int pixel, McRay* r) {
    MC_UNROLL
    for (int c = 0; c < 3; ++c) {
        r->o[c] = m->o[c][q];
        r->d[c] = m->d[c][q];
        r->view[c] = m->view[c][q];
    }
    r->invDa = m->invDa[q];
    r->len = m->len[q];
    r->k0 = m->k0[q];
    r->k1 = m->k1[q];
    r->axis = axis;
    r->step = mc_ray_step(r->invDa);
    r->pixel = pixel;
    r->prevHere = 0;
    r->reads = 0;
    mc_march_state_get(m, q, r);
}

/* The march's __local slices, the parts of the one `ring` argument (MC_SLICES_*): the taps,
 * and where the program has them the extinctions, the plane sums and the filtered slices;
 * each wFast x wSlow. */
typedef struct McMarchRing {
    __local float* taps;
    int wFast, wSlow, sliceSize;
#if MC_AO_RADIUS > 0
    __local float* sigma; /* the extinctions of the ring's voxels, in the same slots after it */
#endif
#if MC_BILATERAL_RING
    __local float* filtered;
#endif
    /* The sums of the current plane along the axis: of the value; of the occlusion; of the
     * gradient (with the derivative's weights, and after it the smoothing's). */
#if MC_VALUE_SUMS
    __local float* sums;
#endif
#if MC_AO_RADIUS > 0
    __local float* aoSums;
#endif
#if MC_GRAD_SUMS
    __local float* gradSums;
#endif
} McMarchRing;

MC_FN void mc_march_ring(__local float* restrict ring, int wFast, int wSlow, McMarchRing* m) {
    m->taps = ring;
    m->wFast = wFast;
    m->wSlow = wSlow;
    m->sliceSize = wFast * wSlow;
#if MC_AO_RADIUS > 0
    m->sigma = ring + MC_SLICES_SIGMA * wFast * wSlow;
#endif
#if MC_BILATERAL_RING
    m->filtered = ring + MC_SLICES_FILTERED * wFast * wSlow;
#endif
#if MC_VALUE_SUMS
    m->sums = ring + MC_SLICES_SUMS * wFast * wSlow;
#endif
#if MC_AO_RADIUS > 0
    m->aoSums = ring + MC_SLICES_AO_SUMS * wFast * wSlow;
#endif
#if MC_GRAD_SUMS
    m->gradSums = ring + MC_SLICES_GRAD * wFast * wSlow;
#endif
}

/* Stage: the work-item's rays begin. Work-item lid marches MC_MARCH_RAYS rays of the tile
 * (pixels lid * MC_MARCH_RAYS + q), so the per-plane work of the group is paid per item, not
 * per ray. A ray past the tile starts outside the image: inactive. The rays are set up in a loop
 * that vectorises across them (into lanes), then copied into rays[q] for the calls that take a
 * McRay. (Set up in place in rays[q], 29 words from one ray to the next, the loop stayed scalar,
 * a large part of the trilinear march's time: docs/BENCHMARKS.md.) The frame's fields
 * are read before the loop: a select between two loads becomes a load from a selected address,
 * which keeps the loop from being vectorised. */
MC_FN void mc_march_rays_begin(__constant McFrame* frame,
                               __global const float4* restrict accum,
                               const McWork* w,
                               int lid,
                               int axis,
                               int step,
                               const float* lo,
                               const float* hi,
                               McRay* rays,
                               McMarchRays* lanes,
                               int* taken) {
    int pixel[MC_MARCH_RAYS];
    const int width = frame->width, height = frame->height;
    const int tileRays = frame->tile * frame->tile;
    MC_ACROSS_RAYS
    for (int q = 0; q < MC_MARCH_RAYS; ++q) {
        const int idx = lid * MC_MARCH_RAYS + q;
        const int inTile = idx < tileRays;
        int px, py;
        mc_tile_pixel(frame, w, idx, &px, &py);
        px = inTile ? px : width;
        py = inTile ? py : height;
        McRay r;
        mc_ray_begin(frame, accum, px, py, axis, step, lo, hi, &r);
        mc_march_ray_put(&r, q, lanes);
        pixel[q] = r.pixel;
        taken[q] = 0;
    }
    for (int q = 0; q < MC_MARCH_RAYS; ++q)
        mc_march_ray_get(lanes, q, axis, pixel[q], &rays[q]);
}

/* Stage (one work-item): the footprint of the tile on a plane s, p_b(s) = o_b + (s - o_a) *
 * d_b / d_a for the four corner rays, which bound all its rays; and the voxels the taps of the
 * owned samples can reach, in block coordinates along the fast and slow axes: [ownMin - LO,
 * ownMax - 1 + HI] relative to blockLo. Windows are clipped to them (within the block;
 * narrower where the brick owns only part of its core). */
MC_FN void mc_march_footprint(__constant McFrame* frame,
                              const McWork* w,
                              const McBrick* b,
                              int axis,
                              int fastAxis,
                              int slowAxis,
                              const int* ab,
                              __local McMarchFootprint* fp) {
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        float co[3], cd[3];
        mc_frame_ray(frame, w->tileX + (c & 1) * (frame->tile - 1),
                     w->tileY + (c >> 1) * (frame->tile - 1), co, cd);
        const float da = mc_axis_f(cd, axis);
        fp->oa[c] = mc_axis_f(co, axis);
        fp->o[c][0] = mc_axis_f(co, fastAxis);
        fp->o[c][1] = mc_axis_f(co, slowAxis);
        fp->slope[c][0] = mc_axis_f(cd, fastAxis) / da;
        fp->slope[c][1] = mc_axis_f(cd, slowAxis) / da;
    }
    MC_UNROLL
    for (int q = 0; q < 2; ++q) {
        const int core = mc_axis_i(b->coreMin, ab[q]);
        fp->tapFirst[q] = mc_axis_i(b->ownMin, ab[q]) - core;
        fp->tapLast[q] = mc_axis_i(b->ownMax, ab[q]) - 1 + MC_FILTER_HI + MC_FILTER_LO - core;
    }
}

/* Stage: the planes the group marches over, the union of its rays' ranges (a local reduction
 * into shared->planeRange), so that no slice is loaded for planes where no ray of the tile is
 * inside the brick; and plane 0's live flag. */
MC_FN void mc_march_planes(__local McMarchShared* shared, int lid, const McMarchRays* lanes) {
    __local int* planeRange = shared->planeRange;
    if (lid == 0) {
        planeRange[0] = INT_MAX;
        planeRange[1] = INT_MIN;
        shared->live[0] = 1;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    /* The work-item's own rays first, then one atomic each for the group. */
    int kMin = INT_MAX, kMax = INT_MIN, any = 0;
    MC_ACROSS_RAYS
    for (int q = 0; q < MC_MARCH_RAYS; ++q) {
        const int active = lanes->active[q];
        kMin = active ? min(kMin, lanes->k0[q]) : kMin;
        kMax = active ? max(kMax, lanes->k1[q]) : kMax;
        any |= active;
    }
    if (any) {
        atomic_min(&planeRange[0], kMin);
        atomic_max(&planeRange[1], kMax);
    }
    barrier(CLK_LOCAL_MEM_FENCE);
}

/* Stage (one work-item): the windows of the slices [jLo, jHi] that enter the ring. Planes that
 * use slice j: floor(s') in [j - HI, j + LO] (block coords along a). The footprint of the corner
 * rays over those planes, grown by the support and clipped to the owned samples' taps, is the
 * part of the window that is loaded. (A ray whose taps rounding puts a voxel outside reads them
 * from global memory.) */
MC_FN void mc_ring_windows(__local McMarchShared* shared,
                           int jLo,
                           int jHi,
                           int ringLo,
                           int ringHi,
                           int dim,
                           int axis,
                           const int* ab,
                           const int* blockLo,
                           const int* wSize) {
    __local const McMarchFootprint* fp = &shared->footprint;
    for (int j = jLo; j <= jHi; ++j) {
        if (j >= ringLo && j <= ringHi)
            continue; /* already in the ring */
        const int slot = j % MC_FILTER_N;
        const float sLo = (float)(j + mc_axis_i(blockLo, axis) - MC_FILTER_HI);
        const float sHi = (float)(j + mc_axis_i(blockLo, axis) + MC_FILTER_LO + 1);
        /* Unrolled, as the other loops over the footprint: their indices become constants. */
        MC_UNROLL
        for (int q = 0; q < 2; ++q) {
            float mn = INFINITY, mx = -INFINITY;
            MC_UNROLL
            for (int c = 0; c < 4; ++c) {
                const float pLo = fp->o[c][q] + (sLo - fp->oa[c]) * fp->slope[c][q];
                const float pHi = fp->o[c][q] + (sHi - fp->oa[c]) * fp->slope[c][q];
                mn = fmin(mn, fmin(pLo, pHi));
                mx = fmax(mx, fmax(pLo, pHi));
            }
            const int bq = mc_axis_i(blockLo, ab[q]);
            const int first = max((int)floor(mn) - MC_FILTER_LO - bq, fp->tapFirst[q]);
            const int last = min((int)floor(mx) + MC_FILTER_HI - bq, fp->tapLast[q]);
            const int org = min(first, max(dim - wSize[q], 0));
            shared->origin[slot][q] = org;
            shared->extent[slot][q] = clamp(last - org + 1, 0, wSize[q]);
        }
    }
}

#if MC_BILATERAL_RING
/* Stage (one work-item): the windows of the filtered slices the plane's cell corners use,
 * j0 + LO and the next (whose three slices of neighbours the ring holds now): each one's window
 * is where the neighbourhood is in all three slices' windows. */
MC_FN void mc_filtered_windows(
    __local McMarchShared* shared, int j0, int filteredLo, int filteredHi, int dim) {
    for (int j = j0 + MC_FILTER_LO; j <= j0 + MC_FILTER_LO + 1; ++j) {
        if (j < 1 || j > dim - 2 || (j >= filteredLo && j <= filteredHi))
            continue;
        for (int q = 0; q < 2; ++q) {
            int first = 0, last = dim - 1;
            for (int d = -1; d <= 1; ++d) {
                const int slot = (j + d) % MC_FILTER_N;
                first = max(first, shared->origin[slot][q] + 1);
                last = min(last, shared->origin[slot][q] + shared->extent[slot][q] - 2);
            }
            shared->filteredWindow[j % MC_FILTER_N][q] = first;
            shared->filteredWindow[j % MC_FILTER_N][2 + q] = max(last - first + 1, 0);
        }
    }
}
#endif

#if MC_MARCH_SUMS
/* Stage (one work-item): the window of the plane's sums, the corner rays' footprint on plane
 * s grown by the support, within the window of every slice it sums over. Empty where the
 * plane's taps leave the block (no ray of the brick samples it). */
MC_FN void mc_sums_window(__local McMarchShared* shared,
                          float s,
                          int j0,
                          int jLo,
                          int jHi,
                          const int* ab,
                          const int* blockLo) {
    __local const McMarchFootprint* fp = &shared->footprint;
    MC_UNROLL
    for (int q = 0; q < 2; ++q) {
        int first = 0, last = -1;
        if (jLo == j0 && jHi == j0 + MC_FILTER_N - 1) {
            float mn = INFINITY, mx = -INFINITY;
            MC_UNROLL
            for (int c = 0; c < 4; ++c) {
                const float pc = fp->o[c][q] + (s - fp->oa[c]) * fp->slope[c][q];
                mn = fmin(mn, pc);
                mx = fmax(mx, pc);
            }
            const int bq = mc_axis_i(blockLo, ab[q]);
            first = max((int)floor(mn) - MC_FILTER_LO - bq, fp->tapFirst[q]);
            last = min((int)floor(mx) + MC_FILTER_HI - bq, fp->tapLast[q]);
            for (int t = 0; t < MC_FILTER_N; ++t) {
                const int slot = (j0 + t) % MC_FILTER_N;
                first = max(first, shared->origin[slot][q]);
                last = min(last, shared->origin[slot][q] + shared->extent[slot][q] - 1);
            }
        }
        shared->sumsWindow[q] = first;
        shared->sumsWindow[2 + q] = max(last - first + 1, 0);
    }
}
#endif

/* Stage: the slices [jLo, jHi] that enter the ring, copied from the brick into their slots'
 * windows, with their extinctions where the program has occlusion. Returns the global loads of
 * this work-item. */
MC_FN uint mc_ring_load(__constant McFrame* frame,
                        __global const float* tf,
                        __global const float* vox,
                        const int* stride,
                        int axis,
                        int fastAxis,
                        int slowAxis,
                        int jLo,
                        int jHi,
                        int ringLo,
                        int ringHi,
                        __local McMarchShared* shared,
                        const McMarchRing* m,
                        int lid,
                        int groupSize) {
    uint reads = 0;
    for (int j = jLo; j <= jHi; ++j) {
        if (j >= ringLo && j <= ringHi)
            continue;
        const int slot = j % MC_FILTER_N;
        const int org[2] = {shared->origin[slot][0], shared->origin[slot][1]};
        const int ext0 = shared->extent[slot][0];
        __local float* dst = m->taps + slot * m->sliceSize;
        const int sf = mc_axis_i(stride, fastAxis), ss = mc_axis_i(stride, slowAxis);
        const int base = j * mc_axis_i(stride, axis) + org[0] * sf + org[1] * ss;
#if MC_ROW_COPIES
        /* Row es of the window to work-item es % groupSize: one inner loop a row. */
        for (int es = lid; es < shared->extent[slot][1]; es += groupSize) {
            __local float* row = dst + es * m->wFast;
            __global const float* src = vox + base + es * ss;
            MC_ALONG_ROW
            for (int ef = 0; ef < ext0; ++ef)
                row[ef] = src[ef * sf];
#if MC_AO_RADIUS > 0
            __local float* sigmaRow = m->sigma + slot * m->sliceSize + es * m->wFast;
            MC_ALONG_ROW
            for (int ef = 0; ef < ext0; ++ef) {
                sigmaRow[ef] = mc_tf_sigma(tf, frame->tfLo, frame->tfScale, frame->tfSize, row[ef]);
            }
#endif
            reads += (uint)ext0;
        }
#else
        const int loadSize = ext0 * shared->extent[slot][1];
        if (loadSize > 0) {
            /* Element e = lid + i groupSize at (e % ext0, e / ext0), stepped without a
             * division per element. */
            const int df = groupSize % ext0, ds = groupSize / ext0;
            int ef = lid % ext0, es = lid / ext0;
            for (int e = lid; e < loadSize; e += groupSize) {
                const float v = vox[base + ef * sf + es * ss];
                dst[es * m->wFast + ef] = v;
#if MC_AO_RADIUS > 0
                m->sigma[slot * m->sliceSize + es * m->wFast + ef] =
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
    return reads;
}

#if MC_MARCH_SUMS
/* Stage: the plane's sums along the axis, once for the tile. Every sample on the plane shares
 * the axis weights (its coordinate along the axis is the plane, s), and its value, occlusion
 * and gradient are 2D sums of these over the other two axes, in the order of mc_separable_sum.
 * Each component's slices start where its taps do among the plane's MC_FILTER_N (at LO minus
 * its own lo), from j0. */
MC_FN void mc_march_plane_sums(__local McMarchShared* shared,
                               const McMarchRing* m,
                               float s,
                               int j0,
                               const int* sumsOrg,
                               const int* sumsExt,
                               int lid,
                               int groupSize) {
    __local int(*origin)[2] = shared->origin;
#if MC_VALUE_SUMS
    float wa[MC_VALUE_N];
    mc_plane_weights(s - floor(s), wa);
    mc_plane_sums(m->taps, origin, m->sliceSize, m->wFast, j0 + MC_FILTER_LO - MC_VALUE_LO,
                  MC_VALUE_N, wa, sumsOrg, sumsExt, lid, groupSize, m->sums);
#endif
#if MC_AO_RADIUS > 0
    /* Of the extinctions. */
    float wo[MC_AO_N];
    mc_ao_weights(s - floor(s), MC_AO_RADIUS, wo);
    mc_plane_sums(m->sigma, origin, m->sliceSize, m->wFast, j0 + MC_FILTER_LO - MC_AO_RADIUS,
                  MC_AO_N, wo, sumsOrg, sumsExt, lid, groupSize, m->aoSums);
#endif
#if MC_GRAD_SUMS
    float wd[MC_GRAD_N], ws[MC_GRAD_N];
    mc_gradient_weights(MC_GRADIENT, s - floor(s), wd, ws);
    const int gradFirst = j0 + MC_FILTER_LO - MC_GRAD_LO;
    mc_plane_sums(m->taps, origin, m->sliceSize, m->wFast, gradFirst, MC_GRAD_N, wd, sumsOrg,
                  sumsExt, lid, groupSize, m->gradSums);
    mc_plane_sums(m->taps, origin, m->sliceSize, m->wFast, gradFirst, MC_GRAD_N, ws, sumsOrg,
                  sumsExt, lid, groupSize, m->gradSums + m->sliceSize);
#endif
}
#endif

#if MC_BILATERAL_RING
/* Stage: the filtered slices that enter (j0 + LO and the next, outside [filteredLo,
 * filteredHi]), their rows (or elements) shared out over the group as the copies are. */
MC_FN void mc_filtered_slices(__constant McFrame* frame,
                              __local McMarchShared* shared,
                              const McMarchRing* m,
                              int j0,
                              int filteredLo,
                              int filteredHi,
                              int dim,
                              int axis,
                              int fastAxis,
                              int slowAxis,
                              int lid,
                              int groupSize) {
    __local int(*origin)[2] = shared->origin;
    const int wFast = m->wFast, sliceSize = m->sliceSize;
    for (int j = j0 + MC_FILTER_LO; j <= j0 + MC_FILTER_LO + 1; ++j) {
        if (j < 1 || j > dim - 2 || (j >= filteredLo && j <= filteredHi))
            continue;
        const int slot = j % MC_FILTER_N;
        const int fo = shared->filteredWindow[slot][0], so = shared->filteredWindow[slot][1];
        const int fe = shared->filteredWindow[slot][2], se = shared->filteredWindow[slot][3];
        __local float* dst = m->filtered + slot * sliceSize;
        const float rangeK = frame->shading.bilateralRangeK;
#if MC_ROW_COPIES
        for (int es = lid; es < se; es += groupSize) {
            for (int ef = 0; ef < fe; ++ef) {
                dst[es * wFast + ef] =
                    mc_bilateral_from_ring(m->taps, origin, sliceSize, wFast, j, fo + ef, so + es,
                                           axis, fastAxis, slowAxis, rangeK);
            }
        }
#else
        for (int e = lid; e < fe * se; e += groupSize) {
            const int ef = e % fe, es = e / fe;
            dst[es * wFast + ef] =
                mc_bilateral_from_ring(m->taps, origin, sliceSize, wFast, j, fo + ef, so + es, axis,
                                       fastAxis, slowAxis, rangeK);
        }
#endif
    }
}

/* The bilateral value of a sample in cell `cell` at offset frac: its corners in the filtered
 * slices (block coordinates cj along the axis, cf and cs across), interpolated in the order of
 * mc_trilinear_eval (separable_shared.h): the corners laid out axis fastest, then the fast
 * axis, then the slow, and summed in that order. Clears *inWindow where a corner is outside
 * the filtered windows (only by rounding); the value is then not used. */
MC_FN float mc_filtered_value(__local McMarchShared* shared,
                              const McMarchRing* m,
                              const float* cell,
                              const float* frac,
                              int cellFast,
                              int cellSlow,
                              float fracFast,
                              float fracSlow,
                              const int* blockLo,
                              int dim,
                              int axis,
                              int fastAxis,
                              int slowAxis,
                              int* inWindow) {
    const int wFast = m->wFast, sliceSize = m->sliceSize;
    const float fracAxis = mc_axis_f(frac, axis);
    const int cellAxis = (int)mc_axis_f(cell, axis);
    const int cj = cellAxis - mc_axis_i(blockLo, axis);
    const int cf = cellFast - mc_axis_i(blockLo, fastAxis);
    const int cs = cellSlow - mc_axis_i(blockLo, slowAxis);
    *inWindow &= (cj >= 1) & (cj + 1 <= dim - 2);
    /* Slices cj and cj + 1: their slots, and the corners' first address in each. */
    const int slot0 = (*inWindow ? cj : 0) % MC_FILTER_N;
    const int slot1 = (*inWindow ? cj + 1 : 1) % MC_FILTER_N;
    __local const int* win0 = shared->filteredWindow[slot0];
    __local const int* win1 = shared->filteredWindow[slot1];
    *inWindow &= (cf >= win0[0]) & (cf + 2 <= win0[0] + win0[2]) & (cs >= win0[1]) &
                 (cs + 2 <= win0[1] + win0[3]) & (cf >= win1[0]) & (cf + 2 <= win1[0] + win1[2]) &
                 (cs >= win1[1]) & (cs + 2 <= win1[1] + win1[3]);
    const int base0 = slot0 * sliceSize + (*inWindow ? (cs - win0[1]) * wFast + (cf - win0[0]) : 0);
    const int base1 = slot1 * sliceSize + (*inWindow ? (cs - win1[1]) * wFast + (cf - win1[0]) : 0);
    float corner[8];
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        const int e = (c >> 1) * wFast + (c & 1);
        corner[2 * c] = m->filtered[base0 + e];
        corner[2 * c + 1] = m->filtered[base1 + e];
    }
    float wa[2], wu[2], wv[2];
    mc_trilinear_weights(fracAxis, wa);
    mc_trilinear_weights(fracFast, wu);
    mc_trilinear_weights(fracSlow, wv);
    return mc_separable_sum(corner, 0, 2, 1, 2, 4, wa, wu, wv);
}
#endif

/* How the dvr pass keeps what it computes (mc_render_march_axis). Without a gradient, each ray's
 * shading and compositing is computed under no condition and kept by a select in a second loop
 * (mc_march_keep_dvr), so that the stores to the rays' state are whole vectors: under the
 * condition they were masked stores, which some CPUs (AMD's Zen) run as dozens of
 * micro-operations each. With a gradient PoCL does not vectorise the pass (its remarks say so),
 * and shading every lane cost more than it saved: there it runs under the condition and stores
 * into the rays' state directly (docs/BENCHMARKS.md). */
#define MC_DVR_KEEP_BY_SELECT (MC_GRADIENT == MC_GRADIENT_NONE)

/* What the first pass over rays leaves for the others, a field an array over the rays, as in
 * McMarchRays (in an array of McFromSums the four stores of a ray are merged into a vector
 * store, which keeps the loop from being vectorised). */
typedef struct McMarchSamples {
    float value[MC_MARCH_RAYS], depth[MC_MARCH_RAYS];
    float givenAo[MC_MARCH_RAYS], givenG[3][MC_MARCH_RAYS]; /* occlusion, gradient: the sums */
    float looked[4][MC_MARCH_RAYS]; /* the transfer function's r, g, b, sigma of value */
    int source[MC_MARCH_RAYS];      /* 0 no sample here, 1 the sums, 2 global memory */
#if MC_DVR_KEEP_BY_SELECT
    /* What the dvr pass makes of each ray's state, kept by mc_march_keep_dvr. */
    float acc[4][MC_MARCH_RAYS], aux[4][MC_MARCH_RAYS];
    int active[MC_MARCH_RAYS];
#endif
} McMarchSamples;

/* Stage, one ray of the first pass over rays (straight-line code, vectorised across rays): ray
 * q's sample on plane k if this brick owns it, from the plane's sums (its value, occlusion and
 * gradient) or the filtered slices (the bilateral value), and the transfer function of its
 * value; source 2 where the windows miss its taps (only by rounding). Returns whether the ray
 * has a sample here. winFast, winSlow, extFast, extSlow: the sums' window relative to O. */
MC_FN int mc_march_sample(__constant McFrame* frame,
                          __global const float* tf,
                          __local McMarchShared* shared,
                          const McMarchRing* m,
                          const McMarchRays* lanes,
                          int q,
                          int k,
                          const float* lo,
                          const float* hi,
                          const int* blockLo,
                          int dim,
                          int axis,
                          int fastAxis,
                          int slowAxis,
                          int winFast,
                          int winSlow,
                          int extFast,
                          int extSlow,
                          McMarchSamples* out) {
    const int wFast = m->wFast;
    const float o[3] = {lanes->o[0][q], lanes->o[1][q], lanes->o[2][q]};
    const float d[3] = {lanes->d[0][q], lanes->d[1][q], lanes->d[2][q]};
    float p[3], t;
    const int owned = lanes->active[q] & (k >= lanes->k0[q]) & (k <= lanes->k1[q]) &
                      mc_owns(frame, o, d, lanes->invDa[q], axis, k, lo, hi, p, &t);
    /* A ray without a sample here takes the corner of the owned box instead of its position
     * (which may not be finite), so that every lane's cell is a valid integer. */
    float at[3], cell[3], frac[3];
    MC_UNROLL
    for (int a = 0; a < 3; ++a)
        at[a] = owned ? p[a] : lo[a];
    mc_cell(at, cell, frac);
    /* Along the sampling, fast and slow axes, as selects on the axis (a constant in each copy
     * of the kernel, so they fold). */
    const float fracFast = axis == 0 ? frac[1] : frac[0];
    const float fracSlow = axis == 2 ? frac[1] : frac[2];
    const int cellFast = (int)(axis == 0 ? cell[1] : cell[0]);
    const int cellSlow = (int)(axis == 2 ? cell[1] : cell[2]);
    int inWindow = 1;
#if MC_MARCH_SUMS
    /* First tap (block coordinate cell - coreMin) relative to the sums' window along the fast
     * and slow axes. */
    const int uf = cellFast - winFast, us = cellSlow - winSlow;
    inWindow =
        (uf >= 0) & (uf + MC_FILTER_N <= extFast) & (us >= 0) & (us + MC_FILTER_N <= extSlow);
    /* A ray outside reads taps clamped into the window (at least N x N), so that every lane's
     * loads stay in bounds; what it reads is not used. Clamped rather than selected: a select
     * here became a masked widening of the index, and the gathers of the window's taps then
     * took 64-bit addresses (mc_window_sum). */
    const int row0 =
        max(0, min(us, extSlow - MC_FILTER_N)) * wFast + max(0, min(uf, extFast - MC_FILTER_N));
#endif
#if MC_VALUE_SUMS
    float wu[MC_VALUE_N], wv[MC_VALUE_N];
    mc_plane_weights(fracFast, wu);
    mc_plane_weights(fracSlow, wv);
    const int vo = MC_FILTER_LO - MC_VALUE_LO;
    out->value[q] = mc_window_sum(m->sums + vo * wFast + vo, row0, wFast, MC_VALUE_N, wu, wv);
#else
    out->value[q] = mc_filtered_value(shared, m, cell, frac, cellFast, cellSlow, fracFast, fracSlow,
                                      blockLo, dim, axis, fastAxis, slowAxis, &inWindow);
#endif
#if MC_AO_RADIUS > 0
    float au[MC_AO_N], av[MC_AO_N];
    mc_ao_weights(fracFast, MC_AO_RADIUS, au);
    mc_ao_weights(fracSlow, MC_AO_RADIUS, av);
    const int ao = MC_FILTER_LO - MC_AO_RADIUS;
    out->givenAo[q] =
        mc_ao_factor(mc_window_sum(m->aoSums + ao * wFast + ao, row0, wFast, MC_AO_N, au, av),
                     MC_AO_RADIUS, frame->shading.aoStrength);
#else
    out->givenAo[q] = 1.0f;
#endif
#if MC_GRAD_SUMS
    /* Component a: the derivative's weights along axis a, the smoothing's along the others
     * (mc_gradient_eval). */
    float du[MC_GRAD_N], su[MC_GRAD_N], dv[MC_GRAD_N], sv[MC_GRAD_N];
    mc_gradient_weights(MC_GRADIENT, fracFast, du, su);
    mc_gradient_weights(MC_GRADIENT, fracSlow, dv, sv);
    const int go = MC_FILTER_LO - MC_GRAD_LO;
    __local const float* dRow = m->gradSums + go * wFast + go;
    __local const float* sRow = dRow + m->sliceSize;
    const float gAxis = mc_window_sum(dRow, row0, wFast, MC_GRAD_N, su, sv);
    const float gFast = mc_window_sum(sRow, row0, wFast, MC_GRAD_N, du, sv);
    const float gSlow = mc_window_sum(sRow, row0, wFast, MC_GRAD_N, su, dv);
    out->givenG[0][q] = axis == 0 ? gAxis : gFast;
    out->givenG[1][q] = axis == 1 ? gAxis : (axis == 0 ? gFast : gSlow);
    out->givenG[2][q] = axis == 2 ? gAxis : gSlow;
#else
    out->givenG[0][q] = out->givenG[1][q] = out->givenG[2][q] = 0.0f;
#endif
    /* The transfer function here, where every lane runs, and not in the dvr pass: there the
     * loads from the table would be under each lane's condition, a branch per lane. A lane
     * without a sample looks up a value that is not used (any value, NaN included, gives an
     * entry of the table). */
    float rgbs[4];
    mc_tf_lookup(tf, frame->tfLo, frame->tfScale, frame->tfSize, out->value[q], rgbs);
    MC_UNROLL
    for (int c = 0; c < 4; ++c)
        out->looked[c][q] = rgbs[c];
    out->depth[q] = t;
    out->source[q] = owned ? (inWindow ? 1 : 2) : 0;
    return owned;
}

/* Stage, one ray of the dvr pass (vectorised across rays where it can be): the shading and
 * compositing of ray q's sample from the sums, from its state in lanes into acc, aux and
 * active. The taps are not read (value stands in): the sums gave the rest. */
MC_FN void mc_march_dvr(__constant McFrame* frame,
                        __global const float* tf,
                        const McMarchSamples* in,
                        int q,
                        int axis,
                        const McMarchRays* lanes,
                        float* acc,
                        float* aux,
                        int* active) {
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        acc[c] = lanes->acc[c][q];
        aux[c] = lanes->aux[c][q];
    }
    *active = lanes->active[q];
    const float view[3] = {lanes->view[0][q], lanes->view[1][q], lanes->view[2][q]};
    float rgbs[4] = {in->looked[0][q], in->looked[1][q], in->looked[2][q], in->looked[3][q]};
    const McFromSums given = {in->givenAo[q],
                              {in->givenG[0][q], in->givenG[1][q], in->givenG[2][q]}};
    mc_sample_shade(frame, tf, &in->value[q], &given, &in->value[q], view, axis, rgbs);
    mc_dvr_composite(frame, rgbs, in->depth[q], lanes->len[q], acc, aux, active);
}

#if MC_DVR_KEEP_BY_SELECT
/* Stage, one ray (vectorised across rays): ray q keeps the state the dvr pass left in `in`
 * where its sample came from the sums. Both values are loaded before the select: a select of
 * two loads was compiled as one load from a selected address, a gather a field and vector of
 * rays where two vector loads and a blend do (docs/BENCHMARKS.md). */
MC_FN void mc_march_keep_dvr(const McMarchSamples* in, int q, McMarchRays* lanes) {
    const int keep = in->source[q] == 1;
    MC_UNROLL
    for (int c = 0; c < 4; ++c) {
        const float acc = in->acc[c][q], accWas = lanes->acc[c][q];
        const float aux = in->aux[c][q], auxWas = lanes->aux[c][q];
        lanes->acc[c][q] = keep ? acc : accWas;
        lanes->aux[c][q] = keep ? aux : auxWas;
    }
    const int active = in->active[q], activeWas = lanes->active[q];
    lanes->active[q] = keep ? active : activeWas;
}
#endif

/* A march sample whose taps the windows miss (only by rounding): as the other paths take it. */
MC_COLD_FN void mc_march_from_global(__constant McFrame* frame,
                                     __global const float* tf,
                                     __global const float* restrict vox,
                                     int dim,
                                     const int* coreMin,
                                     const float* p,
                                     float t,
                                     int k,
                                     int axis,
                                     McRay* r) {
    mc_ray_sample_global(frame, tf, vox, dim, coreMin, p, t, k, axis, r);
}

/* Stage, one ray at a time: ray q's sample in the other modes, or from global memory where
 * the windows miss its taps (source 2). Returns its global loads. */
MC_FN uint mc_march_scalar(__constant McFrame* frame,
                           __global const float* tf,
                           __global const float* restrict vox,
                           int dim,
                           const int* coreMin,
                           const McMarchSamples* in,
                           int q,
                           int k,
                           int axis,
                           McRay* r,
                           McMarchRays* lanes) {
    uint reads = 0;
    mc_march_state_get(lanes, q, r);
    float p[3];
    const float t = mc_sample_position(frame, r->o, r->d, r->invDa, axis, k, p);
    if (in->source[q] == 2) {
        mc_march_from_global(frame, tf, vox, dim, coreMin, p, t, k, axis, r);
        reads += MC_TAPS;
    } else {
        const McFromSums given = {in->givenAo[q],
                                  {in->givenG[0][q], in->givenG[1][q], in->givenG[2][q]}};
        mc_ray_shade(frame, tf, vox, dim, coreMin, in->value[q], &in->value[q], &given,
                     &in->value[q], p, t, k, r);
    }
    mc_march_state_put(r, q, lanes);
    return reads;
}

/* The march of one tile through one brick, as stages: the rays begin and the tile's footprint
 * is found; then plane by plane, the windows of the slices that enter the ring (one work-item),
 * the ring loads, the plane sums and filtered slices, and the passes over the work-item's rays
 * (mc_march_sample, mc_march_dvr, mc_march_scalar); the rays end. Barriers separate the stages
 * that share __local memory. */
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
    McMarchRing m;
    mc_march_ring(ring, wFast, wSlow, &m);
    McWork w;
    McBrick b;
    float lo[3], hi[3];
    mc_group_begin(bricks, work, &w, &b, lo, hi);
    const int lid = (int)get_local_id(0);
    const int groupSize = (int)get_local_size(0);
    const int step = mc_work_step(w.march);
    const int fastAxis = axis == 0 ? 1 : 0, slowAxis = axis == 2 ? 1 : 2;
    McRay rays[MC_MARCH_RAYS];
    McMarchRays lanes;
    int taken[MC_MARCH_RAYS];
    mc_march_rays_begin(frame, accum, &w, lid, axis, step, lo, hi, rays, &lanes, taken);

    const int dim = frame->brickDim;
    __global const float* vox = mc_brick_voxels(frame, pool, &b);
    int stride[3];
    stride[0] = 1;
    stride[1] = dim;
    stride[2] = dim * dim;
    /* Block coordinates: voxel v (relative to O) sits at v - (lo - LO). */
    const int blockLo[3] = {b.coreMin[0] - MC_FILTER_LO, b.coreMin[1] - MC_FILTER_LO,
                            b.coreMin[2] - MC_FILTER_LO};
    const int wSize[2] = {wFast, wSlow};
    const int ab[2] = {fastAxis, slowAxis};
    if (lid == 0)
        mc_march_footprint(frame, &w, &b, axis, fastAxis, slowAxis, ab, &shared->footprint);

    mc_march_planes(shared, lid, &lanes);
    const int kA = shared->planeRange[0], kB = shared->planeRange[1];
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
        const int j0 = (int)floor(s) - MC_FILTER_LO - mc_axis_i(blockLo, axis);
        const int jLo = max(j0, 0), jHi = min(j0 + MC_FILTER_N - 1, dim - 1);
        /* The windows of the entering slices are uniform: one work-item computes them (a CPU
         * device runs this region once per work-item, so every redundant copy would cost). */
        if (lid == 0) {
            /* Everyone has read live[(i + 1) & 1] for plane i - 1: clear it for the samples of
             * this plane to set. */
            shared->live[(i + 1) & 1] = 0;
            mc_ring_windows(shared, jLo, jHi, ringLo, ringHi, dim, axis, ab, blockLo, wSize);
#if MC_BILATERAL_RING
            mc_filtered_windows(shared, j0, filteredLo, filteredHi, dim);
#endif
#if MC_MARCH_SUMS
            mc_sums_window(shared, s, j0, jLo, jHi, ab, blockLo);
#endif
        }
        barrier(CLK_LOCAL_MEM_FENCE); /* the windows are set */
        reads += mc_ring_load(frame, tf, vox, stride, axis, fastAxis, slowAxis, jLo, jHi, ringLo,
                              ringHi, shared, &m, lid, groupSize);
        if (jLo <= jHi) { /* the ring now holds exactly the slices this plane needs */
            ringLo = jLo;
            ringHi = jHi;
        }
        barrier(CLK_LOCAL_MEM_FENCE); /* the entering slices are in */

#if MC_MARCH_SUMS
        const int sumsOrg[2] = {shared->sumsWindow[0], shared->sumsWindow[1]};
        const int sumsExt[2] = {shared->sumsWindow[2], shared->sumsWindow[3]};
        if (sumsExt[0] * sumsExt[1] > 0)
            mc_march_plane_sums(shared, &m, s, j0, sumsOrg, sumsExt, lid, groupSize);
#endif
#if MC_BILATERAL_RING
        mc_filtered_slices(frame, shared, &m, j0, filteredLo, filteredHi, dim, axis, fastAxis,
                           slowAxis, lid, groupSize);
        filteredLo = j0 + MC_FILTER_LO;
        filteredHi = j0 + MC_FILTER_LO + 1;
#endif
#if MC_MARCH_SUMS || MC_BILATERAL_RING
        barrier(CLK_LOCAL_MEM_FENCE); /* the plane's sums and filtered slices are in */
#endif

        /* The plane's samples in passes over the work-item's rays, straight-line code that a
         * CPU compiler vectorises across rays (MC_ACROSS_RAYS): each sample this brick owns
         * (mc_march_sample); its dvr shading (mc_march_dvr, kept by mc_march_keep_dvr or
         * stored under the sample's condition, MC_DVR_KEEP_BY_SELECT); then, one ray at a
         * time, the other modes and the samples whose taps the windows miss (only by rounding),
         * from global memory (mc_march_scalar). The samples and their order along each ray are
         * those of the other paths: a ray has at most one sample on a plane. */
        McMarchSamples here;
        int winFast = 0, winSlow = 0, extFast = 0, extSlow = 0;
#if MC_MARCH_SUMS
        /* The sums' window relative to O, as scalars: uniform across the loop. */
        winFast = mc_axis_i(b.coreMin, fastAxis) + sumsOrg[0];
        winSlow = mc_axis_i(b.coreMin, slowAxis) + sumsOrg[1];
        extFast = sumsExt[0];
        extSlow = sumsExt[1];
#endif
        MC_ACROSS_RAYS
        for (int q = 0; q < MC_MARCH_RAYS; ++q) {
            taken[q] +=
                mc_march_sample(frame, tf, shared, &m, &lanes, q, k, lo, hi, blockLo, dim, axis,
                                fastAxis, slowAxis, winFast, winSlow, extFast, extSlow, &here);
        }
        const int dvr = frame->mode == MC_MODE_DVR;
        if (dvr) {
#if MC_DVR_KEEP_BY_SELECT
            MC_ACROSS_RAYS
            for (int q = 0; q < MC_MARCH_RAYS; ++q) {
                float acc[4], aux[4];
                int active;
                mc_march_dvr(frame, tf, &here, q, axis, &lanes, acc, aux, &active);
                MC_UNROLL
                for (int c = 0; c < 4; ++c) {
                    here.acc[c][q] = acc[c];
                    here.aux[c][q] = aux[c];
                }
                here.active[q] = active;
            }
            MC_ACROSS_RAYS
            for (int q = 0; q < MC_MARCH_RAYS; ++q)
                mc_march_keep_dvr(&here, q, &lanes);
#else
            MC_ACROSS_RAYS
            for (int q = 0; q < MC_MARCH_RAYS; ++q) {
                if (here.source[q] == 1) {
                    float acc[4], aux[4];
                    int active;
                    mc_march_dvr(frame, tf, &here, q, axis, &lanes, acc, aux, &active);
                    mc_march_state_set(&lanes, q, acc, aux, active);
                }
            }
#endif
        }
        /* In dvr, the rest is only the samples from global memory: mostly none. */
        int scalarSamples = !dvr;
        MC_ACROSS_RAYS
        for (int q = 0; q < MC_MARCH_RAYS; ++q)
            scalarSamples |= here.source[q] == 2;
        for (int q = 0; q < MC_MARCH_RAYS && scalarSamples; ++q) {
            if (here.source[q] == 0 || (here.source[q] == 1 && dvr))
                continue;
            reads += mc_march_scalar(frame, tf, vox, dim, b.coreMin, &here, q, k, axis, &rays[q],
                                     &lanes);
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
    /* With the axis known only at run time, the selects of the loops over rays were merged
     * into short vector operations before those loops were vectorised, and a loop holding one
     * is not vectorised: the occlusion, bilateral and gradient programs marched ray by ray
     * (docs/BENCHMARKS.md). So the march comes in one copy per axis where it can
     * (MC_MARCH_AXIS_COPIES). */
#define MC_MARCH(a)                                                                          \
    mc_render_march_axis(pool, bricks, work, frame, tf, accum, counters, ring, wFast, wSlow, \
                         &shared, a)
    MC_AXIS_DISPATCH(MC_MARCH_AXIS_COPIES, axis, MC_MARCH);
#undef MC_MARCH
}
