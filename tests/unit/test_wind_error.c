/* The sounding's wind-error model (fp/wind_error.h), its use by the sampler
 * (uncertainty.wind_model = "sounding") and its fit (tools/wind_fit):
 * the formula against hand values, the t deviate against the closed-form
 * t_4 quantile and quadrature moments, the additive mode's landing spread
 * and shape against sigma x fall time and the t, paper mode untouched, the
 * mission's checks, the fit recovering known coefficients and a known nu
 * from synthetic pairs, and the pairing of real descents against their
 * binned soundings (all predecessors, and the hindcast's alone); the lag
 * correlation against an AR(1)'s, the wind part of a landing error against
 * closed forms (a constant error, a scaled shear). */
#include "harness.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <string.h>

#include "fp/mission.h"
#include "fp/wind_error.h"
#include "test_descent.h"
#include "traj/atmosphere.h"
#include "traj/descent.h"
#include "traj/pipeline.h"
#include "traj/uncertainty.h"
#include "wind_fit.h"

static wind_error_model_t constant_model(double s0, double corr_m)
{
  wind_error_model_t m;
  memset(&m, 0, sizeof m);
  m.s0_mps = s0;
  m.n_nodes = 1;
  m.node_g[0] = 1.0;
  m.corr_length_m = corr_m;
  return m;
}

/* constant_model(s0, corr_m) growing by a per second of age and b per
 * metre of distance, with the height factor g[i] at node_h_m h[i], i < n
 * (ascending heights). */
static wind_error_model_t growing_model(double s0, double corr_m, double a_mps_per_s,
                                        double b_mps_per_m, int n, const double *h,
                                        const double *g)
{
  wind_error_model_t m = constant_model(s0, corr_m);
  m.a_mps_per_s = a_mps_per_s;
  m.b_mps_per_m = b_mps_per_m;
  m.n_nodes = n;
  for (int i = 0; i < n; i++)
    m.node_h_m[i] = h[i], m.node_g[i] = g[i];
  return m;
}

TEST_CASE(sigma_and_correlation_formula)
{
  wind_error_model_t m = growing_model(0.85, 700.0, 1.5 / 3600.0, 0.009e-3, 3,
                                       (const double[]){ 0.0, 2000.0, 8000.0 },
                                       (const double[]){ 1.0, 2.0, 1.25 });
  fp_error_t err;
  CHECK_OK(wind_error_validate(&m, "t", &err));
  /* 30 min, 60 km, 5 km: g = 2 + (1.25 - 2) * 0.5 */
  double v = 0.85 * 0.85 + 0.75 * 0.75 + 0.54 * 0.54;
  CHECK_NEAR(wind_error_sigma_mps(&m, 1800.0, 60e3, 5000.0), sqrt(v) * 1.625, 1e-12, "hand");
  CHECK_NEAR(wind_error_sigma_mps(&m, -1800.0, 60e3, 5000.0), sqrt(v) * 1.625, 1e-12,
             "age sign");
  CHECK_NEAR(wind_error_height_factor(&m, -50.0), 1.0, 0, "held below");
  CHECK_NEAR(wind_error_height_factor(&m, 12000.0), 1.25, 0, "held above");
  CHECK_NEAR(wind_error_corr(&m, 1200.0, 500.0), exp(-1.0), 1e-15, "one length apart");
  CHECK_NEAR(wind_error_corr(&m, 500.0, 500.0), 1.0, 0, "same height");
  /* every rejection */
  wind_error_model_t b = m;
  b.s0_mps = NAN;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_NONFINITE && strstr(err.msg, "s0_mps"));
  b = m, b.b_mps_per_m = -1e-6;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "b_mps_per_m"));
  b = m, b.corr_length_m = 0.0;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "corr_length"));
  b = m, b.n_nodes = 0;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE);
  b = m, b.node_h_m[2] = 2000.0;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_ORDER && strstr(err.msg, "node 2"));
  b = m, b.node_h_m[1] = INFINITY;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_NONFINITE);
  b = m, b.nu = 1.9; /* a t of infinite variance */
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "nu"));
  b = m, b.nu = INFINITY;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "nu"));
  b = m, b.nu = 4.26;
  CHECK_OK(wind_error_validate(&b, "t", &err));
  CHECK_OK(wind_error_validate(&wind_error_default, "builtin", &err));
}

/* The learning's correlation: the Matern 3/2 of the hand formula for one
 * length, the fallback to corr_length_m, and for a length varying in
 * height (the fitted default's) a correlation matrix that is symmetric,
 * 1 on its diagonal and positive definite (Cholesky) on a 50 m grid. */
TEST_CASE(matern_correlation_with_length_per_height)
{
  wind_error_model_t m = growing_model(0.85, 700.0, 0.0, 0.0, 2, (const double[]){ 0.0, 5000.0 },
                                       (const double[]){ 1.0, 1.0 });
  double x = sqrt(3.0) * 300.0 / 700.0;
  CHECK_NEAR(wind_error_corr_m32(&m, 1000.0, 1300.0), (1.0 + x) * exp(-x), 1e-15,
             "not fitted: over corr_length_m");
  m.node_len_m[0] = m.node_len_m[1] = 450.0;
  fp_error_t err;
  CHECK_OK(wind_error_validate(&m, "t", &err));
  x = sqrt(3.0) * 300.0 / 450.0;
  CHECK_NEAR(wind_error_corr_m32(&m, 1000.0, 1300.0), (1.0 + x) * exp(-x), 1e-15, "one length");
  CHECK_NEAR(wind_error_m32_length(&m, 9000.0), 450.0, 0, "held above");
  wind_error_model_t b = m;
  b.node_len_m[1] = 0.0;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "all or none"));
  b.node_len_m[1] = -5.0;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "node_len_m"));
  /* the fitted default: lengths at every node, a valid correlation */
  const wind_error_model_t *d = &wind_error_default;
  for (int k = 0; k < d->n_nodes; k++)
    CHECK(d->node_len_m[k] > 0.0);
  enum { N = 200 };
  static double c[N * N];
  for (int i = 0; i < N; i++)
    for (int j = 0; j < N; j++)
      c[i * N + j] = wind_error_corr_m32(d, 50.0 * i, 50.0 * j);
  for (int i = 0; i < N; i++) {
    CHECK_NEAR(c[i * N + i], 1.0, 1e-15, "diagonal");
    for (int j = 0; j < i; j++)
      CHECK(c[i * N + j] == c[j * N + i] && c[i * N + j] > 0.0 && c[i * N + j] < 1.0);
  }
  gsl_matrix_view v = gsl_matrix_view_array(c, N, N);
  for (int i = 0; i < N; i++)
    c[i * N + i] += 1e-9; /* a smooth kernel's round-off on a dense grid */
  gsl_set_error_handler_off();
  CHECK(gsl_linalg_cholesky_decomp1(&v.matrix) == GSL_SUCCESS);
}

/* The mixed layer's correlation (wind_error_ml_corr()) against its
 * construction, sampled: with e the Matern process of the model's lengths
 * (heights at and above the layer's top D), the layer's error is sqrt(w) c
 * + sqrt(1 - w) b(h), c = (k / sqrt w) e(D) + sqrt(1 - k^2 / w) eta, b an
 * independent Matern process, eta an independent unit normal.  20,000
 * draws (seeded) at two heights inside and two above: every sample
 * correlation within 4 standard errors of the formula; the matrix on a 50 m
 * grid through the layer positive definite; a coupling beyond sqrt w (no
 * such construction) refused. */
