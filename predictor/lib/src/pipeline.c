/*
 * Flight-pipeline computation (see traj/pipeline.h).
 *
 * Data layout: for body b, sample i, level j the crossing lies at
 * lev_*[b][i * L + j]; samples [0, n_sampled) come from the sampler, then
 * (with the orthogonal design) the max-deviation and latest-landing schemes
 * of that body.  Batches are split into one contiguous chunk per thread,
 * each with its own integrator (one SUNContext per thread).
 */
#define _POSIX_C_SOURCE 200809L
#include "traj/pipeline.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "traj/circle.h"
#include "traj/sampler.h"
#include "traj/uncertainty.h"

#define PIPE_MAX_THREADS 16
#define PIPE_MAX_REPLICATES 1000 /* mission.c's bound of pipeline.rqmc_replicates */
#define PIPE_RANK_CACHE 128      /* cached interval ranks per probability and thread */

typedef struct body_store {
  double *weight;                    /* f_0 / q up to a common factor; own OD schemes */
  double *land_t, *land_e, *land_n;
  double *lev_t, *lev_e, *lev_n;
  traj_result_t *res;
} body_store_t;

struct pipe {
  const traj_scenario_t *s;
  unc_model_t unc;
  int max_samples, threads;
  size_t chunk;                      /* max samples per thread */
  size_t n_levels;
  double *h;                         /* level heights */
  traj_integrator_t *integ[PIPE_MAX_THREADS];
  /* For the small scheme batch: vector operations cost the full vector
   * length whatever the number of samples, so small batches get their own. */
  traj_integrator_t *integ_small[PIPE_MAX_THREADS];
  /* Per-thread gather/scatter buffers (chunk samples): a thread integrates
   * every T-th sample of a batch, so extreme samples (the design's corners)
   * are shared out and no thread waits on the stiffest ones alone. */
  double *ysep[PIPE_MAX_THREADS];    /* 6 * chunk */
  traj_sample_t *smp_part[PIPE_MAX_THREADS];
  traj_result_t *res_buf[PIPE_MAX_THREADS];
  double *lev_buf[PIPE_MAX_THREADS]; /* 3 * chunk * n_levels */
  double *y0;                        /* 6 * max_samples */
  traj_sample_t *smp;
  double *logw, *weight, *x, *dev;   /* per sample; x: points, dev: MF_COUNT each */
  body_store_t st[TRAJ_MAX_BODIES];
  struct level_scratch {             /* one per thread, for level_stats() */
    double *scratch;                 /* 2 * ms doubles */
    size_t *iscratch;
    double *px, *py, *pw;            /* per-level gathers */
    /* interval ranks per containment probability, direct-mapped by n:
     * they depend on (n, p) only, so repeated updates find them here */
    struct rank_entry { long n, l, u; double p; } rank[MISSION_MAX_CONTAINMENT][PIPE_RANK_CACHE];
  } ls[PIPE_MAX_THREADS];
  pipe_level_t *levels;              /* n_bodies * n_levels */
  pipe_result_t result;
  size_t n_total;                    /* samples in the last computation */
  size_t n_sampled;                  /* of them from the sampler (not the OD schemes) */
  bool run[TRAJ_MAX_BODIES];         /* bodies of the current computation */
  int first_body;                    /* the body whose initial states are y0 */
  double first_t0_s;                 /* its start time */
  double track_h0_m;                 /* height of the tracked state above the site */
  double weight_sum[TRAJ_MAX_BODIES]; /* sum of the sampled weights, per body */
  unc_model_t unc_run;               /* the model of the current computation */
  traj_stats_t stats, body_stats[TRAJ_MAX_BODIES];
};

pipe_request_t pipe_request_from_mission(const mission_t *m)
{
  pipe_request_t r = { m->pipeline.samples, m->pipeline.sampler,
                       (unsigned long)m->pipeline.seed, m->pipeline.rqmc_replicates, true,
                       m->pipeline.coverage_probability, 0, -1, 0.0,
                       { 0, 0, 0, 0, 0, 0 }, 0.0, 0.0, m->pipeline.method, 0, { 0 } };
  int nc = m->pipeline.n_containment;
  r.n_containment = nc < 0 ? 0 : nc > MISSION_MAX_CONTAINMENT ? MISSION_MAX_CONTAINMENT : nc;
  memcpy(r.containment_p, m->pipeline.containment_p, (size_t)r.n_containment * sizeof(double));
  return r;
}

