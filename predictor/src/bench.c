/*
 * `predictor bench`: cost of one trajectory per body (median over repeated
 * runs, wall clock) and its landing error against a tight-tolerance
 * reference integration of the same body from the same initial state.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdbool.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "fp/clock.h"
#include "fp/text.h"
#include "traj/nominal.h"
#include "traj/pipeline.h"
#include "traj/sampler.h"
#include "traj/sim_descent.h"
#include "traj/tracking.h"
#include "traj/uncertainty.h"

static double now_us(void)
{
  return fp_mono_s() * 1e6;
}

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The timed loop, a function of its own so that
 * `valgrind --tool=callgrind --toggle-collect=bench_body` counts only it. */
__attribute__((noinline)) fp_status_t bench_body(traj_integrator_t *it,
                                                 const traj_scenario_t *s, int b,
                                                 const double *y0, long repeat,
                                                 double *times, traj_result_t *res,
                                                 fp_error_t *err);
fp_status_t bench_body(traj_integrator_t *it, const traj_scenario_t *s, int b,
                       const double *y0, long repeat, double *times, traj_result_t *res,
                       fp_error_t *err)
{
  for (long r = 0; r < repeat; r++) {
    double t1 = now_us();
    fp_status_t rc = traj_integrate(it, s, b, s->body[b].t_first_s, 1, y0, NULL, res, NULL,
                                    err);
    if (rc != FP_OK)
      return rc;
    times[r] = now_us() - t1;
  }
  return FP_OK;
}

/* Median wall time of full pipeline updates, and every trajectory's landing
 * error against the same samples integrated at rtol 1e-10. */
static int bench_pipeline(const mission_t *m, traj_scenario_t *s, long repeat, int threads)
{
  fp_error_t err;
  pipe_request_t rq = pipe_request_from_mission(m);
  static traj_scenario_t ref;
  ref = *s;
  ref.method = MISSION_METHOD_DORMAND_PRINCE; /* 5th order for the tight reference */
  ref.rtol = 1e-10;
  ref.atol_pos_m = 1e-6;
  ref.atol_vel_mps = 1e-7;
  ref.max_steps = 10000000;
  pipe_t *p = pipe_create(s, m, rq.samples, threads, &err);
  pipe_t *pr = p ? pipe_create(&ref, m, rq.samples, threads, &err) : NULL;
  double *ms = malloc((size_t)repeat * sizeof *ms);
  int rc = 1;
  const pipe_result_t *r, *rr;
  if (!p || !pr || !ms) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    goto done;
  }
  for (long k = 0; k < repeat; k++) {
    if (pipe_compute(p, &rq, &r, &err) != FP_OK) {
      fprintf(stderr, "predictor: %s\n", err.msg);
      goto done;
    }
    ms[k] = r->compute_ms;
  }
  traj_stats_t st = pipe_stats(p, -1);
  if (pipe_compute(pr, &rq, &rr, &err) != FP_OK) {
    fprintf(stderr, "predictor: reference: %s\n", err.msg);
    goto done;
  }
  qsort(ms, (size_t)repeat, sizeof *ms, cmp_double);
  cli_print_mission(m, s);
  printf("\nFull update: %d samples per body (%s, estimator %s) plus the orthogonal design, "
         "%d bodies, %d threads\n", r->samples, samp_name(rq.sampler), unc_method_name(rq.method),
         r->n_bodies, threads);
  printf("  wall time: median %.1f ms over %ld updates (min %.1f, max %.1f)\n",
         ms[repeat / 2], repeat, ms[0], ms[repeat - 1]);
  printf("  work per update: %ld integrator steps, %ld sample right-hand sides\n", st.steps,
         st.rhs_evals);
  printf("  landing error of every trajectory against rtol 1e-10:\n");
  for (int b = 0; b < s->n_bodies; b++) {
    pipe_samples_t a = pipe_get_samples(p, b), c = pipe_get_samples(pr, b);
    double worst = 0.0, worst_t = 0.0;
    for (size_t i = 0; i < a.n; i++) {
      worst = fmax(worst, hypot(a.land_e[i] - c.land_e[i], a.land_n[i] - c.land_n[i]));
      worst_t = fmax(worst_t, fabs(a.land_t[i] - c.land_t[i]));
    }
    traj_stats_t sb = pipe_stats(p, b);
    printf("    %-10s worst %.3f m, %.4f s over %zu trajectories (%ld steps, %ld RHS)\n",
           s->body[b].name, worst, worst_t, a.n, sb.steps, sb.rhs_evals);
  }
  rc = 0;
