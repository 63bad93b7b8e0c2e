/*
 * Inline core of the equations of motion: the drag schedule (shared by
 * model.c and the batched right-hand side in descent.c) and the scalar
 * single-sample form behind traj_deriv().
 */
#ifndef TRAJ_MODEL_CORE_H
#define TRAJ_MODEL_CORE_H

#include <math.h>

#include "traj/model.h"

static inline void traj_phase_drag_inline(const traj_phase_t *ph, double t, double rho,
                                          double *cds_m2, double *added_mass_kg)
{
  double canopy;
  if (t >= ph->t_b_s)
    canopy = ph->cds_b_m2;
  else if (t <= ph->t_a_s)
    canopy = ph->cds_a_m2;
  else {
    /* Zou 2024, eq. (5): drag area during inflation */
    double x = (t - ph->t_a_s) / (ph->t_b_s - ph->t_a_s);
    double xn = ph->exponent == 1.0 ? x : ph->exponent == 2.0 ? x * x : pow(x, ph->exponent);
    canopy = ph->cds_a_m2 + (ph->cds_b_m2 - ph->cds_a_m2) * xn;
  }
  *cds_m2 = ph->cds_body_m2 + canopy;
  double ma = 0.0;
  if (ph->ma_coeff_m3 > 0.0 && canopy > 0.0) {
    /* Zou 2024, eq. (6), with the enclosed air growing as the projected
     * diameter cubed, i.e. (area ratio)^1.5, while the canopy inflates. */
    double r = canopy >= ph->cds_full_m2 ? 1.0 : canopy / ph->cds_full_m2;
    ma = ph->ma_coeff_m3 * rho * r * sqrt(r);
  }
  *added_mass_kg = ma;
}

/* The equations of motion for one sample (the scalar reference form; the
 * batched right-hand side in descent.c is the same arithmetic across
 * samples and is tested against this).  cw, sw: cos and sin of the sample's
 * wind-direction rotation. */
static inline void traj_deriv_inline(const traj_scenario_t *s, const traj_phase_t *ph,
                                     const traj_sample_t *smp, double cw, double sw, double t,
                                     const double y[6], double dy[6])
{
  double h = geo_frame_height(&s->frame, y);
  double air[TRAJ_AIR_COLS];
  traj_air_at(&s->air, s->site_alt_msl_m + h, air);
  double rho = air[0] * smp->rho_scale;
  /* Rotating the from-direction clockwise rotates the wind vector clockwise;
   * the additive error (sounding wind model) is 0 x 0 otherwise. */
  double we = smp->wind_scale * (cw * air[1] + sw * air[2]) + smp->wind_err_e * air[3];
  double wn = smp->wind_scale * (-sw * air[1] + cw * air[2]) + smp->wind_err_n * air[3];
  /* The wind is horizontal along the body's own east and north, which turn
   * away from the origin's axes as the body drifts (meridian convergence:
   * about 11 m of northing over 12 km of eastward drift at 42 deg).  Gravity
   * (J2 plus centrifugal: the centrifugal part stays even with
   * earth_rotation off, as it makes the plumb line the geodetic vertical)
   * and the axes come from the scenario's second-order models. */
  double fl[TRAJ_FIELDS_W];
  traj_fields_eval(&s->fields, y, fl);
  const double *g = fl, *ea = fl + 3, *na = fl + 6;
  double wind[3] = { we * ea[0] + wn * na[0], we * ea[1] + wn * na[1], we * ea[2] + wn * na[2] };
  double vr[3] = { y[3] - wind[0], y[4] - wind[1], y[5] - wind[2] };
  double vrel = sqrt(vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2]);
  double cds, ma;
  traj_phase_drag_inline(ph, t, rho, &cds, &ma);
  cds *= smp->cd_scale;
  double m = ph->mass_kg + smp->dmass_kg;
  /* Drag force against the air-relative velocity, eq. (4): rho CdS V_rel^2 / 2.
   * Eq. (4) as printed divides only the drag by (m + m_a).  The consistent
   * form, (m + m_a) a = D + m g, lets the added mass resist acceleration but
   * leaves the terminal speed sqrt(2 m g / (rho CdS)). */
  double inv_mt = 1.0 / (m + ma);
  double k_drag = 0.5 * rho * cds * vrel * inv_mt;
  double k_grav = s->printed_added_mass ? 1.0 : m * inv_mt;
  dy[0] = y[3];
  dy[1] = y[4];
  dy[2] = y[5];
  dy[3] = -k_drag * vr[0] + k_grav * g[0];
  dy[4] = -k_drag * vr[1] + k_grav * g[1];
  dy[5] = -k_drag * vr[2] + k_grav * g[2];
  if (s->earth_rotation) {
    /* Coriolis: -2 omega x v */
    const double *w = s->frame.omega_enu;
    dy[3] -= 2.0 * (w[1] * y[5] - w[2] * y[4]);
    dy[4] -= 2.0 * (w[2] * y[3] - w[0] * y[5]);
    dy[5] -= 2.0 * (w[0] * y[4] - w[1] * y[3]);
  }
}

#endif
