/* exp(x) - 1 in float for the compositing of every path (mc_composite), one source for the
 * device and the C++ tests. The device library's expm1 is a call on PoCL that no vectoriser
 * crosses and that cost a fifth of a march kernel's time (docs/BENCHMARKS.md); this one is a
 * dozen inlined multiply-adds.
 *
 * Method: x = k ln2 + r with k = round(x / ln2) and |r| <= ln2 / 2 (Cody-Waite: ln2 in two
 * parts, the first with few enough bits that k ln2_hi is exact for the k used here), then
 *   expm1(r) = r + r^2 (1/2! + r (1/3! + ... + r / 9!))   (Taylor; the remainder of degree 10 is
 *                                                           below 2^-30 of the result)
 *   expm1(x) = 2^k expm1(r) + (2^k - 1),
 * where 2^k - 1 is exact in float for k >= -24 (half an ulp off at k = -25, the last k before
 * the result is -1), so the result is rounded once more after the polynomial. Against double
 * expm1, checked over every float: at most 0.88 ulp for x <= 0 (the compositing's range) and
 * 1.44 ulp for x > 0 (tests/stability_values_test.cpp samples both).
 *
 * Range: x in [-inf, 88]. Below -17.5 the float result is -1 (e^x is under half an ulp of 1);
 * above 88 it is +inf (never reached by the compositing, whose argument is <= 0); NaN gives
 * NaN. The multiply-adds are explicit so the device and C++ compute the same bits. */
#ifndef MC_EXPM1_SHARED_H
#define MC_EXPM1_SHARED_H

#include "device/cl_compat.h"

MC_FN float mc_expm1f(float x) {
    const float xc = mc_fmin(mc_fmax(x, -17.5f), 88.0f);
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
    const float em1r = mc_fma(r * r, poly, r);
    const float scale = mc_pow2i((mc_i32)k); /* 2^k, k in [-25, 127] */
    const float result = mc_fma(scale, em1r, scale - 1.0f);
    /* Out of range (and NaN, which the clamp above turned into a number) by selection, so
     * that the code stays straight-line. */
    return x != x ? x : (x > 88.0f ? INFINITY : (x < -17.5f ? -1.0f : result));
}

#endif /* MC_EXPM1_SHARED_H */
