/* Catmull-Rom reconstruction: the tricubic interpolating spline (C1, passes through the voxel
 * values, reproduces quadratics), tensor product of the 1D cardinal spline with tension 1/2
 * (Catmull & Rom 1974; Keys 1981 with a = -1/2).
 *
 * Support: one voxel before the cell and two after (lo 1, hi 2): 4 taps per axis. For the
 * offset f in [0,1) of the sample inside its cell the weights of the taps at -1, 0, 1, 2 are
 *   w0 = (-f^3 + 2f^2 - f) / 2,  w1 = (3f^3 - 5f^2 + 2) / 2,
 *   w2 = (-3f^3 + 4f^2 + f) / 2, w3 = (f^3 - f^2) / 2,
 * which sum to one. The spline is not bounded by the data: next to a step it overshoots, so
 * the transfer function lookup clamps into its domain.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */
#define MC_CATMULL_ROM_LO 1
#define MC_CATMULL_ROM_HI 2
/* Per axis the negative weights sum to at most 1/8 (at f = 1/2), so sum |w| <= 1.25 and the
 * value leaves its taps' range by at most (1.25^3 - 1) / 2 of it on each side. */
#define MC_CATMULL_ROM_OVERSHOOT (0.5 * (1.25 * 1.25 * 1.25 - 1.0))

MC_FN void mc_catmull_rom_weights(mc_real f, mc_real* w) {
    const mc_real f2 = f * f;
    const mc_real f3 = f2 * f;
    w[0] = MC_REAL(0.5) * (-f3 + MC_REAL(2.0) * f2 - f);
    w[1] = MC_REAL(0.5) * (MC_REAL(3.0) * f3 - MC_REAL(5.0) * f2 + MC_REAL(2.0));
    w[2] = MC_REAL(0.5) * (MC_REAL(-3.0) * f3 + MC_REAL(4.0) * f2 + f);
    w[3] = MC_REAL(0.5) * (f3 - f2);
}
