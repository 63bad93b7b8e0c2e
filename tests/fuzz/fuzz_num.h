/*
 * A number from the fuzz bytes that is often plausible: a selector byte
 * picks a raw double (every NaN, infinity and huge value), a small integer
 * at one of a few scales, or a special value, so that inputs reach both the
 * validators' refusals and the code behind them.
 */
#ifndef FP_FUZZ_NUM_H
#define FP_FUZZ_NUM_H

#include <float.h>

#include "fuzz_input.h"

static inline double fz_num(fz_t *f, double scale)
{
  static const double special[] = { (double)NAN, (double)INFINITY, -(double)INFINITY, 0.0, -0.0,
                                    1e300, -1e300, DBL_MIN, 1e11, 9.9e9 };
  uint8_t sel = fz_u8(f);
  switch (sel % 8) {
  case 0: return fz_double(f);
  case 1: return special[fz_u8(f) % (sizeof special / sizeof special[0])];
  default: return (double)(int16_t)fz_u16(f) * scale * (double)(sel % 8);
  }
}

#endif
