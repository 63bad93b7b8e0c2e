/* The uncertainty model (see traj/uncertainty.h). */
#include "traj/uncertainty.h"

#include <gsl/gsl_cdf.h>
#include <math.h>
#include <string.h>

const char *const unc_factor_names[MF_COUNT] = { "r", "theta", "phi", "V", "gamma", "psi",
                                                 "m", "C_d", "rho", "psi_w", "V_w" };

static void set_dims(unc_model_t *u)
{
  u->dim = 0;
  for (int f = 0; f < MF_COUNT; f++)
    if (u->three_sigma[f] > 0.0)
      u->factor[u->dim++] = f;
}

void unc_set_track(unc_model_t *u, const double track_y[6], double pos_3s_m, double vel_3s_mps)
{
  u->track = true;
  for (int k = 0; k < 6; k++)
    u->track_y[k] = track_y[k];
  u->three_sigma[MF_LONGITUDE] = u->three_sigma[MF_LATITUDE] = u->three_sigma[MF_ALTITUDE] =
      pos_3s_m;
  u->three_sigma[MF_SPEED] = u->three_sigma[MF_FLIGHT_PATH] = u->three_sigma[MF_AZIMUTH] =
      vel_3s_mps;
  set_dims(u);
}

void unc_init(unc_model_t *u, const mission_t *m)
{
  u->track = false;
  memset(&u->learn, 0, sizeof u->learn);
  u->dim = 0;
  for (int f = 0; f < MF_COUNT; f++) {
    u->three_sigma[f] = m->three_sigma[f];
    if (m->three_sigma[f] > 0.0)
      u->factor[u->dim++] = f;
  }
  /* Sounding wind model: the two wind factors are the additive east and
   * north errors in units of sigma(h), standard normals truncated at 3. */
  u->wind_additive = m->wind_model == MISSION_WIND_SOUNDING;
  u->wind_err_gain = 1.0;
  if (u->wind_additive) {
    u->three_sigma[MF_WIND_DIR] = u->three_sigma[MF_WIND_SPEED] = 3.0;
    set_dims(u);
  }
  u->dep_lat_deg = m->deployment.latitude_deg;
  u->dep_lon_deg = m->deployment.longitude_deg;
  u->dep_alt_m = m->deployment.altitude_m;
  u->dep_speed_mps = m->deployment.speed_mps;
  u->dep_fpa_deg = m->deployment.flight_path_deg;
  u->dep_az_deg = m->deployment.azimuth_deg;
}

void unc_from_unit(const unc_model_t *u, const double *x, double dev[MF_COUNT])
{
  for (int f = 0; f < MF_COUNT; f++)
    dev[f] = 0.0;
  for (int k = 0; k < u->dim; k++) {
    int f = u->factor[k];
    dev[f] = (2.0 * x[k] - 1.0) * u->three_sigma[f];
  }
}

void unc_from_unit_f0(const unc_model_t *u, const double *x, double dev[MF_COUNT])
{
  double lo = gsl_cdf_ugaussian_P(-3.0), mass3 = 1.0 - 2.0 * lo;
  for (int f = 0; f < MF_COUNT; f++)
    dev[f] = 0.0;
  for (int k = 0; k < u->dim; k++) {
    int f = u->factor[k];
    /* Inverse truncated-normal CDF; the upper half by symmetry through
     * Phi^-1(lo + (1 - x) mass3), so that neither tail loses digits. */
    double xk = x[k] < 0.5 ? x[k] : 1.0 - x[k];
    double z = gsl_cdf_ugaussian_Pinv(lo + xk * mass3);
    z = fmax(-3.0, z); /* Pinv at lo itself may round a hair below -3 */
    dev[f] = (x[k] < 0.5 ? z : -z) * u->three_sigma[f] / 3.0;
  }
}

double unc_log_widened_ratio(const unc_model_t *u, double lambda, unsigned mask,
                             const double dev[MF_COUNT])
{
  /* per factor, z = dev / sigma: g / f_0 = [phi(z / lambda) / (lambda M(lambda))]
   * / [phi(z) / M(1)], M(l) = Phi(3 / l) - Phi(-3 / l) the truncation's mass */
  double m1 = 1.0 - 2.0 * gsl_cdf_ugaussian_P(-3.0);
  double ml = 1.0 - 2.0 * gsl_cdf_ugaussian_P(-3.0 / lambda);
  double c = log(m1 / (lambda * ml)), a = 0.5 * (1.0 - 1.0 / (lambda * lambda)), lr = 0.0;
  for (int k = 0; k < u->dim; k++) {
    int f = u->factor[k];
    if (!(mask >> f & 1u))
      continue;
    double z = 3.0 * dev[f] / u->three_sigma[f];
    lr += c + a * z * z;
  }
  return lr;
}

