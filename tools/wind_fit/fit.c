/*
 * The wind-error fit (see wind_fit.h): pairing, maximum likelihood with
 * analytic gradient (GSL BFGS), sandwich standard errors with pairs as
 * clusters, the correlation length from the residuals' autocorrelation, the
 * spread of the standardised errors, and the wind part of a landing error
 * with the hindcast's sounding.
 */
#include "wind_fit.h"

#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_sf_gamma.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/descent_mission.h"
#include "fp/wind.h"

#define WF_MAX_PARAMS (3 + WIND_ERROR_MAX_NODES)

void wf_deploy_position(const fp_descent_t *d, double *lat_deg, double *lon_deg)
{
  /* the deployment as the hindcast and mission-from-descent fit it (its
   * first fix that passes the rule, fp_descent_fit_deployment()) */
  fp_descent_mission_opts_t o = fp_descent_mission_defaults();
  fp_descent_state_t st;
  if (fp_descent_fit_deployment(d, o.fit_window_s, &st, NULL) == FP_OK) {
    *lat_deg = st.lat_deg;
    *lon_deg = st.lon_deg;
  } else {
    *lat_deg = d->fix[0].lat_deg;
    *lon_deg = d->fix[0].lon_deg;
  }
}

/* "HALO_20200122" from "HALO_20200122_151815": platform and day. */
void wf_flight_of(const char *name, char out[32])
{
  snprintf(out, 32, "%s", name);
  char *u = strchr(out, '_');
  if (u && (u = strchr(u + 1, '_')))
    *u = '\0';
}

void wf_data_free(wf_data_t *w)
{
  if (!w)
    return;
  free(w->obs);
  free(w->pair);
  w->obs = NULL;
  w->pair = NULL;
  w->n_obs = w->n_pairs = 0;
}

fp_status_t wf_pairs(const fp_descent_t *d, size_t n, double bin_m, bool latest_only,
                     wf_data_t *out, fp_error_t *err)
{
  wf_data_t w;
  memset(&w, 0, sizeof w);
  w.bin_m = bin_m;
  wind_profile_t *prof = malloc((n ? n : 1) * sizeof *prof);
  int *flight = malloc((n ? n : 1) * sizeof *flight);
  bool *ok = malloc((n ? n : 1) * sizeof *ok);
  if (!prof || !flight || !ok) {
    free(prof);
    free(flight);
    free(ok);
    return fp_fail(err, FP_ERR_NOMEM, "wind fit: out of memory for %zu descents", n);
  }
  for (size_t i = 0; i < n; i++) {
    fp_error_t e2;
    ok[i] = fp_descent_sounding(&d[i], bin_m, &prof[i], NULL, &e2) == FP_OK;
    if (!ok[i])
      fprintf(stderr, "wind fit: %s left out: %s\n", d[i].name, e2.msg);
    char f[32];
    wf_flight_of(d[i].name, f);
    int k = 0;
    while (k < w.n_flights && strcmp(w.flight_name[k], f) != 0)
      k++;
    if (k == w.n_flights) {
      if (w.n_flights == WF_MAX_FLIGHTS) {
        free(prof);
        free(flight);
        free(ok);
        return fp_fail(err, FP_ERR_RANGE, "wind fit: more than %d flights", WF_MAX_FLIGHTS);
      }
      memcpy(w.flight_name[w.n_flights++], f, 32);
    }
    flight[i] = k;
  }
  size_t cap_p = 64, cap_o = 1024;
  w.pair = malloc(cap_p * sizeof *w.pair);
  w.obs = malloc(cap_o * sizeof *w.obs);
  fp_status_t rc = FP_OK;
  if (!w.pair || !w.obs)
    rc = fp_fail(err, FP_ERR_NOMEM, "wind fit: out of memory");
  for (size_t i = 0; rc == FP_OK && i < n; i++) {
    if (!ok[i])
      continue;
    double lat, lon;
    wf_deploy_position(&d[i], &lat, &lon);
    /* the hindcast's sounding of d[i] (its rule, not a copy of it) */
    long snd = fp_descent_predecessor(&d[i], d, n, WF_AGE_MIN_S, WF_AGE_MAX_S);
    for (size_t j = 0; rc == FP_OK && j < n; j++) {
      if (!ok[j] || flight[j] != flight[i] || (latest_only && (long)j != snd))
        continue;
      double age = d[i].fix[0].t_utc_s - d[j].fix[0].t_utc_s;
      if (age < WF_AGE_MIN_S || age > WF_AGE_MAX_S)
        continue;
      const wind_profile_t *a = &prof[i], *b = &prof[j];
      double dist = fp_descent_distance_m(lat, lon, b->lat_deg, b->lon_deg);
      wf_pair_t p = { flight[i], i, j, w.n_obs, 0, age, dist, (long)j == snd };
      size_t kb = 0;
      for (size_t ka = 0; ka < a->n; ka++) {
        while (kb < b->n && b->level[kb].alt_msl_m < a->level[ka].alt_msl_m)
          kb++;
        if (kb == b->n || b->level[kb].alt_msl_m != a->level[ka].alt_msl_m)
          continue;
        double ea, na, eb, nb;
        wind_components(a->level[ka].speed_mps, a->level[ka].dir_from_deg, &ea, &na);
        wind_components(b->level[kb].speed_mps, b->level[kb].dir_from_deg, &eb, &nb);
        if (w.n_obs == cap_o) {
          wf_obs_t *o = realloc(w.obs, 2 * cap_o * sizeof *o);
          if (!o) {
            rc = fp_fail(err, FP_ERR_NOMEM, "wind fit: out of memory");
            break;
          }
          w.obs = o;
          cap_o *= 2;
        }
        w.obs[w.n_obs++] = (wf_obs_t){ age, dist, a->level[ka].alt_msl_m, ea - eb, na - nb,
                                              eb, nb };
        p.n++;
      }
      if (rc != FP_OK || p.n == 0)
        continue;
      if (w.n_pairs == cap_p) {
        wf_pair_t *q = realloc(w.pair, 2 * cap_p * sizeof *q);
        if (!q) {
          rc = fp_fail(err, FP_ERR_NOMEM, "wind fit: out of memory");
          break;
        }
        w.pair = q;
        cap_p *= 2;
      }
      w.pair[w.n_pairs++] = p;
    }
  }
  free(prof);
  free(flight);
  free(ok);
  if (rc != FP_OK) {
    wf_data_free(&w);
    return rc;
  }
  if (w.n_pairs == 0) {
    wf_data_free(&w);
    return fp_fail(err, FP_ERR_MISSING, "wind fit: no pairs (no descent has a predecessor "
                   "of the same platform and day %g-%g min older)", WF_AGE_MIN_S / 60.0,
                   WF_AGE_MAX_S / 60.0);
  }
  *out = w;
  return FP_OK;
}

/* ---- the likelihood ---- */

typedef struct fit_ctx {
  const wf_data_t *w;
  int skip;
  int n_nodes;
  const double *nodes;
  int np;
} fit_ctx_t;

/* Piecewise-linear weights of the nodes at height h (constant beyond). */
static void node_weights(const double *nodes, int nn, double h, double *wt)
{
  for (int k = 0; k < nn; k++)
    wt[k] = 0.0;
  if (nn == 1 || h <= nodes[0]) {
    wt[0] = 1.0;
    return;
  }
  if (h >= nodes[nn - 1]) {
    wt[nn - 1] = 1.0;
    return;
  }
  int k = 0;
  while (k + 2 < nn && nodes[k + 1] <= h)
    k++;
  double f = (h - nodes[k]) / (nodes[k + 1] - nodes[k]);
  wt[k] = 1.0 - f;
  wt[k + 1] = f;
}

