/*
 * The hindcast's core (see hindcast_core.h): per-descent evaluation through
 * the predictor's re-prediction path, the two peers, the statistics.
 */
#define _POSIX_C_SOURCE 200809L
#include "hindcast_core.h"
#include "fp/text.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "traj/air.h"
#include "traj/tracking.h"
#include "traj/uncertainty.h"

const double hc_report_ttg_s[HC_N_REPORTS] = { NAN, 600.0, 300.0, 120.0, 60.0 };

/* The peers' reference density (ISA sea level) and height step, issue 18. */
#define PEER_RHO0 1.225
#define PEER_STEP_M 10.0
#define PEER_WINDOW_S 10.0

hc_opts_t hc_defaults(void)
{
  hc_opts_t o = {
    .mission = fp_descent_mission_defaults(),
    .step_s = 10.0,
    .track_window_s = FP_DESCENT_TRACK_WINDOW_S,
    .pos_sigma_m = FP_DESCENT_TRACK_POS_SIGMA_M,
    .vel_sigma_mps = FP_DESCENT_TRACK_VEL_SIGMA_MPS,
    .threads = 2,
  };
  return o;
}

fp_status_t hc_mission(const fp_descent_t *d, const wind_profile_t *w,
                       const char *sounding_name, const hc_opts_t *o, mission_t *m,
                       fp_descent_state_t *dep, fp_error_t *err)
{
  fp_status_t rc = fp_descent_fit_deployment(d, o->mission.fit_window_s, dep, err);
  if (rc != FP_OK)
    return rc;
  /* The mission text names a sounding file; here the sounding is in
   * memory: the text is loaded with an embedded one, which is then
   * replaced by w and the whole mission validated again. */
  char *text = NULL;
  /* the embedded sounding states no time or place: the text in paper mode,
   * the wind model set once w (which states them) is in */
  fp_descent_mission_opts_t mo = o->mission;
  mo.wind_model = MISSION_WIND_PAPER;
  rc = fp_descent_mission_text(d, dep, sounding_name, "siziwang-dec-synthetic.wind", &mo,
                               &text, err);
  if (rc != FP_OK)
    return rc;
  mission_t *tmp = malloc(sizeof *tmp);
  if (!tmp) {
    free(text);
    return fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", d->name);
  }
  rc = mission_load_text(text, d->name, "builtin:", tmp, err);
  free(text);
  if (rc == FP_OK) {
    tmp->wind = *w;
    tmp->wind_model = o->mission.wind_model;
    snprintf(tmp->wind_file, sizeof tmp->wind_file, "descent:%s", sounding_name);
    rc = mission_validate(tmp, err);
  }
  if (rc == FP_OK)
    *m = *tmp;
  free(tmp);
  return rc;
}

/* The peers' window ending at fix i: a the fix at or before
 * t_utc_s - PEER_WINDOW_S, b fix i, vz the mean descent rate between them. */
typedef struct peer_window {
  const fp_descent_fix_t *a, *b;
  double vz; /* m/s, > 0 */
} peer_window_t;

/* The window ending at fix i; an error naming the descent when there is no
 * fix PEER_WINDOW_S before it or it is not descending. */
