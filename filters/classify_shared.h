/* One sample from its gathered taps to emitted colour and extinction: value reconstruction,
 * transfer function, ambient occlusion and gradient shading, as configured. Every kernel path
 * and the C++ reference call this, so a sample means the same thing everywhere.
 *
 * taps: n^3 block whose cell base sits at block index `lo` on each axis (lo = the largest
 * support before the cell over the components in use), laid out as MC_TAPS_SUM_ORDERED says
 * (filters/all_filters_shared.h); f: offset in the cell; view: unit world-space direction
 * towards the eye (used by shading only). Writes rgbs = (r, g, b, sigma).
 *
 * Shared between the OpenCL program and the C++ reference; see trilinear_shared.h. */

/* The reconstructed value of a sample (the value filter alone), from its row of
 * filters/filter_table_shared.h: a separable filter's weights along each axis, then their sum
 * (separable_shared.h); another filter's eval. lo: the taps' block index of the sample's cell;
 * param: the filter's parameter (McShading.bilateralRangeK); axis: the ray's sampling axis,
 * which sets the order of the separable sums, 0 where there is none. On the device the filter
 * is a constant and the other rows fold away. */
#define MC_SEPARABLE_VALUE(flo, fhi, weights)                                          \
    mc_real wx[(flo) + (fhi) + 1], wy[(flo) + (fhi) + 1], wz[(flo) + (fhi) + 1];       \
    weights(f[0], wx);                                                                 \
    weights(f[1], wy);                                                                 \
    weights(f[2], wz);                                                                 \
    return mc_separable_eval(taps, n, lo - (flo), (flo) + (fhi) + 1, wx, wy, wz, axis, \
                             MC_TAPS_SUM_ORDERED);
#define MC_ROW_VALUE_EVAL(kind, name, part, id, flo, fhi, sep, weights, eval, ...) \
    MC_IF_VALUE_##part(if (valueFilter == (id)) {                                  \
        MC_IF_SEPARABLE_##sep(MC_SEPARABLE_VALUE(flo, fhi, weights),               \
                              return eval(taps, n, lo - (flo), f, param, axis);)   \
    })
MC_FN mc_real mc_value_eval_with(const mc_real* taps,
                                 mc_i32 n,
                                 mc_i32 lo,
                                 mc_i32 valueFilter,
                                 mc_real param,
                                 const mc_real* f,
                                 mc_i32 axis) {
    MC_FILTER_TABLE(MC_ROW_VALUE_EVAL)
    return MC_REAL(0.0); /* not a value filter: the host names rows only */
}
#undef MC_ROW_VALUE_EVAL
#undef MC_SEPARABLE_VALUE

/* mc_value_eval_with, the parameter from the shading. */
MC_FN mc_real mc_value_eval(const mc_real* taps,
                            mc_i32 n,
                            mc_i32 lo,
                            mc_i32 valueFilter,
                            const MC_CONST McShading* shading,
                            const mc_real* f,
                            mc_i32 axis) {
    return mc_value_eval_with(taps, n, lo, valueFilter, (mc_real)shading->bilateralRangeK, f, axis);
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
    mc_gradient_eval(gradient, taps, n, lo - mc_gradient_lo(gradient), f, axis, MC_TAPS_SUM_ORDERED,
                     g);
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
                                   tfScale, tfSize, (mc_real)shading->aoStrength, axis,
                                   MC_TAPS_SUM_ORDERED);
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
    /* NOLINTNEXTLINE(modernize-use-nullptr): OpenCL C reads this header too; it has no nullptr */
    mc_classify_value(v, taps, 0, n, lo, gradient, aoRadius, f, table, tfLo, tfScale, tfSize,
                      shading, view, axis, rgbs);
}
