/*
 * `predictor offline`: the flight pipelines of every body under the mission's
 * uncertainty (Zou 2024 section 2), as Table-4-style tables and JSON.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "fp/clock.h"
#include "exports.h"
#include "fp/export.h"
#include "traj/pipeline.h"
#include "traj/sampler.h"
#include "traj/uncertainty.h"

/* long-only options (their short letters belong to CLI_ADAPTIVE_OPTIONS) */
enum { OPT_PLOT = 256, OPT_BLOCK };

static const char *usage_text =
    "usage: predictor offline [--config FILE] [--samples N] [--sampler halton|mc|rqmc]\n"
    "                         [--method f0|paper] [--seed S] [--threads T]\n"
    "                         [--target-rel-ci X [--target-probability P] [--budget S]\n"
    "                          [--max-samples N]] [--out FILE.json]\n"
    "                         [--geojson FILE] [--kml FILE] [--airspace FILE] [--plot FILE.svg]\n"
    "                         [--deployment-utc TIME] [--airspace-block M]\n"
    "  --target-rel-ci X  sample in batches until the P containment radius (default\n"
    "                   0.97) at the ground and the working altitude has a relative\n"
    "                   half-width (hi - lo) / 2 / radius of at most X, the budget of S\n"
    "                   seconds runs out or N samples (default 20000) are reached;\n"
    "                   --samples is the first batch (docs/model.md)\n"
    "  at least one of --out, --geojson, --kml, --airspace, --plot; TIME: the deployment\n"
    "  instant (UTC, 2026-12-15T03:00:00Z or seconds since 1970) that anchors the exports\n"
    "  in time (default: none, a plan with times after deployment); M: the airspace\n"
    "  summary's block height in metres (default 1000); docs/exports.md\n";

static double now_s(void)
{
  return fp_mono_s();
}

static void print_levels(const char *label, const int lv[OD_COLS])
{
  printf("  %s:", label);
  for (int f = 0; f < OD_COLS; f++)
    printf(" %s %d", unc_factor_names[f], lv[f]);
  printf("\n");
}

/* Table-4-style tables of every body's pipeline. */
static void print_pipelines(const pipe_result_t *r, double cover_p)
{
  printf("\n%d samples (%s%s, estimator %s", r->samples, samp_name(r->sampler),
         r->replicates > 1 ? ", replicated" : "", unc_method_name(r->method));
  if (r->tail_fraction > 0.0)
    printf(", %.0f %% of them from the wind widened %g times", 100.0 * r->tail_fraction,
           r->tail_widen);
  printf("), computed in %.1f ms\n", r->compute_ms);
  for (int b = 0; b < r->n_bodies; b++) {
    const pipe_body_t *pb = &r->body[b];
    printf("\n== %s: expected landing %.1f s at east %.0f m, north %.0f m; latest landing "
           "%.1f s\n", pb->name, pb->exp_land_time_s, pb->exp_land_east_m,
           pb->exp_land_north_m, pb->latest_landing_time_s);
    printf("  effective samples %.1f of %d sampled\n", pb->effective_samples,
           r->samples - (pb->od_done ? 2 : 0));
    if (pb->od_done) {
      printf("  orthogonal design (levels 1 = -3 sigma, 2 = +3 sigma, Table 3 order)\n");
      print_levels("max deviation", pb->od_max_dev_levels);
      print_levels("latest landing", pb->od_latest_levels);
    }
    printf("  %5s %8s %8s %8s %8s %8s %8s %8s %8s %6s\n", "h km", "R km", "T_s s", "early s",
           "expect s", "MEC km", "cov km", "east km", "north km", "P");
    for (size_t j = 0; j < pb->n_levels; j++) {
      const pipe_level_t *l = &pb->level[j];
      if (fmod(l->h_agl_m, 1000.0) != 0.0)
        continue;
      if (l->n_crossing == 0) {
        printf("  %5.0f %8s\n", l->h_agl_m / 1000.0, "(not reached)");
        continue;
      }
      printf("  %5.0f %8.2f %8.1f %8.1f %8.1f %8.2f %8.2f %8.2f %8.2f %6.3f\n",
             l->h_agl_m / 1000.0, l->radius_m / 1000.0, l->safe_time_s, l->earliest_time_s,
             l->expected_time_s, l->mec_radius_m / 1000.0, l->coverage_radius_m / 1000.0,
             l->east_m / 1000.0, l->north_m / 1000.0, l->fraction);
    }
  }
  printf("\nR: pipeline radius about the expected position (the paper's); T_s: safe time\n"
         "(latest crossing); early/expect: earliest and expected crossing time; MEC: smallest\n"
         "enclosing circle, free centre; cov: radius about the expected position holding\n"
         "%.0f %% of the probability; east/north: expected position; P: probability of\n"
         "reaching the level.  Times from the deployment command.\n", cover_p * 100.0);
}