TEST_CASE(mixed_layer_correlation_is_its_construction)
{
  wind_error_model_t m = growing_model(0.85, 700.0, 0.0, 0.0, 2, (const double[]){ 0.0, 5000.0 },
                                       (const double[]){ 1.0, 1.0 });
  m.node_len_m[0] = 400.0, m.node_len_m[1] = 800.0;
  m.ml_depth_m = 600.0;
  m.ml_shear_factor = 0.2;
  m.ml_common = 0.5;
  m.ml_coupling = 0.6;
  fp_error_t err;
  CHECK_OK(wind_error_validate(&m, "t", &err));
  const double h[4] = { 100.0, 450.0, 900.0, 1500.0 }; /* two inside, two above */
  const double D = m.ml_depth_m, w = m.ml_common, k = m.ml_coupling;
  /* the Matern at D, h[2], h[3] and at h[0], h[1] (b), by Cholesky */
  double ha[3] = { D, h[2], h[3] }, la[9], lb[4];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      la[i * 3 + j] = wind_error_corr_m32(&m, ha[i], ha[j]);
  for (int i = 0; i < 2; i++)
    for (int j = 0; j < 2; j++)
      lb[i * 2 + j] = wind_error_corr_m32(&m, h[i], h[j]);
  gsl_matrix_view va = gsl_matrix_view_array(la, 3, 3), vb = gsl_matrix_view_array(lb, 2, 2);
  gsl_set_error_handler_off();
  CHECK(gsl_linalg_cholesky_decomp1(&va.matrix) == GSL_SUCCESS);
  CHECK(gsl_linalg_cholesky_decomp1(&vb.matrix) == GSL_SUCCESS);
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 20260418);
  enum { NS = 20000 };
  double s[4][4] = { { 0 } };
  for (int n = 0; n < NS; n++) {
    double za[3], zb[2], ea[3] = { 0, 0, 0 }, eb[2] = { 0, 0 };
    for (int i = 0; i < 3; i++)
      za[i] = gsl_ran_ugaussian(r);
    for (int i = 0; i < 2; i++)
      zb[i] = gsl_ran_ugaussian(r);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j <= i; j++)
        ea[i] += gsl_matrix_get(&va.matrix, (size_t)i, (size_t)j) * za[j];
    for (int i = 0; i < 2; i++)
      for (int j = 0; j <= i; j++)
        eb[i] += gsl_matrix_get(&vb.matrix, (size_t)i, (size_t)j) * zb[j];
    double c = k / sqrt(w) * ea[0] + sqrt(1.0 - k * k / w) * gsl_ran_ugaussian(r);
    double e[4] = { sqrt(w) * c + sqrt(1.0 - w) * eb[0], sqrt(w) * c + sqrt(1.0 - w) * eb[1],
                    ea[1], ea[2] };
    for (int i = 0; i < 4; i++)
      for (int j = 0; j < 4; j++)
        s[i][j] += e[i] * e[j] / NS;
  }
  gsl_rng_free(r);
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < i; j++) {
      double got = s[i][j] / sqrt(s[i][i] * s[j][j]);
      double want = wind_error_ml_corr(&m, h[i], h[j], 0.0);
      double se = (1.0 - want * want) / sqrt((double)NS);
      printf("heights %4.0f, %4.0f m: sampled %.4f, formula %.4f (se %.4f)\n", h[i], h[j],
             got, want, se);
      CHECK(fabs(got - want) < 4.0 * se + 1e-3);
    }
  /* positive definite through the layer's top on a 50 m grid */
  enum { N = 40 };
  static double cm[N * N];
  for (int i = 0; i < N; i++)
    for (int j = 0; j < N; j++)
      cm[i * N + j] = wind_error_ml_corr(&m, 50.0 * i, 50.0 * j, 0.0);
  gsl_matrix_view v = gsl_matrix_view_array(cm, N, N);
  for (int i = 0; i < N; i++)
    cm[i * N + i] += 1e-9;
  CHECK(gsl_linalg_cholesky_decomp1(&v.matrix) == GSL_SUCCESS);
  /* the prior's mean: the sounding's departure from its layer mean, less f */
  CHECK_NEAR(wind_error_ml_mean(&m, 100.0, 7.0, 5.0), (0.2 - 1.0) * 2.0, 1e-15, "inside");
  CHECK(wind_error_ml_mean(&m, 600.0, 7.0, 5.0) == 0.0);
  wind_error_model_t b = m;
  b.ml_coupling = 0.75; /* > sqrt 0.5 */
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "ml_coupling"));
  b = m;
  b.ml_shear_factor = 1.5;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "ml_shear"));
  b = m;
  b.ml_depth_m = -1.0;
  CHECK(wind_error_validate(&b, "t", &err) == FP_ERR_RANGE && strstr(err.msg, "ml_depth_m"));
  b = m;
  b.ml_depth_m = 0.0; /* no layer: the Matern */
  CHECK(wind_error_ml_corr(&b, 100.0, 900.0, 0.0) == wind_error_corr_m32(&b, 100.0, 900.0));
}

/* The t_4 quantile in closed form (Hill 1970; the one even nu > 2 with
 * one): alpha = 4 p (1 - p), q = cos(acos(sqrt alpha) / 3) / sqrt alpha,
 * t = sign(p - 1/2) 2 sqrt(q - 1); variance nu / (nu - 2) = 2. */
static double t4_quantile(double p)
{
  double a = 4.0 * p * (1.0 - p), q = cos(acos(sqrt(a)) / 3.0) / sqrt(a);
  return (p < 0.5 ? -2.0 : 2.0) * sqrt(q - 1.0);
}

typedef struct { double nu, s; int k; } tmom_t;
static double tmom_f(double x, void *p)
{
  const tmom_t *a = p;
  return pow(x, a->k) * gsl_ran_tdist_pdf(x / a->s, a->nu) / a->s;
}

/* E[x^k] of the unit-variance t truncated at the probability the normal's
 * +-3 leaves outside (where the sampler's truncated normal maps it), by
 * quadrature of the t's density (GSL), not through its quantile */
static double truncated_t_moment(double nu, int k)
{
  tmom_t a = { nu, sqrt((nu - 2.0) / nu), k };
  double c = gsl_cdf_tdist_Qinv(gsl_cdf_ugaussian_Q(3.0), nu) * a.s;
  gsl_integration_workspace *ws = gsl_integration_workspace_alloc(200);
  gsl_function f = { tmom_f, &a };
  double r, e, mass;
  gsl_integration_qags(&f, -c, c, 0, 1e-11, 200, ws, &r, &e);
  a.k = 0;
  gsl_integration_qags(&f, -c, c, 0, 1e-11, 200, ws, &mass, &e);
  gsl_integration_workspace_free(ws);
  return r / mass;
}

TEST_CASE(t_deviate_quantiles_and_moments)
{
  /* the unit-variance t's quantile against the closed form of t_4 / sqrt 2 */
  static const double ps[] = { 0.0123, 0.3, 0.6, 0.9, 0.99, 0.99865 };
  for (size_t i = 0; i < sizeof ps / sizeof ps[0]; i++)
    CHECK_NEAR(wind_error_t_quantile(ps[i], 4.0), t4_quantile(ps[i]) / sqrt(2.0),
               1e-9 * fabs(t4_quantile(ps[i])), "t_4: GSL's inversion to ~1e-10");
  CHECK(wind_error_t_quantile(0.9, 0.0) == gsl_cdf_ugaussian_Pinv(0.9));
  wind_error_model_t m = wind_error_default;
  m.nu = 0.0;
  CHECK(wind_error_deviate(&m, 2.385) == 2.385 && wind_error_deviate(&m, -0.7) == -0.7);
  /* heavier than the normal beyond ~1.5 sigma, lighter in between (same
   * variance): the signature the fit measures */
  m.nu = 4.0;
  CHECK(wind_error_deviate(&m, 0.0) == 0.0);
  CHECK(wind_error_deviate(&m, 3.0) > 3.6 && wind_error_deviate(&m, 0.6745) < 0.6745);
  double prev = -INFINITY;
  for (double z = -3.0; z <= 3.0; z += 0.0625) {
    double d = wind_error_deviate(&m, z);
    CHECK(d > prev && d == -wind_error_deviate(&m, -z)); /* monotone and odd */
    prev = d;
  }
  m.nu = 1e7;
  CHECK_NEAR(wind_error_deviate(&m, 1.7), 1.7, 1e-5, "nu -> infinity: the normal");
  /* the sampler's table against the exact map, off its nodes, for the
   * built-in nu and a heavier 3: linear interpolation, h^2 / 8 |q''| */
  static const double nus[] = { 3.0, -1.0 };
  for (int j = 0; j < 2; j++) {
    m.nu = nus[j] > 0.0 ? nus[j] : wind_error_default.nu;
    double tab[TRAJ_WIND_DEV_N], worst = 0.0;
    traj_wind_deviate_table(&m, tab);
    for (double z = -2.99931; z < 3.0; z += 0.00737)
      worst = fmax(worst, fabs(traj_wind_deviate(&m, tab, z) - wind_error_deviate(&m, z)));
    printf("nu %.2f: table error at most %.2g\n", m.nu, worst);
    CHECK(worst < 3e-5); /* 1.2e-5 at the fitted nu, 2.5e-5 at 3 */
    CHECK(traj_wind_deviate(&m, tab, -3.25) == wind_error_deviate(&m, -3.25)); /* exact beyond */
    CHECK(traj_wind_deviate(&m, tab, 3.0) == wind_error_deviate(&m, 3.0));
  }
  /* a normal sample truncated at +-3 (the sampler's) mapped through nu =
   * 4.5: the truncated t's variance and kurtosis by quadrature, and its
   * CDF at a few points */
  m.nu = 4.5;
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 2385);
  enum { N = 200000 };
  double s2 = 0.0, s4 = 0.0;
  static const double xs[] = { -2.5, -1.0, 0.3, 1.8, 3.1 };
  size_t below[5] = { 0 };
  for (int i = 0; i < N; i++) {
    double z;
    do
      z = gsl_ran_ugaussian(r);
    while (fabs(z) > 3.0);
    double d = wind_error_deviate(&m, z);
    s2 += d * d, s4 += d * d * d * d;
    for (int k = 0; k < 5; k++)
      below[k] += d < xs[k];
  }
  gsl_rng_free(r);
  double v = s2 / N, kurt = s4 / N / (v * v);
  double ev = truncated_t_moment(4.5, 2), ek = truncated_t_moment(4.5, 4) / (ev * ev);
  printf("nu 4.5 truncated at Phi(+-3): variance %.4f (quadrature %.4f), kurtosis %.3f "
         "(%.3f)\n", v, ev, kurt, ek);
  /* sd of a sample variance: sqrt((kurt - 1) / N) ~ 0.5 %; 4 sd */
  CHECK_NEAR(v, ev, 0.02 * ev, "variance");
  /* the same 0.27 % cut off as the normal's +-3, but of a t it carries
   * more of the unit variance than the normal's 2.7 % */
  CHECK(ev > 0.85 && ev < 0.9733);
  /* the fourth moment's sd is larger (moments to 8): 10 % */
  CHECK_NEAR(kurt, ek, 0.1 * ek, "kurtosis");
  CHECK(ek > 4.0);
  double sc = sqrt(2.5 / 4.5), lo = gsl_cdf_ugaussian_P(-3.0);
  for (int k = 0; k < 5; k++) {
    double F = (gsl_cdf_tdist_P(xs[k] / sc, 4.5) - lo) / (1.0 - 2.0 * lo);
    double sd = sqrt(F * (1.0 - F) / N);
    CHECK_NEAR((double)below[k] / N, F, 4.0 * sd, "CDF, 4 binomial sd");
  }
}

