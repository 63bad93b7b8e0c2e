/* Tabulated density and wind (see traj/air.h). */
#include "traj/air.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>

#include "traj/atmosphere.h"

static double us76_rho(double alt_m)
{
  double t, p, rho;
  if (alt_m < -5000.0)
    alt_m = -5000.0;
  if (alt_m > 86000.0)
    alt_m = 86000.0;
  (void)atmo_us76(alt_m, &t, &p, &rho);
  return rho;
}

/* Density from the sounding's T and p at an altitude inside its range. */
static double sounding_rho(const wind_profile_t *w, double alt)
{
  size_t k = 0;
  while (k + 2 < w->n && w->level[k + 1].alt_msl_m < alt)
    k++;
  const wind_level_t *a = &w->level[k], *b = &w->level[k + 1];
  double f = (alt - a->alt_msl_m) / (b->alt_msl_m - a->alt_msl_m);
  double t = a->temp_k + f * (b->temp_k - a->temp_k);
  double p = exp(log(a->pressure_pa) + f * (log(b->pressure_pa) - log(a->pressure_pa)));
  return p / (ATMO_R_AIR * t);
}

double traj_air_density_exact(const wind_profile_t *w, double alt)
{
  if (!w->has_thermo || w->n < 2)
    return us76_rho(alt);
  double lo = w->level[0].alt_msl_m, hi = w->level[w->n - 1].alt_msl_m;
  if (alt < lo)
    return us76_rho(alt) * sounding_rho(w, lo) / us76_rho(lo);
  if (alt > hi)
    return us76_rho(alt) * sounding_rho(w, hi) / us76_rho(hi);
  return sounding_rho(w, alt);
}

fp_status_t traj_air_create(traj_air_t *air, const wind_profile_t *w, double alt_min_m,
                            double alt_max_m, double step_m, fp_error_t *err)
{
  if (!(step_m > 0.0) || !(alt_max_m > alt_min_m + step_m))
    return fp_fail(err, FP_ERR_ARG, "air table: bad range [%g, %g] step %g", alt_min_m,
                   alt_max_m, step_m);
  size_t n = (size_t)ceil((alt_max_m - alt_min_m) / step_m) + 1;
  double (*node)[TRAJ_AIR_COLS] = malloc(n * sizeof *node);
  if (!node)
    return fp_fail(err, FP_ERR_NOMEM, "air table: out of memory for %zu nodes", n);
  for (size_t k = 0; k < n; k++) {
    double alt = alt_min_m + (double)k * step_m;
    node[k][0] = traj_air_density_exact(w, alt);
    wind_at(w, alt, &node[k][1], &node[k][2]);
    node[k][3] = 0.0;
  }
  air->alt0_m = alt_min_m;
  air->step_m = step_m;
  air->inv_step = 1.0 / step_m;
  air->n = n;
  air->node = node;
  return FP_OK;
}

void traj_air_set_wind_sigma(traj_air_t *air, const wind_error_model_t *m, double age_s,
                             double dist_m, double k_eff)
{
  for (size_t k = 0; k < air->n; k++)
    air->node[k][3] =
        k_eff * wind_error_sigma_mps(m, age_s, dist_m, air->alt0_m + (double)k * air->step_m);
}

void traj_air_set_mixed_layer(traj_air_t *air, const wind_error_model_t *m, double site_msl_m)
{
  if (!(m->ml_depth_m > 0.0))
    return;
  /* the sounding's mean over the layer, before any node is damped */
  double ref[2] = { 0.0, 0.0 };
  int k = (int)ceil(m->ml_depth_m / WIND_ERROR_ML_MEAN_STEP_M);
  for (int i = 0; i < k; i++) {
    double a[TRAJ_AIR_COLS];
    traj_air_at(air, site_msl_m + (i + 0.5) * m->ml_depth_m / k, a);
    ref[0] += a[1] / k;
    ref[1] += a[2] / k;
  }
  /* the node closing the layer (the first at or above its top) is the
   * layer's too, so every height inside it (h < D) interpolates the prior's
   * mean exactly; the jump at the top is smeared over one step above it */
  for (size_t j = 0; j < air->n; j++) {
    double h = air->alt0_m + (double)j * air->step_m - site_msl_m;
    if (h - air->step_m < m->ml_depth_m)
      h = fmin(h, 0.0);
    air->node[j][1] += wind_error_ml_mean(m, h, air->node[j][1], ref[0]);
    air->node[j][2] += wind_error_ml_mean(m, h, air->node[j][2], ref[1]);
    air->node[j][3] *= wind_error_ml_sigma_factor(m, h);
  }
}

void traj_wind_deviate_table(const wind_error_model_t *m, double tab[TRAJ_WIND_DEV_N])
{
  for (int k = 0; k < TRAJ_WIND_DEV_N; k++)
    tab[k] = wind_error_deviate(m, k * TRAJ_WIND_DEV_STEP);
}

double traj_wind_deviate(const wind_error_model_t *m, const double tab[TRAJ_WIND_DEV_N],
                         double z)
{
  double a = fabs(z) / TRAJ_WIND_DEV_STEP;
  if (!(a < TRAJ_WIND_DEV_N - 1))
    return wind_error_deviate(m, z);
  int k = (int)a;
  double f = a - k, q = tab[k] + f * (tab[k + 1] - tab[k]);
  return z < 0.0 ? -q : q;
}

double traj_wind_error_k_eff(const wind_error_model_t *m, double age_s, double dist_m,
                             double h_lo_m, double h_hi_m)
{
  enum { N = 200 };
  if (!(h_hi_m > h_lo_m))
    return 1.0;
  double s[N], h[N], sum = 0.0, var = 0.0;
  for (int i = 0; i < N; i++) {
    h[i] = h_lo_m + (h_hi_m - h_lo_m) * (i + 0.5) / N;
    s[i] = wind_error_sigma_mps(m, age_s, dist_m, h[i]) *
           wind_error_ml_sigma_factor(m, h[i] - h_lo_m);
    sum += s[i];
  }
  /* with a mixed layer the learner's prior (wind_error_ml_corr(): the
   * layer decoupled, the Matern of the fitted lengths), so the sampler's
   * height-mean spread is the learner's (held out it is the nearer to the
   * data: docs/model.md, "The mixed layer"); else exp(-d / L) */
  for (int i = 0; i < N; i++)
    for (int j = 0; j < N; j++)
      var += s[i] * s[j] * wind_error_sampler_corr(m, h[i] - h_lo_m, h[j] - h_lo_m, h_lo_m);
  /* var / N^2 against (sum / N)^2 */
  return sum > 0.0 ? sqrt(var) / sum : 1.0;
}

void traj_air_destroy(traj_air_t *air)
{
  if (!air)
    return;
  free(air->node);
  air->node = NULL;
  air->n = 0;
}
