/* Mitchell-Netravali reconstruction (Mitchell & Netravali 1988, B = C = 1/3): the cubic
 * BC-spline the authors recommend, between the interpolating Catmull-Rom (B = 0, C = 1/2) and
 * the smoothing B-spline (B = 1, C = 0). A test-only filter (its row in
 * filters/filter_table_shared.h is not listed for --filter): it is the separable filter that
 * the tests add by the recipe of docs/ARCHITECTURE.md, this header and one row, and render on
 * every kernel path.
 *
 * The 1D kernel, |x| < 1: (7|x|^3 - 12x^2 + 16/3) / 6; 1 <= |x| < 2: (-7/3|x|^3 + 12x^2 - 20|x|
 * + 32/3) / 6. Support lo 1, hi 2; the weights of the taps at -1, 0, 1, 2 for the offset f:
 *   w0 = (-7f^3 + 15f^2 - 9f + 1) / 18,  w1 = (21f^3 - 36f^2 + 16) / 18,
 *   w2 = (-21f^3 + 27f^2 + 9f + 1) / 18, w3 = (7f^3 - 6f^2) / 18,
 * which sum to one and reproduce linear fields. It does not interpolate (at f = 0 the weights
 * are 1/18, 16/18, 1/18, 0), and w0 = -(1 - f)^2 (7f - 1) / 18 and w3 = -f^2 (6 - 7f) / 18 dip
 * below zero: their sum is at least -5/72 (at f = 1/2), so sum |w| <= 41/36 per axis and the
 * value leaves its taps' range by at most ((41/36)^3 - 1) / 2 of it on each side.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */
#define MC_VALUE_MITCHELL_NETRAVALI 4
#define MC_MITCHELL_NETRAVALI_LO 1
#define MC_MITCHELL_NETRAVALI_HI 2
#define MC_MITCHELL_NETRAVALI_OVERSHOOT \
    (0.5 * ((41.0 / 36.0) * (41.0 / 36.0) * (41.0 / 36.0) - 1.0))

MC_FN void mc_mitchell_netravali_weights(mc_real f, mc_real* w) {
    const mc_real f2 = f * f;
    const mc_real f3 = f2 * f;
    const mc_real k = MC_REAL(1.0) / MC_REAL(18.0);
    w[0] = k * (MC_REAL(-7.0) * f3 + MC_REAL(15.0) * f2 - MC_REAL(9.0) * f + MC_REAL(1.0));
    w[1] = k * (MC_REAL(21.0) * f3 - MC_REAL(36.0) * f2 + MC_REAL(16.0));
    w[2] = k * (MC_REAL(-21.0) * f3 + MC_REAL(27.0) * f2 + MC_REAL(9.0) * f + MC_REAL(1.0));
    w[3] = k * (MC_REAL(7.0) * f3 - MC_REAL(6.0) * f2);
}