void pipe_destroy(pipe_t *p)
{
  if (!p)
    return;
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
  free(p->x);
  free(p->dev);
  for (int t = 0; t < PIPE_MAX_THREADS; t++) {
    free(p->ls[t].scratch);
    free(p->ls[t].iscratch);
    free(p->ls[t].px);
    free(p->ls[t].py);
    free(p->ls[t].pw);
  }
  free(p->levels);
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
  p->s = s;
  unc_init(&p->unc, m);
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
    free(p);
    return NULL;
  }
  bool ok = true;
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
    p->integ_small[t] = traj_integrator_create(2 * TRAJ_MAX_BODIES, err);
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
    p->x = malloc(ms * MF_COUNT * sizeof(double));
    p->dev = malloc(ms * MF_COUNT * sizeof(double));
    for (int t = 0; ok && t < threads; t++) {
      struct level_scratch *l = &p->ls[t];
      l->scratch = malloc(2 * ms * sizeof(double));
      l->iscratch = malloc(ms * sizeof(size_t));
      l->px = malloc(ms * sizeof(double));
      l->py = malloc(ms * sizeof(double));
      l->pw = malloc(ms * sizeof(double));
      ok = l->scratch && l->iscratch && l->px && l->py && l->pw;
    }
    p->levels = malloc((size_t)s->n_bodies * L * sizeof(pipe_level_t));
    ok = ok && p->y0 && p->smp && p->logw && p->weight && p->x && p->dev && p->levels;
  }
  if (!ok) {
    if (err && err->code != FP_ERR_INTEGRATOR)
      fp_fail(err, FP_ERR_NOMEM, "pipe_create: out of memory for %d samples", max_samples);
    pipe_destroy(p);
    return NULL;
  }
  return p;
}

/* ---- batches over threads ---- */

typedef struct job {
  pipe_t *p;
  int thread, nthreads;
  size_t n;             /* batch size: this thread takes positions thread, +nthreads, ... */
  size_t off;           /* where batch position 0 goes in the body stores */
  bool levels;
  fp_status_t rc;
  fp_error_t err;
  traj_stats_t stats, body_stats[TRAJ_MAX_BODIES];
} job_t;

static void add_stats(traj_stats_t *a, traj_stats_t b)
{
  a->steps += b.steps;
  a->rhs_evals += b.rhs_evals;
}

static void *worker(void *arg)
{
  job_t *j = arg;
  pipe_t *p = j->p;
  const traj_scenario_t *s = p->s;
  int t = j->thread;
  size_t T = (size_t)j->nthreads, L = p->n_levels;
  size_t n = j->n > (size_t)t ? (j->n - (size_t)t + T - 1) / T : 0;
  traj_integrator_t *it = n <= 2 * TRAJ_MAX_BODIES ? p->integ_small[t] : p->integ[t];
  j->rc = FP_OK;
  j->stats = (traj_stats_t){ 0, 0 };
  if (n == 0)
    return NULL;
  double *y0 = p->ysep[t], *lt = p->lev_buf[t], *le = lt + n * L, *ln = le + n * L;
  traj_sample_t *smp = p->smp_part[t];
  traj_result_t *res = p->res_buf[t];
  for (int b = 0; b < s->n_bodies; b++) {
    if (!p->run[b])
      continue;
    body_store_t *st = &p->st[b];
    /* Gather this thread's samples: batch position k = t + i T. */
    for (size_t i = 0; i < n; i++) {
      size_t k = (size_t)t + i * T;
      smp[i] = p->smp[k];
      if (b > 0)
        smp[i].dmass_kg = 0.0; /* the mass factor is the capsule's; parts' masses are known */
      if (b == p->first_body) {
        memcpy(y0 + 6 * i, p->y0 + 6 * k, 6 * sizeof(double));
        continue;
      }
      /* Each part starts from its sample's capsule state at separation and
       * keeps the sample's drag, density and wind factors; its mass is known. */
      const double *sep = p->st[0].res[j->off + k].sep_state[s->body[b].part_index];
      if (isnan(sep[0])) {
        j->rc = fp_fail(&j->err, FP_ERR_NOT_LANDED, "%s: a capsule sample landed before "
                        "%s separated", s->body[b].name, s->body[b].name);
        return NULL;
      }
      memcpy(y0 + 6 * i, sep, 6 * sizeof(double));
    }
    traj_levels_t lv = { L, p->h, lt, le, ln };
    double t0 = b == p->first_body ? p->first_t0_s : s->body[b].t_first_s;
    j->rc = traj_integrate(it, s, b, t0, n, y0, smp, res, j->levels ? &lv : NULL, &j->err);
    add_stats(&j->stats, traj_integrator_stats(it));
    add_stats(&j->body_stats[b], traj_integrator_stats(it));
    if (j->rc != FP_OK)
      return NULL;
    /* Scatter into the body's store. */
    for (size_t i = 0; i < n; i++) {
      size_t o = j->off + (size_t)t + i * T;
      st->res[o] = res[i];
      st->land_t[o] = res[i].t_land_s;
      st->land_e[o] = res[i].land[0];
      st->land_n[o] = res[i].land[1];
      if (j->levels) {
        memcpy(st->lev_t + o * L, lt + i * L, L * sizeof(double));
        memcpy(st->lev_e + o * L, le + i * L, L * sizeof(double));
        memcpy(st->lev_n + o * L, ln + i * L, L * sizeof(double));
      }
    }
  }
  return NULL;
}