done:
  free(ms);
  pipe_destroy(p);
  pipe_destroy(pr);
  return rc;
}

/* The live update that learns from a new track: the request from the
 * body's history (traj/tracking.h) and the re-prediction, a function of its
 * own so that `valgrind --tool=callgrind --toggle-collect=bench_learn_update`
 * counts only it. */
__attribute__((noinline)) fp_status_t bench_learn_update(tracking_t *tr,
                                                         const traj_scenario_t *s,
                                                         const mission_t *m, pipe_t *p,
                                                         pipe_request_t *rq,
                                                         const pipe_result_t **r,
                                                         fp_error_t *err);
fp_status_t bench_learn_update(tracking_t *tr, const traj_scenario_t *s, const mission_t *m,
                               pipe_t *p, pipe_request_t *rq, const pipe_result_t **r,
                               fp_error_t *err)
{
  fp_status_t rc = tracking_fill_request(tr, s, m, 0, rq, err);
  return rc != FP_OK ? rc : pipe_compute(p, rq, r, err);
}

/* One live learning update of the capsule, on one thread, from the
 * simulated track (traj/sim_descent.h: a truth drawn off the model, 1 Hz
 * fixes with 10 m, 0.5 m/s seeded noise) up to t_track s after deployment. */
static int bench_learn(const mission_t *m, traj_scenario_t *s, double t_track)
{
  fp_error_t err;
  int rc = 1;
  const sim_descent_opts_t so = { .body = 0, .last_s = (int)floor(t_track),
                                  .pos_sigma_m = 10.0, .vel_sigma_mps = 0.5, .seed = 1 };
  sim_descent_t *sd = sim_descent_create(s, m, &so, &err);
  tracking_t *tr = sd ? tracking_create(TRACKING_DEFAULT_CAPACITY, &err) : NULL;
  pipe_request_t rq = pipe_request_from_mission(m);
  pipe_t *p = tr ? pipe_create(s, m, rq.samples, 1, &err) : NULL;
  if (!p) {
    fprintf(stderr, "predictor bench: %s\n", err.msg);
    goto done;
  }
  int fed = 0;
  tracking_fix_t f;
  while (sim_descent_next(sd, &f))
    fed += tracking_add_fix(tr, s, 0, &f, &err) == TRACKING_ACCEPTED;
  const pipe_result_t *r;
  double t0 = now_us();
  if (bench_learn_update(tr, s, m, p, &rq, &r, &err) != FP_OK) {
    fprintf(stderr, "predictor bench: %s\n", err.msg);
    goto done;
  }
  double t_learn = (now_us() - t0) / 1e3;
  const tracking_learned_t *L = tracking_learned(tr, 0);
  pipe_request_t prior = rq;
  prior.learn.on = false;
  t0 = now_us();
  if (pipe_compute(p, &prior, &r, &err) != FP_OK) {
    fprintf(stderr, "predictor bench: %s\n", err.msg);
    goto done;
  }
  double t_prior = (now_us() - t0) / 1e3;
  printf("learning update of %s from a track at %.0f s (%d fixes, %d windows): rate factor "
         "%.3f (sigma %.3f), wind error %+.2f %+.2f m/s (sigma %.2f), ratio %.2f; %.1f ms, "
         "the same re-prediction without learning %.1f ms (%d samples, 1 thread)\n",
         s->body[0].name, t_track, fed, L->windows, L->rate_factor, L->rate_sigma,
         L->wind_east_mps, L->wind_north_mps, L->wind_sigma_mps, L->wind_ratio, t_learn,
         t_prior, rq.samples);
  rc = 0;
done:
  pipe_destroy(p);
  tracking_destroy(tr);
  sim_descent_destroy(sd);
  return rc;
}

