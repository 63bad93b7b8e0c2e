/*
 * A simulated tracked descent: the one truth that the benchmarks and
 * studies track (`predictor bench --learn`, fp_jitter_study), and its
 * noisy 1 Hz fixes.  No DDS.
 *
 *   sim_descent_t *sd = sim_descent_create(s, m, &opt, &err);
 *   while (sim_descent_next(sd, &fix))
 *     tracking_add_fix(tr, s, opt.body, &fix, &err);
 *   sim_descent_destroy(sd);
 *
 * The truth is the mission drawn off its model (SIM_DESCENT_DRAG_DEV,
 * SIM_DESCENT_WIND_SPEED_DEV, SIM_DESCENT_WIND_DIR_DEG through
 * unc_apply()): the capsule from deployment, a part from its separation
 * off that capsule (without the capsule's mass factor), integrated once at
 * create and sampled at the whole seconds 0 .. last_s after deployment.
 * The fixes are the truth at 1, 2, ... last_s s while the body is in the
 * air (a part not before its separation, no body after its landing), each
 * of its six states plus a Gaussian error (pos_sigma_m on position,
 * vel_sigma_mps on velocity; GSL's MT19937 seeded with `seed`, drawn in
 * state order fix by fix), with those sigmas as the fix's own.  The same
 * options give the same fixes to the bit on every run.
 */
#ifndef TRAJ_SIM_DESCENT_H
#define TRAJ_SIM_DESCENT_H

#include <stdbool.h>

#include "fp/mission.h"
#include "fp/status.h"
#include "traj/model.h"
#include "traj/tracking.h"

/* The truth's deviations off the model: drag +6 %, wind speed +15 % and
 * wind direction +6 deg (unc_apply()'s factors). */
#define SIM_DESCENT_DRAG_DEV 0.06
#define SIM_DESCENT_WIND_SPEED_DEV 0.15
#define SIM_DESCENT_WIND_DIR_DEG 6.0

typedef struct sim_descent sim_descent_t;

typedef struct sim_descent_opts {
  int body;                 /* the tracked body's index in the scenario */
  int last_s;               /* the truth up to this whole second (>= 1) */
  double pos_sigma_m;       /* fix errors, 1 sigma (> 0) */
  double vel_sigma_mps;
  unsigned long seed;       /* of the fixes' errors */
} sim_descent_opts_t;

/* The truth of body opt->body of scenario s (mission m's model), computed
 * here.  NULL on failure (err filled: FP_ERR_ARG for a bad option,
 * FP_ERR_NOMEM, or the integrator's error).  s and m are borrowed for the
 * call only.  Destroy with sim_descent_destroy (NULL is a no-op). */
sim_descent_t *sim_descent_create(const traj_scenario_t *s, const mission_t *m,
                                  const sim_descent_opts_t *opt, fp_error_t *err);
void sim_descent_destroy(sim_descent_t *sd);

/* The next fix in time order into *f (t_s its time after deployment, y the
 * truth plus its errors, the sigmas the options'); false when the track has
 * no more (f unchanged). */
bool sim_descent_next(sim_descent_t *sd, tracking_fix_t *f);

#endif
