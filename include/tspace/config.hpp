// tspace: configuration macros shared by every header.
#pragma once

#include <cassert>

#define TSPACE_VERSION_MAJOR 0
#define TSPACE_VERSION_MINOR 1
#define TSPACE_VERSION_PATCH 0

// Preconditions in the hot path are asserts (stb/meshoptimizer style); define TSPACE_ASSERT before including
// any tspace header to route them to your engine's assert. Errors a caller can cause with data (bad indices,
// NaN) are never asserts: they are reported in tspace::Report.
#ifndef TSPACE_ASSERT
#define TSPACE_ASSERT(condition) assert(condition)
#endif

// Separate compilation (optional). Header-only by default: every translation unit that calls an entry point
// (generate_tangents, generate_mikktspace_corners, generate_mikktspace, weld_corner_frames) compiles all the
// passes behind it, each vector width of each method, which costs tens of seconds per file. With
// TSPACE_SEPARATE_COMPILATION defined for the whole project, those entry points are only declared, and the one
// file that also defines TSPACE_IMPLEMENTATION before including <tspace/tspace.hpp> compiles them:
//   // tspace.cpp
//   #define TSPACE_IMPLEMENTATION
//   #include <tspace/tspace.hpp>
// The definitions are the same either way (the tests build one way, the examples and tools the other).
#if defined(TSPACE_SEPARATE_COMPILATION)
#define TSPACE_ENTRY_POINT  // external linkage: defined once, in the TSPACE_IMPLEMENTATION file
#if defined(TSPACE_IMPLEMENTATION)
#define TSPACE_DEFINE_ENTRY_POINTS 1
#else
#define TSPACE_DEFINE_ENTRY_POINTS 0
#endif
#else
#define TSPACE_ENTRY_POINT inline
#define TSPACE_DEFINE_ENTRY_POINTS 1
#endif

// Small accessors in the hot loops must inline at -O2 too (GCC's -O2 inliner leaves some out of line).
// TSPACE_LAMBDA_INLINE goes after a lambda's parameter list; TSPACE_NOINLINE keeps rare paths out of loops.
#if defined(__GNUC__) || defined(__clang__)
#define TSPACE_INLINE inline __attribute__((always_inline))
#define TSPACE_LAMBDA_INLINE __attribute__((always_inline))
#define TSPACE_NOINLINE __attribute__((noinline))
#else
#define TSPACE_INLINE inline
#define TSPACE_LAMBDA_INLINE
#define TSPACE_NOINLINE
#endif

// Exact float arithmetic: the numeric headers open TSPACE_EXACT_FP_BEGIN after their includes and close it
// with TSPACE_EXACT_FP_END, so no multiply and add of theirs is contracted into an FMA, whatever
// -ffp-contract or -march (-mfma, x86-64-v3) the caller builds with. Contraction rounds once instead of
// twice, where the compiler chooses: the scalar and vector passes would then differ in the last bits, and
// one binary would give different tangents on CPUs that dispatch to different vector widths.
#if defined(__clang__)
#define TSPACE_EXACT_FP_BEGIN _Pragma("float_control(push)") _Pragma("clang fp contract(off)")
#define TSPACE_EXACT_FP_END _Pragma("float_control(pop)")
#elif defined(__GNUC__)
#define TSPACE_EXACT_FP_BEGIN _Pragma("GCC push_options") _Pragma("GCC optimize(\"fp-contract=off\")")
#define TSPACE_EXACT_FP_END _Pragma("GCC pop_options")
#else
#define TSPACE_EXACT_FP_BEGIN
#define TSPACE_EXACT_FP_END
#endif

// The AVX-512 regions (fast, flat, simd, mikktspace) open TSPACE_AVX512_REGION_BEGIN and close it with
// TSPACE_AVX512_REGION_END. GCC 12's _mm512_undefined_* (used inside its gather, sqrt, insert and extract
// intrinsics) initialise a variable from itself, which raises -Wuninitialized, or -Wmaybe-uninitialized
// where the region is inlined into a caller (-march=native). One definition, so no region misses one.
#if defined(__GNUC__) && !defined(__clang__)
#define TSPACE_AVX512_REGION_BEGIN                                                                            \
    _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")                  \
        _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#define TSPACE_AVX512_REGION_END _Pragma("GCC diagnostic pop")
#else
#define TSPACE_AVX512_REGION_BEGIN
#define TSPACE_AVX512_REGION_END
#endif

// Square roots in the hot loops. std::sqrt must set errno for a negative argument, so unless the caller
// builds with -fno-math-errno, GCC calls libm's sqrtf from every site it cannot prove non-negative, and
// every vector register is spilled around the call (the fast loop spent a quarter of its time there).
// sqrtss/sqrtsd give the same correctly rounded IEEE root (and NaN for a negative or NaN argument).
// TSPACE_NO_SIMD (defined by the caller) selects the portable scalar code everywhere, as on a CPU without
// SSE2; CI runs the suite so, since those branches are otherwise only compiled on other architectures.
#if !defined(TSPACE_NO_SIMD) && (defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2))
#define TSPACE_HAVE_SSE2 1
#include <emmintrin.h>
namespace tspace::detail {
TSPACE_INLINE float root(float x) { return _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(x))); }
TSPACE_INLINE double root(double x) { return _mm_cvtsd_f64(_mm_sqrt_sd(_mm_set_sd(x), _mm_set_sd(x))); }
}  // namespace tspace::detail
#else
#define TSPACE_HAVE_SSE2 0
#include <cmath>
namespace tspace::detail {
TSPACE_INLINE float root(float x) { return std::sqrt(x); }
TSPACE_INLINE double root(double x) { return std::sqrt(x); }
}  // namespace tspace::detail
#endif
