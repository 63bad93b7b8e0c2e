/*
 * U.S. Standard Atmosphere 1976 (NOAA/NASA/USAF, 1976), the seven
 * geopotential layers from the surface to 86 km geometric altitude.
 */
#ifndef TRAJ_ATMOSPHERE_H
#define TRAJ_ATMOSPHERE_H

#include "fp/status.h"

#define ATMO_R_AIR 287.05307   /* J/(kg K) = R* / M0 = 8314.32 / 28.9644 */
#define ATMO_G0 9.80665

/* Temperature (K), pressure (Pa) and density (kg/m^3) at a geometric
 * altitude above mean sea level, -5 km to 86 km; FP_ERR_RANGE outside
 * (outputs unchanged). */
fp_status_t atmo_us76(double alt_m, double *temp_k, double *press_pa, double *rho_kgm3);

#endif
