/* One sample from its gathered taps to emitted colour and extinction: value reconstruction,
 * transfer function, ambient occlusion and gradient shading, as configured. Every kernel path
 * and the C++ reference call this, so a sample means the same thing everywhere.
 *
 * taps: n^3 block whose cell base sits at block index `lo` on each axis (lo = the largest
 * support before the cell over the components in use); f: offset in the cell; view: unit
 * world-space direction towards the eye (used by shading only). Writes rgbs = (r, g, b, sigma).
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */

/* The reconstructed value of a sample (the value filter alone); axis: the ray's sampling axis,
 * which sets the order of the separable sums (separable_shared.h), 0 where there is none. */
MC_FN mc_real mc_value_eval(const mc_real* taps,
                            mc_i32 n,
                            mc_i32 lo,
                            mc_i32 valueFilter,
                            const MC_CONST McShading* shading,
                            const mc_real* f,
                            mc_i32 axis) {
    if (valueFilter == MC_VALUE_CATMULL_ROM)
        return mc_catmull_rom_eval(taps, n, lo - MC_CATMULL_ROM_LO, f[0], f[1], f[2], axis);
    if (valueFilter == MC_VALUE_BSPLINE)
        return mc_bspline_eval(taps, n, lo - MC_BSPLINE_LO, f[0], f[1], f[2], axis);
    if (valueFilter == MC_VALUE_BILATERAL) {
        return mc_bilateral_eval(taps, n, lo - MC_BILATERAL_LO, f[0], f[1], f[2],
                                 (mc_real)shading->bilateralRangeK, axis);
    }
    return mc_trilinear_eval(taps, n, lo - MC_TRILINEAR_LO, f[0], f[1], f[2], axis);
}

/* The index-space gradient of a sample (gradient != MC_GRADIENT_NONE), summed along the ray's
 * sampling axis first as the value is; writes g[3]. */
MC_FN void mc_gradient_select(const mc_real* taps,
                              mc_i32 n,
                              mc_i32 lo,
                              mc_i32 gradient,
                              const mc_real* f,
                              mc_i32 axis,
                              mc_real* g) {
    mc_gradient_eval(gradient, taps, n, lo - mc_gradient_lo(gradient), f, axis, g);
}

/* The parts of a sample that the march path evaluates from its plane sums, once for the rays of
 * a tile, and hands in (device/kernels/raycast.cl): the occlusion factor and the gradient, each
 * where the render has it. */
typedef struct McFromSums {
    mc_real ao;
    mc_real g[3];
} McFromSums;

/* Everything of mc_classify after the transfer function, on its r, g, b, sigma in rgbs: ambient
 * occlusion and gradient shading (these two read the taps; without them `taps` is not read).
 * fromSums: null, or the sample's occlusion factor and gradient already evaluated, which then
 * are not evaluated from the taps. */
MC_FN void mc_classify_shade(const mc_real* taps,
                             const McFromSums* fromSums,
                             mc_i32 n,
                             mc_i32 lo,
                             mc_i32 gradient,
                             mc_i32 aoRadius,
                             const mc_real* f,
                             const MC_GLOBAL float* table,
                             mc_real tfLo,
                             mc_real tfScale,
                             mc_i32 tfSize,
                             const MC_CONST McShading* shading,
                             const mc_real* view,
                             mc_i32 axis,
                             mc_real* rgbs) {
    if (!(rgbs[3] > MC_REAL(0.0)))
        return; /* transparent: nothing to shade */
    mc_real ao = MC_REAL(1.0);
    if (aoRadius > 0) {
        ao = fromSums ? fromSums->ao
                      : mc_ao_eval(taps, n, lo - aoRadius, aoRadius, f[0], f[1], f[2], table, tfLo,
                                   tfScale, tfSize, (mc_real)shading->aoStrength, axis);
    }
    if (gradient != MC_GRADIENT_NONE) {
        mc_real g[3];
        if (fromSums) {
            g[0] = fromSums->g[0];
            g[1] = fromSums->g[1];
            g[2] = fromSums->g[2];
        } else {
            mc_gradient_select(taps, n, lo, gradient, f, axis, g);
        }
        mc_shade(shading, g, view, ao, rgbs);
    } else if (aoRadius > 0) {
        rgbs[0] *= ao;
        rgbs[1] *= ao;
        rgbs[2] *= ao;
    }
}

/* Everything of mc_classify after the value v: the transfer function, then mc_classify_shade. */
MC_FN void mc_classify_value(mc_real v,
                             const mc_real* taps,
                             const McFromSums* fromSums,
                             mc_i32 n,
                             mc_i32 lo,
                             mc_i32 gradient,
                             mc_i32 aoRadius,
                             const mc_real* f,
                             const MC_GLOBAL float* table,
                             mc_real tfLo,
                             mc_real tfScale,
                             mc_i32 tfSize,
                             const MC_CONST McShading* shading,
                             const mc_real* view,
                             mc_i32 axis,
                             mc_real* rgbs) {
    mc_tf_lookup(table, tfLo, tfScale, tfSize, v, rgbs);
    mc_classify_shade(taps, fromSums, n, lo, gradient, aoRadius, f, table, tfLo, tfScale, tfSize,
                      shading, view, axis, rgbs);
}

MC_FN void mc_classify(const mc_real* taps,
                       mc_i32 n,
                       mc_i32 lo,
                       mc_i32 valueFilter,
                       mc_i32 gradient,
                       mc_i32 aoRadius,
                       const mc_real* f,
                       const MC_GLOBAL float* table,
                       mc_real tfLo,
                       mc_real tfScale,
                       mc_i32 tfSize,
                       const MC_CONST McShading* shading,
                       const mc_real* view,
                       mc_i32 axis,
                       mc_real* rgbs) {
    const mc_real v = mc_value_eval(taps, n, lo, valueFilter, shading, f, axis);
    mc_classify_value(v, taps, 0, n, lo, gradient, aoRadius, f, table, tfLo, tfScale, tfSize,
                      shading, view, axis, rgbs);
}
