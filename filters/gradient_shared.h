/* Gradients (index space, per voxel) for shading.
 *
 * gradient: central differences (v[c+1] - v[c-1]) / 2 at the 8 corners of the sample's cell,
 * interpolated trilinearly. Support lo 1, hi 2. Exact for linear fields.
 *
 * filtered-gradient: the same on the field smoothed by the binomial 3^3 kernel (1, 2, 1) / 4
 * per axis: per corner a Sobel-like operator, derivative (-1, -2, 0, 2, 1) / 8 along the axis
 * and (1, 2, 1) / 4 across it. Support lo 2, hi 3. Exact for linear fields too, and less noisy.
 *
 * Both are separable once the corner interpolation is folded into the per-axis weights:
 *   weight(t) = (1 - f) k(t - c) + f k(t - c - 1)
 * with k the per-corner 1D kernel and c the cell's position in the filter's taps (= lo).
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */
#define MC_GRADIENT_LO 1
#define MC_GRADIENT_HI 2
#define MC_FILTERED_GRADIENT_LO 2
#define MC_FILTERED_GRADIENT_HI 3

/* Folds the corner interpolation into m weights; k has odd length kn, centred. The blend is an
 * explicit fused multiply-add, so that every path that folds (per sample, or once a plane in the
 * march) gets the same weights. */
MC_FN void mc_gradient_fold(
    mc_real f, const mc_real* k, mc_i32 kn, mc_i32 c, mc_i32 m, mc_real* w) {
    const mc_i32 mid = kn / 2;
    MC_UNROLL
    for (mc_i32 t = 0; t < m; ++t) {
        const mc_i32 a = t - c + mid, b = t - c - 1 + mid;
        const mc_real ka = (a >= 0 && a < kn) ? k[a] : MC_REAL(0.0);
        const mc_real kb = (b >= 0 && b < kn) ? k[b] : MC_REAL(0.0);
        w[t] = mc_fma(f, kb, (MC_REAL(1.0) - f) * ka);
    }
}

/* Support before the cell, and taps per axis, of a gradient filter (MC_GRADIENT_CENTRAL or
 * MC_GRADIENT_FILTERED): its row of filters/filter_table_shared.h. */
#define MC_ROW_GRADIENT_LO(kind, name, part, id, lo, ...) \
    MC_IF_GRADIENT_##part(if (gradient == (id)) return (lo);)
#define MC_ROW_GRADIENT_TAPS(kind, name, part, id, lo, hi, ...) \
    MC_IF_GRADIENT_##part(if (gradient == (id)) return (lo) + (hi) + 1;)
MC_FN mc_i32 mc_gradient_lo(mc_i32 gradient) {
    MC_FILTER_TABLE(MC_ROW_GRADIENT_LO)
    return 0;
}
MC_FN mc_i32 mc_gradient_taps(mc_i32 gradient) {
    MC_FILTER_TABLE(MC_ROW_GRADIENT_TAPS)
    return 0;
}
#undef MC_ROW_GRADIENT_LO
#undef MC_ROW_GRADIENT_TAPS

/* The 1D weights of a gradient filter along one axis at offset f in the cell: dw, the
 * derivative's (for the gradient component along that axis), and sw, the smoothing's (for the
 * two other components); mc_gradient_taps(gradient) of each, at most 6. */
MC_FN void mc_gradient_weights(mc_i32 gradient, mc_real f, mc_real* dw, mc_real* sw) {
    if (gradient == MC_GRADIENT_FILTERED) {
        const mc_real d[5] = {MC_REAL(-0.125), MC_REAL(-0.25), MC_REAL(0.0), MC_REAL(0.25),
                              MC_REAL(0.125)};
        const mc_real s[5] = {MC_REAL(0.0), MC_REAL(0.25), MC_REAL(0.5), MC_REAL(0.25),
                              MC_REAL(0.0)};
        mc_gradient_fold(f, d, 5, MC_FILTERED_GRADIENT_LO, 6, dw);
        mc_gradient_fold(f, s, 5, MC_FILTERED_GRADIENT_LO, 6, sw);
    } else {
        const mc_real d[3] = {MC_REAL(-0.5), MC_REAL(0.0), MC_REAL(0.5)};
        const mc_real s[3] = {MC_REAL(0.0), MC_REAL(1.0), MC_REAL(0.0)};
        mc_gradient_fold(f, d, 3, MC_GRADIENT_LO, 4, dw);
        mc_gradient_fold(f, s, 3, MC_GRADIENT_LO, 4, sw);
    }
}

/* The index-space gradient g[3] of a sample from gathered taps (separable_shared.h; the
 * filter's first tap at block index o; sumOrdered, the block's layout). Each component is a
 * separable sum, along the ray's sampling axis first: component a weights axis a with dw and the
 * others with sw. Per plane of a march tile the sums along the axis are then two, one with each
 * weight set (device/kernels/raycast.cl). */
MC_FN void mc_gradient_eval(mc_i32 gradient,
                            const mc_real* taps,
                            mc_i32 n,
                            mc_i32 o,
                            const mc_real* f,
                            mc_i32 axis,
                            mc_i32 sumOrdered,
                            mc_real* g) {
    mc_real dx[6], dy[6], dz[6], sx[6], sy[6], sz[6];
    const mc_i32 m = mc_gradient_taps(gradient);
    mc_gradient_weights(gradient, f[0], dx, sx);
    mc_gradient_weights(gradient, f[1], dy, sy);
    mc_gradient_weights(gradient, f[2], dz, sz);
    g[0] = mc_separable_eval(taps, n, o, m, dx, sy, sz, axis, sumOrdered);
    g[1] = mc_separable_eval(taps, n, o, m, sx, dy, sz, axis, sumOrdered);
    g[2] = mc_separable_eval(taps, n, o, m, sx, sy, dz, axis, sumOrdered);
}
