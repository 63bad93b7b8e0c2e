/*
 * Re-prediction from tracking: the one library path from a body's track to
 * the pipe request that re-predicts it, shared by `predictor run` (live,
 * one fix per BodyTrack) and `predictor hindcast` (offline, a recorded
 * descent fix by fix).  No DDS: fixes come in as plain ENU states.
 *
 *   tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
 *   per fix:   v = tracking_add_fix(tr, s, body, &fix, &err);   (accepted or why not)
 *   predict:   rq = pipe_request_from_mission(m);
 *              tracking_fill_request(tr, s, m, body, &rq, &err);
 *              pipe_compute(p, &rq, &r, &err);
 *   new model (DeploymentEvent): tracking_reset(tr): every body back to the prior.
 *
 * Per body it keeps the accepted fixes in a ring buffer (allocated at
 * create; the oldest dropped when full) and validates each new fix against
 * them: out of order, an impossible speed, a falling body climbing beyond
 * the fixes' sigma, or an innovation outside the gate of the track's own
 * prediction (an outlier) is rejected with its reason, counted, and changes
 * nothing else.  From the accepted fixes it learns what the fall reveals
 * (docs/model.md, "Learning from the track"): the descent-rate factor and
 * the wind's error, which tracking_fill_request() hands to the pipeline as
 * a posterior the sampled factors are mapped through.
 *
 * Ownership: the tracking_t owns its history; the scenario and mission are
 * borrowed per call (they may be rebuilt between calls: the history is in
 * the scenario's ENU frame, so a new frame, i.e. a new deployment, calls for
 * tracking_reset()).  A request filled by tracking_fill_request() points
 * into the tracking_t (its learned wind profile) and stays valid until the
 * next call on that body, tracking_reset() or tracking_destroy().
 */
#ifndef TRAJ_TRACKING_H
#define TRAJ_TRACKING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fp/mission.h"
#include "fp/status.h"
#include "traj/model.h"
#include "traj/pipeline.h"

/* Fixes kept per body: 1 Hz for 68 minutes, longer than any descent. */
#define TRACKING_DEFAULT_CAPACITY 4096

/* An impossible motion: faster than this between two fixes, beyond both
 * fixes' 3 sigma (a body under canopy falls at tens of m/s; the capsule
 * at parachute deployment at a few hundred at most; BodyTrack's velocity
 * fields are bounded at 400 m/s the same way, node_io.c). */
#define TRACKING_MAX_SPEED_MPS 400.0

/* One fix: time after deployment, ENU state in the scenario's frame, and
 * its 1-sigma position and velocity errors. */
typedef struct tracking_fix {
  double t_s;
  double y[6];
  double pos_sigma_m, vel_sigma_mps;
  double t_utc_s;             /* for the caller's records */
  uint32_t seq;
} tracking_fix_t;

typedef enum tracking_verdict {
  TRACKING_ACCEPTED = 0,
  TRACKING_STALE,             /* not newer than the body's last accepted fix */
  TRACKING_SPEED,             /* implies more than TRACKING_MAX_SPEED_MPS */
  TRACKING_CLIMB,             /* higher than the last fix beyond 3 sigma */
  TRACKING_OUTLIER,           /* outside the innovation gate */
  TRACKING_BAD_ARG            /* body out of range, NaN, sigma not > 0 */
} tracking_verdict_t;

/* The reject reason counted on NodeStatus: "track_stale", "track_speed",
 * "track_climb", "track_outlier", "track_invalid"; NULL for ACCEPTED. */
const char *tracking_reason(tracking_verdict_t v);

typedef struct tracking tracking_t;

/* capacity: fixes per body (>= 2).  NULL on failure (err filled). */
tracking_t *tracking_create(int capacity, fp_error_t *err);
void tracking_destroy(tracking_t *tr); /* NULL: no-op */

/* Forget every body's fixes, counts and what was learned. */
void tracking_reset(tracking_t *tr);

/* Validate fix f of body `body` of scenario s against the body's history
 * and keep it if it passes.  On a reject, err says what and by how much
 * and nothing but the body's reject count changes. */
tracking_verdict_t tracking_add_fix(tracking_t *tr, const traj_scenario_t *s, int body,
                                    const tracking_fix_t *f, fp_error_t *err);

/* The body's newest accepted fix, or NULL. */
const tracking_fix_t *tracking_last(const tracking_t *tr, int body);
int tracking_count(const tracking_t *tr, int body);    /* accepted fixes kept */
long tracking_rejected(const tracking_t *tr, int body); /* rejected since the reset */

