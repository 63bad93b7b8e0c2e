/*
 * The descent model against independent expectations: quadrature of the
 * terminal-speed descent, the drag time constant in a constant wind, the
 * Coriolis drift, an independent integration of the paper's spherical
 * eq. (3) with GSL, and the default mission's landing figures.
 */
#include "harness.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_odeiv2.h>
#include <string.h>

#include "traj/atmosphere.h"
#include "traj/descent.h"
#include "traj/nominal.h"

static mission_t mis;
static traj_scenario_t sc;
static traj_integrator_t *integ;

static void load_default(void)
{
  fp_error_t err;
  if (mission_load_builtin(&mis, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
}

static void set_constant_wind(double speed, double dir_from)
{
  mis.wind.n = 1;
  mis.wind.has_thermo = false;
  mis.wind.level[0] = (wind_level_t){ 1260.0, speed, dir_from, NAN, NAN };
}

/* One fully open main canopy from t = 0, no parts, no body drag. */
static void set_single_canopy(void)
{
  mis.n_parts = 0;
  mis.n_stages = 1;
  mis.stage[0] = (mission_stage_t){ "main", 0.0, 0.0, 40.2, 2.0, 8.0, 0.1 };
  mis.capsule.cds_m2 = 0.0;
}

static void build(void)
{
  fp_error_t err;
  traj_scenario_destroy(&sc);
  if (traj_scenario_create(&sc, &mis, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
  if (!integ)
    integ = traj_integrator_create(8, &err);
}

static double gravity_at(double alt_msl)
{
  double e[3], g[3];
  geo_lla_to_ecef(mis.deployment.latitude_deg * GEO_DEG, mis.deployment.longitude_deg * GEO_DEG,
                  alt_msl, e);
  geo_gravity_ecef(e, true, g);
  return sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
}

static double rho_at(double alt_msl)
{
  double t, p, rho;
  (void)atmo_us76(alt_msl, &t, &p, &rho);
  return rho;
}

static double v_terminal(double alt_msl)
{
  return sqrt(2.0 * mis.capsule.mass_kg * gravity_at(alt_msl) / (rho_at(alt_msl) * 40.2));
}

static double inv_vt(double h, void *p)
{
  (void)p;
  return 1.0 / v_terminal(h);
}

static double quad(double (*f)(double, void *), double a, double b)
{
  gsl_integration_workspace *w = gsl_integration_workspace_alloc(200);
  gsl_function F = { f, NULL };
  double r, e;
  gsl_integration_qag(&F, a, b, 0.0, 1e-10, 200, GSL_INTEG_GAUSS31, w, &r, &e);
  gsl_integration_workspace_free(w);
  return r;
}

TEST_CASE(still_air_descent_time_matches_quadrature)
{
  load_default();
  set_constant_wind(0.0, 0.0);
  set_single_canopy();
  mis.model.earth_rotation = false;
  mis.deployment.flight_path_deg = -90.0;
  mis.deployment.speed_mps = v_terminal(mis.deployment.altitude_m);
  build();
  traj_result_t r;
  fp_error_t err;
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, NULL, &err));
  double t_quad = quad(inv_vt, mis.site.altitude_m, mis.deployment.altitude_m);
  /* The body lags the terminal speed by ~tau/(H/v) ~ 0.3 %: 1 % bound. */
  CHECK_NEAR(r.t_land_s / t_quad, 1.0, 0.01, "quasi-steady terminal descent");
  CHECK(hypot(r.land[0], r.land[1]) < 1.0);
  CHECK_NEAR(traj_height_agl(&sc, r.land), 0.0, 1e-5, "lands at the site altitude (0.01 mm root tolerance)");
  printf("still air: integrated %.2f s, quadrature %.2f s, drift %.4f m\n", r.t_land_s,
         t_quad, hypot(r.land[0], r.land[1]));
}

TEST_CASE(constant_wind_drift_and_time_constant)
{
  const double W = 2.385;
  load_default();
  set_constant_wind(W, 270.0);
  set_single_canopy();
  mis.model.earth_rotation = false;
  mis.deployment.flight_path_deg = -90.0;
  mis.deployment.speed_mps = v_terminal(mis.deployment.altitude_m);
  build();
  enum { NL = 200 };
  double h[NL], t[NL], e[NL], n[NL];
  double h0 = traj_height_agl(&sc, sc.y0);
  for (int j = 0; j < NL; j++)
    h[j] = h0 - 2.0 * (NL - j); /* every 2 m over the first 400 m, ascending */
  traj_levels_t lv = { NL, h, t, e, n };
  traj_result_t r;
  fp_error_t err;
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, &lv, &err));
  /* Horizontal velocity from central differences of the crossings; find
   * when it reaches W (1 - 1/e): that is the drag time constant. */
  double t_tau = NAN, alt_tau = NAN;
  for (int j = NL - 2; j >= 1; j--) { /* in time order: descending altitude */
    double v0 = (e[j] - e[j + 1]) / (t[j] - t[j + 1]);
    double v1 = (e[j - 1] - e[j]) / (t[j - 1] - t[j]);
    double target = W * (1.0 - exp(-1.0));
    if (v0 < target && v1 >= target) {
      double f = (target - v0) / (v1 - v0);
      t_tau = 0.5 * (t[j + 1] + t[j]) + f * 0.5 * (t[j - 1] - t[j + 1]);
      alt_tau = mis.site.altitude_m + h[j];
      break;
    }
  }
  /* Linearised horizontal equation: dv/dt = -(rho CdS |v_r| / (2 (m + m_a))) (v - W). */
  double rho = rho_at(alt_tau), vt = v_terminal(alt_tau);
  double ma = 0.1 * GEO_PI * rho * 8.0 * 8.0 * 8.0;
  double tau = (mis.capsule.mass_kg + ma) / (0.5 * rho * 40.2 * sqrt(vt * vt + W * W));
  /* Density and |v_r| change by ~1 % over the fitted interval: 3 % bound. */
  CHECK_NEAR(t_tau / tau, 1.0, 0.03, "drag time constant");
  /* Velocity in the body's own local axes (the origin's axes are tilted by
   * the drift over the Earth's curvature). */
  double ecef[3], lat, lon, hh, v_ecef[3], v_loc[3];
  geo_frame_to_ecef(&sc.frame, r.land, ecef);
  geo_ecef_to_lla(ecef, &lat, &lon, &hh);
  geo_frame_t here;
  geo_frame_init(&here, lat, lon, hh);
  geo_frame_vec_to_ecef(&sc.frame, r.vel_land, v_ecef);
  geo_frame_vec_from_ecef(&here, v_ecef, v_loc);
  CHECK_NEAR(v_loc[0], W, 1e-4, "moves with the wind at the end");
  CHECK_NEAR(v_loc[1], 0.0, 1e-4, "wind has no north component");
  printf("wind: tau measured %.3f s, expected %.3f s; landing east speed %.5f m/s\n", t_tau,
         tau, v_loc[0]);
}

