/*
 * fp_wind_fit: fit the sounding's wind-error model (fp/wind_error.h) on a
 * directory of recorded descents, print the fit and its goodness figures
 * (in-sample and leave-one-flight-out), and optionally write the
 * coefficients as the built-in default (docs/model.md, "Wind error from
 * data"); with --hindcast-pairs, the built-in model's k_eff, the error's
 * correlation in height and the wind part of the landing error on the
 * hindcast's own soundings (docs/model.md, "The ceiling").
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdbool.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/descent_file.h"
#include "fp/descent_mission.h"
#include "traj/air.h"
#include "wind_fit.h"

static const char *usage_text =
    "usage: fp_wind_fit DIR [--out FILE] [--bin M] [--hindcast-pairs]\n"
    "  fit the sounding's wind error (sigma by age, distance and height, and its\n"
    "  correlation in height) on the descents DIR/*.csv (descent file format; index.csv\n"
    "  skipped): each descent against every predecessor of the same platform and day\n"
    "  released 2-60 min before it; prints the fit, the standardised errors' spread by\n"
    "  age and distance, their tails (kurtosis, QQ against the normal and the t) and\n"
    "  the Student-t nu of the sampler's deviate and the mixed layer (depth, shear kept,\n"
    "  coupling; in bins of 50 m), each with its leave-one-flight-out check\n"
    "  --out FILE  write the coefficients as C (common/src/wind_error_default.c)\n"
    "  --bin M     height bin of both profiles, m (default 250; 50 with --hindcast-pairs)\n"
    "  --hindcast-pairs  no fit: each descent against the hindcast's sounding alone (the\n"
    "              latest predecessor), binned as the hindcast's (50 m); prints the built-in\n"
    "              model's k_eff, the product correlation of the standardised error at\n"
    "              lags to 1 km below and above 1.5 km, and the wind part of the landing\n"
    "              error at 600, 300, 120, 60 s before the splash with the mean error below\n"
    "              the body predicted as beta times the error over the 150 m above it,\n"
    "              and with the sounding's shear below the body scaled\n";

/* The height factor's nodes: every km to 10 km. */
static const double nodes_h_m[] = { 0, 1000, 2000, 3000, 4000, 5000,
                                    6000, 7000, 8000, 9000, 10000 };
#define N_NODES ((int)(sizeof nodes_h_m / sizeof nodes_h_m[0]))

/* The height bin of the mixed layer's fit, m. */
#define ML_BIN_M 50.0

