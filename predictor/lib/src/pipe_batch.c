/*
 * Flight pipelines (traj/pipeline.h): batches of trajectories and the
 * per-level statistics, shared out over the threads.  A batch's position k
 * goes to thread k mod T, each thread with its own integrator (one
 * SUNContext per thread) and its own gather/scatter buffers, so the
 * design's extreme corners are shared out and no thread waits on the
 * stiffest samples alone.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "pipe_internal.h"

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

/* (pipe_internal.h) */
fp_status_t pipe_run_batch(pipe_t *p, size_t n, size_t off, bool levels, fp_error_t *err)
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

/* Step 3 for every (body, level), shared out over the threads: level q of
 * the n_bodies * L goes to thread q mod T. */
typedef struct stats_job {
  pipe_t *p;
  int thread, nthreads;
  size_t ntot;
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
    pipe_level_stats(p, &p->ls[j->thread], b, j->ntot, j->rq,
                &p->result.body[b].level[lvl], lvl);
  }
  return NULL;
}

void pipe_run_stats(pipe_t *p, size_t ns, size_t ntot, const pipe_request_t *rq)
{
  pipe_effective_samples(p, ns);
  pipe_control_prepare(p, rq, ns);
  stats_job_t jobs[PIPE_MAX_THREADS];
  pthread_t tid[PIPE_MAX_THREADS];
  bool started[PIPE_MAX_THREADS] = { false };
  int nt = p->threads;
  for (int t = 0; t < nt; t++) {
    jobs[t] = (stats_job_t){ p, t, nt, ntot, rq };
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
