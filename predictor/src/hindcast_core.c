/*
 * The hindcast's core (see hindcast_core.h): per-descent evaluation through
 * the predictor's re-prediction path, the two peers, the statistics.
 */
#define _POSIX_C_SOURCE 200809L
#include "hindcast_core.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "traj/air.h"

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
  fp_status_t rc = fp_descent_fit_state(d, d->fix[0].t_utc_s,
                                        d->fix[0].t_utc_s + o->mission.fit_window_s,
                                        d->fix[0].t_utc_s, dep, err);
  if (rc != FP_OK)
    return rc;
  /* The mission text names a sounding file; here the sounding is in
   * memory: the text is loaded with an embedded one, which is then
   * replaced by w and the whole mission validated again. */
  char *text = NULL;
  rc = fp_descent_mission_text(d, dep, sounding_name, "siziwang-dec-synthetic.wind",
                               &o->mission, &text, err);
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
    snprintf(tmp->wind_file, sizeof tmp->wind_file, "descent:%s", sounding_name);
    rc = mission_validate(tmp, err);
  }
  if (rc == FP_OK)
    *m = *tmp;
  free(tmp);
  return rc;
}

fp_status_t hc_track_at(const fp_descent_t *d, size_t i, const hc_opts_t *o,
                        fp_descent_state_t *st, fp_error_t *err)
{
  return fp_descent_track_at(d, i, o->track_window_s, st, err);
}

/* The fix at or before t_utc_s - PEER_WINDOW_S; false when there is none. */
static bool window_start(const fp_descent_t *d, size_t i, size_t *j)
{
  double t0 = d->fix[i].t_utc_s - PEER_WINDOW_S;
  if (d->fix[0].t_utc_s > t0)
    return false;
  *j = fp_descent_index_at(d, t0);
  return true;
}