/* Integrate samples [0, n) of p->y0 / p->smp for every body, storing
 * results from position `off` of the body stores. */
static fp_status_t run_batch(pipe_t *p, size_t n, size_t off, bool levels, fp_error_t *err)
{
  job_t jobs[PIPE_MAX_THREADS];
  pthread_t tid[PIPE_MAX_THREADS];
  int nt = p->threads;
  if ((size_t)nt > n)
    nt = (int)n;
  bool started[PIPE_MAX_THREADS] = { false };
  for (int t = 0; t < nt; t++) {
    memset(&jobs[t], 0, sizeof jobs[t]);
    jobs[t].p = p;
    jobs[t].thread = t;
    jobs[t].nthreads = nt;
    jobs[t].n = n;
    jobs[t].off = off;
    jobs[t].levels = levels;
    if (t < nt - 1)
      started[t] = pthread_create(&tid[t], NULL, worker, &jobs[t]) == 0;
  }
  /* The calling thread takes the last share, and any share no thread could
   * be created for. */
  worker(&jobs[nt - 1]);
  for (int t = 0; t < nt - 1; t++)
    if (!started[t])
      worker(&jobs[t]);
  fp_status_t rc = FP_OK;
  for (int t = 0; t < nt; t++) {
    if (started[t])
      pthread_join(tid[t], NULL);
    add_stats(&p->stats, jobs[t].stats);
    for (int b = 0; b < TRAJ_MAX_BODIES; b++)
      add_stats(&p->body_stats[b], jobs[t].body_stats[b]);
    if (jobs[t].rc != FP_OK && rc == FP_OK) {
      rc = jobs[t].rc;
      if (err)
        *err = jobs[t].err;
    }
  }
  return rc;
}

/* ---- statistics ---- */

/* Sums of eq. (16) over samples [a, b) that cross level j (j = SIZE_MAX:
 * landing): w = sum f0, and sum f0 g for g = east, north, time. */
static void koopman_sums(const pipe_t *p, const body_store_t *st, size_t a, size_t b,
                         size_t j, double sums[4])
{
  size_t L = p->n_levels;
  double sw = 0.0, se = 0.0, sn = 0.0, stt = 0.0;
  for (size_t i = a; i < b; i++) {
    double ti = j == SIZE_MAX ? st->land_t[i] : st->lev_t[i * L + j];
    if (isnan(ti))
      continue;
    double w = st->weight[i];
    double ei = j == SIZE_MAX ? st->land_e[i] : st->lev_e[i * L + j];
    double ni = j == SIZE_MAX ? st->land_n[i] : st->lev_n[i * L + j];
    sw += w;
    se += w * ei;
    sn += w * ni;
    stt += w * ti;
  }
  sums[0] = sw;
  sums[1] = se;
  sums[2] = sn;
  sums[3] = stt;
}

