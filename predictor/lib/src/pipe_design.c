/*
 * Flight pipelines (traj/pipeline.h), Zou 2024 section 2 step 2: the
 * orthogonal design.  The 12 runs of L12(2^11) (level 1 = -3 sigma, 2 =
 * +3 sigma) ride in the sampled set's batch; range analysis of their
 * landing distance from the expected landing point and of their landing
 * time gives each body its max-deviation and latest-landing schemes,
 * integrated in a second, small batch and kept after the sampled set
 * ("These two trajectories join the N-2 Halton ones").
 */
#include <math.h>
#include <string.h>

#include "pipe_internal.h"
#include "traj/uncertainty.h"

void pipe_design_runs(pipe_t *p, size_t ns, int a[OD_RUNS][OD_COLS])
{
  od_l12(a); /* step 2: the standard orthogonal array L12(2^11) */
  for (int r = 0; r < OD_RUNS; r++) {
    double dev[MF_COUNT];
    unc_from_levels(&p->unc_run, a[r], dev);
    pipe_prepare(p, ns + (size_t)r, dev, unc_log_density(&p->unc_run, dev));
  }
}

void pipe_design_keep_runs(pipe_t *p, size_t ns)
{
  for (int b = 0; b < p->result.n_bodies; b++)
    for (int r = 0; p->run[b] && r < OD_RUNS; r++) {
      const body_store_t *st = &p->st[b];
      p->od_land[b][r][0] = st->land_t[ns + (size_t)r];
      p->od_land[b][r][1] = st->land_e[ns + (size_t)r];
      p->od_land[b][r][2] = st->land_n[ns + (size_t)r];
    }
}

fp_status_t pipe_design_schemes(pipe_t *p, const pipe_request_t *rq, size_t ns, double lmax,
                                int a[OD_RUNS][OD_COLS], fp_error_t *err)
{
  pipe_result_t *res = &p->result;
  int nbod = res->n_bodies;
  /* Range analysis per body; its two schemes go to y0[2b], y0[2b + 1]. */
  double scheme_dev[2 * TRAJ_MAX_BODIES][MF_COUNT];
  for (int b = 0; b < nbod; b++) {
    pipe_body_t *pb = &res->body[b];
    if (!p->run[b]) {
      /* keep the schemes' slots aligned: reuse the nominal point */
      memset(scheme_dev[2 * b], 0, sizeof scheme_dev[2 * b]);
      memset(scheme_dev[2 * b + 1], 0, sizeof scheme_dev[2 * b + 1]);
      continue;
    }
    double dist[OD_RUNS], tl[OD_RUNS], mean[OD_COLS][2];
    for (int r = 0; r < OD_RUNS; r++) {
      /* step 2's indicators: landing distance from the eq. (16) expected
       * landing point, and landing time */
      dist[r] = hypot(p->od_land[b][r][1] - pb->exp_land_east_m,
                      p->od_land[b][r][2] - pb->exp_land_north_m);
      tl[r] = p->od_land[b][r][0];
      pb->od_run_distance_m[r] = dist[r];
    }
    od_range_analysis((const int(*)[OD_COLS])a, dist, mean, pb->od_range_dev_m,
                      pb->od_max_dev_levels);
    od_range_analysis((const int(*)[OD_COLS])a, tl, mean, pb->od_range_time_s,
                      pb->od_latest_levels);
    pb->od_done = true;
    unc_from_levels(&p->unc_run, pb->od_max_dev_levels, scheme_dev[2 * b]);
    unc_from_levels(&p->unc_run, pb->od_latest_levels, scheme_dev[2 * b + 1]);
  }
  size_t nsch = 2 * (size_t)nbod;
  for (size_t k = 0; k < nsch; k++)
    pipe_prepare(p, ns + k, scheme_dev[k], unc_log_density(&p->unc_run, scheme_dev[k]));
  memmove(p->y0, p->y0 + 6 * ns, 6 * nsch * sizeof(double));
  memmove(p->smp, p->smp + ns, nsch * sizeof(traj_sample_t));
  fp_status_t rc = pipe_run_batch(p, nsch, ns, true, err);
  if (rc != FP_OK)
    return rc;
  /* Keep body b's own two schemes at ns, ns + 1 of its store, weighted
   * by f_0 at their corners (tiny: they bound, they do not average):
   * relative to the largest sampled f_0 for the box, whose weights are
   * f_0; relative to f_0 at the centre for "f0", whose weights are 1. */
  size_t L = p->n_levels;
  double lref = lmax;
  if (rq->method != MISSION_ESTIMATOR_PAPER) {
    double centre[MF_COUNT] = { 0 };
    lref = unc_log_density(&p->unc_run, centre);
  }
  for (int b = 0; b < nbod; b++) {
    body_store_t *st = &p->st[b];
    if (!p->run[b])
      continue;
    for (size_t k = 0; k < 2; k++) {
      size_t from = ns + 2 * (size_t)b + k, to = ns + k;
      st->weight[to] = exp(p->logw[from] - lref);
      st->land_t[to] = st->land_t[from];
      st->land_e[to] = st->land_e[from];
      st->land_n[to] = st->land_n[from];
      memmove(st->lev_t + to * L, st->lev_t + from * L, L * sizeof(double));
      memmove(st->lev_e + to * L, st->lev_e + from * L, L * sizeof(double));
      memmove(st->lev_n + to * L, st->lev_n + from * L, L * sizeof(double));
    }
  }
  for (int b = 0; b < nbod; b++)
    if (p->run[b])
      res->body[b].od_scheme_distance_m =
        hypot(p->st[b].land_e[ns] - res->body[b].exp_land_east_m,
              p->st[b].land_n[ns] - res->body[b].exp_land_north_m);
  return FP_OK;
}
