/*
 * Scenario construction and the equations of motion (see traj/model.h).
 */
#include "traj/model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/descent_file.h"
#include "fp/text.h"
#include "fp/wind_error.h"
#include "model_core.h"

const traj_sample_t traj_sample_nominal = { 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0 };

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double canopy_full_cds(const mission_t *m, const char *canopy)
{
  double full = 0.0;
  for (int i = 0; i < m->n_stages; i++)
    if (strcmp(m->stage[i].canopy, canopy) == 0 && m->stage[i].cds_m2 > full)
      full = m->stage[i].cds_m2;
  return full;
}

/* A stage's canopy stops acting on the capsule once a part of the same
 * name (the canopy itself) has separated. */
static bool canopy_released(const mission_t *m, const char *canopy, double t)
{
  for (int i = 0; i < m->n_parts; i++)
    if (strcmp(m->part[i].name, canopy) == 0 && t >= m->part[i].separation_s)
      return true;
  return false;
}

static fp_status_t build_capsule(traj_body_t *b, const mission_t *m, fp_error_t *err)
{
  double bp[2 + 2 * MISSION_MAX_STAGES + MISSION_MAX_PARTS];
  int nb = 0;
  bp[nb++] = 0.0;
  for (int i = 0; i < m->n_stages; i++) {
    bp[nb++] = m->stage[i].start_s;
    bp[nb++] = m->stage[i].inflated_s;
  }
  for (int i = 0; i < m->n_parts; i++)
    bp[nb++] = m->part[i].separation_s;
  qsort(bp, (size_t)nb, sizeof bp[0], cmp_double);
  int nu = 0;
  for (int i = 0; i < nb; i++)
    if (nu == 0 || bp[i] > bp[nu - 1])
      bp[nu++] = bp[i];
  if (nu > TRAJ_MAX_PHASES)
    return fp_fail(err, FP_ERR_RANGE, "%s: %d phases; at most %d", m->source, nu,
                   TRAJ_MAX_PHASES);

  memset(b, 0, sizeof *b);
  fp_strcpy(b->name, sizeof b->name, m->capsule.name);
  b->t_first_s = 0.0;
  b->part_index = -1;
  b->n_phases = nu;
  for (int k = 0; k < nu; k++) {
    traj_phase_t *ph = &b->phase[k];
    double t = bp[k];
    ph->t_start_s = t;
    ph->t_end_s = (k + 1 < nu) ? bp[k + 1] : (double)INFINITY;
    ph->mass_kg = m->capsule.mass_kg;
    for (int i = 0; i < m->n_parts; i++)
      if (m->part[i].separation_s > t)
        ph->mass_kg += m->part[i].mass_kg;
    ph->cds_body_m2 = m->capsule.cds_m2;
    int st = -1;
    for (int i = 0; i < m->n_stages; i++)
      if (m->stage[i].start_s <= t)
        st = i;
    ph->exponent = 1.0;
    if (st < 0 || canopy_released(m, m->stage[st].canopy, t))
      continue; /* no canopy in this phase */
    const mission_stage_t *s = &m->stage[st];
    double from = 0.0;
    if (st > 0 && strcmp(m->stage[st - 1].canopy, s->canopy) == 0)
      from = m->stage[st - 1].cds_m2;
    ph->cds_a_m2 = from;
    ph->cds_b_m2 = s->cds_m2;
    ph->t_a_s = s->start_s;
    ph->t_b_s = s->inflated_s;
    ph->exponent = s->exponent;
    /* Zou 2024, eq. (6): m_a = K_a pi rho D0^3 */
    ph->ma_coeff_m3 = s->added_mass_coeff * GEO_PI * s->d0_m * s->d0_m * s->d0_m;
    ph->cds_full_m2 = canopy_full_cds(m, s->canopy);
  }
  return FP_OK;
}

static void build_part(traj_body_t *b, const mission_t *m, int i)
{
  const mission_part_t *p = &m->part[i];
  memset(b, 0, sizeof *b);
  fp_strcpy(b->name, sizeof b->name, p->name);
  b->t_first_s = p->separation_s;
  b->part_index = i;
  b->n_phases = 1;
  traj_phase_t *ph = &b->phase[0];
  ph->t_start_s = p->separation_s;
  ph->t_end_s = (double)INFINITY;
  ph->mass_kg = p->mass_kg;
  ph->cds_a_m2 = ph->cds_b_m2 = ph->cds_full_m2 = p->cds_m2;
  ph->t_a_s = ph->t_b_s = p->separation_s;
  ph->exponent = 1.0;
  ph->ma_coeff_m3 = p->added_mass_coeff * GEO_PI * p->d0_m * p->d0_m * p->d0_m;
}

void traj_exact_gravity(const geo_frame_t *f, const double p[3], double g[3])
{
  double pe[3], ge[3];
  geo_frame_to_ecef(f, p, pe);
  geo_gravity_ecef(pe, true, ge);
  geo_frame_vec_from_ecef(f, ge, g);
}

