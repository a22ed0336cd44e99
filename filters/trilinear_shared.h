/* Trilinear reconstruction: linear interpolation of the 8 corners of the sample's cell.
 *
 * Support: the cell's base corner and the next one along each axis (lo 0, hi 1), so a brick
 * needs no halo before its core and one voxel after it. Weights (1 - f, f) sum to one and
 * reproduce linear fields exactly.
 *
 * Shared between the OpenCL program and the C++ reference (filters/filter.h); C subset of
 * base/cl_compat.h with mc_real as arithmetic type. Included through all_filters_shared.h
 * only; no include guard, because C++ reads it once per mc_real (float and double). */
#define MC_TRILINEAR_LO 0
#define MC_TRILINEAR_HI 1

MC_FN void mc_trilinear_weights(mc_real f, mc_real* w) {
    w[0] = MC_REAL(1.0) - f;
    w[1] = f;
}

/* taps: n^3 gathered block laid out x fastest, the filter's first tap at block index o
 * (separable_shared.h). */
MC_FN mc_real mc_trilinear_eval(
    const mc_real* taps, mc_i32 n, mc_i32 o, mc_real fx, mc_real fy, mc_real fz, mc_i32 axis) {
    mc_real wx[2], wy[2], wz[2];
    mc_trilinear_weights(fx, wx);
    mc_trilinear_weights(fy, wy);
    mc_trilinear_weights(fz, wz);
    return mc_separable_eval(taps, n, o, 2, wx, wy, wz, axis, 0);
}