/* sigma^2 of obs o and its derivatives J[np] in the log-parameters
 * theta = (ln s0, ln a, ln b, ln g_1 .. ln g_{K-1}), g_0 = 1. */
static double obs_var(const fit_ctx_t *c, const double *th, const wf_obs_t *o, double *J)
{
  double s02 = exp(2 * th[0]), a2 = exp(2 * th[1]) * o->age_s * o->age_s,
         b2 = exp(2 * th[2]) * o->dist_m * o->dist_m;
  double v = s02 + a2 + b2;
  double wt[WIND_ERROR_MAX_NODES], gk[WIND_ERROR_MAX_NODES];
  node_weights(c->nodes, c->n_nodes, o->h_m, wt);
  double g = 0.0;
  for (int k = 0; k < c->n_nodes; k++) {
    gk[k] = k == 0 ? 1.0 : exp(th[2 + k]);
    g += wt[k] * gk[k];
  }
  double g2 = g * g;
  if (J) {
    J[0] = 2 * s02 * g2;
    J[1] = 2 * a2 * g2;
    J[2] = 2 * b2 * g2;
    for (int k = 1; k < c->n_nodes; k++)
      J[2 + k] = 2 * v * g * wt[k] * gk[k];
  }
  return v * g2;
}

static bool pair_used(const fit_ctx_t *c, const wf_pair_t *p)
{
  return c->skip < 0 || p->flight != c->skip;
}

static void nll_fdf(const gsl_vector *x, void *params, double *f, gsl_vector *df)
{
  const fit_ctx_t *c = params;
  double th[WF_MAX_PARAMS], J[WF_MAX_PARAMS], g[WF_MAX_PARAMS] = { 0 };
  for (int j = 0; j < c->np; j++)
    th[j] = gsl_vector_get(x, (size_t)j);
  double s = 0.0;
  for (size_t p = 0; p < c->w->n_pairs; p++) {
    const wf_pair_t *pp = &c->w->pair[p];
    if (!pair_used(c, pp))
      continue;
    for (size_t i = pp->first; i < pp->first + pp->n; i++) {
      const wf_obs_t *o = &c->w->obs[i];
      double v = obs_var(c, th, o, df ? J : NULL);
      double e2 = o->de_mps * o->de_mps + o->dn_mps * o->dn_mps;
      s += log(v) + 0.5 * e2 / v; /* two components: 2 * 0.5 ln v */
      if (df) {
        double dl = 1.0 / v - 0.5 * e2 / (v * v);
        for (int j = 0; j < c->np; j++)
          g[j] += dl * J[j];
      }
    }
  }
  if (f)
    *f = s;
  if (df)
    for (int j = 0; j < c->np; j++)
      gsl_vector_set(df, (size_t)j, g[j]);
}

static double nll_f(const gsl_vector *x, void *params)
{
  double f;
  nll_fdf(x, params, &f, NULL);
  return f;
}

static void nll_df(const gsl_vector *x, void *params, gsl_vector *df)
{
  nll_fdf(x, params, NULL, df);
}

static void model_from_theta(const fit_ctx_t *c, const double *th, wind_error_model_t *m)
{
  memset(m, 0, sizeof *m);
  m->s0_mps = exp(th[0]);
  m->a_mps_per_s = exp(th[1]);
  m->b_mps_per_m = exp(th[2]);
  m->n_nodes = c->n_nodes;
  for (int k = 0; k < c->n_nodes; k++) {
    m->node_h_m[k] = c->nodes[k];
    m->node_g[k] = k == 0 ? 1.0 : exp(th[2 + k]);
  }
  m->corr_length_m = 1000.0;
}

static bool select_flight(int sel, int flight);

void wf_lag_corr(const wf_data_t *w, const wind_error_model_t *m, int flight,
                 bool latest_only, double mid_lo, double mid_hi, int nlag,
                 double r[][3], double *cnt)
{
  for (int k = 1; k <= nlag && k <= WF_MAX_LAG; k++) {
    /* [0], [1]: east, north; [2] both, summed in the order of the fit's
     * own autocorrelation (its length is fitted to r[k][2]) */
    double sxy[3] = { 0 }, sxx[3] = { 0 }, syy[3] = { 0 };
    for (size_t p = 0; p < w->n_pairs; p++) {
      const wf_pair_t *pp = &w->pair[p];
      if (!select_flight(flight, pp->flight) || (latest_only && !pp->latest))
        continue;
      for (size_t i = pp->first; i < pp->first + pp->n; i++) {
        const wf_obs_t *a = &w->obs[i];
        double target = a->h_m + k * w->bin_m;
        for (size_t j = i + 1; j < pp->first + pp->n; j++) {
          const wf_obs_t *b = &w->obs[j];
          if (b->h_m > target + 0.5 * w->bin_m)
            break;
          if (fabs(b->h_m - target) > 0.5 * w->bin_m)
            continue;
          double mid = 0.5 * (a->h_m + b->h_m);
          if (!(mid >= mid_lo && mid < mid_hi))
            continue;
          cnt[k] += 1.0;
          double sa = wind_error_sigma_mps(m, a->age_s, a->dist_m, a->h_m);
          double sb = wind_error_sigma_mps(m, b->age_s, b->dist_m, b->h_m);
          double xe = a->de_mps / sa, ye = b->de_mps / sb;
          double xn = a->dn_mps / sa, yn = b->dn_mps / sb;
          sxy[2] += xe * ye + xn * yn;
          sxx[2] += xe * xe + xn * xn;
          syy[2] += ye * ye + yn * yn;
          sxy[0] += xe * ye, sxx[0] += xe * xe, syy[0] += ye * ye;
          sxy[1] += xn * yn, sxx[1] += xn * xn, syy[1] += yn * yn;
        }
      }
    }
    for (int c = 0; c < 3; c++)
      r[k][c] = sxx[c] > 0 && syy[c] > 0 ? sxy[c] / sqrt(sxx[c] * syy[c]) : 0.0;
  }
}

/* Autocorrelation of the standardised residuals at lag k bins (k >= 1),
 * both components, over the pairs the fit uses; fills r[1..nlag]. */
static void residual_acf_band(const fit_ctx_t *c, const wind_error_model_t *m, int nlag,
                              double mid_lo, double mid_hi, double *r, double *cnt)
{
  double rk[WF_MAX_LAG + 1][3];
  wf_lag_corr(c->w, m, c->skip < 0 ? -1 : -2 - c->skip, false, mid_lo, mid_hi, nlag, rk, cnt);
  for (int k = 1; k <= nlag; k++)
    r[k] = rk[k][2];
}

/* Over all heights. */
static void residual_acf(const fit_ctx_t *c, const wind_error_model_t *m, int nlag, double *r)
{
  double cnt[WF_MAX_LAG + 1] = { 0 };
  residual_acf_band(c, m, nlag, -(double)INFINITY, (double)INFINITY, r, cnt);
}

/* The Matern 3/2 length whose correlation is nearest (least squares over
 * the lags with at least WF_MIN_LAG_PRODUCTS products) to r[1..nlag]; 0
 * when fewer than two lags qualify. */
#define WF_MIN_LAG_PRODUCTS 200.0
static double fit_m32_length(const double *r, const double *cnt, int nlag, double bin_m)
{
  int used = 0;
  for (int k = 1; k <= nlag; k++)
    used += cnt[k] >= WF_MIN_LAG_PRODUCTS;
  if (used < 2)
    return 0.0;
  double best = INFINITY, best_l = 0.0;
  for (int i = 0; i <= 400; i++) {
    double l = 50.0 * exp(i * log(20000.0 / 50.0) / 400.0), s = 0.0;
    for (int k = 1; k <= nlag; k++) {
      if (cnt[k] < WF_MIN_LAG_PRODUCTS)
        continue;
      double d = r[k] - wind_error_matern32(k * bin_m, l);
      s += d * d;
    }
    if (s < best) {
      best = s;
      best_l = l;
    }
  }
  return best_l;
}

