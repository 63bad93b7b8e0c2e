/*
 * A recorded descent as a mission (see fp/descent_mission.h): the robust
 * state fit, the mission and sounding texts, the predecessor rule.
 */
#define _POSIX_C_SOURCE 200809L
#include "fp/descent_mission.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/export_text.h"
#include "fp/geodesy.h"

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Median of v[0..n) (reorders v). */
static double median(double *v, size_t n)
{
  qsort(v, n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The receiver repeating a position: b's horizontal position is a's
 * exactly while the height has changed. */
static bool repeats(const fp_descent_fix_t *a, const fp_descent_fix_t *b)
{
  return a->lat_deg == b->lat_deg && a->lon_deg == b->lon_deg && a->height_m != b->height_m;
}

/* The step a -> b as east, north, up velocities. */
static void step_velocity(const fp_descent_fix_t *a, const fp_descent_fix_t *b, double v[3])
{
  double dt = b->t_utc_s - a->t_utc_s, e, n;
  fp_descent_offset_m(a->lat_deg, a->lon_deg, b->lat_deg, b->lon_deg, &e, &n);
  v[0] = e / dt;
  v[1] = n / dt;
  v[2] = (b->height_m - a->height_m) / dt;
}

static bool step_possible(const double v[3])
{
  return fabs(v[0]) <= FP_DESCENT_MAX_STEP_MPS && fabs(v[1]) <= FP_DESCENT_MAX_STEP_MPS &&
         fabs(v[2]) <= FP_DESCENT_MAX_STEP_MPS;
}

/* fp_descent_fit_state() over the fixes i0..i1; *first_h_kept (may be
 * NULL) says whether the step out of fix i0 passed the cuts horizontally. */
static fp_status_t fit_window(const fp_descent_t *d, size_t i0, size_t i1, double t_from,
                              double t_to, double t_ref_utc_s, fp_descent_state_t *out,
                              bool *first_h_kept, fp_error_t *err)
{
  size_t nf = i1 >= i0 ? i1 - i0 + 1 : 0;
  if (nf < 3)
    return fp_fail(err, FP_ERR_MISSING, "%s: %zu fixes between %.1f and %.1f s; a state "
                   "fit needs at least 3", d->name, nf, t_from, t_to);
  size_t ns = nf - 1;
  double *buf = malloc(sizeof(double) * (7 * ns + 3 * nf));
  if (!buf)
    return fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", d->name);
  double *v[3] = { buf, buf + ns, buf + 2 * ns };  /* step velocities e, n, u */
  double *tmp = buf + 3 * ns;                       /* 4 ns scratch */
  bool *keep = calloc(ns, sizeof *keep);
  if (!keep) {
    free(buf);
    return fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", d->name);
  }
  const fp_descent_fix_t *f0 = &d->fix[i0];
  for (size_t k = 0; k < ns; k++) {
    const fp_descent_fix_t *a = &d->fix[i0 + k], *b = &d->fix[i0 + k + 1];
    double vk[3];
    step_velocity(a, b, vk);
    for (int c = 0; c < 3; c++)
      v[c][k] = vk[c];
    keep[k] = step_possible(vk) && !repeats(a, b);
  }
  /* Componentwise median and MAD of the plausible steps, then a cut. */
  double med[3], cut[3];
  for (int c = 0; c < 3; c++) {
    size_t m = 0;
    for (size_t k = 0; k < ns; k++)
      if (keep[k])
        tmp[m++] = v[c][k];
    if (m == 0) {
      med[c] = 0.0;
      cut[c] = 0.0;
      continue;
    }
    med[c] = median(tmp, m);
    for (size_t k = 0; k < m; k++)
      tmp[k] = fabs(tmp[k] - med[c]);
    cut[c] = fmax(2.0, 4.0 * 1.4826 * median(tmp, m));
  }
  if (first_h_kept)
    *first_h_kept = keep[0] && fabs(v[0][0] - med[0]) <= cut[0] &&
                    fabs(v[1][0] - med[1]) <= cut[1];
  double sum[3] = { 0, 0, 0 };
  int used = 0;
  for (size_t k = 0; k < ns; k++) {
    if (!keep[k])
      continue;
    for (int c = 0; c < 3; c++)
      if (fabs(v[c][k] - med[c]) > cut[c])
        keep[k] = false;
    if (keep[k]) {
      for (int c = 0; c < 3; c++)
        sum[c] += v[c][k];
      used++;
    }
  }
  free(keep);
  if (used < 2) {
    free(buf);
    return fp_fail(err, FP_ERR_MISSING, "%s: %d of %zu steps between %.1f and %.1f s are "
                   "plausible; a state fit needs at least 2", d->name, used, ns, t_from,
                   t_to);
  }
  fp_descent_state_t s;
  s.ve_mps = sum[0] / used;
  s.vn_mps = sum[1] / used;
  s.vu_mps = sum[2] / used;
  s.n_steps = (int)ns;
  s.n_rejected = (int)ns - used;
  s.t_utc_s = t_ref_utc_s;
  s.i_start = i0;
  /* Each fix carried to t_ref along the fitted velocity; the median of
   * those positions ignores the few fixes that are off; a repeated
   * position is none. */
  double *pe = tmp, *pn = tmp + nf, *ph = tmp + 2 * nf;
  size_t np = 0;
  for (size_t k = 0; k < nf; k++) {
    const fp_descent_fix_t *x = &d->fix[i0 + k];
    if (i0 + k > 0 && repeats(&d->fix[i0 + k - 1], x))
      continue;
    double e, n, dt = t_ref_utc_s - x->t_utc_s;
    fp_descent_offset_m(f0->lat_deg, f0->lon_deg, x->lat_deg, x->lon_deg, &e, &n);
    pe[np] = e + s.ve_mps * dt;
    pn[np] = n + s.vn_mps * dt;
    ph[np] = x->height_m + s.vu_mps * dt;
    np++;
  }
  /* used >= 2 steps kept, so at least the fix ending one is no repeat */
  double e = median(pe, np), n = median(pn, np);
  s.height_m = median(ph, np);
  fp_descent_offset_position(f0->lat_deg, f0->lon_deg, e, n, &s.lat_deg, &s.lon_deg);
  free(buf);
  *out = s;
  return FP_OK;
}

fp_status_t fp_descent_fit_state(const fp_descent_t *d, double t_from, double t_to,
                                 double t_ref_utc_s, fp_descent_state_t *out,
                                 fp_error_t *err)
{
  size_t i0 = fp_descent_index_at(d, t_from);
  if (d->fix[i0].t_utc_s < t_from)
    i0++;
  size_t i1 = fp_descent_index_at(d, t_to);
  return fit_window(d, i0, i1, t_from, t_to, t_ref_utc_s, out, NULL, err);
}

/* Whether fix i agrees with the track after it: at least half of the fixes
 * within FP_DESCENT_DEPLOY_HORIZON_S after it lie within
 * FP_DESCENT_AGREE_M + FP_DESCENT_AGREE_MPS * dt of where the track's
 * median step velocity over that horizon carries fix i. */
static bool agrees_with_track(const fp_descent_t *d, size_t i)
{
  const fp_descent_fix_t *x = &d->fix[i];
  size_t j1 = i;
  while (j1 + 1 < d->n && d->fix[j1 + 1].t_utc_s - x->t_utc_s <= FP_DESCENT_DEPLOY_HORIZON_S)
    j1++;
  size_t ns = j1 - i;
  if (ns < 2)
    return false;
  double *ve = malloc(sizeof(double) * 2 * ns);
  if (!ve)
    return false;
  double *vn = ve + ns;
  size_t m = 0;
  for (size_t k = i; k < j1; k++) {
    double v[3];
    step_velocity(&d->fix[k], &d->fix[k + 1], v);
    if (step_possible(v) && !repeats(&d->fix[k], &d->fix[k + 1])) {
      ve[m] = v[0];
      vn[m] = v[1];
      m++;
    }
  }
  bool ok = false;
  if (m > 0) {
    double me = median(ve, m), mn = median(vn, m);
    size_t agree = 0;
    for (size_t j = i + 1; j <= j1; j++) {
      double dt = d->fix[j].t_utc_s - x->t_utc_s, e, n;
      fp_descent_offset_m(x->lat_deg, x->lon_deg, d->fix[j].lat_deg, d->fix[j].lon_deg, &e,
                          &n);
      agree += hypot(e - me * dt, n - mn * dt) <= FP_DESCENT_AGREE_M + FP_DESCENT_AGREE_MPS * dt;
    }
    ok = 2 * agree >= ns;
  }
  free(ve);
  return ok;
}

fp_status_t fp_descent_fit_deployment(const fp_descent_t *d, double window_s,
                                      fp_descent_state_t *out, fp_error_t *err)
{
  double t_first = d->fix[0].t_utc_s;
  size_t n_stale = 0, n_jump = 0, n_apart = 0, n_unsettled = 0, n_nofit = 0;
  for (size_t i = 0; i + 1 < d->n && d->fix[i].t_utc_s - t_first <= FP_DESCENT_DEPLOY_SEARCH_S;
       i++) {
    const fp_descent_fix_t *x = &d->fix[i], *y = &d->fix[i + 1];
    if ((i > 0 && repeats(&d->fix[i - 1], x)) || repeats(x, y)) {
      n_stale++;
      continue;
    }
    double v[3];
    step_velocity(x, y, v);
    if (!step_possible(v)) {
      n_jump++;
      continue;
    }
    if (!agrees_with_track(d, i)) {
      n_apart++;
      continue;
    }
    bool settled;
    fp_descent_state_t s;
    size_t i1 = fp_descent_index_at(d, x->t_utc_s + window_s);
    if (fit_window(d, i, i1, x->t_utc_s, x->t_utc_s + window_s, x->t_utc_s, &s, &settled,
                   NULL) != FP_OK) {
      n_nofit++;
      continue;
    }
    if (!settled) {
      n_unsettled++;
      continue;
    }
    *out = s;
    return FP_OK;
  }
  return fp_fail(err, FP_ERR_MISSING, "%s: line %zu: no fix within %.0f s of the first gives "
                 "a deployment (%zu stale, %zu with an impossible step, %zu apart from the "
                 "track after them, %zu still carrying the release's speed, %zu without %.0f s "
                 "of fixes to fit)", d->name, d->fix[0].line, FP_DESCENT_DEPLOY_SEARCH_S,
                 n_stale, n_jump, n_apart, n_unsettled, n_nofit, window_s);
}

fp_status_t fp_descent_track_at(const fp_descent_t *d, size_t i, double window_s,
                                fp_descent_state_t *out, fp_error_t *err)
{
  double t = d->fix[i].t_utc_s;
  return fp_descent_fit_state(d, t - window_s, t, t, out, err);
}

void fp_descent_state_motion(const fp_descent_state_t *s, double *speed_mps,
                             double *flight_path_deg, double *azimuth_deg)
{
  double hs = hypot(s->ve_mps, s->vn_mps);
  *speed_mps = sqrt(hs * hs + s->vu_mps * s->vu_mps);
  *flight_path_deg = atan2(s->vu_mps, hs) / GEO_DEG;
  double az = atan2(s->ve_mps, s->vn_mps) / GEO_DEG;
  *azimuth_deg = az < 0.0 ? az + 360.0 : az;
}

fp_descent_mission_opts_t fp_descent_mission_defaults(void)
{
  fp_descent_mission_opts_t o = {
    .mass_kg = 0.39,
    .cds_m2 = 0.064,
    .fit_window_s = 15.0,
    .bin_m = 50.0,
    .position_m = 30.0,
    .speed_mps = 3.0,
    .flight_path_deg = 10.0,
    .azimuth_deg = 20.0,
    .drag_rel = 0.30,
    .density_rel = 0.05,
    .wind_speed_rel = 0.20,
    .wind_dir_deg = 18.0,
    /* no trend of the descent-rate factor: fitted by fp_wind_fit on the
     * shared descents (0.099, 3 sigma 0.205) it cures the landing time but
     * not the landing point, and moves the 600 s 0.5 circle above its band
     * (docs/model.md, "The descent-rate factor's trend") */
    .rate_trend = 0.0,
    .rate_trend_3sigma = 0.0,
    .learn = true,
    .samples = 500,
    /* the fitted wind error: on the shared descents its circles hold the
     * splash point far nearer their probability than the paper's fixed
     * factors (docs/model.md, "Real descents"); the written .wind file
     * always states the sounding's time and place */
    .wind_model = MISSION_WIND_SOUNDING,
  };
  return o;
}

/* The text written into b, now the caller's, or NOMEM (b freed). */
static fp_status_t finish_text(exp_buf_t *b, char **text, fp_error_t *err)
{
  if (b->failed) {
    free(b->s);
    return fp_fail(err, FP_ERR_NOMEM, "out of memory writing a mission");
  }
  *text = b->s;
  return FP_OK;
}

static void utc_string(double t, char *buf, size_t len)
{
  time_t tt = (time_t)floor(t);
  struct tm tm;
  gmtime_r(&tt, &tm);
  strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

fp_status_t fp_descent_mission_text(const fp_descent_t *d, const fp_descent_state_t *dep,
                                    const char *sounding_name, const char *wind_file,
                                    const fp_descent_mission_opts_t *o, char **text,
                                    fp_error_t *err)
{
  double speed, fpa, az;
  fp_descent_state_motion(dep, &speed, &fpa, &az);
  if (!(speed >= 1.0 && speed <= 400.0) || !(fpa <= 30.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: the fitted deployment (speed %.1f m/s, flight "
                   "path %.1f deg) is outside a mission's range (1..400 m/s, -90..30 deg)",
                   d->name, speed, fpa);
  /* 30 m in degrees of latitude and of longitude at the deployment. */
  double m_per_deg_lat = GEO_WGS84_A * GEO_DEG;
  double m_per_deg_lon = m_per_deg_lat * cos(dep->lat_deg * GEO_DEG);
  char when[32];
  utc_string(dep->t_utc_s, when, sizeof when);
  exp_buf_t b;
  exp_buf_init(&b);
  exp_put(&b, "# The recorded descent %s as a mission (written by predictor "
                "mission-from-descent;\n# docs/configuration.md, \"A recorded descent as a "
                "mission\").  Deployment: fitted over\n# the %.0f s from its fix %zu (%d "
                "steps, %d rejected as outliers;\n# fixes before it fail the deployment's "
                "rule), at %s.\n",
            d->name, o->fit_window_s, dep->i_start, dep->n_steps, dep->n_rejected, when);
  /* the key on the bus: fp_replay's DeploymentEvent says "replay" (its --mission) */
  exp_put(&b, "name = \"%s\";\nkey = \"replay\";\n\n", d->name);
  exp_put(&b, "# The surface below the deployment, at sea level.\n"
                "site = {\n  name = \"sea surface below %s\";\n  latitude_deg = %.6f;\n"
                "  longitude_deg = %.6f;\n  altitude_m = 0.0;\n};\n\n",
            d->name, dep->lat_deg, dep->lon_deg);
  exp_put(&b, "deployment = {\n  latitude_deg = %.6f;\n  longitude_deg = %.6f;\n"
                "  altitude_m = %.1f;\n  speed_mps = %.3f;\n  flight_path_deg = %.3f;\n"
                "  azimuth_deg = %.3f;\n  t_utc_s = %.3f;\n};\n\n",
            dep->lat_deg, dep->lon_deg, dep->height_m, speed, fpa, az, dep->t_utc_s);
  exp_put(&b, "# One light body under its canopy, no parts.\n"
                "capsule = {\n  name = \"capsule\";\n  mass_kg = %g;\n  cds_m2 = 0.0;\n};\n"
                "stages = (\n  { canopy = \"parachute\"; start_s = 0.0; inflated_s = 0.0; "
                "cds_m2 = %g; }\n);\n\n",
            o->mass_kg, o->cds_m2);
  exp_put(&b, "# The sounding: %s's profile, binned every %g m.\nwind = {\n  file = \"%s\";\n"
                "};\n\n",
            sounding_name, o->bin_m, wind_file);
  exp_put(&b, "integrator = {\n  method = \"bogacki_shampine\";\n  rtol = 3.0e-4;\n  max_descent_s = 7200.0;\n"
                "};\n\n");
  exp_put(&b, "uncertainty = {\n  altitude_m = %g;\n  longitude_deg = %.7f;\n"
                "  latitude_deg = %.7f;\n  speed_mps = %g;\n  flight_path_deg = %g;\n"
                "  azimuth_deg = %g;\n  mass_kg = 0.0;          # known; the drag carries "
                "the spread\n  drag_coeff_rel = %g;\n  density_rel = %g;\n"
                "  wind_direction_deg = %g;\n  wind_speed_rel = %g;\n"
                "  wind_model = \"%s\";\n"
                "  rate_trend = %g;       # d ln k / d ln rho, a prior of the learning\n"
                "  rate_trend_3sigma = %g;\n"
                "  learn = %s;            # learning from the track\n};\n\n",
            o->position_m, o->position_m / m_per_deg_lon, o->position_m / m_per_deg_lat,
            o->speed_mps, o->flight_path_deg, o->azimuth_deg, o->drag_rel, o->density_rel,
            o->wind_dir_deg, o->wind_speed_rel,
            o->wind_model == MISSION_WIND_SOUNDING ? "sounding" : "paper", o->rate_trend,
            o->rate_trend_3sigma, o->learn ? "true" : "false");
  /* The working altitude: 2 km, or the highest 100 m multiple below the
   * deployment for a low release. */
  double work = fmin(2000.0, floor((dep->height_m - 100.0) / 100.0) * 100.0);
  exp_put(&b, "pipeline = {\n  level_step_m = 100.0;\n  samples = %d;\n};\n\n"
                "route = {\n  working_h_agl_m = %.0f;\n};\n",
            o->samples, fmax(100.0, work));
  return finish_text(&b, text, err);
}

fp_status_t fp_descent_wind_text(const wind_profile_t *w, const char *source,
                                 const fp_descent_place_t *place, char **text,
                                 fp_error_t *err)
{
  char when[32];
  utc_string(place->t_utc_s, when, sizeof when);
  exp_buf_t b;
  exp_buf_init(&b);
  exp_put(&b, "# Sounding from the descent %s, binned in height; taken %s (its first\n"
                "# fix), at the mean position of its fixes (header keys, fp/wind.h)\n",
            source, when);
  exp_put(&b, "time_utc_s %.3f\nlat_deg %.6f\nlon_deg %.6f\n", place->t_utc_s,
            place->lat_deg, place->lon_deg);
  exp_put(&b, "# alt_msl_m speed_mps dir_from_deg%s\n",
            w->has_thermo ? " temp_K pressure_Pa" : "");
  for (size_t k = 0; k < w->n; k++) {
    const wind_level_t *l = &w->level[k];
    if (w->has_thermo)
      exp_put(&b, "%.1f %.3f %.2f %.2f %.1f\n", l->alt_msl_m, l->speed_mps,
                l->dir_from_deg, l->temp_k, l->pressure_pa);
    else
      exp_put(&b, "%.1f %.3f %.2f\n", l->alt_msl_m, l->speed_mps, l->dir_from_deg);
  }
  return finish_text(&b, text, err);
}

long fp_descent_predecessor(const fp_descent_t *d, const fp_descent_t *list, size_t n,
                            double min_age_s, double max_age_s)
{
  double t = d->fix[0].t_utc_s;
  long day = (long)floor(t / 86400.0), best = -1;
  for (size_t i = 0; i < n; i++) {
    const fp_descent_t *c = &list[i];
    double age = t - c->fix[0].t_utc_s;
    if (strcmp(c->platform, d->platform) != 0 ||
        (long)floor(c->fix[0].t_utc_s / 86400.0) != day || age < min_age_s ||
        age > max_age_s)
      continue;
    if (best < 0 || c->fix[0].t_utc_s > list[best].fix[0].t_utc_s)
      best = (long)i;
  }
  return best;
}
