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

/* Folds the corner interpolation into m weights; k has odd length kn, centred. */
MC_FN void mc_gradient_fold(
    mc_real f, const mc_real* k, mc_i32 kn, mc_i32 c, mc_i32 m, mc_real* w) {
    const mc_i32 mid = kn / 2;
    for (mc_i32 t = 0; t < m; ++t) {
        const mc_i32 a = t - c + mid, b = t - c - 1 + mid;
        const mc_real ka = (a >= 0 && a < kn) ? k[a] : MC_REAL(0.0);
        const mc_real kb = (b >= 0 && b < kn) ? k[b] : MC_REAL(0.0);
        w[t] = (MC_REAL(1.0) - f) * ka + f * kb;
    }
}

/* Gradient from an m-tap-per-axis filter with derivative kernel d and smoothing kernel s (both
 * of length kn), the cell at filter tap c; writes g[3]. */
MC_FN void mc_gradient_separable(const mc_real* taps,
                                 mc_i32 n,
                                 mc_i32 o,
                                 mc_i32 m,
                                 mc_i32 c,
                                 const mc_real* d,
                                 const mc_real* s,
                                 mc_i32 kn,
                                 mc_real fx,
                                 mc_real fy,
                                 mc_real fz,
                                 mc_real* g) {
    mc_real dx[6], dy[6], dz[6], sx[6], sy[6], sz[6];
    mc_gradient_fold(fx, d, kn, c, m, dx);
    mc_gradient_fold(fy, d, kn, c, m, dy);
    mc_gradient_fold(fz, d, kn, c, m, dz);
    mc_gradient_fold(fx, s, kn, c, m, sx);
    mc_gradient_fold(fy, s, kn, c, m, sy);
    mc_gradient_fold(fz, s, kn, c, m, sz);
    g[0] = mc_separable_eval(taps, n, o, m, dx, sy, sz, 0);
    g[1] = mc_separable_eval(taps, n, o, m, sx, dy, sz, 0);
    g[2] = mc_separable_eval(taps, n, o, m, sx, sy, dz, 0);
}

MC_FN void mc_gradient_eval(
    const mc_real* taps, mc_i32 n, mc_i32 o, mc_real fx, mc_real fy, mc_real fz, mc_real* g) {
    const mc_real d[3] = {MC_REAL(-0.5), MC_REAL(0.0), MC_REAL(0.5)};
    const mc_real s[3] = {MC_REAL(0.0), MC_REAL(1.0), MC_REAL(0.0)};
    mc_gradient_separable(taps, n, o, 4, MC_GRADIENT_LO, d, s, 3, fx, fy, fz, g);
}

MC_FN void mc_filtered_gradient_eval(
    const mc_real* taps, mc_i32 n, mc_i32 o, mc_real fx, mc_real fy, mc_real fz, mc_real* g) {
    const mc_real d[5] = {MC_REAL(-0.125), MC_REAL(-0.25), MC_REAL(0.0), MC_REAL(0.25),
                          MC_REAL(0.125)};
    const mc_real s[5] = {MC_REAL(0.0), MC_REAL(0.25), MC_REAL(0.5), MC_REAL(0.25), MC_REAL(0.0)};
    mc_gradient_separable(taps, n, o, 6, MC_FILTERED_GRADIENT_LO, d, s, 5, fx, fy, fz, g);
}