fp_status_t wf_fit(const wf_data_t *w, int skip_flight, const double *nodes_h_m, int n_nodes,
                   wind_error_model_t *out, fp_error_t *err)
{
  if (n_nodes < 1 || n_nodes > WIND_ERROR_MAX_NODES)
    return fp_fail(err, FP_ERR_RANGE, "wind fit: %d height nodes, expected 1..%d", n_nodes,
                   WIND_ERROR_MAX_NODES);
  fit_ctx_t c = { w, skip_flight, n_nodes, nodes_h_m, 2 + n_nodes };
  size_t used = 0;
  for (size_t p = 0; p < w->n_pairs; p++)
    used += pair_used(&c, &w->pair[p]);
  if (used < (size_t)c.np)
    return fp_fail(err, FP_ERR_MISSING, "wind fit: %zu pairs for %d parameters", used, c.np);
  gsl_multimin_function_fdf fn = { nll_f, nll_df, nll_fdf, (size_t)c.np, &c };
  gsl_vector *x = gsl_vector_alloc((size_t)c.np);
  gsl_multimin_fdfminimizer *mz =
      gsl_multimin_fdfminimizer_alloc(gsl_multimin_fdfminimizer_vector_bfgs2, (size_t)c.np);
  if (!x || !mz) {
    gsl_vector_free(x);
    gsl_multimin_fdfminimizer_free(mz);
    return fp_fail(err, FP_ERR_NOMEM, "wind fit: out of memory");
  }
  /* Start: 1 m/s, 1 m/s per 20 min, 1 m/s per 20 km, flat in height. */
  gsl_vector_set_zero(x);
  gsl_vector_set(x, 0, log(1.0));
  gsl_vector_set(x, 1, log(1.0 / 1200.0));
  gsl_vector_set(x, 2, log(1.0 / 20000.0));
  gsl_multimin_fdfminimizer_set(mz, &fn, x, 0.1, 0.1);
  int status = GSL_CONTINUE;
  for (int it = 0; it < 2000 && status == GSL_CONTINUE; it++) {
    if (gsl_multimin_fdfminimizer_iterate(mz))
      break;
    status = gsl_multimin_test_gradient(mz->gradient, 1e-6 * (double)used);
  }
  double th[WF_MAX_PARAMS];
  for (int j = 0; j < c.np; j++)
    th[j] = gsl_vector_get(mz->x, (size_t)j);
  gsl_multimin_fdfminimizer_free(mz);
  gsl_vector_free(x);

  /* Sandwich covariance: I^-1 B I^-1, I the expected information, B the
   * outer product of the pairs' summed scores. */
  int np = c.np;
  gsl_matrix *I = gsl_matrix_calloc((size_t)np, (size_t)np);
  gsl_matrix *B = gsl_matrix_calloc((size_t)np, (size_t)np);
  gsl_matrix *T = gsl_matrix_calloc((size_t)np, (size_t)np);
  gsl_matrix *V = gsl_matrix_calloc((size_t)np, (size_t)np);
  gsl_permutation *perm = gsl_permutation_alloc((size_t)np);
  gsl_matrix *Iinv = gsl_matrix_calloc((size_t)np, (size_t)np);
  if (!I || !B || !T || !V || !perm || !Iinv) {
    gsl_matrix_free(I), gsl_matrix_free(B), gsl_matrix_free(T), gsl_matrix_free(V);
    gsl_matrix_free(Iinv);
    gsl_permutation_free(perm);
    return fp_fail(err, FP_ERR_NOMEM, "wind fit: out of memory");
  }
  size_t nobs = 0;
  for (size_t p = 0; p < w->n_pairs; p++) {
    const wf_pair_t *pp = &w->pair[p];
    if (!pair_used(&c, pp))
      continue;
    double sc[WF_MAX_PARAMS] = { 0 }, J[WF_MAX_PARAMS];
    for (size_t i = pp->first; i < pp->first + pp->n; i++) {
      const wf_obs_t *o = &w->obs[i];
      double v = obs_var(&c, th, o, J);
      double e2 = o->de_mps * o->de_mps + o->dn_mps * o->dn_mps;
      double dl = 1.0 / v - 0.5 * e2 / (v * v);
      for (int a = 0; a < np; a++) {
        sc[a] += dl * J[a];
        for (int b = 0; b < np; b++)
          *gsl_matrix_ptr(I, (size_t)a, (size_t)b) += J[a] * J[b] / (v * v);
      }
      nobs++;
    }
    for (int a = 0; a < np; a++)
      for (int b = 0; b < np; b++)
        *gsl_matrix_ptr(B, (size_t)a, (size_t)b) += sc[a] * sc[b];
  }
  int sig;
  gsl_linalg_LU_decomp(I, perm, &sig);
  gsl_linalg_LU_invert(I, perm, Iinv);
  gsl_matrix_set_zero(T);
  for (int a = 0; a < np; a++)
    for (int b = 0; b < np; b++) {
      double s = 0.0;
      for (int k = 0; k < np; k++)
        s += gsl_matrix_get(Iinv, (size_t)a, (size_t)k) * gsl_matrix_get(B, (size_t)k, (size_t)b);
      gsl_matrix_set(T, (size_t)a, (size_t)b, s);
    }
  for (int a = 0; a < np; a++)
    for (int b = 0; b < np; b++) {
      double s = 0.0;
      for (int k = 0; k < np; k++)
        s += gsl_matrix_get(T, (size_t)a, (size_t)k) * gsl_matrix_get(Iinv, (size_t)k, (size_t)b);
      gsl_matrix_set(V, (size_t)a, (size_t)b, s);
    }
  double se_log[3];
  for (int a = 0; a < 3; a++)
    se_log[a] = sqrt(fmax(gsl_matrix_get(V, (size_t)a, (size_t)a), 0.0));
  gsl_matrix_free(I), gsl_matrix_free(B), gsl_matrix_free(T), gsl_matrix_free(V);
  gsl_matrix_free(Iinv);
  gsl_permutation_free(perm);

  wind_error_model_t m;
  model_from_theta(&c, th, &m);
  m.s0_se_mps = m.s0_mps * se_log[0];
  m.a_se_mps_per_s = m.a_mps_per_s * se_log[1];
  m.b_se_mps_per_m = m.b_mps_per_m * se_log[2];
  m.n_pairs = (int)used;

  /* Correlation length: exp(-lag / L) fitted to the residuals'
   * autocorrelation at lags up to 3 km, by a grid search in ln L. */
  int nlag = (int)floor(3000.0 / w->bin_m);
  if (nlag < 1)
    nlag = 1;
  if (nlag > WF_MAX_LAG)
    nlag = WF_MAX_LAG;
  double r[WF_MAX_LAG + 1];
  residual_acf(&c, &m, nlag, r);
  double best = INFINITY, best_l = 1000.0;
  for (int i = 0; i <= 400; i++) {
    double l = 50.0 * exp(i * log(20000.0 / 50.0) / 400.0), s = 0.0;
    for (int k = 1; k <= nlag; k++) {
      double d = r[k] - exp(-k * w->bin_m / l);
      s += d * d;
    }
    if (s < best) {
      best = s;
      best_l = l;
    }
  }
  m.corr_length_m = best_l;
  /* The learning's correlation (docs/model.md, "Learning from the track"):
   * Matern 3/2, its length fitted per height node to the autocorrelation
   * of the pairs of bins whose midpoint lies nearer that node than any
   * other (lags up to 3 km); a node without data takes its neighbour's. */
  for (int k = 0; k < m.n_nodes; k++) {
    double lo = k > 0 ? 0.5 * (m.node_h_m[k - 1] + m.node_h_m[k]) : -(double)INFINITY;
    double hi = k + 1 < m.n_nodes ? 0.5 * (m.node_h_m[k] + m.node_h_m[k + 1]) : (double)INFINITY;
    double rb[WF_MAX_LAG + 1], cnt[WF_MAX_LAG + 1] = { 0 };
    residual_acf_band(&c, &m, nlag, lo, hi, rb, cnt);
    m.node_len_m[k] = fit_m32_length(rb, cnt, nlag, w->bin_m);
  }
  for (int k = 1; k < m.n_nodes; k++)
    if (!(m.node_len_m[k] > 0.0))
      m.node_len_m[k] = m.node_len_m[k - 1];
  for (int k = m.n_nodes - 2; k >= 0; k--)
    if (!(m.node_len_m[k] > 0.0))
      m.node_len_m[k] = m.node_len_m[k + 1];
  if (!(m.node_len_m[0] > 0.0))
    for (int k = 0; k < m.n_nodes; k++)
      m.node_len_m[k] = 0.0; /* none fitted: the exponential's length */
  (void)nobs;
  fp_status_t rc = wind_error_validate(&m, "wind fit", err);
  if (rc != FP_OK)
    return rc;
  *out = m;
  return FP_OK;
}

