/*
 * `predictor study convergence|radius`: the paper's Fig. 6 and Fig. 5
 * studies, as CSV files with a printed summary.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <gsl/gsl_cdf.h>
#include <stdbool.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fp/fileutil.h"
#include "fp/text.h"
#include "exports.h"
#include "traj/pipeline.h"
#include "traj/sampler.h"
#include "traj/uncertainty.h"

static const char *usage_text =
    "usage: predictor study convergence [--config FILE] [--reference N] [--seeds K]\n"
    "                                   [--method f0|paper] [--out FILE.csv] [--plot FILE.svg]\n"
    "       predictor study radius [--config FILE] [--samples N] [--method f0|paper]\n"
    "                              [--out FILE.csv] [--plot FILE.svg]\n"
    "  convergence: every body's expected landing against N (50 ... 5000) for both\n"
    "  estimators (or --method's) with Halton, MC and RQMC (K seeds, default 20),\n"
    "  against a reference: f0 RQMC at --reference N (default 50000) with its\n"
    "  standard error; for the built-in mission every body's independent figure\n"
    "  (tools/reference, docs/model.md); then how many RQMC seeds are within two\n"
    "  standard errors per body, coordinate and jointly, bias and error/se.\n"
    "  radius: the ground radii (envelope, containment with 95 % intervals) against\n"
    "  N up to --samples (default 20000), and Fig. 5's MC, Halton and\n"
    "  orthogonal-design radii at that N.  CSV columns: docs/model.md\n"
    "  --plot: the CSV as a figure through gnuplot (Fig. 6 convergence, Fig. 5 radius)\n";

static const pipe_result_t *compute(pipe_t *p, pipe_request_t rq, fp_error_t *err)
{
  const pipe_result_t *r = NULL;
  return pipe_compute(p, &rq, &r, err) == FP_OK ? r : NULL;
}

/* Every body's expected landing under f_0 on the built-in mission, computed
 * independently of this code: `build/tools/fp_reference --points 16384
 * --replicates 8` (tools/reference/main.c: GSL Sobol, 8 random shifts,
 * inverse truncated-normal CDFs from GSL, Dormand-Prince at rtol 1e-6), with
 * the standard errors of its replicate means (docs/model.md, "Convergence
 * against a correct reference"). */
typedef struct conv_ref {
  double east_m, north_m, time_s, east_se_m, north_se_m, time_se_s;
  const char *source;
} conv_ref_t;

static const conv_ref_t builtin_ref[3] = {
  { 12421.00, -297.68, 535.392, 0.05, 0.07, 0.001, "fp_reference" },
  { 15827.24, -48.52, 593.744, 0.07, 0.10, 0.001, "fp_reference" },
  { 26248.33, -577.59, 1104.251, 0.11, 0.15, 0.002, "fp_reference" },
};
static const char *const builtin_ref_body[3] = { "capsule", "cover", "drogue" };

/* Two-sided P(|t_nu| <= x), and the x at which it is p (GSL's t CDF). */
static double t_within(double x, int nu)
{
  return 1.0 - 2.0 * gsl_cdf_tdist_Q(x, (double)nu);
}

static double t_quantile(double p, int nu)
{
  return gsl_cdf_tdist_Qinv(0.5 * (1.0 - p), (double)nu);
}

/* P(X <= k) for X binomial(n, p): how likely an interval that covers with
 * probability p is to cover only k of n seeds. */
static double binom_at_most(long k, long n, double p)
{
  return k < 0 ? 0.0 : k >= n ? 1.0 : gsl_cdf_binomial_P((unsigned)k, p, (unsigned)n);
}

