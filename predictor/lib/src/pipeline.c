/*
 * Flight-pipeline computation (see traj/pipeline.h): set-up and the
 * sequence of Zou 2024 section 2's steps.  The steps live in their own
 * files (pipe_internal.h lists them): batches and threads in pipe_batch.c,
 * eq. (16) in pipe_stats.c, the orthogonal design in pipe_design.c, the
 * levels' crossings and containment in pipe_crossings.c.
 */
#define _POSIX_C_SOURCE 200809L
#include "traj/pipeline.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/clock.h"
#include "fp/text.h"
#include "pipe_internal.h"
#include "traj/circle.h"
#include "traj/sampler.h"
#include "traj/uncertainty.h"

pipe_request_t pipe_request_from_mission(const mission_t *m)
{
  pipe_request_t r = { m->pipeline.samples, m->pipeline.sampler,
                       (unsigned long)m->pipeline.seed, m->pipeline.rqmc_replicates, true,
                       m->pipeline.coverage_probability, 0, -1, 0.0,
                       { 0, 0, 0, 0, 0, 0 }, 0.0, 0.0, m->pipeline.method, 0, { 0 },
                       0.0, 0.0, 0.0, 0.0, 0, 0.0, 0.0, 0u,
                       m->pipeline.containment_control, { 0 } };
  int nc = m->pipeline.n_containment;
  r.n_containment = nc < 0 ? 0 : nc > MISSION_MAX_CONTAINMENT ? MISSION_MAX_CONTAINMENT : nc;
  memcpy(r.containment_p, m->pipeline.containment_p, (size_t)r.n_containment * sizeof(double));
  r.target_probability = m->pipeline.target_probability;
  r.target_h_agl_m = m->route.working_h_agl_m;
  r.time_budget_s = m->pipeline.time_budget_s > 0.0 ? m->pipeline.time_budget_s : 0.0;
  r.max_samples = m->pipeline.max_samples; /* 0: the pipe_t's capacity */
  r.tail_fraction = m->pipeline.tail_fraction;
  r.tail_widen = m->pipeline.tail_widen;
  r.tail_factors = PIPE_TAIL_FACTORS;
  if (m->pipeline.target_rel_ci > 0.0) {
    pipe_request_t t = r;
    /* a mission_t is valid (mission.h): only a full containment list can refuse */
    if (pipe_request_set_target(&t, m->pipeline.target_rel_ci, m->pipeline.target_probability,
                                NULL) == FP_OK)
      r = t;
  }
  return r;
}

fp_status_t pipe_request_set_target(pipe_request_t *rq, double x, double p, fp_error_t *err)
{
  if (!(x > 0.0))
    return fp_fail(err, FP_ERR_ARG, "target relative half-width %g is not positive", x);
  if (!(p > 0.0 && p < 1.0))
    return fp_fail(err, FP_ERR_ARG, "target probability %g is outside (0, 1)", p);
  int n = rq->n_containment, k = 0;
  while (k < n && rq->containment_p[k] < p)
    k++;
  if (k == n || rq->containment_p[k] != p) {
    if (n >= MISSION_MAX_CONTAINMENT)
      return fp_fail(err, FP_ERR_ARG, "target probability %g: the %d containment "
                     "probabilities are already the most there can be", p, n);
    memmove(rq->containment_p + k + 1, rq->containment_p + k, (size_t)(n - k) * sizeof(double));
    rq->containment_p[k] = p;
    rq->n_containment = n + 1;
  }
  rq->target_rel_ci = x;
  rq->target_probability = p;
  return FP_OK;
}

const char *pipe_stop_name(pipe_stop_t s)
{
  switch (s) {
  case PIPE_STOP_FIXED: return "fixed";
  case PIPE_STOP_TARGET_MET: return "target_met";
  case PIPE_STOP_TIME_BUDGET: return "time_budget";
  case PIPE_STOP_CAPACITY: return "capacity";
  }
  return "?";
}

