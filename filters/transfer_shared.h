/* Transfer function lookup, the classification every sample goes through: linear
 * interpolation in a table of `size` entries (r, g, b, sigma) spanning values [lo, lo + 1 /
 * scale]. Values outside (cubic overshoot) clamp to the ends, and NaN maps to the low end.
 * sigma is the extinction per voxel of index-space path length; rgb the emitted colour.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */

MC_FN mc_real mc_tf_position(mc_real v, mc_real lo, mc_real scale, mc_i32 size, mc_i32* i) {
    mc_real u = (v - lo) * scale;
    u = u > MC_REAL(0.0) ? u : MC_REAL(0.0); /* also maps NaN to 0 */
    u = u < MC_REAL(1.0) ? u : MC_REAL(1.0);
    const mc_real x = u * (mc_real)(size - 1);
    mc_i32 k = (mc_i32)x;
    k = k < size - 2 ? k : size - 2;
    *i = k;
    return x - (mc_real)k;
}

MC_FN void mc_tf_lookup(
    const MC_GLOBAL float* table, mc_real lo, mc_real scale, mc_i32 size, mc_real v, mc_real* out) {
    mc_i32 i;
    const mc_real w = mc_tf_position(v, lo, scale, size, &i);
    MC_UNROLL
    for (mc_i32 c = 0; c < 4; ++c) {
        const mc_real a = (mc_real)table[4 * i + c], b = (mc_real)table[4 * (i + 1) + c];
        out[c] = a + w * (b - a);
    }
}

MC_FN mc_real
mc_tf_sigma(const MC_GLOBAL float* table, mc_real lo, mc_real scale, mc_i32 size, mc_real v) {
    mc_i32 i;
    const mc_real w = mc_tf_position(v, lo, scale, size, &i);
    const mc_real a = (mc_real)table[4 * i + 3], b = (mc_real)table[4 * (i + 1) + 3];
    return a + w * (b - a);
}
