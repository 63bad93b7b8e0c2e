/*
 * Flight pipelines under uncertainty (Zou 2024 section 2): for every body,
 * the Koopman expectation (eq. 16) of its trajectory from N - 2 sampled
 * trajectories (by default the points sent through the factors' inverse
 * truncated-normal CDFs, half of them with the wind widened for the tails,
 * balance-heuristic weights; or the paper's box with weights
 * f_0: pipe_request_t.method), the orthogonal design's max-deviation and latest-landing
 * schemes (N in all), and per altitude level the pipeline radius, safe time,
 * earliest and expected time, with the free-centre enclosing circle and a
 * coverage radius beside them.
 *
 * A pipe_t owns all memory for up to max_samples samples, created once;
 * pipe_compute() allocates nothing.  The result it returns points into the
 * pipe_t and stays valid until the next successful pipe_compute() or
 * pipe_destroy().
 */
#ifndef TRAJ_PIPELINE_H
#define TRAJ_PIPELINE_H

#include <stdbool.h>

#include "fp/mission.h"
#include "traj/descent.h"
#include "traj/odesign.h"
#include "traj/uncertainty.h"

/* What a level says (docs/topics.md, "Data model"); the figures below are
 * finite for PIPE_LEVEL_REACHED only, NAN otherwise. */
typedef enum pipe_level_state {
  PIPE_LEVEL_REACHED,        /* sampled trajectories cross it */
  PIPE_LEVEL_PASSED,         /* above the tracked body: passed by passed_time_s */
  PIPE_LEVEL_NOT_REACHED     /* no trajectory crosses it */
} pipe_level_state_t;

/* Confidence of the containment radii's intervals. */
#define PIPE_CONTAINMENT_CONFIDENCE 0.95

/* The radius about a level's expected position holding probability p of the
 * crossings (weighted quantile of the sampled distances), with the
 * distribution-free order-statistic interval of circle_quantile_ranks() on
 * n = floor of the crossing samples' effective size (docs/model.md,
 * "Containment radii").  A bound that needs more samples in its tail than
 * there are is NAN with its flag set; radius_m is then still the estimate. */
typedef struct pipe_containment {
  double probability;
  double radius_m, radius_lo_m, radius_hi_m;
  long n_eff;                /* the n of the interval */
  bool no_lower, no_upper;   /* that bound cannot be formed: too few samples */
} pipe_containment_t;

typedef struct pipe_level {
  double h_agl_m;
  pipe_level_state_t state;
  double passed_time_s;      /* PASSED: at the latest the track's time, else NAN */
  int n_crossing;            /* trajectories that reach this level */
  double fraction;           /* f_0-weighted probability of reaching it */
  double east_m, north_m;    /* expected position, eq. (16) */
  double expected_time_s;    /* expected crossing time, eq. (16) */
  double radius_m;           /* the paper's: circle about the expected position
                                holding every trajectory */
  double safe_time_s;        /* latest crossing of any trajectory */
  double earliest_time_s;
  double mec_radius_m, mec_east_m, mec_north_m; /* smallest circle, free centre */
  double coverage_radius_m;  /* about the expected position, weighted probability p */
  bool containment_control;  /* the containment (and coverage) radii came with the
                                control variate, else the weighted quantiles alone */
  double east_se_m, north_se_m, time_se_s; /* rqmc: jackknife standard errors, else NAN */
  int n_containment;         /* REACHED: the request's count, else 0 */
  pipe_containment_t containment[MISSION_MAX_CONTAINMENT];
} pipe_level_t;

typedef struct pipe_body {
  char name[MISSION_NAME_LEN];
  bool computed;                     /* false: not part of this computation */
  double exp_land_time_s, exp_land_east_m, exp_land_north_m; /* eq. (16) */
  double exp_land_east_se_m, exp_land_north_se_m, exp_land_time_se_s;
  double effective_samples;          /* (sum w)^2 / sum w^2 of the sampled weights */
  double latest_landing_time_s;
  bool od_done;
  int od_max_dev_levels[OD_COLS];    /* Table 3 order; 1 = -3 sigma, 2 = +3 sigma */
  int od_latest_levels[OD_COLS];
  double od_range_dev_m[OD_COLS], od_range_time_s[OD_COLS];
  double od_run_distance_m[OD_RUNS];  /* each L12 run's landing from the expected one */
  double od_scheme_distance_m;        /* the max-deviation scheme's */
  size_t n_levels;
  pipe_level_t *level;               /* ascending h_agl_m, level[0] at the ground;
                                        the top one above the deployment point */
} pipe_body_t;