fp_status_t hc_peer_sondehub(const fp_descent_t *d, size_t i, const wind_profile_t *w,
                             double *lat_deg, double *lon_deg, double *t_land_utc_s,
                             fp_error_t *err)
{
  size_t j;
  if (!window_start(d, i, &j))
    return fp_fail(err, FP_ERR_RANGE, "%s: no fix %g s before %.1f", d->name,
                   PEER_WINDOW_S, d->fix[i].t_utc_s);
  const fp_descent_fix_t *a = &d->fix[j], *b = &d->fix[i];
  double vz = (a->height_m - b->height_m) / (b->t_utc_s - a->t_utc_s);
  if (!(vz > 0.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: not descending at %.1f", d->name, b->t_utc_s);
  double v0 = vz * sqrt(traj_air_density_exact(w, b->height_m) / PEER_RHO0);
  double e = 0.0, n = 0.0, t = 0.0, h = b->height_m;
  while (h > 0.0) {
    double dh = fmin(PEER_STEP_M, h), mid = h - 0.5 * dh;
    double v = v0 * sqrt(PEER_RHO0 / traj_air_density_exact(w, mid));
    double dt = dh / v, we, wn;
    wind_at(w, mid, &we, &wn);
    e += we * dt;
    n += wn * dt;
    t += dt;
    h -= dh;
  }
  fp_descent_offset_position(b->lat_deg, b->lon_deg, e, n, lat_deg, lon_deg);
  *t_land_utc_s = b->t_utc_s + t;
  return FP_OK;
}

fp_status_t hc_peer_drift(const fp_descent_t *d, size_t i, double *lat_deg, double *lon_deg,
                          double *t_land_utc_s, fp_error_t *err)
{
  size_t j;
  if (!window_start(d, i, &j))
    return fp_fail(err, FP_ERR_RANGE, "%s: no fix %g s before %.1f", d->name,
                   PEER_WINDOW_S, d->fix[i].t_utc_s);
  const fp_descent_fix_t *a = &d->fix[j], *b = &d->fix[i];
  double dt = b->t_utc_s - a->t_utc_s, e, n;
  double vz = (a->height_m - b->height_m) / dt;
  if (!(vz > 0.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: not descending at %.1f", d->name, b->t_utc_s);
  fp_descent_offset_m(a->lat_deg, a->lon_deg, b->lat_deg, b->lon_deg, &e, &n);
  double tl = fmax(b->height_m, 0.0) / vz;
  fp_descent_offset_position(b->lat_deg, b->lon_deg, e / dt * tl, n / dt * tl, lat_deg,
                             lon_deg);
  *t_land_utc_s = b->t_utc_s + tl;
  return FP_OK;
}

/* One re-prediction, built as `predictor run` builds it from a BodyTrack
 * (run.c compute()): the mission's request, and for a track the tracked
 * body's time, ENU state and 3-sigma. */
static fp_status_t repredict(pipe_t *p, const mission_t *m, const traj_scenario_t *s,
                             double t_dep_utc_s, const fp_descent_state_t *tr,
                             const hc_opts_t *o, const pipe_result_t **r, fp_error_t *err)
{
  pipe_request_t rq = pipe_request_from_mission(m);
  if (tr) {
    rq.track_body = 0;
    rq.track_t_s = tr->t_utc_s - t_dep_utc_s;
    traj_state_from_track(s, tr->lat_deg, tr->lon_deg, tr->height_m, tr->ve_mps,
                          tr->vn_mps, tr->vu_mps, rq.track_y);
    rq.track_pos_3sigma_m = 3.0 * o->pos_sigma_m;
    rq.track_vel_3sigma_mps = 3.0 * o->vel_sigma_mps;
  }
  return pipe_compute(p, &rq, r, err);
}

/* Score one result against the splash point (ENU in the scenario frame). */
static void score_model(const pipe_result_t *r, double t_dep_utc_s, const double truth[2],
                        double t_splash, hc_point_t *pt)
{
  const pipe_body_t *b = &r->body[0];
  const pipe_level_t *g = &b->level[0];
  pt->model_err_m = hypot(b->exp_land_east_m - truth[0], b->exp_land_north_m - truth[1]);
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

static void score_peers(const fp_descent_t *d, size_t i, const wind_profile_t *w,
                        hc_point_t *pt)
{
  const fp_descent_fix_t *last = &d->fix[d->n - 1];
  double lat, lon, t;
  pt->sondehub_err_m = pt->sondehub_time_err_s = NAN;
  pt->drift_err_m = pt->drift_time_err_s = NAN;
  if (hc_peer_sondehub(d, i, w, &lat, &lon, &t, NULL) == FP_OK) {
    pt->sondehub_err_m = fp_descent_distance_m(last->lat_deg, last->lon_deg, lat, lon);
    pt->sondehub_time_err_s = t - last->t_utc_s;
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
  if (!p) {
    rc = err ? err->code : FP_ERR_NOMEM;
    goto done;
  }
  const fp_descent_fix_t *last = &d->fix[d->n - 1];
  double t0 = d->fix[0].t_utc_s, ts = last->t_utc_s;
  snprintf(h.name, sizeof h.name, "%s", d->name);
  snprintf(h.sounding, sizeof h.sounding, "%s", snd->name);
  h.splash_t_utc_s = ts;
  h.splash_lat_deg = last->lat_deg;
  h.splash_lon_deg = last->lon_deg;
  h.n_containment = m->pipeline.n_containment;
  memcpy(h.containment_p, m->pipeline.containment_p, sizeof h.containment_p);
  double ytruth[6];
  traj_state_from_track(&s, last->lat_deg, last->lon_deg, m->site.altitude_m, 0, 0, 0, ytruth);
  /* The evaluation times: the first fix, every step_s, and the reported
   * times before the splash, merged in time order. */
  size_t cap = (size_t)((ts - t0) / o->step_s) + HC_N_REPORTS + 2;
  h.pt = calloc(cap, sizeof *h.pt);
  if (!h.pt) {
    rc = fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", d->name);
    goto done;
  }
  int next_report = 1;
  double t_step = t0;
  bool first = true;
  for (;;) {
    double t;
    int report = -1;
    while (next_report < HC_N_REPORTS && ts - hc_report_ttg_s[next_report] <= t0)
      next_report++; /* that time is before the first fix */
    double tr = next_report < HC_N_REPORTS ? ts - hc_report_ttg_s[next_report] : (double)INFINITY;
    if (first) {
      t = t0;
      report = 0;
    } else if (tr <= t_step) {
      t = tr;
      report = next_report++;
      if (tr == t_step)
        t_step += o->step_s;
    } else {
      t = t_step;
      t_step += o->step_s;
    }
    if (t >= ts || h.n >= cap)
      break;
    size_t i = fp_descent_index_at(d, t);
    hc_point_t *pt = &h.pt[h.n];
    pt->report = report;
    pt->t_utc_s = d->fix[i].t_utc_s;
    pt->time_to_go_s = ts - pt->t_utc_s;
    pt->height_m = d->fix[i].height_m;
    const pipe_result_t *r;
    fp_descent_state_t st;
    if (first) {
      rc = repredict(p, m, &s, t0, NULL, o, &r, err);
      first = false;
      t_step = t0 + o->step_s;
    } else {
      if (hc_track_at(d, i, o, &st, NULL) != FP_OK || !(st.height_m > 0.0))
        continue; /* no track here (a gap): no prediction, as live */
      rc = repredict(p, m, &s, t0, &st, o, &r, err);
    }
    if (rc != FP_OK)
      goto done;
    score_model(r, t0, ytruth, ts, pt);
    score_peers(d, i, w, pt);
    h.n++;
  }
  *out = h;
  h.pt = NULL;
done:
  free(h.pt);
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