void pipe_destroy(pipe_t *p)
{
  if (!p)
    return;
  free(p->learn_air);
  for (int t = 0; t < PIPE_MAX_THREADS; t++) {
    traj_integrator_destroy(p->integ[t]);
    traj_integrator_destroy(p->integ_small[t]);
    free(p->ysep[t]);
    free(p->smp_part[t]);
    free(p->res_buf[t]);
    free(p->lev_buf[t]);
  }
  for (int b = 0; b < TRAJ_MAX_BODIES; b++) {
    body_store_t *st = &p->st[b];
    free(st->weight);
    free(st->land_t);
    free(st->land_e);
    free(st->land_n);
    free(st->lev_t);
    free(st->lev_e);
    free(st->lev_n);
    free(st->res);
  }
  free(p->h);
  free(p->y0);
  free(p->smp);
  free(p->logw);
  free(p->weight);
  free(p->lratio);
  free(p->tail);
  free(p->x);
  free(p->dev);
  free(p->cv.zs);
  free(p->cv.proj);
  free(p->cv.zm);
  free(p->cv.vm);
  for (int t = 0; t < PIPE_MAX_THREADS; t++) {
    free(p->ls[t].scratch);
    free(p->ls[t].iscratch);
    free(p->ls[t].px);
    free(p->ls[t].py);
    free(p->ls[t].pw);
    struct pipe_control_scratch *c = &p->ls[t].cv;
    double *cv[] = { c->d, c->s, c->ue, c->un, c->me, c->bins };
    for (size_t k = 0; k < sizeof cv / sizeof cv[0]; k++)
      free(cv[k]);
  }
  free(p->levels);
  free(p->kept_levels);
  free(p);
}