static json_object *levels_json(const int lv[OD_COLS])
{
  json_object *a = json_object_new_array();
  for (int f = 0; f < OD_COLS; f++)
    json_object_array_add(a, json_object_new_int(lv[f]));
  return a;
}

/* levels[].containment: every radius with its interval; a bound that
 * cannot be formed is null and `reason` says why (docs/model.md). */
static json_object *containment_json(const pipe_level_t *l, bool mixture)
{
  json_object *a = json_object_new_array();
  for (int c = 0; c < l->n_containment; c++) {
    const pipe_containment_t *k = &l->containment[c];
    json_object *o = json_object_new_object();
    json_object_object_add(o, "probability", json_object_new_double(k->probability));
    json_object_object_add(o, "radius_m", json_num(k->radius_m));
    json_object_object_add(o, "radius_lo_m", k->no_lower ? NULL : json_num(k->radius_lo_m));
    json_object_object_add(o, "radius_hi_m", k->no_upper ? NULL : json_num(k->radius_hi_m));
    json_object_object_add(o, "confidence", json_object_new_double(PIPE_CONTAINMENT_CONFIDENCE));
    json_object_object_add(o, "effective_samples", json_object_new_int64(k->n_eff));
    if (l->containment_control && (k->no_lower || k->no_upper)) {
      json_object_object_add(o, "reason", json_object_new_string(
          k->no_upper ? "too few trajectories beyond the upper bound to check the control "
                        "variate's fit there (docs/model.md, \"Tails: a control variate\")"
                      : "the lower bound would lie at zero"));
    } else if (mixture && (k->no_lower || k->no_upper)) {
      json_object_object_add(o, "reason", json_object_new_string(
          "too few samples in the tail: the weighted distribution never passes the bound's "
          "probability before the farthest crossing (docs/model.md, \"Tails\")"));
    } else if (k->no_lower || k->no_upper) {
      /* the n at which a missing bound exists: q^n <= (1 - conf) / 2, with
       * q = p for the upper bound, 1 - p for the lower */
      double a2 = 0.5 * (1.0 - PIPE_CONTAINMENT_CONFIDENCE);
      double nu = ceil(log(a2) / log(k->probability));
      double nl = ceil(log(a2) / log1p(-k->probability));
      char why[240];
      if (k->no_lower && k->no_upper)
        snprintf(why, sizeof why, "too few samples in the tail: the lower and upper bounds need "
                 "at least %.0f and %.0f effective samples, the level has %ld", nl, nu, k->n_eff);
      else
        snprintf(why, sizeof why, "too few samples in the tail: the %s bound needs at least %.0f "
                 "effective samples, the level has %ld", k->no_upper ? "upper" : "lower",
                 k->no_upper ? nu : nl, k->n_eff);
      json_object_object_add(o, "reason", json_object_new_string(why));
    }
    json_object_array_add(a, o);
  }
  return a;
}

