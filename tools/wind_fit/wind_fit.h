/*
 * The fit of the sounding's wind-error model (fp/wind_error.h) on recorded
 * descents: each descent paired with its predecessors of the same platform
 * and day, both binned in height, and the difference of their winds at the
 * same height fitted by maximum likelihood as a function of the pair's age,
 * distance and the height (docs/model.md, "Wind error from data"); and the
 * checks of the model on the hindcast's own pairs (its correlation in height,
 * the wind part of the landing error: docs/model.md, "The ceiling").
 *
 * Invariant of a wf_data_t from wf_pairs(): obs[] are grouped by pair
 * (obs of pair p are contiguous, in increasing height, on the common grid of
 * bin_m), and pair[] says for each pair its flight and its first obs.
 */
#ifndef WIND_FIT_H
#define WIND_FIT_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/descent_file.h"
#include "fp/status.h"
#include "fp/wind_error.h"
#include "hindcast_core.h"

typedef struct wf_obs {
  double age_s, dist_m, h_m;
  double de_mps, dn_mps;     /* later descent's wind minus the predecessor's */
  double se_mps, sn_mps;     /* the predecessor's wind (the sounding), east, north */
} wf_obs_t;

typedef struct wf_pair {
  int flight;                /* index of platform and day */
  size_t later, earlier;     /* descent indices */
  size_t first, n;           /* its obs */
  double age_s, dist_m;
  bool latest;               /* `earlier` is the sounding the hindcast gives
                                `later` (fp_descent_predecessor()) */
} wf_pair_t;

typedef struct wf_data {
  size_t n_obs, n_pairs;
  wf_obs_t *obs;
  wf_pair_t *pair;
  int n_flights;
  char flight_name[32][32];  /* "HALO_20200122" */
  double bin_m;
} wf_data_t;

#define WF_MAX_FLIGHTS 32
/* The hindcast's sounding ages: a predecessor 2 to 60 min older. */
#define WF_AGE_MIN_S HC_SOUNDING_MIN_AGE_S
#define WF_AGE_MAX_S HC_SOUNDING_MAX_AGE_S

/* Pair descents d[0..n) (each with every predecessor of the same platform and
 * day released WF_AGE_MIN_S..WF_AGE_MAX_S before it; latest_only: with the
 * hindcast's sounding alone, fp_descent_predecessor()), binning both in bins
 * of bin_m; descents whose profile cannot be binned are left out with a line
 * on stderr.  Allocates; free with wf_data_free(). */
fp_status_t wf_pairs(const fp_descent_t *d, size_t n, double bin_m, bool latest_only,
                     wf_data_t *out, fp_error_t *err);
void wf_data_free(wf_data_t *w);

/* The deployment position of a descent, as the hindcast fits it
 * (fp_descent_fit_state() over the first fit_window_s; the first fix if
 * that fails). */
void wf_deploy_position(const fp_descent_t *d, double *lat_deg, double *lon_deg);

/* Fit the model on the obs of the pairs whose flight is not `skip_flight`
 * (-1: all).  `nodes_h_m` (n_nodes) fix the height factor's nodes.  The
 * standard errors are the sandwich (cluster-robust, pairs as clusters) ones;
 * the correlation length comes from the standardised residuals'
 * autocorrelation in height. */
fp_status_t wf_fit(const wf_data_t *w, int skip_flight, const double *nodes_h_m, int n_nodes,
                   wind_error_model_t *out, fp_error_t *err);

/* Spread of the standardised errors z = e / sigma on the obs of one flight
 * (or all: flight = -1; or all but one: flight = -2 - k), both components:
 * rms of z, share of |z| < 1.645, and the pair-mean spread: the rms over
 * pairs of the height-mean error divided by its model sigma under the
 * correlation in height (rms_pair_corr) and fully correlated (rms_pair_full). */
typedef struct wf_spread {
  size_t n_obs, n_pairs;
  double rms_z, in90;
  double rms_pair_corr, rms_pair_full;
} wf_spread_t;

/* Over the obs matching the selection and, when age/dist bounds are finite,
 * the pairs with age in [age_lo, age_hi) and distance in [dist_lo, dist_hi). */
void wf_spread(const wf_data_t *w, const wind_error_model_t *m, int flight, double age_lo,
               double age_hi, double dist_lo, double dist_hi, wf_spread_t *out);

/* The standardised height-mean errors of the layer at or below top_m
 * (INFINITY: the whole common profile), two per pair (east, north): the
 * mean error over the pair's bins in the layer over its model sigma under
 * the correlation in height, the quantity a fall through the layer
 * integrates (the landing's drift).  Pairs of the selection (as
 * wf_spread(); latest_only: only each descent's youngest predecessor)
 * with at least 2 bins in the layer; u holds 2 n_pairs; returns how many
 * it wrote. */