void traj_exact_local_axes(const geo_frame_t *f, const double p[3], double east[3],
                           double north[3])
{
  double pe[3];
  geo_frame_to_ecef(f, p, pe);
  double rxy = sqrt(pe[0] * pe[0] + pe[1] * pe[1]);
  double ee[3] = { -pe[1] / rxy, pe[0] / rxy, 0.0 };
  double uz = pe[2] * GEO_WGS84_INV_1ME2;
  double inv_u = 1.0 / sqrt(rxy * rxy + uz * uz);
  double up[3] = { pe[0] * inv_u, pe[1] * inv_u, uz * inv_u };
  double ne[3] = { up[1] * ee[2] - up[2] * ee[1], up[2] * ee[0] - up[0] * ee[2],
                   up[0] * ee[1] - up[1] * ee[0] };
  geo_frame_vec_from_ecef(f, ee, east);
  geo_frame_vec_from_ecef(f, ne, north);
}

typedef void (*field_fn_t)(const geo_frame_t *f, const double p[3], double out[3], int which);

static void field_eval(const geo_frame_t *f, const double p[3], double out[3], int which)
{
  double e[3], n[3];
  if (which == 0) {
    traj_exact_gravity(f, p, out);
    return;
  }
  traj_exact_local_axes(f, p, e, n);
  for (int i = 0; i < 3; i++)
    out[i] = which == 1 ? e[i] : n[i];
}

/* Second-order Taylor model by central differences with step h (the
 * truncation error of the differences, ~h^2 (d/R)^4, is negligible). */
static void fit_field2(const geo_frame_t *f, int which, traj_field2_t *m)
{
  const double h = 2000.0;
  double f0[3];
  field_eval(f, (double[3]){ 0, 0, 0 }, f0, which);
  for (int i = 0; i < 3; i++)
    m->c[i] = f0[i];
  double fp[3][3], fm[3][3];
  for (int k = 0; k < 3; k++) {
    double a[3] = { 0, 0, 0 }, b[3] = { 0, 0, 0 };
    a[k] = h;
    b[k] = -h;
    field_eval(f, a, fp[k], which);
    field_eval(f, b, fm[k], which);
    for (int i = 0; i < 3; i++) {
      m->lin[i][k] = (fp[k][i] - fm[k][i]) / (2.0 * h);
      m->quad[i][k] = 0.5 * (fp[k][i] - 2.0 * f0[i] + fm[k][i]) / (h * h);
    }
  }
  static const int pairs[3][2] = { { 0, 1 }, { 0, 2 }, { 1, 2 } };
  for (int q = 0; q < 3; q++) {
    int k = pairs[q][0], l = pairs[q][1];
    double v[4][3];
    for (int sgn = 0; sgn < 4; sgn++) {
      double p[3] = { 0, 0, 0 };
      p[k] = (sgn & 1) ? -h : h;
      p[l] = (sgn & 2) ? -h : h;
      field_eval(f, p, v[sgn], which);
    }
    for (int i = 0; i < 3; i++)
      m->quad[i][3 + q] = (v[0][i] - v[1][i] - v[2][i] + v[3][i]) / (4.0 * h * h);
  }
}

void traj_state_from_geodetic(const traj_scenario_t *s, double lat_deg, double lon_deg,
                              double alt_msl_m, double speed_mps, double flight_path_deg,
                              double azimuth_deg, double y[6])
{
  double enu[3];
  geo_lla_deg_to_enu(&s->frame, lat_deg, lon_deg, alt_msl_m, enu);
  /* Velocity in the local ENU axes of the point itself, then rotated into
   * the frame's axes (they differ by the small angle between the normals). */
  geo_frame_t here;
  geo_frame_init(&here, lat_deg * GEO_DEG, lon_deg * GEO_DEG, alt_msl_m);
  double g = flight_path_deg * GEO_DEG, a = azimuth_deg * GEO_DEG;
  double v_local[3] = { speed_mps * cos(g) * sin(a), speed_mps * cos(g) * cos(a),
                        speed_mps * sin(g) };
  double v_ecef[3], v[3];
  geo_frame_vec_to_ecef(&here, v_local, v_ecef);
  geo_frame_vec_from_ecef(&s->frame, v_ecef, v);
  for (int i = 0; i < 3; i++) {
    y[i] = enu[i];
    y[3 + i] = v[i];
  }
}

void traj_state_from_track(const traj_scenario_t *s, double lat_deg, double lon_deg,
                           double alt_m, double ve_mps, double vn_mps, double vu_mps,
                           double y[6])
{
  double enu[3], v_ecef[3], v[3];
  geo_lla_deg_to_enu(&s->frame, lat_deg, lon_deg, alt_m, enu);
  geo_frame_t here;
  geo_frame_init(&here, lat_deg * GEO_DEG, lon_deg * GEO_DEG, alt_m);
  double v_local[3] = { ve_mps, vn_mps, vu_mps };
  geo_frame_vec_to_ecef(&here, v_local, v_ecef);
  geo_frame_vec_from_ecef(&s->frame, v_ecef, v);
  for (int i = 0; i < 3; i++) {
    y[i] = enu[i];
    y[3 + i] = v[i];
  }
}