TEST_CASE(k_eff_limits)
{
  /* fully correlated: one deviate is exact; short correlation: the
   * height-mean of a constant sigma over H with exp(-d/L) has variance
   * ~ 2 L / H sigma^2 (H >> L) */
  wind_error_model_t m = constant_model(1.3, 1e9);
  CHECK_NEAR(traj_wind_error_k_eff(&m, 600, 3e4, 0, 8000), 1.0, 1e-5, "L >> H: 1 - H / 3L");
  m.corr_length_m = 100.0;
  double k = traj_wind_error_k_eff(&m, 600, 3e4, 0, 10000);
  CHECK_NEAR(k, sqrt(2 * 100.0 / 10000.0), 0.05 * k, "2 L / H; grid of 50 m: 5 %");
  double kd = traj_wind_error_k_eff(&wind_error_default, 1200, 5e4, 0, 10000);
  CHECK(kd > 0.0 && kd < 1.0);
}

/* A light body under a canopy, deployed at its terminal speed straight down
 * (a sonde): no other factor uncertain. */
static const char *sonde_cfg =
    "name = \"sonde\";\n"
    "site = { latitude_deg = 13.5; longitude_deg = -57.5; altitude_m = 0.0; };\n"
    "deployment = { latitude_deg = 13.5; longitude_deg = -57.5; altitude_m = 4000.0;\n"
    "  speed_mps = 12.8; flight_path_deg = -90.0; azimuth_deg = 0.0; t_utc_s = 1579706302.0; };\n"
    "capsule = { mass_kg = 1.0; cds_m2 = 0.0; };\n"
    "stages = ( { canopy = \"chute\"; start_s = 0.0; inflated_s = 0.0; cds_m2 = 0.145; } );\n"
    "wind = { file = \"siziwang-dec-synthetic.wind\"; };\n"
    "model = { earth_rotation = false; };\n"
    "integrator = { method = \"dormand_prince\"; rtol = 1.0e-7; };\n"
    "uncertainty = { altitude_m = 0.0; longitude_deg = 0.0; latitude_deg = 0.0; speed_mps = 0.0;\n"
    "  flight_path_deg = 0.0; azimuth_deg = 0.0; mass_kg = 0.0; drag_coeff_rel = 0.0;\n"
    "  density_rel = 0.0; wind_model = \"";
static const char *sonde_tail =
    "\"; };\n"
    "pipeline = { samples = 1000; sampler = \"rqmc\"; method = \"f0\"; threads = 1; };\n";

static fp_status_t load_sonde(const char *model, mission_t *m, fp_error_t *err)
{
  char text[4096];
  snprintf(text, sizeof text, "%s%s%s", sonde_cfg, model, sonde_tail);
  return mission_load_text(text, "sonde.cfg", "builtin:", m, err);
}

TEST_CASE(mission_sounding_needs_time_and_place)
{
  mission_t *m = malloc(sizeof *m);
  fp_error_t err;
  CHECK(load_sonde("sounding", m, &err) == FP_ERR_MISSING);
  CHECK(strstr(err.msg, "wind_model") && strstr(err.msg, "time_utc_s"));
  CHECK_OK(load_sonde("paper", m, &err));
  CHECK(m->wind_model == MISSION_WIND_PAPER && !wind_has_time(&m->wind));
  m->wind_model = MISSION_WIND_SOUNDING;
  m->wind.t_utc_s = 1579705800.0;
  CHECK(mission_validate(m, &err) == FP_ERR_MISSING && strstr(err.msg, "place"));
  m->wind.lat_deg = 13.4, m->wind.lon_deg = -57.9;
  CHECK_OK(mission_validate(m, &err));
  m->deployment.t_utc_s = NAN;
  CHECK(mission_validate(m, &err) == FP_ERR_MISSING && strstr(err.msg, "deployment.t_utc_s"));
  char text[4096];
  snprintf(text, sizeof text, "%s%s%s", sonde_cfg, "gusty", sonde_tail);
  CHECK(mission_load_text(text, "sonde.cfg", "builtin:", m, &err) != FP_OK &&
        strstr(err.msg, "wind_model"));
  free(m);
}

TEST_CASE(paper_mode_maps_factors_as_before)
{
  mission_t *m = malloc(sizeof *m);
  fp_error_t err;
  CHECK_OK(mission_load_builtin(m, &err));
  unc_model_t u;
  unc_init(&u, m);
  CHECK(u.dim == 11 && !u.wind_additive);
  traj_scenario_t s;
  CHECK_OK(traj_scenario_create(&s, m, &err));
  double dev[MF_COUNT] = { 0 }, y0[6];
  dev[MF_WIND_DIR] = 7.5, dev[MF_WIND_SPEED] = -0.12;
  traj_sample_t smp;
  unc_apply(&u, &s, dev, y0, &smp);
  CHECK(smp.wind_dir_deg == 7.5 && smp.wind_scale == 1.0 - 0.12);
  CHECK(smp.wind_err_e == 0.0 && smp.wind_err_n == 0.0);
  for (size_t k = 0; k < s.air.n; k++)
    CHECK(s.air.node[k][3] == 0.0);
  /* sounding mode: the same 11 factors, the wind pair as east/north deviates */
  m->wind_model = MISSION_WIND_SOUNDING;
  unc_init(&u, m);
  CHECK(u.dim == 11 && u.wind_additive && u.three_sigma[MF_WIND_DIR] == 3.0);
  unc_apply(&u, &s, dev, y0, &smp);
  CHECK(smp.wind_dir_deg == 0.0 && smp.wind_scale == 1.0);
  /* (a scenario without a fitted model: the deviates as they are) */
  CHECK(s.wind_err_model == NULL && smp.wind_err_e == 7.5 && smp.wind_err_n == -0.12);
  traj_scenario_destroy(&s);
  free(m);
}

