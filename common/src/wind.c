/*
 * Wind sounding parsing, validation and interpolation (see fp/wind.h).
 * A failed parse leaves the caller's profile untouched: rows are read into a
 * local profile that is copied out only once it validates.
 */
#include "fp/wind.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/fileutil.h"
#include "fp/geodesy.h"

void wind_components(double speed_mps, double dir_from_deg, double *east_mps,
                     double *north_mps)
{
  /* Blowing FROM dir means moving TOWARD dir + 180 deg. */
  double a = dir_from_deg * GEO_DEG;
  *east_mps = -speed_mps * sin(a);
  *north_mps = -speed_mps * cos(a);
}

static fp_status_t check_value(double v, double lo, double hi, const char *what,
                               const char *unit, const char *where, fp_error_t *err)
{
  if (!isfinite(v))
    return fp_fail(err, FP_ERR_NONFINITE, "%s: %s = %g is not finite", where, what, v);
  if (v < lo || v > hi)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s = %g %s is out of range [%g, %g]", where,
                   what, v, unit, lo, hi);
  return FP_OK;
}

/* `where` names the level in messages: "file.wind:12" or "station: level 3". */
static fp_status_t validate_level(const wind_profile_t *p, size_t k, const char *where,
                                  fp_error_t *err)
{
  const wind_level_t *l = &p->level[k];
  fp_status_t rc;
  if ((rc = check_value(l->alt_msl_m, WIND_ALT_MIN_M, WIND_ALT_MAX_M, "altitude", "m",
                        where, err)) != FP_OK)
    return rc;
  if ((rc = check_value(l->speed_mps, 0.0, WIND_SPEED_MAX_MPS, "wind speed", "m/s",
                        where, err)) != FP_OK)
    return rc;
  if ((rc = check_value(l->dir_from_deg, 0.0, 360.0, "wind direction", "deg", where,
                        err)) != FP_OK)
    return rc;
  if (p->has_thermo) {
    if ((rc = check_value(l->temp_k, WIND_TEMP_MIN_K, WIND_TEMP_MAX_K, "temperature",
                          "K", where, err)) != FP_OK)
      return rc;
    if ((rc = check_value(l->pressure_pa, WIND_PRESS_MIN_PA, WIND_PRESS_MAX_PA,
                          "pressure", "Pa", where, err)) != FP_OK)
      return rc;
  }
  if (k > 0) {
    double prev = p->level[k - 1].alt_msl_m;
    if (l->alt_msl_m == prev)
      return fp_fail(err, FP_ERR_DUPLICATE, "%s: altitude %g m appears twice", where,
                     l->alt_msl_m);
    if (l->alt_msl_m < prev)
      return fp_fail(err, FP_ERR_ORDER,
                     "%s: altitude %g m is below the previous level's %g m "
                     "(levels must increase)", where, l->alt_msl_m, prev);
  }
  if (p->has_thermo && k > 0 && l->pressure_pa >= p->level[k - 1].pressure_pa)
    return fp_fail(err, FP_ERR_ORDER,
                   "%s: pressure %g Pa does not fall with altitude (previous "
                   "level %g Pa)", where, l->pressure_pa,
                   p->level[k - 1].pressure_pa);
  return FP_OK;
}

bool wind_has_time(const wind_profile_t *p)
{
  return isfinite(p->t_utc_s);
}

bool wind_has_place(const wind_profile_t *p)
{
  return isfinite(p->lat_deg) && isfinite(p->lon_deg);
}

void wind_clear_time_place(wind_profile_t *p)
{
  p->t_utc_s = p->lat_deg = p->lon_deg = NAN;
}

/* The sounding's time and place: each NAN (unknown) or in range. */
static fp_status_t validate_time_place(const wind_profile_t *p, const char *where,
                                       fp_error_t *err)
{
  fp_status_t rc;
  if (!isnan(p->t_utc_s) &&
      (rc = check_value(p->t_utc_s, WIND_TIME_MIN_UTC_S, WIND_TIME_MAX_UTC_S, "time_utc_s",
                        "s", where, err)) != FP_OK)
    return rc;
  if (isnan(p->lat_deg) != isnan(p->lon_deg))
    return fp_fail(err, FP_ERR_MISSING, "%s: the sounding's place needs both lat_deg and "
                   "lon_deg (only %s given)", where, isnan(p->lat_deg) ? "lon_deg" : "lat_deg");
  if (!isnan(p->lat_deg) &&
      ((rc = check_value(p->lat_deg, -90.0, 90.0, "lat_deg", "deg", where, err)) != FP_OK ||
       (rc = check_value(p->lon_deg, -180.0, 360.0, "lon_deg", "deg", where, err)) != FP_OK))
    return rc;
  return FP_OK;
}