pipe_t *pipe_create(const traj_scenario_t *s, const mission_t *m, int max_samples, int threads,
                    fp_error_t *err)
{
  if (max_samples < 3 || threads < 1 || threads > PIPE_MAX_THREADS) {
    fp_fail(err, FP_ERR_ARG, "pipe_create: %d samples, %d threads", max_samples, threads);
    return NULL;
  }
  pipe_t *p = calloc(1, sizeof *p);
  if (!p) {
    fp_fail(err, FP_ERR_NOMEM, "pipe_create: out of memory");
    return NULL;
  }
  p->s = p->s_base = s;
  unc_init(&p->unc, m);
  p->learn_air = malloc((s->air.n ? s->air.n : 1) * sizeof *p->learn_air);
  if (!p->learn_air) {
    free(p);
    fp_fail(err, FP_ERR_NOMEM, "pipe_create: out of memory");
    return NULL;
  }
  /* Room for the sampled set plus the 12 design runs and 2 schemes per body. */
  size_t ms = (size_t)max_samples + OD_RUNS + 2 * TRAJ_MAX_BODIES;
  p->max_samples = max_samples;
  p->threads = threads;
  p->chunk = (ms + (size_t)threads - 1) / (size_t)threads;
  /* One level above the highest start (the deployment altitude's 3-sigma
   * deviation above it), so that the top level is not reached and the
   * pipeline covers every height a body can be at. */
  double top = traj_height_agl(s, s->y0) + m->three_sigma[MF_ALTITUDE];
  p->n_levels = (size_t)floor(top / m->pipeline.level_step_m) + 2;
  if (!(top > 0.0) || p->n_levels > MISSION_MAX_LEVELS) {
    fp_fail(err, FP_ERR_RANGE, "%s: %.0f m from the deployment point to the site in steps of "
            "pipeline.level_step_m = %g m need %zu levels, at most %d", m->source, top,
            m->pipeline.level_step_m, p->n_levels, MISSION_MAX_LEVELS);
    free(p->learn_air);
    free(p);
    return NULL;
  }
  bool ok = true, err_set = false; /* err_set: *err already says why */
  p->h = malloc(p->n_levels * sizeof *p->h);
  ok = ok && p->h;
  for (size_t j = 0; ok && j < p->n_levels; j++)
    p->h[j] = (double)j * m->pipeline.level_step_m;
  for (int t = 0; ok && t < threads; t++) {
    p->res_buf[t] = malloc(p->chunk * sizeof(traj_result_t));
    p->lev_buf[t] = malloc(3 * p->chunk * p->n_levels * sizeof(double));
    ok = p->res_buf[t] && p->lev_buf[t];
    if (!ok)
      break;
    p->integ[t] = traj_integrator_create(p->chunk, err);
    if (p->integ[t])
      p->integ_small[t] = traj_integrator_create(2 * TRAJ_MAX_BODIES, err);
    /* the integrator said why in *err; every other failure is memory */
    err_set = !p->integ[t] || !p->integ_small[t];
    p->ysep[t] = malloc(6 * p->chunk * sizeof(double));
    p->smp_part[t] = malloc(p->chunk * sizeof(traj_sample_t));
    ok = p->integ[t] && p->integ_small[t] && p->ysep[t] && p->smp_part[t];
  }
  size_t L = p->n_levels;
  for (int b = 0; ok && b < s->n_bodies; b++) {
    body_store_t *st = &p->st[b];
    st->weight = malloc(ms * sizeof(double));
    st->land_t = malloc(ms * sizeof(double));
    st->land_e = malloc(ms * sizeof(double));
    st->land_n = malloc(ms * sizeof(double));
    st->lev_t = malloc(ms * L * sizeof(double));
    st->lev_e = malloc(ms * L * sizeof(double));
    st->lev_n = malloc(ms * L * sizeof(double));
    st->res = malloc(ms * sizeof(traj_result_t));
    ok = st->weight && st->land_t && st->land_e && st->land_n && st->lev_t && st->lev_e && st->lev_n &&
         st->res;
  }
  if (ok) {
    p->y0 = malloc(6 * ms * sizeof(double));
    p->smp = malloc(ms * sizeof(traj_sample_t));
    p->logw = malloc(ms * sizeof(double));
    p->weight = malloc(ms * sizeof(double));
    p->lratio = malloc(ms * sizeof(double));
    p->tail = malloc(ms);
    p->x = malloc(ms * MF_COUNT * sizeof(double));
    p->dev = malloc(ms * MF_COUNT * sizeof(double));
    for (int t = 0; ok && t < threads; t++) {
      pipe_level_scratch_t *l = &p->ls[t];
      l->scratch = malloc(2 * ms * sizeof(double));
      l->iscratch = malloc(ms * sizeof(size_t));
      l->px = malloc(ms * sizeof(double));
      l->py = malloc(ms * sizeof(double));
      l->pw = malloc(ms * sizeof(double));
      struct pipe_control_scratch *c = &l->cv;
      c->d = malloc(ms * sizeof(double));
      c->s = malloc(ms * sizeof(double));
      c->ue = malloc(PIPE_CONTROL_BLOCK * sizeof(double));
      c->un = malloc(PIPE_CONTROL_BLOCK * sizeof(double));
      c->me = malloc(PIPE_CONTROL_POINTS(ms) * sizeof(double));
      c->bins = malloc(CIRCLE_CONTROL_SCRATCH(PIPE_CONTROL_BINS) * sizeof(double));
      ok = l->scratch && l->iscratch && l->px && l->py && l->pw && c->d && c->s && c->ue &&
           c->un && c->me && c->bins;
    }
    p->levels = malloc((size_t)s->n_bodies * L * sizeof(pipe_level_t));
    p->kept_levels = malloc((size_t)s->n_bodies * L * sizeof(pipe_level_t));
    p->cv.zs = malloc(ms * PIPE_CONTROL_MAX_FEATURES * sizeof(double));
    p->cv.proj = malloc(ms * (PIPE_CONTROL_MAX_FEATURES + 1) * sizeof(double));
    p->cv.zm = malloc(PIPE_CONTROL_POINTS(ms) * PIPE_CONTROL_MAX_FEATURES * sizeof(double));
    p->cv.vm = malloc(PIPE_CONTROL_POINTS(ms) * sizeof(double));
    ok = ok && p->cv.zs && p->cv.proj && p->cv.zm && p->cv.vm;
    ok = ok && p->y0 && p->smp && p->logw && p->weight && p->lratio && p->tail && p->x &&
         p->dev && p->levels && p->kept_levels;
  }
  if (!ok) {
    if (!err_set)
      fp_fail(err, FP_ERR_NOMEM, "pipe_create: out of memory for %d samples", max_samples);
    pipe_destroy(p);
    return NULL;
  }
  /* Start-up work: the control variate's cheap points for the mission's
   * own request, so that the first computation after the deployment event
   * finds them (a request with another seed or mixture draws them anew). */
  pipe_request_t rq0 = pipe_request_from_mission(m);
  int ns0 = (rq0.samples < max_samples ? rq0.samples : max_samples) -
            (rq0.orthogonal_design ? 2 : 0);
  p->unc_run = p->unc;
  if (ns0 > 0)
    pipe_control_warm(p, &rq0, (size_t)ns0);
  return p;
}