TEST_CASE(sounding_mode_spread_is_sigma_times_fall_time)
{
  mission_t *m = malloc(sizeof *m);
  fp_error_t err;
  CHECK_OK(load_sonde("paper", m, &err));
  m->wind_model = MISSION_WIND_SOUNDING;
  m->wind.t_utc_s = 1579705800.0;
  m->wind.lat_deg = 13.4, m->wind.lon_deg = -57.9;
  CHECK_OK(mission_validate(m, &err));
  traj_scenario_t s;
  CHECK_OK(traj_scenario_create(&s, m, &err));
  /* the built-in model's column, as the scenario filled it */
  double age = 502.0, dist = fp_descent_distance_m(13.5, -57.5, 13.4, -57.9);
  double k = traj_wind_error_k_eff(&wind_error_default, age, dist, 0.0, 4000.0);
  double h = 2385.0;
  size_t j = (size_t)((h - s.air.alt0_m) / s.air.step_m);
  CHECK_NEAR(s.air.node[j][3],
             k * wind_error_sigma_mps(&wind_error_default, age, dist,
                                      s.air.alt0_m + (double)j * s.air.step_m),
             1e-12, "table = k_eff sigma(h)");
  CHECK(s.wind_err_k == k && s.wind_err_model == &wind_error_default);
  /* inside the mixed layer (traj_air_set_mixed_layer()): sigma times the
   * layer's factor, the wind the sounding's with its shear about its mean
   * over the layer damped (the mean from a table of the raw sounding) */
  const wind_error_model_t *wd = &wind_error_default;
  CHECK(wd->ml_depth_m > 300.0 && wd->ml_sigma_factor > 0.0);
  traj_air_t raw;
  CHECK_OK(traj_air_create(&raw, &m->wind, s.air.alt0_m, s.air.alt0_m + (double)(s.air.n - 1) *
                                                              s.air.step_m, s.air.step_m, &err));
  double lme = 0.0, lmn = 0.0;
  int nl = (int)ceil(wd->ml_depth_m / WIND_ERROR_ML_MEAN_STEP_M);
  for (int i = 0; i < nl; i++) {
    double a[TRAJ_AIR_COLS];
    traj_air_at(&raw, (i + 0.5) * wd->ml_depth_m / nl, a);
    lme += a[1] / nl, lmn += a[2] / nl;
  }
  size_t jl = (size_t)((300.0 - s.air.alt0_m) / s.air.step_m);
  double hl = s.air.alt0_m + (double)jl * s.air.step_m;
  CHECK_NEAR(s.air.node[jl][3], k * wd->ml_sigma_factor * wind_error_sigma_mps(wd, age, dist, hl),
             1e-12, "layer: k_eff q sigma(h)");
  double fe = wd->ml_shear_factor;
  CHECK_NEAR(s.air.node[jl][1], lme + fe * (raw.node[jl][1] - lme), 1e-9, "layer: damped east");
  CHECK_NEAR(s.air.node[jl][2], lmn + fe * (raw.node[jl][2] - lmn), 1e-9, "layer: damped north");
  CHECK(s.air.node[j][1] == raw.node[j][1]); /* above it: the sounding's */
  traj_air_destroy(&raw);
  /* a start lower down (re-prediction from a track): fewer independent
   * layers left, a larger k_eff, the deviates scaled by the ratio */
  unc_model_t u;
  unc_init(&u, m);
  CHECK(u.wind_err_gain == 1.0);
  unc_set_wind_layer(&u, &s, 1500.0);
  double k15 = traj_wind_error_k_eff(&wind_error_default, age, dist, 0.0, 1500.0);
  CHECK_NEAR(u.wind_err_gain, k15 / k, 1e-12, "k_eff(1.5 km) / k_eff(4 km)");
  CHECK(u.wind_err_gain > 1.1);
  double dv[MF_COUNT] = { 0 }, yy[6];
  dv[MF_WIND_DIR] = 1.25;
  traj_sample_t one;
  unc_apply(&u, &s, dv, yy, &one);
  CHECK_NEAR(one.wind_err_e, wind_error_deviate(&wind_error_default, 1.25) * k15 / k, 1e-12,
             "scaled deviate");
  /* Now a constant sigma, fully correlated (k = 1): the drift per unit
   * deviate is sigma x the fall time, less the canopy's lag tau = v / g
   * (about 1.3 s of some 330 s: 0.4 %). */
  const double sigma = 1.7;
  wind_error_model_t c = constant_model(sigma, 1e9);
  traj_air_set_wind_sigma(&s.air, &c, age, dist, 1.0);
  traj_integrator_t *it = traj_integrator_create(8, &err);
  CHECK(it != NULL);
  traj_sample_t smp[2] = { traj_sample_nominal, traj_sample_nominal };
  smp[1].wind_err_e = 1.0;
  smp[1].wind_err_n = -1.0;
  double y0[12];
  memcpy(y0, s.y0, sizeof s.y0);
  memcpy(y0 + 6, s.y0, sizeof s.y0);
  traj_result_t r[2];
  CHECK_OK(traj_integrate(it, &s, 0, 0.0, 2, y0, smp, r, NULL, &err));
  double shift_e = r[1].land[0] - r[0].land[0], shift_n = r[1].land[1] - r[0].land[1];
  double T = r[0].t_land_s;
  CHECK_NEAR(shift_e, sigma * T, 0.01 * sigma * T, "east: sigma x fall time, 1 %");
  CHECK_NEAR(shift_n, -sigma * T, 0.01 * sigma * T, "north: sigma x fall time, 1 %");
  printf("fall %.1f s: shift per unit deviate %.1f m east, %.1f m north; sigma T = %.1f m\n", T,
         shift_e, shift_n, sigma * T);
  /* The sampler: the landing spread of the pipeline's samples is the
   * deviates' spread times the shift: N(0,1) truncated at 3 (sd 0.98657)
   * through the built-in model's t (fp/wind_error.h): the truncated t's
   * sd by quadrature. */
  pipe_t *p = pipe_create(&s, m, 1000, 1, &err);
  CHECK(p != NULL);
  pipe_request_t rq = pipe_request_from_mission(m);
  const pipe_result_t *res;
  CHECK_OK(pipe_compute(p, &rq, &res, &err));
  pipe_samples_t ps = pipe_get_samples(p, 0);
  size_t n = ps.n - 2; /* without the two OD schemes */
  /* weighted (eq. 16): the tails' mixture draws some points widened */
  double sw = 0, se = 0, sn = 0, me = 0, mn = 0;
  for (size_t i = 0; i < n; i++)
    sw += ps.weight[i], me += ps.weight[i] * ps.land_e[i], mn += ps.weight[i] * ps.land_n[i];
  me /= sw, mn /= sw;
  for (size_t i = 0; i < n; i++) {
    se += ps.weight[i] * (ps.land_e[i] - me) * (ps.land_e[i] - me);
    sn += ps.weight[i] * (ps.land_n[i] - mn) * (ps.land_n[i] - mn);
  }
  se = sqrt(se / sw), sn = sqrt(sn / sw);
  double sd_dev = wind_error_default.nu > 0.0 ? sqrt(truncated_t_moment(wind_error_default.nu, 2))
                                               : 0.98657;
  double expect = sd_dev * shift_e;
  printf("landing spread of %zu samples: %.1f m east, %.1f m north; expected %.1f m\n", n, se,
         sn, expect);
  /* sd of a sample sd from 1000 points: 1/sqrt(2000) = 2.2 %; 3 sigma */
  CHECK_NEAR(se, expect, 0.07 * expect, "east spread");
  CHECK_NEAR(sn, expect, 0.07 * expect, "north spread");
  /* and the shape: the landings' kurtosis is the deviates' (the drift is
   * linear in them), the truncated t's by quadrature */
  double k4 = 0.0;
  for (size_t i = 0; i < n; i++) {
    double de = (ps.land_e[i] - me) / se, dn = (ps.land_n[i] - mn) / sn;
    k4 += ps.weight[i] * 0.5 * (de * de * de * de + dn * dn * dn * dn);
  }
  k4 /= sw;
  double ek4 = wind_error_default.nu > 0.0 ? truncated_t_moment(wind_error_default.nu, 4) /
                                                 (sd_dev * sd_dev * sd_dev * sd_dev)
                                           : 2.8409; /* N(0, 1) truncated at 3 */
  printf("landing kurtosis %.2f, expected %.2f\n", k4, ek4);
  /* 2 x 1000 values of the fourth moment: its sd some 8 % for a t of ~5
   * truncated (moments to 8 finite); 3 sd */
  CHECK_NEAR(k4, ek4, 0.25 * ek4, "kurtosis of the landings");
  pipe_destroy(p);
  traj_integrator_destroy(it);
  traj_scenario_destroy(&s);
  free(m);
}

/* Synthetic pairs drawn from a known model: per pair an AR(1) error in
 * height (correlation exp(-bin / L) between neighbouring bins); truth->nu
 * > 0: each pair's component scaled by sqrt((nu - 2) / chi2_nu), a normal
 * scale mixture whose every height and height mean is a unit-variance t. */
