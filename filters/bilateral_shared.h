/* Bilateral filter (Tomasi & Manduchi 1998), edge-preserving smoothing, interpolated.
 *
 * At each of the 8 corners c of the sample's cell:
 *   B(c) = sum_n ws(n) wr(n) v(c + n) / sum_n ws(n) wr(n),  n in {-1, 0, 1}^3,
 *   ws(n) = exp(-|n|^2 / 2)                       (spatial, sigma 1 voxel),
 *   wr(n) = exp(-(v(c + n) - v(c))^2 * rangeK)    (range, rangeK = 1 / (2 sigma_r^2)),
 * then the value is the trilinear interpolation of B over the corners. Support lo 1, hi 2. A
 * constant field is unchanged; across a step much larger than sigma_r the far side's weights
 * vanish, so the step is kept.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */
#define MC_BILATERAL_LO 1
#define MC_BILATERAL_HI 2

/* B(c) of the voxel at block index (cx, cy, cz) of an n^3 block of taps (its 3^3
 * neighbourhood inside the block). A function of that voxel alone: every sample whose cell has
 * it as a corner shares it, which is what lets the march path filter each voxel once, as its
 * neighbourhood enters the ring, instead of 8 times a sample (device/kernels/raycast.cl). The
 * numerator is an explicit fused multiply-add, so that differently shaped code gives the same
 * value (separable_shared.h). */
MC_FN mc_real
mc_bilateral_voxel(const mc_real* taps, mc_i32 n, mc_i32 cx, mc_i32 cy, mc_i32 cz, mc_real rangeK) {
    /* exp(-|n|^2 / 2) for |n|^2 = 0, 1, 2, 3 */
    const mc_real ws[4] = {MC_REAL(1.0), MC_REAL(0.60653065971263342), MC_REAL(0.36787944117144233),
                           MC_REAL(0.22313016014842982)};
    const mc_real vc = taps[(cz * n + cy) * n + cx];
    mc_real num = MC_REAL(0.0), den = MC_REAL(0.0);
    /* Unrolled here and over the corners (mc_bilateral_eval), so that every tap is read at a
     * constant index: a GPU compiler then keeps the taps in registers, where an index known only
     * at run time kept them off chip (docs/BENCHMARKS.md, GPU resources). */
    MC_UNROLL
    for (mc_i32 z = -1; z <= 1; ++z) {
        MC_UNROLL
        for (mc_i32 y = -1; y <= 1; ++y) {
            MC_UNROLL
            for (mc_i32 x = -1; x <= 1; ++x) {
                const mc_real v = taps[((cz + z) * n + (cy + y)) * n + (cx + x)];
                const mc_real dv = v - vc;
                const mc_real w = ws[x * x + y * y + z * z] * mc_exp(-(dv * rangeK) * dv);
                num = mc_fma(w, v, num);
                den += w;
            }
        }
    }
    return num / den; /* den >= 1: the centre's weight is 1 */
}

/* taps: n^3 gathered block, the filter's first tap at block index o (separable_shared.h). The
 * value is the trilinear interpolation of the filtered corners, corner[(z * 2 + y) * 2 + x]
 * (mc_trilinear_eval over that 2^3 block, summed along `axis` first). */
MC_FN mc_real mc_bilateral_eval(const mc_real* taps,
                                mc_i32 n,
                                mc_i32 o,
                                mc_real fx,
                                mc_real fy,
                                mc_real fz,
                                mc_real rangeK,
                                mc_i32 axis) {
    mc_real corner[8];
    MC_UNROLL
    for (mc_i32 c = 0; c < 8; ++c) {
        corner[c] = mc_bilateral_voxel(taps, n, o + 1 + (c & 1), o + 1 + ((c >> 1) & 1),
                                       o + 1 + (c >> 2), rangeK);
    }
    return mc_trilinear_eval(corner, 2, 0, fx, fy, fz, axis);
}

/* The bilateral value as its row of filters/filter_table_shared.h evaluates it: f the offset in
 * the cell, rangeK the filter's parameter. */
MC_FN mc_real mc_bilateral_value(
    const mc_real* taps, mc_i32 n, mc_i32 o, const mc_real* f, mc_real rangeK, mc_i32 axis) {
    return mc_bilateral_eval(taps, n, o, f[0], f[1], f[2], rangeK, axis);
}
