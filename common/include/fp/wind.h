/*
 * Wind soundings: a vertical profile of horizontal wind (and optionally
 * temperature and pressure) measured at one station.
 *
 * Text format (docs/configuration.md, "Wind sounding format"): one level per line, whitespace separated,
 *   alt_msl_m  speed_mps  dir_from_deg  [temp_K  pressure_Pa]
 * '#' starts a comment; blank lines are ignored.  Direction is meteorological:
 * the direction the wind blows FROM, degrees clockwise from true north.
 * Either every row has 5 columns or every row has 3.  Altitudes strictly
 * increase.  Invariant of a wind_profile_t that passed wind_validate(): all of
 * the above holds and every value is finite and in range.
 */
#ifndef FP_WIND_H
#define FP_WIND_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/status.h"

#define WIND_MAX_LEVELS 256

typedef struct wind_level {
  double alt_msl_m;
  double speed_mps;
  double dir_from_deg;
  double temp_k;       /* NAN when the profile has no thermodynamics */
  double pressure_pa;  /* NAN when the profile has no thermodynamics */
} wind_level_t;

typedef struct wind_profile {
  size_t n;
  bool has_thermo;
  wind_level_t level[WIND_MAX_LEVELS];
} wind_profile_t;

/* Allowed ranges, used by wind_validate() and quoted in its messages. */
#define WIND_ALT_MIN_M (-500.0)
#define WIND_ALT_MAX_M 40000.0
#define WIND_SPEED_MAX_MPS 150.0
#define WIND_TEMP_MIN_K 150.0
#define WIND_TEMP_MAX_K 350.0
#define WIND_PRESS_MIN_PA 100.0
#define WIND_PRESS_MAX_PA 110000.0

/* Parse sounding text.  `source` names it in messages ("file.wind").
 * On error `out` is unchanged and err says source:line, column and value. */
fp_status_t wind_parse(const char *text, const char *source, wind_profile_t *out,
                       fp_error_t *err);

/* Read and parse a sounding file. */
fp_status_t wind_load_file(const char *path, wind_profile_t *out, fp_error_t *err);

/* Check a profile however it was built (file, DDS sample).  `source` names
 * it in messages; level k is reported as "level k". */
fp_status_t wind_validate(const wind_profile_t *p, const char *source, fp_error_t *err);

/* Wind vector (toward east, toward north, m/s) at an altitude: components
 * interpolated linearly in altitude, held constant beyond the ends. */
void wind_at(const wind_profile_t *p, double alt_msl_m, double *east_mps, double *north_mps);

/* Components of a (speed, from-direction) pair. */
void wind_components(double speed_mps, double dir_from_deg, double *east_mps,
                     double *north_mps);

#endif
