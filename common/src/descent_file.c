/*
 * Recorded descent files (see fp/descent_file.h): reading, validation, and a
 * binned sounding from a descent's profile.  A failed load leaves the
 * caller's descent untouched: rows go into a local array handed over only
 * once the whole file has passed.
 */
#include "fp/descent_file.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/descent_mission.h"
#include "fp/fileutil.h"
#include "fp/geodesy.h"

static const char *const column_name[FP_DESCENT_COLUMNS] = {
  "t_utc_s", "latitude_deg", "longitude_deg", "height_m", "pressure_pa",
  "temperature_k", "relative_humidity_pct", "wind_speed_mps", "wind_from_deg"
};

/* Ranges of the columns; the optional ones use the sounding's limits. */
static const double column_lo[FP_DESCENT_COLUMNS] = {
  0.0, -90.0, -180.0, WIND_ALT_MIN_M, WIND_PRESS_MIN_PA, WIND_TEMP_MIN_K, 0.0, 0.0, 0.0
};
static const double column_hi[FP_DESCENT_COLUMNS] = {
  1e10, 90.0, 180.0, WIND_ALT_MAX_M, WIND_PRESS_MAX_PA, WIND_TEMP_MAX_K, 110.0,
  WIND_SPEED_MAX_MPS, 360.0
};
#define REQUIRED_COLUMNS 4

void fp_descent_free(fp_descent_t *d)
{
  if (!d)
    return;
  free(d->fix);
  d->fix = NULL;
  d->n = 0;
}

/* Name and platform from the source path: basename without ".csv". */
static void name_from_source(const char *source, fp_descent_t *d)
{
  const char *b = strrchr(source, '/');
  b = b ? b + 1 : source;
  size_t len = strlen(b);
  if (len > 4 && strcmp(b + len - 4, ".csv") == 0)
    len -= 4;
  if (len >= sizeof d->name)
    len = sizeof d->name - 1;
  memcpy(d->name, b, len);
  d->name[len] = '\0';
  size_t p = strcspn(d->name, "_");
  if (p >= sizeof d->platform)
    p = sizeof d->platform - 1;
  memcpy(d->platform, d->name, p);
  d->platform[p] = '\0';
}

/* Split a line at commas in place; returns the number of fields (at most
 * max; one more is reported as max + 1). */
static int split_fields(char *line, char **field, int max)
{
  int n = 0;
  char *s = line;
  for (;;) {
    char *c = strchr(s, ',');
    if (n == max)
      return max + 1;
    field[n++] = s;
    if (!c)
      break;
    *c = '\0';
    s = c + 1;
  }
  return n;
}

static bool is_blank(const char *s)
{
  for (; *s; s++)
    if (*s != ' ' && *s != '\t' && *s != '\r')
      return false;
  return true;
}

/* Trim surrounding blanks in place. */
static char *trim(char *s)
{
  while (*s == ' ' || *s == '\t')
    s++;
  size_t len = strlen(s);
  while (len > 0 && (s[len - 1] == ' ' || s[len - 1] == '\t' || s[len - 1] == '\r'))
    s[--len] = '\0';
  return s;
}

