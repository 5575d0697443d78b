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

// Small accessors in the hot loops must inline at -O2 too (GCC's -O2 inliner leaves some out of line).
#if defined(__GNUC__) || defined(__clang__)
#define TSPACE_INLINE inline __attribute__((always_inline))
#else
#define TSPACE_INLINE inline
#endif