static bool select_flight(int sel, int flight)
{
  if (sel == -1)
    return true;
  if (sel >= 0)
    return flight == sel;
  return flight != -2 - sel;
}

void wf_spread(const wf_data_t *w, const wind_error_model_t *m, int flight, double age_lo,
               double age_hi, double dist_lo, double dist_hi, wf_spread_t *out)
{
  double sz = 0.0, sp_c = 0.0, sp_f = 0.0;
  size_t nz = 0, in = 0, npair = 0;
  for (size_t p = 0; p < w->n_pairs; p++) {
    const wf_pair_t *pp = &w->pair[p];
    if (!select_flight(flight, pp->flight))
      continue;
    if (isfinite(age_lo) && (pp->age_s < age_lo || pp->age_s >= age_hi))
      continue;
    if (isfinite(dist_lo) && (pp->dist_m < dist_lo || pp->dist_m >= dist_hi))
      continue;
    double me = 0.0, mn = 0.0, msig = 0.0, vc = 0.0;
    for (size_t i = pp->first; i < pp->first + pp->n; i++) {
      const wf_obs_t *o = &w->obs[i];
      double s = wind_error_sigma_mps(m, o->age_s, o->dist_m, o->h_m);
      double ze = o->de_mps / s, zn = o->dn_mps / s;
      sz += ze * ze + zn * zn;
      nz += 2;
      in += (size_t)(fabs(ze) < 1.645) + (size_t)(fabs(zn) < 1.645);
      me += o->de_mps;
      mn += o->dn_mps;
      msig += s;
      for (size_t j = pp->first; j < pp->first + pp->n; j++) {
        const wf_obs_t *q = &w->obs[j];
        vc += s * wind_error_sigma_mps(m, q->age_s, q->dist_m, q->h_m) *
              wind_error_corr(m, o->h_m, q->h_m);
      }
    }
    double nn = (double)pp->n;
    me /= nn;
    mn /= nn;
    msig /= nn;
    vc /= nn * nn;
    sp_c += (me * me + mn * mn) / vc;
    sp_f += (me * me + mn * mn) / (msig * msig);
    npair++;
  }
  out->n_obs = nz / 2;
  out->n_pairs = npair;
  out->rms_z = nz ? sqrt(sz / (double)nz) : (double)NAN;
  out->in90 = nz ? (double)in / (double)nz : (double)NAN;
  out->rms_pair_corr = npair ? sqrt(sp_c / (2.0 * (double)npair)) : (double)NAN;
  out->rms_pair_full = npair ? sqrt(sp_f / (2.0 * (double)npair)) : (double)NAN;
}

void wf_cond_skill(const wf_data_t *w, const wind_error_model_t *m, int flight, double h0_lo,
                   double h0_hi, double rms[WF_COND_KINDS], size_t *n_cases)
{
  double s2[WF_COND_KINDS] = { 0 };
  size_t nc = 0;
  for (size_t p = 0; p < w->n_pairs; p++) {
    const wf_pair_t *pp = &w->pair[p];
    if (flight >= 0 && pp->flight != flight)
      continue;
    for (size_t i = pp->first + 1; i < pp->first + pp->n; i++) {
      const wf_obs_t *o = &w->obs[i];
      if (!(o->h_m >= h0_lo && o->h_m < h0_hi))
        continue;
      double s0 = wind_error_sigma_mps(m, o->age_s, o->dist_m, o->h_m);
      double me = 0.0, mn = 0.0, beta[WF_COND_KINDS] = { 0 };
      size_t nb = i - pp->first;
      for (size_t j = pp->first; j < i; j++) {
        const wf_obs_t *b = &w->obs[j];
        double r = wind_error_sigma_mps(m, b->age_s, b->dist_m, b->h_m) / s0;
        me += b->de_mps / (double)nb;
        mn += b->dn_mps / (double)nb;
        beta[1] += r * wind_error_corr(m, o->h_m, b->h_m) / (double)nb;
        beta[2] += r * wind_error_matern32(o->h_m - b->h_m, m->corr_length_m) / (double)nb;
        beta[3] += r * wind_error_corr_m32(m, o->h_m, b->h_m) / (double)nb;
      }
      for (int k = 0; k < WF_COND_KINDS; k++) {
        double ee = me - beta[k] * o->de_mps, en = mn - beta[k] * o->dn_mps;
        s2[k] += ee * ee + en * en;
      }
      nc++;
    }
  }
  for (int k = 0; k < WF_COND_KINDS; k++)
    rms[k] = nc ? sqrt(s2[k] / (2.0 * (double)nc)) : (double)NAN;
  *n_cases = nc;
}

static void pair_layer_mean(const wf_data_t *w, const wf_pair_t *pp, double depth, double *e,
                            double *n);

/* The correlation of layer_deviates(). */
typedef enum { DEV_EXP, DEV_LEARNER, DEV_SAMPLER } dev_corr_t;

/* wf_layer_deviates(), wf_layer_deviates_ml() and wf_layer_deviates_sampler():
 * DEV_EXP about the sounding under exp(-d / L); else the error about the
 * layer's prior mean, sigma times its factor, and the learner's correlation
 * (DEV_LEARNER, wind_error_ml_corr()) or the sampler's (DEV_SAMPLER,
 * wind_error_sampler_corr()). */