fp_status_t fp_descent_parse(const char *text, const char *source, fp_descent_t *out,
                             fp_error_t *err)
{
  fp_descent_t d;
  memset(&d, 0, sizeof d);
  name_from_source(source, &d);
  size_t cap = 0, lineno = 0, lowest_line = 0;
  double lowest_m = INFINITY;
  size_t *line_of = NULL; /* line of each fix, for messages after the read */
  bool header = false;
  fp_status_t rc = FP_OK;
  const char *s = text;
  char line[1024];
  while (*s) {
    const char *eol = strchr(s, '\n');
    size_t len = eol ? (size_t)(eol - s) : strlen(s);
    lineno++;
    if (len >= sizeof line) {
      rc = fp_fail(err, FP_ERR_SYNTAX, "%s:%zu: line longer than %zu characters", source,
                   lineno, sizeof line - 1);
      goto fail;
    }
    memcpy(line, s, len);
    line[len] = '\0';
    s = eol ? eol + 1 : s + len;
    if (line[0] == '#' || is_blank(line))
      continue;
    char *field[FP_DESCENT_COLUMNS];
    int nf = split_fields(line, field, FP_DESCENT_COLUMNS);
    if (nf != FP_DESCENT_COLUMNS) {
      rc = fp_fail(err, FP_ERR_SYNTAX,
                   nf > FP_DESCENT_COLUMNS
                       ? "%s:%zu: column %d: more than %d columns (expected t_utc_s, "
                         "latitude_deg, ..., wind_from_deg)"
                       : "%s:%zu: column %d: only %d columns; expected 9 (t_utc_s, "
                         "latitude_deg, ..., wind_from_deg)",
                   source, lineno, nf > FP_DESCENT_COLUMNS ? FP_DESCENT_COLUMNS + 1 : nf + 1,
                   nf > FP_DESCENT_COLUMNS ? FP_DESCENT_COLUMNS : nf);
      goto fail;
    }
    if (!header) {
      for (int c = 0; c < FP_DESCENT_COLUMNS; c++)
        if (strcmp(trim(field[c]), column_name[c]) != 0) {
          rc = fp_fail(err, FP_ERR_SYNTAX, "%s:%zu: column %d: header '%s' where '%s' "
                       "is expected", source, lineno, c + 1, field[c], column_name[c]);
          goto fail;
        }
      header = true;
      continue;
    }
    double v[FP_DESCENT_COLUMNS];
    for (int c = 0; c < FP_DESCENT_COLUMNS; c++) {
      char *f = trim(field[c]);
      if (*f == '\0') {
        if (c < REQUIRED_COLUMNS) {
          rc = fp_fail(err, FP_ERR_MISSING, "%s:%zu: column %d (%s): empty; a fix needs "
                       "time, latitude, longitude and height", source, lineno, c + 1,
                       column_name[c]);
          goto fail;
        }
        v[c] = NAN;
        continue;
      }
      char *end;
      v[c] = strtod(f, &end);
      if (end == f || *end != '\0') {
        rc = fp_fail(err, FP_ERR_SYNTAX, "%s:%zu: column %d (%s): '%s' is not a number",
                     source, lineno, c + 1, column_name[c], f);
        goto fail;
      }
      if (!isfinite(v[c]) || v[c] < column_lo[c] || v[c] > column_hi[c]) {
        rc = fp_fail(err, isfinite(v[c]) ? FP_ERR_RANGE : FP_ERR_NONFINITE,
                     "%s:%zu: column %d (%s): %s is out of range [%g, %g]", source, lineno,
                     c + 1, column_name[c], f, column_lo[c], column_hi[c]);
        goto fail;
      }
    }
    if (d.n > 0 && !(v[0] > d.fix[d.n - 1].t_utc_s)) {
      rc = fp_fail(err, FP_ERR_ORDER, "%s:%zu: column 1 (t_utc_s): %.3f does not increase "
                   "(line %zu has %.3f)", source, lineno, v[0], line_of[d.n - 1],
                   d.fix[d.n - 1].t_utc_s);
      goto fail;
    }
    if (d.n == cap) {
      size_t nc = cap ? 2 * cap : 1024;
      fp_descent_fix_t *nf2 = realloc(d.fix, nc * sizeof *nf2);
      size_t *nl = nf2 ? realloc(line_of, nc * sizeof *nl) : NULL;
      if (nf2)
        d.fix = nf2;
      if (!nl) {
        rc = fp_fail(err, FP_ERR_NOMEM, "%s:%zu: out of memory", source, lineno);
        goto fail;
      }
      line_of = nl;
      cap = nc;
    }
    fp_descent_fix_t *x = &d.fix[d.n];
    x->t_utc_s = v[0];
    x->lat_deg = v[1];
    x->lon_deg = v[2];
    x->height_m = v[3];
    x->pressure_pa = v[4];
    x->temperature_k = v[5];
    x->rh_pct = v[6];
    x->wind_speed_mps = v[7];
    x->wind_from_deg = v[8];
    x->line = lineno;
    line_of[d.n] = lineno;
    if (v[3] < lowest_m) {
      lowest_m = v[3];
      lowest_line = lineno;
    }
    d.n++;
  }
  if (!header) {
    rc = fp_fail(err, FP_ERR_MISSING, "%s:%zu: column 1: no header line (t_utc_s,"
                 "latitude_deg,...)", source, lineno);
    goto fail;
  }
  if (d.n < 2) {
    rc = fp_fail(err, FP_ERR_MISSING, "%s:%zu: column 1: %zu fixes; a descent needs at "
                 "least 2", source, lineno, d.n);
    goto fail;
  }
  if (lowest_m > FP_DESCENT_SURFACE_MAX_M) {
    rc = fp_fail(err, FP_ERR_RANGE, "%s:%zu: column 4 (height_m): the lowest fix is at "
                 "%.1f m; a descent must end within %.0f m of the surface", source,
                 lowest_line, lowest_m, FP_DESCENT_SURFACE_MAX_M);
    goto fail;
  }
  free(line_of);
  *out = d;
  return FP_OK;
fail:
  free(line_of);
  free(d.fix);
  return rc;
}

fp_status_t fp_descent_load(const char *path, fp_descent_t *out, fp_error_t *err)
{
  char *text = NULL;
  fp_status_t rc = fp_read_text_file(path, FP_DESCENT_MAX_BYTES, &text, err);
  if (rc != FP_OK)
    return rc;
  rc = fp_descent_parse(text, path, out, err);
  free(text);
  return rc;
}