static double coriolis_integrand(double alt, void *p)
{
  (void)p;
  double phi = mis.deployment.latitude_deg * GEO_DEG;
  double ma = 0.1 * GEO_PI * rho_at(alt) * 512.0;
  double v = v_terminal(alt);
  /* Quasi-steady balance of drag and the Coriolis force on the descent:
   * v_east = 2 Omega cos(phi) v^2 (1 + m_a/m) / g, and dt = dh / v. */
  return 2.0 * GEO_WGS84_OMEGA * cos(phi) * v * (1.0 + ma / mis.capsule.mass_kg) /
         gravity_at(alt);
}

TEST_CASE(coriolis_drift_east_with_expected_size)
{
  load_default();
  set_constant_wind(0.0, 0.0);
  set_single_canopy();
  mis.deployment.flight_path_deg = -90.0;
  mis.deployment.speed_mps = v_terminal(mis.deployment.altitude_m);
  mis.model.earth_rotation = true;
  build();
  traj_result_t r;
  fp_error_t err;
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, NULL, &err));
  double expect = quad(coriolis_integrand, mis.site.altitude_m, mis.deployment.altitude_m);
  CHECK(r.land[0] > 0.0); /* a falling body is deflected east in either hemisphere */
  CHECK_NEAR(r.land[0] / expect, 1.0, 0.10, "quasi-steady estimate; transients ~ few %");
  CHECK(fabs(r.land[1]) < 0.2 * r.land[0]);
  printf("coriolis: east drift %.3f m, estimate %.3f m, north %.3f m\n", r.land[0], expect,
         r.land[1]);
}