static int cmp_name(const void *a, const void *b)
{
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static void print_spread(const char *label, const wf_spread_t *s)
{
  printf("  %-22s %6zu %5zu  %6.3f  %6.3f  %6.3f  %6.3f\n", label, s->n_pairs, s->n_obs,
         s->rms_z, s->in90, s->rms_pair_corr, s->rms_pair_full);
}

static void print_model(const wind_error_model_t *m)
{
  printf("  sigma = sqrt(s0^2 + (a age)^2 + (b dist)^2) g(h), per component\n");
  printf("  s0 = %.3f +- %.3f m/s\n", m->s0_mps, m->s0_se_mps);
  printf("  a  = %.3f +- %.3f m/s per hour\n", m->a_mps_per_s * 3600, m->a_se_mps_per_s * 3600);
  printf("  b  = %.4f +- %.4f m/s per km\n", m->b_mps_per_m * 1000, m->b_se_mps_per_m * 1000);
  printf("  g(h):");
  for (int k = 0; k < m->n_nodes; k++)
    printf(" %.0f km %.2f%s", m->node_h_m[k] / 1000, m->node_g[k], k + 1 < m->n_nodes ? "," : "");
  printf("\n  correlation length in height %.0f +- %.0f m\n", m->corr_length_m,
         m->corr_length_se_m);
}

/* The unit-variance t's two-sided p quantile (the normal's for nu >= WF_NU_MAX). */
static double t_unit_q(double p, double nu)
{
  return wind_error_t_quantile(0.5 + 0.5 * p, nu < WF_NU_MAX ? nu : 0.0);
}

static int cmp_abs(const void *a, const void *b)
{
  double x = fabs(*(const double *)a), y = fabs(*(const double *)b);
  return (x > y) - (x < y);
}

/* One held-out flight's row: its values v[0..n) under the t of nu fitted
 * without it: the log-likelihood against the normal per value and the
 * shares inside the two-sided quantiles of ps[0..4), normal | t (added to
 * in_n, in_t when not NULL); returns the summed log-likelihood difference. */
static double held_out_row(const char *name, const double *v, size_t n, double nu,
                           const double ps[4], size_t in_n[4], size_t in_t[4])
{
  double llt = 0.0, lln = 0.0;
  for (size_t i = 0; i < n; i++) {
    llt += wf_t_unit_logpdf(v[i], nu);
    lln += wf_t_unit_logpdf(v[i], INFINITY);
  }
  printf("  %-22s %5zu %6.2f %8.4f ", name, n, nu, n ? (llt - lln) / (double)n : (double)NAN);
  for (int k = 0; k < 4; k++) {
    double qn = t_unit_q(ps[k], INFINITY), qt = t_unit_q(ps[k], nu);
    size_t a = 0, b = 0;
    for (size_t i = 0; i < n; i++)
      a += fabs(v[i]) < qn, b += fabs(v[i]) < qt;
    if (in_n)
      in_n[k] += a, in_t[k] += b;
    printf("  %.3f|%.3f", n ? (double)a / (double)n : (double)NAN,
           n ? (double)b / (double)n : (double)NAN);
  }
  printf("\n");
  return llt - lln;
}

/* The names of wf_tail_layer_top_m's layers. */
static const char *const tail_layer_name[WF_N_TAIL_LAYERS] = { "whole profile", "0-7 km",
                                                               "0-3.5 km", "0-1.5 km" };

/* The tails of the standardised errors: per bin (kurtosis) and per pair's
 * layer mean (what a fall integrates): the fitted Student-t nu, a QQ table
 * against the normal and the t, and leave one flight out. */
static int print_tails(const wf_data_t *w, const wind_error_model_t *m,
                       const wind_error_model_t *lofo, bool latest)
{
  const double *top_m = wf_tail_layer_top_m;
  static const double ps[] = { 0.5, 0.9, 0.97, 0.99 };
  size_t cap = 2 * w->n_pairs + 2;
  double *u = malloc(cap * sizeof *u), *v = malloc(cap * sizeof *v);
  if (!u || !v) {
    free(u);
    free(v);
    fprintf(stderr, "fp_wind_fit: out of memory\n");
    return 1;
  }
  double z2 = 0.0, z4 = 0.0;
  for (size_t i = 0; i < w->n_obs; i++) {
    const wf_obs_t *o = &w->obs[i];
    double s = wind_error_sigma_mps(m, o->age_s, o->dist_m, o->h_m);
    double a = o->de_mps / s, b = o->dn_mps / s;
    z2 += a * a + b * b;
    z4 += a * a * a * a + b * b * b * b;
  }
  double nz = 2.0 * (double)w->n_obs;
  if (!latest)
    printf("\ntails: per bin, z = e / sigma: kurtosis %.2f (normal 3) over %zu bins x 2\n",
           (z4 / nz) / ((z2 / nz) * (z2 / nz)), w->n_obs);
  printf("\n%s", latest ? "the youngest predecessor of each descent only (the hindcast's "
                          "sounding):\n" : "");
  printf("per pair, u = the layer's height-mean error over its sigma (east and north), "
         "Student t of unit variance\nfitted by maximum likelihood (dLL: per value, "
         "against the normal); free: nu and scale fitted jointly:\n");
  printf("  %-14s %5s  %5s %5s  %13s %8s  %6s %5s  %s\n", "layer", "n", "rms", "kurt", "nu",
         "dLL", "nu_fr", "scale", "|u| quantiles p = 0.5/0.9/0.97/0.99: data | normal | t");
  for (int l = 0; l < WF_N_TAIL_LAYERS; l++) {
    size_t n = wf_layer_deviates(w, m, -1, latest, top_m[l], u);
    wf_tail_fit_t tf;
    wf_fit_nu(u, n, &tf);
    /* e and n squared together: a scale shared by both components */
    double se = 0.0, sn = 0.0, sen = 0.0, ee = 0.0, nn2 = 0.0;
    size_t np = n / 2;
    for (size_t i = 0; i < np; i++) {
      double a = u[2 * i] * u[2 * i], b = u[2 * i + 1] * u[2 * i + 1];
      se += a, sn += b, sen += a * b, ee += a * a, nn2 += b * b;
    }
    double dn = (double)(np ? np : 1);
    double cov = sen / dn - se * sn / (dn * dn);
    double r = cov / sqrt((ee / dn - se * se / (dn * dn)) * (nn2 / dn - sn * sn / (dn * dn)));
    memcpy(v, u, n * sizeof *u);
    qsort(v, n, sizeof *v, cmp_abs);
    printf("  %-14s %5zu  %5.3f %5.2f  %6.2f+-%5.2f %8.4f  %6.2f %5.3f ", tail_layer_name[l], n, tf.rms,
           tf.kurtosis, tf.nu, tf.nu_se, (tf.ll_t - tf.ll_normal) / (double)n, tf.nu_free, tf.scale_free);
    for (int k = 0; k < 4; k++)
      printf(" %.2f|%.2f|%.2f", fabs(v[(size_t)(ps[k] * (double)(n - 1))]),
             t_unit_q(ps[k], INFINITY), t_unit_q(ps[k], tf.nu));
    printf("  corr(ue^2, un^2) %.2f\n", r);
  }
  if (lofo) {
    printf("\nleave one flight out, tails (nu fitted on the other flights with their fit; "
           "on the held-out flight:\nshare of |u| inside the two-sided p quantile, normal | "
           "t; dLL per value of the t against the normal):\n");
    for (int l = 0; l < WF_N_TAIL_LAYERS; l++) {
      printf("  layer %s\n  %-22s %5s %6s %8s   p=0.5        0.9          0.97         0.99\n",
             tail_layer_name[l], "held out", "n", "nu", "dLL");
      double sum_nu = 0.0, sum_nu2 = 0.0, dll = 0.0;
      size_t n_all = 0;
      for (int f = 0; f < w->n_flights; f++) {
        size_t n = wf_layer_deviates(w, &lofo[f], -2 - f, latest, top_m[l], u);
        wf_tail_fit_t tf;
        wf_fit_nu(u, n, &tf);
        size_t nh = wf_layer_deviates(w, &lofo[f], f, latest, top_m[l], v);
        dll += held_out_row(w->flight_name[f], v, nh, tf.nu, ps, NULL, NULL);
        sum_nu += tf.nu;
        sum_nu2 += tf.nu * tf.nu;
        n_all += nh;
      }
      double k = (double)w->n_flights, mean = sum_nu / k;
      printf("  nu: jackknife %.2f +- %.2f; held out, all flights: dLL per value %.4f\n", mean,
             sqrt((k - 1.0) / k * fmax(sum_nu2 - k * mean * mean, 0.0)),
             n_all ? dll / (double)n_all : (double)NAN);
    }
  }
  free(u);
  free(v);
  return 0;
}

/* The model's nu (wf_fit_model_nu(): the sampler's spread model, m's mixed
 * layer fitted first) on all flights into m->nu, its jackknife over flights
 * into m->nu_se, and the held-out check: each flight's deviates (youngest
 * predecessors, the layers pooled, under the sampler's spread model of the
 * model fitted without it, its layer too) under the nu fitted without it,
 * this way and the way before (on the deviates under exp(-d / L) about the
 * sounding, wf_fit_model_nu_exp()). */
static void fit_model_nu(const wf_data_t *w, wind_error_model_t *m,
                         const wind_error_model_t *lofo)
{
  static const double ps[] = { 0.5, 0.9, 0.97, 0.99 };
  wf_tail_fit_t tf, te;
  wf_fit_model_nu(w, m, -1, &tf);
  wf_fit_model_nu_exp(w, m, -1, &te);
  m->nu = tf.nu < WF_NU_MAX ? tf.nu : 0.0;
  printf("\nthe model's nu: youngest predecessors, the %d layers pooled, the sampler's spread "
         "(the layer's mean and q,\nwind_error_sampler_corr()): nu = %.2f (+- %.2f as if "
         "independent), %zu values, dLL per value %.4f\n(on the deviates under exp(-d / L) "
         "about the sounding, the fit before: nu = %.2f, dLL per value %.4f)\n",
         WF_N_TAIL_LAYERS, tf.nu, tf.nu_se, tf.n,
         (tf.ll_t - tf.ll_normal) / (double)(tf.n ? tf.n : 1), te.nu,
         (te.ll_t - te.ll_normal) / (double)(te.n ? te.n : 1));
  if (!lofo)
    return;
  printf("held out (nu, sigma and the layer fitted on the other flights; the held-out "
         "flight's sampler deviates\ninside the two-sided p quantile, normal | t; exp nu, "
         "exp dLL: nu fitted the way before, its dLL\non the same deviates):\n");
  printf("  %-22s %5s %6s %8s   p=0.5        0.9          0.97         0.99        %6s %8s\n",
         "held out", "n", "nu", "dLL", "exp nu", "exp dLL");
  size_t cap = 2 * w->n_pairs * WF_N_TAIL_LAYERS + 1, n_all = 0;
  double *v = malloc(cap * sizeof *v), sum = 0.0, sum2 = 0.0, dll = 0.0, dll_e = 0.0;
  size_t in_n[4] = { 0 }, in_t[4] = { 0 };
  for (int f = 0; v && f < w->n_flights; f++) {
    wf_tail_fit_t lf, le;
    wf_fit_model_nu(w, &lofo[f], -2 - f, &lf);
    wf_fit_model_nu_exp(w, &lofo[f], -2 - f, &le);
    size_t nh = 0;
    for (int l = 0; l < WF_N_TAIL_LAYERS; l++)
      nh += wf_layer_deviates_sampler(w, &lofo[f], f, true, wf_tail_layer_top_m[l], v + nh);
    dll += held_out_row(w->flight_name[f], v, nh, lf.nu, ps, in_n, in_t);
    double de = 0.0;
    for (size_t i = 0; i < nh; i++)
      de += wf_t_unit_logpdf(v[i], le.nu) - wf_t_unit_logpdf(v[i], INFINITY);
    printf("  %-22s %73s %6.2f %8.4f\n", "", "", le.nu, nh ? de / (double)nh : (double)NAN);
    dll_e += de;
    sum += lf.nu, sum2 += lf.nu * lf.nu, n_all += nh;
  }
  free(v);
  double k = (double)w->n_flights, mean = sum / k;
  m->nu_se = sqrt((k - 1.0) / k * fmax(sum2 - k * mean * mean, 0.0));
  printf("  %-22s %5zu %6.2f %8.4f ", "all held out", n_all, mean,
         n_all ? dll / (double)n_all : (double)NAN);
  for (int j = 0; j < 4; j++)
    printf("  %.3f|%.3f", n_all ? (double)in_n[j] / (double)n_all : (double)NAN,
           n_all ? (double)in_t[j] / (double)n_all : (double)NAN);
  printf("\n  held out, nu fitted the way before: dLL per value %.4f (this way %.4f)\n",
         n_all ? dll_e / (double)n_all : (double)NAN, n_all ? dll / (double)n_all : (double)NAN);
  printf("  nu = %.2f +- %.2f (jackknife over flights)\n", m->nu, m->nu_se);
}

/* The layer above the body whose mean error the ceiling carries down. */
#define CEILING_ABOVE_M 150.0

/* The ceiling's wind parts of the pairs of w (the hindcast's soundings):
 * per reported time r (1..HC_N_REPORTS-1) into part[r], n[r] of them. */
static int ceiling_parts(const fp_descent_t *d, const wf_data_t *w,
                         wf_wind_part_t *part[HC_N_REPORTS], size_t n[HC_N_REPORTS],
                         size_t *no_deploy)
{
  wind_profile_t *truth = malloc(sizeof *truth), *snd = malloc(sizeof *snd);
  int rc = truth && snd ? 0 : 1;
  if (rc != 0)
    fprintf(stderr, "fp_wind_fit: out of memory\n");
  double window_s = fp_descent_mission_defaults().fit_window_s;
  for (size_t p = 0; rc == 0 && p < w->n_pairs; p++) {
    const fp_descent_t *a = &d[w->pair[p].later], *b = &d[w->pair[p].earlier];
    fp_error_t err;
    fp_descent_state_t dep;
    /* the hindcast evaluates a descent from its deployment fix on */
    if (fp_descent_fit_deployment(a, window_s, &dep, &err) != FP_OK) {
      fprintf(stderr, "fp_wind_fit: %s left out: %s\n", a->name, err.msg);
      ++*no_deploy;
      continue;
    }
    if (fp_descent_sounding(a, w->bin_m, truth, NULL, &err) != FP_OK ||
        fp_descent_sounding(b, w->bin_m, snd, NULL, &err) != FP_OK) {
      fprintf(stderr, "fp_wind_fit: %s\n", err.msg); /* wf_pairs() binned them */
      rc = 1;
      break;
    }
    double ts = a->fix[a->n - 1].t_utc_s;
    for (int r = 1; r < HC_N_REPORTS; r++) {
      double t = ts - hc_report_ttg_s[r];
      if (!(t > dep.t_utc_s))
        continue; /* as the hindcast: no report before the deployment */
      size_t i = fp_descent_index_at(a, t);
      if (wf_wind_part(a, i, truth, snd, CEILING_ABOVE_M, &part[r][n[r]], &err) == FP_OK)
        n[r]++;
    }
  }
  free(truth);
  free(snd);
  return rc;
}

/* The x of the grid 0, step, ..., hi whose median wind part is least. */
static double best_x(const wf_wind_part_t *p, size_t n, double hi, bool shear, double *work,
                     double *med)
{
  double bx = 0.0;
  *med = INFINITY;
  for (int k = 0; k * 0.01 <= hi + 1e-9; k++) {
    double v = wf_wind_part_median(p, n, k * 0.01, shear, work);
    if (v < *med) {
      *med = v;
      bx = k * 0.01;
    }
  }
  return bx;
}

/* --hindcast-pairs: the built-in model against each descent and the
 * hindcast's sounding of it (no fit). */
static int report_hindcast_pairs(const char *dir, const fp_descent_t *d, size_t nd,
                                 double bin_m)
{
  wf_data_t w;
  fp_error_t err;
  if (wf_pairs(d, nd, bin_m, true, &w, &err) != FP_OK) {
    fprintf(stderr, "fp_wind_fit: %s\n", err.msg);
    return 1;
  }
  const wind_error_model_t *m = &wind_error_default;
  printf("fp_wind_fit %s --hindcast-pairs: %zu descents, %zu with the hindcast's sounding "
         "(the latest of the same platform and day released %g-%g min before), %zu height "
         "bins of %g m; the built-in model (common/src/wind_error_default.c)\n", dir, nd,
         w.n_pairs, WF_AGE_MIN_S / 60.0, WF_AGE_MAX_S / 60.0, w.n_obs, bin_m);

  printf("\nk_eff of the sampler's one deviate for the layer from the surface "
         "(traj_wind_error_k_eff(); the same\nfor any age and distance, whose factor "
         "cancels):\n");
  static const double top_m[] = { 10000.0, 7000.0, 3000.0, 1500.0 };
  for (size_t k = 0; k < sizeof top_m / sizeof top_m[0]; k++)
    printf("  k_eff 0-%g km %.3f\n", top_m[k] / 1000.0,
           traj_wind_error_k_eff(m, 1800.0, 100e3, 0.0, top_m[k]));

  /* lags to 1 km, below and above 1.5 km (the pair of bins' midpoint) */
  static const double band[2][2] = { { 0.0, 1500.0 }, { 1500.0, 9000.0 } };
  int nlag = (int)floor(1000.0 / bin_m + 1e-9);
  if (nlag > WF_MAX_LAG)
    nlag = WF_MAX_LAG;
  double r[2][WF_MAX_LAG + 1][3], cnt[2][WF_MAX_LAG + 1];
  memset(cnt, 0, sizeof cnt);
  for (int b = 0; b < 2; b++)
    wf_lag_corr(&w, m, -1, true, band[b][0], band[b][1], nlag, r[b], cnt[b]);
  printf("\nproduct correlation of z = (track - sounding) / sigma at a lag, the pair of "
         "bins' midpoint\n0-1.5 km and 1.5-9 km (east, north, both; n products per "
         "component):\n");
  printf("  %6s   %6s %6s %6s %6s   %6s %6s %6s %6s\n", "lag m", "east", "north", "both",
         "n", "east", "north", "both", "n");
  for (int k = 1; k <= nlag; k++)
    printf("  lag %4.0f   %6.3f %6.3f %6.3f %6.0f   %6.3f %6.3f %6.3f %6.0f\n", k * bin_m,
           r[0][k][0], r[0][k][1], r[0][k][2], cnt[0][k], r[1][k][0], r[1][k][1], r[1][k][2],
           cnt[1][k]);

  wf_wind_part_t *part[HC_N_REPORTS] = { 0 };
  size_t n[HC_N_REPORTS] = { 0 }, no_deploy = 0;
  double *work = malloc((w.n_pairs ? w.n_pairs : 1) * sizeof *work);
  int rc = work ? 0 : 1;
  for (int k = 1; rc == 0 && k < HC_N_REPORTS; k++)
    if (!(part[k] = malloc((w.n_pairs ? w.n_pairs : 1) * sizeof *part[k])))
      rc = 1;
  if (rc != 0)
    fprintf(stderr, "fp_wind_fit: out of memory\n");
  else
    rc = ceiling_parts(d, &w, part, n, &no_deploy);
  if (rc == 0) {
    printf("\nthe wind part of the landing error (m; median over descents): each step of the "
           "fall below the\nbody at its true duration; the mean error below predicted as "
           "beta times the error over the\n%g m above the body (beta 0: the sounding, as "
           "SondeHub), or the wind there carried down\nwith the sounding's shear scaled by "
           "x (x 1: beta 1); best: of a 0.01 grid, on these descents\n",
           CEILING_ABOVE_M);
    if (no_deploy)
      printf("(%zu descents without a deployment fit left out, as the hindcast)\n", no_deploy);
    printf("  %7s %5s %8s %8s %15s   %7s %7s %7s %7s %15s\n", "before", "n", "beta 0",
           "beta 1", "best beta", "x 1", "x 0.5", "x 0.25", "x 0", "best x");
    for (int k = 1; k < HC_N_REPORTS; k++) {
      const wf_wind_part_t *p = part[k];
      double mb, mx, bb = best_x(p, n[k], 2.0, false, work, &mb);
      double bx = best_x(p, n[k], 1.5, true, work, &mx);
      printf("  %5.0f s %5zu %8.1f %8.1f %6.2f (%6.1f)   %7.1f %7.1f %7.1f %7.1f %6.2f (%6.1f)\n",
             hc_report_ttg_s[k], n[k], wf_wind_part_median(p, n[k], 0.0, false, work),
             wf_wind_part_median(p, n[k], 1.0, false, work), bb, mb,
             wf_wind_part_median(p, n[k], 1.0, true, work),
             wf_wind_part_median(p, n[k], 0.5, true, work),
             wf_wind_part_median(p, n[k], 0.25, true, work),
             wf_wind_part_median(p, n[k], 0.0, true, work), bx, mx);
    }
  }
  for (int k = 0; k < HC_N_REPORTS; k++)
    free(part[k]);
  free(work);
  wf_data_free(&w);
  return rc;
}

/* The descent-rate factor's trend (wf_rate_fit()): the prior that
 * mission-from-descent writes (uncertainty.rate_trend, rate_trend_3sigma). */
static void print_rate_trend(const wf_rate_fit_t *r)
{
  printf("\nthe descent-rate factor's trend: b = d ln k / d ln rho per descent (ln k = -2 ln v "
         "- ln rho + const,\nrho ~ p / T from the sonde's own p and T, %g s windows from %g s "
         "after the deployment):\n", WF_RATE_WINDOW_S, WF_RATE_SETTLE_S);
  printf("  %zu descents: mean %.4f, sd %.4f; left out one flight at a time, rms of b about "
         "the others' mean %.4f%s\n", r->n_descents, r->slope_mean, r->slope_sd, r->heldout_rms,
         r->n_flights < 2 ? " (one flight: none to leave out, about its own)" : "");
  printf("  %-22s %5s %8s %10s %10s\n", "flight", "n", "mean b", "others' b", "rms about");
  for (int k = 0; k < r->n_flights; k++)
    printf("  %-22s %5zu %8.4f %10.4f %10.4f\n", r->flight_name[k], r->flight_n[k],
           r->flight_mean[k], r->flight_heldout_mean[k], r->flight_heldout_rms[k]);
  printf("  the mean profile: per 1 km of height, ln k and ln rho over their own values below "
         "500 m\n  (descents' means; a trend b: d ln k = b d ln rho):\n");
  printf("  %-9s %5s %9s %9s %9s %10s\n", "km", "n", "d ln k", "sd", "d ln rho", "b d ln rho");
  for (int q = 0; q < WF_RATE_BINS; q++)
    if (r->bin_n[q] > 0)
      printf("  %2d-%-6d %5zu %9.4f %9.4f %9.4f %10.4f\n", q, q + 1, r->bin_n[q],
             r->bin_dy[q], r->bin_sd[q], r->bin_dx[q], r->slope_mean * r->bin_dx[q]);
  printf("  prior (uncertainty.rate_trend, rate_trend_3sigma): %.3f, %.3f\n", r->slope_mean,
         3.0 * r->heldout_rms);
}

/* The height-mean spread of the layers a fall integrates, youngest pairs:
 * rms of u (the height-mean error over its model sigma) under exp(-d / L)
 * about the sounding (wf_layer_deviates(), the sampler before) and under
 * the learner's prior with the layer (wf_layer_deviates_ml(), the
 * sampler's too when the model has a layer); on all
 * flights with m and held out with ho (the layer fitted without the
 * flight). */
static void print_height_mean_spread(const wf_data_t *w, const wind_error_model_t *m,
                                     const wind_error_model_t *ho)
{
  printf("\n  the height-mean error's spread, youngest pairs: rms of u = the mean over the "
         "layer over its sigma,\n  exp: exp(-d / L) about the sounding (the sampler before); "
         "layer: the learner's and the sampler's prior\n  (the layer's mean, its sigma factor, "
         "wind_error_ml_corr()); "
         "held out: the model fitted without the flight:\n  %-22s", "");
  const double *top_m = wf_tail_layer_top_m;
  for (int l = 0; l < WF_N_TAIL_LAYERS; l++)
    printf("  %-15s", tail_layer_name[l]);
  printf("\n  %-22s", "");
  for (int l = 0; l < WF_N_TAIL_LAYERS; l++)
    printf("  %7s %7s", "exp", "layer");
  printf("\n");
  double *u = malloc(2 * w->n_pairs * sizeof *u);
  if (!u)
    return;
  double tot[WF_N_TAIL_LAYERS][2] = { { 0 } };
  size_t ntot[WF_N_TAIL_LAYERS][2] = { { 0 } };
  for (int f = -1; f < w->n_flights && ho; f++) {
    const wind_error_model_t *mf = f < 0 ? m : &ho[f];
    printf("  %-22s", f < 0 ? "all flights (in sample)" : w->flight_name[f]);
    for (int l = 0; l < WF_N_TAIL_LAYERS; l++)
      for (int k = 0; k < 2; k++) {
        size_t n = k ? wf_layer_deviates_ml(w, mf, f, true, top_m[l], u)
                     : wf_layer_deviates(w, mf, f, true, top_m[l], u);
        double s2 = 0.0;
        for (size_t i = 0; i < n; i++)
          s2 += u[i] * u[i];
        printf(" %7.3f", n ? sqrt(s2 / (double)n) : (double)NAN);
        if (f >= 0)
          tot[l][k] += s2, ntot[l][k] += n;
      }
    printf("\n");
  }
  if (ho) {
    printf("  %-22s", "all held out");
    for (int l = 0; l < WF_N_TAIL_LAYERS; l++)
      for (int k = 0; k < 2; k++)
        printf(" %7.3f", ntot[l][k] ? sqrt(tot[l][k] / (double)ntot[l][k]) : (double)NAN);
    printf("\n");
  }
  free(u);
}

/* The mixed layer (wind_fit.h): fitted on each descent's youngest
 * predecessor (the sounding a range uses), on all flights into m and
 * without each flight (lofo, when given) for the held-out skill. */
static void fit_mixed_layer(const wf_data_t *w, wind_error_model_t *m,
                            wind_error_model_t *lofo)
{
  printf("\nthe mixed layer (bins of %g m; D its depth, f the sounding's shear kept in it, "
         "k the coupling\nto the error above, w the share of its error common to the layer; "
         "rms per component\nof the mean error below h0 for h0 in %.1f-%.1f km, "
         "m/s, with the layer and without):\n", w->bin_m, WF_ML_H0_LO_M / 1000,
         WF_ML_H0_HI_M / 1000);
  printf("  %-22s %-9s %6s %6s %5s %5s %5s %7s %7s\n", "fitted on", "pairs", "cases", "D m",
         "f", "k", "w", "rms", "no layer");
  static const char *sel_name[2] = { "all", "youngest" };
  wf_mixed_layer_t fit[2];
  for (int y = 0; y < 2; y++) {
    wf_fit_mixed_layer(w, m, -1, y == 1, &fit[y]);
    printf("  %-22s %-9s %6zu %6.0f %5.2f %5.2f %5.2f %7.3f %7.3f\n", "all flights",
           sel_name[y], fit[y].n_cases, fit[y].depth_m, fit[y].shear_factor, fit[y].coupling,
           fit[y].common, fit[y].rms, fit[y].rms_none_layer);
  }
  m->ml_depth_m = fit[1].depth_m;
  m->ml_shear_factor = fit[1].shear_factor;
  m->ml_coupling = fit[1].coupling;
  m->ml_common = fit[1].common;
  /* the spread about the layer's prior mean (wind_fit.h, wf_ml_spread()) */
  m->ml_sigma_factor = wf_fit_ml_sigma_factor(w, m, -1, true);
  printf("\n  the spread in the layer (D = %.0f m, f = %.2f): rms of e / sigma about the "
         "sounding (raw)\n  and of r / sigma about the layer's prior mean (resid), all "
         "flights' pairs by height:\n  %-9s %-11s %6s %7s %7s\n", m->ml_depth_m,
         m->ml_shear_factor, "pairs", "h (m)", "bins", "raw", "resid");
  static const double sb[] = { 0, 300, 600, INFINITY };
  for (int y = 0; y < 2; y++)
    for (int b = 0; b < 4; b++) {
      wind_error_model_t u = *m;
      u.ml_sigma_factor = 0.0;
      wf_ml_spread_t sp;
      double lo = b < 3 ? sb[b] : 0.0, hi = b < 3 ? sb[b + 1] : (double)INFINITY;
      wf_ml_spread(w, &u, -1, y == 1, lo, hi, &sp);
      char lab[32];
      if (b < 3)
        snprintf(lab, sizeof lab, "%.0f-%.0f", lo, fmin(hi, m->ml_depth_m));
      else
        snprintf(lab, sizeof lab, "all");
      printf("  %-9s %-11s %6zu %7.3f %7.3f\n", sel_name[y], lab, sp.n_bins, sp.rms_raw,
             sp.rms);
    }
  printf("  the layer's sigma factor q = %.3f (the resid rms, youngest pairs; "
         "ml_sigma_factor)\n", m->ml_sigma_factor);
  /* the criterion's profile in depth, by the height of the error seen */
  static const double pd[] = { 0, 200, 300, 400, 500, 650, 800, 1000 };
  static const double pb[] = { 100, 400, 700, 1000, 1500 };
  printf("\n  the fit at a given depth, all flights' youngest pairs, by h0 (rms, m/s; f, k, w):"
         "\n  %6s", "D m");
  for (int b = 0; b < 4; b++)
    printf("   %3.1f-%3.1f km            ", pb[b] / 1000, pb[b + 1] / 1000);
  printf("\n");
  for (size_t k = 0; k < sizeof pd / sizeof pd[0]; k++) {
    printf("  %6.0f", pd[k]);
    for (int b = 0; b < 4; b++) {
      wf_mixed_layer_t pr;
      wf_ml_profile(w, m, true, pd[k], pb[b], pb[b + 1], &pr);
      printf("   %5.3f %4.2f %4.2f %4.2f", pr.rms, pr.shear_factor, pr.coupling, pr.common);
    }
    printf("\n");
  }
  if (!lofo)
    return;
  static const double hb[] = { 100, 700, 1500, 4000 };
  static wind_error_model_t ho_m[WF_MAX_FLIGHTS];
  for (int y = 0; y < 2; y++) {
    printf("\n  held out one flight at a time, the layer fitted on the others' %s pairs, "
           "skill on the held-out's\n  youngest pairs (none: the sounding alone; m32(h): the "
           "learning without a layer):\n", sel_name[y]);
    printf("  %-22s %6s %5s %5s %5s  %-9s %6s %7s %7s %7s\n", "held out", "D m", "f", "k", "w",
           "h0 (km)", "cases", "none", "m32(h)", "layer");
    double tot[3][WF_ML_KINDS] = { { 0 } };
    size_t ntot[3] = { 0 };
    wf_ml_spread_t ho_sp[WF_MAX_FLIGHTS][2];
    double ho_q[WF_MAX_FLIGHTS];
    for (int f = 0; f < w->n_flights; f++) {
      wf_mixed_layer_t ho;
      wind_error_model_t mf = lofo[f];
      wf_fit_mixed_layer(w, &mf, -2 - f, y == 1, &ho);
      mf.ml_depth_m = ho.depth_m;
      mf.ml_shear_factor = ho.shear_factor;
      mf.ml_coupling = ho.coupling;
      mf.ml_common = ho.common;
      /* the spread in the layer, the factor fitted on the others' youngest
       * pairs: on the held-out's youngest without it and with it */
      mf.ml_sigma_factor = 0.0;
      wf_ml_spread(w, &mf, f, true, -INFINITY, INFINITY, &ho_sp[f][0]);
      ho_q[f] = mf.ml_sigma_factor = wf_fit_ml_sigma_factor(w, &mf, -2 - f, true);
      wf_ml_spread(w, &mf, f, true, -INFINITY, INFINITY, &ho_sp[f][1]);
      if (y == 1)
        ho_m[f] = mf;
      for (int b = 0; b < 3; b++) {
        double rms[WF_ML_KINDS];
        size_t nc;
        wf_ml_skill(w, &mf, f, true, hb[b], hb[b + 1], rms, &nc);
        printf("  %-22s %6.0f %5.2f %5.2f %5.2f  %3.1f-%3.1f  %6zu %7.3f %7.3f %7.3f\n",
               b ? "" : w->flight_name[f], ho.depth_m, ho.shear_factor, ho.coupling, ho.common,
               hb[b] / 1000,
               hb[b + 1] / 1000, nc, rms[0], rms[1], rms[2]);
        for (int k = 0; k < WF_ML_KINDS && nc > 0; k++)
          tot[b][k] += rms[k] * rms[k] * (double)nc;
        ntot[b] += nc;
      }
    }
    for (int b = 0; b < 3; b++)
      printf("  %-22s %6s %5s %5s %5s  %3.1f-%3.1f  %6zu %7.3f %7.3f %7.3f\n", b ? "" : "all", "",
             "", "", "",
             hb[b] / 1000, hb[b + 1] / 1000, ntot[b], sqrt(tot[b][0] / (double)ntot[b]),
             sqrt(tot[b][1] / (double)ntot[b]), sqrt(tot[b][2] / (double)ntot[b]));
    printf("\n  the spread in the held-out's layer, its youngest pairs (z = e / sigma about "
           "the sounding: raw;\n  r / sigma about the layer's prior mean: resid; r / (q sigma), "
           "q fitted on the others' youngest):\n  %-22s %6s %6s %7s %7s %7s %7s %7s\n",
           "held out", "q", "bins", "raw", "resid", "in90", "q", "in90");
    double t2[3] = { 0 }, ti[2] = { 0 };
    size_t tn = 0;
    for (int f = 0; f < w->n_flights; f++) {
      const wf_ml_spread_t *a = &ho_sp[f][0], *b = &ho_sp[f][1];
      printf("  %-22s %6.3f %6zu %7.3f %7.3f %7.3f %7.3f %7.3f\n", w->flight_name[f], ho_q[f],
             a->n_bins, a->rms_raw, a->rms, a->in90, b->rms, b->in90);
      double nb = (double)a->n_bins;
      t2[0] += a->rms_raw * a->rms_raw * nb, t2[1] += a->rms * a->rms * nb;
      t2[2] += b->rms * b->rms * nb;
      ti[0] += a->in90 * nb, ti[1] += b->in90 * nb;
      tn += a->n_bins;
    }
    if (tn > 0)
      printf("  %-22s %6s %6zu %7.3f %7.3f %7.3f %7.3f %7.3f\n", "all held out", "", tn,
             sqrt(t2[0] / (double)tn), sqrt(t2[1] / (double)tn), ti[0] / (double)tn,
             sqrt(t2[2] / (double)tn), ti[1] / (double)tn);
  }
  print_height_mean_spread(w, m, ho_m);
  /* each flight's model with the layer fitted without it (its youngest
   * pairs), for nu's held-out check */
  for (int f = 0; f < w->n_flights; f++)
    lofo[f] = ho_m[f];
  printf("\n  the model's layer: D = %.0f m, f = %.2f, k = %.2f, w = %.2f, q = %.3f (fitted "
         "on all flights' youngest pairs)\n", m->ml_depth_m, m->ml_shear_factor,
         m->ml_coupling, m->ml_common, m->ml_sigma_factor);
}

int main(int argc, char **argv)
{
  const char *dir = NULL, *out = NULL;
  double bin_m = NAN;
  bool hindcast_pairs = false;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--help") == 0) {
      fputs(usage_text, stdout);
      return 0;
    } else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out = argv[++i];
    } else if (strcmp(argv[i], "--bin") == 0 && i + 1 < argc) {
      char *end;
      bin_m = strtod(argv[++i], &end);
      if (*end != '\0' || !(bin_m >= 10.0 && bin_m <= 2000.0)) {
        fprintf(stderr, "fp_wind_fit: --bin must be a number in [10, 2000] m, not '%s'\n",
                argv[i]);
        return 2;
      }
    } else if (strcmp(argv[i], "--hindcast-pairs") == 0) {
      hindcast_pairs = true;
    } else if (argv[i][0] == '-') {
      fprintf(stderr, "fp_wind_fit: unknown option '%s'\n%s", argv[i], usage_text);
      return 2;
    } else if (!dir) {
      dir = argv[i];
    } else {
      fprintf(stderr, "fp_wind_fit: one directory only ('%s')\n", argv[i]);
      return 2;
    }
  }
  if (!dir) {
    fputs(usage_text, stderr);
    return 2;
  }
  if (hindcast_pairs && out) {
    fprintf(stderr, "fp_wind_fit: --out writes a fit; --hindcast-pairs fits nothing\n");
    return 2;
  }
  if (isnan(bin_m))
    bin_m = hindcast_pairs ? fp_descent_mission_defaults().bin_m : 250.0;
  DIR *dp = opendir(dir);
  if (!dp) {
    fprintf(stderr, "fp_wind_fit: %s: cannot open the directory\n", dir);
    return 1;
  }
  size_t nn = 0, cap = 64;
  char **names = malloc(cap * sizeof *names);
  struct dirent *de;
  while (names && (de = readdir(dp))) {
    size_t l = strlen(de->d_name);
    if (l < 5 || strcmp(de->d_name + l - 4, ".csv") != 0 || strcmp(de->d_name, "index.csv") == 0)
      continue;
    if (nn == cap) {
      char **q = realloc(names, 2 * cap * sizeof *q);
      if (!q)
        break;
      names = q;
      cap *= 2;
    }
    names[nn++] = strdup(de->d_name);
  }
  closedir(dp);
  if (!names) {
    fprintf(stderr, "fp_wind_fit: out of memory\n");
    return 1;
  }
  qsort(names, nn, sizeof *names, cmp_name);
  fp_descent_t *d = calloc(nn ? nn : 1, sizeof *d);
  int rc = 0;
  size_t nd = 0;
  for (size_t i = 0; d && i < nn; i++) {
    char path[4096];
    fp_error_t err;
    snprintf(path, sizeof path, "%s/%s", dir, names[i]);
    if (fp_descent_load(path, &d[nd], &err) != FP_OK) {
      fprintf(stderr, "fp_wind_fit: %s\n", err.msg);
      rc = 1;
      break;
    }
    nd++;
  }
  for (size_t i = 0; i < nn; i++)
    free(names[i]);
  free(names);
  if (rc == 0 && !d) {
    fprintf(stderr, "fp_wind_fit: out of memory\n");
    rc = 1;
  }
  if (rc == 0 && hindcast_pairs) {
    rc = report_hindcast_pairs(dir, d, nd, bin_m);
    for (size_t i = 0; i < nd; i++)
      fp_descent_free(&d[i]);
    free(d);
    return rc;
  }
  wf_data_t w, wml;
  fp_error_t err;
  if (rc == 0 && wf_pairs(d, nd, bin_m, false, &w, &err) != FP_OK) {
    fprintf(stderr, "fp_wind_fit: %s\n", err.msg);
    rc = 1;
  }
  /* the mixed layer's pairs: finer bins (its depth is a few hundred m) */
  if (rc == 0 && wf_pairs(d, nd, ML_BIN_M, false, &wml, &err) != FP_OK) {
    fprintf(stderr, "fp_wind_fit: %s\n", err.msg);
    wf_data_free(&w);
    rc = 1;
  }
  static wf_rate_fit_t rf;
  if (rc == 0)
    wf_rate_fit(d, nd, &rf);
  for (size_t i = 0; i < nd; i++)
    fp_descent_free(&d[i]);
  free(d);
  if (rc != 0)
    return rc;

  printf("fp_wind_fit %s: %zu descents, %d flights, %zu pairs, %zu height bins of %g m\n",
         dir, nd, w.n_flights, w.n_pairs, w.n_obs, bin_m);
  wind_error_model_t m, lofo[WF_MAX_FLIGHTS];
  if (wf_fit(&w, -1, nodes_h_m, N_NODES, &m, &err) != FP_OK) {
    fprintf(stderr, "fp_wind_fit: %s\n", err.msg);
    wf_data_free(&w);
    return 1;
  }
  /* Leave one flight out: refit without it, and the jackknife of the
   * correlation length. */
  double lsum = 0.0, l2 = 0.0;
  int nl = 0;
  for (int f = 0; f < w.n_flights && w.n_flights > 1; f++) {
    if (wf_fit(&w, f, nodes_h_m, N_NODES, &lofo[f], &err) != FP_OK) {
      fprintf(stderr, "fp_wind_fit: without %s: %s\n", w.flight_name[f], err.msg);
      wf_data_free(&w);
      return 1;
    }
    lsum += lofo[f].corr_length_m;
    l2 += lofo[f].corr_length_m * lofo[f].corr_length_m;
    nl++;
  }
  if (nl > 1) {
    double mean = lsum / nl;
    m.corr_length_se_m = sqrt((double)(nl - 1) / nl * fmax(l2 - nl * mean * mean, 0.0));
  }
  printf("fit on all flights (maximum likelihood; standard errors: sandwich with pairs as "
         "clusters, correlation length: jackknife over flights):\n");
  print_model(&m);
  printf("\nstandardised errors z = e / sigma (1 and 0.90 if honest); pair means: the "
         "height-mean error over its sigma\nwith the correlation in height (corr) and fully "
         "correlated (full):\n");
  printf("  %-22s %6s %5s  %6s  %6s  %6s  %6s\n", "selection", "pairs", "bins", "rms z",
         "|z|<1.645", "corr", "full");
  wf_spread_t s;
  wf_spread(&w, &m, -1, NAN, NAN, NAN, NAN, &s);
  print_spread("all", &s);
  static const double age_b[] = { 120, 600, 1200, 2400, 3601 };
  for (int k = 0; k < 4; k++) {
    char lab[64];
    snprintf(lab, sizeof lab, "age %2.0f-%2.0f min", age_b[k] / 60, floor(age_b[k + 1] / 60));
    wf_spread(&w, &m, -1, age_b[k], age_b[k + 1], 0.0, INFINITY, &s);
    print_spread(lab, &s);
  }
  static const double dist_b[] = { 0, 25e3, 50e3, 100e3, 1e9 };
  for (int k = 0; k < 4; k++) {
    char lab[64];
    if (k < 3)
      snprintf(lab, sizeof lab, "dist %3.0f-%3.0f km", dist_b[k] / 1e3, dist_b[k + 1] / 1e3);
    else
      snprintf(lab, sizeof lab, "dist >= %3.0f km", dist_b[k] / 1e3);
    wf_spread(&w, &m, -1, 0.0, INFINITY, dist_b[k], dist_b[k + 1], &s);
    print_spread(lab, &s);
  }
  if (nl > 1) {
    printf("\nleave one flight out (fitted on the others, figures on the held-out flight):\n");
    printf("  %-22s %6s %5s  %6s  %6s  %6s  %6s   s0    a/h   b/km   L\n", "held out", "pairs",
           "bins", "rms z", "|z|<1.645", "corr", "full");
    for (int f = 0; f < w.n_flights; f++) {
      wf_spread(&w, &lofo[f], f, NAN, NAN, NAN, NAN, &s);
      printf("  %-22s %6zu %5zu  %6.3f  %6.3f  %6.3f  %6.3f  %5.2f %5.2f %6.4f %5.0f\n",
             w.flight_name[f], s.n_pairs, s.n_obs, s.rms_z, s.in90, s.rms_pair_corr,
             s.rms_pair_full, lofo[f].s0_mps, lofo[f].a_mps_per_s * 3600,
             lofo[f].b_mps_per_m * 1000, lofo[f].corr_length_m);
    }
  }
  /* what the learning carries below the body: the conditional mean's
   * skill, each flight with the model fitted without it */
  printf("\nthe mean error below a height predicted from the error there (rms per component, "
         "m/s;\nnone: the sounding alone; exp and m32: over corr_length_m; m32(h): the fitted "
         "length per height;\nleave one flight out when several):\n");
  printf("  Matern 3/2 length by node:");
  for (int k = 0; k < m.n_nodes; k++)
    printf(" %.0f", m.node_len_m[k]);
  printf(" m\n  %-22s %-11s %6s %7s %7s %7s %7s\n", "flight", "h0 (km)", "cases", "none",
         "exp", "m32", "m32(h)");
  static const double h0_b[] = { 500, 1500, 4000, 8000 };
  for (int b = 0; b < 3; b++) {
    double tot[WF_COND_KINDS] = { 0 };
    size_t ntot = 0;
    for (int f = 0; f < w.n_flights; f++) {
      double rms[WF_COND_KINDS];
      size_t nc;
      wf_cond_skill(&w, nl > 1 ? &lofo[f] : &m, f, h0_b[b], h0_b[b + 1], rms, &nc);
      printf("  %-22s %4.1f-%4.1f  %6zu %7.3f %7.3f %7.3f %7.3f\n", w.flight_name[f],
             h0_b[b] / 1000, h0_b[b + 1] / 1000, nc, rms[0], rms[1], rms[2], rms[3]);
      for (int k = 0; k < WF_COND_KINDS && nc > 0; k++)
        tot[k] += rms[k] * rms[k] * (double)nc;
      ntot += nc;
    }
    printf("  %-22s %4.1f-%4.1f  %6zu %7.3f %7.3f %7.3f %7.3f\n", "all", h0_b[b] / 1000,
           h0_b[b + 1] / 1000, ntot, sqrt(tot[0] / (double)ntot), sqrt(tot[1] / (double)ntot),
           sqrt(tot[2] / (double)ntot), sqrt(tot[3] / (double)ntot));
  }
  if (print_tails(&w, &m, nl > 1 ? lofo : NULL, false) != 0 ||
      print_tails(&w, &m, nl > 1 ? lofo : NULL, true) != 0) {
    wf_data_free(&w);
    return 1;
  }
  print_rate_trend(&rf);
  /* the mixed layer first: nu is fitted under the sampler's spread, the
   * layer's (its fit does not depend on nu) */
  fit_mixed_layer(&wml, &m, nl > 1 ? lofo : NULL);
  wf_data_free(&wml);
  fit_model_nu(&w, &m, nl > 1 ? lofo : NULL);
  if (out) {
    char cmd[4400];
    snprintf(cmd, sizeof cmd, "fp_wind_fit DIR --out %s --bin %g  (DIR: the shared "
             "EUREC4A descents, %zu pairs)", out, bin_m, w.n_pairs);
    if (wf_write_c(&m, out, cmd, &err) != FP_OK) {
      fprintf(stderr, "fp_wind_fit: %s\n", err.msg);
      wf_data_free(&w);
      return 1;
    }
    printf("\nwrote %s\n", out);
  }
  wf_data_free(&w);
  return 0;
}