static double now_ms(void)
{
  return fp_mono_s() * 1e3;
}

/* (pipe_internal.h) */
void pipe_prepare(pipe_t *p, size_t k, const double dev[MF_COUNT], double logw)
{
  unc_apply(&p->unc_run, p->s, dev, p->y0 + 6 * k, &p->smp[k]);
  p->logw[k] = logw;
}

static bool mixture(const pipe_request_t *rq)
{
  return rq->method == MISSION_ESTIMATOR_F0 && rq->tail_fraction > 0.0;
}

/* Points [a0, a0 + n) of the sampled set (in p->x), one replicate or batch,
 * through the factors' distributions: initial states at batch positions
 * [i0 + i], log-weights at store positions a0 + i.  With the tail mixture
 * the last round(alpha n) of them follow g (docs/model.md, "Tails"). */
static void prepare_points(pipe_t *p, const pipe_request_t *rq, size_t a0, size_t n, size_t i0)
{
  int dim = p->unc_run.dim;
  bool mix = mixture(rq);
  size_t ng = mix ? (size_t)llround(rq->tail_fraction * (double)n) : 0;
  for (size_t i = 0; i < n; i++) {
    double dev[MF_COUNT], lw = 0.0;
    const double *x = p->x + (a0 + i) * (size_t)dim;
    p->tail[a0 + i] = i >= n - ng;
    if (p->tail[a0 + i])
      p->lratio[a0 + i] = unc_sample_widened(&p->unc_run, rq->tail_widen, rq->tail_factors, x, dev);
    else {
      lw = unc_sample(&p->unc_run, rq->method, x, dev);
      p->lratio[a0 + i] = mix ? unc_log_widened_ratio(&p->unc_run, rq->tail_widen, rq->tail_factors,
                                                     dev)
                                 : 0.0;
    }
    unc_apply(&p->unc_run, p->s, dev, p->y0 + 6 * (i0 + i), &p->smp[i0 + i]);
    memcpy(p->dev + (a0 + i) * MF_COUNT, dev, sizeof dev); /* for the control variate */
    p->logw[a0 + i] = lw;
  }
}

/* Every run body's weights of samples [0, ns): f_0 / q up to a common
 * factor, q the samples' density: f_0 / ((1 - alpha) f_0 + alpha g), the
 * balance heuristic with alpha the realised fraction from g, for the tail
 * mixture (recomputed whenever ns grows); exp(logw - lmax) otherwise. */
static void set_weights(pipe_t *p, const pipe_request_t *rq, size_t ns, double lmax)
{
  size_t ng = 0;
  for (size_t i = 0; i < ns; i++)
    ng += p->tail[i];
  double al = (double)ng / (double)ns;
  for (size_t i = 0; i < ns; i++)
    /* eq. (16)'s f_0^(i) as f_0 / q, q = (1 - al) f_0 + al g:
     * f_0 / q = 1 / ((1 - al) + al g / f_0) */
    p->weight[i] = mixture(rq) ? 1.0 / ((1.0 - al) + al * exp(p->lratio[i]))
                               : exp(p->logw[i] - lmax);
  for (int b = 0; b < p->s->n_bodies; b++)
    if (p->run[b])
      memcpy(p->st[b].weight, p->weight, ns * sizeof(double));
}

/* Steps 1-3 on the ns sampled trajectories integrated so far (and the
 * design's runs, kept by pipe_design_keep_runs()). */