/* ---- independent integration of Zou 2024 eq. (3) with GSL ---- */

typedef struct sph_ctx {
  const traj_phase_t *ph;
  double mass_kg;
} sph_ctx_t;

static void sph_to_ecef(const double *s, double ecef[3])
{
  ecef[0] = s[0] * cos(s[2]) * cos(s[1]);
  ecef[1] = s[0] * cos(s[2]) * sin(s[1]);
  ecef[2] = s[0] * sin(s[2]);
}

/* Spherical state (r, theta, phi geocentric, V, gamma, psi from east toward
 * north) of the paper, with L = 0: drag against the air-relative velocity,
 * J2 gravity and the rotation terms written as vectors in the local
 * geocentric (up, east, north) frame and projected on V, gamma, psi. */
static int sph_rhs(double t, const double s[], double ds[], void *p)
{
  const sph_ctx_t *c = p;
  double r = s[0], phi = s[2], V = s[3], gam = s[4], psi = s[5];
  double ecef[3], lat, lon, hmsl;
  sph_to_ecef(s, ecef);
  geo_ecef_to_lla(ecef, &lat, &lon, &hmsl);
  double delta = lat - phi; /* geodetic minus geocentric latitude */
  double rho = traj_air_density_exact(&mis.wind, hmsl), we, wn;
  wind_at(&mis.wind, hmsl, &we, &wn);
  double vu = V * sin(gam), ve = V * cos(gam) * cos(psi), vn = V * cos(gam) * sin(psi);
  /* The wind is horizontal in the geodetic frame: tilt it into the geocentric one. */
  double wu = -wn * sin(delta), wnc = wn * cos(delta);
  double ru = vu - wu, re = ve - we, rn = vn - wnc;
  double vrel = sqrt(ru * ru + re * re + rn * rn);
  double cds, ma;
  traj_phase_drag(c->ph, t, rho, &cds, &ma);
  double m = c->mass_kg;
  double q = 0.5 * rho * cds * vrel / (m + ma), kg = m / (m + ma);
  double mu = GEO_WGS84_GM, a = GEO_WGS84_A, J2 = GEO_WGS84_J2, W = GEO_WGS84_OMEGA;
  double sp = sin(phi), cp = cos(phi), ar2 = (a / r) * (a / r);
  double gr = -mu / (r * r) * (1.0 - 1.5 * J2 * ar2 * (3.0 * sp * sp - 1.0));
  double gn = -3.0 * mu / (r * r) * J2 * ar2 * sp * cp;
  double cr = W * W * r * cp * cp, cn = -W * W * r * cp * sp; /* centrifugal */
  double Wu = W * sp, Wn = W * cp;                            /* Omega = (Wu, 0, Wn) */
  double cor_u = -2.0 * (0.0 * vn - Wn * ve);
  double cor_e = -2.0 * (Wn * vu - Wu * vn);
  double cor_n = -2.0 * (Wu * ve - 0.0 * vu);
  double Au = -q * ru + kg * (gr + cr) + cor_u;
  double Ae = -q * re + cor_e;
  double An = -q * rn + kg * (gn + cn) + cor_n;
  double a_h = Ae * cos(psi) + An * sin(psi);
  ds[0] = V * sin(gam);
  ds[1] = V * cos(gam) * cos(psi) / (r * cp);
  ds[2] = V * cos(gam) * sin(psi) / r;
  ds[3] = Au * sin(gam) + a_h * cos(gam);
  ds[4] = (Au * cos(gam) - a_h * sin(gam)) / V + V / r * cos(gam);
  ds[5] = (-Ae * sin(psi) + An * cos(psi)) / (V * cos(gam)) - V / r * cos(gam) * cos(psi) *
                                                                    tan(phi);
  return GSL_SUCCESS;
}