size_t fp_descent_index_at(const fp_descent_t *d, double t_utc_s)
{
  size_t lo = 0, hi = d->n;
  while (hi - lo > 1) {
    size_t mid = lo + (hi - lo) / 2;
    if (d->fix[mid].t_utc_s <= t_utc_s)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

void fp_descent_offset_m(double lat0_deg, double lon0_deg, double lat_deg, double lon_deg,
                         double *east_m, double *north_m)
{
  geo_frame_t f;
  geo_frame_init(&f, lat0_deg * GEO_DEG, lon0_deg * GEO_DEG, 0.0);
  double enu[3];
  geo_lla_deg_to_enu(&f, lat_deg, lon_deg, 0.0, enu);
  *east_m = enu[0];
  *north_m = enu[1];
}

void fp_descent_offset_position(double lat0_deg, double lon0_deg, double east_m,
                                double north_m, double *lat_deg, double *lon_deg)
{
  geo_frame_t f;
  geo_frame_init(&f, lat0_deg * GEO_DEG, lon0_deg * GEO_DEG, 0.0);
  /* On the tangent plane at the origin; the drop below the plane over tens
   * of km (r^2 / 2R) is put back so the point lies on the ellipsoid. */
  double up = -(east_m * east_m + north_m * north_m) / (2.0 * f.r_mean_m);
  double enu[3] = { east_m, north_m, up };
  geo_enu_to_lla_deg(&f, enu, lat_deg, lon_deg, NULL);
}

double fp_descent_distance_m(double lat1_deg, double lon1_deg, double lat2_deg,
                             double lon2_deg)
{
  double e, n;
  fp_descent_offset_m(lat1_deg, lon1_deg, lat2_deg, lon2_deg, &e, &n);
  return hypot(e, n);
}

/* Per-bin sums for fp_descent_sounding(). */
typedef struct bin_acc {
  double we, wn; int nw;      /* wind from the sonde's columns */
  double de, dn; int nd;      /* wind from GPS drift */
  double t; int nt;
  double lnp; int np;
} bin_acc_t;

/* Fill missing values of y[] (flag has[]) by linear interpolation in x
 * between the nearest bins that have one, held/extrapolated linearly beyond
 * the ends from the two nearest (constant with only one). */
static void fill_gaps(size_t n, const double *x, double *y, const bool *has)
{
  size_t first = n, last = n;
  for (size_t k = 0; k < n; k++)
    if (has[k]) {
      if (first == n)
        first = k;
      last = k;
    }
  if (first == n)
    return;
  size_t prev = first;
  for (size_t k = 0; k < n; k++) {
    if (has[k]) {
      prev = k;
      continue;
    }
    size_t next = k;
    while (next < n && !has[next])
      next++;
    size_t a, b;
    if (k < first) {
      a = first;
      b = first;
      for (size_t j = first + 1; j < n; j++)
        if (has[j]) {
          b = j;
          break;
        }
    } else if (next == n) {
      b = last;
      a = last;
      for (size_t j = last; j-- > 0;)
        if (has[j]) {
          a = j;
          break;
        }
    } else {
      a = prev;
      b = next;
    }
    y[k] = (a == b) ? y[a] : y[a] + (y[b] - y[a]) * (x[k] - x[a]) / (x[b] - x[a]);
  }
}

fp_status_t fp_descent_sounding(const fp_descent_t *d, double bin_m, wind_profile_t *out,
                                fp_descent_place_t *place, fp_error_t *err)
{
  if (!(bin_m > 0.0) || !isfinite(bin_m))
    return fp_fail(err, FP_ERR_ARG, "%s: sounding bin %g m must be positive", d->name,
                   bin_m);
  double top = 0.0, slat = 0.0, slon = 0.0;
  for (size_t i = 0; i < d->n; i++) {
    top = fmax(top, d->fix[i].height_m);
    slat += d->fix[i].lat_deg;
    slon += d->fix[i].lon_deg;
  }
  size_t nb = (size_t)ceil(top / bin_m);
  if (nb < 1)
    nb = 1;
  if (nb > WIND_MAX_LEVELS) {
    bin_m = top / WIND_MAX_LEVELS * (1.0 + 1e-9);
    nb = WIND_MAX_LEVELS;
  }
  bin_acc_t *acc = calloc(nb, sizeof *acc);
  if (!acc)
    return fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", d->name);
  /* GPS drift from the deployment fix on (fp_descent_fit_deployment(), over
   * the mission's default window): the fixes before it are no wind; with
   * no deployment at all, none are. */
  fp_descent_state_t dep;
  size_t drift_from = fp_descent_fit_deployment(d, fp_descent_mission_defaults().fit_window_s,
                                                &dep, NULL) == FP_OK
                          ? dep.i_start
                          : d->n;
#define BIN_OF(h) ((h) <= 0.0 ? 0 : ((size_t)((h) / bin_m) >= nb ? nb - 1 : (size_t)((h) / bin_m)))
  for (size_t i = 0; i < d->n; i++) {
    const fp_descent_fix_t *x = &d->fix[i];
    bin_acc_t *b = &acc[BIN_OF(x->height_m)];
    if (isfinite(x->wind_speed_mps) && isfinite(x->wind_from_deg)) {
      double e, n;
      wind_components(x->wind_speed_mps, x->wind_from_deg, &e, &n);
      b->we += e;
      b->wn += n;
      b->nw++;
    }
    if (isfinite(x->temperature_k)) {
      b->t += x->temperature_k;
      b->nt++;
    }
    if (isfinite(x->pressure_pa)) {
      b->lnp += log(x->pressure_pa);
      b->np++;
    }
    if (i >= drift_from && i + 1 < d->n) {
      const fp_descent_fix_t *y = &d->fix[i + 1];
      double dt = y->t_utc_s - x->t_utc_s, e, n;
      fp_descent_offset_m(x->lat_deg, x->lon_deg, y->lat_deg, y->lon_deg, &e, &n);
      /* Drift over a short step only, and never an implausible one (the
       * first fixes of some descents jump by hundreds of metres). */
      if (dt <= 5.0 && hypot(e, n) / dt <= WIND_SPEED_MAX_MPS) {
        bin_acc_t *bd = &acc[BIN_OF(0.5 * (x->height_m + y->height_m))];
        bd->de += e / dt;
        bd->dn += n / dt;
        bd->nd++;
      }
    }
  }
#undef BIN_OF
  wind_profile_t p;
  memset(&p, 0, sizeof p);
  /* The sounding states its time and place (fp/wind.h). */
  p.t_utc_s = d->fix[0].t_utc_s;
  p.lat_deg = slat / (double)d->n;
  p.lon_deg = slon / (double)d->n;
  double alt[WIND_MAX_LEVELS], tk[WIND_MAX_LEVELS], lnp[WIND_MAX_LEVELS];
  bool has_t[WIND_MAX_LEVELS], has_p[WIND_MAX_LEVELS];
  size_t nt = 0, np = 0;
  for (size_t k = 0; k < nb; k++) {
    const bin_acc_t *b = &acc[k];
    double e, n;
    if (b->nw > 0) {
      e = b->we / b->nw;
      n = b->wn / b->nw;
    } else if (b->nd > 0) {
      e = b->de / b->nd;
      n = b->dn / b->nd;
    } else {
      continue;
    }
    wind_level_t *l = &p.level[p.n];
    l->alt_msl_m = ((double)k + 0.5) * bin_m;
    l->speed_mps = hypot(e, n);
    double dir = atan2(-e, -n) / GEO_DEG;
    l->dir_from_deg = dir < 0.0 ? dir + 360.0 : dir;
    alt[p.n] = l->alt_msl_m;
    has_t[p.n] = b->nt > 0;
    has_p[p.n] = b->np > 0;
    tk[p.n] = b->nt > 0 ? b->t / b->nt : (double)NAN;
    lnp[p.n] = b->np > 0 ? b->lnp / b->np : (double)NAN;
    nt += has_t[p.n];
    np += has_p[p.n];
    p.n++;
  }
  free(acc);
  if (p.n < 2)
    return fp_fail(err, FP_ERR_MISSING, "%s: only %zu height bins of %g m have wind; a "
                   "sounding needs at least 2", d->name, p.n, bin_m);
  p.has_thermo = nt >= 2 && np >= 2;
  if (p.has_thermo) {
    fill_gaps(p.n, alt, tk, has_t);
    fill_gaps(p.n, alt, lnp, has_p);
    for (size_t k = 0; k < p.n; k++) {
      p.level[k].temp_k = fmin(fmax(tk[k], WIND_TEMP_MIN_K), WIND_TEMP_MAX_K);
      p.level[k].pressure_pa = fmin(fmax(exp(lnp[k]), WIND_PRESS_MIN_PA), WIND_PRESS_MAX_PA);
    }
  } else {
    for (size_t k = 0; k < p.n; k++)
      p.level[k].temp_k = p.level[k].pressure_pa = NAN;
  }
  fp_status_t rc = wind_validate(&p, d->name, err);
  if (rc != FP_OK)
    return rc;
  *out = p;
  if (place) { /* the profile's own, as a struct for the callers that keep it apart */
    place->t_utc_s = p.t_utc_s;
    place->lat_deg = p.lat_deg;
    place->lon_deg = p.lon_deg;
  }
  return FP_OK;
}
