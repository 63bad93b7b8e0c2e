/*
 * fp_jitter_study: where the boundary's jitter between consecutive
 * re-predictions comes from (docs/model.md, "Why the boundary moves").
 *
 *   fp_jitter_study [BODY] [T0] [T1] [STEP]
 *
 * The simulated truth of the default mission (traj/sim_descent.h: drawn off
 * the model, as `predictor bench --learn`) is tracked at 1 Hz with the
 * demo's errors (30 m, 0.5 m/s, seeded); body BODY (capsule, cover or
 * drogue; default capsule) is re-predicted from its track every STEP s
 * (default 1) from T0 to T1 s after deployment (default 60 to 330), as
 * `predictor run` re-predicts it (tracking_fill_request, pipe_compute), and
 * again with one thing changed at a time:
 *   as live             the live request
 *   learning off        rq.learn.on = false: the track only restarts the state
 *   wind ratio held     the learned wind sigma ratio kept from one learned
 *                       window to the next (the windows are what is learned)
 *   seed per update     another pipeline.seed for every re-prediction: no
 *                       common random numbers
 *   1 m east            the live request with its start 1 m east, against
 *                       the live one at the same time
 * Per variant, at the working altitude (route.working_h_agl_m): over pairs
 * of consecutive re-predictions, the change of the envelope radius and of
 * the 0.97 containment radius and the move of the centre; over triples the
 * jitter (a radius against the midpoint of its neighbours: what the steady
 * narrowing leaves); median, p90 (nearest rank) and max, m.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/text.h"
#include "traj/pipeline.h"
#include "traj/sim_descent.h"
#include "traj/tracking.h"

static const char *usage_text =
    "usage: fp_jitter_study [BODY] [T0] [T1] [STEP]\n"
    "  body BODY (default capsule) of the default mission re-predicted every STEP s\n"
    "  (default 1) from T0 to T1 s (default 60 to 330) of a simulated track, as live, with\n"
    "  the learning off, the learned wind ratio held between windows, another seed per\n"
    "  update, and 1 m east: the change and jitter of the radius and the centre's move\n"
    "  at the working altitude (docs/model.md, \"Why the boundary moves\")\n";

enum { V_LIVE, V_NOLEARN, V_HOLD, V_RESEED, V_SHIFT, V_COUNT };
static const char *const vname[V_COUNT] = { "as live", "learning off", "wind ratio held",
                                            "seed per update", "1 m east" };

typedef struct series {
  size_t n;
  double *env, *c97, *e, *no;
} series_t;

static double number(const char *arg, const char *what, double lo, double hi)
{
  double v;
  if (!fp_parse_double(arg, lo, hi, &v)) {
    fprintf(stderr, "fp_jitter_study: %s '%s' is not a number in [%g, %g]\n%s", what, arg, lo,
            hi, usage_text);
    exit(2);
  }
  return v;
}

static int cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* " median p90 max" of a[0..n), sorted in place; "-" when n = 0 */
static void stats(double *a, size_t n)
{
  if (n == 0) {
    printf(" %7s %7s %7s", "-", "-", "-");
    return;
  }
  qsort(a, n, sizeof *a, cmp);
  size_t k50 = (size_t)ceil(0.5 * (double)n), k90 = (size_t)ceil(0.9 * (double)n);
  printf(" %7.1f %7.1f %7.1f", a[(k50 ? k50 : 1) - 1], a[(k90 ? k90 : 1) - 1], a[n - 1]);
}

/* The level at h, or NULL when the body's pipeline does not reach it. */
static const pipe_level_t *level_at(const pipe_result_t *r, int b, double h)
{
  for (size_t j = 0; j < r->body[b].n_levels; j++)
    if (fabs(r->body[b].level[j].h_agl_m - h) < 1e-6)
      return r->body[b].level[j].state == PIPE_LEVEL_REACHED ? &r->body[b].level[j] : NULL;
  return NULL;
}

static double c97(const pipe_level_t *l)
{
  for (int k = 0; k < l->n_containment; k++)
    if (fabs(l->containment[k].probability - 0.97) < 1e-9)
      return l->containment[k].radius_m;
  return (double)NAN;
}

static void print_row(const char *name, const series_t *s, double *tmp, bool same_time)
{
  printf("%-16s %5zu", name, s->n);
  if (same_time) { /* each a difference already: |dR|, -, |dR|, -, |dc| */
    const double *r[3] = { s->env, s->c97, s->e };
    for (int k = 0; k < 3; k++) {
      memcpy(tmp, r[k], s->n * sizeof *tmp);
      stats(tmp, s->n);
      if (k < 2)
        stats(tmp, 0);
    }
    printf("\n");
    return;
  }
  const double *r[2] = { s->env, s->c97 };
  for (int k = 0; k < 2; k++) {
    size_t m = 0;
    for (size_t i = 1; i < s->n; i++)
      tmp[m++] = fabs(r[k][i] - r[k][i - 1]);
    stats(tmp, m);
    m = 0;
    for (size_t i = 1; i + 1 < s->n; i++)
      tmp[m++] = fabs(r[k][i] - 0.5 * (r[k][i - 1] + r[k][i + 1]));
    stats(tmp, m);
  }
  size_t m = 0;
  for (size_t i = 1; i < s->n; i++)
    tmp[m++] = hypot(s->e[i] - s->e[i - 1], s->no[i] - s->no[i - 1]);
  stats(tmp, m);
  printf("\n");
}