static void enu_to_sph(const double y[6], double s[6])
{
  double ecef[3], v[3];
  geo_frame_to_ecef(&sc.frame, y, ecef);
  geo_frame_vec_to_ecef(&sc.frame, y + 3, v);
  double r = sqrt(ecef[0] * ecef[0] + ecef[1] * ecef[1] + ecef[2] * ecef[2]);
  double th = atan2(ecef[1], ecef[0]), phi = asin(ecef[2] / r);
  /* geocentric up, east, north */
  double up[3] = { cos(phi) * cos(th), cos(phi) * sin(th), sin(phi) };
  double ea[3] = { -sin(th), cos(th), 0.0 };
  double no[3] = { -sin(phi) * cos(th), -sin(phi) * sin(th), cos(phi) };
  double vu = v[0] * up[0] + v[1] * up[1] + v[2] * up[2];
  double ve = v[0] * ea[0] + v[1] * ea[1] + v[2] * ea[2];
  double vn = v[0] * no[0] + v[1] * no[1] + v[2] * no[2];
  double V = sqrt(vu * vu + ve * ve + vn * vn);
  s[0] = r;
  s[1] = th;
  s[2] = phi;
  s[3] = V;
  s[4] = asin(vu / V);
  s[5] = atan2(vn, ve);
}

static double sph_height(const double s[6])
{
  double ecef[3], lat, lon, h;
  sph_to_ecef(s, ecef);
  geo_ecef_to_lla(ecef, &lat, &lon, &h);
  return h - mis.site.altitude_m;
}

/* Advance s from t0 to t1 (same phase) with a fresh tight driver. */
static void sph_advance(sph_ctx_t *c, double t0, double t1, double s[6])
{
  gsl_odeiv2_system sys = { sph_rhs, NULL, 6, c };
  gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-3,
                                                       1e-11, 1e-13);
  double t = t0;
  int st = gsl_odeiv2_driver_apply(d, &t, t1, s);
  if (st != GSL_SUCCESS)
    harness_fail(__FILE__, __LINE__, "GSL driver failed (%d) at t = %g", st, t);
  gsl_odeiv2_driver_free(d);
}

/* Integrate body b in spherical form from (t0, s); returns landing time and
 * fills s with the landing state; sep_out (may be NULL) gets the state at
 * each part separation. */
static double sph_descent(int b, double t0, double s[6], double sep_out[][6])
{
  const traj_body_t *body = &sc.body[b];
  double t = t0;
  for (int k = 0; k < body->n_phases; k++) {
    const traj_phase_t *ph = &body->phase[k];
    if (ph->t_end_s <= t)
      continue;
    sph_ctx_t c = { ph, ph->mass_kg };
    double t_end = fmin(ph->t_end_s, t + 5000.0);
    /* March in 1 s pieces; when a piece ends below the site, bisect it. */
    while (t < t_end) {
      double t1 = fmin(t + 1.0, t_end), s1[6];
      memcpy(s1, s, sizeof s1);
      sph_advance(&c, t, t1, s1);
      if (sph_height(s1) <= 0.0) {
        double lo = t, hi = t1;
        for (int it = 0; it < 60; it++) {
          double mid = 0.5 * (lo + hi), sm[6];
          memcpy(sm, s, sizeof sm);
          sph_advance(&c, t, mid, sm);
          if (sph_height(sm) > 0.0)
            lo = mid;
          else
            hi = mid;
        }
        sph_advance(&c, t, hi, s);
        return hi;
      }
      memcpy(s, s1, sizeof s1);
      t = t1;
    }
    if (sep_out && b == 0)
      for (int p = 1; p < sc.n_bodies; p++)
        if (fabs(sc.body[p].t_first_s - t) < 1e-9)
          memcpy(sep_out[sc.body[p].part_index], s, 6 * sizeof s[0]);
  }
  harness_fail(__FILE__, __LINE__, "spherical descent did not land");
  return NAN;
}

static void compare_landing(const char *name, const traj_result_t *r, double t_sph,
                            const double s[6], double tol_m, double tol_s)
{
  double ecef[3], enu[3];
  sph_to_ecef(s, ecef);
  geo_frame_from_ecef(&sc.frame, ecef, enu);
  double d = hypot(enu[0] - r->land[0], enu[1] - r->land[1]);
  printf("%s: Cartesian lands %.3f s (%.2f, %.2f) m; spherical %.3f s (%.2f, %.2f) m; "
         "distance %.3f m\n", name, r->t_land_s, r->land[0], r->land[1], t_sph, enu[0],
         enu[1], d);
  CHECK_NEAR(d, 0.0, tol_m, "independent formulation and integrator");
  CHECK_NEAR(r->t_land_s, t_sph, tol_s, "independent formulation and integrator");
}