static int study_convergence(const mission_t *m, traj_scenario_t *s, bool builtin,
                             long ref_n, long seeds, bool both, FILE *csv)
{
  enum { NN = 7 };
  static const int ns[NN] = { 50, 100, 200, 500, 1000, 2000, 5000 };
  const int nn = NN;
  static const mission_sampler_t kinds[3] = { MISSION_SAMPLER_HALTON, MISSION_SAMPLER_MC,
                                              MISSION_SAMPLER_RQMC };
  fp_error_t err;
  int rc = 1;
  long cap = ref_n > ns[nn - 1] ? ref_n : ns[nn - 1];
  pipe_t *p = pipe_create(s, m, (int)cap, m->pipeline.threads, &err);
  if (!p) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  pipe_request_t rq = pipe_request_from_mission(m);
  rq.orthogonal_design = false;
  rq.samples = (int)ref_n;
  rq.sampler = MISSION_SAMPLER_RQMC;
  rq.method = MISSION_ESTIMATOR_F0;
  rq.seed = 1000003; /* not one of the studied seeds */
  fprintf(stderr, "reference: f0 rqmc, %ld samples ...\n", ref_n);
  const pipe_result_t *r = compute(p, rq, &err);
  if (!r)
    goto fail;
  const int nb = r->n_bodies;
  conv_ref_t ref[TRAJ_MAX_BODIES];
  char names[TRAJ_MAX_BODIES][MISSION_NAME_LEN];
  printf("\nReference expected landings (f0 rqmc, N = %ld, standard errors in brackets):\n",
         ref_n);
  for (int b = 0; b < nb; b++) {
    const pipe_body_t *pb = &r->body[b];
    fp_strcpy(names[b], sizeof names[b], pb->name);
    ref[b] = (conv_ref_t){ pb->exp_land_east_m,    pb->exp_land_north_m,    pb->exp_land_time_s,
                           pb->exp_land_east_se_m, pb->exp_land_north_se_m, pb->exp_land_time_se_s,
                           "f0-rqmc" };
    printf("  %-10s %10.1f m east [%.1f], %8.1f m north [%.1f], %8.2f s [%.2f]\n", pb->name,
           pb->exp_land_east_m, pb->exp_land_east_se_m, pb->exp_land_north_m,
           pb->exp_land_north_se_m, pb->exp_land_time_s, pb->exp_land_time_se_s);
  }
  if (builtin) {
    printf("The built-in mission's references are fp_reference's (independent of this code):\n");
    for (int b = 0; b < nb && b < 3; b++) {
      if (strcmp(names[b], builtin_ref_body[b]) != 0)
        continue; /* not the body fp_reference computed: keep the f0 rqmc reference */
      const conv_ref_t *f = &builtin_ref[b];
      printf("  %-10s %10.2f m east [%.2f], %8.2f m north [%.2f], %8.3f s [%.3f]; the estimate "
             "above is %.1f m from it\n",
             names[b], f->east_m, f->east_se_m, f->north_m, f->north_se_m, f->time_s,
             f->time_se_s, hypot(ref[b].east_m - f->east_m, ref[b].north_m - f->north_m));
      ref[b] = *f;
    }
  }
  fprintf(csv, "estimator,sampler,seed,samples,body,east_m,north_m,time_s,error_m,"
               "east_se_m,north_se_m,ref_east_m,ref_north_m,ref_se_m,ref_source,"
               "time_se_s,ref_time_s,ref_east_se_m,ref_north_se_m,ref_time_se_s\n");
  static const mission_estimator_t methods[2] = { MISSION_ESTIMATOR_F0, MISSION_ESTIMATOR_PAPER };
  for (int e = 0; e < 2; e++) {
    if (!both && methods[e] != m->pipeline.method)
      continue;
    rq.method = methods[e];
    printf("\nEstimator %s: horizontal distance of each body's expected landing from its\n"
           "reference; Halton one run, MC and RQMC the RMS over %ld seeds (RQMC: %d scrambled\n"
           "replicates per run; 'se' the RMS of its quoted standard errors, 'in 2se' the\n"
           "share of seeds whose east and north errors are both within two of them)\n",
           unc_method_name(rq.method), seeds, rq.replicates);
    printf("  %-8s %6s %10s %10s %10s %10s %7s\n", "body", "N", "Halton m", "MC m", "RQMC m",
           "RQMC se m", "in 2se");
    /* RQMC per N and body: seeds within two combined standard errors in east,
     * north, time and east and north jointly; the mean error (east, north,
     * time) and the RMS of error / combined standard error per coordinate */
    int in2[NN][TRAJ_MAX_BODIES][4] = { { { 0 } } }, in95[NN][TRAJ_MAX_BODIES][3] = { { { 0 } } };
    /* The jackknife over R replicates is a t with R - 1 degrees of freedom:
     * the share of seeds to expect within 2 se, per coordinate and (east and
     * north taken as independent) jointly; and its 95 % interval, +-tq se. */
    int dof = rq.replicates - 1;
    double pt = dof >= 1 ? t_within(2.0, dof) : (double)NAN,
           tq = dof >= 1 ? t_quantile(0.95, dof) : (double)NAN;
    double bias[NN][TRAJ_MAX_BODIES][3] = { { { 0 } } }, z2[NN][TRAJ_MAX_BODIES][3] = { { { 0 } } };
    for (int k = 0; k < nn; k++) {
      double sq[3][TRAJ_MAX_BODIES] = { { 0 } }, se2[TRAJ_MAX_BODIES] = { 0 };
      rq.samples = ns[k];
      for (int q = 0; q < 3; q++) {
        rq.sampler = kinds[q];
        long runs = kinds[q] == MISSION_SAMPLER_HALTON ? 1 : seeds;
        for (long sd = 1; sd <= runs; sd++) {
          rq.seed = (unsigned long)sd;
          if (!(r = compute(p, rq, &err)))
            goto fail;
          for (int b = 0; b < nb; b++) {
            const pipe_body_t *pb = &r->body[b];
            double de = pb->exp_land_east_m - ref[b].east_m,
                   dn = pb->exp_land_north_m - ref[b].north_m, d = hypot(de, dn),
                   dt = pb->exp_land_time_s - ref[b].time_s;
            sq[q][b] += d * d / (double)runs;
            if (kinds[q] == MISSION_SAMPLER_RQMC) {
              double se = hypot(pb->exp_land_east_se_m, pb->exp_land_north_se_m);
              se2[b] += isnan(se) ? 0.0 : se * se / (double)runs;
              /* the reference's own error counts in the comparison (a NaN
               * standard error never covers) */
              double dev[3] = { de, dn, dt },
                     cse[3] = { hypot(pb->exp_land_east_se_m, ref[b].east_se_m),
                                hypot(pb->exp_land_north_se_m, ref[b].north_se_m),
                                hypot(pb->exp_land_time_se_s, ref[b].time_se_s) };
              bool in[3];
              for (int c = 0; c < 3; c++) {
                in[c] = fabs(dev[c]) <= 2.0 * cse[c];
                in2[k][b][c] += in[c];
                in95[k][b][c] += fabs(dev[c]) <= tq * cse[c];
                bias[k][b][c] += dev[c] / (double)runs;
                z2[k][b][c] += dev[c] * dev[c] / (cse[c] * cse[c]) / (double)runs;
              }
              in2[k][b][3] += in[0] && in[1];
            }
            fprintf(csv, "%s,%s,%ld,%d,%s,%.3f,%.3f,%.4f,%.3f,", unc_method_name(rq.method),
                    samp_name(kinds[q]), kinds[q] == MISSION_SAMPLER_HALTON ? 0L : sd, ns[k],
                    pb->name, pb->exp_land_east_m, pb->exp_land_north_m, pb->exp_land_time_s,
                    d);
            if (isnan(pb->exp_land_east_se_m))
              fprintf(csv, ",,");
            else
              fprintf(csv, "%.3f,%.3f,", pb->exp_land_east_se_m, pb->exp_land_north_se_m);
            fprintf(csv, "%.3f,%.3f,%.3f,%s,", ref[b].east_m, ref[b].north_m,
                    hypot(ref[b].east_se_m, ref[b].north_se_m), ref[b].source);
            if (isnan(pb->exp_land_time_se_s))
              fprintf(csv, ",");
            else
              fprintf(csv, "%.4f,", pb->exp_land_time_se_s);
            fprintf(csv, "%.4f,%.3f,%.3f,%.4f\n", ref[b].time_s, ref[b].east_se_m,
                    ref[b].north_se_m, ref[b].time_se_s);
          }
        }
      }
      for (int b = 0; b < nb; b++)
        printf("  %-8s %6d %10.1f %10.1f %10.1f %10.1f %3d/%-3ld\n", names[b], ns[k],
               sqrt(sq[0][b]), sqrt(sq[1][b]), sqrt(sq[2][b]), sqrt(se2[b]), in2[k][b][3],
               seeds);
      fprintf(stderr, "  %s N = %d done (%d of %d)\n", unc_method_name(rq.method), ns[k], k + 1,
              nn);
    }
    printf("\nEstimator %s, RQMC: seeds of %ld whose error from the reference is within two\n"
           "combined standard errors (the run's jackknife and the reference's), per coordinate\n"
           "and jointly (east and north); expected with %d replicates (t, %d degrees of\n"
           "freedom): %.1f %% per coordinate, %.1f %% jointly (east and north independent);\n"
           "'!' marks a count that such an interval gives with probability under 1 %% (too\n"
           "few: the standard error is too small); 't95' the seeds within the t 95 %% interval\n"
           "+-%.3f se per coordinate (east, north, time).  Mean error (bias; its own standard\n"
           "error is about the RMS error / sqrt(seeds)) and the RMS of error/se (expected\n"
           "sqrt(%d/%d) = %.2f):\n",
           unc_method_name(rq.method), seeds, rq.replicates, dof, 100.0 * pt, 100.0 * pt * pt,
           tq, dof, dof - 2, dof > 2 ? sqrt((double)dof / (dof - 2)) : (double)NAN);
    printf("  %-8s %6s %6s %6s %6s %6s %14s %9s %9s %9s %6s %6s %6s\n", "body", "N", "east",
           "north", "time", "joint", "t95 E/N/t", "bias E m", "bias N m", "bias t s", "z E", "z N",
           "z t");
    for (int k = 0; k < nn; k++)
      for (int b = 0; b < nb; b++) {
        printf("  %-8s %6d", names[b], ns[k]);
        for (int c = 0; c < 4; c++) {
          double pc = c < 3 ? pt : pt * pt;
          bool low = !isnan(pc) && binom_at_most(in2[k][b][c], seeds, pc) < 0.01;
          printf(" %5d%c", in2[k][b][c], low ? '!' : ' ');
        }
        char t95[40];
        snprintf(t95, sizeof t95, "%d/%d/%d", in95[k][b][0], in95[k][b][1], in95[k][b][2]);
        printf(" %14s", t95);
        printf(" %9.2f %9.2f %9.3f %6.2f %6.2f %6.2f\n", bias[k][b][0], bias[k][b][1],
               bias[k][b][2], sqrt(z2[k][b][0]), sqrt(z2[k][b][1]), sqrt(z2[k][b][2]));
      }
  }
  rc = 0;
  goto done;
fail:
  fprintf(stderr, "predictor: %s\n", err.msg);
done:
  pipe_destroy(p);
  return rc;
}

