/* The hindcast's core (predictor/src/hindcast_core.c): the peers against an
 * independent computation on a shared descent, the robust state fit, the
 * sounding rule, the binomial interval, and a short hindcast of three
 * shared descents whose error shrinks toward the splash. */
#include "harness.h"

#include <stdlib.h>
#include <string.h>

#include "hindcast_core.h"
#include "test_descent.h"

#define R_SPHERE 6371008.8
#define M_PI 3.14159265358979323846

static fp_descent_t load(const char *name)
{
  fp_descent_t d;
  test_descent_load(name, &d);
  return d;
}

/* Great-circle distance on a sphere (haversine): independent of the
 * project's ellipsoidal frame; the two agree to 0.5 % over a few km. */
static double haversine_m(double lat1, double lon1, double lat2, double lon2)
{
  double r = M_PI / 180.0, dl = (lat2 - lat1) * r, dn = (lon2 - lon1) * r;
  double a = sin(dl / 2) * sin(dl / 2) + cos(lat1 * r) * cos(lat2 * r) * sin(dn / 2) * sin(dn / 2);
  return 2.0 * R_SPHERE * asin(sqrt(a));
}

/* The sounding's density by the ideal-gas law at the nearest levels'
 * linear T and log-linear p (what the issue calls "from the sounding's p and T"). */
static double rho_at(const wind_profile_t *w, double h)
{
  size_t k = 0;
  while (k + 2 < w->n && w->level[k + 1].alt_msl_m < h)
    k++;
  const wind_level_t *a = &w->level[k], *b = &w->level[k + 1];
  double f = (h - a->alt_msl_m) / (b->alt_msl_m - a->alt_msl_m);
  if (h < w->level[0].alt_msl_m) {
    /* below the lowest level: hydrostatic from it at its temperature */
    double p = a->pressure_pa * exp(-(h - a->alt_msl_m) * 9.80665 / (287.05 * a->temp_k));
    return p / (287.05 * a->temp_k);
  }
  double t = a->temp_k + f * (b->temp_k - a->temp_k);
  double p = exp(log(a->pressure_pa) + f * (log(b->pressure_pa) - log(a->pressure_pa)));
  return p / (287.05 * t);
}

TEST_CASE(peers_match_independent_computation)
{
  fp_descent_t d = load("HALO_20200202_140706"), s = load("HALO_20200202_135908");
  wind_profile_t w;
  fp_error_t err;
  CHECK_OK(fp_descent_sounding(&s, 50.0, &w, NULL, &err));
  const fp_descent_fix_t *last = &d.fix[d.n - 1];
  double checked = 0;
  for (double ttg = 600.0; ttg >= 60.0; ttg /= 2.0) {
    size_t i = fp_descent_index_at(&d, last->t_utc_s - ttg);
    const fp_descent_fix_t *b = &d.fix[i];
    size_t j = fp_descent_index_at(&d, b->t_utc_s - 10.0);
    const fp_descent_fix_t *a = &d.fix[j];
    double dt = b->t_utc_s - a->t_utc_s;
    double vz = (a->height_m - b->height_m) / dt;
    /* SondeHub: 10 m steps, the sea-level rate scaled by sqrt(1.225 / rho). */
    double v0 = vz * sqrt(rho_at(&w, b->height_m) / 1.225), e = 0, n = 0, t = 0;
    for (double h = b->height_m; h > 0.0; h -= 10.0) {
      double dh = h < 10.0 ? h : 10.0, mid = h - dh / 2, we, wn;
      double v = v0 * sqrt(1.225 / rho_at(&w, mid));
      wind_at(&w, mid, &we, &wn);
      e += we * dh / v;
      n += wn * dh / v;
      t += dh / v;
    }
    double lat = b->lat_deg + n / R_SPHERE * 180.0 / M_PI;
    double lon = b->lon_deg + e / (R_SPHERE * cos(b->lat_deg * M_PI / 180.0)) * 180.0 / M_PI;
    double plat, plon, pt;
    CHECK_OK(hc_peer_sondehub(&d, i, &w, &plat, &plon, &pt, &err));
    double drift = hypot(e, n);
    CHECK_NEAR(haversine_m(lat, lon, plat, plon), 0.0, 2.0 + 0.01 * drift,
               "sphere against ellipsoid, density rule within 1 %");
    CHECK_NEAR(pt, b->t_utc_s + t, 0.01 * t, "fall time, density rule within 1 %");
    /* Drift: the last 10 s horizontal velocity times height over rate. */
    double de = (b->lon_deg - a->lon_deg) * M_PI / 180.0 * R_SPHERE * cos(b->lat_deg * M_PI / 180.0);
    double dn = (b->lat_deg - a->lat_deg) * M_PI / 180.0 * R_SPHERE;
    double tl = b->height_m / vz;
    lat = b->lat_deg + dn / dt * tl / R_SPHERE * 180.0 / M_PI;
    lon = b->lon_deg + de / dt * tl / (R_SPHERE * cos(b->lat_deg * M_PI / 180.0)) * 180.0 / M_PI;
    CHECK_OK(hc_peer_drift(&d, i, &plat, &plon, &pt, &err));
    CHECK_NEAR(haversine_m(lat, lon, plat, plon), 0.0, 1.0 + 0.006 * hypot(de, dn) / dt * tl,
               "sphere against ellipsoid");
    CHECK_NEAR(pt, b->t_utc_s + tl, 1e-6, "exact");
    checked++;
  }
  CHECK(checked == 4);
  /* No fix 10 s before the first: no peer. */
  double x, y, z;
  CHECK(hc_peer_sondehub(&d, 0, &w, &x, &y, &z, &err) == FP_ERR_RANGE);
  CHECK(hc_peer_drift(&d, 3, &x, &y, &z, &err) == FP_ERR_RANGE);
  fp_descent_free(&d);
  fp_descent_free(&s);
}