/* Learning (docs/model.md, "Learning from the track"): velocities over
 * windows of at least TRACKING_WINDOW_S between fixes present (a window
 * never spans more than TRACKING_WINDOW_MAX_S: a gap ends it), of the
 * body's steady fall only (not within TRACKING_SETTLE_TAU time constants
 * v_t / g of a phase's start or inside an inflation); at most
 * TRACKING_MAX_WINDOWS, the newest.  The height correlation of the
 * descent-rate factor's density part: Matern 3/2 over TRACKING_RHO_CORR_M;
 * the wind error's: Matern 3/2 with the length per height fitted on real
 * descents (wind_error_corr_m32() of the scenario's wind error model, or of
 * wind_error_default under the paper's factors; fp/wind_error.h). */
#define TRACKING_WINDOW_S 10.0
#define TRACKING_WINDOW_MAX_S 30.0
#define TRACKING_SETTLE_TAU 5.0
#define TRACKING_MAX_WINDOWS 256
#define TRACKING_RHO_CORR_M 8000.0
/* The wind error's prior sigma per component is never below this (the
 * paper's relative factors give none where the sounding is calm). */
#define TRACKING_WIND_SIGMA_FLOOR_MPS 0.5
/* The heights of the remaining fall the posterior is evaluated at: fixed
 * to the site, not to the body (docs/model.md, "Why the boundary moves
 * between pipelines"): 0, then steps of TRACKING_GRID_STEP_M growing by
 * TRACKING_GRID_GROWTH each (20 m at the surface, 140 m at 2 km, 620 m at
 * 10 km), those below the body and the body's height the last; at most
 * TRACKING_GRID of them (the last step reaches beyond 70 km).  Laid anew
 * from the body's height at every fix, the same windows gave another
 * quadrature of the remaining fall each time, and the learned wind ratio
 * wobbled by +-1.5 % between windows. */
#define TRACKING_GRID 96
#define TRACKING_GRID_STEP_M 20.0
#define TRACKING_GRID_GROWTH 1.06

/* What a body's track has taught, as the last tracking_fill_request()
 * computed it: the posterior at the body's height (what the heights flown
 * show).  What the samples are mapped through (pipe_request_t.learn) is
 * the posterior over the remaining fall, weighted by the time spent at
 * each height (sqrt of the density): its mean wind error per height, and
 * for the descent-rate factor and the wind's sigma ratio the averages; with
 * a trend prior of the descent-rate factor (mission_t.rate_trend,
 * rate_trend_3sigma), its posterior mean per height too. */
typedef struct tracking_learned {
  bool on;                    /* at least one window learned from */
  int windows;                /* velocity windows learned from */
  int fixes_used;             /* accepted fixes those windows span */
  long fixes_rejected;        /* rejected since the reset, by any reason */
  double rate_factor;         /* exp(mean ln k): 1 = the model's descent rate factor */
  double rate_sigma;          /* sigma of ln k (relative sigma of k) */
  double rate_prior_sigma;
  double rate_inflation;      /* the prior's variance scaled by it (>= 1): consistency */
  double rate_trend;          /* d ln k / d ln rho, posterior mean (mission_t.rate_trend:
                                 the prior's; no trend prior: its 0) */
  double rate_trend_sigma, rate_trend_prior_sigma;
  double wind_east_mps, wind_north_mps; /* mean wind error at the body (track minus
                                           the prior's mean: the sounding's, its shear
                                           damped in the mixed layer) */
  double wind_sigma_mps, wind_prior_sigma_mps; /* per component */
  double wind_ratio;          /* posterior / prior sigma over the remaining fall (RMS),
                                 applied to the samples */
  double wind_inflation;      /* as rate_inflation, for the wind error */
} tracking_learned_t;

/* The body's learned state (all zero, on = false, before any). */
const tracking_learned_t *tracking_learned(const tracking_t *tr, int body);

/* Make rq a re-prediction of body `body` from its newest accepted fix:
 * track_body, track_t_s, track_y and the 3-sigma of the fix, and rq->learn
 * from what the body's history teaches (rq->learn.on false when it teaches
 * nothing yet).  FP_ERR_ARG when the body has no fix (rq unchanged). */
fp_status_t tracking_fill_request(tracking_t *tr, const traj_scenario_t *s, const mission_t *m,
                                  int body, pipe_request_t *rq, fp_error_t *err);

#endif