/* Zou 2024, eq. (16): E[g] = sum g f0 / sum f0 over samples [a, b). */
static void koopman_mean(const pipe_t *p, const body_store_t *st, size_t a, size_t b,
                         size_t j, double *e, double *n, double *t, double *wsum)
{
  double s[4];
  koopman_sums(p, st, a, b, j, s);
  *wsum = s[0];
  *e = s[0] > 0 ? s[1] / s[0] : (double)NAN;
  *n = s[0] > 0 ? s[2] / s[0] : (double)NAN;
  *t = s[0] > 0 ? s[3] / s[0] : (double)NAN;
}

/* Replicate r of `reps` over ns samples starts here: sizes differ by at
 * most one, so that every one of the N - 2 samples is used. */
static size_t rep_start(size_t ns, int reps, int r)
{
  return ns * (size_t)r / (size_t)reps;
}

/* Eq. (16) over [0, ns).  With `reps` > 1 replicates (slices of
 * rep_start(), each an independent randomisation), the estimate pools them (one ratio of sums:
 * averaging the replicates' own ratios would keep each small replicate's
 * ratio bias) and its standard error is the jackknife over replicates. */
static void expectation(const pipe_t *p, const body_store_t *st, size_t ns, int reps, size_t j,
                        double out[3], double se[3], double *wsum)
{
  enum { MAXR = PIPE_MAX_REPLICATES };
  double tot[4] = { 0, 0, 0, 0 }, part[MAXR][4];
  int R = reps > MAXR ? MAXR : reps;
  for (int r = 0; r < R; r++) {
    koopman_sums(p, st, rep_start(ns, R, r), rep_start(ns, R, r + 1), j, part[r]);
    for (int k = 0; k < 4; k++)
      tot[k] += part[r][k];
  }
  *wsum = tot[0];
  for (int k = 0; k < 3; k++) {
    out[k] = tot[0] > 0 ? tot[k + 1] / tot[0] : (double)NAN;
    se[k] = (double)NAN;
  }
  if (R < 2 || !(tot[0] > 0))
    return;
  for (int k = 0; k < 3; k++) {
    double loo[MAXR], mean = 0.0, ss = 0.0;
    bool ok = true;
    for (int r = 0; r < R && ok; r++) {
      double w = tot[0] - part[r][0];
      ok = w > 0;
      loo[r] = ok ? (tot[k + 1] - part[r][k + 1]) / w : 0.0;
      mean += loo[r];
    }
    if (!ok)
      continue;
    mean /= R;
    for (int r = 0; r < R; r++)
      ss += (loo[r] - mean) * (loo[r] - mean);
    se[k] = sqrt((double)(R - 1) / R * ss);
  }
}

/* Containment radii of a level from its crossings' sorted distances, and
 * the coverage radius at cover_p beside them. */
static void containment(struct level_scratch *ls, const pipe_request_t *rq, const double *pairs,
                        size_t k, double total, double n_eff, pipe_level_t *lv)
{
  enum { MQ = 3 * MISSION_MAX_CONTAINMENT + 1 };
  double q[MQ], r[MQ];
  size_t order[MQ], m = 0;
  /* n of the interval: Kish's effective size, = k for equal weights */
  long n = (long)floor(n_eff * (1.0 + 1e-9));
  int nc = rq->n_containment;
  lv->n_containment = nc;
  q[m++] = rq->coverage_probability;
  for (int c = 0; c < nc; c++) {
    double pc = rq->containment_p[c];
    struct rank_entry *re = &ls->rank[c][(size_t)n % PIPE_RANK_CACHE];
    if (re->n != n || re->p != pc) { /* calloc'd: p = 0 matches no probability */
      circle_quantile_ranks(n, pc, PIPE_CONTAINMENT_CONFIDENCE, &re->l, &re->u);
      re->n = n;
      re->p = pc;
    }
    long l = re->l, u = re->u;
    pipe_containment_t *o = &lv->containment[c];
    o->probability = pc;
    o->n_eff = n;
    o->no_lower = l < 1;
    o->no_upper = u < 1;
    /* the ranks as fractions of the n effective samples, on the weighted
     * distribution, never past p: for equal weights exactly the order
     * statistics X_(l), X_(u) (l <= ceil(n p) <= u there) */
    q[m++] = pc;
    q[m++] = o->no_lower ? 0.0 : fmin((double)l / (double)n, pc);
    q[m++] = o->no_upper ? 0.0 : fmax((double)u / (double)n, pc);
  }
  circle_sorted_quantiles(pairs, k, total, q, m, order, r);
  lv->coverage_radius_m = r[0];
  for (int c = 0; c < nc; c++) {
    pipe_containment_t *o = &lv->containment[c];
    o->radius_m = r[1 + 3 * c];
    o->radius_lo_m = o->no_lower ? (double)NAN : r[2 + 3 * c];
    o->radius_hi_m = o->no_upper ? (double)NAN : r[3 + 3 * c];
  }
}