static size_t layer_deviates(const wf_data_t *w, const wind_error_model_t *m, int flight,
                             bool latest_only, double top_m, dev_corr_t kind, double *u)
{
  bool ml = kind != DEV_EXP;
  size_t nu = 0;
  for (size_t p = 0; p < w->n_pairs; p++) {
    const wf_pair_t *pp = &w->pair[p];
    if (!select_flight(flight, pp->flight) || (latest_only && !pp->latest))
      continue;
    double me = 0.0, mn = 0.0, vc = 0.0, le = 0.0, ln = 0.0;
    if (ml && m->ml_depth_m > 0.0)
      pair_layer_mean(w, pp, m->ml_depth_m, &le, &ln);
    size_t k = 0;
    for (size_t i = pp->first; i < pp->first + pp->n; i++) {
      const wf_obs_t *o = &w->obs[i];
      if (o->h_m > top_m)
        break; /* bins ascend */
      double s = wind_error_sigma_mps(m, o->age_s, o->dist_m, o->h_m);
      me += o->de_mps;
      mn += o->dn_mps;
      if (ml) {
        s *= wind_error_ml_sigma_factor(m, o->h_m);
        me -= wind_error_ml_mean(m, o->h_m, o->se_mps, le);
        mn -= wind_error_ml_mean(m, o->h_m, o->sn_mps, ln);
      }
      for (size_t j = pp->first; j < pp->first + pp->n && w->obs[j].h_m <= top_m; j++) {
        const wf_obs_t *q = &w->obs[j];
        double sq = wind_error_sigma_mps(m, q->age_s, q->dist_m, q->h_m);
        vc += kind == DEV_EXP ? s * sq * wind_error_corr(m, o->h_m, q->h_m)
              : s * sq * wind_error_ml_sigma_factor(m, q->h_m) *
                    (kind == DEV_LEARNER ? wind_error_ml_corr(m, o->h_m, q->h_m, 0.0)
                                         : wind_error_sampler_corr(m, o->h_m, q->h_m, 0.0));
      }
      k++;
    }
    if (k < 2 || !(vc > 0.0))
      continue;
    /* mean / sqrt(var of the mean): the 1/k of both cancel */
    u[nu++] = me / sqrt(vc);
    u[nu++] = mn / sqrt(vc);
  }
  return nu;
}

size_t wf_layer_deviates(const wf_data_t *w, const wind_error_model_t *m, int flight,
                         bool latest_only, double top_m, double *u)
{
  return layer_deviates(w, m, flight, latest_only, top_m, DEV_EXP, u);
}

size_t wf_layer_deviates_ml(const wf_data_t *w, const wind_error_model_t *m, int flight,
                            bool latest_only, double top_m, double *u)
{
  return layer_deviates(w, m, flight, latest_only, top_m, DEV_LEARNER, u);
}

size_t wf_layer_deviates_sampler(const wf_data_t *w, const wind_error_model_t *m, int flight,
                                 bool latest_only, double top_m, double *u)
{
  return layer_deviates(w, m, flight, latest_only, top_m, DEV_SAMPLER, u);
}

double wf_t_unit_logpdf(double x, double nu)
{
  static const double log_sqrt_2pi = 0.91893853320467274178;
  if (!(nu < WF_NU_MAX))
    return -0.5 * x * x - log_sqrt_2pi;
  /* t_nu(x / s) / s, s^2 = (nu - 2) / nu: variance 1 */
  double s2 = (nu - 2.0) / nu;
  return gsl_sf_lngamma(0.5 * (nu + 1.0)) - gsl_sf_lngamma(0.5 * nu) -
         0.5 * log(nu * M_PI * s2) - 0.5 * (nu + 1.0) * log1p(x * x / (s2 * nu));
}

/* log-likelihood of u under a t of nu scaled by `scale` (per unit variance) */
static double t_ll(const double *u, size_t n, double nu, double scale)
{
  double s = 0.0;
  for (size_t i = 0; i < n; i++)
    s += wf_t_unit_logpdf(u[i] / scale, nu) - log(scale);
  return s;
}

/* The t's unit-variance scale maximising the likelihood at a given nu: the
 * EM fixed point s^2 = mean((nu + 1) u^2 / (nu s2 + u^2 / s^2)) s^2 / ... in
 * the raw scale c = s sqrt(s2): c^2 = mean(w u^2), w = (nu + 1) / (nu + u^2 / c^2). */
static double t_scale_ml(const double *u, size_t n, double nu)
{
  double s2 = nu < WF_NU_MAX ? (nu - 2.0) / nu : 1.0, c2 = s2;
  for (int it = 0; it < 200 && nu < WF_NU_MAX; it++) {
    double acc = 0.0;
    for (size_t i = 0; i < n; i++)
      acc += (nu + 1.0) * u[i] * u[i] / (nu + u[i] * u[i] / c2);
    double c2n = acc / (double)n;
    if (fabs(c2n - c2) < 1e-12 * c2)
      break;
    c2 = c2n;
  }
  if (!(nu < WF_NU_MAX)) {
    double acc = 0.0;
    for (size_t i = 0; i < n; i++)
      acc += u[i] * u[i];
    return sqrt(acc / (double)n);
  }
  return sqrt(c2 / s2);
}

void wf_fit_nu(const double *u, size_t n, wf_tail_fit_t *out)
{
  memset(out, 0, sizeof *out);
  out->n = n;
  double m2 = 0.0, m4 = 0.0;
  for (size_t i = 0; i < n; i++) {
    m2 += u[i] * u[i];
    m4 += u[i] * u[i] * u[i] * u[i];
  }
  m2 /= (double)(n ? n : 1);
  m4 /= (double)(n ? n : 1);
  out->rms = sqrt(m2);
  out->kurtosis = m2 > 0.0 ? m4 / (m2 * m2) : (double)NAN;
  out->ll_normal = t_ll(u, n, INFINITY, 1.0);
  /* a grid in ln(nu - 2) (the likelihood is smooth and one-dimensional; a
   * grid cannot stop in a local optimum), refined once around the best */
  double best = out->ll_normal, best_nu = WF_NU_MAX, bestf = -INFINITY, bestf_nu = WF_NU_MAX,
         bestf_s = out->rms;
  double lo = log(0.05), hi = log(WF_NU_MAX - 2.0);
  for (int pass = 0; pass < 2; pass++) {
    for (int i = 0; i <= 200; i++) {
      double nu = 2.0 + exp(lo + (hi - lo) * i / 200.0);
      double ll = t_ll(u, n, nu, 1.0);
      if (ll > best) {
        best = ll;
        best_nu = nu;
      }
      double sc = t_scale_ml(u, n, nu), llf = t_ll(u, n, nu, sc);
      if (llf > bestf) {
        bestf = llf;
        bestf_nu = nu;
        bestf_s = sc;
      }
    }
    double c = log(best_nu - 2.0), step = (hi - lo) / 200.0;
    lo = c - 2.0 * step;
    hi = fmin(c + 2.0 * step, log(WF_NU_MAX - 2.0));
  }
  double scn = out->rms, lln = t_ll(u, n, INFINITY, scn);
  if (lln > bestf) {
    bestf_nu = WF_NU_MAX;
    bestf_s = scn;
  }
  out->nu = best_nu;
  out->ll_t = best;
  out->nu_se = INFINITY;
  if (best_nu < WF_NU_MAX) {
    double h = 0.01 * (best_nu - 2.0);
    double d2 = (t_ll(u, n, best_nu + h, 1.0) - 2.0 * best + t_ll(u, n, best_nu - h, 1.0)) /
                (h * h);
    if (d2 < 0.0)
      out->nu_se = 1.0 / sqrt(-d2);
  }
  out->nu_free = bestf_nu;
  out->scale_free = bestf_s;
}

const double wf_tail_layer_top_m[WF_N_TAIL_LAYERS] = { INFINITY, 7000.0, 3500.0, 1500.0 };

static size_t fit_model_nu(const wf_data_t *w, const wind_error_model_t *m, int flight,
                           dev_corr_t kind, wf_tail_fit_t *out)
{
  memset(out, 0, sizeof *out);
  size_t per = 2 * w->n_pairs, n = 0;
  double *u = malloc((per ? per : 1) * WF_N_TAIL_LAYERS * sizeof *u);
  if (!u)
    return 0;
  for (int l = 0; l < WF_N_TAIL_LAYERS; l++)
    n += layer_deviates(w, m, flight, true, wf_tail_layer_top_m[l], kind, u + n);
  if (n > 0)
    wf_fit_nu(u, n, out);
  free(u);
  return n;
}