static int write_json(const char *path, const pipe_result_t *r)
{
  json_object *root = json_object_new_object();
  json_object_object_add(root, "samples", json_object_new_int(r->samples));
  json_object_object_add(root, "sampler", json_object_new_string(samp_name(r->sampler)));
  json_object_object_add(root, "method", json_object_new_string(unc_method_name(r->method)));
  json_object_object_add(root, "tail_fraction", json_object_new_double(r->tail_fraction));
  json_object_object_add(root, "tail_widen",
                         json_num(r->tail_fraction > 0.0 ? r->tail_widen : (double)NAN));
  json_object_object_add(root, "replicates", json_object_new_int(r->replicates));
  json_object_object_add(root, "compute_ms", json_num(r->compute_ms));
  json_object *factors = json_object_new_array();
  for (int f = 0; f < OD_COLS; f++)
    json_object_array_add(factors, json_object_new_string(unc_factor_names[f]));
  json_object_object_add(root, "factor_order", factors);
  json_object *bodies = json_object_new_array();
  for (int b = 0; b < r->n_bodies; b++) {
    const pipe_body_t *pb = &r->body[b];
    json_object *jb = json_object_new_object();
    json_object_object_add(jb, "name", json_object_new_string(pb->name));
    json_object *el = json_object_new_object();
    json_object_object_add(el, "time_s", json_num(pb->exp_land_time_s));
    json_object_object_add(el, "east_m", json_num(pb->exp_land_east_m));
    json_object_object_add(el, "north_m", json_num(pb->exp_land_north_m));
    json_object_object_add(el, "time_se_s", json_num(pb->exp_land_time_se_s));
    json_object_object_add(el, "east_se_m", json_num(pb->exp_land_east_se_m));
    json_object_object_add(el, "north_se_m", json_num(pb->exp_land_north_se_m));
    json_object_object_add(jb, "expected_landing", el);
    json_object_object_add(jb, "latest_landing_time_s", json_num(pb->latest_landing_time_s));
    json_object_object_add(jb, "effective_samples", json_num(pb->effective_samples));
    if (pb->od_done) {
      json_object_object_add(jb, "od_max_deviation_levels", levels_json(pb->od_max_dev_levels));
      json_object_object_add(jb, "od_latest_landing_levels", levels_json(pb->od_latest_levels));
    }
    json_object *levels = json_object_new_array();
    for (size_t j = 0; j < pb->n_levels; j++) {
      const pipe_level_t *l = &pb->level[j];
      json_object *o = json_object_new_object();
      json_object_object_add(o, "h_agl_m", json_num(l->h_agl_m));
      json_object_object_add(o, "state", json_object_new_string(
          l->state == PIPE_LEVEL_REACHED  ? "reached"
          : l->state == PIPE_LEVEL_PASSED ? "passed"
                                          : "not_reached"));
      json_object_object_add(o, "passed_time_s", json_num(l->passed_time_s));
      json_object_object_add(o, "radius_m", json_num(l->radius_m));
      json_object_object_add(o, "safe_time_s", json_num(l->safe_time_s));
      json_object_object_add(o, "earliest_time_s", json_num(l->earliest_time_s));
      json_object_object_add(o, "expected_time_s", json_num(l->expected_time_s));
      json_object_object_add(o, "east_m", json_num(l->east_m));
      json_object_object_add(o, "north_m", json_num(l->north_m));
      json_object_object_add(o, "mec_radius_m", json_num(l->mec_radius_m));
      json_object_object_add(o, "mec_east_m", json_num(l->mec_east_m));
      json_object_object_add(o, "mec_north_m", json_num(l->mec_north_m));
      json_object_object_add(o, "coverage_radius_m", json_num(l->coverage_radius_m));
      if (l->state == PIPE_LEVEL_REACHED)
        json_object_object_add(o, "containment_estimator", json_object_new_string(
            l->containment_control ? "control_variate"
            : r->tail_fraction > 0.0 ? "weighted_quantile" : "order_statistic"));
      json_object_object_add(o, "reach_probability", json_num(l->fraction));
      json_object_object_add(o, "n_trajectories", json_object_new_int(l->n_crossing));
      if (l->state == PIPE_LEVEL_REACHED)
        json_object_object_add(o, "containment", containment_json(l, r->tail_fraction > 0.0));
      json_object_array_add(levels, o);
    }
    json_object_object_add(jb, "levels", levels);
    json_object_array_add(bodies, jb);
  }
  json_object_object_add(root, "bodies", bodies);
  const pipe_adaptive_t *ad = &r->adaptive;
  if (ad->on) {
    json_object *a = json_object_new_object();
    json_object_object_add(a, "target_rel_ci", json_object_new_double(ad->target_rel_ci));
    json_object_object_add(a, "probability", json_object_new_double(ad->probability));
    json_object_object_add(a, "time_budget_s", json_num(ad->time_budget_s));
    json_object_object_add(a, "max_samples", json_object_new_int(ad->max_samples));
    json_object_object_add(a, "samples_used", json_object_new_int(r->samples));
    json_object_object_add(a, "batches", json_object_new_int(ad->rounds));
    /* null: a bound of the worst radius cannot be formed (too few samples) */
    json_object_object_add(a, "rel_half_width", json_num(ad->rel_half_width));
    json_object_object_add(a, "worst_body", ad->body >= 0
                           ? json_object_new_string(r->body[ad->body].name) : NULL);
    json_object_object_add(a, "worst_h_agl_m", json_num(ad->h_agl_m));
    json_object_object_add(a, "target_met", json_object_new_boolean(ad->met));
    json_object_object_add(a, "stop_reason", json_object_new_string(pipe_stop_name(ad->stop)));
    json_object_object_add(root, "adaptive", a);
  }
  int rc = json_write_atomic(path, root);
  json_object_put(root);
  return rc;
}