static void synth(const wind_error_model_t *truth, size_t n_pairs, unsigned long seed,
                  wf_data_t *w)
{
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, seed);
  memset(w, 0, sizeof *w);
  w->bin_m = 250.0;
  w->n_flights = 5;
  const size_t nb = 40;
  w->obs = malloc(n_pairs * nb * sizeof *w->obs);
  w->pair = malloc(n_pairs * sizeof *w->pair);
  double rho = exp(-w->bin_m / truth->corr_length_m);
  for (size_t p = 0; p < n_pairs; p++) {
    double age = 120.0 + 3480.0 * gsl_rng_uniform(r), dist = 150e3 * gsl_rng_uniform(r);
    w->pair[p] = (wf_pair_t){ (int)(p % 5), p, p, p * nb, nb, age, dist, true };
    double ze = gsl_ran_ugaussian(r), zn = gsl_ran_ugaussian(r), ke = 1.0, kn = 1.0;
    if (truth->nu > 0.0) {
      ke = sqrt((truth->nu - 2.0) / gsl_ran_chisq(r, truth->nu));
      kn = sqrt((truth->nu - 2.0) / gsl_ran_chisq(r, truth->nu));
    }
    for (size_t k = 0; k < nb; k++) {
      if (k > 0) {
        ze = rho * ze + sqrt(1 - rho * rho) * gsl_ran_ugaussian(r);
        zn = rho * zn + sqrt(1 - rho * rho) * gsl_ran_ugaussian(r);
      }
      double h = ((double)k + 0.5) * w->bin_m, s = wind_error_sigma_mps(truth, age, dist, h);
      w->obs[w->n_obs++] = (wf_obs_t){ age, dist, h, s * ke * ze, s * kn * zn, 0.0, 0.0 };
    }
  }
  w->n_pairs = n_pairs;
  gsl_rng_free(r);
}

TEST_CASE(fit_recovers_known_coefficients)
{
  wind_error_model_t truth = growing_model(0.9, 600.0, 2.4 / 3600.0, 0.012e-3, 3,
                                           (const double[]){ 0, 5000, 10000 },
                                           (const double[]){ 1.0, 1.6, 1.3 });
  wf_data_t w;
  synth(&truth, 1500, 2385, &w);
  wind_error_model_t fit;
  fp_error_t err;
  CHECK_OK(wf_fit(&w, -1, truth.node_h_m, 3, &fit, &err));
  printf("s0 %.3f +- %.3f (0.9), a %.3f +- %.3f (2.4)/h, b %.4f +- %.4f (0.012)/km, "
         "g %.3f %.3f, L %.0f (600)\n", fit.s0_mps, fit.s0_se_mps, fit.a_mps_per_s * 3600,
         fit.a_se_mps_per_s * 3600, fit.b_mps_per_m * 1e3, fit.b_se_mps_per_m * 1e3,
         fit.node_g[1], fit.node_g[2], fit.corr_length_m);
  /* within 3 of their stated (sandwich) standard errors */
  CHECK_NEAR(fit.s0_mps, truth.s0_mps, 3 * fit.s0_se_mps, "s0");
  CHECK_NEAR(fit.a_mps_per_s, truth.a_mps_per_s, 3 * fit.a_se_mps_per_s, "a");
  CHECK_NEAR(fit.b_mps_per_m, truth.b_mps_per_m, 3 * fit.b_se_mps_per_m, "b");
  CHECK(fit.s0_se_mps < 0.2 * truth.s0_mps && fit.b_se_mps_per_m < 0.2 * truth.b_mps_per_m);
  CHECK_NEAR(fit.node_g[1], 1.6, 0.05, "height factor; 1500 pairs x 40 bins");
  CHECK_NEAR(fit.node_g[2], 1.3, 0.05, "height factor");
  /* the AR(1)'s exp(-d / L): from the residuals' autocorrelation, 10 % */
  CHECK_NEAR(fit.corr_length_m, 600.0, 60.0, "correlation length");
  /* honest model: unit spread, also for the height means under the
   * correlation; fully correlated overstates their sigma */
  wf_spread_t sp;
  wf_spread(&w, &fit, -1, NAN, NAN, NAN, NAN, &sp);
  CHECK_NEAR(sp.rms_z, 1.0, 0.03, "rms z");
  CHECK_NEAR(sp.in90, 0.90, 0.01, "|z| < 1.645");
  CHECK_NEAR(sp.rms_pair_corr, 1.0, 0.08, "pair means with the correlation");
  CHECK(sp.rms_pair_full < 0.7);
  /* normal errors: no tail to fit (a t of nu <= 15 has kurtosis >= 3.55,
   * some 6 sd of a 3,000-value sample's kurtosis above the normal's) */
  wf_tail_fit_t tf;
  CHECK(wf_fit_model_nu(&w, &fit, -1, &tf) == 2 * 1500 * WF_N_TAIL_LAYERS);
  printf("normal errors: nu %.1f\n", tf.nu);
  CHECK(tf.nu > 15.0);
  wf_data_free(&w);
}