size_t wf_layer_deviates(const wf_data_t *w, const wind_error_model_t *m, int flight,
                         bool latest_only, double top_m, double *u);
/* The same with the mixed layer (m's ml_*): the error about the layer's
 * prior mean (wind_error_ml_mean()), sigma times its factor
 * (wind_error_ml_sigma_factor()) and the learner's correlation
 * (wind_error_ml_corr(), the Matern of the fitted lengths without a layer):
 * the height-mean spread of the prior the learner uses, and with
 * traj_wind_error_k_eff() the sampler's. */
size_t wf_layer_deviates_ml(const wf_data_t *w, const wind_error_model_t *m, int flight,
                            bool latest_only, double top_m, double *u);
/* The same under the sampler's spread model: the layer's prior mean and
 * sigma factor where m has a layer, the correlation
 * wind_error_sampler_corr() (traj_wind_error_k_eff()'s): the deviate the
 * sampler's one t per fall stands for.  Without a layer it is
 * wf_layer_deviates(); with one, wf_layer_deviates_ml(). */
size_t wf_layer_deviates_sampler(const wf_data_t *w, const wind_error_model_t *m, int flight,
                                 bool latest_only, double top_m, double *u);

/* The shape of a sample u[0..n) against a Student t of nu degrees of
 * freedom scaled to unit variance (the Gaussian fit's: same variance), by
 * maximum likelihood over nu in (2, WF_NU_MAX] (WF_NU_MAX: indistinguishable
 * from the normal).  ll_t and ll_normal are the log-likelihoods at the
 * fitted nu and under N(0, 1); nu_free and scale_free the joint fit of nu
 * and the t's scale (a check of the fixed variance); kurtosis the sample's
 * (3 for a normal). */
#define WF_NU_MAX 1000.0
typedef struct wf_tail_fit {
  size_t n;
  double nu, nu_se, ll_t, ll_normal;  /* nu_se: from the likelihood's curvature,
                                         the values taken as independent */
  double nu_free, scale_free;
  double rms, kurtosis;
} wf_tail_fit_t;
void wf_fit_nu(const double *u, size_t n, wf_tail_fit_t *out);

/* The layers whose height-mean errors the tail fit pools: falls from
 * every height (INFINITY: the whole common profile), about the first fix
 * and 600, 300 and 120 s before a sonde's splash. */
#define WF_N_TAIL_LAYERS 4
extern const double wf_tail_layer_top_m[WF_N_TAIL_LAYERS];

/* The model's nu: the unit-variance t fitted (wf_fit_nu()) to the layer
 * deviates under the sampler's spread model (wf_layer_deviates_sampler():
 * with m's mixed layer, so fit it first) of every layer of
 * wf_tail_layer_top_m pooled (a composite
 * likelihood: the layers of one pair are nested, so nu_se understates),
 * for each descent's youngest predecessor only: the sounding a range (and
 * the hindcast) uses, whose errors are heavier-tailed than those of the
 * older and farther pairs the sigma is fitted on.  Selection `flight` as
 * wf_spread().  Returns the values used (0: none, *out zeroed). */
size_t wf_fit_model_nu(const wf_data_t *w, const wind_error_model_t *m, int flight,
                       wf_tail_fit_t *out);
/* The same on the deviates about the sounding under exp(-d / L)
 * (wf_layer_deviates(): m's layer ignored), the spread model nu was fitted
 * on before the sampler took the layer's (kept for the held-out
 * comparison). */
size_t wf_fit_model_nu_exp(const wf_data_t *w, const wind_error_model_t *m, int flight,
                           wf_tail_fit_t *out);

/* Log-density of the unit-variance Student t with nu > 2 at x (nu >=
 * WF_NU_MAX or infinite: the standard normal's). */
double wf_t_unit_logpdf(double x, double nu);

/* Write the model as a C file defining wind_error_default. */
fp_status_t wf_write_c(const wind_error_model_t *m, const char *path, const char *command,
                       fp_error_t *err);

/* The skill of the error's conditional mean below a height (what the
 * learning from the track carries down the remaining fall): for every bin of
 * the pairs of `flight` (-1: all) at h0 in [h0_lo, h0_hi), the mean error over
 * the pair's bins below h0 predicted from the error at h0 alone, as the
 * model's conditional mean beta e(h0), beta = mean over the bins below of
 * rho(h0, h) sigma(h) / sigma(h0); rms per component of the prediction's
 * error, for rho: [0] none (beta = 0, the sounding alone), [1] exp(-d / L),
 * [2] Matern 3/2 over corr_length_m, [3] Matern 3/2 with the fitted length
 * per height (wind_error_corr_m32()). */
