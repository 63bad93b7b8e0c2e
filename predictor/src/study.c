/*
 * `predictor study convergence|radius`: the paper's Fig. 6 and Fig. 5
 * studies, as CSV files with a printed summary.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdbool.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exports.h"
#include "traj/pipeline.h"
#include "traj/sampler.h"
#include "traj/uncertainty.h"

static const char *usage_text =
    "usage: predictor study convergence [--config FILE] [--reference N] [--seeds K]\n"
    "                                   [--method f0|paper] [--out FILE.csv] [--plot FILE.svg]\n"
    "       predictor study radius [--config FILE] [--samples N] [--method f0|paper]\n"
    "                              [--out FILE.csv] [--plot FILE.svg]\n"
    "  --plot: the CSV as a figure through gnuplot (Fig. 6 convergence, Fig. 5 radius)\n"
    "  --method: the estimator of the studied runs (default: the mission's); the\n"
    "  convergence reference is always f0 (the box's weights converge too slowly)\n";

static const pipe_result_t *compute(pipe_t *p, pipe_request_t rq, fp_error_t *err)
{
  const pipe_result_t *r = NULL;
  return pipe_compute(p, &rq, &r, err) == FP_OK ? r : NULL;
}

static int study_convergence(const mission_t *m, traj_scenario_t *s, long ref_n, long seeds,
                             FILE *csv)
{
  static const int ns[] = { 50, 100, 200, 300, 500, 700, 1000 };
  const int nn = (int)(sizeof ns / sizeof ns[0]);
  fp_error_t err;
  int rc = 1;
  pipe_t *p = pipe_create(s, m, (int)ref_n, m->pipeline.threads, &err);
  if (!p) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  pipe_request_t rq = pipe_request_from_mission(m);
  rq.orthogonal_design = false;
  rq.n_bodies = 1;
  rq.samples = (int)ref_n;
  rq.sampler = MISSION_SAMPLER_HALTON;
  rq.method = MISSION_ESTIMATOR_F0;
  fprintf(stderr, "reference: Halton through the inverse CDFs (f0), %ld samples ...\n", ref_n);
  const pipe_result_t *r = compute(p, rq, &err);
  if (!r)
    goto fail;
  double ref = r->body[0].exp_land_east_m;
  rq.method = m->pipeline.method;
  fprintf(csv, "sampler,seed,samples,east_m,error_m,se_m\n");
  printf("\nExpected capsule landing, east coordinate (reference %.1f m, f0 Halton N=%ld);\n"
         "estimator %s; MC and RQMC over %ld seeds each (RQMC: %d scrambled replicates per\n"
         "run, and the RMS of its quoted jackknife standard errors)\n", ref, ref_n,
         unc_method_name(rq.method), seeds, rq.replicates);
  printf("  %6s %12s %14s %14s %14s\n", "N", "Halton err m", "MC RMSE m", "RQMC RMSE m",
         "RQMC RMS se m");
  for (int k = 0; k < nn; k++) {
    rq.samples = ns[k];
    rq.sampler = MISSION_SAMPLER_HALTON;
    if (!(r = compute(p, rq, &err)))
      goto fail;
    double h = r->body[0].exp_land_east_m - ref;
    fprintf(csv, "halton,0,%d,%.3f,%.3f,\n", ns[k], r->body[0].exp_land_east_m, h);
    double se2 = 0.0;
    rq.sampler = MISSION_SAMPLER_MC;
    for (long sd = 1; sd <= seeds; sd++) {
      rq.seed = (unsigned long)sd;
      if (!(r = compute(p, rq, &err)))
        goto fail;
      double e = r->body[0].exp_land_east_m - ref;
      se2 += e * e;
      fprintf(csv, "mc,%ld,%d,%.3f,%.3f,\n", sd, ns[k], r->body[0].exp_land_east_m, e);
    }
    double q2 = 0.0, qse2 = 0.0;
    rq.sampler = MISSION_SAMPLER_RQMC;
    for (long sd = 1; sd <= seeds; sd++) {
      rq.seed = (unsigned long)sd;
      if (!(r = compute(p, rq, &err)))
        goto fail;
      double q = r->body[0].exp_land_east_m - ref, qse = r->body[0].exp_land_east_se_m;
      q2 += q * q;
      qse2 += isnan(qse) ? 0.0 : qse * qse;
      fprintf(csv, "rqmc,%ld,%d,%.3f,%.3f,%.3f\n", sd, ns[k], r->body[0].exp_land_east_m, q,
              qse);
    }
    printf("  %6d %12.1f %14.1f %14.1f %14.1f\n", ns[k], h, sqrt(se2 / (double)seeds),
           sqrt(q2 / (double)seeds), sqrt(qse2 / (double)seeds));
    fprintf(stderr, "  N = %d done (%d of %d)\n", ns[k], k + 1, nn);
  }
  rc = 0;
  goto done;
fail:
  fprintf(stderr, "predictor: %s\n", err.msg);
done:
  pipe_destroy(p);
  return rc;
}

static int study_radius(const mission_t *m, traj_scenario_t *s, long n, FILE *csv)
{
  fp_error_t err;
  pipe_t *p = pipe_create(s, m, (int)n, m->pipeline.threads, &err);
  if (!p) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  pipe_request_t rq = pipe_request_from_mission(m);
  rq.samples = (int)n;
  rq.orthogonal_design = false;
  double r_mc[TRAJ_MAX_BODIES], r_h[TRAJ_MAX_BODIES], od_max[TRAJ_MAX_BODIES],
      od_plan[TRAJ_MAX_BODIES];
  int nb = 0;
  const pipe_result_t *r;
  static const mission_sampler_t kinds[2] = { MISSION_SAMPLER_MC, MISSION_SAMPLER_HALTON };
  for (int k = 0; k < 2; k++) {
    rq.sampler = kinds[k];
    fprintf(stderr, "%s, %ld samples ...\n", samp_name(kinds[k]), n);
    if (!(r = compute(p, rq, &err)))
      goto fail;
    nb = r->n_bodies;
    for (int b = 0; b < nb; b++)
      (k == 0 ? r_mc : r_h)[b] = r->body[b].level[0].radius_m;
  }
  rq.sampler = MISSION_SAMPLER_HALTON;
  rq.samples = 500;
  rq.orthogonal_design = true;
  fprintf(stderr, "orthogonal design ...\n");
  if (!(r = compute(p, rq, &err)))
    goto fail;
  fprintf(csv, "body,mc_radius_m,halton_radius_m,od_max_run_m,od_scheme_m\n");
  printf("\nGround-level radius (Fig. 5): MC and Halton at N = %ld; the largest L12 run's\n"
         "landing distance; the max-deviation scheme's (N = 500 expectation)\n", n);
  printf("  %-10s %10s %10s %10s %10s\n", "body", "MC m", "Halton m", "OD max m", "OD plan m");
  for (int b = 0; b < nb; b++) {
    od_max[b] = 0.0;
    for (int k = 0; k < OD_RUNS; k++)
      od_max[b] = fmax(od_max[b], r->body[b].od_run_distance_m[k]);
    od_plan[b] = r->body[b].od_scheme_distance_m;
    printf("  %-10s %10.0f %10.0f %10.0f %10.0f\n", r->body[b].name, r_mc[b], r_h[b],
           od_max[b], od_plan[b]);
    fprintf(csv, "%s,%.1f,%.1f,%.1f,%.1f\n", r->body[b].name, r_mc[b], r_h[b], od_max[b],
            od_plan[b]);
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
  mission_estimator_t method = MISSION_ESTIMATOR_F0;
  bool method_set = false;
  const char *config = NULL, *out = NULL, *plot = NULL;
  long ref_n = 20000, seeds = 20, n = 20000;
  int c;
  optind = 1;
  while ((c = getopt_long(argc - 1, argv + 1, "c:r:k:n:o:m:hp:", opts, NULL)) != -1) {
    /* each study takes only its own options (usage_text) */
    if ((c == 'r' || c == 'k' || c == 'n') && (c == 'n') == conv) {
      fprintf(stderr, "predictor study %s: %s is not an option of this study\n%s", argv[1],
              c == 'r' ? "--reference" : c == 'k' ? "--seeds" : "--samples", usage_text);
      return 2;
    }
    switch (c) {
    case 'm':
      if (cli_parse_method(optarg, &method))
        return 2;
      method_set = true;
      break;
    case 'c': config = optarg; break;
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
  if (cli_load(config, &m, &s) != 0)
    return 1;
  if (method_set)
    cli_apply_method(&m, method);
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
  int rc = conv ? study_convergence(&m, &s, ref_n, seeds, csv) : study_radius(&m, &s, n, csv);
  if (fclose(csv) != 0)
    rc = 1;
  if (out) {
    if (rc == 0 && rename(tmp, out) == 0) {
      if (out != plot_csv)
        printf("\nwrote %s\n", out);
    } else {
      remove(tmp);
      rc = 1;
    }
  }
  if (rc == 0 && plot)
    rc = plot_run(conv ? "convergence" : "radius", out, plot,
                  conv ? "Convergence of the expected landing (Zou 2024 Fig. 6)"
                       : "Ground-level radius (Zou 2024 Fig. 5)", NULL);
  if (out == plot_csv)
    remove(plot_csv);
  traj_scenario_destroy(&s);
  return rc;
}