size_t wf_fit_model_nu(const wf_data_t *w, const wind_error_model_t *m, int flight,
                       wf_tail_fit_t *out)
{
  return fit_model_nu(w, m, flight, DEV_SAMPLER, out);
}

size_t wf_fit_model_nu_exp(const wf_data_t *w, const wind_error_model_t *m, int flight,
                           wf_tail_fit_t *out)
{
  return fit_model_nu(w, m, flight, DEV_EXP, out);
}

fp_status_t wf_write_c(const wind_error_model_t *m, const char *path, const char *command,
                       fp_error_t *err)
{
  char tmp[1100];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  if (!f)
    return fp_fail(err, FP_ERR_IO, "%s: cannot write", tmp);
  fprintf(f, "/* Generated by fp_wind_fit; do not edit.  Regenerate with:\n"
             " *   %s\n"
             " * (docs/model.md, \"Wind error from data\"). */\n"
             "#include \"fp/wind_error.h\"\n\n"
             "const wind_error_model_t wind_error_default = {\n",
          command);
  fprintf(f, "  .s0_mps = %.6g, .a_mps_per_s = %.6g, .b_mps_per_m = %.6g,\n", m->s0_mps,
          m->a_mps_per_s, m->b_mps_per_m);
  fprintf(f, "  .n_nodes = %d,\n  .node_h_m = {", m->n_nodes);
  for (int k = 0; k < m->n_nodes; k++)
    fprintf(f, "%s %.6g", k ? "," : "", m->node_h_m[k]);
  fprintf(f, " },\n  .node_g = {");
  for (int k = 0; k < m->n_nodes; k++)
    fprintf(f, "%s %.6g", k ? "," : "", m->node_g[k]);
  fprintf(f, " },\n  .corr_length_m = %.6g, .nu = %.6g,\n  .node_len_m = {", m->corr_length_m,
          m->nu);
  for (int k = 0; k < m->n_nodes; k++)
    fprintf(f, "%s %.6g", k ? "," : "", m->node_len_m[k]);
  fprintf(f, " },\n  .ml_depth_m = %.6g, .ml_shear_factor = %.6g, .ml_coupling = %.6g, "
             ".ml_common = %.6g,\n  .ml_sigma_factor = %.6g,\n", m->ml_depth_m,
          m->ml_shear_factor, m->ml_coupling, m->ml_common, m->ml_sigma_factor);
  fprintf(f, "  .s0_se_mps = %.3g, .a_se_mps_per_s = %.3g, .b_se_mps_per_m = %.3g,\n",
          m->s0_se_mps, m->a_se_mps_per_s, m->b_se_mps_per_m);
  fprintf(f, "  .corr_length_se_m = %.3g, .nu_se = %.3g, .n_pairs = %d,\n};\n",
          m->corr_length_se_m, m->nu_se, m->n_pairs);
  if (fclose(f) != 0) {
    remove(tmp);
    return fp_fail(err, FP_ERR_IO, "%s: write failed", tmp);
  }
  if (rename(tmp, path) != 0) {
    remove(tmp);
    return fp_fail(err, FP_ERR_IO, "%s: cannot rename into place", path);
  }
  return FP_OK;
}

/* The mean of truth and sounding over [h0, h0 + above_m], midpoint rule
 * over slices of at most 10 m. */
static void layer_mean(const wind_profile_t *p, double h0, double above_m, double v[2])
{
  int n = (int)ceil(above_m / 10.0);
  v[0] = v[1] = 0.0;
  for (int k = 0; k < n; k++) {
    double e, nn;
    wind_at(p, h0 + above_m * ((double)k + 0.5) / n, &e, &nn);
    v[0] += e / n;
    v[1] += nn / n;
  }
}

fp_status_t wf_wind_part(const fp_descent_t *d, size_t i, const wind_profile_t *truth,
                         const wind_profile_t *snd, double above_m, wf_wind_part_t *out,
                         fp_error_t *err)
{
  if (i + 1 >= d->n)
    return fp_fail(err, FP_ERR_RANGE, "%s: fix %zu of %zu: no fall left", d->name, i, d->n);
  if (!(above_m > 0.0 && above_m <= 2000.0))
    return fp_fail(err, FP_ERR_RANGE, "wind part: layer above %g m, expected (0, 2000]",
                   above_m);
  wf_wind_part_t o;
  memset(&o, 0, sizeof o);
  o.h0_m = d->fix[i].height_m;
  double ta[2], sa[2];
  layer_mean(truth, o.h0_m, above_m, ta);
  layer_mean(snd, o.h0_m, above_m, sa);
  for (size_t k = i; k + 1 < d->n; k++) {
    double dt = d->fix[k + 1].t_utc_s - d->fix[k].t_utc_s;
    double h = 0.5 * (d->fix[k].height_m + d->fix[k + 1].height_m), t[2], s[2];
    wind_at(truth, h, &t[0], &t[1]);
    wind_at(snd, h, &s[0], &s[1]);
    for (int c = 0; c < 2; c++) {
      o.err_snd[c] += (t[c] - s[c]) * dt;
      o.dev_truth[c] += (t[c] - ta[c]) * dt;
      o.shear_snd[c] += (s[c] - sa[c]) * dt;
    }
    o.fall_s += dt;
  }
  for (int c = 0; c < 2; c++)
    o.err_above[c] = (ta[c] - sa[c]) * o.fall_s;
  *out = o;
  return FP_OK;
}

double wf_wind_part_median(const wf_wind_part_t *p, size_t n, double x, bool shear,
                           double *work)
{
  if (n == 0)
    return NAN;
  for (size_t k = 0; k < n; k++)
    work[k] = shear ? hypot(p[k].dev_truth[0] - x * p[k].shear_snd[0],
                            p[k].dev_truth[1] - x * p[k].shear_snd[1])
                    : hypot(p[k].err_snd[0] - x * p[k].err_above[0],
                            p[k].err_snd[1] - x * p[k].err_above[1]);
  gsl_sort(work, 1, n);
  return gsl_stats_median_from_sorted_data(work, 1, n);
}

/* ---- the mixed layer ---- */

/* The sounding's wind (east, north) of pair pp at height h (linear between
 * its bins, held beyond them). */
static void pair_sounding_at(const wf_data_t *w, const wf_pair_t *pp, double h, double *e,
                             double *n)
{
  const wf_obs_t *o = &w->obs[pp->first];
  size_t k = 0;
  while (k + 2 < pp->n && o[k + 1].h_m <= h)
    k++;
  if (pp->n == 1 || h <= o[0].h_m) {
    *e = o[0].se_mps, *n = o[0].sn_mps;
    return;
  }
  if (h >= o[pp->n - 1].h_m) {
    *e = o[pp->n - 1].se_mps, *n = o[pp->n - 1].sn_mps;
    return;
  }
  double t = (h - o[k].h_m) / (o[k + 1].h_m - o[k].h_m);
  *e = o[k].se_mps + t * (o[k + 1].se_mps - o[k].se_mps);
  *n = o[k].sn_mps + t * (o[k + 1].sn_mps - o[k].sn_mps);
}

/* The sounding's mean wind of pair pp over the mixed layer [0, depth): the
 * mean of the profile linear between its bins, held beyond them, at
 * WIND_ERROR_ML_MEAN_STEP_M steps (the learner's rule: tracking.c, layer_ref()). */
static void pair_layer_mean(const wf_data_t *w, const wf_pair_t *pp, double depth, double *e,
                            double *n)
{
  int k = (int)ceil(depth / WIND_ERROR_ML_MEAN_STEP_M);
  *e = *n = 0.0;
  for (int i = 0; i < k; i++) {
    double ve, vn;
    pair_sounding_at(w, pp, (i + 0.5) * depth / k, &ve, &vn);
    *e += ve / k;
    *n += vn / k;
  }
}