TEST_CASE(fit_recovers_a_known_nu)
{
  /* errors a unit-variance t of 4.6: the Gaussian fit still gets sigma
   * (its likelihood estimates the variance whatever the law), the tail fit
   * the nu of each layer's height means */
  wind_error_model_t truth = constant_model(1.1, 600.0);
  truth.b_mps_per_m = 0.01e-3;
  truth.nu = 4.6;
  wf_data_t w;
  synth(&truth, 1500, 1789, &w);
  wind_error_model_t fit;
  fp_error_t err;
  CHECK_OK(wf_fit(&w, -1, truth.node_h_m, 1, &fit, &err));
  CHECK_NEAR(fit.s0_mps, truth.s0_mps, 3 * fit.s0_se_mps, "s0 under t errors");
  double *u = malloc(2 * w.n_pairs * sizeof *u);
  size_t n = wf_layer_deviates(&w, &fit, -1, false, INFINITY, u);
  CHECK(n == 2 * w.n_pairs);
  wf_tail_fit_t one, pooled;
  wf_fit_nu(u, n, &one);
  free(u);
  wf_fit_model_nu(&w, &fit, -1, &pooled);
  printf("nu %.2f +- %.2f (whole profile), %.2f pooled over the layers (4.6); rms %.3f, "
         "kurtosis %.2f\n", one.nu, one.nu_se, pooled.nu, one.rms, one.kurtosis);
  /* 3000 independent values: within 3 of the likelihood's se; the pooled
   * layers are nested, no sharper than one layer: the same bound */
  CHECK_NEAR(one.nu, 4.6, 3 * one.nu_se, "nu, whole profile");
  CHECK_NEAR(pooled.nu, 4.6, 3 * one.nu_se, "nu, layers pooled");
  CHECK(one.nu_se < 1.5 && one.ll_t > one.ll_normal);
  /* the free scale agrees with the fixed unit variance: the sigma is right */
  CHECK_NEAR(one.scale_free, 1.0, 0.05, "scale: 3000 values of a t, sd of the sd ~2 %");
  /* without a layer the sampler's spread is exp(-d / L): the fit the same
   * as the one before */
  wf_tail_fit_t before;
  wf_fit_model_nu_exp(&w, &fit, -1, &before);
  CHECK(before.nu == pooled.nu);
  wf_data_free(&w);

  /* With a mixed layer nu is fitted under the sampler's spread model (the
   * layer's damped mean, its sigma factor, wind_error_sampler_corr()):
   * pairs drawn from exactly that law, a t of 4.6 per pair (the scale
   * mixture shared over heights) on a Gaussian of that covariance
   * (Cholesky), plus the layer's mean (f - 1)(s - s_mean) about a sounding
   * sheared per pair.  The fit recovers nu; the deviates about the sounding
   * under exp(-d / L) (the spread model before) are off in the layers
   * reaching into the mixed layer, and the old way's nu with them. */
  enum { NB = 40, NP = 1500 };
  const double bin = 250.0, D = 1000.0, f = 0.2, q = 1.4;
  wind_error_model_t ml = constant_model(1.1, 600.0);
  ml.nu = 4.6;
  ml.ml_depth_m = D, ml.ml_shear_factor = f, ml.ml_sigma_factor = q;
  CHECK_OK(wind_error_validate(&ml, "synthetic", &err));
  static double cov[NB * NB];
  double hb[NB];
  for (int i = 0; i < NB; i++)
    hb[i] = (i + 0.5) * bin;
  for (int i = 0; i < NB; i++)
    for (int j = 0; j < NB; j++)
      cov[i * NB + j] = wind_error_sigma_mps(&ml, 600.0, 3e4, hb[i]) *
                        wind_error_ml_sigma_factor(&ml, hb[i]) *
                        wind_error_sigma_mps(&ml, 600.0, 3e4, hb[j]) *
                        wind_error_ml_sigma_factor(&ml, hb[j]) *
                        wind_error_sampler_corr(&ml, hb[i], hb[j], 0.0);
  gsl_matrix_view cv = gsl_matrix_view_array(cov, NB, NB);
  CHECK(gsl_linalg_cholesky_decomp1(&cv.matrix) == GSL_SUCCESS);
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 4411);
  memset(&w, 0, sizeof w);
  w.bin_m = bin;
  w.n_flights = 5;
  w.obs = malloc(NP * NB * sizeof *w.obs);
  w.pair = malloc(NP * sizeof *w.pair);
  for (size_t p = 0; p < NP; p++) {
    w.pair[p] = (wf_pair_t){ (int)(p % 5), p, p, p * NB, NB, 600.0, 3e4, true };
    double k[2], z[2][NB], e[2][NB], s0[2], g[2], mean[2];
    for (int c = 0; c < 2; c++) {
      k[c] = sqrt((ml.nu - 2.0) / gsl_ran_chisq(r, ml.nu));
      for (int i = 0; i < NB; i++)
        z[c][i] = gsl_ran_ugaussian(r);
      for (int i = 0; i < NB; i++) {
        e[c][i] = 0.0;
        for (int j = 0; j <= i; j++)
          e[c][i] += gsl_matrix_get(&cv.matrix, (size_t)i, (size_t)j) * z[c][j];
        e[c][i] *= k[c];
      }
      /* the sounding: linear in height, 8 m/s per km of shear at most; its
       * mean over the layer as the fit takes it (10 m steps, the profile
       * linear between the bins and held below the lowest) */
      s0[c] = gsl_ran_gaussian(r, 5.0);
      g[c] = gsl_ran_flat(r, -8e-3, 8e-3);
      mean[c] = 0.0;
      int ns = (int)ceil(D / WIND_ERROR_ML_MEAN_STEP_M);
      for (int i = 0; i < ns; i++)
        mean[c] += (s0[c] + g[c] * fmax((i + 0.5) * D / ns, hb[0])) / ns;
    }
    for (int i = 0; i < NB; i++) {
      double se = s0[0] + g[0] * hb[i], sn = s0[1] + g[1] * hb[i];
      w.obs[w.n_obs++] = (wf_obs_t){ 600.0, 3e4, hb[i],
                                     e[0][i] + wind_error_ml_mean(&ml, hb[i], se, mean[0]),
                                     e[1][i] + wind_error_ml_mean(&ml, hb[i], sn, mean[1]),
                                     se, sn };
    }
  }
  w.n_pairs = NP;
  gsl_rng_free(r);
  wf_tail_fit_t with_ml, old_way;
  CHECK(wf_fit_model_nu(&w, &ml, -1, &with_ml) == 2 * NP * WF_N_TAIL_LAYERS);
  wf_fit_model_nu_exp(&w, &ml, -1, &old_way);
  double *ul = malloc(2 * NP * sizeof *ul), *ue = malloc(2 * NP * sizeof *ue);
  size_t nl = wf_layer_deviates_sampler(&w, &ml, -1, true, 1500.0, ul);
  size_t ne = wf_layer_deviates(&w, &ml, -1, true, 1500.0, ue);
  double rl = 0.0, re = 0.0;
  for (size_t i = 0; i < nl; i++)
    rl += ul[i] * ul[i];
  for (size_t i = 0; i < ne; i++)
    re += ue[i] * ue[i];
  rl = sqrt(rl / (double)nl), re = sqrt(re / (double)ne);
  wf_tail_fit_t whole;
  size_t nw = wf_layer_deviates_sampler(&w, &ml, -1, true, INFINITY, ul);
  wf_fit_nu(ul, nw, &whole);
  free(ul);
  free(ue);
  printf("mixed layer (D %.0f m, f %.1f, q %.1f): nu %.2f pooled (4.6; whole profile %.2f +- "
         "%.2f), rms of the 0-1.5 km deviates %.3f (exp about the sounding: %.3f, its nu "
         "%.2f)\n", D, f, q, with_ml.nu, whole.nu, whole.nu_se, rl, re, old_way.nu);
  CHECK(nl == 2 * NP && ne == 2 * NP);
  /* 3000 values: the unit variance within 3 sd of an rms of a t of 4.6
   * (its kurtosis ~7: sd of the rms some 2.2 %) */
  CHECK_NEAR(rl, 1.0, 0.07, "the sampler's deviates: unit variance");
  CHECK(re > 1.08); /* q and the layer's shear unmodelled: 1.15 at this seed, 3 sd above 1 */
  CHECK_NEAR(with_ml.nu, 4.6, 3 * whole.nu_se, "nu under the sampler's spread");
  CHECK(fabs(old_way.nu - 4.6) > fabs(with_ml.nu - 4.6));
  wf_data_free(&w);
}

/* The mixed layer's sigma factor (wf_fit_ml_sigma_factor()) against a known
 * answer: synthetic pairs whose sounding is sheared in the lowest 1.5 km
 * (a random slope per pair and component) and whose truth keeps f = 0.2 of
 * the sounding's shear about its mean over the layer of D = 600 m, plus an
 * error of q = 0.6 times the model's sigma (AR(1) in height); above D the
 * error is sigma alone.  The residual about the layer's prior mean over
 * sigma has rms q (the factor), the raw error's is larger by the shear
 * left, and with the factor the residual's z has rms 1 and 90 % inside
 * +-1.645; a pair's bins above D do not enter. */
TEST_CASE(fit_recovers_a_known_mixed_layer_sigma_factor)
{
  const double D = 600.0, f = 0.2, q = 0.6, bin = 50.0;
  wind_error_model_t truth = constant_model(1.2, 400.0);
  truth.ml_depth_m = D;
  truth.ml_shear_factor = f;
  truth.ml_sigma_factor = q;
  fp_error_t err;
  CHECK_OK(wind_error_validate(&truth, "synthetic", &err));
  CHECK(wind_error_ml_sigma_factor(&truth, 100.0) == q);
  CHECK(wind_error_ml_sigma_factor(&truth, D) == 1.0);
  wind_error_model_t nofit = truth;
  nofit.ml_sigma_factor = 0.0; /* not fitted: 1 */
  CHECK(wind_error_ml_sigma_factor(&nofit, 100.0) == 1.0);
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 6271);
  enum { NP = 600, NB = 30 };
  wf_data_t w;
  memset(&w, 0, sizeof w);
  w.bin_m = bin;
  w.n_flights = 5;
  w.obs = malloc(NP * NB * sizeof *w.obs);
  w.pair = malloc(NP * sizeof *w.pair);
  double rho = exp(-bin / truth.corr_length_m);
  for (size_t p = 0; p < NP; p++) {
    double age = 600.0, dist = 30e3;
    /* every other pair not the youngest: the fit takes the youngest only */
    w.pair[p] = (wf_pair_t){ (int)(p % 5), p, p, p * NB, NB, age, dist, p % 2 == 0 };
    double ge = gsl_ran_gaussian(r, 6.0) / D, gn = gsl_ran_gaussian(r, 6.0) / D;
    double e0 = gsl_ran_gaussian(r, 5.0), n0 = gsl_ran_gaussian(r, 5.0);
    double ze = gsl_ran_ugaussian(r), zn = gsl_ran_ugaussian(r);
    for (size_t k = 0; k < NB; k++) {
      if (k > 0) {
        ze = rho * ze + sqrt(1 - rho * rho) * gsl_ran_ugaussian(r);
        zn = rho * zn + sqrt(1 - rho * rho) * gsl_ran_ugaussian(r);
      }
      double h = ((double)k + 0.5) * bin, sg = wind_error_sigma_mps(&truth, age, dist, h);
      /* the sounding linear in h: its layer mean is its value at D / 2 */
      double se = e0 + ge * (h - 0.5 * D), sn = n0 + gn * (h - 0.5 * D);
      double de = sg * ze, dn = sg * zn;
      if (h < D) {
        de = (f - 1.0) * ge * (h - 0.5 * D) + q * sg * ze;
        dn = (f - 1.0) * gn * (h - 0.5 * D) + q * sg * zn;
      }
      /* not the youngest: another law, which must not enter */
      if (!w.pair[p].latest)
        de *= 5.0, dn *= 5.0;
      w.obs[w.n_obs++] = (wf_obs_t){ age, dist, h, de, dn, se, sn };
    }
  }
  w.n_pairs = NP;
  gsl_rng_free(r);
  double qf = wf_fit_ml_sigma_factor(&w, &truth, -1, true);
  wf_ml_spread_t raw, with;
  wf_ml_spread(&w, &nofit, -1, true, -INFINITY, INFINITY, &raw);
  wf_ml_spread(&w, &truth, -1, true, -INFINITY, INFINITY, &with);
  printf("mixed layer sigma factor %.4f (%.2f); raw rms %.3f, with it rms %.3f, |z| < 1.645 "
         "%.3f, %zu bins\n", qf, q, raw.rms_raw, with.rms, with.in90, with.n_bins);
  /* 300 pairs x 12 bins x 2 components, correlated in height over ~4 bins
   * (AR(1) of 0.88): ~900 independent values, sd of the rms ~q / sqrt(1800)
   * = 0.014 (the seed's: 0.626): within 0.05, 3.5 sd */
  CHECK(with.n_bins == (NP / 2) * 12);
  CHECK_NEAR(qf, q, 0.05, "the factor: the residual's rms over sigma");
  CHECK(raw.rms_raw > 2.0 * q);
  CHECK_NEAR(raw.rms, qf, 1e-12, "the fit is the unscaled residual's rms");
  CHECK_NEAR(with.rms, 1.0, 0.1, "scaled: unit spread");
  CHECK_NEAR(with.in90, 0.90, 0.03, "scaled: 90 % inside 1.645");
  /* held to the layer: a band above D has no bins */
  wf_ml_spread_t above;
  wf_ml_spread(&w, &truth, -1, true, D, INFINITY, &above);
  CHECK(above.n_bins == 0);
  /* no layer: no bins, the factor 1 */
  wind_error_model_t none = truth;
  none.ml_depth_m = 0.0;
  CHECK(wf_fit_ml_sigma_factor(&w, &none, -1, true) == 1.0);
  wf_data_free(&w);
}