/* One CSV row of the radius study; lo/hi NAN are written empty. */
static void radius_row(FILE *csv, int n, const char *body, const char *sampler,
                       const char *quantity, double prob, double r, double lo, double hi)
{
  fprintf(csv, "%d,%s,%s,%s,", n, body, sampler, quantity);
  if (isnan(prob))
    fprintf(csv, ",");
  else
    fprintf(csv, "%.4f,", prob);
  fprintf(csv, "%.1f,", r);
  if (isnan(lo))
    fprintf(csv, ",");
  else
    fprintf(csv, "%.1f,", lo);
  if (isnan(hi))
    fprintf(csv, "\n");
  else
    fprintf(csv, "%.1f\n", hi);
}

static int study_radius(const mission_t *m, traj_scenario_t *s, long n, FILE *csv)
{
  static const int ns[] = { 500, 1000, 2000, 5000, 10000, 20000, 50000, 100000 };
  const int nn = (int)(sizeof ns / sizeof ns[0]);
  fp_error_t err;
  pipe_t *p = pipe_create(s, m, (int)n, m->pipeline.threads, &err);
  if (!p) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  pipe_request_t rq = pipe_request_from_mission(m);
  rq.orthogonal_design = false;
  const pipe_result_t *r;
  fprintf(csv, "samples,body,sampler,quantity,probability,radius_m,radius_lo_m,radius_hi_m\n");
  printf("\nGround-level radii against N (estimator %s, sampler %s, no orthogonal design):\n"
         "the envelope (farthest sample) and the containment radii [95 %% interval]\n",
         unc_method_name(rq.method), samp_name(rq.sampler));
  for (int k = 0; k < nn && ns[k] <= n; k++) {
    rq.samples = ns[k];
    fprintf(stderr, "N = %d ...\n", ns[k]);
    if (!(r = compute(p, rq, &err)))
      goto fail;
    for (int b = 0; b < r->n_bodies; b++) {
      const pipe_level_t *lv = &r->body[b].level[0];
      printf("  %6d %-8s envelope %7.0f", ns[k], r->body[b].name, lv->radius_m);
      radius_row(csv, ns[k], r->body[b].name, samp_name(rq.sampler), "envelope", NAN,
                 lv->radius_m, NAN, NAN);
      for (int c = 0; c < lv->n_containment; c++) {
        const pipe_containment_t *ct = &lv->containment[c];
        printf("  R%g %.0f [%.0f, %.0f]", 100.0 * ct->probability, ct->radius_m,
               ct->radius_lo_m, ct->radius_hi_m);
        radius_row(csv, ns[k], r->body[b].name, samp_name(rq.sampler), "containment",
                   ct->probability, ct->radius_m, ct->radius_lo_m, ct->radius_hi_m);
      }
      printf("\n");
    }
  }
  /* Fig. 5: MC and Halton at N, then the orthogonal design (N = 500). */
  double r_mc[TRAJ_MAX_BODIES], r_h[TRAJ_MAX_BODIES];
  int nb = 0;
  static const mission_sampler_t kinds[2] = { MISSION_SAMPLER_MC, MISSION_SAMPLER_HALTON };
  rq.samples = (int)n;
  for (int k = 0; k < 2; k++) {
    rq.sampler = kinds[k];
    fprintf(stderr, "%s, %ld samples ...\n", samp_name(kinds[k]), n);
    if (!(r = compute(p, rq, &err)))
      goto fail;
    nb = r->n_bodies;
    for (int b = 0; b < nb; b++) {
      (k == 0 ? r_mc : r_h)[b] = r->body[b].level[0].radius_m;
      radius_row(csv, (int)n, r->body[b].name, samp_name(kinds[k]), "envelope", NAN,
                 r->body[b].level[0].radius_m, NAN, NAN);
    }
  }
  rq.sampler = MISSION_SAMPLER_HALTON;
  rq.samples = 500;
  rq.orthogonal_design = true;
  fprintf(stderr, "orthogonal design ...\n");
  if (!(r = compute(p, rq, &err)))
    goto fail;
  printf("\nGround-level radius (Fig. 5): MC and Halton envelopes at N = %ld; the largest\n"
         "L12 run's landing distance; the max-deviation scheme's (N = 500 expectation)\n", n);
  printf("  %-10s %10s %10s %10s %10s\n", "body", "MC m", "Halton m", "OD max m", "OD plan m");
  for (int b = 0; b < nb; b++) {
    double od_max = 0.0;
    for (int k = 0; k < OD_RUNS; k++)
      od_max = fmax(od_max, r->body[b].od_run_distance_m[k]);
    double od_plan = r->body[b].od_scheme_distance_m;
    printf("  %-10s %10.0f %10.0f %10.0f %10.0f\n", r->body[b].name, r_mc[b], r_h[b], od_max,
           od_plan);
    radius_row(csv, 500, r->body[b].name, "od", "od_max_run", NAN, od_max, NAN, NAN);
    radius_row(csv, 500, r->body[b].name, "od", "od_scheme", NAN, od_plan, NAN, NAN);
  }
  pipe_destroy(p);
  return 0;
fail:
  fprintf(stderr, "predictor: %s\n", err.msg);
  pipe_destroy(p);
  return 1;
}

