/*
 * The nominal (unperturbed) descent of every body: the capsule from the
 * deployment state, then each part from the capsule's state at its
 * separation.  Used by `predictor nominal`, the benchmark and the tests.
 */
#ifndef TRAJ_NOMINAL_H
#define TRAJ_NOMINAL_H

#include "traj/descent.h"

#define TRAJ_NOMINAL_MAX_LEVELS 128

typedef struct traj_nominal_body {
  char name[MISSION_NAME_LEN];
  traj_result_t res;
  size_t n_levels;
  double h_agl_m[TRAJ_NOMINAL_MAX_LEVELS];
  double t_s[TRAJ_NOMINAL_MAX_LEVELS], east_m[TRAJ_NOMINAL_MAX_LEVELS],
      north_m[TRAJ_NOMINAL_MAX_LEVELS];
  traj_stats_t stats;
} traj_nominal_body_t;

typedef struct traj_nominal {
  int n_bodies;
  traj_nominal_body_t body[TRAJ_MAX_BODIES];
} traj_nominal_t;

/* Run every body of `s` with `it` (max_samples >= 1), reporting crossings of
 * the n_levels heights above the site in h_agl_m (at most
 * TRAJ_NOMINAL_MAX_LEVELS).  On error *out is unspecified. */
fp_status_t traj_run_nominal(traj_integrator_t *it, const traj_scenario_t *s,
                             const double *h_agl_m, size_t n_levels, traj_nominal_t *out,
                             fp_error_t *err);

/* The whole kilometres above the site below the deployment height:
 * 1000, 2000, ... m.  Returns how many were written (at most max). */
size_t traj_km_levels(const traj_scenario_t *s, double *h_agl_m, size_t max);

#endif
