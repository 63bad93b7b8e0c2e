/*
 * Private to the flight-pipeline computation (traj/pipeline.h): the pipe_t
 * every file of it shares, and the functions one file offers the others.
 *
 *   pipeline.c        set-up, pipe_compute()'s sequence of the paper's steps,
 *                     the points and their weights (the tails' mixture), the
 *                     adaptive sample size's batches
 *   pipe_batch.c      batches of trajectories and the per-level statistics
 *                     shared out over the threads
 *   pipe_stats.c      eq. (16) expectations, replicates' jackknife, Kish's
 *                     effective sample size
 *   pipe_design.c     step 2: L12(2^11) runs, range analysis, the two schemes
 *   pipe_crossings.c  step 3 per level: crossings, envelope radius, safe
 *                     time, containment radii with their intervals
 *
 * Data layout: for body b, sample i, level j the crossing lies at
 * lev_*[b][i * L + j]; samples [0, n_sampled) come from the sampler, then
 * (with the orthogonal design) the max-deviation and latest-landing schemes
 * of that body.
 */
#ifndef TRAJ_PIPE_INTERNAL_H
#define TRAJ_PIPE_INTERNAL_H

/* The tail mixture's interval: the effective samples (Kish) beyond an
 * upper bound for it to be formed (docs/model.md, "Tails"). */
#define PIPE_TAIL_MIN_ESS 5.0

#include <stdbool.h>
#include <stddef.h>

#include "traj/pipeline.h"
#include "traj/uncertainty.h"

#define PIPE_MAX_THREADS 16
#define PIPE_MAX_REPLICATES 1000 /* mission.c's bound of pipeline.rqmc_replicates */
#define PIPE_RANK_CACHE 128      /* cached interval ranks per probability and thread */
/* The containment's control variate (pipe_control.c): the cheap points
 * that estimate the fit's distribution, and the distance bins. */
#define PIPE_CONTROL_PER_SAMPLE 8     /* cheap points per sampled trajectory, */
#define PIPE_CONTROL_MIN_POINTS 2048  /* at least, */
#define PIPE_CONTROL_MAX_POINTS 262144 /* at most */
/* the cheap points for ns sampled trajectories */
#define PIPE_CONTROL_POINTS(ns) \
  ((ns) * PIPE_CONTROL_PER_SAMPLE < PIPE_CONTROL_MIN_POINTS   ? (size_t)PIPE_CONTROL_MIN_POINTS \
   : (ns) * PIPE_CONTROL_PER_SAMPLE > PIPE_CONTROL_MAX_POINTS ? (size_t)PIPE_CONTROL_MAX_POINTS \
                                                               : (size_t)(ns) * PIPE_CONTROL_PER_SAMPLE)
#define PIPE_CONTROL_BINS 512
#define PIPE_CONTROL_BLOCK 256
/* an upper bound needs this many trajectories beyond it (docs/model.md) */
#define PIPE_CONTROL_MIN_BEYOND 3
/* the fit's regressors: the factors, and the products of the widened
 * (wind) factors with every factor */
#define PIPE_CONTROL_MAX_FEATURES (3 * MF_COUNT)

typedef struct pipe_control {
  bool ready;                        /* this computation's fit is set up */
  size_t ns;                         /* the sampled set it was fitted on */
  int nf;                            /* regressors (features) */
  int fa[PIPE_CONTROL_MAX_FEATURES], fb[PIPE_CONTROL_MAX_FEATURES]; /* feature: z_fa z_fb, fb < 0: z_fa */
  double *zs;                        /* nf x max_samples: the sampled set's features */
  double *proj;                      /* (nf + 1) x max_samples: (Z'Z)^-1 Z' */
  /* the cheap points' features (nf x m), their weights f_0 / q, and what
   * they were drawn for (pipe_control.c: control_key) */
  size_t m;
  double *zm, *vm;
  bool m_valid;
  struct pipe_control_key {
    unsigned long seed;
    size_t m;
    int dim, nf, factor[MF_COUNT];
    double alpha, lambda;
    unsigned mask;
  } key;
} pipe_control_t;

typedef struct body_store {
  double *weight;                    /* f_0 / q up to a common factor; own OD schemes */
  double *land_t, *land_e, *land_n;
  double *lev_t, *lev_e, *lev_n;
  traj_result_t *res;
} body_store_t;

