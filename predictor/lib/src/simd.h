/*
 * TRAJ_SIMD marks the hot loops (right-hand side, vector kernels): GCC builds
 * them twice, for x86-64-v3 (AVX2 + FMA) and for the baseline, and picks one
 * at load time for the CPU at hand, so one binary runs on any x86-64 range
 * computer.  Off elsewhere and under the sanitizers (ifunc resolvers run
 * before their runtime is up).
 */
#ifndef TRAJ_SIMD_H
#define TRAJ_SIMD_H

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_UNDEFINED__)
#define TRAJ_SIMD __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define TRAJ_SIMD
#endif

#endif
