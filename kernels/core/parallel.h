// Loop macros: the one place that decides how a kernel loop runs.
//
//   ODEM_OFFLOAD_DEVICE   defined for the offload builds (host-device, nvptx): loops become
//                         `target teams distribute parallel for`, data are device pointers.
//   otherwise             loops are `parallel for` on the host cores.
//
// ODEM_FOR and ODEM_FOR_REDUCE (one reduction variable) take the list of views / device pointers the loop reads. They are passed
// `firstprivate`: copied bitwise, never looked up in the mapping table (they already hold device
// addresses from omp_target_alloc) and never copied back. Scalars are firstprivate by default.
// GCC's nvptx back end needs `simd` on the inner level, or the warp lanes idle.
#pragma once

#define ODEM_PRAGMA(...) _Pragma(#__VA_ARGS__)

#if defined(ODEM_OFFLOAD_DEVICE)
#  if defined(__GNUC__) && !defined(__clang__)
#    define ODEM_LOOP_DIRECTIVE target teams distribute parallel for simd
#  else
#    define ODEM_LOOP_DIRECTIVE target teams distribute parallel for
#  endif
#  define ODEM_FOR(...) ODEM_PRAGMA(omp ODEM_LOOP_DIRECTIVE firstprivate(__VA_ARGS__))
#  define ODEM_FOR_REDUCE(reduction_clause, ...) \
     ODEM_PRAGMA(omp ODEM_LOOP_DIRECTIVE reduction(reduction_clause) firstprivate(__VA_ARGS__))
// Any clauses, written out (several reductions, say); firstprivate is valid on both paths.
#  define ODEM_FOR_CLAUSES(...) ODEM_PRAGMA(omp ODEM_LOOP_DIRECTIVE __VA_ARGS__)
// One device thread (small serial steps such as the scan of block sums).
#  define ODEM_SERIAL(...) ODEM_PRAGMA(omp target firstprivate(__VA_ARGS__))
// ODEM_FOR, on the CPU with the threads only if cond (a loop too short to pay for them); the
// device runs it always (cond is only evaluated: a statement of its own, so never the unbraced
// body of an if).
#  define ODEM_FOR_IF(cond, ...) (void)(cond); ODEM_FOR(__VA_ARGS__)
#else
#  define ODEM_FOR(...) ODEM_PRAGMA(omp parallel for schedule(static))
#  define ODEM_FOR_REDUCE(reduction_clause, ...) \
     ODEM_PRAGMA(omp parallel for schedule(static) reduction(reduction_clause))
#  define ODEM_FOR_CLAUSES(...) ODEM_PRAGMA(omp parallel for schedule(static) __VA_ARGS__)
#  define ODEM_SERIAL(...)
#  define ODEM_FOR_IF(cond, ...) ODEM_PRAGMA(omp parallel for schedule(static) if(cond))
#endif

#define ODEM_ATOMIC_CAPTURE ODEM_PRAGMA(omp atomic capture)
#define ODEM_ATOMIC_UPDATE ODEM_PRAGMA(omp atomic update)
#define ODEM_ATOMIC_WRITE ODEM_PRAGMA(omp atomic write)

// A function whose body must be in place for its caller's loop to vectorise (the CPU build's
// simd loops). Plain inline in the offload builds: GCC 12's nvptx offload compiler crashes
// (ompdevlow) on an always_inline function with loops called in a target region.
#if defined(ODEM_OFFLOAD_DEVICE)
#  define ODEM_ALWAYS_INLINE inline
#else
#  define ODEM_ALWAYS_INLINE inline __attribute__((always_inline))
#endif

// Functions called inside kernels.
#define ODEM_DEVICE_BEGIN ODEM_PRAGMA(omp declare target)
#define ODEM_DEVICE_END ODEM_PRAGMA(omp end declare target)
