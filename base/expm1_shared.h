/* exp(x) - 1 and exp(x) in float for the compositing of every path (mc_composite), one source
 * for the device and the C++ tests. The device library's expm1 is a call on PoCL that no
 * vectoriser crosses and that cost a fifth of a march kernel's time, and its exp, although
 * inlined, is branchy code that keeps the march kernel's loop over rays from being vectorised
 * (docs/BENCHMARKS.md); these are a dozen inlined multiply-adds each, and both builds compute
 * the same bits.
 *
 * Method: x = k ln2 + r with k = round(x / ln2) and |r| <= ln2 / 2 (Cody-Waite: ln2 in two
 * parts, the first with few enough bits that k ln2_hi is exact for the k used here), then
 *   expm1(r) = r + r^2 (1/2! + r (1/3! + ... + r / 9!))   (Taylor; the remainder of degree 10 is
 *                                                           below 2^-30 of the result)
 *   expm1(x) = 2^k expm1(r) + (2^k - 1),   exp(x) = 2^k expm1(r) + 2^k,
 * where 2^k - 1 is exact in float for k >= -24 (half an ulp off at k = -25, the last k before
 * the result is -1), so the result is rounded once more after the polynomial. Against double
 * expm1, checked over every float: at most 0.88 ulp for x <= 0 (the compositing's range) and
 * 1.44 ulp for x > 0 (tests/stability_values_test.cpp samples both); exp, over every float
 * of [-87, 0], at most 0.99 ulp of double exp (the same test file samples it).
 *
 * Ranges: expm1 x in [-inf, 88]: below -17.5 the float result is -1 (e^x is under half an ulp
 * of 1); above 88 it is +inf (never reached by the compositing, whose argument is <= 0). exp
 * x in [-inf, 88]: below -87 the result is 0 (e^x is under 1.7e-38, where a transmittance no
 * longer shows), above 88 +inf. NaN gives NaN. The multiply-adds are explicit so the device
 * and C++ compute the same bits. */
#ifndef MC_EXPM1_SHARED_H
#define MC_EXPM1_SHARED_H

#include "base/cl_compat.h"

/* expm1(r) of the reduced argument of xc = k ln2 + r (xc in [-87, 88]); writes 2^k. */
MC_FN float mc_exp_reduced(float xc, float* scale) {
    /* 0.693359375 has 9 significant bits: k ln2_hi is exact for |k| < 2^15. */
    const float ln2Hi = 0.693359375f, ln2Lo = -2.12194440e-4f, invLn2 = 1.44269504f;
    const float k = mc_floor(mc_fma(xc, invLn2, 0.5f));
    const float r = mc_fma(-k, ln2Lo, mc_fma(-k, ln2Hi, xc));
    float poly = 1.0f / 362880.0f;
    poly = mc_fma(poly, r, 1.0f / 40320.0f);
    poly = mc_fma(poly, r, 1.0f / 5040.0f);
    poly = mc_fma(poly, r, 1.0f / 720.0f);
    poly = mc_fma(poly, r, 1.0f / 120.0f);
    poly = mc_fma(poly, r, 1.0f / 24.0f);
    poly = mc_fma(poly, r, 1.0f / 6.0f);
    poly = mc_fma(poly, r, 0.5f);
    *scale = mc_pow2i((mc_i32)k); /* 2^k, k in [-126, 127] */
    return mc_fma(r * r, poly, r);
}

MC_FN float mc_expm1f(float x) {
    float scale;
    const float em1r = mc_exp_reduced(mc_fmin(mc_fmax(x, -17.5f), 88.0f), &scale);
    const float result = mc_fma(scale, em1r, scale - 1.0f);
    /* Out of range (and NaN, which the clamp above turned into a number) by selection, so
     * that the code stays straight-line. */
    return x != x ? x : (x > 88.0f ? INFINITY : (x < -17.5f ? -1.0f : result));
}

MC_FN float mc_expf(float x) {
    float scale;
    const float em1r = mc_exp_reduced(mc_fmin(mc_fmax(x, -87.0f), 88.0f), &scale);
    const float result = mc_fma(scale, em1r, scale);
    return x != x ? x : (x > 88.0f ? INFINITY : (x < -87.0f ? 0.0f : result));
}

#endif /* MC_EXPM1_SHARED_H */