int cmd_bench(int argc, char **argv)
{
  static const struct option opts[] = {
    { "config", required_argument, NULL, 'c' },
    { "repeat", required_argument, NULL, 'r' },
    { "body", required_argument, NULL, 'b' },
    { "pipeline", no_argument, NULL, 'p' },
    { "method", required_argument, NULL, 'm' },
    { "learn", required_argument, NULL, 'L' },
    { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  cli_mission_opts_t mo = CLI_MISSION_UNSET;
  const char *only = NULL;
  bool pipeline = false;
  double learn_t = NAN;
  long repeat = 200;
  int c;
  optind = 1;
  while ((c = cli_next_option(argc, argv, "c:r:b:pm:L:h", opts, &mo)) != -1) {
    switch (c) {
    case CLI_BAD_VALUE: return 2;
    case 'b': only = optarg; break;
    case 'p': pipeline = true; break;
    case 'L':
      if (!fp_parse_double(optarg, 20.0, 3600.0, &learn_t)) {
        fprintf(stderr, "predictor bench: --learn %s: expected 20 to 3600 seconds\n", optarg);
        return 2;
      }
      break;
    case 'r':
      if (!fp_parse_long(optarg, 1, 1000000, &repeat)) {
        fprintf(stderr, "predictor bench: --repeat %s: expected 1 to 1000000\n", optarg);
        return 2;
      }
      break;
    case 'h':
      printf("usage: predictor bench [--config FILE] [--repeat N] [--body NAME |\n"
             "                       --pipeline [--method f0|paper] | --learn SECONDS]\n");
      return 0;
    default:
      fprintf(stderr, "usage: predictor bench [--config FILE] [--repeat N] [--body NAME |\n"
              "                       --pipeline [--method f0|paper] | --learn SECONDS]\n");
      return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "predictor bench: unexpected argument '%s'\n", argv[optind]);
    return 2;
  }
  static mission_t m;
  static traj_scenario_t s, ref;
  if (cli_mission_load(&mo, &m, &s) != 0)
    return 1;
  if (only && traj_scenario_find_body(&s, only) < 0) {
    fprintf(stderr, "predictor bench: --body %s: no such body in %s\n", only, m.source);
    traj_scenario_destroy(&s);
    return 2;
  }
  if (!isnan(learn_t)) {
    int lrc = bench_learn(&m, &s, learn_t);
    traj_scenario_destroy(&s);
    return lrc;
  }
  if (pipeline) {
    int prc = bench_pipeline(&m, &s, repeat > 50 ? 21 : repeat, m.pipeline.threads);
    traj_scenario_destroy(&s);
    return prc;
  }
  fp_error_t err;
  int rc = 1;
  double *times = malloc((size_t)repeat * sizeof *times);
  traj_integrator_t *it = traj_integrator_create(1, &err);
  ref = s; /* shares the air table; only tolerances differ */
  ref.method = MISSION_METHOD_DORMAND_PRINCE;
  ref.rtol = 1e-11;
  ref.atol_pos_m = 1e-7;
  ref.atol_vel_mps = 1e-8;
  ref.max_steps = 10000000;
  static traj_nominal_t nom_ref;
  if (!times || !it) {
    fprintf(stderr, "predictor: %s\n", it ? "out of memory" : err.msg);
    goto done;
  }
  if (traj_run_nominal(it, &ref, NULL, 0, &nom_ref, &err) != FP_OK) {
    fprintf(stderr, "predictor: reference run: %s\n", err.msg);
    goto done;
  }
  cli_print_mission(&m, &s);
  printf("\nOne trajectory per body, %ld runs each (median wall time); landing error "
         "against a reference at rtol 1e-11\n", repeat);
  printf("  %-10s %12s %10s %10s %14s %14s\n", "body", "us/traj", "steps", "RHS evals",
         "land err m", "land dt s");
  const traj_result_t *capsule_ref = &nom_ref.body[0].res;
  for (int b = 0; b < s.n_bodies; b++) {
    if (only && strcmp(only, s.body[b].name) != 0)
      continue;
    const double *y0 = b == 0 ? s.y0 : capsule_ref->sep_state[s.body[b].part_index];
    traj_result_t res;
    if (bench_body(it, &s, b, y0, repeat, times, &res, &err) != FP_OK) {
      fprintf(stderr, "predictor: %s\n", err.msg);
      goto done;
    }
    traj_stats_t st = traj_integrator_stats(it);
    qsort(times, (size_t)repeat, sizeof *times, cmp_double);
    const traj_result_t *rr = &nom_ref.body[b].res;
    double de = res.land[0] - rr->land[0], dn = res.land[1] - rr->land[1];
    printf("  %-10s %12.1f %10ld %10ld %14.6f %14.2e\n", s.body[b].name,
           times[repeat / 2], st.steps, st.rhs_evals, sqrt(de * de + dn * dn),
           res.t_land_s - rr->t_land_s);
  }
  rc = 0;
done:
  free(times);
  traj_integrator_destroy(it);
  traj_scenario_destroy(&s);
  return rc;
}
