/* Ambient occlusion: how much of the classified medium surrounds the sample.
 *
 * Over the (2R + 2)^3 voxels around the sample's cell (support lo R, hi R + 1), each voxel's
 * extinction sigma(v) (from the transfer function) is weighted by a tent of half-width R + 1
 * centred on the sample along each axis, normalised to sum to one (a tent of integer half-width
 * h sampled at unit spacing sums to h^2 wherever it sits). The local optical depth over the
 * radius is tau = R * sum w sigma and the occlusion factor exp(-strength * tau): 1 in empty
 * space, falling inside dense regions. It scales the ambient and diffuse terms of the shading
 * (shading_shared.h), or the emission when shading is off.
 *
 * The sums are those of a separable filter (separable_shared.h), each tap's value classified
 * first. The march path classifies each voxel once as it enters the ring and sums each plane's
 * taps along the sampling axis once for the tile (device/kernels/raycast.cl), in the same order
 * and with the same fused multiply-adds, so every path gives the same factor.
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */
#define MC_AO_MAX_RADIUS 3

/* The occlusion's sums are unrolled in a GPU's programs up to radius 2 (6 taps an axis) where
 * the taps are in the sums' order (MC_TAPS_SUM_ORDERED), so that they are read at constant
 * indices, which a GPU compiler keeps in registers where an index known only at run time kept
 * them off chip. Radius 3's 512 taps do not fit, and unrolled they made the march spill more
 * than the array held; with bilateral's block, read at strides known only at run time, the
 * unrolled sums took more registers and stack, not less; and in a CPU device's programs
 * (MC_OUTLINE_COLD, device/kernels/ray.cl), where the array stays in cache, they made the
 * direct path slower (docs/BENCHMARKS.md). The sums are the same either way. */
#ifndef MC_AO_UNROLL
#if MC_TAPS_SUM_ORDERED && MC_AO_RADIUS <= 2 && !MC_OUTLINE_COLD
#define MC_AO_UNROLL MC_UNROLL
#define MC_AO_BOUND(m) MC_UNROLL_BOUND(m, 2 * MC_AO_RADIUS + 2)
#else
#define MC_AO_UNROLL
#define MC_AO_BOUND(m) (m)
#endif
#endif

MC_FN void mc_ao_weights(mc_real f, mc_i32 R, mc_real* w) {
    const mc_real h = (mc_real)(R + 1);
    const mc_real norm = MC_REAL(1.0) / (h * h);
    MC_UNROLL
    for (mc_i32 t = 0; t < 2 * R + 2; ++t) {
        const mc_real d = mc_fabs((mc_real)(t - R) - f);
        w[t] = d < h ? (h - d) * norm : MC_REAL(0.0);
    }
}

/* The occlusion factor exp(-strength tau) from the weighted sum of extinctions, sum w sigma. */
MC_FN mc_real mc_ao_factor(mc_real weightedSigma, mc_i32 R, mc_real strength) {
    return mc_exp(-strength * (mc_real)R * weightedSigma);
}

/* taps: n^3 gathered block, the occlusion's first tap at block index o, laid out as sumOrdered
 * says (separable_shared.h);
 * axis: the ray's sampling axis, which the sum runs along first, as the separable filters do
 * (separable_shared.h), so that the march path can form that sum once per plane of a tile. */
MC_FN mc_real mc_ao_eval(const mc_real* taps,
                         mc_i32 n,
                         mc_i32 o,
                         mc_i32 R,
                         mc_real fx,
                         mc_real fy,
                         mc_real fz,
                         const MC_GLOBAL float* table,
                         mc_real tfLo,
                         mc_real tfScale,
                         mc_i32 tfSize,
                         mc_real strength,
                         mc_i32 axis,
                         mc_i32 sumOrdered) {
    mc_real wx[2 * MC_AO_MAX_RADIUS + 2], wy[2 * MC_AO_MAX_RADIUS + 2],
        wz[2 * MC_AO_MAX_RADIUS + 2];
    mc_ao_weights(fx, R, wx);
    mc_ao_weights(fy, R, wy);
    mc_ao_weights(fz, R, wz);
    const mc_i32 m = 2 * R + 2;
    /* The order of mc_separable_eval. */
    mc_i32 stride[3];
    mc_real wa[MC_SEPARABLE_MAX_TAPS], wu[MC_SEPARABLE_MAX_TAPS], wv[MC_SEPARABLE_MAX_TAPS];
    mc_separable_order(n, axis, sumOrdered, m, wx, wy, wz, stride, wa, wu, wv);
    const mc_i32 sa = stride[0], su = stride[1], sv = stride[2];
    const mc_i32 start = (o * n + o) * n + o;
    mc_real sum = MC_REAL(0.0);
    MC_AO_UNROLL
    for (mc_i32 v = 0; v < MC_AO_BOUND(m); ++v) {
        if (v < m) {
            mc_real plane = MC_REAL(0.0);
            MC_AO_UNROLL
            for (mc_i32 u = 0; u < MC_AO_BOUND(m); ++u) {
                if (u < m) {
                    mc_real line = MC_REAL(0.0);
                    MC_AO_UNROLL
                    for (mc_i32 a = 0; a < MC_AO_BOUND(m); ++a) {
                        if (a < m) {
                            const mc_real x = taps[start + a * sa + u * su + v * sv];
                            line =
                                mc_fma(wa[a], mc_tf_sigma(table, tfLo, tfScale, tfSize, x), line);
                        }
                    }
                    plane = mc_fma(wu[u], line, plane);
                }
            }
            sum = mc_fma(wv[v], plane, sum);
        }
    }
    return mc_ao_factor(sum, R, strength);
}
