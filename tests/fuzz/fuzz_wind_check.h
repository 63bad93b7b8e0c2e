/*
 * The invariants of a wind profile every fuzz target that makes one checks
 * (fuzz_wind, fuzz_mission): 1 to WIND_MAX_LEVELS levels, each in range
 * (fp/wind.h), at strictly ascending altitudes.
 */
#ifndef FP_FUZZ_WIND_CHECK_H
#define FP_FUZZ_WIND_CHECK_H

#include "fuzz_input.h"

#include "fp/wind.h"

static inline void fz_check_wind_levels(const wind_profile_t *w)
{
  FZ_CHECK(w->n >= 1 && w->n <= WIND_MAX_LEVELS);
  for (size_t k = 0; k < w->n; k++) {
    const wind_level_t *l = &w->level[k];
    FZ_CHECK_IN(l->alt_msl_m, WIND_ALT_MIN_M, WIND_ALT_MAX_M);
    FZ_CHECK_IN(l->speed_mps, 0.0, WIND_SPEED_MAX_MPS);
    FZ_CHECK_IN(l->dir_from_deg, 0.0, 360.0);
    if (k > 0)
      FZ_CHECK(l->alt_msl_m > w->level[k - 1].alt_msl_m);
  }
}

#endif