TEST_CASE(cartesian_agrees_with_spherical_eq3)
{
  load_default();
  mis.integrator.method = MISSION_METHOD_DORMAND_PRINCE; /* 5th order for tight runs */
  mis.integrator.rtol = 1e-10;
  mis.integrator.atol_pos_m = 1e-6;
  mis.integrator.atol_vel_mps = 1e-7;
  mis.integrator.max_steps = 10000000;
  build();
  static traj_nominal_t nom;
  fp_error_t err;
  CHECK_OK(traj_run_nominal(integ, &sc, NULL, 0, &nom, &err));
  double s[6], sep[MISSION_MAX_PARTS][6];
  enu_to_sph(sc.y0, s);
  double t = sph_descent(0, 0.0, s, sep);
  /* Both at tight tolerance; the remaining differences are the local
   * frame's height and wind-tilt approximations (< 1 cm, < 1e-6 rad) and
   * the 5 m air table (1e-7 relative), measured at 1-5 mm: 5 cm, 0.01 s. */
  compare_landing("capsule", &nom.body[0].res, t, s, 0.05, 0.01);
  for (int b = 1; b < sc.n_bodies; b++) {
    double sp[6];
    memcpy(sp, sep[sc.body[b].part_index], sizeof sp);
    double tb = sph_descent(b, sc.body[b].t_first_s, sp, NULL);
    compare_landing(sc.body[b].name, &nom.body[b].res, tb, sp, 0.05, 0.01);
  }
}

TEST_CASE(default_mission_landings)
{
  load_default();
  build();
  double levels[TRAJ_NOMINAL_MAX_LEVELS];
  size_t nl = traj_km_levels(&sc, levels, TRAJ_NOMINAL_MAX_LEVELS);
  static traj_nominal_t nom;
  fp_error_t err;
  CHECK_OK(traj_run_nominal(integ, &sc, levels, nl, &nom, &err));
  CHECK(nom.n_bodies == 3);
  const traj_result_t *cap = &nom.body[0].res, *cov = &nom.body[1].res,
                      *dro = &nom.body[2].res;
  CHECK(strcmp(nom.body[1].name, "cover") == 0 && strcmp(nom.body[2].name, "drogue") == 0);
  /* Issue 2: 480-660 s (independent integration ~540 s; paper's latest 667 s). */
  CHECK(cap->t_land_s > 480.0 && cap->t_land_s < 660.0);
  CHECK(cov->t_land_s > cap->t_land_s);
  CHECK(dro->t_land_s > cov->t_land_s);
  CHECK(cap->land[0] > 0.0 && cov->land[0] > 0.0 && dro->land[0] > 0.0);
  for (int b = 0; b < 3; b++) {
    CHECK_NEAR(traj_height_agl(&sc, nom.body[b].res.land), 0.0, 1e-5,
               "landing found inside the step, not overshot");
    /* crossing times rise as the level falls */
    for (size_t j = 1; j < nl; j++)
      if (!isnan(nom.body[b].t_s[j]))
        CHECK(nom.body[b].t_s[j - 1] > nom.body[b].t_s[j]);
  }
  printf("capsule %.1f s, cover %.1f s, drogue %.1f s\n", cap->t_land_s, cov->t_land_s,
         dro->t_land_s);
}

TEST_CASE(level_crossings_match_tight_run)
{
  load_default();
  mis.integrator.method = MISSION_METHOD_DORMAND_PRINCE;
  mis.integrator.rtol = 1e-6;
  build();
  double levels[TRAJ_NOMINAL_MAX_LEVELS];
  size_t nl = traj_km_levels(&sc, levels, TRAJ_NOMINAL_MAX_LEVELS);
  static traj_nominal_t a, b;
  fp_error_t err;
  CHECK_OK(traj_run_nominal(integ, &sc, levels, nl, &a, &err));
  sc.rtol = 1e-11;
  sc.atol_pos_m = 1e-7;
  sc.atol_vel_mps = 1e-8;
  sc.max_steps = 10000000;
  CHECK_OK(traj_run_nominal(integ, &sc, levels, nl, &b, &err));
  for (int k = 0; k < a.n_bodies; k++)
    for (size_t j = 0; j < nl; j++) {
      if (isnan(b.body[k].t_s[j])) {
        CHECK(isnan(a.body[k].t_s[j]));
        continue;
      }
      /* rtol 1e-6 on ~1e4 m positions: centimetres */
      CHECK_NEAR(a.body[k].t_s[j], b.body[k].t_s[j], 2e-3, "Hermite dense output, rtol 1e-6");
      CHECK_NEAR(a.body[k].east_m[j], b.body[k].east_m[j], 0.05, "rtol 1e-6");
      CHECK_NEAR(a.body[k].north_m[j], b.body[k].north_m[j], 0.05, "rtol 1e-6");
    }
}