/* The six real descents of tests/data/dropsondes (one flight); false (a
 * failure counted) when one does not load. */
enum { N_TEST_DESCENTS = 6 };
static bool load_test_descents(fp_descent_t d[N_TEST_DESCENTS])
{
  static const char *names[] = { "HALO_20200202_133858", "HALO_20200202_134343",
                                 "HALO_20200202_135908", "HALO_20200202_140706",
                                 "HALO_20200202_141205", "HALO_20200202_142141" };
  for (int i = 0; i < N_TEST_DESCENTS; i++) {
    if (test_descent_load(names[i], &d[i]) != FP_OK) {
      while (i-- > 0)
        fp_descent_free(&d[i]);
      return false;
    }
  }
  return true;
}

TEST_CASE(pairs_of_real_descents)
{
  enum { N = N_TEST_DESCENTS };
  fp_descent_t d[N];
  fp_error_t err;
  if (!load_test_descents(d))
    return;
  wf_data_t w;
  CHECK_OK(wf_pairs(d, N, 250.0, false, &w, &err));
  /* the pairs by the release times: every later one 2-60 min after */
  size_t expect = 0;
  for (int i = 0; i < N; i++)
    for (int j = 0; j < N; j++) {
      double age = d[i].fix[0].t_utc_s - d[j].fix[0].t_utc_s;
      expect += age >= 120.0 && age <= 3600.0;
    }
  CHECK(w.n_pairs == expect && expect >= 10);
  CHECK(w.n_flights == 1 && strcmp(w.flight_name[0], "HALO_20200202") == 0);
  /* each obs is the difference of the two binned soundings' winds */
  for (size_t p = 0; p < w.n_pairs; p++) {
    const wf_pair_t *pp = &w.pair[p];
    wind_profile_t a, b;
    CHECK_OK(fp_descent_sounding(&d[pp->later], 250.0, &a, NULL, &err));
    CHECK_OK(fp_descent_sounding(&d[pp->earlier], 250.0, &b, NULL, &err));
    CHECK(pp->age_s == d[pp->later].fix[0].t_utc_s - d[pp->earlier].fix[0].t_utc_s);
    CHECK(pp->n > 20);
    for (size_t i = pp->first; i < pp->first + pp->n; i += 7) {
      double ea, na, eb, nb;
      wind_at(&a, w.obs[i].h_m, &ea, &na);
      wind_at(&b, w.obs[i].h_m, &eb, &nb);
      CHECK_NEAR(w.obs[i].de_mps, ea - eb, 1e-9, "east difference at a common bin");
      CHECK_NEAR(w.obs[i].dn_mps, na - nb, 1e-9, "north difference");
    }
  }
  wf_data_free(&w);
  for (int i = 0; i < N; i++)
    fp_descent_free(&d[i]);
}

TEST_CASE(lag_correlation_of_an_ar1_error)
{
  /* the synthetic pairs' AR(1) in height: r at k bins is exp(-k bin / L);
   * 1500 pairs x ~39 products per lag, each pair's products correlated
   * along its profile: 0.03 is some 4 of their sd */
  wind_error_model_t truth = constant_model(1.3, 600.0);
  wf_data_t w;
  synth(&truth, 1500, 4711, &w);
  double r[WF_MAX_LAG + 1][3], cnt[WF_MAX_LAG + 1] = { 0 };
  wf_lag_corr(&w, &truth, -1, true, -INFINITY, INFINITY, 3, r, cnt);
  for (int k = 1; k <= 3; k++) {
    double want = exp(-k * w.bin_m / 600.0);
    printf("lag %d: east %.3f north %.3f both %.3f (%.3f), %.0f products\n", k, r[k][0],
           r[k][1], r[k][2], want, cnt[k]);
    for (int c = 0; c < 3; c++)
      CHECK_NEAR(r[k][c], want, 0.03, "AR(1) correlation at k bins");
    CHECK(cnt[k] == (double)(1500 * (40 - k)));
  }
  /* the selections: the hindcast's pairs only, one flight, a band of midpoints */
  for (size_t p = 0; p < w.n_pairs; p += 2)
    w.pair[p].latest = false;
  double c2[WF_MAX_LAG + 1] = { 0 }, c3[WF_MAX_LAG + 1] = { 0 }, c4[WF_MAX_LAG + 1] = { 0 };
  wf_lag_corr(&w, &truth, -1, true, -INFINITY, INFINITY, 1, r, c2);
  CHECK(c2[1] == (double)(750 * 39));
  wf_lag_corr(&w, &truth, 2, false, -INFINITY, INFINITY, 1, r, c3);
  CHECK(c3[1] == (double)(300 * 39));
  /* bins at 125, 375, ... m: lag-1 midpoints 250 j (j = 1..39); [0, 5000 m) the first 19 */
  wf_lag_corr(&w, &truth, -1, false, 0.0, 5000.0, 1, r, c4);
  CHECK(c4[1] == (double)(1500 * 19));
  wf_data_free(&w);
}

/* A sounding of east, north = e0 + ge h, n0 + gn h, a level every 50 m
 * from 0 to 3000 m (wind_at() is exact for it). */
static void linear_profile(double e0, double ge, double n0, double gn, wind_profile_t *p)
{
  memset(p, 0, sizeof *p);
  wind_clear_time_place(p);
  for (size_t k = 0; k <= 60; k++) {
    double h = 50.0 * (double)k, e = e0 + ge * h, n = n0 + gn * h;
    double dir = atan2(-e, -n) * 180.0 / M_PI;
    p->level[k] = (wind_level_t){ h, hypot(e, n), dir < 0.0 ? dir + 360.0 : dir, NAN, NAN };
  }
  p->n = 61;
}

