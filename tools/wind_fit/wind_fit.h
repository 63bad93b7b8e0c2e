/*
 * The fit of the sounding's wind-error model (fp/wind_error.h) on recorded
 * descents: each descent paired with its predecessors of the same platform
 * and day, both binned in height, and the difference of their winds at the
 * same height fitted by maximum likelihood as a function of the pair's age,
 * distance and the height (docs/model.md, "Wind error from data").
 *
 * Invariant of a wf_data_t from wf_pairs(): obs[] are grouped by pair
 * (obs of pair p are contiguous, in increasing height, on the common grid of
 * bin_m), and pair[] says for each pair its flight and its first obs.
 */
#ifndef WIND_FIT_H
#define WIND_FIT_H

#include <stddef.h>

#include "fp/descent_file.h"
#include "fp/status.h"
#include "fp/wind_error.h"

typedef struct wf_obs {
  double age_s, dist_m, h_m;
  double de_mps, dn_mps;     /* later descent's wind minus the predecessor's */
} wf_obs_t;

typedef struct wf_pair {
  int flight;                /* index of platform and day */
  size_t later, earlier;     /* descent indices */
  size_t first, n;           /* its obs */
  double age_s, dist_m;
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
#define WF_AGE_MIN_S 120.0
#define WF_AGE_MAX_S 3600.0

/* Pair descents d[0..n) (each with every predecessor of the same platform and
 * day released WF_AGE_MIN_S..WF_AGE_MAX_S before it), binning both in bins of
 * bin_m; descents whose profile cannot be binned are left out with a line on
 * stderr.  Allocates; free with wf_data_free(). */
fp_status_t wf_pairs(const fp_descent_t *d, size_t n, double bin_m, wf_data_t *out,
                     fp_error_t *err);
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

#endif