TEST_CASE(states_at_times_agree_with_level_crossings)
{
  /* Two dense outputs of one integration: the state reported at the time a
   * level was crossed must be at that level, where the crossing was. */
  load_default();
  build();
  double levels[TRAJ_NOMINAL_MAX_LEVELS];
  size_t nl = traj_km_levels(&sc, levels, TRAJ_NOMINAL_MAX_LEVELS);
  double lt[16], le[16], ln[16], y[16 * 6];
  traj_levels_t lv = { nl, levels, lt, le, ln };
  traj_result_t r;
  fp_error_t err;
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, &lv, &err));
  double times[17];
  for (size_t j = 0; j < nl; j++)
    times[j] = lt[nl - 1 - j]; /* ascending times: descending levels */
  times[nl] = r.t_land_s + 10.0; /* after landing */
  traj_times_t tm = { nl + 1, times, y };
  CHECK_OK(traj_integrate_ex(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, NULL, &tm, &err));
  for (size_t j = 0; j < nl; j++) {
    const double *st = y + 6 * j;
    size_t lvl = nl - 1 - j;
    CHECK_NEAR(traj_height_agl(&sc, st), levels[lvl], 1e-3, "same interpolant; 0.01 mm root");
    CHECK_NEAR(st[0], le[lvl], 1e-3, "same interpolant");
    CHECK_NEAR(st[1], ln[lvl], 1e-3, "same interpolant");
    CHECK(st[5] < 0.0); /* descending */
  }
  CHECK(isnan(y[6 * nl]));
}

TEST_CASE(printed_added_mass_raises_terminal_speed)
{
  load_default();
  build();
  traj_result_t rc, rp;
  fp_error_t err;
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &rc, NULL, &err));
  mis.model.added_mass_form = MISSION_ADDED_MASS_PRINTED;
  build();
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &rp, NULL, &err));
  /* Eq. (4) as printed: terminal speed sqrt(2 (m + m_a) g / (rho CdS)). */
  double rho = rho_at(mis.site.altitude_m);
  double ma = 0.1 * GEO_PI * rho * 512.0;
  double expect = sqrt((mis.capsule.mass_kg + ma) / mis.capsule.mass_kg);
  CHECK_NEAR(rp.vel_land[2] / rc.vel_land[2], expect, 0.01 * expect,
             "vertical landing speeds; 1 %");
  CHECK(rp.t_land_s < 0.9 * rc.t_land_s);
  printf("printed form lands at %.1f s (consistent %.1f s); speed ratio %.4f, expected %.4f\n",
         rp.t_land_s, rc.t_land_s, rp.vel_land[2] / rc.vel_land[2], expect);
}