static fp_status_t peer_window(const fp_descent_t *d, size_t i, peer_window_t *win,
                               fp_error_t *err)
{
  double t0 = d->fix[i].t_utc_s - PEER_WINDOW_S;
  if (d->fix[0].t_utc_s > t0)
    return fp_fail(err, FP_ERR_RANGE, "%s: no fix %g s before %.1f", d->name,
                   PEER_WINDOW_S, d->fix[i].t_utc_s);
  const fp_descent_fix_t *a = &d->fix[fp_descent_index_at(d, t0)], *b = &d->fix[i];
  *win = (peer_window_t){ a, b, (a->height_m - b->height_m) / (b->t_utc_s - a->t_utc_s) };
  if (!(win->vz > 0.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: not descending at %.1f", d->name, b->t_utc_s);
  return FP_OK;
}

/* The wind the peers' fall goes through: the sounding's (SondeHub), or
 * the model's mean (the scenario's air, the mixed layer's mean in it, plus
 * the learned mean wind error), for the paired diagnosis (hc_point_t). */
typedef struct peer_wind {
  const wind_profile_t *w;        /* the sounding; its density always */
  const traj_scenario_t *s;       /* NULL: the sounding's wind */
  const unc_learn_t *learn;       /* with s: the learned mean wind error */
} peer_wind_t;

static void peer_wind_at(const peer_wind_t *pw, double h_msl_m, double *e, double *n)
{
  if (!pw->s) {
    wind_at(pw->w, h_msl_m, e, n);
    return;
  }
  double a[TRAJ_AIR_COLS], de, dn;
  traj_air_at(&pw->s->air, h_msl_m, a);
  unc_learn_wind(pw->learn, h_msl_m - pw->s->site_alt_msl_m, &de, &dn);
  *e = a[1] + de;
  *n = a[2] + dn;
}

/* SondeHub's fall from fix i: its sea-level rate v0 from the last 10 s
 * times rate_scale, the density the sounding's, the wind pw's. */
static fp_status_t peer_fall(const fp_descent_t *d, size_t i, const peer_wind_t *pw,
                             double rate_scale, double *lat_deg, double *lon_deg,
                             double *t_land_utc_s, fp_error_t *err)
{
  peer_window_t win = { 0 };
  fp_status_t rc = peer_window(d, i, &win, err);
  if (rc != FP_OK)
    return rc;
  const wind_profile_t *w = pw->w;
  const fp_descent_fix_t *b = win.b;
  double v0 = rate_scale * win.vz * sqrt(traj_air_density_exact(w, b->height_m) / PEER_RHO0);
  double e = 0.0, n = 0.0, t = 0.0, h = b->height_m;
  while (h > 0.0) {
    double dh = fmin(PEER_STEP_M, h), mid = h - 0.5 * dh;
    double v = v0 * sqrt(PEER_RHO0 / traj_air_density_exact(w, mid));
    double dt = dh / v, we, wn;
    peer_wind_at(pw, mid, &we, &wn);
    e += we * dt;
    n += wn * dt;
    t += dt;
    h -= dh;
  }
  fp_descent_offset_position(b->lat_deg, b->lon_deg, e, n, lat_deg, lon_deg);
  *t_land_utc_s = b->t_utc_s + t;
  return FP_OK;
}

fp_status_t hc_peer_sondehub(const fp_descent_t *d, size_t i, const wind_profile_t *w,
                             double *lat_deg, double *lon_deg, double *t_land_utc_s,
                             fp_error_t *err)
{
  peer_wind_t pw = { .w = w };
  return peer_fall(d, i, &pw, 1.0, lat_deg, lon_deg, t_land_utc_s, err);
}

fp_status_t hc_peer_drift(const fp_descent_t *d, size_t i, double *lat_deg, double *lon_deg,
                          double *t_land_utc_s, fp_error_t *err)
{
  peer_window_t win = { 0 };
  fp_status_t rc = peer_window(d, i, &win, err);
  if (rc != FP_OK)
    return rc;
  const fp_descent_fix_t *a = win.a, *b = win.b;
  double dt = b->t_utc_s - a->t_utc_s, e, n;
  fp_descent_offset_m(a->lat_deg, a->lon_deg, b->lat_deg, b->lon_deg, &e, &n);
  double tl = fmax(b->height_m, 0.0) / win.vz;
  fp_descent_offset_position(b->lat_deg, b->lon_deg, e / dt * tl, n / dt * tl, lat_deg,
                             lon_deg);
  *t_land_utc_s = b->t_utc_s + tl;
  return FP_OK;
}

/* The evaluation schedule: the first fix (report 0), every step_s after
 * it, and the reported times before the splash, in time order. */
typedef struct hc_when {
  double t_utc_s;
  int report;
} hc_when_t;

static size_t schedule(double t0, double ts, double step_s, hc_when_t *w, size_t cap)
{
  size_t n = 0;
  w[n++] = (hc_when_t){ t0, 0 };
  int r = 1;
  for (double t = t0 + step_s;; t += step_s) {
    for (; r < HC_N_REPORTS && ts - hc_report_ttg_s[r] <= t; r++)
      if (ts - hc_report_ttg_s[r] > t0 && n < cap)
        w[n++] = (hc_when_t){ ts - hc_report_ttg_s[r], r };
    if (t >= ts || n >= cap)
      break;
    if (n > 0 && w[n - 1].t_utc_s == t)
      continue; /* a reported time on the step: once */
    w[n++] = (hc_when_t){ t, -1 };
  }
  return n;
}

/* Score one result against the splash point (ENU in the scenario frame). */
static void score_model(const pipe_result_t *r, double t_dep_utc_s, const double truth[2],
                        double t_splash, hc_point_t *pt)
{
  const pipe_body_t *b = &r->body[0];
  const pipe_level_t *g = &b->level[0];
  pt->model_err_east_m = b->exp_land_east_m - truth[0];
  pt->model_err_north_m = b->exp_land_north_m - truth[1];
  pt->model_err_m = hypot(pt->model_err_east_m, pt->model_err_north_m);
  pt->model_time_err_s = t_dep_utc_s + b->exp_land_time_s - t_splash;
  double dc = hypot(g->east_m - truth[0], g->north_m - truth[1]);
  pt->n_containment = g->n_containment;
  for (int k = 0; k < g->n_containment; k++) {
    pt->contain_r_m[k] = g->containment[k].radius_m;
    pt->held[k] = dc <= g->containment[k].radius_m;
  }
  pt->envelope_r_m = g->radius_m;
  pt->envelope_held = dc <= g->radius_m;
}

/* The peers at fix i, and the paired diagnosis of the model against
 * SondeHub's method (hc_point_t): SondeHub's fall with the model's fall
 * time (its rate scaled: the steps are fixed in height, so the time scales
 * as 1 / rate), with the model's mean wind (s's air and rq's learned mean),
 * with both, and with the prior's mean wind (s's air alone); and the
 * oracle of the rate, the real fall time with the sounding's wind and with
 * the model's mean wind. */
static void score_peers(const fp_descent_t *d, size_t i, const wind_profile_t *w,
                        const traj_scenario_t *s, const pipe_request_t *rq, hc_point_t *pt)
{
  const fp_descent_fix_t *last = &d->fix[d->n - 1];
  double lat, lon, t, e, n;
  pt->sondehub_err_m = pt->sondehub_time_err_s = NAN;
  pt->sondehub_err_east_m = pt->sondehub_err_north_m = NAN;
  pt->sh_model_rate_err_m = pt->sh_model_wind_err_m = pt->sh_model_both_err_m = NAN;
  pt->sh_prior_wind_err_m = pt->sh_true_rate_err_m = pt->sh_model_wind_true_rate_err_m = NAN;
  pt->drift_err_m = pt->drift_time_err_s = NAN;
  if (hc_peer_sondehub(d, i, w, &lat, &lon, &t, NULL) == FP_OK) {
    pt->sondehub_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    pt->sondehub_time_err_s = t - last->t_utc_s;
    fp_descent_offset_m(last->lat_deg, last->lon_deg, lat, lon, &e, &n);
    pt->sondehub_err_east_m = e;
    pt->sondehub_err_north_m = n;
    double t_fix = d->fix[i].t_utc_s, t_sh = t - t_fix;
    double t_model = last->t_utc_s + pt->model_time_err_s - t_fix;
    double scale = t_model > 0.0 ? t_sh / t_model : (double)NAN;
    unc_learn_t none = { .on = false };
    peer_wind_t sw = { .w = w }, mw = { .w = w, .s = s, .learn = &rq->learn },
                pw = { .w = w, .s = s, .learn = &none };
    if (isfinite(scale) && peer_fall(d, i, &sw, scale, &lat, &lon, &t, NULL) == FP_OK)
      pt->sh_model_rate_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    if (peer_fall(d, i, &mw, 1.0, &lat, &lon, &t, NULL) == FP_OK)
      pt->sh_model_wind_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    if (isfinite(scale) && peer_fall(d, i, &mw, scale, &lat, &lon, &t, NULL) == FP_OK)
      pt->sh_model_both_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    if (peer_fall(d, i, &pw, 1.0, &lat, &lon, &t, NULL) == FP_OK)
      pt->sh_prior_wind_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    /* the oracle: the real fall time (scored only; no prediction uses it) */
    double t_true = last->t_utc_s - t_fix, scale_true = t_true > 0.0 ? t_sh / t_true : (double)NAN;
    if (isfinite(scale_true) && peer_fall(d, i, &sw, scale_true, &lat, &lon, &t, NULL) == FP_OK)
      pt->sh_true_rate_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    if (isfinite(scale_true) && peer_fall(d, i, &mw, scale_true, &lat, &lon, &t, NULL) == FP_OK)
      pt->sh_model_wind_true_rate_err_m =
          fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
  }
  if (hc_peer_drift(d, i, &lat, &lon, &t, NULL) == FP_OK) {
    pt->drift_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    pt->drift_time_err_s = t - last->t_utc_s;
  }
}

fp_status_t hc_evaluate(const fp_descent_t *d, const fp_descent_t *snd, const hc_opts_t *o,
                        hc_descent_t *out, fp_error_t *err)
{
  wind_profile_t *w = malloc(sizeof *w);
  mission_t *m = malloc(sizeof *m);
  traj_scenario_t s;
  memset(&s, 0, sizeof s);
  pipe_t *p = NULL;
  tracking_t *tr = NULL;
  hc_when_t *when = NULL;
  hc_descent_t h;
  memset(&h, 0, sizeof h);
  fp_status_t rc = FP_OK;
  if (!w || !m) {
    rc = fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", d->name);
    goto done;
  }
  fp_descent_state_t dep;
  if ((rc = fp_descent_sounding(snd, o->mission.bin_m, w, NULL, err)) != FP_OK ||
      (rc = hc_mission(d, w, snd->name, o, m, &dep, err)) != FP_OK ||
      (rc = traj_scenario_create(&s, m, err)) != FP_OK)
    goto done;
  m->pipeline.threads = o->threads;
  p = pipe_create(&s, m, m->pipeline.samples, o->threads, err);
  if (!p || !(tr = tracking_create(TRACKING_DEFAULT_CAPACITY, err))) {
    rc = err ? err->code : FP_ERR_NOMEM;
    goto done;
  }
  const fp_descent_fix_t *last = &d->fix[d->n - 1];
  /* the descent starts at its deployment fix: the fixes before it (stale,
   * relocated, still at the aircraft's speed) are no track either */
  double t0 = dep.t_utc_s, ts = last->t_utc_s;
  fp_strcpy(h.name, sizeof h.name, d->name);
  fp_strcpy(h.sounding, sizeof h.sounding, snd->name);
  h.splash_t_utc_s = ts;
  h.splash_lat_deg = last->lat_deg;
  h.splash_lon_deg = last->lon_deg;
  h.n_containment = m->pipeline.n_containment;
  memcpy(h.containment_p, m->pipeline.containment_p, sizeof h.containment_p);
  double ytruth[6];
  traj_state_from_track(&s, last->lat_deg, last->lon_deg, m->site.altitude_m, 0, 0, 0, ytruth);
  size_t cap = (size_t)((ts - t0) / o->step_s) + HC_N_REPORTS + 2;
  when = malloc(cap * sizeof *when);
  h.pt = calloc(cap, sizeof *h.pt);
  if (!when || !h.pt) {
    rc = fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", d->name);
    goto done;
  }
  size_t nw = schedule(t0, ts, o->step_s, when, cap), next_fix = dep.i_start + 1;
  for (size_t k = 0; k < nw; k++) {
    size_t i = fp_descent_index_at(d, when[k].t_utc_s);
    /* every fix up to this time into the track, as BodyTracks into
     * `predictor run` (fp_replay sends the same states): validated
     * against the history, rejects counted there */
    for (; next_fix <= i; next_fix++) {
      fp_descent_state_t st;
      if (fp_descent_track_at(d, next_fix, o->track_window_s, &st, NULL) != FP_OK)
        continue; /* a gap: no velocity, no track, as a tracker */
      tracking_fix_t f = { .t_s = st.t_utc_s - t0, .pos_sigma_m = o->pos_sigma_m,
                           .vel_sigma_mps = o->vel_sigma_mps, .t_utc_s = st.t_utc_s,
                           .seq = (uint32_t)next_fix };
      traj_state_from_track(&s, st.lat_deg, st.lon_deg, st.height_m, st.ve_mps, st.vn_mps,
                            st.vu_mps, f.y);
      if (traj_height_agl(&s, f.y) > 0.0) /* as pio_track_from_msg(): above the site */
        (void)tracking_add_fix(tr, &s, 0, &f, NULL);
    }
    /* the re-prediction `predictor run` makes (run.c compute()): the
     * mission's request, from the newest accepted fix when there is one */
    pipe_request_t rq = pipe_request_from_mission(m);
    if (when[k].report != 0) {
      if (!tracking_last(tr, 0))
        continue; /* no track yet: nothing new to predict from */
      if ((rc = tracking_fill_request(tr, &s, m, 0, &rq, err)) != FP_OK)
        goto done;
    }
    const pipe_result_t *r;
    if ((rc = pipe_compute(p, &rq, &r, err)) != FP_OK)
      goto done;
    hc_point_t *pt = &h.pt[h.n++];
    pt->report = when[k].report;
    pt->t_utc_s = d->fix[i].t_utc_s;
    pt->time_to_go_s = ts - pt->t_utc_s;
    pt->height_m = d->fix[i].height_m;
    score_model(r, t0, ytruth, ts, pt);
    if (pt->report == 0) { /* the peers start from a track, not a deployment */
      pt->sondehub_err_m = pt->sondehub_time_err_s = NAN;
      pt->sondehub_err_east_m = pt->sondehub_err_north_m = NAN;
      pt->sh_model_rate_err_m = pt->sh_model_wind_err_m = pt->sh_model_both_err_m = NAN;
      pt->sh_prior_wind_err_m = pt->sh_true_rate_err_m = NAN;
      pt->sh_model_wind_true_rate_err_m = NAN;
      pt->drift_err_m = pt->drift_time_err_s = NAN;
    } else {
      score_peers(d, i, w, &s, &rq, pt);
    }
  }
  *out = h;
  h.pt = NULL;
done:
  free(h.pt);
  free(when);
  tracking_destroy(tr);
  pipe_destroy(p);
  traj_scenario_destroy(&s);
  free(m);
  free(w);
  return rc;
}

void hc_descent_free(hc_descent_t *h)
{
  if (!h)
    return;
  free(h->pt);
  h->pt = NULL;
  h->n = 0;
}

hc_share_t hc_share(int k, int n)
{
  hc_share_t s = { k, n, NAN, NAN, NAN };
  if (n <= 0)
    return s;
  s.share = (double)k / n;
  /* Clopper-Pearson: the beta quantiles of the exact binomial interval. */
  s.lo = k == 0 ? 0.0 : gsl_cdf_beta_Pinv(0.025, k, n - k + 1);
  s.hi = k == n ? 1.0 : gsl_cdf_beta_Pinv(0.975, k + 1, n - k);
  return s;
}

static void med_p90(double *v, size_t n, double *med, double *p90)
{
  if (n == 0) {
    *med = *p90 = NAN;
    return;
  }
  gsl_sort(v, 1, n);
  *med = gsl_stats_median_from_sorted_data(v, 1, n);
  *p90 = gsl_stats_quantile_from_sorted_data(v, 1, n, 0.9);
}

fp_status_t hc_summarise(const hc_descent_t *h, size_t n, hc_row_t rows[HC_N_REPORTS],
                         fp_error_t *err)
{
  double *buf = malloc(sizeof(double) * 6 * (n ? n : 1));
  if (!buf)
    return fp_fail(err, FP_ERR_NOMEM, "out of memory summarising %zu descents", n);
  double *me = buf, *mt = buf + n, *se = buf + 2 * n, *st = buf + 3 * n, *de = buf + 4 * n,
         *dt = buf + 5 * n;
  for (int r = 0; r < HC_N_REPORTS; r++) {
    hc_row_t *row = &rows[r];
    memset(row, 0, sizeof *row);
    int kc[MISSION_MAX_CONTAINMENT] = { 0 }, kenv = 0;
    size_t nm = 0, ns = 0, nd = 0;
    for (size_t i = 0; i < n; i++) {
      if (h[i].n_containment > row->n_containment) {
        row->n_containment = h[i].n_containment;
        memcpy(row->containment_p, h[i].containment_p, sizeof row->containment_p);
      }
      for (size_t j = 0; j < h[i].n; j++) {
        const hc_point_t *p = &h[i].pt[j];
        if (p->report != r)
          continue;
        me[nm] = p->model_err_m;
        mt[nm] = fabs(p->model_time_err_s);
        nm++;
        for (int k = 0; k < p->n_containment; k++)
          kc[k] += p->held[k];
        kenv += p->envelope_held;
        if (isfinite(p->sondehub_err_m)) {
          se[ns] = p->sondehub_err_m;
          st[ns++] = fabs(p->sondehub_time_err_s);
        }
        if (isfinite(p->drift_err_m)) {
          de[nd] = p->drift_err_m;
          dt[nd++] = fabs(p->drift_time_err_s);
        }
        break;
      }
    }
    double dummy;
    row->n = (int)nm;
    med_p90(me, nm, &row->model_med_m, &row->model_p90_m);
    med_p90(mt, nm, &row->time_med_s, &dummy);
    row->n_sondehub = (int)ns;
    med_p90(se, ns, &row->sondehub_med_m, &row->sondehub_p90_m);
    med_p90(st, ns, &row->sondehub_time_med_s, &dummy);
    row->n_drift = (int)nd;
    med_p90(de, nd, &row->drift_med_m, &row->drift_p90_m);
    med_p90(dt, nd, &row->drift_time_med_s, &dummy);
    for (int k = 0; k < row->n_containment; k++)
      row->coverage[k] = hc_share(kc[k], (int)nm);
    row->envelope = hc_share(kenv, (int)nm);
  }
  free(buf);
  return FP_OK;
}