/* Why an adaptive computation stopped (docs/model.md, "Adaptive sample size"). */
typedef enum pipe_stop {
  PIPE_STOP_FIXED,        /* not adaptive: the request's N */
  PIPE_STOP_TARGET_MET,   /* the relative half-width reached the target */
  PIPE_STOP_TIME_BUDGET,  /* the next batch would not fit the time budget */
  PIPE_STOP_CAPACITY      /* max_samples (or the replicates' bound) reached */
} pipe_stop_t;

/* What an adaptive computation reached.  The criterion: over every
 * computed body, at the ground level and the level nearest target_h_agl_m
 * (each where it is reached), the containment radius at `probability`
 * with its interval [lo, hi]; its relative half-width (hi - lo) / 2 / radius,
 * INFINITY where a bound cannot be formed.  The worst of them is
 * rel_half_width, at body `body`, height h_agl_m. */
typedef struct pipe_adaptive {
  bool on;
  double target_rel_ci, probability, time_budget_s;
  int max_samples;
  double rel_half_width;
  int body;
  double h_agl_m;
  bool met;                          /* rel_half_width <= target_rel_ci */
  pipe_stop_t stop;
  int rounds;                        /* batches sampled, the first included */
} pipe_adaptive_t;

const char *pipe_stop_name(pipe_stop_t s); /* "fixed", "target_met", "time_budget", "capacity" */

typedef struct pipe_result {
  int samples;                       /* N, including the two OD schemes */
  int track_body;                    /* as requested */
  mission_sampler_t sampler;
  mission_estimator_t method;        /* how the points become samples of f_0 */
  int replicates;                    /* rqmc replicates, else 1 */
  double compute_ms;
  int n_bodies;
  pipe_body_t body[TRAJ_MAX_BODIES];
  pipe_adaptive_t adaptive;          /* on = false: a fixed-N computation */
  double tail_fraction, tail_widen;  /* the tail mixture's, 0: none (f0 only) */
} pipe_result_t;

typedef struct pipe_request {
  int samples;                       /* N >= 3 (>= 2 + replicates for rqmc) */
  mission_sampler_t sampler;
  unsigned long seed;
  int replicates;                    /* rqmc only */
  bool orthogonal_design;            /* false: all N from the sampler (studies) */
  double coverage_probability;
  int n_bodies;                      /* integrate bodies [0, n_bodies); 0: all */
  /*
   * Re-prediction from a tracked state (track_body >= 0): that body starts
   * at track_t_s (seconds after deployment) from track_y (ENU state in the
   * scenario's frame), and the six initial-state factors become offsets of
   * that state, normal with the given 3-sigma: east, north, up position in
   * the slots of longitude, latitude and altitude; east, north, up velocity
   * in those of speed, flight path and azimuth.  The model factors keep
   * their spread.  A tracked capsule carries the parts not yet separated
   * (one separating at the track's instant has separated);
   * parts already separated, and the capsule when a part is tracked, are
   * not computed.  Levels above every trajectory's start are marked
   * PIPE_LEVEL_PASSED with passed_time_s = track_t_s (an upper bound: the
   * caller may know the passage better from earlier tracks).
   */
  int track_body;                    /* -1: from the deployment state */
  double track_t_s;
  double track_y[6];
  double track_pos_3sigma_m, track_vel_3sigma_mps;
  mission_estimator_t method;        /* 0 = MISSION_ESTIMATOR_F0, the default */
  /* containment radii per level: each in (0, 1), ascending; 0 entries: none */
  int n_containment;
  double containment_p[MISSION_MAX_CONTAINMENT];
  /*
   * Adaptive sample size (target_rel_ci > 0; 0 or NAN: fixed N): `samples`
   * is the first batch; further batches (for rqmc whole replicates of the
   * first batch's replicate size, else the sequence continued) follow until
   * pipe_adaptive_t's criterion holds, the next batch would not fit
   * time_budget_s (0 or NAN: none; measured from the call, the first batch
   * always runs), or max_samples (N with the design's two schemes; 0: the
   * pipe_t's capacity; at most it) is reached.  target_probability must be
   * one of containment_p (pipe_request_set_target() makes it one).
   */
  double target_rel_ci;
  double target_probability;
  double target_h_agl_m;             /* the second level of the criterion */
  double time_budget_s;
  int max_samples;
  /*
   * Tails (method f0 only; docs/model.md, "Tails"): with tail_fraction
   * alpha > 0, the last round(alpha n) points of every replicate (or batch)
   * follow g, each factor's f_0 widened tail_widen times (truncated as
   * f_0), the others f_0; every sample then weighs f_0 / ((1 - alpha) f_0 +
   * alpha g) (the balance heuristic; alpha the realised fraction), and the
   * containment intervals are the importance-sampling (Woodruff) ones.
   * 0: equal weights, the order-statistic intervals.
   */
  double tail_fraction;
  double tail_widen;
  unsigned tail_factors;             /* bit f: factor f widened; PIPE_TAIL_FACTORS */
  /*
   * Containment radii with a control variate (method f0; docs/model.md,
   * "Tails: a control variate"): at every level all sampled trajectories
   * reach, a linear fit of the crossings in the factors carries the
   * distribution, the trajectories correct its error.  false: the weighted
   * quantiles alone.
   */
  bool containment_control;
  /*
   * What the tracked body's history taught (traj/tracking.h fills it; on =
   * false: the prior): the samples' factors are mapped through it
   * (unc_learn_t) and its mean wind error is added to the sounding's wind
   * for every body of the computation.  Its wind arrays are borrowed for
   * the call.
   */
  unc_learn_t learn;
} pipe_request_t;