#define WF_COND_KINDS 4
void wf_cond_skill(const wf_data_t *w, const wind_error_model_t *m, int flight, double h0_lo,
                   double h0_hi, double rms[WF_COND_KINDS], size_t *n_cases);

/* The product correlation of the standardised errors z = e / sigma(m) at
 * lags of k bins (k = 1..nlag <= WF_MAX_LAG), over the pairs of the
 * selection (as wf_spread(); latest_only: the hindcast's soundings only)
 * and the pairs of bins whose midpoint lies in [mid_lo, mid_hi):
 * r = sum x y / sqrt(sum x^2 sum y^2), east (r[k][0]), north ([1]) and both
 * pooled ([2]); cnt[k] the products (per component).  Zero where none. */
#define WF_MAX_LAG 64
void wf_lag_corr(const wf_data_t *w, const wind_error_model_t *m, int flight,
                 bool latest_only, double mid_lo, double mid_hi, int nlag,
                 double r[][3], double *cnt);

/* The wind part of one prediction's landing error (docs/model.md, "The
 * ceiling"): descent d from its fix i to its last, each step between
 * consecutive fixes taking its true duration dt at its mid-height h, with
 * `truth` the descent's own binned wind and `snd` the sounding (wind_at()).
 * Vectors (east, north; m):
 *   err_snd   = sum (truth(h) - snd(h)) dt            the sounding's (SondeHub's
 *                                                     winds: beta = 0)
 *   err_above = mean(truth - snd over [h0, h0 + above_m]) x fall time
 *               (h0 the height of fix i): what a mean error below predicted
 *               as beta times the error over the layer above removes, so the
 *               wind part is err_snd - beta err_above;
 *   dev_truth = sum (truth(h) - mean truth over the layer above) dt
 *   shear_snd = sum (snd(h) - mean snd over the layer above) dt: the wind
 *               carried down from the layer above with the sounding's shear
 *               scaled by k leaves dev_truth - k shear_snd (k = 1: beta = 1).
 * The layer's mean is the midpoint rule over 10 m slices.  FP_ERR_RANGE when
 * i is the last fix or above_m is not in (0, 2000]. */
typedef struct wf_wind_part {
  double h0_m, fall_s;
  double err_snd[2], err_above[2], dev_truth[2], shear_snd[2];
} wf_wind_part_t;
fp_status_t wf_wind_part(const fp_descent_t *d, size_t i, const wind_profile_t *truth,
                         const wind_profile_t *snd, double above_m, wf_wind_part_t *out,
                         fp_error_t *err);

/* The median over p[0..n) of |err_snd - beta err_above| (shear false) or
 * |dev_truth - x shear_snd| (shear true), m; work holds n values.  NAN when
 * n is 0. */
double wf_wind_part_median(const wf_wind_part_t *p, size_t n, double x, bool shear,
                           double *work);
/* "HALO_20200122" from "HALO_20200122_151815": platform and day. */
void wf_flight_of(const char *name, char out[32]);

/*
 * The descent-rate factor's trend in height (docs/model.md, "The
 * descent-rate factor's trend"): per descent, over its steady fall (from
 * WF_RATE_SETTLE_S after its deployment, fp_descent_fit_deployment(), to
 * the surface), windows of WF_RATE_WINDOW_S between fixes with the sonde's
 * own pressure and temperature at both ends give y = ln k + const =
 * -2 ln v - ln rho (rho ~ p / T: the gas constant cancels) at x = ln rho;
 * the descent's slope b = dy / dx by least squares (at least
 * WF_RATE_MIN_WINDOWS windows spanning WF_RATE_MIN_SPAN in x).  The prior:
 * the mean slope over the descents, and its sigma the rms of each descent's
 * slope about the mean of the other flights' (left out one flight at a
 * time: the spread a new flight's descent shows, not the fit's).
 */
#define WF_RATE_SETTLE_S 30.0
#define WF_RATE_WINDOW_S 10.0
#define WF_RATE_MIN_WINDOWS 20
#define WF_RATE_MIN_SPAN 0.3
#define WF_RATE_BINS 10            /* the profile's height bins, 1 km each */
typedef struct wf_rate_fit {
  size_t n_descents;               /* with a slope */
  double slope_mean, slope_sd;     /* over all descents */
  double heldout_rms;              /* each about the other flights' mean */
  int n_flights;
  char flight_name[WF_MAX_FLIGHTS][32];
  size_t flight_n[WF_MAX_FLIGHTS];
  double flight_mean[WF_MAX_FLIGHTS], flight_heldout_mean[WF_MAX_FLIGHTS];
  double flight_heldout_rms[WF_MAX_FLIGHTS];
  /* the mean profile: per 1 km bin, the descents' mean of y minus their
   * own y below 500 m, and of x likewise (the trend's check: bin_dy ~
   * slope_mean bin_dx) */
  size_t bin_n[WF_RATE_BINS];
  double bin_dy[WF_RATE_BINS], bin_dx[WF_RATE_BINS], bin_sd[WF_RATE_BINS];
} wf_rate_fit_t;
void wf_rate_fit(const fp_descent_t *d, size_t n, wf_rate_fit_t *out);