static fp_status_t summarise(pipe_t *p, const pipe_request_t *rq, size_t ns, double lmax,
                             int a[OD_RUNS][OD_COLS], fp_error_t *err)
{
  pipe_result_t *res = &p->result;
  int nbod = res->n_bodies;
  for (int b = 0; b < nbod; b++) {
    pipe_body_t *pb = &res->body[b];
    if (!p->run[b])
      continue;
    double w;
    pipe_expectation(p, &p->st[b], SIZE_MAX, /* step 1, eq. (16) */
                     (double *const[3]){ &pb->exp_land_east_m, &pb->exp_land_north_m,
                                         &pb->exp_land_time_s },
                     (double *const[3]){ &pb->exp_land_east_se_m, &pb->exp_land_north_se_m,
                                         &pb->exp_land_time_se_s },
                     &w);
  }

  size_t ntot = ns;
  if (rq->orthogonal_design) {
    fp_status_t rc = pipe_design_schemes(p, rq, ns, lmax, a, err);
    if (rc != FP_OK)
      return rc;
    ntot = ns + 2;
  }
  p->n_total = ntot;
  p->n_sampled = ns;

  /* Step 3: per level. */
  size_t L = p->n_levels;
  for (int b = 0; b < nbod; b++) {
    pipe_body_t *pb = &res->body[b];
    if (!p->run[b])
      continue;
    pb->n_levels = L;
    pb->level = p->levels + (size_t)b * L;
    double latest = -INFINITY;
    for (size_t i = 0; i < ntot; i++)
      latest = fmax(latest, p->st[b].land_t[i]);
    pb->latest_landing_time_s = latest;
  }
  pipe_run_stats(p, ns, ntot, rq);
  res->samples = (int)ntot;
  return FP_OK;
}

/* The adaptive criterion (pipe_adaptive_t): the worst relative half-width
 * of the containment radius c at the ground and at the level nearest
 * rq->target_h_agl_m, over the computed bodies; NAN if no such level is
 * reached. */
static double criterion(const pipe_t *p, const pipe_request_t *rq, int c, int *wb, double *wh)
{
  size_t L = p->n_levels, jw = 0;
  double step = L > 1 ? p->h[1] - p->h[0] : 1.0;
  if (rq->target_h_agl_m > 0.0) {
    double q = round(rq->target_h_agl_m / step);
    jw = q >= (double)(L - 1) ? L - 1 : (size_t)q;
  }
  double worst = NAN;
  for (int b = 0; b < p->result.n_bodies; b++) {
    if (!p->run[b])
      continue;
    size_t js[2] = { 0, jw };
    for (int k = 0; k < (jw > 0 ? 2 : 1); k++) {
      const pipe_level_t *lv = &p->result.body[b].level[js[k]];
      if (lv->state != PIPE_LEVEL_REACHED || lv->n_containment <= c)
        continue;
      const pipe_containment_t *o = &lv->containment[c];
      double hw = o->no_lower || o->no_upper ? (double)INFINITY
                  : o->radius_m > 0.0        ? 0.5 * (o->radius_hi_m - o->radius_lo_m) / o->radius_m
                  : o->radius_hi_m > o->radius_lo_m ? (double)INFINITY
                                                    : 0.0;
      if (isnan(worst) || hw > worst) {
        worst = hw;
        *wb = b;
        *wh = lv->h_agl_m;
      }
    }
  }
  return worst;
}

/* Further batches until the criterion holds, the budget or the capacity
 * runs out (docs/model.md, "Adaptive sample size").  *ns grows. */