struct pipe {
  const traj_scenario_t *s;          /* the computation's: s_base, or s_learn */
  const traj_scenario_t *s_base;     /* pipe_create()'s */
  traj_scenario_t s_learn;           /* s_base with the learned mean wind in its air */
  double (*learn_air)[TRAJ_AIR_COLS]; /* s_learn's air nodes, s_base's count */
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
  double *lratio;                    /* per sample: log(g / f_0) of the tail mixture */
  unsigned char *tail;               /* per sample: drawn from g */
  body_store_t st[TRAJ_MAX_BODIES];
  struct pipe_level_scratch {        /* one per thread, for pipe_level_stats() */
    double *scratch;                 /* 2 * ms doubles */
    size_t *iscratch;
    double *px, *py, *pw;            /* per-level gathers */
    /* interval ranks per containment probability, direct-mapped by n:
     * they depend on (n, p) only, so repeated updates find them here */
    struct rank_entry { long n, l, u; double p; } rank[MISSION_MAX_CONTAINMENT][PIPE_RANK_CACHE];
    struct pipe_control_scratch {    /* pipe_control_containment()'s */
      double *d, *s;                 /* max_samples each */
      double *ue, *un;               /* CONTROL_BLOCK each (pipe_control.c) */
      double *me;                    /* PIPE_CONTROL_POINTS(max_samples) */
      double *bins;                  /* CIRCLE_CONTROL_SCRATCH(PIPE_CONTROL_BINS) */
    } cv;
  } ls[PIPE_MAX_THREADS];
  pipe_level_t *levels;              /* n_bodies * n_levels */
  pipe_result_t result;              /* the computation in progress */
  /* the last successful result, what pipe_compute() hands out: copied from
   * `result` only when a computation succeeds, so a failed one leaves it
   * (and the caller's pointer) as it was */
  pipe_level_t *kept_levels;         /* n_bodies * n_levels */
  pipe_result_t kept;
  size_t n_total;                    /* samples in the last computation */
  size_t n_sampled;                  /* of them from the sampler (not the OD schemes) */
  bool run[TRAJ_MAX_BODIES];         /* bodies of the current computation */
  int first_body;                    /* the body whose initial states are y0 */
  double first_t0_s;                 /* its start time */
  double track_h0_m;                 /* height of the tracked state above the site */
  double weight_sum[TRAJ_MAX_BODIES]; /* sum of the sampled weights, per body */
  unc_model_t unc_run;               /* the model of the current computation */
  /* replicate r of the sampled set is [rep_off[r], rep_off[r + 1]), r < n_reps */
  int n_reps;
  size_t rep_off[PIPE_MAX_REPLICATES + 1];
  double od_land[TRAJ_MAX_BODIES][OD_RUNS][3]; /* the L12 runs' landing t, east, north */
  traj_stats_t stats, body_stats[TRAJ_MAX_BODIES];
  pipe_control_t cv;
};

typedef struct pipe_level_scratch pipe_level_scratch_t;

/* pipeline.c: fill y0/smp[k] from deviations dev, with log-weight logw. */
void pipe_prepare(pipe_t *p, size_t k, const double dev[MF_COUNT], double logw);

/* pipe_batch.c: integrate samples [0, n) of p->y0 / p->smp for every body of
 * the computation, storing results from position `off` of the body stores. */
fp_status_t pipe_run_batch(pipe_t *p, size_t n, size_t off, bool levels, fp_error_t *err);
/* pipe_batch.c: effective samples, then pipe_level_stats() for every
 * (body, level), over the threads. */
void pipe_run_stats(pipe_t *p, size_t ns, size_t ntot, const pipe_request_t *rq);

/* pipe_stats.c */
size_t pipe_rep_start(size_t ns, int reps, int r);
void pipe_koopman_mean(const pipe_t *p, const body_store_t *st, size_t a, size_t b, size_t j,
                       double *e, double *n, double *t, double *wsum);
/* eq. (16) over the replicates rep_off[] of the sampled set, at level j
 * (SIZE_MAX: landing), with the jackknife over replicates as standard error:
 * out[] and se[] point at the result's east, north and time fields */
void pipe_expectation(const pipe_t *p, const body_store_t *st, size_t j, double *const out[3],
                      double *const se[3], double *wsum);
void pipe_effective_samples(pipe_t *p, size_t ns);

/* pipe_design.c: step 2.  pipe_design_runs() stores the 12 runs of
 * L12(2^11) after the ns sampled points (a: the array); pipe_design_schemes()
 * analyses them, integrates each body's two schemes and keeps them at ns,
 * ns + 1 of its store.  lmax: the largest sampled log-weight. */
void pipe_design_runs(pipe_t *p, size_t ns, int a[OD_RUNS][OD_COLS]);
/* After the runs' batch: keep their landings for pipe_design_schemes(),
 * whose store slots later batches reuse. */
void pipe_design_keep_runs(pipe_t *p, size_t ns);
fp_status_t pipe_design_schemes(pipe_t *p, const pipe_request_t *rq, size_t ns, double lmax,
                                int a[OD_RUNS][OD_COLS], fp_error_t *err);

/* pipe_crossings.c: step 3 at level j of body b. */
void pipe_level_stats(pipe_t *p, pipe_level_scratch_t *ls, int b, size_t ntot,
                      const pipe_request_t *rq, pipe_level_t *lv, size_t j);

/* pipe_control.c: the containment radii with a control variate.
 * pipe_control_prepare() fits the sampled set [0, ns) once per summary
 * (before the levels' statistics); pipe_control_containment() fills lv's
 * containment and coverage radii from the k crossings in ls->px, py, pw
 * (the first ns the sampled set in order) about (ce, cn), and returns false
 * when the control does not apply, leaving lv alone. */
bool pipe_control_wanted(const pipe_request_t *rq);
/* pipe_create(): draw the cheap points of request rq for ns sampled
 * trajectories ahead (with p->unc_run set), kept for later computations
 * with the same seed and mixture. */
void pipe_control_warm(pipe_t *p, const pipe_request_t *rq, size_t ns);
void pipe_control_prepare(pipe_t *p, const pipe_request_t *rq, size_t ns);
bool pipe_control_containment(pipe_t *p, pipe_level_scratch_t *ls, const pipe_request_t *rq,
                              size_t k, double ce, double cn, double n_eff, pipe_level_t *lv);

/* Cholesky of the symmetric positive definite n x n a (row-major, lower
 * triangle used) in place; false when it is not positive definite (a
 * pivot not above 1e-12 of its diagonal).  The control variate's fit and
 * the track's regressions (tracking.c). */
bool pipe_cholesky(double *a, int n);

#endif