fp_status_t wind_validate(const wind_profile_t *p, const char *source, fp_error_t *err)
{
  fp_status_t trc = validate_time_place(p, source, err);
  if (trc != FP_OK)
    return trc;
  if (p->n == 0)
    return fp_fail(err, FP_ERR_MISSING, "%s: the sounding has no levels", source);
  if (p->n > WIND_MAX_LEVELS)
    return fp_fail(err, FP_ERR_RANGE, "%s: %zu levels, at most %d allowed", source, p->n,
                   WIND_MAX_LEVELS);
  for (size_t k = 0; k < p->n; k++) {
    char where[300];
    snprintf(where, sizeof where, "%s: level %zu", source, k);
    fp_status_t rc = validate_level(p, k, where, err);
    if (rc != FP_OK)
      return rc;
  }
  return FP_OK;
}

/* Parse one number token; strtod accepts "nan" and "inf", which the range
 * check then rejects with a clear message. */
static bool parse_number(const char *tok, double *v)
{
  char *end;
  errno = 0;
  *v = strtod(tok, &end);
  return end != tok && *end == '\0';
}

fp_status_t wind_parse(const char *text, const char *source, wind_profile_t *out,
                       fp_error_t *err)
{
  wind_profile_t tmp; /* about 10 kB: fine on the stack, and reentrant */
  wind_profile_t *p = &tmp;
  memset(p, 0, sizeof *p);
  wind_clear_time_place(p);
  int ncols_expected = 0;
  size_t lineno = 0;
  const char *s = text;
  while (*s) {
    const char *eol = strchr(s, '\n');
    size_t len = eol ? (size_t)(eol - s) : strlen(s);
    char line[512];
    lineno++;
    if (len >= sizeof line)
      return fp_fail(err, FP_ERR_SYNTAX, "%s:%zu: line longer than %zu characters", source,
                     lineno, sizeof line - 1);
    memcpy(line, s, len);
    line[len] = '\0';
    s = eol ? eol + 1 : s + len;
    char *hash = strchr(line, '#');
    if (hash)
      *hash = '\0';
    char *tok[8];
    int nt = 0;
    for (char *t = strtok(line, " \t\r,"); t; t = strtok(NULL, " \t\r,")) {
      if (nt == 8)
        break;
      tok[nt++] = t;
    }
    if (nt == 0)
      continue;
    /* Header keys: the sounding's time and place, before the first level. */
    static const char *const keys[3] = { "time_utc_s", "lat_deg", "lon_deg" };
    int key = -1;
    for (int i = 0; i < 3; i++)
      if (strcmp(tok[0], keys[i]) == 0)
        key = i;
    if (key >= 0) {
      double *slot = key == 0 ? &p->t_utc_s : key == 1 ? &p->lat_deg : &p->lon_deg;
      double v;
      if (nt != 2)
        return fp_fail(err, FP_ERR_SYNTAX, "%s:%zu: %s takes one value (%d given)", source,
                       lineno, keys[key], nt - 1);
      if (p->n > 0)
        return fp_fail(err, FP_ERR_ORDER, "%s:%zu: %s after the first level (header keys "
                       "come first)", source, lineno, keys[key]);
      if (!isnan(*slot))
        return fp_fail(err, FP_ERR_DUPLICATE, "%s:%zu: %s given twice", source, lineno,
                       keys[key]);
      if (!parse_number(tok[1], &v))
        return fp_fail(err, FP_ERR_SYNTAX, "%s:%zu: %s: '%s' is not a number", source, lineno,
                       keys[key], tok[1]);
      char where[300];
      snprintf(where, sizeof where, "%s:%zu", source, lineno);
      fp_status_t rc = check_value(v, key == 0 ? WIND_TIME_MIN_UTC_S : key == 1 ? -90.0 : -180.0,
                                   key == 0 ? WIND_TIME_MAX_UTC_S : key == 1 ? 90.0 : 360.0,
                                   keys[key], key == 0 ? "s" : "deg", where, err);
      if (rc != FP_OK)
        return rc;
      *slot = v;
      continue;
    }
    if (nt != 3 && nt != 5)
      return fp_fail(err, FP_ERR_SYNTAX,
                     "%s:%zu: %d columns; expected 3 (alt_msl_m speed_mps dir_from_deg) "
                     "or 5 (... temp_K pressure_Pa)", source, lineno, nt);
    if (ncols_expected == 0)
      ncols_expected = nt;
    else if (nt != ncols_expected)
      return fp_fail(err, FP_ERR_SYNTAX,
                     "%s:%zu: %d columns where earlier rows have %d (every row needs "
                     "the same columns)", source, lineno, nt, ncols_expected);
    if (p->n >= WIND_MAX_LEVELS)
      return fp_fail(err, FP_ERR_RANGE, "%s:%zu: more than %d levels", source, lineno,
                     WIND_MAX_LEVELS);
    double v[5] = { 0, 0, 0, NAN, NAN };
    static const char *const names[5] = { "altitude", "wind speed", "wind direction",
                                          "temperature", "pressure" };
    for (int c = 0; c < nt; c++)
      if (!parse_number(tok[c], &v[c]))
        return fp_fail(err, FP_ERR_SYNTAX, "%s:%zu: column %d (%s): '%s' is not a number",
                       source, lineno, c + 1, names[c], tok[c]);
    p->has_thermo = (nt == 5);
    wind_level_t *l = &p->level[p->n];
    l->alt_msl_m = v[0];
    l->speed_mps = v[1];
    l->dir_from_deg = v[2];
    l->temp_k = v[3];
    l->pressure_pa = v[4];
    char where[300];
    snprintf(where, sizeof where, "%s:%zu", source, lineno);
    fp_status_t rc = validate_level(p, p->n, where, err);
    if (rc != FP_OK)
      return rc;
    p->n++;
  }
  if (p->n == 0)
    return fp_fail(err, FP_ERR_MISSING, "%s: no data rows (expected alt_msl_m speed_mps "
                   "dir_from_deg per line)", source);
  fp_status_t trc = validate_time_place(p, source, err);
  if (trc != FP_OK)
    return trc;
  *out = *p;
  return FP_OK;
}

