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
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */
#define MC_AO_MAX_RADIUS 3

MC_FN void mc_ao_weights(mc_real f, mc_i32 R, mc_real* w) {
    const mc_real h = (mc_real)(R + 1);
    const mc_real norm = MC_REAL(1.0) / (h * h);
    for (mc_i32 t = 0; t < 2 * R + 2; ++t) {
        const mc_real d = mc_fabs((mc_real)(t - R) - f);
        w[t] = d < h ? (h - d) * norm : MC_REAL(0.0);
    }
}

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
                         mc_real strength) {
    mc_real wx[2 * MC_AO_MAX_RADIUS + 2], wy[2 * MC_AO_MAX_RADIUS + 2],
        wz[2 * MC_AO_MAX_RADIUS + 2];
    mc_ao_weights(fx, R, wx);
    mc_ao_weights(fy, R, wy);
    mc_ao_weights(fz, R, wz);
    const mc_i32 m = 2 * R + 2;
    mc_real tau = MC_REAL(0.0);
    for (mc_i32 z = 0; z < m; ++z) {
        mc_real plane = MC_REAL(0.0);
        for (mc_i32 y = 0; y < m; ++y) {
            mc_real row = MC_REAL(0.0);
            for (mc_i32 x = 0; x < m; ++x) {
                const mc_real v = taps[((z + o) * n + (y + o)) * n + (x + o)];
                row += wx[x] * mc_tf_sigma(table, tfLo, tfScale, tfSize, v);
            }
            plane += wy[y] * row;
        }
        tau += wz[z] * plane;
    }
    return mc_exp(-strength * (mc_real)R * tau);
}
