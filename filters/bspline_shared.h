/* Cubic B-spline reconstruction: the tricubic approximating spline (C2, smooths: it does not
 * pass through the voxel values, and it reproduces polynomials up to degree one exactly; a
 * quadratic gains the constant bias f''/6 per axis).
 *
 * Support: lo 1, hi 2 (4 taps per axis). Weights of the taps at -1, 0, 1, 2 for the offset f:
 *   w0 = (1 - f)^3 / 6,            w1 = (3f^3 - 6f^2 + 4) / 6,
 *   w2 = (-3f^3 + 3f^2 + 3f + 1) / 6, w3 = f^3 / 6,
 * all non-negative and summing to one, so the result stays within the data range.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */
#define MC_BSPLINE_LO 1
#define MC_BSPLINE_HI 2

MC_FN void mc_bspline_weights(mc_real f, mc_real* w) {
    const mc_real f2 = f * f;
    const mc_real f3 = f2 * f;
    const mc_real g = MC_REAL(1.0) - f;
    const mc_real sixth = MC_REAL(1.0) / MC_REAL(6.0);
    w[0] = sixth * g * g * g;
    w[1] = sixth * (MC_REAL(3.0) * f3 - MC_REAL(6.0) * f2 + MC_REAL(4.0));
    w[2] = sixth * (MC_REAL(-3.0) * f3 + MC_REAL(3.0) * f2 + MC_REAL(3.0) * f + MC_REAL(1.0));
    w[3] = sixth * f3;
}
