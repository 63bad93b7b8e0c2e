/*
 * The air a body falls through: density and horizontal wind tabulated on a
 * uniform altitude grid, so the right-hand side looks them up in O(1).
 * Built once per sounding from US76 (or the sounding's own temperature and
 * pressure, where it has them) and the sounding's winds, with the sigma of
 * the additive wind error (0 unless traj_air_set_wind_sigma() set it).
 * Invariant: node k holds the values at alt0_m + k * step_m, k < n.
 */
#ifndef TRAJ_AIR_H
#define TRAJ_AIR_H

#include <stddef.h>

#include "fp/status.h"
#include "fp/wind.h"
#include "fp/wind_error.h"

#define TRAJ_AIR_COLS 4

typedef struct traj_air {
  double alt0_m, step_m, inv_step;
  size_t n;
  /* rho kg/m^3, wind toward east m/s, toward north m/s, sigma of the additive
   * wind error m/s (each component; 0: none); owned */
  double (*node)[TRAJ_AIR_COLS];
} traj_air_t;

/* Tabulate from alt_min_m to alt_max_m (MSL) every step_m.  Within the
 * sounding's altitude range a sounding with temperature and pressure gives
 * the density (T linear, ln p linear in altitude); outside it, US76 scaled to
 * meet the sounding at its end.  Allocates; free with traj_air_destroy(). */
fp_status_t traj_air_create(traj_air_t *air, const wind_profile_t *w, double alt_min_m,
                            double alt_max_m, double step_m, fp_error_t *err);

/* Fill the additive wind error's sigma column: k_eff * sigma(age_s, dist_m,
 * h) of model m at every node (fp/wind_error.h). */
void traj_air_set_wind_sigma(traj_air_t *air, const wind_error_model_t *m, double age_s,
                             double dist_m, double k_eff);

/* The mixed layer of model m (fp/wind_error.h, ml_*; nothing without one)
 * over a surface at site_msl_m, applied to a table whose sigma column
 * traj_air_set_wind_sigma() filled: in the lowest ml_depth_m the wind
 * becomes the prior's mean, the sounding's with its shear about its layer
 * mean damped (wind_error_ml_mean(); the mean at WIND_ERROR_ML_MEAN_STEP_M
 * steps of the table), and sigma the spread about it
 * (wind_error_ml_sigma_factor()), so the sampler (from the first fix on)
 * and the learner (tracking.c) use one prior.  Call once. */
void traj_air_set_mixed_layer(traj_air_t *air, const wind_error_model_t *m, double site_msl_m);

/* The sampler's wind deviate wind_error_deviate() (the fitted t's
 * quantile at the normal deviate's probability; fp/wind_error.h) in a
 * table of TRAJ_WIND_DEV_N nodes on [0, 3] (the truncated normal's range;
 * odd in z), linear between: GSL's t quantile costs ~4 us, two per sample;
 * the table's error is h^2 / 8 max|q''|: 1.2e-5 of a sigma at the fitted
 * nu, 2.5e-5 at nu 3 (test_wind_error). */
#define TRAJ_WIND_DEV_N 601
#define TRAJ_WIND_DEV_STEP (3.0 / (TRAJ_WIND_DEV_N - 1))
void traj_wind_deviate_table(const wind_error_model_t *m, double tab[TRAJ_WIND_DEV_N]);
/* The tabulated deviate at z (exact beyond +-3). */
double traj_wind_deviate(const wind_error_model_t *m, const double tab[TRAJ_WIND_DEV_N],
                         double z);

/* The factor k_eff that makes one standard-normal deviate scaled by
 * k_eff * sigma(h) (fully correlated in height) give the same variance of
 * the height-mean wind error over [h_lo_m, h_hi_m] as the model's
 * correlated error: the drift variance of a body falling at constant speed
 * through that layer (docs/model.md, "Wind error from data"); h_lo_m is
 * the surface, above which the mixed layer's sigma factor holds
 * (wind_error_ml_sigma_factor()).  The model's correlation: with a mixed
 * layer the learner's (wind_error_ml_corr()), else exp(-d / L). */
double traj_wind_error_k_eff(const wind_error_model_t *m, double age_s, double dist_m,
                             double h_lo_m, double h_hi_m);

/* Frees the table; safe on a zeroed or already destroyed table. */
void traj_air_destroy(traj_air_t *air);

/* Linear interpolation in the table; clamps beyond its ends. */
static inline void traj_air_at(const traj_air_t *a, double alt_msl_m, double out[TRAJ_AIR_COLS])
{
  double x = (alt_msl_m - a->alt0_m) * a->inv_step;
  size_t k;
  double w;
  if (x <= 0.0) {
    k = 0;
    w = 0.0;
  } else if (x >= (double)(a->n - 1)) {
    k = a->n - 2;
    w = 1.0;
  } else {
    k = (size_t)x;
    w = x - (double)k;
  }
  const double *p = a->node[k], *q = a->node[k + 1];
  out[0] = p[0] + w * (q[0] - p[0]);
  out[1] = p[1] + w * (q[1] - p[1]);
  out[2] = p[2] + w * (q[2] - p[2]);
  out[3] = p[3] + w * (q[3] - p[3]);
}

/* Density from the sounding / US76 rule above, without the table. */
double traj_air_density_exact(const wind_profile_t *w, double alt_msl_m);

#endif