int main(int argc, char **argv)
{
  if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
    fputs(usage_text, stdout);
    return 0;
  }
  if (argc > 5 || (argc >= 2 && argv[1][0] == '-')) {
    if (argc >= 2 && argv[1][0] == '-')
      fprintf(stderr, "fp_jitter_study: unknown option '%s'\n", argv[1]);
    fputs(usage_text, stderr);
    return 2;
  }
  const char *body = argc > 1 ? argv[1] : "capsule";
  double t0 = argc > 2 ? number(argv[2], "T0", 1.0, 3600.0) : 60.0;
  double t1 = argc > 3 ? number(argv[3], "T1", t0, 3600.0) : 330.0;
  double step = argc > 4 ? number(argv[4], "STEP", 1.0, 600.0) : 1.0;
  static mission_t m;
  static traj_scenario_t s;
  fp_error_t err;
  if (traj_scenario_load(NULL, &m, &s, &err) != FP_OK) {
    fprintf(stderr, "fp_jitter_study: %s\n", err.msg);
    return 1;
  }
  int B = traj_scenario_find_body(&s, body);
  if (B < 0) {
    fprintf(stderr, "fp_jitter_study: BODY '%s': no such body in the default mission\n%s", body,
            usage_text);
    traj_scenario_destroy(&s);
    return 2;
  }
  int rc = 1, nt = (int)floor(t1) + 2;
  double H = m.route.working_h_agl_m;
  double *buf = calloc((size_t)V_COUNT * 4 * (size_t)nt + (size_t)nt, sizeof *buf);
  const sim_descent_opts_t so = { .body = B, .last_s = nt - 1, .pos_sigma_m = 30.0,
                                  .vel_sigma_mps = 0.5, .seed = 1 };
  sim_descent_t *sd = buf ? sim_descent_create(&s, &m, &so, &err) : NULL;
  tracking_t *tr = sd ? tracking_create(TRACKING_DEFAULT_CAPACITY, &err) : NULL;
  pipe_request_t rq0 = pipe_request_from_mission(&m);
  pipe_t *p = tr ? pipe_create(&s, &m, rq0.samples, m.pipeline.threads, &err) : NULL;
  series_t ser[V_COUNT];
  if (!p) {
    fprintf(stderr, "fp_jitter_study: %s\n", !buf ? "out of memory" : err.msg);
    goto done;
  }
  for (int v = 0; v < V_COUNT; v++) {
    double *b0 = buf + (size_t)v * 4 * (size_t)nt;
    ser[v] = (series_t){ 0, b0, b0 + nt, b0 + 2 * nt, b0 + 3 * nt };
  }
  int held_windows = -1;
  double held_ratio = 1.0;
  tracking_fix_t f;
  while (sim_descent_next(sd, &f)) {
    const double k = f.t_s; /* a whole second */
    tracking_add_fix(tr, &s, B, &f, &err);
    if (k < t0 || k > t1 || fmod(k - t0, step) != 0.0)
      continue;
    pipe_request_t live = rq0;
    if (tracking_fill_request(tr, &s, &m, B, &live, &err) != FP_OK)
      goto fail;
    const tracking_learned_t *L = tracking_learned(tr, B);
    if (L->windows != held_windows) {
      held_windows = L->windows;
      held_ratio = live.learn.wind_ratio;
    }
    const pipe_level_t *base = NULL;
    pipe_level_t keep;
    for (int v = 0; v < V_COUNT; v++) {
      pipe_request_t q = live;
      if (v == V_NOLEARN)
        q.learn.on = false;
      if (v == V_HOLD && q.learn.on)
        q.learn.wind_ratio = held_ratio;
      if (v == V_RESEED)
        q.seed = live.seed + 1000u + (unsigned long)k;
      if (v == V_SHIFT)
        q.track_y[0] += 1.0;
      const pipe_result_t *r;
      if (pipe_compute(p, &q, &r, &err) != FP_OK)
        goto fail;
      const pipe_level_t *l = level_at(r, B, H);
      if (v == V_LIVE && l) {
        keep = *l;
        base = &keep;
      }
      if (!l || (v == V_SHIFT && !base))
        continue;
      series_t *se = &ser[v];
      if (v == V_SHIFT) { /* against the live one at the same time */
        se->env[se->n] = fabs(l->radius_m - base->radius_m);
        se->c97[se->n] = fabs(c97(l) - c97(base));
        se->e[se->n] = hypot(l->east_m - base->east_m, l->north_m - base->north_m);
        se->n++;
        continue;
      }
      se->env[se->n] = l->radius_m;
      se->c97[se->n] = c97(l);
      se->e[se->n] = l->east_m;
      se->no[se->n] = l->north_m;
      se->n++;
    }
  }
  printf("fp_jitter_study: %s re-predicted every %g s from %g to %g s of a simulated track "
         "(fixes 30 m, 0.5 m/s), at %.0f m above the site (%d samples, seed %lu)\n",
         body, step, t0, t1, H, rq0.samples, rq0.seed);
  printf("%-16s %5s %23s %23s %23s %23s %23s\n", "", "", "envelope |dR|", "envelope jitter",
         "0.97 radius |dR|", "0.97 jitter", "centre move");
  printf("%-16s %5s", "variant", "n");
  for (int k = 0; k < 5; k++)
    printf(" %7s %7s %7s", "median", "p90", "max");
  printf("\n");
  for (int v = 0; v < V_COUNT; v++)
    print_row(vname[v], &ser[v], buf + (size_t)V_COUNT * 4 * (size_t)nt, v == V_SHIFT);
  printf("(1 m east: its difference to the live re-prediction at the same time; the centre's "
         "is the start's 1 m)\n");
  rc = 0;
  goto done;
fail:
  fprintf(stderr, "fp_jitter_study: %s\n", err.msg);
done:
  pipe_destroy(p);
  tracking_destroy(tr);
  sim_descent_destroy(sd);
  free(buf);
  traj_scenario_destroy(&s);
  return rc;
}