double unc_sample_widened(const unc_model_t *u, double lambda, unsigned mask, const double *x,
                          double dev[MF_COUNT])
{
  double lo = gsl_cdf_ugaussian_P(-3.0 / lambda), mass = 1.0 - 2.0 * lo;
  unc_from_unit_f0(u, x, dev);
  for (int k = 0; k < u->dim; k++) {
    int f = u->factor[k];
    if (!(mask >> f & 1u))
      continue;
    double xk = x[k] < 0.5 ? x[k] : 1.0 - x[k];
    double z = fmax(-3.0 / lambda, gsl_cdf_ugaussian_Pinv(lo + xk * mass)) * lambda;
    dev[f] = (x[k] < 0.5 ? z : -z) * u->three_sigma[f] / 3.0;
  }
  return unc_log_widened_ratio(u, lambda, mask, dev);
}

const char *unc_method_name(mission_estimator_t method)
{
  switch (method) {
  case MISSION_ESTIMATOR_F0: return "f0";
  case MISSION_ESTIMATOR_PAPER: return "paper";
  }
  return "?";
}

double unc_sample(const unc_model_t *u, mission_estimator_t method, const double *x,
                  double dev[MF_COUNT])
{
  if (method == MISSION_ESTIMATOR_PAPER) {
    unc_from_unit(u, x, dev);
    return unc_log_density(u, dev);
  }
  /* Zou 2024, eq. (16) after the change of variables dev = F^-1(x): the
   * integral of g f_0 over the box is that of g(F^-1(x)) over the unit
   * cube, so the points carry equal weights. */
  unc_from_unit_f0(u, x, dev);
  return 0.0;
}

void unc_from_levels(const unc_model_t *u, const int level[MF_COUNT], double dev[MF_COUNT])
{
  for (int f = 0; f < MF_COUNT; f++)
    dev[f] = (level[f] == 2 ? 1.0 : -1.0) * u->three_sigma[f];
}

double unc_log_density(const unc_model_t *u, const double dev[MF_COUNT])
{
  /* Each factor: N(0, sigma) truncated to [-3 sigma, 3 sigma], so its
   * density is phi(z) / (sigma (Phi(3) - Phi(-3))). */
  static const double log_sqrt_2pi = 0.91893853320467274178;
  double mass3 = gsl_cdf_ugaussian_P(3.0) - gsl_cdf_ugaussian_P(-3.0);
  double lp = 0.0;
  for (int k = 0; k < u->dim; k++) {
    int f = u->factor[k];
    double sigma = u->three_sigma[f] / 3.0, z = dev[f] / sigma;
    if (fabs(z) > 3.0 + 1e-12)
      return -INFINITY;
    lp += -0.5 * z * z - log_sqrt_2pi - log(sigma * mass3);
  }
  return lp;
}

void unc_set_wind_layer(unc_model_t *u, const traj_scenario_t *s, double h_start_agl_m)
{
  if (!u->wind_additive || !s->wind_err_model || !(s->wind_err_k > 0.0))
    return;
  double k = traj_wind_error_k_eff(s->wind_err_model, s->wind_err_age_s, s->wind_err_dist_m,
                                   s->site_alt_msl_m, s->site_alt_msl_m + h_start_agl_m);
  u->wind_err_gain = k / s->wind_err_k;
}

