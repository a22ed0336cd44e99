/* Evaluation of a separable (tensor-product) filter from gathered taps.
 *
 * Taps are gathered once per sample into an n x n x n block, taps[(z * n + y) * n + x], where
 * block index o + (x, y, z) holds the voxel at cell base + (x, y, z) - lo of the filter that
 * uses m taps per axis; every component of a render (value, gradient, occlusion) reads its own
 * sub-block of the same gathered taps. The sum runs x first, then y, then z: every kernel path
 * and the float C++ reference add in this same order, so their results agree bit for bit.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */

MC_FN mc_real mc_separable_eval(const mc_real* taps,
                                mc_i32 n,
                                mc_i32 o,
                                mc_i32 m,
                                const mc_real* wx,
                                const mc_real* wy,
                                const mc_real* wz) {
    mc_real sum = MC_REAL(0.0);
    MC_UNROLL
    for (mc_i32 z = 0; z < m; ++z) {
        mc_real plane = MC_REAL(0.0);
        MC_UNROLL
        for (mc_i32 y = 0; y < m; ++y) {
            mc_real row = MC_REAL(0.0);
            const mc_i32 rowStart = ((z + o) * n + (y + o)) * n + o;
            MC_UNROLL
            for (mc_i32 x = 0; x < m; ++x) {
                row += wx[x] * taps[rowStart + x];
            }
            plane += wy[y] * row;
        }
        sum += wz[z] * plane;
    }
    return sum;
}