/* The factors g widens: the wind's direction and speed, which drive the
 * ground spread (docs/model.md, "Tails"). */
#define PIPE_TAIL_FACTORS ((1u << MF_WIND_DIR) | (1u << MF_WIND_SPEED))

/* Per-sample data of one body after pipe_compute(), for studies and tests.
 * Arrays have n entries (levels: n * n_levels, sample-major); samples
 * n - 2 and n - 1 are the OD schemes when the design ran. */
typedef struct pipe_samples {
  size_t n, n_levels;
  const double *weight;              /* eq. (16) weight f_0 / q up to a common factor
                                        (q: the samples' density; for "f0" equal,
                                        or the tail mixture's f_0 / q) */
  const double *land_t, *land_e, *land_n;
  const double *lev_t, *lev_e, *lev_n;
} pipe_samples_t;

typedef struct pipe pipe_t;

/* The request the mission's pipeline section describes (with its adaptive
 * target, if any, and the route's working altitude as target_h_agl_m). */
pipe_request_t pipe_request_from_mission(const mission_t *m);

/* Make rq adaptive: target relative half-width x at probability p, which
 * joins containment_p if not there.  FP_ERR_ARG (nothing changed) when x is
 * not > 0, p is outside (0, 1), or containment_p is full without p. */
fp_status_t pipe_request_set_target(pipe_request_t *rq, double x, double p, fp_error_t *err);

/* For scenario s (borrowed: must outlive the pipe_t) and mission m.
 *
 * Errors, here and in every function below taking one: err may be NULL and
 * need not be initialised; it is written when the call fails (NULL or a
 * status other than FP_OK returned) and never read. */
pipe_t *pipe_create(const traj_scenario_t *s, const mission_t *m, int max_samples, int threads,
                    fp_error_t *err);
void pipe_destroy(pipe_t *p);

/* Compute every body's pipeline.  *out is set only on success.  On error
 * the previous result (what an earlier successful call set *out to) is
 * left as it was, and stays valid; the per-sample data of
 * pipe_get_samples() and pipe_crossings() are those of the last call,
 * failed or not. */
fp_status_t pipe_compute(pipe_t *p, const pipe_request_t *rq, const pipe_result_t **out,
                         fp_error_t *err);

pipe_samples_t pipe_get_samples(const pipe_t *p, int body);

/* One sampled trajectory (not an OD scheme) in the band of one level step
 * either side of level h: when it enters and leaves the band (from the
 * levels above and below; a trajectory starting inside the band enters it
 * at its start), where it crosses h, and its Koopman weight normalised so
 * that the body's sampled weights sum to 1. */
typedef struct pipe_crossing {
  double t_in_s, t_out_s, east_m, north_m, weight;
} pipe_crossing_t;

/* Body b's sampled trajectories that reach level h_agl_m (a level of the
 * grid; otherwise none), at most max of them in sampler order.  Returns how
 * many were written. */
size_t pipe_crossings(const pipe_t *p, int body, double h_agl_m, pipe_crossing_t *out,
                      size_t max);

/* Integrator work of the last computation: one body's, or all (body < 0);
 * steps summed over the threads' batches. */
traj_stats_t pipe_stats(const pipe_t *p, int body);

#endif