int cmd_study(int argc, char **argv)
{
  if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
    printf("%s", usage_text);
    return 0;
  }
  if (argc < 2 || (strcmp(argv[1], "convergence") != 0 && strcmp(argv[1], "radius") != 0)) {
    if (argc >= 2)
      fprintf(stderr, "predictor study: unknown study '%s' (convergence or radius)\n", argv[1]);
    fprintf(stderr, "%s", usage_text);
    return 2;
  }
  bool conv = strcmp(argv[1], "convergence") == 0;
  static const struct option opts[] = {
    { "config", required_argument, NULL, 'c' }, { "reference", required_argument, NULL, 'r' },
    { "seeds", required_argument, NULL, 'k' },  { "samples", required_argument, NULL, 'n' },
    { "out", required_argument, NULL, 'o' },    { "help", no_argument, NULL, 'h' },
    { "method", required_argument, NULL, 'm' }, { "plot", required_argument, NULL, 'p' },
    { NULL, 0, NULL, 0 },
  };
  cli_mission_opts_t mo = CLI_MISSION_UNSET;
  const char *out = NULL, *plot = NULL;
  long ref_n = 50000, seeds = 20, n = 20000;
  int c;
  optind = 1;
  while ((c = cli_next_option(argc - 1, argv + 1, "c:r:k:n:o:m:hp:", opts, &mo)) != -1) {
    /* each study takes only its own options (usage_text) */
    if ((c == 'r' || c == 'k' || c == 'n') && (c == 'n') == conv) {
      fprintf(stderr, "predictor study %s: %s is not an option of this study\n%s", argv[1],
              c == 'r' ? "--reference" : c == 'k' ? "--seeds" : "--samples", usage_text);
      return 2;
    }
    switch (c) {
    case CLI_BAD_VALUE: return 2;
    case 'o': out = optarg; break;
    case 'p': plot = optarg; break;
    case 'r':
      if (cli_parse_long("--reference", optarg, 1000, 1000000, &ref_n))
        return 2;
      break;
    case 'k':
      if (cli_parse_long("--seeds", optarg, 2, 1000, &seeds))
        return 2;
      break;
    case 'n':
      if (cli_parse_long("--samples", optarg, 500, 1000000, &n))
        return 2;
      break;
    case 'h': printf("%s", usage_text); return 0;
    default: fprintf(stderr, "%s", usage_text); return 2;
    }
  }
  if (optind < argc - 1) {
    fprintf(stderr, "predictor study: unexpected argument '%s'\n", argv[optind + 1]);
    return 2;
  }
  if ((out && cli_check_out("--out", out) != 0) || (plot && plot_check("--plot", plot) != 0))
    return 1;
  static mission_t m;
  static traj_scenario_t s;
  if (cli_mission_load(&mo, &m, &s) != 0)
    return 1;
  char tmp[4200] = "", plot_csv[4096] = "";
  FILE *csv = NULL;
  if (!out && plot) {
    /* the figure needs the CSV: a temporary one next to it */
    snprintf(plot_csv, sizeof plot_csv, "%s.csv.tmp", plot);
    out = plot_csv;
  }
  if (out) {
    snprintf(tmp, sizeof tmp, "%s.tmp", out);
    csv = fopen(tmp, "w");
    if (!csv) {
      fprintf(stderr, "predictor: %s: cannot create\n", tmp);
      traj_scenario_destroy(&s);
      return 1;
    }
  } else {
    csv = fopen("/dev/null", "w");
  }
  int rc = conv ? study_convergence(&m, &s, mo.config == NULL, ref_n, seeds, !mo.method_set, csv)
                 : study_radius(&m, &s, n, csv);
  if (fclose(csv) != 0)
    rc = 1;
  if (out) {
    fp_error_t err;
    if (rc == 0 && fp_commit_file(tmp, out, &err) == FP_OK) {
      if (out != plot_csv)
        printf("\nwrote %s\n", out);
    } else {
      if (rc == 0)
        fprintf(stderr, "predictor: %s\n", err.msg);
      remove(tmp);
      rc = 1;
    }
  }
  if (rc == 0 && plot)
    rc = plot_study(conv ? "convergence" : "radius", out, plot,
                    conv ? "Convergence of the expected landing (Zou 2024 Fig. 6)"
                         : "Ground-level radius (Zou 2024 Fig. 5)");
  if (out == plot_csv)
    remove(plot_csv);
  traj_scenario_destroy(&s);
  return rc;
}