int cmd_offline(int argc, char **argv)
{
  static const struct option opts[] = {
    { "config", required_argument, NULL, 'c' }, { "samples", required_argument, NULL, 'n' },
    { "sampler", required_argument, NULL, 's' }, { "seed", required_argument, NULL, 'S' },
    { "threads", required_argument, NULL, 't' }, { "out", required_argument, NULL, 'o' },
    { "method", required_argument, NULL, 'm' },  { "help", no_argument, NULL, 'h' },
    { "geojson", required_argument, NULL, 'G' }, { "kml", required_argument, NULL, 'K' },
    { "airspace", required_argument, NULL, 'A' }, { "plot", required_argument, NULL, OPT_PLOT },
    { "deployment-utc", required_argument, NULL, 'U' },
    { "airspace-block", required_argument, NULL, OPT_BLOCK },
    CLI_ADAPTIVE_OPTIONS,                        { NULL, 0, NULL, 0 },
  };
  cli_exports_t ex = { NULL, NULL, NULL, NULL, NAN, EXP_DEFAULT_BLOCK_M };
  long block = -1;
  cli_mission_opts_t mo = CLI_MISSION_UNSET;
  const char *out = NULL;
  long samples = -1, seed = -1, threads = -1;
  mission_sampler_t sampler = MISSION_SAMPLER_HALTON;
  bool sampler_set = false;
  cli_adaptive_t adapt = CLI_ADAPTIVE_UNSET;
  int c;
  optind = 1;
  while ((c = cli_next_option(argc, argv, "c:n:s:S:t:o:m:hG:K:A:U:X:P:B:M:", opts, &mo)) != -1) {
    int handled = cli_adaptive_option(c, optarg, &adapt);
    if (handled < 0)
      return 2;
    if (handled > 0)
      continue;
    switch (c) {
    case CLI_BAD_VALUE: return 2;
    case 'o': out = optarg; break;
    case 'G': ex.geojson = optarg; break;
    case 'K': ex.kml = optarg; break;
    case 'A': ex.airspace = optarg; break;
    case OPT_PLOT: ex.plot = optarg; break;
    case 'U':
      if (exp_parse_utc(optarg, &ex.t_origin_utc_s, NULL) != FP_OK) {
        fprintf(stderr, "predictor: --deployment-utc %s: expected UTC as "
                "YYYY-MM-DDTHH:MM:SS[.sss]Z or seconds since 1970, from 1970 to 2999\n", optarg);
        return 2;
      }
      break;
    case OPT_BLOCK:
      if (cli_parse_long("--airspace-block", optarg, 10, 100000, &block))
        return 2;
      ex.block_m = (double)block;
      break;
    case 'n':
      if (cli_parse_long("--samples", optarg, FP_SAMPLES_MIN, FP_SAMPLES_MAX, &samples))
        return 2;
      break;
    case 'S':
      if (cli_parse_long("--seed", optarg, 0, 2147483647, &seed))
        return 2;
      break;
    case 't':
      if (cli_parse_long("--threads", optarg, 1, 16, &threads))
        return 2;
      break;
    case 's':
      if (cli_parse_sampler(optarg, &sampler))
        return 2;
      sampler_set = true;
      break;
    case 'h': printf("%s", usage_text); return 0;
    default: fprintf(stderr, "%s", usage_text); return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "predictor offline: unexpected argument '%s'\n", argv[optind]);
    return 2;
  }
  if (!out && !cli_exports_any(&ex)) {
    fprintf(stderr, "predictor offline: --out FILE.json is required, or an export (--geojson, "
            "--kml, --airspace, --plot)\n%s", usage_text);
    return 2;
  }
  /* before any computation: nothing printed, nothing written */
  if ((out && cli_check_out("--out", out) != 0) || cli_exports_check(&ex) != 0)
    return 1;
  static mission_t m;
  static traj_scenario_t s;
  if (cli_mission_load(&mo, &m, &s) != 0)
    return 1;
  cli_apply_adaptive(&m, &adapt);
  if (samples > 0)
    m.pipeline.samples = (int)samples; /* so that the mission's checks see it */
  int rc = 1;
  fp_error_t err;
  pipe_t *p = NULL;
  /* the options' adaptive settings against the mission's */
  if (cli_check_adaptive(&m, &adapt, samples) != 0) {
    rc = 2;
    goto done;
  }
  if (mission_validate(&m, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    rc = 2;
    goto done;
  }
  pipe_request_t rq = pipe_request_from_mission(&m);
  if (samples > 0)
    rq.samples = (int)samples;
  if (sampler_set)
    rq.sampler = sampler;
  if (seed >= 0)
    rq.seed = (unsigned long)seed;
  int cap = rq.samples;
  if (rq.target_rel_ci > 0.0) {
    if (rq.max_samples == 0)
      rq.max_samples = rq.samples > 20000 ? rq.samples : 20000;
    cap = rq.max_samples;
  }
  int nthreads = threads > 0 ? (int)threads : m.pipeline.threads;
  p = pipe_create(&s, &m, cap, nthreads, &err);
  const pipe_result_t *r = NULL;
  if (!p || pipe_compute(p, &rq, &r, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    goto done;
  }
  cli_print_mission(&m, &s);
  print_pipelines(r, rq.coverage_probability);
  cli_print_adaptive(r);
  printf("\n");
  rc = out ? write_json(out, r) : 0;
  if (rc == 0 && out)
    printf("wrote %s\n", out);
  if (rc == 0) {
    double t0 = now_s();
    rc = cli_exports_write(&ex, p, r, &m);
    if (rc == 0 && cli_exports_any(&ex))
      printf("exports written in %.1f ms\n", (now_s() - t0) * 1e3);
  }
done:
  pipe_destroy(p);
  traj_scenario_destroy(&s);
  return rc;
}