static void level_stats(pipe_t *p, struct level_scratch *ls, int b, size_t ns, size_t ntot,
                        int reps, const pipe_request_t *rq, pipe_level_t *lv, size_t j)
{
  const body_store_t *st = &p->st[b];
  size_t L = p->n_levels;
  double e[3], se[3], wsum, wall = p->weight_sum[b];
  expectation(p, st, ns, reps, j, e, se, &wsum);
  lv->h_agl_m = p->h[j];
  lv->east_m = e[0];
  lv->north_m = e[1];
  lv->expected_time_s = e[2];
  lv->east_se_m = se[0];
  lv->north_se_m = se[1];
  lv->time_se_s = se[2];
  lv->fraction = wall > 0 ? wsum / wall : (double)NAN;
  size_t k = 0;
  double safe = -INFINITY, early = INFINITY, rmax = 0.0;
  for (size_t i = 0; i < ntot; i++) {
    double t = st->lev_t[i * L + j];
    if (isnan(t))
      continue;
    double x = st->lev_e[i * L + j], y = st->lev_n[i * L + j];
    ls->px[k] = x;
    ls->py[k] = y;
    ls->pw[k] = st->weight[i];
    k++;
    safe = fmax(safe, t);
    early = fmin(early, t);
    if (!isnan(e[0]))
      rmax = fmax(rmax, sqrt((x - e[0]) * (x - e[0]) + (y - e[1]) * (y - e[1])));
  }
  lv->n_crossing = (int)k;
  if (k > 0 && isnan(e[0])) {
    /* Only the design's extreme schemes reach this level: centre on their
     * own eq. (16) mean so that the level still has a radius. */
    koopman_mean(p, st, 0, ntot, j, &e[0], &e[1], &e[2], &wsum);
    lv->east_m = e[0];
    lv->north_m = e[1];
    lv->expected_time_s = e[2];
    rmax = 0.0;
    for (size_t i = 0; i < k; i++)
      rmax = fmax(rmax, sqrt((ls->px[i] - e[0]) * (ls->px[i] - e[0]) + (ls->py[i] - e[1]) * (ls->py[i] - e[1])));
  }
  lv->passed_time_s = (double)NAN;
  lv->n_containment = 0;
  if (k == 0) {
    /* No trajectory here: above the tracked body it has passed this level,
     * at the latest when it was tracked below it; otherwise it never is
     * here.  Each state says so itself; the figures say nothing. */
    bool passed = p->unc_run.track && p->h[j] > p->track_h0_m;
    lv->state = passed ? PIPE_LEVEL_PASSED : PIPE_LEVEL_NOT_REACHED;
    if (passed)
      lv->passed_time_s = p->first_t0_s;
    lv->east_m = lv->north_m = lv->expected_time_s = (double)NAN;
    lv->radius_m = lv->safe_time_s = lv->earliest_time_s = (double)NAN;
    lv->mec_radius_m = lv->mec_east_m = lv->mec_north_m = lv->coverage_radius_m = (double)NAN;
    lv->fraction = 0.0;
    return;
  }
  lv->state = PIPE_LEVEL_REACHED;
  lv->radius_m = rmax;
  lv->safe_time_s = safe;
  lv->earliest_time_s = early;
  circle_min_enclosing(ls->px, ls->py, k, ls->iscratch, &lv->mec_east_m, &lv->mec_north_m,
                       &lv->mec_radius_m);
  /* one sort serves the coverage radius and the containment radii */
  double total = circle_sorted_distances(ls->px, ls->py, ls->pw, k, e[0], e[1], ls->scratch);
  double w2 = 0.0;
  for (size_t i = 0; i < k; i++)
    w2 += ls->pw[i] * ls->pw[i];
  containment(ls, rq, ls->scratch, k, total, w2 > 0.0 ? total * total / w2 : 0.0, lv);
}