TEST_CASE(state_fit_rejects_wild_first_fix)
{
  /* A body at 2.385 m/s east, -1.5 north, -12.25 up; the first fix 900 m
   * off (the shared set's 888 m/s), one more 60 m off. */
  fp_descent_t d = { .name = "SYN", .platform = "SYN", .n = 20 };
  d.fix = calloc(d.n, sizeof *d.fix);
  for (size_t i = 0; i < d.n; i++) {
    double t = (double)i, e = 2.385 * t + (i == 0 ? 900.0 : 0.0) + (i == 7 ? 60.0 : 0.0);
    d.fix[i].t_utc_s = 1000.0 + t;
    fp_descent_offset_position(13.8, -56.8, e, -1.5 * t, &d.fix[i].lat_deg, &d.fix[i].lon_deg);
    d.fix[i].height_m = 9000.0 - 12.25 * t;
  }
  fp_descent_state_t st;
  fp_error_t err;
  CHECK_OK(fp_descent_fit_state(&d, 1000.0, 1015.0, 1000.0, &st, &err));
  /* the rest exact but for the local frame's round trip (~2e-6 relative) */
  CHECK_NEAR(st.ve_mps, 2.385, 1e-4, "outlier steps rejected, the rest exact");
  CHECK_NEAR(st.vn_mps, -1.5, 1e-4, "outlier steps rejected, the rest exact");
  CHECK_NEAR(st.vu_mps, -12.25, 1e-6, "exact");
  CHECK(st.n_rejected == 3);  /* the step out of fix 0, into and out of fix 7 */
  double e, n;
  fp_descent_offset_m(13.8, -56.8, st.lat_deg, st.lon_deg, &e, &n);
  CHECK_NEAR(e, 0.0, 1e-3, "the median position ignores the wild fix");
  CHECK_NEAR(n, 0.0, 1e-3, "exact");
  CHECK_NEAR(st.height_m, 9000.0, 1e-6, "exact");
  CHECK(fp_descent_fit_state(&d, 1000.0, 1001.0, 1000.0, &st, &err) == FP_ERR_MISSING);
  fp_descent_free(&d);
}