/* One case of the mixed layer's prediction (wind_fit.h): the target T (the
 * mean error below h0), the prediction's parts linear in c and f - 1:
 * T ~ a_up + c a_ml + (f - 1) cf, per component (east [0], north [1]). */
typedef struct ml_case {
  double t[2], a_up[2], a_x[2], a_r[2], a_1r[2], cf[2];
} ml_case_t;

/* The parts of case (pair pp, bin i) for layer depth D in model m (its own
 * layer ignored): T ~ a_up + a_r + k a_x + w a_1r + (f - 1) cf, a_up the
 * bins above the layer, a_x the layer's bins below a seen error above it
 * (times the coupling k), a_r and a_1r those below a seen error inside it
 * (the Matern's part and one minus it, times the common share w; cf's
 * carry taken at w0).  false when the case has no bin below. */
static bool ml_case(const wf_data_t *w, const wind_error_model_t *m, const wf_pair_t *pp,
                    size_t i, double depth, double w0, ml_case_t *c)
{
  const wf_obs_t *o = &w->obs[pp->first];
  double h0 = o[i].h_m;
  if (i == 0)
    return false;
  /* f = 0: wind_error_ml_mean() gives minus the sounding's wind relative to
   * its layer mean, the part that f - 1 multiplies */
  wind_error_model_t ml = *m;
  ml.ml_depth_m = depth;
  ml.ml_shear_factor = 0.0;
  ml.ml_common = w0;
  ml.ml_coupling = 1.0;
  double ste = 0.0, stn = 0.0;
  if (depth > 0.0)
    pair_layer_mean(w, pp, depth, &ste, &stn);
  /* the error seen, and the layer's part over it */
  double se[2] = { 0, 0 }, sx[2] = { 0, 0 };
  size_t ns = 0;
  for (size_t j = i; j < pp->n && o[j].h_m < h0 + WF_ML_SEEN_M; j++, ns++) {
    se[0] += o[j].de_mps, se[1] += o[j].dn_mps;
    sx[0] -= wind_error_ml_mean(&ml, o[j].h_m, o[j].se_mps, ste);
    sx[1] -= wind_error_ml_mean(&ml, o[j].h_m, o[j].sn_mps, stn);
  }
  for (int q = 0; q < 2; q++)
    se[q] /= (double)ns, sx[q] /= (double)ns;
  double s0 = wind_error_sigma_mps(m, o[i].age_s, o[i].dist_m, h0);
  bool inside = depth > 0.0 && h0 < depth;
  memset(c, 0, sizeof *c);
  for (size_t j = 0; j < i; j++) {
    double sr = wind_error_sigma_mps(m, o[j].age_s, o[j].dist_m, o[j].h_m) / s0;
    bool in = depth > 0.0 && o[j].h_m < depth;
    double rho = wind_error_corr_m32(m, o[j].h_m, h0);
    double beta = sr * wind_error_ml_corr(&ml, o[j].h_m, h0, 0.0); /* at w0, k = 1 */
    /* f - 1 times: the layer's part at h, less what the seen error's
     * residual (seen minus the layer's part there) carries down */
    double x[2] = { -wind_error_ml_mean(&ml, o[j].h_m, o[j].se_mps, ste),
                    -wind_error_ml_mean(&ml, o[j].h_m, o[j].sn_mps, stn) };
    for (int q = 0; q < 2; q++) {
      c->t[q] += q ? o[j].dn_mps : o[j].de_mps;
      if (!in)
        c->a_up[q] += sr * rho * se[q];
      else if (!inside)
        c->a_x[q] += beta * se[q];
      else {
        c->a_r[q] += sr * rho * se[q];
        c->a_1r[q] += sr * (1.0 - rho) * se[q];
      }
      c->cf[q] += x[q] - beta * sx[q];
    }
  }
  double inv = 1.0 / (double)i;
  for (int q = 0; q < 2; q++) {
    c->t[q] *= inv, c->a_up[q] *= inv, c->a_x[q] *= inv;
    c->a_r[q] *= inv, c->a_1r[q] *= inv, c->cf[q] *= inv;
  }
  return true;
}

static bool pair_selected(const wf_pair_t *pp, int flight, bool latest_only)
{
  return select_flight(flight, pp->flight) && (!latest_only || pp->latest);
}

/* The cases of a selection with h0 in [lo, hi) in turn: pair *p, bin *i
 * (from *p = *i = 0; a case has a bin below, so i >= 1); false when none
 * is left. */
static bool next_case(const wf_data_t *w, int flight, bool latest_only, double lo, double hi,
                      size_t *p, size_t *i)
{
  for (; *p < w->n_pairs; (*p)++, *i = 0) {
    const wf_pair_t *pp = &w->pair[*p];
    if (!pair_selected(pp, flight, latest_only))
      continue;
    while (++*i < pp->n) {
      double h0 = w->obs[pp->first + *i].h_m;
      if (h0 >= lo && h0 < hi)
        return true;
    }
  }
  return false;
}

/* Least squares A x = r over the unknowns not fixed (fix[u]: x[u] given);
 * by Gaussian elimination of the free block.  false when singular. */
static bool ls_solve3(double A[3][3], const double r[3], const bool fix[3], double x[3])
{
  int idx[3], nf = 0;
  for (int u = 0; u < 3; u++)
    if (!fix[u])
      idx[nf++] = u;
  double M[3][4];
  for (int a = 0; a < nf; a++) {
    double rr = r[idx[a]];
    for (int u = 0; u < 3; u++)
      if (fix[u])
        rr -= A[idx[a]][u] * x[u];
    for (int b = 0; b < nf; b++)
      M[a][b] = A[idx[a]][idx[b]];
    M[a][nf] = rr;
  }
  for (int a = 0; a < nf; a++) {
    int piv = a;
    for (int b = a + 1; b < nf; b++)
      if (fabs(M[b][a]) > fabs(M[piv][a]))
        piv = b;
    if (!(fabs(M[piv][a]) > 1e-300))
      return false;
    for (int b = 0; b <= nf; b++) {
      double t = M[a][b];
      M[a][b] = M[piv][b];
      M[piv][b] = t;
    }
    for (int b = 0; b < nf; b++) {
      if (b == a)
        continue;
      double f = M[b][a] / M[a][a];
      for (int k = a; k <= nf; k++)
        M[b][k] -= f * M[a][k];
    }
  }
  for (int a = 0; a < nf; a++)
    x[idx[a]] = M[a][nf] / M[a][a];
  return true;
}

/* The least squares over the cases of the selection with h0 in [lo, hi) for
 * depth D (the parts of ml_case()): unknowns b = f - 1 in [-1, 0], the
 * coupling k in [0, sqrt w] and the common share w in [0, 1], linear but
 * for cf's carry, taken at the previous w (a fixed point, 3 rounds).
 * *rss at the fit. */