static fp_status_t adapt(pipe_t *p, const pipe_request_t *rq, samp_t *sm, int c, size_t cap,
                         double t_start, size_t *ns, double lmax, int a[OD_RUNS][OD_COLS],
                         fp_error_t *err)
{
  pipe_adaptive_t *ad = &p->result.adaptive;
  int n_od = rq->orthogonal_design ? 2 : 0;
  int dim = p->unc_run.dim;
  bool rqmc = rq->sampler == MISSION_SAMPLER_RQMC;
  size_t base = *ns;
  /* rqmc grows by whole replicates of the first batch's largest size */
  size_t unit = rqmc ? (base + (size_t)p->n_reps - 1) / (size_t)p->n_reps : 1;
  double budget_ms = rq->time_budget_s > 0.0 ? rq->time_budget_s * 1e3 : (double)INFINITY;
  *ad = (pipe_adaptive_t){ true, rq->target_rel_ci, rq->target_probability,
                           rq->time_budget_s > 0.0 ? rq->time_budget_s : (double)NAN,
                           (int)cap, NAN, -1, NAN, false, PIPE_STOP_CAPACITY, 1 };
  double t_stats = now_ms();
  for (;;) {
    double hw = criterion(p, rq, c, &ad->body, &ad->h_agl_m);
    ad->rel_half_width = hw;
    ad->met = hw <= rq->target_rel_ci; /* false for NAN */
    if (ad->met) {
      ad->stop = PIPE_STOP_TARGET_MET;
      return FP_OK;
    }
    /* the half-width falls as 1 / sqrt(n): aim 20 % past the predicted
     * need, at least half the first batch, at most doubling */
    size_t n = *ns, add = n;
    if (isfinite(hw)) {
      double need = (double)n * (hw / rq->target_rel_ci) * (hw / rq->target_rel_ci) * 1.2;
      add = need - (double)n > (double)n ? n : (size_t)(need - (double)n);
    }
    if (add < base / 2)
      add = base / 2;
    size_t room = cap - (size_t)n_od > n ? cap - (size_t)n_od - n : 0;
    if (rqmc) {
      size_t rep_room = (size_t)(PIPE_MAX_REPLICATES - p->n_reps) * unit;
      room = room < rep_room ? room : rep_room;
    }
    ad->stop = PIPE_STOP_CAPACITY;
    if (add > room)
      add = room;
    /* the time budget: the cost so far per sample (integration and
     * statistics), for the batch and its statistics */
    double t_now = now_ms(), per = (t_now - t_start) / (double)n;
    double left = budget_ms - (t_now - t_start) - 1.2 * (t_now - t_stats);
    if (isfinite(budget_ms) && (double)add * per * 1.2 > left) {
      ad->stop = PIPE_STOP_TIME_BUDGET;
      add = left > 0.0 ? (size_t)(left / (per * 1.2)) : 0;
    }
    add -= add % unit;
    if (add == 0 || dim == 0)
      return FP_OK; /* ad->stop says which limit */
    /* the batch's points: whole new replicates, or the sequence continued */
    if (rqmc) {
      for (size_t k = 0; k < add / unit; k++) {
        size_t a0 = p->rep_off[p->n_reps];
        samp_next_replicate(sm);
        samp_points(sm, unit, p->x + a0 * (size_t)dim);
        p->rep_off[++p->n_reps] = a0 + unit;
      }
    } else {
      samp_points(sm, add, p->x + n * (size_t)dim);
      p->rep_off[p->n_reps] = n + add;
    }
    if (rqmc)
      for (size_t k = 0; k < add / unit; k++)
        prepare_points(p, rq, n + k * unit, unit, k * unit);
    else
      prepare_points(p, rq, n, add, 0);
    set_weights(p, rq, n + add, lmax);
    fp_status_t rc = pipe_run_batch(p, add, n, true, err);
    if (rc != FP_OK)
      return rc;
    *ns = n + add;
    t_stats = now_ms();
    rc = summarise(p, rq, *ns, lmax, a, err);
    if (rc != FP_OK)
      return rc;
    ad->rounds++;
  }
}

/* A successful computation becomes the kept result (its levels copied, the
 * body's pointers into the kept copy). */
static void keep(pipe_t *p)
{
  size_t L = p->n_levels;
  p->kept = p->result;
  memcpy(p->kept_levels, p->levels, (size_t)p->s->n_bodies * L * sizeof *p->levels);
  for (int b = 0; b < p->kept.n_bodies; b++)
    if (p->kept.body[b].level)
      p->kept.body[b].level = p->kept_levels + (size_t)b * L;
}