fp_status_t traj_scenario_load(const char *config, mission_t *m, traj_scenario_t *s,
                               fp_error_t *err)
{
  fp_status_t rc = mission_load(config, m, err);
  return rc != FP_OK ? rc : traj_scenario_create(s, m, err);
}

fp_status_t traj_scenario_create(traj_scenario_t *s, const mission_t *m, fp_error_t *err)
{
  memset(s, 0, sizeof *s);
  geo_frame_init(&s->frame, m->deployment.latitude_deg * GEO_DEG,
                 m->deployment.longitude_deg * GEO_DEG, m->site.altitude_m);
  s->site_alt_msl_m = m->site.altitude_m;
  s->earth_rotation = m->model.earth_rotation;
  s->printed_added_mass = m->model.added_mass_form == MISSION_ADDED_MASS_PRINTED;
  s->method = m->integrator.method;
  s->rtol = m->integrator.rtol;
  s->atol_pos_m = m->integrator.atol_pos_m;
  s->atol_vel_mps = m->integrator.atol_vel_mps;
  s->max_steps = m->integrator.max_steps;
  s->max_descent_s = m->integrator.max_descent_s;
  fp_status_t rc = build_capsule(&s->body[0], m, err);
  if (rc != FP_OK)
    return rc;
  for (int i = 0; i < m->n_parts; i++)
    build_part(&s->body[1 + i], m, i);
  s->n_bodies = 1 + m->n_parts;
  fit_field2(&s->frame, 0, &s->gravity);
  fit_field2(&s->frame, 1, &s->east_axis);
  fit_field2(&s->frame, 2, &s->north_axis);
  memset(&s->fields, 0, sizeof s->fields);
  const traj_field2_t *parts[3] = { &s->gravity, &s->east_axis, &s->north_axis };
  for (int f = 0; f < 3; f++)
    for (int i = 0; i < 3; i++) {
      s->fields.c[3 * f + i] = parts[f]->c[i];
      for (int k = 0; k < 3; k++)
        s->fields.m[k][3 * f + i] = parts[f]->lin[i][k];
      for (int k = 0; k < 6; k++)
        s->fields.m[3 + k][3 * f + i] = parts[f]->quad[i][k];
    }
  traj_state_from_geodetic(s, m->deployment.latitude_deg, m->deployment.longitude_deg,
                           m->deployment.altitude_m, m->deployment.speed_mps,
                           m->deployment.flight_path_deg, m->deployment.azimuth_deg, s->y0);
  /* The table must reach well above any perturbed deployment (issue 3 moves
   * it by +-500 m) and below the site. */
  double top = fmax(m->deployment.altitude_m + 5000.0, 20000.0);
  rc = traj_air_create(&s->air, &m->wind, m->site.altitude_m - 1000.0, top, 5.0, err);
  if (rc != FP_OK)
    return rc;
  if (m->wind_model == MISSION_WIND_SOUNDING) {
    /* mission_validate() made sure both times and the place are known */
    double age = m->deployment.t_utc_s - m->wind.t_utc_s;
    double dist = fp_descent_distance_m(m->deployment.latitude_deg, m->deployment.longitude_deg,
                                        m->wind.lat_deg, m->wind.lon_deg);
    double k = traj_wind_error_k_eff(&wind_error_default, age, dist, m->site.altitude_m,
                                     m->deployment.altitude_m);
    traj_air_set_wind_sigma(&s->air, &wind_error_default, age, dist, k);
    traj_air_set_mixed_layer(&s->air, &wind_error_default, m->site.altitude_m);
    s->wind_err_model = &wind_error_default;
    s->wind_err_age_s = age;
    s->wind_err_dist_m = dist;
    s->wind_err_k = k;
    traj_wind_deviate_table(&wind_error_default, s->wind_dev_tab);
  }
  return FP_OK;
}

void traj_scenario_destroy(traj_scenario_t *s)
{
  if (!s)
    return;
  traj_air_destroy(&s->air);
}

int traj_scenario_find_body(const traj_scenario_t *s, const char *name)
{
  for (int i = 0; i < s->n_bodies; i++)
    if (strcmp(s->body[i].name, name) == 0)
      return i;
  return -1;
}

void traj_phase_drag(const traj_phase_t *ph, double t, double rho, double *cds_m2,
                     double *added_mass_kg)
{
  traj_phase_drag_inline(ph, t, rho, cds_m2, added_mass_kg);
}

void traj_deriv(const traj_scenario_t *s, const traj_phase_t *ph, const traj_sample_t *smp,
                double t, const double y[6], double dy[6])
{
  double a = smp->wind_dir_deg * GEO_DEG;
  traj_deriv_inline(s, ph, smp, cos(a), sin(a), t, y, dy);
}