TEST_CASE(batch_matches_single_runs)
{
  load_default();
  mis.integrator.method = MISSION_METHOD_DORMAND_PRINCE;
  mis.integrator.rtol = 1e-6;
  build();
  /* the additive wind error too (sounding wind model's column) */
  traj_air_set_wind_sigma(&sc.air, &wind_error_default, 1200.0, 30000.0, 0.8);
  traj_sample_t smp[3] = {
    { 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0 },
    { -6.5, 1.1, 1.2, 1.2, 23.85, 0.0, 0.0 },
    { 6.5, 0.9, 0.8, 0.8, -17.0, -1.3, 2.1 },
  };
  double y0[18];
  for (int i = 0; i < 3; i++)
    memcpy(y0 + 6 * i, sc.y0, sizeof sc.y0);
  y0[6 + 2] += 500.0; /* second sample deploys 500 m higher */
  traj_result_t batch[3], one;
  fp_error_t err;
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 3, y0, smp, batch, NULL, &err));
  for (int i = 0; i < 3; i++) {
    CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, y0 + 6 * i, smp + i, &one, NULL, &err));
    CHECK_NEAR(batch[i].t_land_s, one.t_land_s, 2e-3, "same tolerance, other steps");
    CHECK_NEAR(batch[i].land[0], one.land[0], 0.05, "same tolerance, other steps");
    CHECK_NEAR(batch[i].land[1], one.land[1], 0.05, "same tolerance, other steps");
    for (int c = 0; c < 6; c++)
      CHECK_NEAR(batch[i].sep_state[1][c], one.sep_state[1][c], c < 3 ? 0.02 : 0.002,
                 "drogue release state; rtol 1e-6 of ~1e4 m");
  }
  /* Light, draggy, dense, windy and high lands later and farther east. */
  CHECK(batch[1].t_land_s > batch[0].t_land_s && batch[0].t_land_s > batch[2].t_land_s);
  CHECK(batch[1].land[0] > batch[0].land[0] && batch[0].land[0] > batch[2].land[0]);
}

/* A tracked body near the ground, sampled within its measurement error,
 * has samples that start below the site: they have landed, where and when
 * they start, and the rest of the batch is integrated as alone. */
TEST_CASE(samples_starting_below_the_site_have_landed)
{
  load_default();
  build();
  double y0[18];
  memcpy(y0, sc.y0, sizeof sc.y0);
  double below[6] = { 100.0, -200.0, -5.0, 3.0, 1.0, -8.0 };
  double at[6] = { -40.0, 30.0, -0.5, 0.0, 0.0, -7.0 }; /* just below */
  memcpy(y0 + 6, below, sizeof below);
  memcpy(y0 + 12, at, sizeof at);
  double hl[2] = { 1000.0, 2000.0 }, tt[6], ee[6], nn[6];
  traj_levels_t lv = { 2, hl, tt, ee, nn };
  traj_result_t r[3], one;
  fp_error_t err;
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 3, y0, NULL, r, &lv, &err));
  for (int i = 1; i < 3; i++) {
    CHECK(r[i].t_land_s == 0.0);
    CHECK(r[i].land[0] == y0[6 * i] && r[i].land[1] == y0[6 * i + 1]);
    CHECK(r[i].vel_land[2] == y0[6 * i + 5]);
    CHECK(isnan(tt[2 * i]) && isnan(tt[2 * i + 1])); /* crosses no level */
  }
  CHECK_OK(traj_integrate(integ, &sc, 0, 0.0, 1, y0, NULL, &one, NULL, &err));
  CHECK_NEAR(r[0].t_land_s, one.t_land_s, 2e-3, "the falling sample as alone");
  CHECK(isfinite(tt[0]) && isfinite(tt[1]) && tt[1] < tt[0]);
}

TEST_CASE(batched_rhs_matches_scalar_form)
{
  /* The vectorised batch right-hand side against traj_deriv() (model_core.h),
   * sample by sample, over phases, perturbations and both added-mass forms. */
  load_default();
  enum { N = 7 };
  for (int form = 0; form < 2; form++) {
    mis.model.added_mass_form = form ? MISSION_ADDED_MASS_PRINTED : MISSION_ADDED_MASS_CONSISTENT;
    build();
    traj_air_set_wind_sigma(&sc.air, &wind_error_default, 1200.0, 30000.0, 0.8);
    traj_sample_t smp[N];
    double y[6 * N], dy[6 * N];
    for (int i = 0; i < N; i++) {
      smp[i] = (traj_sample_t){ -6.5 + 2.1 * i, 0.9 + 0.03 * i, 0.8 + 0.06 * i,
                                0.8 + 0.05 * i, -18.0 + 6.0 * i, 0.4 * i - 1.1,
                                0.9 - 0.3 * i };
      double st[6] = { -3000.0 + 2385.0 * i, 1170.0 * i - 4000.0, 300.0 + 1400.0 * i,
                       3.0 + i, -2.0 + 0.5 * i, -60.0 + 7.0 * i };
      memcpy(y + 6 * i, st, sizeof st);
    }
    static const double times[] = { 0.3, 1.0, 16.0, 20.0, 25.0, 300.0 };
    for (size_t k = 0; k < sizeof times / sizeof times[0]; k++) {
      fp_error_t err;
      CHECK_OK(traj_integrator_eval_rhs(integ, &sc, 0, times[k], N, y, smp, dy, &err));
      const traj_phase_t *ph = NULL;
      for (int p = 0; p < sc.body[0].n_phases; p++)
        if (times[k] >= sc.body[0].phase[p].t_start_s && times[k] < sc.body[0].phase[p].t_end_s)
          ph = &sc.body[0].phase[p];
      for (int i = 0; i < N; i++) {
        double ref[6];
        traj_deriv(&sc, ph, &smp[i], times[k], y + 6 * i, ref);
        for (int c = 0; c < 6; c++)
          CHECK_NEAR(dy[6 * i + c], ref[c], 1e-12 * (1.0 + fabs(ref[c])),
                     "same equations, other rounding");
      }
    }
  }
}