void unc_apply(const unc_model_t *u, const traj_scenario_t *s, const double dev[MF_COUNT],
               double y0[6], traj_sample_t *smp)
{
  if (u->track) {
    static const int slot[6] = { MF_LONGITUDE, MF_LATITUDE, MF_ALTITUDE,
                                 MF_SPEED,     MF_FLIGHT_PATH, MF_AZIMUTH };
    for (int k = 0; k < 6; k++)
      y0[k] = u->track_y[k] + dev[slot[k]];
  } else
  traj_state_from_geodetic(s, u->dep_lat_deg + dev[MF_LATITUDE],
                           u->dep_lon_deg + dev[MF_LONGITUDE], u->dep_alt_m + dev[MF_ALTITUDE],
                           u->dep_speed_mps + dev[MF_SPEED],
                           fmin(90.0, fmax(-90.0, u->dep_fpa_deg + dev[MF_FLIGHT_PATH])),
                           u->dep_az_deg + dev[MF_AZIMUTH], y0);
  smp->dmass_kg = dev[MF_MASS];
  smp->cd_scale = 1.0 + dev[MF_DRAG_COEFF];
  smp->rho_scale = 1.0 + dev[MF_DENSITY];
  if (u->wind_additive) {
    smp->wind_dir_deg = 0.0;
    smp->wind_scale = 1.0;
    /* the normal deviates through the fitted t's quantile (fp/wind_error.h) */
    const wind_error_model_t *we = s->wind_err_model;
    double ze = we ? traj_wind_deviate(we, s->wind_dev_tab, dev[MF_WIND_DIR]) : dev[MF_WIND_DIR];
    double zn =
        we ? traj_wind_deviate(we, s->wind_dev_tab, dev[MF_WIND_SPEED]) : dev[MF_WIND_SPEED];
    smp->wind_err_e = u->wind_err_gain * ze;
    smp->wind_err_n = u->wind_err_gain * zn;
  } else {
    smp->wind_dir_deg = dev[MF_WIND_DIR];
    smp->wind_scale = 1.0 + dev[MF_WIND_SPEED];
    smp->wind_err_e = smp->wind_err_n = 0.0;
  }
  if (u->learn.on)
    unc_learn_apply(&u->learn, smp);
}

void unc_learn_apply(const unc_learn_t *l, traj_sample_t *smp)
{
  /* the descent-rate factor: the sample's standardised deviate, posterior */
  double rel_m = l->mass_kg > 0.0 ? smp->dmass_kg / l->mass_kg : 0.0;
  double lk = log(smp->cd_scale) + log(smp->rho_scale) - (rel_m > -1.0 ? log1p(rel_m) : 0.0);
  double post = l->rate_mean + (l->rate_prior_sigma > 0.0 ? l->rate_sigma * lk /
                                                              l->rate_prior_sigma : 0.0);
  double f = exp(post - lk);
  if (isfinite(f) && f > 0.0) /* a factor out of any range keeps the prior's */
    smp->cd_scale *= f;
  /* the wind's deviation (1 + dV) e^{i dpsi} - 1 scaled by the ratio: the
   * new factor is 1 + r ((1 + dV) e^{i dpsi} - 1), exactly */
  double a = smp->wind_dir_deg * GEO_DEG, r = l->wind_ratio;
  double re = 1.0 + r * (smp->wind_scale * cos(a) - 1.0), im = r * smp->wind_scale * sin(a);
  smp->wind_scale = hypot(re, im);
  smp->wind_dir_deg = atan2(im, re) / GEO_DEG;
  /* the sounding model's additive error (0 under the paper's factors) */
  smp->wind_err_e *= r;
  smp->wind_err_n *= r;
}

/* Linear in h between ascending heights hs[0..n), the ends held beyond:
 * the weight w of node k + 1 (node k's 1 - w). */
static size_t grid_at(const double *hs, size_t n, double h, double *w)
{
  size_t k = 0, last = n - 1;
  if (h <= hs[0]) {
    *w = 0.0;
    return 0;
  }
  if (h >= hs[last]) {
    *w = 1.0;
    return last - 1;
  }
  while (k + 1 < last && hs[k + 1] < h)
    k++;
  *w = (h - hs[k]) / (hs[k + 1] - hs[k]);
  return k;
}

void unc_learn_wind(const unc_learn_t *l, double h, double *e, double *n)
{
  *e = *n = 0.0;
  if (!l->on || l->n_wind < 2)
    return;
  double w;
  size_t k = grid_at(l->wind_h_agl_m, l->n_wind, h, &w);
  *e = l->wind_east_mps[k] + w * (l->wind_east_mps[k + 1] - l->wind_east_mps[k]);
  *n = l->wind_north_mps[k] + w * (l->wind_north_mps[k + 1] - l->wind_north_mps[k]);
}

double unc_learn_rate(const unc_learn_t *l, double h)
{
  if (!l->on || l->n_rate < 2)
    return 0.0;
  double w;
  size_t k = grid_at(l->rate_h_agl_m, l->n_rate, h, &w);
  return l->rate_dlnk[k] + w * (l->rate_dlnk[k + 1] - l->rate_dlnk[k]);
}