static void ml_fit_depth(const wf_data_t *w, const wind_error_model_t *m, int flight,
                         bool latest_only, double lo, double hi, double depth, double *fm1,
                         double *kappa, double *common, double *rss, size_t *n)
{
  double x[3] = { 0.0, 0.0, 1.0 };
  *n = 0;
  *rss = 0.0;
  for (int round = 0; round < (depth > 0.0 ? 3 : 1); round++) {
    double A[3][3] = { { 0 } }, r[3] = { 0 }, yy = 0.0;
    size_t nc = 0;
    for (size_t p = 0, i = 0; next_case(w, flight, latest_only, lo, hi, &p, &i);) {
      ml_case_t c;
      if (!ml_case(w, m, &w->pair[p], i, depth, x[2], &c))
        continue;
      for (int q = 0; q < 2; q++) {
        double v[3] = { c.cf[q], c.a_x[q], c.a_1r[q] };
        double y = c.t[q] - c.a_up[q] - c.a_r[q];
        for (int u = 0; u < 3; u++) {
          for (int k = 0; k < 3; k++)
            A[u][k] += v[u] * v[k];
          r[u] += v[u] * y;
        }
        yy += y * y;
      }
      nc++;
    }
    *n = nc;
    bool fix[3] = { false, false, false };
    double xn[3] = { 0.0, 0.0, 1.0 };
    if (depth > 0.0) {
      for (int it = 0; it < 4; it++) {
        if (!ls_solve3(A, r, fix, xn))
          break;
        bool moved = false;
        double lo_b[3] = { -1.0, 0.0, 0.0 }, hi_b[3] = { 0.0, 1.0, 1.0 };
        hi_b[1] = sqrt(fmax(0.0, fmin(1.0, xn[2])));
        for (int u = 0; u < 3; u++)
          if (!fix[u] && (xn[u] < lo_b[u] || xn[u] > hi_b[u])) {
            xn[u] = fmin(hi_b[u], fmax(lo_b[u], xn[u]));
            fix[u] = moved = true;
          }
        if (!moved)
          break;
      }
    }
    memcpy(x, xn, sizeof x);
    double q = yy;
    for (int u = 0; u < 3; u++) {
      q -= 2.0 * x[u] * r[u];
      for (int k = 0; k < 3; k++)
        q += x[u] * A[u][k] * x[k];
    }
    *rss = q;
  }
  *fm1 = x[0];
  *kappa = x[1];
  *common = x[2];
}

void wf_fit_mixed_layer(const wf_data_t *w, const wind_error_model_t *m, int flight,
                        bool latest_only, wf_mixed_layer_t *out)
{
  memset(out, 0, sizeof *out);
  double best = INFINITY;
  for (double d = 0.0; d <= WF_ML_DEPTH_MAX_M + 1e-9; d += WF_ML_DEPTH_STEP_M) {
    double fm1, kappa, common, rss;
    size_t n;
    ml_fit_depth(w, m, flight, latest_only, WF_ML_H0_LO_M, WF_ML_H0_HI_M, d, &fm1, &kappa,
                 &common, &rss, &n);
    if (n == 0)
      return;
    if (d == 0.0)
      out->rms_none_layer = sqrt(rss / (2.0 * (double)n));
    if (rss < best) {
      best = rss;
      out->depth_m = d;
      out->shear_factor = d > 0.0 ? 1.0 + fm1 : 1.0;
      out->coupling = d > 0.0 ? kappa : 1.0;
      out->common = d > 0.0 ? common : 1.0;
      out->rms = sqrt(rss / (2.0 * (double)n));
      out->n_cases = n;
    }
  }
}

void wf_ml_profile(const wf_data_t *w, const wind_error_model_t *m, bool latest_only,
                   double depth, double lo, double hi, wf_mixed_layer_t *out)
{
  memset(out, 0, sizeof *out);
  double fm1, kappa, common, rss;
  size_t n;
  ml_fit_depth(w, m, -1, latest_only, lo, hi, depth, &fm1, &kappa, &common, &rss, &n);
  out->depth_m = depth;
  out->shear_factor = depth > 0.0 ? 1.0 + fm1 : 1.0;
  out->coupling = depth > 0.0 ? kappa : 1.0;
  out->common = depth > 0.0 ? common : 1.0;
  out->n_cases = n;
  out->rms = n ? sqrt(rss / (2.0 * (double)n)) : (double)NAN;
}

void wf_ml_skill(const wf_data_t *w, const wind_error_model_t *m, int flight, bool latest_only,
                 double h0_lo, double h0_hi, double rms[WF_ML_KINDS], size_t *n_cases)
{
  double s2[WF_ML_KINDS] = { 0 };
  size_t nc = 0;
  bool on = m->ml_depth_m > 0.0;
  for (size_t p = 0, i = 0; next_case(w, flight, latest_only, h0_lo, h0_hi, &p, &i);) {
    const wf_pair_t *pp = &w->pair[p];
    ml_case_t c0, c1;
    if (!ml_case(w, m, pp, i, 0.0, 1.0, &c0) ||
        !ml_case(w, m, pp, i, m->ml_depth_m, on ? m->ml_common : 1.0, &c1))
      continue;
    double fm1 = on ? m->ml_shear_factor - 1.0 : 0.0;
    for (int q = 0; q < 2; q++) {
      double e0 = c0.t[q], e1 = c0.t[q] - c0.a_up[q] - c0.a_r[q];
      double e2 = c1.t[q] - c1.a_up[q] - c1.a_r[q] - fm1 * c1.cf[q];
      if (on)
        e2 -= m->ml_coupling * c1.a_x[q] + m->ml_common * c1.a_1r[q];
      s2[0] += e0 * e0;
      s2[1] += e1 * e1;
      s2[2] += e2 * e2;
    }
    nc++;
  }
  for (int k = 0; k < WF_ML_KINDS; k++)
    rms[k] = nc ? sqrt(s2[k] / (2.0 * (double)nc)) : (double)NAN;
  *n_cases = nc;
}

void wf_ml_spread(const wf_data_t *w, const wind_error_model_t *m, int flight, bool latest_only,
                  double h_lo, double h_hi, wf_ml_spread_t *out)
{
  memset(out, 0, sizeof *out);
  double s_raw = 0.0, s_res = 0.0;
  size_t in = 0;
  if (!(m->ml_depth_m > 0.0))
    return;
  for (size_t p = 0; p < w->n_pairs; p++) {
    const wf_pair_t *pp = &w->pair[p];
    if (!pair_selected(pp, flight, latest_only))
      continue;
    double me, mn;
    pair_layer_mean(w, pp, m->ml_depth_m, &me, &mn);
    for (size_t j = 0; j < pp->n; j++) {
      const wf_obs_t *o = &w->obs[pp->first + j];
      if (!(o->h_m >= h_lo && o->h_m < h_hi && o->h_m < m->ml_depth_m))
        continue;
      double sg = wind_error_sigma_mps(m, o->age_s, o->dist_m, o->h_m);
      double q = wind_error_ml_sigma_factor(m, o->h_m);
      double e[2] = { o->de_mps, o->dn_mps };
      double r[2] = { e[0] - wind_error_ml_mean(m, o->h_m, o->se_mps, me),
                      e[1] - wind_error_ml_mean(m, o->h_m, o->sn_mps, mn) };
      for (int c = 0; c < 2; c++) {
        double zr = e[c] / sg, z = r[c] / (q * sg);
        s_raw += zr * zr;
        s_res += z * z;
        in += fabs(z) < 1.645;
      }
      out->n_bins++;
    }
  }
  if (out->n_bins == 0)
    return;
  double nz = 2.0 * (double)out->n_bins;
  out->rms_raw = sqrt(s_raw / nz);
  out->rms = sqrt(s_res / nz);
  out->in90 = (double)in / nz;
}

double wf_fit_ml_sigma_factor(const wf_data_t *w, const wind_error_model_t *m, int flight,
                              bool latest_only)
{
  wind_error_model_t u = *m;
  u.ml_sigma_factor = 0.0;
  wf_ml_spread_t sp;
  wf_ml_spread(w, &u, flight, latest_only, -INFINITY, INFINITY, &sp);
  return sp.n_bins > 0 && sp.rms > 0.0 ? sp.rms : 1.0;
}
