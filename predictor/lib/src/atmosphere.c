/*
 * U.S. Standard Atmosphere 1976 below 86 km: temperature is piecewise linear
 * in geopotential altitude; pressure follows the hydrostatic equation in each
 * layer (power law, or exponential where the lapse rate is zero).
 */
#include "traj/atmosphere.h"

#include <math.h>

#define ATMO_R0 6356766.0 /* effective Earth radius of the standard, m */

static const double base_h[8] = { 0.0, 11000.0, 20000.0, 32000.0,
                                  47000.0, 51000.0, 71000.0, 84852.0 };
static const double lapse[7] = { -6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3 };

fp_status_t atmo_us76(double alt_m, double *temp_k, double *press_pa, double *rho_kgm3)
{
  if (!(alt_m >= -5000.0 && alt_m <= 86000.0))
    return FP_ERR_RANGE;
  double h = ATMO_R0 * alt_m / (ATMO_R0 + alt_m); /* geopotential altitude */
  double t = 288.15, p = 101325.0;
  int k = 0;
  /* Walk up to the layer holding h, carrying base temperature and pressure. */
  while (k < 6 && h > base_h[k + 1]) {
    double dh = base_h[k + 1] - base_h[k];
    double t1 = t + lapse[k] * dh;
    if (lapse[k] == 0.0)
      p *= exp(-ATMO_G0 * dh / (ATMO_R_AIR * t));
    else
      p *= pow(t / t1, ATMO_G0 / (ATMO_R_AIR * lapse[k]));
    t = t1;
    k++;
  }
  double dh = h - base_h[k];
  double t1 = t + lapse[k] * dh;
  if (lapse[k] == 0.0)
    p *= exp(-ATMO_G0 * dh / (ATMO_R_AIR * t));
  else
    p *= pow(t / t1, ATMO_G0 / (ATMO_R_AIR * lapse[k]));
  *temp_k = t1;
  *press_pa = p;
  *rho_kgm3 = p / (ATMO_R_AIR * t1);
  return FP_OK;
}
