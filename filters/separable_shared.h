/* Evaluation of a separable (tensor-product) reconstruction filter from its gathered taps.
 *
 * taps[(z * n + y) * n + x] holds the voxel at cell base + (x, y, z) - lo for x, y, z in [0, n),
 * n = lo + hi + 1; wx, wy, wz are the per-axis weights. The sum runs x first, then y, then z:
 * every path (direct, lockstep, march) and the float C++ reference add in this same order, so
 * their results agree bit for bit.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */

MC_FN mc_real mc_separable_eval(
    const mc_real* taps, mc_i32 n, const mc_real* wx, const mc_real* wy, const mc_real* wz) {
    mc_real sum = MC_REAL(0.0);
    for (mc_i32 z = 0; z < n; ++z) {
        mc_real plane = MC_REAL(0.0);
        for (mc_i32 y = 0; y < n; ++y) {
            mc_real row = MC_REAL(0.0);
            for (mc_i32 x = 0; x < n; ++x) {
                row += wx[x] * taps[(z * n + y) * n + x];
            }
            plane += wy[y] * row;
        }
        sum += wz[z] * plane;
    }
    return sum;
}
