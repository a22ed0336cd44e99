/* Evaluation of a separable (tensor-product) filter from gathered taps.
 *
 * Taps are gathered once per sample into an n x n x n block, where block index o + (x, y, z)
 * holds the voxel at cell base + (x, y, z) - lo of the filter that uses m taps per axis; every
 * component of a render (value, gradient, occlusion) reads its own sub-block of the same
 * gathered taps. The block has one of two layouts: x fastest, taps[(z * n + y) * n + x] (the C++
 * reference, and the programs whose sampling axis is a constant or whose value filter reads
 * the block by position); or in the sums' order (sumOrdered), the sampling axis fastest, then
 * the lower-numbered other axis, then the higher, which the device gathers where the axis is
 * known only at run time: the sums then read the block at constant indices, which a GPU
 * compiler keeps in registers, and the loads' addresses carry the axis instead (device/kernels/
 * ray.cl). Both layouts give the same sums: the same taps, in the same order.
 *
 * The sum runs along `axis` first (the ray's sampling axis; 0 where there is none), then along
 * the lower-numbered other axis, then the higher one. Every kernel path and the float C++
 * reference add in this same order, so their results agree bit for bit; and the first sum is
 * the one a plane of samples shares, so the marching cache can form it once per plane for all
 * rays of a tile (device/kernels/raycast.cl). Each step is an explicit fused multiply-add: a
 * device compiler may fuse a multiply and an add or not, differently in differently shaped
 * code (PoCL fuses regardless of FP_CONTRACT), and an explicit fma leaves it no choice.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */

/* Most taps per axis of a separable sum (the occlusion's 2R + 2 for R = 3). */
#define MC_SEPARABLE_MAX_TAPS 8

/* sum over v of wv * (sum over u of wu * (sum over a of wa * taps[start + a sa + u su + v sv])) */
MC_FN mc_real mc_separable_sum(const mc_real* taps,
                               mc_i32 start,
                               mc_i32 m,
                               mc_i32 sa,
                               mc_i32 su,
                               mc_i32 sv,
                               const mc_real* wa,
                               const mc_real* wu,
                               const mc_real* wv) {
    mc_real sum = MC_REAL(0.0);
    MC_UNROLL
    for (mc_i32 v = 0; v < MC_UNROLL_BOUND(m, MC_SEPARABLE_MAX_TAPS); ++v) {
        if (v < m) {
            mc_real plane = MC_REAL(0.0);
            MC_UNROLL
            for (mc_i32 u = 0; u < MC_UNROLL_BOUND(m, MC_SEPARABLE_MAX_TAPS); ++u) {
                if (u < m) {
                    mc_real line = MC_REAL(0.0);
                    MC_UNROLL
                    for (mc_i32 a = 0; a < MC_UNROLL_BOUND(m, MC_SEPARABLE_MAX_TAPS); ++a) {
                        if (a < m)
                            line = mc_fma(wa[a], taps[start + a * sa + u * su + v * sv], line);
                    }
                    plane = mc_fma(wu[u], line, plane);
                }
            }
            sum = mc_fma(wv[v], plane, sum);
        }
    }
    return sum;
}

/* The strides in an n^3 block laid out x fastest of the axis summed first for sampling axis
 * `axis`, then of the lower-numbered other axis, then of the higher: stride[3]. */
MC_FN void mc_sum_strides(mc_i32 n, mc_i32 axis, mc_i32* stride) {
    stride[0] = axis == 0 ? 1 : (axis == 1 ? n : n * n);
    stride[1] = axis == 0 ? n : 1;
    stride[2] = axis == 2 ? n : n * n;
}

/* The order of the sums for sampling axis `axis` in an n^3 block: the strides of the axis summed
 * first, then of the lower-numbered other axis, then of the higher (stride[3]; 1, n and n^2 in
 * a block laid out in that order, sumOrdered), and the m weights of each, copied from those of
 * x, y and z into wa, wu, wv. Arithmetic and value
 * selects rather than a branch per axis, so that a program whose axis is known only at run time
 * holds one copy of each unrolled sum, not three; and copies rather than selected pointers,
 * which kept the weights of the constant-axis programs in memory. */
MC_FN void mc_separable_order(mc_i32 n,
                              mc_i32 axis,
                              mc_i32 sumOrdered,
                              mc_i32 m,
                              const mc_real* wx,
                              const mc_real* wy,
                              const mc_real* wz,
                              mc_i32* stride,
                              mc_real* wa,
                              mc_real* wu,
                              mc_real* wv) {
    mc_sum_strides(n, axis, stride);
    stride[0] = sumOrdered ? 1 : stride[0];
    stride[1] = sumOrdered ? n : stride[1];
    stride[2] = sumOrdered ? n * n : stride[2];
    MC_UNROLL
    for (mc_i32 t = 0; t < MC_UNROLL_BOUND(m, MC_SEPARABLE_MAX_TAPS); ++t) {
        if (t < m) {
            wa[t] = axis == 0 ? wx[t] : (axis == 1 ? wy[t] : wz[t]);
            wu[t] = axis == 0 ? wy[t] : wx[t];
            wv[t] = axis == 2 ? wy[t] : wz[t];
        }
    }
}

MC_FN mc_real mc_separable_eval(const mc_real* taps,
                                mc_i32 n,
                                mc_i32 o,
                                mc_i32 m,
                                const mc_real* wx,
                                const mc_real* wy,
                                const mc_real* wz,
                                mc_i32 axis,
                                mc_i32 sumOrdered) {
    mc_i32 stride[3];
    mc_real wa[MC_SEPARABLE_MAX_TAPS], wu[MC_SEPARABLE_MAX_TAPS], wv[MC_SEPARABLE_MAX_TAPS];
    mc_separable_order(n, axis, sumOrdered, m, wx, wy, wz, stride, wa, wu, wv);
    return mc_separable_sum(taps, (o * n + o) * n + o, m, stride[0], stride[1], stride[2], wa, wu,
                            wv);
}