TEST_CASE(sounding_rule_and_interval)
{
  fp_descent_t l[4];
  memset(l, 0, sizeof l);
  double t[4] = { 1580650000.0, 1580650000.0 + 100.0, 1580650000.0 + 1000.0,
                  1580650000.0 + 1500.0 };
  fp_descent_fix_t fx[4];
  memset(fx, 0, sizeof fx);
  const char *plat[4] = { "HALO", "HALO", "P3", "HALO" };
  for (int i = 0; i < 4; i++) {
    fx[i].t_utc_s = t[i];
    l[i].fix = &fx[i];
    l[i].n = 1;
    snprintf(l[i].platform, sizeof l[i].platform, "%s", plat[i]);
  }
  /* For l[3]: l[2] is another platform; l[1] and l[0] are 1400 and 1500 s
   * older: the latest, l[1].  For l[1]: l[0] is 100 s older, under 2 min. */
  CHECK(fp_descent_predecessor(&l[3], l, 4, HC_SOUNDING_MIN_AGE_S, HC_SOUNDING_MAX_AGE_S) == 1);
  CHECK(fp_descent_predecessor(&l[1], l, 4, HC_SOUNDING_MIN_AGE_S, HC_SOUNDING_MAX_AGE_S) == -1);
  CHECK(fp_descent_predecessor(&l[2], l, 4, HC_SOUNDING_MIN_AGE_S, HC_SOUNDING_MAX_AGE_S) == -1);
  /* Clopper-Pearson, against the tabulated values (e.g. Brown, Cai and
   * DasGupta 2001): 5 of 10 -> [0.1871, 0.8129]; 0 of 5 -> [0, 0.5218]. */
  hc_share_t s = hc_share(5, 10);
  CHECK_NEAR(s.lo, 0.1871, 1e-4, "table");
  CHECK_NEAR(s.hi, 0.8129, 1e-4, "table");
  s = hc_share(0, 5);
  CHECK_NEAR(s.lo, 0.0, 0.0, "k = 0");
  CHECK_NEAR(s.hi, 0.5218, 1e-4, "table");
}

TEST_CASE(hindcast_narrows_toward_splash)
{
  const char *names[3] = { "HALO_20200202_134343", "HALO_20200202_140706",
                           "HALO_20200202_142141" };
  const char *snds[3] = { "HALO_20200202_133858", "HALO_20200202_135908",
                          "HALO_20200202_141205" };
  hc_opts_t o = hc_defaults();
  o.mission.samples = 40;
  o.step_s = 120.0;
  hc_descent_t h[3];
  for (int i = 0; i < 3; i++) {
    fp_descent_t d = load(names[i]), s = load(snds[i]);
    fp_error_t err;
    CHECK_OK(hc_evaluate(&d, &s, &o, &h[i], &err));
    /* Every reported time is there once, in time order, with its time to go. */
    int seen[HC_N_REPORTS] = { 0 };
    for (size_t j = 0; j < h[i].n; j++) {
      const hc_point_t *p = &h[i].pt[j];
      if (p->report >= 0)
        seen[p->report]++;
      if (p->report > 0)
        CHECK(p->time_to_go_s >= hc_report_ttg_s[p->report] &&
              p->time_to_go_s < hc_report_ttg_s[p->report] + 5.0); /* the fix at or before */
      if (j > 0)
        CHECK(p->t_utc_s >= h[i].pt[j - 1].t_utc_s);
      /* the radii grow with the probability */
      for (int k = 1; k < p->n_containment; k++)
        CHECK(p->contain_r_m[k] >= p->contain_r_m[k - 1]);
    }
    for (int r = 0; r < HC_N_REPORTS; r++)
      CHECK(seen[r] == 1);
    /* The track pulls the prediction in: at 60 s to go the model is far
     * closer than from the first fix (tens of metres of drift remain). */
    const hc_point_t *first = &h[i].pt[0], *late = NULL;
    for (size_t j = 0; j < h[i].n; j++)
      if (h[i].pt[j].report == 4)
        late = &h[i].pt[j];
    CHECK(late && late->model_err_m < 0.5 * first->model_err_m);
    CHECK(late && fabs(late->model_time_err_s) < fabs(first->model_time_err_s) + 2.0);
    fp_descent_free(&d);
    fp_descent_free(&s);
  }
  hc_row_t rows[HC_N_REPORTS];
  fp_error_t err;
  CHECK_OK(hc_summarise(h, 3, rows, &err));
  for (int r = 0; r < HC_N_REPORTS; r++) {
    CHECK(rows[r].n == 3);
    /* the median of three is the middle one */
    double v[3];
    for (int i = 0; i < 3; i++)
      for (size_t j = 0; j < h[i].n; j++)
        if (h[i].pt[j].report == r)
          v[i] = h[i].pt[j].model_err_m;
    double lo = fmin(v[0], fmin(v[1], v[2])), hi = fmax(v[0], fmax(v[1], v[2]));
    CHECK_NEAR(rows[r].model_med_m, v[0] + v[1] + v[2] - lo - hi, 1e-9, "middle of three");
    CHECK(rows[r].coverage[0].k <= rows[r].coverage[rows[r].n_containment - 1].k);
  }
  CHECK(rows[4].model_med_m < rows[0].model_med_m);
  for (int i = 0; i < 3; i++)
    hc_descent_free(&h[i]);
}

