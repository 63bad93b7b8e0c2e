/*
 * fp_wind_fit: fit the sounding's wind-error model (fp/wind_error.h) on a
 * directory of recorded descents, print the fit and its goodness figures
 * (in-sample and leave-one-flight-out), and optionally write the
 * coefficients as the built-in default (docs/model.md, "Wind error from
 * data").
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/descent_file.h"
#include "wind_fit.h"

static const char *usage_text =
    "usage: fp_wind_fit DIR [--out FILE] [--bin M]\n"
    "  fit the sounding's wind error (sigma by age, distance and height, and its\n"
    "  correlation in height) on the descents DIR/*.csv (descent file format; index.csv\n"
    "  skipped): each descent against every predecessor of the same platform and day\n"
    "  released 2-60 min before it; prints the fit, the standardised errors' spread by\n"
    "  age and distance, and the leave-one-flight-out check\n"
    "  --out FILE  write the coefficients as C (common/src/wind_error_default.c)\n"
    "  --bin M     height bin of both profiles, m (default 250)\n";

/* The height factor's nodes: every km to 10 km. */
static const double nodes_h_m[] = { 0, 1000, 2000, 3000, 4000, 5000,
                                    6000, 7000, 8000, 9000, 10000 };
#define N_NODES ((int)(sizeof nodes_h_m / sizeof nodes_h_m[0]))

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

int main(int argc, char **argv)
{
  const char *dir = NULL, *out = NULL;
  double bin_m = 250.0;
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
  wf_data_t w;
  fp_error_t err;
  if (rc == 0 && (!d || wf_pairs(d, nd, bin_m, &w, &err) != FP_OK)) {
    fprintf(stderr, "fp_wind_fit: %s\n", d ? err.msg : "out of memory");
    rc = 1;
  }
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
