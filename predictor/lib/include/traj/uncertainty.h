/*
 * The uncertainty model of Zou 2024 section 2.2: eleven independent normal
 * factors, each truncated at +-3 sigma, their joint density f_0 on the box,
 * and the mapping from a point of the unit cube to a deployment state and a
 * model perturbation.  Factors whose 3-sigma width is 0 are certain and take
 * no dimension of the cube.
 */
#ifndef TRAJ_UNCERTAINTY_H
#define TRAJ_UNCERTAINTY_H

#include <stdbool.h>

#include "fp/mission.h"
#include "traj/model.h"

/* Short names in Table 3 order (r, theta, phi, V, gamma, psi, m, C_d, rho,
 * psi_w, V_w). */
extern const char *const unc_factor_names[MF_COUNT];

/*
 * What a body's track has taught (traj/tracking.h; docs/model.md, "Learning
 * from the track"), as a posterior the samples' factors are mapped through:
 * each sample keeps its standardised prior deviate and takes the
 * posterior's mean and sigma, so the sampler, the weights and the
 * orthogonal design are unchanged.
 *   descent-rate factor k = drag x density / mass relative to the model's
 *   (only their product is identifiable from a fall): a sample's
 *   ln k_s = ln cd_scale + ln rho_scale - ln(1 + dmass / mass_kg) becomes
 *   rate_mean + rate_sigma ln k_s / rate_prior_sigma, carried by cd_scale
 *   (mass_kg 0: a part's, whose mass is known: no mass term);
 *   the wind's error: each sample's deviation from the sounding's wind,
 *   W ((1 + dV) R(dpsi) - 1), is scaled by wind_ratio (the posterior's
 *   sigma over the prior's; > 1 when the track contradicts the prior), and
 *   the posterior mean (wind_east_mps, wind_north_mps at heights
 *   wind_h_agl_m, ascending, linear between, the ends held beyond; n_wind
 *   0: none; borrowed) is added to the sounding's wind;
 *   the descent-rate factor's height profile (n_rate 0: none, the factor
 *   the same at every height): ln k at heights rate_h_agl_m (ascending,
 *   linear between, the ends held beyond; borrowed) is rate_mean +
 *   rate_dlnk, which pipe_compute() carries by the density of its copy of
 *   the air (k is drag x density / mass: only the product acts).
 */
typedef struct unc_learn {
  bool on;
  double rate_mean, rate_sigma, rate_prior_sigma;
  double mass_kg;
  double wind_ratio;
  size_t n_wind;
  const double *wind_h_agl_m, *wind_east_mps, *wind_north_mps;
  size_t n_rate;
  const double *rate_h_agl_m, *rate_dlnk;
} unc_learn_t;

typedef struct unc_model {
  int dim;                     /* number of uncertain factors */
  int factor[MF_COUNT];        /* dimension k -> factor */
  double three_sigma[MF_COUNT];
  double dep_lat_deg, dep_lon_deg, dep_alt_m, dep_speed_mps, dep_fpa_deg, dep_az_deg;
  bool track;                  /* initial state = track_y + ENU offsets */
  bool wind_additive;          /* sounding wind model: psi_w, V_w slots are the east and
                                  north wind errors in units of sigma(h) */
  double wind_err_gain;        /* their scale: k_eff of the layer below the start over
                                  the table's (1 from the deployment) */
  double track_y[6];
  unc_learn_t learn;           /* on: the samples' factors mapped through it */
} unc_model_t;

void unc_init(unc_model_t *u, const mission_t *m);

/* Deviations (in each factor's unit, 0 for certain factors) of the point
 * `x` of the unit cube (dim coordinates in [0, 1]): uniform in the box
 * [-3 sigma, +3 sigma], as the paper samples it. */
void unc_from_unit(const unc_model_t *u, const double *x, double dev[MF_COUNT]);

/* Deviations of the point `x` of the unit cube sent through each factor's
 * inverse truncated-normal CDF, F^-1(x) = sigma Phi^-1(Phi(-3) + x (Phi(3) -
 * Phi(-3))): a uniform point becomes a draw of f_0 itself. */
void unc_from_unit_f0(const unc_model_t *u, const double *x, double dev[MF_COUNT]);

/* The sample of point `x` under estimator `method`: its deviations, and
 * returned its log-weight in eq. (16) up to a common constant, log f_0 /
 * q for the density q the points follow: log f_0 for the paper's box
 * (q uniform), 0 for MISSION_ESTIMATOR_F0 (q = f_0, equal weights). */
double unc_sample(const unc_model_t *u, mission_estimator_t method, const double *x,
                  double dev[MF_COUNT]);

/* The defensive mixture's tail component g (docs/model.md, "Tails"): the
 * factors in `mask` (bit f: factor f) N(0, (lambda sigma)^2) truncated to
 * the same [-3 sigma, 3 sigma] as f_0, by their inverse CDF (as
 * unc_from_unit_f0() with sigma widened), the others f_0; returns
 * log(g / f_0) at the deviations, for the mixture's weights. */
double unc_sample_widened(const unc_model_t *u, double lambda, unsigned mask, const double *x,
                          double dev[MF_COUNT]);
/* log(g / f_0) of unc_sample_widened()'s g at deviations dev. */
double unc_log_widened_ratio(const unc_model_t *u, double lambda, unsigned mask,
                             const double dev[MF_COUNT]);

/* The name of an estimator ("f0", "paper"; "?" otherwise). */
const char *unc_method_name(mission_estimator_t method);

/* Deviations of an orthogonal-design run: level 1 = -3 sigma, 2 = +3 sigma. */
void unc_from_levels(const unc_model_t *u, const int level[MF_COUNT], double dev[MF_COUNT]);

/* log f_0: the joint density of the truncated normals at `dev`
 * (normalised on the box; -INFINITY outside it). */
double unc_log_density(const unc_model_t *u, const double dev[MF_COUNT]);

/* Re-prediction from a tracked state: the six initial-state factors become
 * ENU offsets (position 3-sigma pos_3s_m on e, n, u in the slots of
 * longitude, latitude, altitude; velocity vel_3s_mps on ve, vn, vu in those
 * of speed, flight path, azimuth), and unc_apply() adds them to track_y. */
void unc_set_track(unc_model_t *u, const double track_y[6], double pos_3s_m, double vel_3s_mps);

/* Sounding wind model, a start below the deployment (re-prediction from a
 * track at h_start_agl_m): the fully correlated deviate's scale k_eff for the
 * layer left to fall (traj_wind_error_k_eff()), so that the drift variance
 * of the remaining fall stays the correlated model's.  No-op in paper mode. */
void unc_set_wind_layer(unc_model_t *u, const traj_scenario_t *s, double h_start_agl_m);

/* Initial state and model perturbation of a sample with deviations `dev`
 * (through u->learn when it is on). */
void unc_apply(const unc_model_t *u, const traj_scenario_t *s, const double dev[MF_COUNT],
               double y0[6], traj_sample_t *smp);

/* A sample's drag and wind factors mapped through what was learned (the
 * mean wind is the scenario's, pipe_compute() adds it to the air). */
void unc_learn_apply(const unc_learn_t *l, traj_sample_t *smp);

/* The learned mean wind error (east, north m/s) at height h_agl_m: 0, 0
 * when there is none. */
void unc_learn_wind(const unc_learn_t *l, double h_agl_m, double *e_mps, double *n_mps);

/* The learned departure of ln k at height h_agl_m from rate_mean: 0 when
 * there is no profile. */
double unc_learn_rate(const unc_learn_t *l, double h_agl_m);

#endif