fp_status_t pipe_compute(pipe_t *p, const pipe_request_t *rq, const pipe_result_t **out,
                         fp_error_t *err)
{
  double t_start = now_ms();
  /* the learned mean wind error joins the sounding's wind in a copy of
   * the air (the scenario is borrowed and shared) */
  p->s = p->s_base;
  if (rq->learn.on && (rq->learn.n_wind >= 2 || rq->learn.n_rate >= 2)) {
    const traj_scenario_t *b = p->s_base;
    p->s_learn = *b;
    p->s_learn.air.node = p->learn_air;
    for (size_t k = 0; k < b->air.n; k++) {
      double alt = b->air.alt0_m + (double)k * b->air.step_m, de, dn;
      unc_learn_wind(&rq->learn, alt - b->site_alt_msl_m, &de, &dn);
      memcpy(p->learn_air[k], b->air.node[k], sizeof p->learn_air[k]);
      p->learn_air[k][1] += de;
      p->learn_air[k][2] += dn;
      /* the descent-rate factor's height profile, carried by the density
       * (docs/model.md, "The descent-rate factor's trend") */
      if (rq->learn.n_rate >= 2)
        p->learn_air[k][0] *= exp(unc_learn_rate(&rq->learn, alt - b->site_alt_msl_m));
    }
    p->s = &p->s_learn;
  }
  const traj_scenario_t *s = p->s;
  int reps = rq->sampler == MISSION_SAMPLER_RQMC ? rq->replicates : 1;
  int n_od = rq->orthogonal_design ? 2 : 0;
  if (rq->samples < 3 || rq->samples > p->max_samples || reps < 1 ||
      reps > PIPE_MAX_REPLICATES ||
      rq->samples - n_od < reps)
    return fp_fail(err, FP_ERR_ARG, "pipeline: %d samples (at most %d, with %d replicates)",
                   rq->samples, p->max_samples, reps);
  if (rq->method != MISSION_ESTIMATOR_F0 && rq->method != MISSION_ESTIMATOR_PAPER)
    return fp_fail(err, FP_ERR_ARG, "pipeline: estimator %d is neither f0 nor paper",
                   (int)rq->method);
  if (!(rq->coverage_probability > 0.0 && rq->coverage_probability <= 1.0))
    return fp_fail(err, FP_ERR_ARG, "pipeline: coverage probability %g outside (0, 1]",
                   rq->coverage_probability);
  if (rq->n_containment < 0 || rq->n_containment > MISSION_MAX_CONTAINMENT)
    return fp_fail(err, FP_ERR_ARG, "pipeline: %d containment probabilities, at most %d",
                   rq->n_containment, MISSION_MAX_CONTAINMENT);
  for (int c = 0; c < rq->n_containment; c++)
    if (!(rq->containment_p[c] > 0.0 && rq->containment_p[c] < 1.0) ||
        (c > 0 && !(rq->containment_p[c] > rq->containment_p[c - 1])))
      return fp_fail(err, FP_ERR_ARG, "pipeline: containment probability %g (entry %d) is "
                     "outside (0, 1) or not ascending", rq->containment_p[c], c);
  if (!(rq->tail_fraction >= 0.0 && rq->tail_fraction < 1.0) ||
      (rq->tail_fraction > 0.0 && !(rq->tail_widen >= 1.0 && rq->tail_widen <= 10.0)))
    return fp_fail(err, FP_ERR_ARG, "pipeline: tail fraction %g outside [0, 1) or widening %g "
                   "outside [1, 10]", rq->tail_fraction, rq->tail_widen);
  /* adaptive: a positive target; NAN or 0 is a fixed N */
  bool adaptive = rq->target_rel_ci > 0.0;
  int c_target = -1;
  size_t cap = (size_t)p->max_samples;
  if (rq->target_rel_ci < 0.0)
    return fp_fail(err, FP_ERR_ARG, "pipeline: target relative half-width %g is negative",
                   rq->target_rel_ci);
  if (adaptive) {
    for (int c = 0; c < rq->n_containment; c++)
      if (rq->containment_p[c] == rq->target_probability)
        c_target = c;
    if (c_target < 0)
      return fp_fail(err, FP_ERR_ARG, "pipeline: target probability %g is not one of the "
                     "containment probabilities", rq->target_probability);
    if (rq->time_budget_s < 0.0)
      return fp_fail(err, FP_ERR_ARG, "pipeline: time budget %g s is negative",
                     rq->time_budget_s);
    if (rq->max_samples < 0 || rq->max_samples > p->max_samples ||
        (rq->max_samples > 0 && rq->max_samples < rq->samples))
      return fp_fail(err, FP_ERR_ARG, "pipeline: adaptive max_samples %d outside [%d, %d]",
                     rq->max_samples, rq->samples, p->max_samples);
    if (rq->max_samples > 0)
      cap = (size_t)rq->max_samples;
  }
  p->stats = (traj_stats_t){ 0, 0 };
  memset(p->body_stats, 0, sizeof p->body_stats);
  /* Which bodies, from where. */
  int nbod = s->n_bodies;
  p->unc_run = p->unc;
  p->first_body = 0;
  p->first_t0_s = 0.0;
  if (rq->track_body >= 0) {
    if (rq->track_body >= s->n_bodies || !isfinite(rq->track_t_s) ||
        rq->track_t_s < s->body[rq->track_body].t_first_s ||
        !(rq->track_pos_3sigma_m >= 0.0) || !(rq->track_vel_3sigma_mps >= 0.0))
      return fp_fail(err, FP_ERR_ARG, "pipeline: bad track request (body %d at %g s)",
                     rq->track_body, rq->track_t_s);
    p->first_body = rq->track_body;
    p->first_t0_s = rq->track_t_s;
    p->track_h0_m = traj_height_agl(s, rq->track_y);
    unc_set_track(&p->unc_run, rq->track_y, rq->track_pos_3sigma_m, rq->track_vel_3sigma_mps);
    unc_set_wind_layer(&p->unc_run, s, p->track_h0_m);
  }
  p->unc_run.learn = rq->learn;
  for (int b = 0; b < nbod; b++) {
    bool limit = rq->n_bodies > 0 && b >= rq->n_bodies;
    if (rq->track_body < 0)
      p->run[b] = !limit;
    else if (rq->track_body == 0)
      p->run[b] = !limit && (b == 0 || s->body[b].t_first_s > rq->track_t_s);
    else
      p->run[b] = b == rq->track_body;
  }
  /* Sampled set: rqmc uses `reps` replicates of Halton points (sizes
   * differing by at most one), each with its own random scrambling. */
  size_t ns = (size_t)(rq->samples - n_od);
  int dim = p->unc_run.dim;
  samp_t *sm = NULL;
  if (dim > 0) {
    fp_error_t serr; /* samp_create() fills it whenever it fails */
    sm = samp_create(rq->sampler, (unsigned)dim, rq->seed, &serr);
    if (!sm) {
      if (err)
        *err = serr;
      return serr.code;
    }
  }
  p->n_reps = reps;
  for (int r = 0; r <= reps; r++)
    p->rep_off[r] = pipe_rep_start(ns, reps, r);
  for (int r = 0; sm && r < reps; r++) {
    size_t a0 = p->rep_off[r];
    samp_next_replicate(sm);
    samp_points(sm, p->rep_off[r + 1] - a0, p->x + a0 * (size_t)dim);
  }
  for (int r = 0; r < reps; r++)
    prepare_points(p, rq, p->rep_off[r], p->rep_off[r + 1] - p->rep_off[r], p->rep_off[r]);
  double lmax = -INFINITY;
  for (size_t i = 0; i < ns; i++)
    lmax = fmax(lmax, p->logw[i]);
  set_weights(p, rq, ns, lmax);
  /* Step 2's 12 runs of L12(2^11) need no expectation to be integrated:
   * they ride in the same batch, stored after the sampled set. */
  int a[OD_RUNS][OD_COLS];
  size_t n_batch = ns;
  if (rq->orthogonal_design) {
    pipe_design_runs(p, ns, a);
    n_batch += OD_RUNS;
  }
  fp_status_t rc = pipe_run_batch(p, n_batch, 0, true, err);
  if (rc != FP_OK)
    goto done;

  pipe_result_t *res = &p->result;
  memset(res, 0, sizeof *res);
  res->n_bodies = nbod;
  res->sampler = rq->sampler;
  res->method = rq->method;
  res->track_body = rq->track_body;
  res->tail_fraction = mixture(rq) ? rq->tail_fraction : 0.0;
  res->tail_widen = mixture(rq) ? rq->tail_widen : 0.0;
  for (int b = 0; b < nbod; b++) {
    fp_strcpy(res->body[b].name, sizeof res->body[b].name, s->body[b].name);
    res->body[b].computed = p->run[b];
  }
  if (rq->orthogonal_design)
    pipe_design_keep_runs(p, ns);
  rc = summarise(p, rq, ns, lmax, a, err);
  if (rc != FP_OK)
    goto done;
  if (adaptive)
    rc = adapt(p, rq, sm, c_target, cap, t_start, &ns, lmax, a, err);
  if (rc != FP_OK)
    goto done;
  res->replicates = p->n_reps;
  res->compute_ms = now_ms() - t_start;
  keep(p);
  *out = &p->kept;
done:
  samp_destroy(sm);
  return rc;
}

pipe_samples_t pipe_get_samples(const pipe_t *p, int b)
{
  const body_store_t *st = &p->st[b];
  pipe_samples_t s = { p->n_total, p->n_levels, st->weight, st->land_t, st->land_e,
                       st->land_n, st->lev_t, st->lev_e, st->lev_n };
  return s;
}

traj_stats_t pipe_stats(const pipe_t *p, int body)
{
  return body < 0 ? p->stats : p->body_stats[body];
}