/* The paired diagnosis against SondeHub (hc_point_t's sh_* columns; docs/
 * model.md, "Real descents"): SondeHub's fall with each of the model's
 * parts swapped in.  Its two ends are known: in paper mode the prior's mean
 * wind is the sounding's itself (no mixed layer), so the fall through it is
 * SondeHub's to the table's interpolation; and with the model's fall time
 * and mean wind both swapped in, the deterministic fall lands where the
 * ensemble's expected landing does, up to the start (the smoothed state
 * against the raw fix) and the ensemble's nonlinearity, small late in the
 * fall. */
TEST_CASE(paired_diagnosis_reproduces_its_ends)
{
  const char *names[2] = { "HALO_20200202_140706", "HALO_20200202_142141" };
  const char *snds[2] = { "HALO_20200202_135908", "HALO_20200202_141205" };
  for (int mode = 0; mode < 2; mode++)
    for (int i = 0; i < 2; i++) {
      hc_opts_t o = hc_defaults();
      o.mission.samples = 100;
      o.step_s = 3600.0;
      o.mission.wind_model = mode == 0 ? MISSION_WIND_PAPER : MISSION_WIND_SOUNDING;
      fp_descent_t d = load(names[i]), s = load(snds[i]);
      fp_error_t err;
      hc_descent_t h;
      CHECK_OK(hc_evaluate(&d, &s, &o, &h, &err));
      int late = 0;
      for (size_t j = 0; j < h.n; j++) {
        const hc_point_t *p = &h.pt[j];
        if (p->report == 0) {
          CHECK(isnan(p->sh_model_both_err_m) && isnan(p->sh_prior_wind_err_m));
          continue;
        }
        CHECK(isfinite(p->sondehub_err_m) && isfinite(p->sh_model_rate_err_m) &&
              isfinite(p->sh_model_wind_err_m) && isfinite(p->sh_model_both_err_m) &&
              isfinite(p->sh_true_rate_err_m) && isfinite(p->sh_model_wind_true_rate_err_m));
        CHECK_NEAR(hypot(p->model_err_east_m, p->model_err_north_m), p->model_err_m, 1e-9,
                   "the vector of the error");
        CHECK_NEAR(hypot(p->sondehub_err_east_m, p->sondehub_err_north_m), p->sondehub_err_m,
                   0.5 + 1e-3 * p->sondehub_err_m, "local offset against geodesic");
        if (mode == 0)
          CHECK_NEAR(p->sh_prior_wind_err_m, p->sondehub_err_m, 1.0,
                     "paper mode: the prior's mean wind is the sounding's");
        if (p->report >= 3) { /* 120 and 60 s */
          double tol = p->report == 3 ? 40.0 : 20.0;
          CHECK_NEAR(p->sh_model_both_err_m, p->model_err_m, tol,
                     "the deterministic fall through the model's parts");
          late++;
        }
      }
      CHECK(late == 2);
      hc_descent_free(&h);
      fp_descent_free(&d);
      fp_descent_free(&s);
    }
}
