/*
 * The property tests' random numbers: xorshift64 (Marsaglia 2003) from a
 * fixed seed the test states, so every machine and run draws the same
 * cases.  Not for anything but tests.
 */
#ifndef FP_TEST_RNG_H
#define FP_TEST_RNG_H

#include <stdint.h>

/* Uniform in [lo, hi) from the state *s (non-zero), advanced. */
static inline double test_uni(uint64_t *s, double lo, double hi)
{
  *s ^= *s << 13;
  *s ^= *s >> 7;
  *s ^= *s << 17;
  return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

#endif
