/*
 * Wind soundings: a vertical profile of horizontal wind (and optionally
 * temperature and pressure) measured at one station.
 *
 * Text format (docs/configuration.md, "Wind sounding format"): one level per line, whitespace separated,
 *   alt_msl_m  speed_mps  dir_from_deg  [temp_K  pressure_Pa]
 * optionally preceded by header lines "time_utc_s VALUE", "lat_deg VALUE",
 * "lon_deg VALUE" (the sounding's time and place; lat and lon together).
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
  /* When and where the sounding was taken (its first fix): UTC seconds
   * since 1970, WGS-84 degrees; NAN when unknown (wind_has_time(),
   * wind_has_place()). */
  double t_utc_s;
  double lat_deg, lon_deg;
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
#define WIND_TIME_MIN_UTC_S 0.0
#define WIND_TIME_MAX_UTC_S 4102444800.0 /* 2100-01-01 */

/* Whether the sounding states its time, and its place. */
bool wind_has_time(const wind_profile_t *p);
bool wind_has_place(const wind_profile_t *p);

/* Mark time and place unknown (NAN): for profiles built by hand. */
void wind_clear_time_place(wind_profile_t *p);

/* Parse sounding text.  `source` names it in messages ("file.wind").
 * On error `out` is unchanged and err says source:line, column and value. */
fp_status_t wind_parse(const char *text, const char *source, wind_profile_t *out,
                       fp_error_t *err);

/* Read and parse a sounding file. */
fp_status_t wind_load_file(const char *path, wind_profile_t *out, fp_error_t *err);

/* Check a profile however it was built (file, DDS sample).  `source` names
 * it in messages; level k is reported as "level k".  Time and place are each
 * NAN (unknown) or in range (time in [WIND_TIME_MIN_UTC_S,
 * WIND_TIME_MAX_UTC_S], lat in [-90, 90], lon in [-180, 360]); lat and lon
 * are known together or not at all. */
fp_status_t wind_validate(const wind_profile_t *p, const char *source, fp_error_t *err);

/* Wind vector (toward east, toward north, m/s) at an altitude: components
 * interpolated linearly in altitude, held constant beyond the ends. */
void wind_at(const wind_profile_t *p, double alt_msl_m, double *east_mps, double *north_mps);

/* Components of a (speed, from-direction) pair. */
void wind_components(double speed_mps, double dir_from_deg, double *east_mps,
                     double *north_mps);

#endif