/* Step 3 for every (body, level), shared out over the threads. */
typedef struct stats_job {
  pipe_t *p;
  int thread, nthreads;
  size_t ns, ntot;
  int reps;
  const pipe_request_t *rq;
} stats_job_t;

static void *stats_worker(void *arg)
{
  stats_job_t *j = arg;
  pipe_t *p = j->p;
  size_t L = p->n_levels, total = (size_t)p->result.n_bodies * L;
  for (size_t q = (size_t)j->thread; q < total; q += (size_t)j->nthreads) {
    int b = (int)(q / L);
    size_t lvl = q % L;
    if (!p->run[b])
      continue;
    level_stats(p, &p->ls[j->thread], b, j->ns, j->ntot, j->reps, j->rq,
                &p->result.body[b].level[lvl], lvl);
  }
  return NULL;
}

static void run_stats(pipe_t *p, size_t ns, size_t ntot, int reps, const pipe_request_t *rq)
{
  for (int b = 0; b < p->result.n_bodies; b++) {
    double w = 0.0, w2 = 0.0;
    for (size_t i = 0; p->run[b] && i < ns; i++) {
      w += p->st[b].weight[i];
      w2 += p->st[b].weight[i] * p->st[b].weight[i];
    }
    p->weight_sum[b] = w;
    /* Kish's effective sample size of the weighted sampled set */
    p->result.body[b].effective_samples = w2 > 0.0 ? w * w / w2 : (double)NAN;
  }
  stats_job_t jobs[PIPE_MAX_THREADS];
  pthread_t tid[PIPE_MAX_THREADS];
  bool started[PIPE_MAX_THREADS] = { false };
  int nt = p->threads;
  for (int t = 0; t < nt; t++) {
    jobs[t] = (stats_job_t){ p, t, nt, ns, ntot, reps, rq };
    if (t < nt - 1)
      started[t] = pthread_create(&tid[t], NULL, stats_worker, &jobs[t]) == 0;
  }
  stats_worker(&jobs[nt - 1]);
  for (int t = 0; t < nt - 1; t++) {
    if (started[t])
      pthread_join(tid[t], NULL);
    else
      stats_worker(&jobs[t]);
  }
}

