/* Portability layer between OpenCL C 1.2 and C++17 for the headers that both compilers read
 * (filters/ *_shared.h, device/frame_shared.h). It is the only file that knows which compiler is
 * reading. Shared headers use: MC_FN on functions, MC_GLOBAL / MC_CONST on pointers, mc_real for
 * the arithmetic type of filter math (float on the device; float or double in C++, chosen by
 * the includer), MC_UNROLL and MC_UNROLL_BOUND on loops, and the mc_* maths wrappers below. */
#ifndef MC_CL_COMPAT_H
#define MC_CL_COMPAT_H

#if defined(__OPENCL_C_VERSION__) || defined(__OPENCL_VERSION__)
#define MC_OPENCL 1
/* Filter code is small and its loop bounds are compile-time constants once inlined: forcing
 * both keeps the taps of a sample in registers instead of a stack array (PoCL's inliner and
 * unroller leave them as calls and loops otherwise; docs/BENCHMARKS.md). */
#define MC_FN static inline __attribute__((always_inline))
#define MC_UNROLL _Pragma("unroll")
/* The bound of an unrolled loop of n iterations, n at most max: on the device the constant max,
 * the body guarded by i < n, so that the unroller sees a constant trip count even where n
 * becomes a constant only late (clang left the sums' innermost loops of the gradient programs
 * as loops over run-time indices, and their taps off chip: docs/BENCHMARKS.md); n in C++. */
#define MC_UNROLL_BOUND(n, max) (max)
#define MC_GLOBAL __global
#define MC_CONST __constant
typedef int mc_i32;
typedef uint mc_u32;
typedef float mc_real;
#define mc_floor floor
#define mc_fabs fabs
#define mc_sqrt sqrt
#define mc_exp exp
#define mc_fmin fmin
#define mc_fmax fmax
#define mc_pow pow
#define mc_fma __builtin_fmaf
/* 2^k as a float, k in [-126, 127]: the exponent field written directly. */
#define mc_pow2i(k) as_float(((k) + 127) << 23)
#define MC_REAL(x) x##f
#else
#include <cmath>
#include <cstdint>
#include <cstring>
#define MC_FN inline
#define MC_UNROLL
#define MC_UNROLL_BOUND(n, max) (n)
#define MC_GLOBAL
#define MC_CONST
typedef std::int32_t mc_i32;
typedef std::uint32_t mc_u32;
#define mc_floor std::floor
#define mc_fabs std::fabs
#define mc_sqrt std::sqrt
#define mc_exp std::exp
#define mc_fmin std::fmin
#define mc_fmax std::fmax
#define mc_pow std::pow
#define mc_fma std::fma
inline float mc_pow2i(std::int32_t k) {
    const std::uint32_t bits = static_cast<std::uint32_t>(k + 127) << 23;
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}
#define MC_REAL(x) static_cast<mc_real>(x)
#endif

#endif /* MC_CL_COMPAT_H */