TEST_CASE(second_order_fields_match_exact)
{
  load_default();
  build();
  double worst_g = 0.0, worst_ax = 0.0;
  for (double e = -60e3; e <= 60e3; e += 7777.0)
    for (double n = -60e3; n <= 60e3; n += 6666.0)
      for (double u = -500.0; u <= 20000.0; u += 4100.0) {
        double p[3] = { e, n, u }, g[3], gm[3], ea[3], na[3], eam[3], nam[3];
        traj_exact_gravity(&sc.frame, p, g);
        traj_field2_eval(&sc.gravity, p, gm);
        traj_exact_local_axes(&sc.frame, p, ea, na);
        traj_field2_eval(&sc.east_axis, p, eam);
        traj_field2_eval(&sc.north_axis, p, nam);
        for (int i = 0; i < 3; i++) {
          worst_g = fmax(worst_g, fabs(g[i] - gm[i]));
          worst_ax = fmax(worst_ax, fmax(fabs(ea[i] - eam[i]), fabs(na[i] - nam[i])));
        }
      }
  printf("second-order models within 60 km: gravity %.2e m/s^2, axes %.2e\n", worst_g,
         worst_ax);
  /* third-order terms at the corners (87 km from the origin): (d/R)^3 =
   * 2.5e-6, i.e. 2.5e-5 m/s^2 of gravity; bounds twice that */
  CHECK(worst_g < 5e-5);
  CHECK(worst_ax < 5e-6);
}

TEST_CASE(bad_calls_are_rejected)
{
  load_default();
  build();
  traj_result_t r;
  fp_error_t err;
  CHECK(traj_integrate(integ, &sc, 5, 0.0, 1, sc.y0, NULL, &r, NULL, &err) == FP_ERR_ARG);
  CHECK(traj_integrate(integ, &sc, 0, 0.0, 99, sc.y0, NULL, &r, NULL, &err) == FP_ERR_ARG);
  double hdesc[2] = { 2000.0, 1000.0 }, tt[2], ee[2], nn[2];
  traj_levels_t bad = { 2, hdesc, tt, ee, nn };
  CHECK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, &bad, &err) == FP_ERR_ARG);
  CHECK(strstr(err.msg, "must ascend") != NULL);
  CHECK(traj_integrate(integ, &sc, 1, 0.0, 1, sc.y0, NULL, &r, NULL, &err) == FP_ERR_ARG);
  double nowhere[6] = { 0, 0, NAN, 0, 0, -10 };
  CHECK(traj_integrate(integ, &sc, 0, 0.0, 1, nowhere, NULL, &r, NULL, &err) == FP_ERR_ARG);
  CHECK(strstr(err.msg, "no height") != NULL);
  sc.max_descent_s = 100.0;
  CHECK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, NULL, &err) ==
        FP_ERR_NOT_LANDED);
  CHECK(strstr(err.msg, "still falling") != NULL);
  sc.max_descent_s = 7200.0;
  sc.max_steps = 100;
  CHECK(traj_integrate(integ, &sc, 0, 0.0, 1, sc.y0, NULL, &r, NULL, &err) ==
        FP_ERR_NOT_LANDED);
  CHECK(strstr(err.msg, "max_steps") != NULL);
  CHECK(traj_integrator_create(0, &err) == NULL);
  traj_integrator_destroy(NULL);
}
