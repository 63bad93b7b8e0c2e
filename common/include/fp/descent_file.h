/*
 * Recorded descents: a body's GPS track at about 1 Hz from release to the
 * surface, with the sonde's own measurements (format: docs/configuration.md,
 * "Descent file format"; the shared EUREC4A dropsonde files are in it).
 *
 *   # comment lines
 *   t_utc_s,latitude_deg,longitude_deg,height_m,pressure_pa,temperature_k,
 *   relative_humidity_pct,wind_speed_mps,wind_from_deg
 *   one row per fix; the first four columns required, the last five may be empty
 *
 * Invariant of an fp_descent_t that fp_descent_load() returned: n >= 2, times
 * strictly increase, every position finite and in range, the last fix within
 * FP_DESCENT_SURFACE_MAX_M of the surface (sea level), optional values NAN
 * where empty and in range otherwise.  Nothing here reads DDS.
 */
#ifndef FP_DESCENT_FILE_H
#define FP_DESCENT_FILE_H

#include <stddef.h>

#include "fp/status.h"
#include "fp/wind.h"

#define FP_DESCENT_COLUMNS 9
/* A descent must end this close to the surface (m above sea level) to be a
 * descent with a known end point (issue 18, "Bad input"). */
#define FP_DESCENT_SURFACE_MAX_M 200.0
#define FP_DESCENT_MAX_BYTES (64u * 1024u * 1024u)

typedef struct fp_descent_fix {
  double t_utc_s;
  double lat_deg, lon_deg;
  double height_m;        /* above sea level (geopotential) */
  double pressure_pa;     /* NAN where empty */
  double temperature_k;   /* NAN where empty */
  double rh_pct;          /* NAN where empty */
  double wind_speed_mps;  /* NAN where empty */
  double wind_from_deg;   /* NAN where empty */
  size_t line;            /* its line in the file (messages); 0 when not read */
} fp_descent_fix_t;

typedef struct fp_descent {
  char name[64];      /* file name without directory and ".csv" */
  char platform[16];  /* part of the name before the first '_' ("HALO") */
  size_t n;
  fp_descent_fix_t *fix;  /* n fixes, owned; fp_descent_free() releases */
} fp_descent_t;

/* Read a descent file.  On error *out is untouched and err names the file,
 * the line and the column ("d.csv:17: column 3 (longitude_deg): 'x' is not a
 * number"); on success the caller owns out->fix. */
fp_status_t fp_descent_load(const char *path, fp_descent_t *out, fp_error_t *err);

/* Parse descent text (what fp_descent_load() does after reading the file);
 * `source` names it in messages and gives name and platform. */
fp_status_t fp_descent_parse(const char *text, const char *source, fp_descent_t *out,
                             fp_error_t *err);

/* Release a descent's fixes; NULL or an empty descent is a no-op. */
void fp_descent_free(fp_descent_t *d);

/* Index of the fix at or just before time t (0 when t is before the first). */
size_t fp_descent_index_at(const fp_descent_t *d, double t_utc_s);

/* Horizontal distance (m) between two positions on a local sphere of the
 * WGS-84 mean radius; good to 0.5 % over the tens of km a descent spans. */
double fp_descent_distance_m(double lat1_deg, double lon1_deg, double lat2_deg,
                             double lon2_deg);

/* East and north offsets (m) of (lat, lon) from (lat0, lon0), local
 * equirectangular; the inverse is fp_descent_offset_position(). */
void fp_descent_offset_m(double lat0_deg, double lon0_deg, double lat_deg, double lon_deg,
                         double *east_m, double *north_m);
void fp_descent_offset_position(double lat0_deg, double lon0_deg, double east_m,
                                double north_m, double *lat_deg, double *lon_deg);

/* Where and when a descent measured the air, for a sounding taken from it:
 * the time of its first fix and the mean position of its fixes. */
typedef struct fp_descent_place {
  double t_utc_s;
  double lat_deg, lon_deg;
} fp_descent_place_t;

/* A sounding from a descent's profile, binned in height: bins of bin_m
 * (> 0) from the surface up to the highest fix; per bin the mean wind
 * (from the sonde's wind columns where it has them, else from its GPS drift
 * between consecutive fixes from its deployment fix on: fixes before it,
 * stale, relocated or still carrying the aircraft's speed, are no wind;
 * fp_descent_fit_deployment()), the mean temperature and the pressure
 * (log-mean); bins with no wind are left out.  Temperature and pressure are
 * interpolated (ln p linear) into bins that lack them; when no bin has both
 * the profile has no thermodynamics.  Levels at most WIND_MAX_LEVELS (wider
 * bins are used if needed).  The result passes wind_validate() and states
 * its time (the first fix) and place (the mean position of the fixes);
 * `place` (may be NULL) gets the same.  FP_ERR_MISSING when fewer
 * than two bins have wind. */
fp_status_t fp_descent_sounding(const fp_descent_t *d, double bin_m, wind_profile_t *out,
                                fp_descent_place_t *place, fp_error_t *err);

#endif
