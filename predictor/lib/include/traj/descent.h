/*
 * Integration of one body's descent for a batch of samples with SUNDIALS
 * ARKODE (ERKStep, Dormand-Prince 5(4)), through the body's phases, with
 * each sample's crossings of a list of altitude levels and its landing at
 * the site altitude found inside the step from the step's cubic Hermite
 * interpolant (the same dense output ARKODE uses), never by overshooting.
 *
 * A batch is one ODE system of 6 states per sample: the phase times are
 * common to all samples, so one integrator serves them all; the error norm is
 * the maximum over samples of each sample's RMS norm, so no sample's
 * accuracy is averaged away, and a landed sample is frozen and leaves the
 * norm.  The integrator's memory is created once (traj_integrator_create)
 * and reset per call.
 */
#ifndef TRAJ_DESCENT_H
#define TRAJ_DESCENT_H

#include <stddef.h>

#include "fp/status.h"
#include "traj/model.h"

typedef struct traj_integrator traj_integrator_t;

/* Per-sample result of traj_integrate(). */
typedef struct traj_result {
  double t_land_s;          /* time of reaching the site altitude */
  double land[3];           /* ENU position there (up is ~0 by construction) */
  double vel_land[3];       /* ENU velocity there */
  /* State of the capsule at each part's separation (index = part index),
   * NAN when the sample started after it or landed before it. */
  double sep_state[MISSION_MAX_PARTS][6];
} traj_result_t;

/* Altitude levels to report, and where to put each sample's crossing.
 * Arrays t_s, east_m, north_m have n_samples * n entries, sample-major
 * (sample i, level j at [i * n + j]).  A level never crossed gets NAN.  For
 * a body that goes down and up again the last downward crossing is kept:
 * that is the latest time the body is at or above the level. */
typedef struct traj_levels {
  size_t n;
  const double *h_agl_m;    /* heights above the site, strictly ascending */
  double *t_s, *east_m, *north_m;
} traj_levels_t;

/* States at given times, for every sample: y has n_samples * n * 6
 * entries (sample i, time k at [(i * n + k) * 6]); times ascending; a time
 * before the start or after the landing gets NAN. */
typedef struct traj_times {
  size_t n;
  const double *t_s;
  double *y;
} traj_times_t;

typedef struct traj_stats {
  long steps;
  long rhs_evals;           /* sample right-hand sides evaluated */
} traj_stats_t;

/* Integrator for batches of up to max_samples samples.  NULL on failure
 * (err filled).  Destroy with traj_integrator_destroy (NULL is a no-op). */
traj_integrator_t *traj_integrator_create(size_t max_samples, fp_error_t *err);
void traj_integrator_destroy(traj_integrator_t *it);

/*
 * Integrate body `body` of scenario `s` for n samples from time t0_s.
 *   y0:      6 * n initial states (ENU position m, velocity m/s), sample-major
 *   samples: n perturbations (NULL: all nominal)
 *   res:     n results (written)
 *   levels:  NULL, or the levels to report
 * Tolerances, step limit and maximum descent time come from the scenario.
 * A sample that starts at or below the site altitude has landed already:
 * its landing is its start (time t0_s, that position and velocity) and it
 * crosses no level.
 * Returns FP_OK, FP_ERR_ARG, FP_ERR_INTEGRATOR (SUNDIALS failed; the message
 * has its flag) or FP_ERR_NOT_LANDED (some sample had not landed after
 * max_descent_s or max_steps).  On error res and levels are unspecified.
 */
fp_status_t traj_integrate(traj_integrator_t *it, const traj_scenario_t *s, int body,
                           double t0_s, size_t n, const double *y0,
                           const traj_sample_t *samples, traj_result_t *res,
                           const traj_levels_t *levels, fp_error_t *err);

/* The batched right-hand side that traj_integrate() uses, evaluated once:
 * dy (6 n) for states y (6 n) of n samples of `body` in its phase at time t.
 * For tests and diagnostics (it must equal traj_deriv() sample by sample). */
fp_status_t traj_integrator_eval_rhs(traj_integrator_t *it, const traj_scenario_t *s, int body,
                                     double t, size_t n, const double *y,
                                     const traj_sample_t *samples, double *dy, fp_error_t *err);

/* traj_integrate() that also reports each sample's state at the times in
 * `times` (may be NULL), from the same Hermite interpolant. */
fp_status_t traj_integrate_ex(traj_integrator_t *it, const traj_scenario_t *s, int body,
                              double t0_s, size_t n, const double *y0,
                              const traj_sample_t *samples, traj_result_t *res,
                              const traj_levels_t *levels, const traj_times_t *times,
                              fp_error_t *err);

/* Work counters of the last traj_integrate() call. */
traj_stats_t traj_integrator_stats(const traj_integrator_t *it);

#endif