static double now_ms(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* Fill y0/smp[k] from deviations dev[k], and its log-weight. */
static void prepare(pipe_t *p, size_t k, const double dev[MF_COUNT], double logw)
{
  unc_apply(&p->unc_run, p->s, dev, p->y0 + 6 * k, &p->smp[k]);
  p->logw[k] = logw;
}

fp_status_t pipe_compute(pipe_t *p, const pipe_request_t *rq, const pipe_result_t **out,
                         fp_error_t *err)
{
  double t_start = now_ms();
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
  }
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
  if (dim > 0) {
    samp_t *sm = samp_create(rq->sampler, (unsigned)dim, rq->seed, err);
    if (!sm)
      return err ? err->code : FP_ERR_NOMEM;
    for (int r = 0; r < reps; r++) {
      size_t a0 = rep_start(ns, reps, r);
      samp_next_replicate(sm);
      samp_points(sm, rep_start(ns, reps, r + 1) - a0, p->x + a0 * (size_t)dim);
    }
    samp_destroy(sm);
  }
  for (size_t i = 0; i < ns; i++) {
    double dev[MF_COUNT];
    double lw = unc_sample(&p->unc_run, rq->method, p->x + i * (size_t)dim, dev);
    prepare(p, i, dev, lw);
  }
  double lmax = -INFINITY;
  for (size_t i = 0; i < ns; i++)
    lmax = fmax(lmax, p->logw[i]);
  for (size_t i = 0; i < ns; i++)
    p->weight[i] = exp(p->logw[i] - lmax);
  for (int b = 0; b < nbod; b++)
    if (p->run[b])
      memcpy(p->st[b].weight, p->weight, ns * sizeof(double));
  /* Step 2's 12 runs of L12(2^11) need no expectation to be integrated:
   * they ride in the same batch, stored after the sampled set. */
  int a[OD_RUNS][OD_COLS];
  od_l12(a);
  size_t n_batch = ns;
  if (rq->orthogonal_design) {
    for (int r = 0; r < OD_RUNS; r++) {
      double dev[MF_COUNT];
      unc_from_levels(&p->unc_run, a[r], dev);
      prepare(p, ns + (size_t)r, dev, unc_log_density(&p->unc_run, dev));
    }
    n_batch += OD_RUNS;
  }
  fp_status_t rc = run_batch(p, n_batch, 0, true, err);
  if (rc != FP_OK)
    return rc;

  pipe_result_t *res = &p->result;
  memset(res, 0, sizeof *res);
  res->n_bodies = nbod;
  res->sampler = rq->sampler;
  res->method = rq->method;
  res->replicates = reps;
  res->track_body = rq->track_body;
  for (int b = 0; b < nbod; b++) {
    pipe_body_t *pb = &res->body[b];
    snprintf(pb->name, sizeof pb->name, "%s", s->body[b].name);
    pb->computed = p->run[b];
    if (!p->run[b])
      continue;
    double e[3], se[3], w;
    expectation(p, &p->st[b], ns, reps, SIZE_MAX, e, se, &w);
    pb->exp_land_east_m = e[0];
    pb->exp_land_north_m = e[1];
    pb->exp_land_time_s = e[2];
    pb->exp_land_east_se_m = se[0];
    pb->exp_land_north_se_m = se[1];
    pb->exp_land_time_se_s = se[2];
  }

  size_t ntot = ns;
  if (rq->orthogonal_design) {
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
      const body_store_t *st = &p->st[b];
      double dist[OD_RUNS], tl[OD_RUNS], mean[OD_COLS][2];
      for (int r = 0; r < OD_RUNS; r++) {
        dist[r] = hypot(st->land_e[ns + (size_t)r] - pb->exp_land_east_m,
                        st->land_n[ns + (size_t)r] - pb->exp_land_north_m);
        tl[r] = st->land_t[ns + (size_t)r];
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
      prepare(p, ns + k, scheme_dev[k], unc_log_density(&p->unc_run, scheme_dev[k]));
    memmove(p->y0, p->y0 + 6 * ns, 6 * nsch * sizeof(double));
    memmove(p->smp, p->smp + ns, nsch * sizeof(traj_sample_t));
    rc = run_batch(p, nsch, ns, true, err);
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
    ntot = ns + 2;
    for (int b = 0; b < nbod; b++)
      if (p->run[b])
        res->body[b].od_scheme_distance_m =
          hypot(p->st[b].land_e[ns] - res->body[b].exp_land_east_m,
                p->st[b].land_n[ns] - res->body[b].exp_land_north_m);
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
  run_stats(p, ns, ntot, reps, rq);
  res->samples = (int)ntot;
  res->compute_ms = now_ms() - t_start;
  *out = res;
  return FP_OK;
}

pipe_samples_t pipe_get_samples(const pipe_t *p, int b)
{
  const body_store_t *st = &p->st[b];
  pipe_samples_t s = { p->n_total, p->n_levels, st->weight, st->land_t, st->land_e,
                       st->land_n, st->lev_t, st->lev_e, st->lev_n };
  return s;
}

size_t pipe_crossings(const pipe_t *p, int b, double h_agl_m, pipe_crossing_t *out,
                      size_t max)
{
  const body_store_t *st = &p->st[b];
  size_t L = p->n_levels, j = SIZE_MAX;
  if (b < 0 || b >= p->result.n_bodies || !p->run[b])
    return 0;
  for (size_t k = 0; k < L; k++)
    if (fabs(p->result.body[b].level[k].h_agl_m - h_agl_m) < 1e-6)
      j = k;
  double wsum = p->weight_sum[b];
  if (j == SIZE_MAX || !(wsum > 0.0))
    return 0;
  size_t n = 0;
  for (size_t i = 0; i < p->n_sampled && n < max; i++) {
    const double *t = st->lev_t + i * L;
    if (isnan(t[j]))
      continue;
    /* a trajectory that starts inside the band enters it at its start */
    double t_in = j + 1 < L && !isnan(t[j + 1]) ? t[j + 1] : t[j];
    double t_out = j > 0 && !isnan(t[j - 1]) ? t[j - 1] : t[j];
    out[n++] = (pipe_crossing_t){ t_in, t_out, st->lev_e[i * L + j], st->lev_n[i * L + j],
                                  st->weight[i] / wsum };
  }
  return n;
}

traj_stats_t pipe_stats(const pipe_t *p, int body)
{
  return body < 0 ? p->stats : p->body_stats[body];
}