fp_status_t wind_load_file(const char *path, wind_profile_t *out, fp_error_t *err)
{
  char *text = NULL;
  fp_status_t rc = fp_read_text_file(path, 1 << 20, &text, err);
  if (rc != FP_OK)
    return rc;
  rc = wind_parse(text, path, out, err);
  free(text);
  return rc;
}

void wind_at(const wind_profile_t *p, double alt_msl_m, double *east_mps, double *north_mps)
{
  size_t n = p->n;
  if (n == 0) {
    *east_mps = *north_mps = 0.0;
    return;
  }
  size_t k;
  double w;
  if (alt_msl_m <= p->level[0].alt_msl_m) {
    k = 0;
    w = 0.0;
  } else if (alt_msl_m >= p->level[n - 1].alt_msl_m) {
    k = n - 1;
    w = 0.0;
  } else {
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      size_t mid = (lo + hi) / 2;
      if (p->level[mid].alt_msl_m <= alt_msl_m)
        lo = mid;
      else
        hi = mid;
    }
    k = lo;
    w = (alt_msl_m - p->level[lo].alt_msl_m) / (p->level[hi].alt_msl_m - p->level[lo].alt_msl_m);
  }
  double e0, n0;
  wind_components(p->level[k].speed_mps, p->level[k].dir_from_deg, &e0, &n0);
  if (w > 0.0) {
    double e1, n1;
    wind_components(p->level[k + 1].speed_mps, p->level[k + 1].dir_from_deg, &e1, &n1);
    e0 += w * (e1 - e0);
    n0 += w * (n1 - n0);
  }
  *east_mps = e0;
  *north_mps = n0;
}
