/*
 * pipe_compute() on error changes none of its outputs (fp/status.h): the
 * result an earlier call handed out stays as it was, byte for byte, and
 * *out is not written.  Two failures: a bad input (a track state that is
 * not a number: the integrator refuses the batch) and an integrator failure
 * injected after the first batch has been summarised (an adaptive run whose
 * second batch fails: traj_integrate() is wrapped at link time, -Wl,--wrap,
 * tests/unit/CMakeLists.txt), the path on which the old code had already
 * overwritten the result.
 */
#include "harness.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "traj/pipeline.h"

/* traj_integrate()'s parameters (traj/descent.h), for the wrapper */
#define INTEGRATE_PARAMS                                                                  \
  traj_integrator_t *it, const traj_scenario_t *s, int body, double t0, size_t n,        \
      const double *y0, const traj_sample_t *smp, traj_result_t *res,                    \
      const traj_levels_t *levels, fp_error_t *err

fp_status_t __real_traj_integrate(INTEGRATE_PARAMS);
fp_status_t __wrap_traj_integrate(INTEGRATE_PARAMS);

static atomic_int calls, fail_at; /* fail_at: the call (1-based) that fails, 0 none */

fp_status_t __wrap_traj_integrate(INTEGRATE_PARAMS)
{
  int k = atomic_fetch_add(&calls, 1) + 1;
  if (k == atomic_load(&fail_at))
    return fp_fail(err, FP_ERR_INTEGRATOR, "injected integrator failure (call %d)", k);
  return __real_traj_integrate(it, s, body, t0, n, y0, smp, res, levels, err);
}

static mission_t mis;
static traj_scenario_t sc;

/* A deep copy of a result: the struct and every computed body's levels. */
typedef struct snap {
  pipe_result_t r;
  pipe_level_t *lev[TRAJ_MAX_BODIES];
} snap_t;

static void take(snap_t *sn, const pipe_result_t *r)
{
  sn->r = *r;
  for (int b = 0; b < r->n_bodies; b++) {
    sn->lev[b] = NULL;
    if (r->body[b].level) {
      sn->lev[b] = malloc(r->body[b].n_levels * sizeof(pipe_level_t));
      memcpy(sn->lev[b], r->body[b].level, r->body[b].n_levels * sizeof(pipe_level_t));
    }
  }
}

/* r is what sn holds (the level pointers too: the caller's view is unchanged) */
static bool same(const snap_t *sn, const pipe_result_t *r)
{
  if (memcmp(&sn->r, r, sizeof *r) != 0)
    return false;
  for (int b = 0; b < r->n_bodies; b++)
    if (sn->lev[b] &&
        memcmp(sn->lev[b], r->body[b].level, r->body[b].n_levels * sizeof(pipe_level_t)) != 0)
      return false;
  return true;
}

static void drop(snap_t *sn)
{
  for (int b = 0; b < sn->r.n_bodies; b++)
    free(sn->lev[b]);
}

/* The default mission's pipe and a first result of 60 samples (the one to
 * keep), with its snapshot. */
typedef struct fixture {
  pipe_request_t rq;
  const pipe_result_t *r; /* the first result, to be kept */
  snap_t sn;              /* its copy */
  pipe_t *p;
} fixture_t;

static void setup(fixture_t *fx)
{
  pipe_request_t *rq = &fx->rq;
  fp_error_t err;
  if (mission_load_builtin(&mis, &err) != FP_OK || traj_scenario_create(&sc, &mis, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
  *rq = pipe_request_from_mission(&mis);
  rq->samples = 60;
  rq->n_bodies = 1;
  fx->p = pipe_create(&sc, &mis, 400, 1, &err); /* one thread: calls counted in order */
  if (!fx->p || pipe_compute(fx->p, rq, &fx->r, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
  take(&fx->sn, fx->r);
}

static void teardown(fixture_t *fx)
{
  drop(&fx->sn);
  pipe_destroy(fx->p);
  traj_scenario_destroy(&sc);
}

TEST_CASE(a_bad_track_leaves_the_previous_result)
{
  fixture_t fx;
  setup(&fx);
  const pipe_result_t *r2;
  fp_error_t err;
  CHECK(fx.r->body[0].computed && fx.r->body[0].level[0].radius_m > 0.0);
  /* a track whose position is not a number */
  fx.rq.track_body = 0;
  fx.rq.track_t_s = 200.0;
  for (int c = 0; c < 6; c++)
    fx.rq.track_y[c] = NAN;
  fx.rq.track_pos_3sigma_m = 150.0;
  fx.rq.track_vel_3sigma_mps = 1.5;
  r2 = (const pipe_result_t *)&fx.sn; /* must stay as it is */
  CHECK(pipe_compute(fx.p, &fx.rq, &r2, &err) != FP_OK);
  CHECK(r2 == (const pipe_result_t *)&fx.sn);
  CHECK(same(&fx.sn, fx.r));
  teardown(&fx);
}

TEST_CASE(a_failed_second_batch_leaves_the_previous_result)
{
  fixture_t fx;
  setup(&fx);
  const pipe_result_t *r2;
  fp_error_t err;
  /* how many integrations a first batch of 40 takes, measured on its own */
  pipe_request_t rq40 = fx.rq;
  rq40.samples = 40;
  atomic_store(&calls, 0);
  CHECK_OK(pipe_compute(fx.p, &rq40, &r2, &err));
  int first = atomic_load(&calls);
  CHECK(first >= 1);
  /* the 60 again: deterministic, the same bytes */
  CHECK_OK(pipe_compute(fx.p, &fx.rq, &fx.r, &err));
  fx.sn.r.compute_ms = fx.r->compute_ms; /* the one figure that differs */
  CHECK(same(&fx.sn, fx.r));
  /* adaptive from 40 with an unreachable target: its second batch fails */
  fp_status_t st = pipe_request_set_target(&rq40, 1e-9, mis.decision.probability, &err);
  CHECK(st == FP_OK);
  rq40.max_samples = 400;
  rq40.time_budget_s = 0.0;
  atomic_store(&calls, 0);
  atomic_store(&fail_at, first + 1);
  r2 = NULL;
  st = pipe_compute(fx.p, &rq40, &r2, &err);
  atomic_store(&fail_at, 0);
  CHECK(st == FP_ERR_INTEGRATOR);
  CHECK(strstr(err.msg, "injected") != NULL);
  CHECK(atomic_load(&calls) == first + 1); /* it did reach the second batch */
  CHECK(r2 == NULL);
  CHECK(same(&fx.sn, fx.r));
  /* and the pipe still works */
  CHECK_OK(pipe_compute(fx.p, &fx.rq, &r2, &err));
  CHECK(r2->samples == 60);
  teardown(&fx);
}