/* The mixed layer (fp/wind_error.h, ml_*): in the lowest D above the
 * surface the truth's wind departs from the layer's mean only by f times
 * the sounding's departure, the error is a part common to the layer (share
 * w of its variance, coupled to the error above by k) plus the Matern's, so
 * what the track shows in the layer is carried down.  The conditional
 * prediction of the mean error over a pair's bins below h0 from the error
 * seen over [h0, h0 + WF_ML_SEEN_M) (the model's conditional mean given
 * that one value): at each bin h below, the layer's prior mean (f - 1)(s(h)
 * - s_mean) (wind_error_ml_mean(); s_mean the sounding's mean over the
 * layer) plus sigma(h) / sigma(h0) wind_error_ml_corr(h, h0) times the
 * seen error less the layer's prior mean over the seen window.  Given D,
 * f, k and w are the least-squares fit of these predictions over the cases
 * with h0 in [WF_ML_H0_LO_M, WF_ML_H0_HI_M) of the pairs of `flight`
 * (selection as wf_spread(); latest_only: each descent's youngest
 * predecessor only, the sounding the hindcast uses), both components; D
 * the best of a grid (WF_ML_DEPTH_STEP_M up to WF_ML_DEPTH_MAX_M; 0: no
 * layer). */
#define WF_ML_SEEN_M 100.0
#define WF_ML_H0_LO_M 100.0
#define WF_ML_H0_HI_M 1500.0
#define WF_ML_DEPTH_STEP_M 50.0
#define WF_ML_DEPTH_MAX_M 1500.0
typedef struct wf_mixed_layer {
  double depth_m, shear_factor, coupling, common;
  double rms, rms_none_layer;  /* of the fit's cases: with the layer, with D = 0 */
  size_t n_cases;
} wf_mixed_layer_t;
void wf_fit_mixed_layer(const wf_data_t *w, const wind_error_model_t *m, int flight,
                        bool latest_only, wf_mixed_layer_t *out);

/* The fit at a given depth over the cases with h0 in [lo, hi) of all
 * flights (the criterion's profile in depth; rms_none_layer not set). */
void wf_ml_profile(const wf_data_t *w, const wind_error_model_t *m, bool latest_only,
                   double depth, double lo, double hi, wf_mixed_layer_t *out);

/* The held-out skill of the mixed layer: rms per component (m/s) of the
 * prediction above of the mean error below h0 for h0 in [h0_lo, h0_hi), for
 * [0] none (the sounding alone), [1] the Matern 3/2 of the fitted lengths
 * without a layer (m's ml_depth_m taken as 0), [2] with m's layer. */
#define WF_ML_KINDS 3
void wf_ml_skill(const wf_data_t *w, const wind_error_model_t *m, int flight, bool latest_only,
                 double h0_lo, double h0_hi, double rms[WF_ML_KINDS], size_t *n_cases);

/* The mixed layer's spread (fp/wind_error.h, ml_sigma_factor): over the
 * bins with h in [h_lo, h_hi) inside m's layer (h < ml_depth_m) of the
 * pairs of `flight` (selection as wf_spread(); latest_only: youngest
 * predecessors), both components, rms_raw the rms of e / sigma (e the
 * error about the sounding, sigma the model's, wind_error_sigma_mps()) and
 * rms the rms of z = r / (q sigma), r = e - wind_error_ml_mean() the
 * residual about the layer's prior mean (the sounding's mean over the layer
 * at WIND_ERROR_ML_MEAN_STEP_M steps), q = wind_error_ml_sigma_factor();
 * in90 the share of |z| < 1.645.  With m's ml_sigma_factor 0 (q = 1), rms
 * is the factor's maximum likelihood estimate under a normal
 * (wf_fit_ml_sigma_factor()). */
typedef struct wf_ml_spread {
  double rms_raw, rms, in90;
  size_t n_bins;              /* bins (each with two components) */
} wf_ml_spread_t;
void wf_ml_spread(const wf_data_t *w, const wind_error_model_t *m, int flight, bool latest_only,
                  double h_lo, double h_hi, wf_ml_spread_t *out);
/* The factor fitted over the whole layer: the rms of r / sigma (1 without
 * a layer or bins). */
double wf_fit_ml_sigma_factor(const wf_data_t *w, const wind_error_model_t *m, int flight,
                              bool latest_only);

#endif