TEST_CASE(wind_part_against_closed_forms)
{
  /* a body falling at 10 m/s from 3000 m, a fix every second; from the
   * fix at 1500 m (i = 150) 150 s of fall */
  fp_descent_t d;
  memset(&d, 0, sizeof d);
  snprintf(d.name, sizeof d.name, "synthetic");
  d.n = 301;
  d.fix = calloc(d.n, sizeof *d.fix);
  for (size_t k = 0; k < d.n; k++)
    d.fix[k] = (fp_descent_fix_t){ .t_utc_s = 1.58e9 + (double)k,
                                   .height_m = 3000.0 - 10.0 * (double)k };
  wind_profile_t *snd = malloc(sizeof *snd), *truth = malloc(sizeof *truth);
  fp_error_t err;
  linear_profile(2.385, 0.004, -1.1, 0.0013, snd);
  CHECK_OK(wind_validate(snd, "test", &err));
  /* the truth the sounding plus a constant error: beta = 1 removes it all */
  linear_profile(2.385 + 1.3, 0.004, -1.1 - 0.7, 0.0013, truth);
  wf_wind_part_t p[2];
  CHECK_OK(wf_wind_part(&d, 150, truth, snd, 150.0, &p[0], &err));
  CHECK(p[0].h0_m == 1500.0 && p[0].fall_s == 150.0);
  CHECK_NEAR(p[0].err_snd[0], 1.3 * 150.0, 1e-9, "constant error x fall time, east");
  CHECK_NEAR(p[0].err_snd[1], -0.7 * 150.0, 1e-9, "north");
  CHECK_NEAR(p[0].err_above[0], 1.3 * 150.0, 1e-9, "the layer above carries the same");
  double work[2];
  CHECK_NEAR(wf_wind_part_median(p, 1, 0.0, false, work), hypot(195.0, 105.0), 1e-9,
             "beta 0: the sounding's error");
  CHECK_NEAR(wf_wind_part_median(p, 1, 1.0, false, work), 0.0, 1e-9, "beta 1: none left");
  /* the sounding's shear integrated: int g (h - (h0 + 75)) dt over a
   * linear fall from h0 = -g (h0 / 2 + 75) T, the midpoint rule exact */
  CHECK_NEAR(p[0].shear_snd[0], -0.004 * (750.0 + 75.0) * 150.0, 1e-6, "the sounding's shear, east");
  CHECK_NEAR(p[0].shear_snd[1], -0.0013 * (750.0 + 75.0) * 150.0, 1e-6, "north");
  /* beta 1 and shear scale 1 are one prediction, by two sums */
  CHECK_NEAR(wf_wind_part_median(p, 1, 1.0, true, work), 0.0, 1e-9, "scale 1 = beta 1");
  /* a truth with a quarter of the sounding's shear: scale 0.25 removes it */
  linear_profile(-3.0, 0.001, 4.0, 0.0013 / 4.0, truth);
  CHECK_OK(wf_wind_part(&d, 150, truth, snd, 150.0, &p[1], &err));
  CHECK_NEAR(wf_wind_part_median(&p[1], 1, 0.25, true, work), 0.0, 1e-6, "scale 0.25");
  CHECK(wf_wind_part_median(&p[1], 1, 1.0, true, work) > 50.0);
  /* two values: the median their mean */
  double a = wf_wind_part_median(p, 1, 0.0, false, work),
         b = wf_wind_part_median(&p[1], 1, 0.0, false, work);
  CHECK_NEAR(wf_wind_part_median(p, 2, 0.0, false, work), 0.5 * (a + b), 1e-9, "median of two");
  /* no fall left, a bad layer: refused, the output untouched */
  wf_wind_part_t keep = p[0];
  CHECK(wf_wind_part(&d, d.n - 1, truth, snd, 150.0, &p[0], &err) == FP_ERR_RANGE);
  CHECK(wf_wind_part(&d, 150, truth, snd, 0.0, &p[0], &err) == FP_ERR_RANGE);
  CHECK(memcmp(&keep, &p[0], sizeof keep) == 0);
  CHECK(isnan(wf_wind_part_median(p, 0, 0.0, false, work)));
  free(snd);
  free(truth);
  fp_descent_free(&d);
}

TEST_CASE(pairs_with_the_hindcasts_sounding)
{
  /* latest_only: each descent with exactly fp_descent_predecessor()'s pick */
  enum { N = N_TEST_DESCENTS };
  fp_descent_t d[N];
  fp_error_t err;
  if (!load_test_descents(d))
    return;
  wf_data_t all, hc;
  CHECK_OK(wf_pairs(d, N, 50.0, false, &all, &err));
  CHECK_OK(wf_pairs(d, N, 50.0, true, &hc, &err));
  size_t with = 0, latest = 0;
  for (int i = 0; i < N; i++)
    with += fp_descent_predecessor(&d[i], d, N, 120.0, 3600.0) >= 0;
  for (size_t p = 0; p < all.n_pairs; p++)
    latest += all.pair[p].latest;
  CHECK(hc.n_pairs == with && latest == with && with == 5);
  for (size_t p = 0; p < hc.n_pairs; p++) {
    CHECK(hc.pair[p].latest);
    CHECK((long)hc.pair[p].earlier ==
          fp_descent_predecessor(&d[hc.pair[p].later], d, N, 120.0, 3600.0));
  }
  wf_data_free(&all);
  wf_data_free(&hc);
  for (int i = 0; i < N; i++)
    fp_descent_free(&d[i]);
}

/*
 * The descent-rate factor's trend fit (wf_rate_fit()) against synthetic
 * descents whose trend is known: a troposphere of 6.5 K/km (p from the
 * barometric law), the fall speed v = 10 (rho / rho0)^-(1 + b) / 2 m/s, so
 * that ln k = -2 ln v - ln rho = b ln rho + const exactly; each second one
 * fix, drifting 5 m/s east.  Two flights, three descents each, b = 0.05
 * and 0.15: the mean slope 0.1, the sd between descents sqrt(6 / 5) 0.05,
 * and left out one flight at a time every descent lies 0.1 from the other
 * flight's mean.
 */
static void synth_descent(fp_descent_t *d, const char *name, double b)
{
  memset(d, 0, sizeof *d);
  snprintf(d->name, sizeof d->name, "%s", name);
  snprintf(d->platform, sizeof d->platform, "%.3s", name);
  d->fix = calloc(4000, sizeof *d->fix);
  CHECK(d->fix != NULL);
  const double T0 = 300.0, L = 0.0065, p0 = 101325.0, ex = ATMO_G0 / (ATMO_R_AIR * L);
  double h = 10000.0, t = 1.58e9, rho0 = p0 / T0;
  size_t n = 0;
  while (h > 5.0 && n < 4000) {
    fp_descent_fix_t *f = &d->fix[n++];
    double T = T0 - L * h, p = p0 * pow(T / T0, ex);
    *f = (fp_descent_fix_t){ .t_utc_s = t, .lat_deg = 13.0,
                             .lon_deg = -58.0 + 5.0 * (t - 1.58e9) / (111e3 * cos(13.0 * GEO_DEG)),
                             .height_m = h, .pressure_pa = p, .temperature_k = T,
                             .rh_pct = NAN, .wind_speed_mps = NAN, .wind_from_deg = NAN };
    /* one second at the speed of the middle of the step (second order) */
    double hm = h - 0.5 * 10.0 * pow(p / T / rho0, -0.5 * (1.0 + b));
    double Tm = T0 - L * hm, pm = p0 * pow(Tm / T0, ex);
    h -= 10.0 * pow(pm / Tm / rho0, -0.5 * (1.0 + b));
    t += 1.0;
  }
  d->n = n;
}

TEST_CASE(rate_fit_recovers_a_known_trend)
{
  static const char *names[] = { "AAA_20200101_100000", "AAA_20200101_101000",
                                 "AAA_20200101_102000", "BBB_20200101_100000",
                                 "BBB_20200101_101000", "BBB_20200101_102000" };
  fp_descent_t d[6];
  for (int i = 0; i < 6; i++)
    synth_descent(&d[i], names[i], i < 3 ? 0.05 : 0.15);
  static wf_rate_fit_t r;
  wf_rate_fit(d, 6, &r);
  printf("%zu descents, mean %.5f, sd %.5f, held out %.5f\n", r.n_descents, r.slope_mean,
         r.slope_sd, r.heldout_rms);
  CHECK(r.n_descents == 6 && r.n_flights == 2);
  CHECK_NEAR(r.slope_mean, 0.10, 2e-3, "the two flights' mean");
  CHECK_NEAR(r.slope_sd, 0.05 * sqrt(6.0 / 5.0), 2e-3, "between descents");
  CHECK_NEAR(r.heldout_rms, 0.10, 2e-3, "each 0.1 from the other flight's mean");
  CHECK_NEAR(r.flight_mean[0], 0.05, 2e-3, "flight AAA");
  CHECK_NEAR(r.flight_heldout_mean[0], 0.15, 2e-3, "AAA left out: BBB's");
  /* the mean profile follows the mean slope: d ln k = b d ln rho */
  for (int q = 1; q < 9; q++)
    CHECK_NEAR(r.bin_dy[q], r.slope_mean * r.bin_dx[q], 2e-3, "linear in ln rho");
  for (int i = 0; i < 6; i++)
    free(d[i].fix);
}
