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

MC_FN mc_real mc_bilateral_eval(
    const mc_real* taps, mc_i32 n, mc_i32 o, mc_real fx, mc_real fy, mc_real fz, mc_real rangeK) {
    /* exp(-|n|^2 / 2) for |n|^2 = 0, 1, 2, 3 */
    const mc_real ws[4] = {MC_REAL(1.0), MC_REAL(0.60653065971263342), MC_REAL(0.36787944117144233),
                           MC_REAL(0.22313016014842982)};
    mc_real corner[8];
    for (mc_i32 c = 0; c < 8; ++c) {
        const mc_i32 cx = 1 + (c & 1), cy = 1 + ((c >> 1) & 1), cz = 1 + (c >> 2);
        const mc_real vc = taps[((cz + o) * n + (cy + o)) * n + (cx + o)];
        mc_real num = MC_REAL(0.0), den = MC_REAL(0.0);
        for (mc_i32 z = -1; z <= 1; ++z) {
            for (mc_i32 y = -1; y <= 1; ++y) {
                for (mc_i32 x = -1; x <= 1; ++x) {
                    const mc_real v = taps[((cz + z + o) * n + (cy + y + o)) * n + (cx + x + o)];
                    const mc_real dv = v - vc;
                    const mc_real w = ws[x * x + y * y + z * z] * mc_exp(-(dv * rangeK) * dv);
                    num += w * v;
                    den += w;
                }
            }
        }
        corner[c] = num / den; /* den >= 1: the centre's weight is 1 */
    }
    const mc_real gx = MC_REAL(1.0) - fx, gy = MC_REAL(1.0) - fy, gz = MC_REAL(1.0) - fz;
    return gz * (gy * (gx * corner[0] + fx * corner[1]) + fy * (gx * corner[2] + fx * corner[3])) +
           fz * (gy * (gx * corner[4] + fx * corner[5]) + fy * (gx * corner[6] + fx * corner[7]));
}
