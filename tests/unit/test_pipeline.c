/*
 * Flight pipelines (Zou 2024 section 2) against independent expectations:
 * orthogonality of L12, range analysis on a known additive function, eq. (16)
 * on maps with known expectations, Halton's error against Monte Carlo's RMSE
 * (Fig. 6), the pipeline trends and the max-deviation scheme of Table 3.
 */
#include "harness.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>
#include <stdlib.h>
#include <string.h>

#include "traj/circle.h"
#include "traj/pipeline.h"
#include "traj/sampler.h"
#include "traj/uncertainty.h"

TEST_CASE(l12_is_orthogonal)
{
  int a[OD_RUNS][OD_COLS];
  od_l12(a);
  for (int c = 0; c < OD_COLS; c++) {
    int ones = 0;
    for (int r = 0; r < OD_RUNS; r++)
      ones += a[r][c] == 1;
    CHECK(ones == 6);
    for (int d = c + 1; d < OD_COLS; d++) {
      int n[2][2] = { { 0, 0 }, { 0, 0 } };
      for (int r = 0; r < OD_RUNS; r++)
        n[a[r][c] - 1][a[r][d] - 1]++;
      CHECK(n[0][0] == 3 && n[0][1] == 3 && n[1][0] == 3 && n[1][1] == 3);
    }
  }
}

TEST_CASE(range_analysis_finds_known_maximum)
{
  /* y = 7.3 + sum_c coef[c] * (+1 at level 2, -1 at level 1): additive, so
   * orthogonality makes mean(level 2) - mean(level 1) exactly 2 coef[c]. */
  static const double coef[OD_COLS] = { 2.385, -1.17, 0.0031, -4.2, 0.77, 3.3,
                                        -0.5, 1.9, -2.6, 0.05, -0.9 };
  int a[OD_RUNS][OD_COLS], best[OD_COLS];
  od_l12(a);
  double y[OD_RUNS], mean[OD_COLS][2], range[OD_COLS];
  for (int r = 0; r < OD_RUNS; r++) {
    y[r] = 7.3;
    for (int c = 0; c < OD_COLS; c++)
      y[r] += coef[c] * (a[r][c] == 2 ? 1.0 : -1.0);
  }
  od_range_analysis((const int(*)[OD_COLS])a, y, mean, range, best);
  for (int c = 0; c < OD_COLS; c++) {
    CHECK(best[c] == (coef[c] > 0 ? 2 : 1));
    CHECK_NEAR(range[c], 2.0 * fabs(coef[c]), 1e-12, "orthogonal array, additive function");
  }
}

static mission_t mis;

static void load(void)
{
  fp_error_t err;
  if (mission_load_builtin(&mis, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
}

/* Eq. (16) with the paper's weighting over n points of a sampler. */
static void koopman(const unc_model_t *u, mission_sampler_t kind, unsigned long seed, size_t n,
                    double (*g)(const double dev[MF_COUNT]), double *out)
{
  samp_t *s = samp_create(kind, (unsigned)u->dim, seed, NULL);
  samp_next_replicate(s);
  double x[MF_COUNT], sw = 0.0, sg = 0.0;
  for (size_t i = 0; i < n; i++) {
    samp_points(s, 1, x);
    double dev[MF_COUNT];
    unc_from_unit(u, x, dev);
    double w = exp(unc_log_density(u, dev));
    sw += w;
    sg += w * g(dev);
  }
  samp_destroy(s);
  *out = sg / sw;
}

static double g_linear(const double d[MF_COUNT])
{
  return 3.7 + 2.385 * d[MF_ALTITUDE] - 11.0 * d[MF_SPEED] + 40.0 * d[MF_MASS];
}

static double g_square_speed(const double d[MF_COUNT])
{
  return d[MF_SPEED] * d[MF_SPEED];
}

/* Point k of the first n of a sampler falls in bin floor(x b^m) of b^m bins. */
static void check_stratified(mission_sampler_t kind, unsigned long seed, unsigned dim,
                             unsigned coord, int bins)
{
  samp_t *s = samp_create(kind, dim, seed, NULL);
  samp_next_replicate(s);
  int count[256] = { 0 };
  double x[16];
  for (int i = 0; i < bins; i++) {
    samp_points(s, 1, x);
    CHECK(x[coord] >= 0.0 && x[coord] < 1.0);
    count[(int)(x[coord] * bins + 1e-9)]++; /* j/b^m itself may round below */
  }
  for (int b = 0; b < bins; b++)
    CHECK(count[b] == 1);
  samp_destroy(s);
}

TEST_CASE(scrambled_halton_is_stratified)
{
  /* The first b^m points of a (scrambled) radical inverse in base b put one
   * point in each of the b^m equal intervals: digit permutations keep it. */
  check_stratified(MISSION_SAMPLER_HALTON, 0, 11, 0, 64);  /* base 2 */
  check_stratified(MISSION_SAMPLER_HALTON, 0, 11, 1, 81);  /* base 3 */
  for (unsigned long seed = 1; seed <= 5; seed++) {
    check_stratified(MISSION_SAMPLER_RQMC, seed, 11, 0, 64);
    check_stratified(MISSION_SAMPLER_RQMC, seed, 11, 1, 81);
    check_stratified(MISSION_SAMPLER_RQMC, seed, 11, 2, 125); /* base 5 */
  }
  /* Replicates differ, and a coordinate's mean over replicates is 1/2. */
  samp_t *s = samp_create(MISSION_SAMPLER_RQMC, 11, 9, NULL);
  double sum = 0.0, first = -1.0, x[11];
  int differ = 0;
  for (int r = 0; r < 400; r++) {
    samp_next_replicate(s);
    samp_points(s, 1, x);
    sum += x[4];
    if (r == 0)
      first = x[4];
    else if (x[4] != first)
      differ++;
  }
  samp_destroy(s);
  CHECK(differ > 390);
  /* uniform on [0,1): sd of the mean of 400 is 0.0144; 4 sd */
  CHECK_NEAR(sum / 400.0, 0.5, 0.058, "unbiased scrambling");
  fp_error_t err;
  CHECK(samp_create(MISSION_SAMPLER_RQMC, 65, 1, &err) == NULL);
  CHECK(samp_create(MISSION_SAMPLER_HALTON, 0, 1, &err) == NULL);
}

TEST_CASE(koopman_expectation_of_known_maps)
{
  load();
  unc_model_t u;
  unc_init(&u, &mis);
  CHECK(u.dim == 11);
  /* The density integrates to 1 over the box: check one factor's marginal. */
  double sigma = mis.three_sigma[MF_SPEED] / 3.0;
  double z = gsl_cdf_ugaussian_P(3.0) - gsl_cdf_ugaussian_P(-3.0);
  double dev[MF_COUNT] = { 0 };
  double lp0 = unc_log_density(&u, dev);
  dev[MF_SPEED] = 1.3 * sigma;
  CHECK_NEAR(unc_log_density(&u, dev) - lp0, -0.5 * 1.69, 1e-12, "Gaussian exponent");
  dev[MF_SPEED] = 3.01 * sigma;
  CHECK(isinf(unc_log_density(&u, dev)));
  /* Linear map of truncated normals: E = 3.7 exactly (symmetric truncation).
   * With all 11 factors the box-uniform points weighted by f_0 keep only
   * ~0.3 % of their effective size (docs/model.md), so the convergence
   * check uses three uncertain factors. */
  mission_t m3 = mis;
  for (int f = 0; f < MF_COUNT; f++)
    if (f != MF_ALTITUDE && f != MF_SPEED && f != MF_MASS)
      m3.three_sigma[f] = 0.0;
  unc_model_t u3;
  unc_init(&u3, &m3);
  CHECK(u3.dim == 3);
  double spread = 2.385 * 166.7 + 11.0 * 6.67 + 40.0 * 2.17;
  double e250, e4000;
  koopman(&u3, MISSION_SAMPLER_HALTON, 0, 250, g_linear, &e250);
  koopman(&u3, MISSION_SAMPLER_HALTON, 0, 4000, g_linear, &e4000);
  printf("linear map: N = 250 error %.3g, N = 4000 error %.3g (spread %.0f)\n", e250 - 3.7,
         e4000 - 3.7, spread);
  CHECK_NEAR(e4000, 3.7, 0.005 * spread, "0.5 % of the map's spread, Halton N = 4000");
  CHECK(fabs(e4000 - 3.7) < fabs(e250 - 3.7));
  /* Second moment: the truncated normal's variance
   * sigma^2 (1 - 6 phi(3) / (Phi(3) - Phi(-3))). */
  double var = sigma * sigma * (1.0 - 6.0 * gsl_ran_ugaussian_pdf(3.0) / z);
  double e;
  koopman(&u3, MISSION_SAMPLER_HALTON, 0, 4000, g_square_speed, &e);
  CHECK_NEAR(e / var, 1.0, 0.01, "Halton N = 4000 in 3 dimensions");
}

static traj_scenario_t sc;

/* The built-in mission loaded (mis) and its scenario made (sc). */
static void load_scenario(void)
{
  load();
  fp_error_t err;
  CHECK_OK(traj_scenario_create(&sc, &mis, &err));
}

static const pipe_result_t *run(pipe_t **pp, pipe_request_t rq)
{
  fp_error_t err;
  if (!*pp)
    *pp = pipe_create(&sc, &mis, rq.samples, 2, &err);
  const pipe_result_t *r = NULL;
  if (!*pp || pipe_compute(*pp, &rq, &r, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "pipeline: %s", err.msg);
  return r;
}

TEST_CASE(halton_beats_monte_carlo_rmse)
{
  load_scenario();
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.orthogonal_design = false;
  rq.n_bodies = 1;
  /* The paper's scheme (Fig. 6): box-uniform points weighted by f_0. */
  rq.method = MISSION_ESTIMATOR_PAPER;
  rq.sampler = MISSION_SAMPLER_HALTON;
  /* Reference: a large Halton run (the estimator converges to the same value
   * for every point set). */
  pipe_t *big = NULL, *p = NULL;
  rq.samples = 20000; /* its own error is tens of metres (study convergence) */
  double ref = run(&big, rq)->body[0].exp_land_east_m;
  pipe_destroy(big);
  rq.samples = 500;
  double halton = run(&p, rq)->body[0].exp_land_east_m;
  double se2 = 0.0;
  rq.sampler = MISSION_SAMPLER_MC;
  for (unsigned long seed = 1; seed <= 20; seed++) {
    rq.seed = seed;
    double e = run(&p, rq)->body[0].exp_land_east_m - ref;
    se2 += e * e;
  }
  double rmse = sqrt(se2 / 20.0);
  printf("expected landing east: reference %.2f m; Halton N=500 error %.2f m; MC RMSE "
         "%.2f m (20 seeds)\n", ref, halton - ref, rmse);
  CHECK(fabs(halton - ref) < rmse);
  /* Randomised QMC: its replicates' standard error must be calibrated:
   * over independent randomisations, the RMS of the quoted errors matches
   * the RMS of the actual errors (within the noise of 12 runs: x2). */
  rq.sampler = MISSION_SAMPLER_RQMC;
  rq.replicates = 10;
  double err2 = 0.0, quoted2 = 0.0;
  for (unsigned long seed = 1; seed <= 12; seed++) {
    rq.seed = seed;
    const pipe_result_t *r = run(&p, rq);
    double e = r->body[0].exp_land_east_m - ref, se = r->body[0].exp_land_east_se_m;
    CHECK(se > 0.0);
    err2 += e * e;
    quoted2 += se * se;
  }
  double rms_err = sqrt(err2 / 12.0), rms_se = sqrt(quoted2 / 12.0);
  printf("rqmc: RMSE %.1f m, RMS of quoted standard errors %.1f m (12 seeds)\n", rms_err,
         rms_se);
  CHECK(rms_se > 0.5 * rms_err && rms_se < 2.0 * rms_err);
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}

/* ---- issue 11: the f_0 estimator against known answers ---- */

/* Coefficients of g = exp(sum c_k z_k) and h = (sum a_k z_k)^2, z_k the
 * k-th factor in units of its sigma: smooth, all 11 factors, unequal. */
static const double c11[11] = { 0.137, -0.221, 0.083, 0.305, -0.047, 0.192,
                                -0.264, 0.118, 0.351, -0.173, 0.239 };
static const double a11[11] = { 1.3, -0.7, 0.45, 2.385, -0.2, 0.9, -1.6, 1.1, 1.9, -0.35, 1.45 };

static double z_of(const unc_model_t *u, const double dev[MF_COUNT], int k)
{
  int f = u->factor[k];
  return dev[f] / (u->three_sigma[f] / 3.0);
}

/* E[exp(c z)] for z ~ N(0, 1) truncated to [-3, 3]: completing the square,
 * exp(c^2 / 2) (Phi(3 - c) - Phi(-3 - c)) / (Phi(3) - Phi(-3)). */
static double tn_mgf(double c)
{
  double m = gsl_cdf_ugaussian_P(3.0) - gsl_cdf_ugaussian_P(-3.0);
  return exp(0.5 * c * c) * (gsl_cdf_ugaussian_P(3.0 - c) - gsl_cdf_ugaussian_P(-3.0 - c)) / m;
}

/* E[z^2] for the same: 1 - 6 phi(3) / (Phi(3) - Phi(-3)). */
static double tn_var(void)
{
  double m = gsl_cdf_ugaussian_P(3.0) - gsl_cdf_ugaussian_P(-3.0);
  return 1.0 - 6.0 * gsl_ran_ugaussian_pdf(3.0) / m;
}

/* Eq. (16) of g and h over n points of `kind` (rqmc: `reps` replicates of
 * sizes as the pipeline makes them) through unc_sample(), the pipeline's
 * path from the unit cube to weighted samples; and Kish's (sum w)^2 / sum
 * w^2 of the weights. */
static void estimate11(const unc_model_t *u, mission_estimator_t method, mission_sampler_t kind,
                       unsigned long seed, int reps, size_t n, double *eg, double *eh,
                       double *ess)
{
  samp_t *s = samp_create(kind, (unsigned)u->dim, seed, NULL);
  CHECK(s != NULL);
  double sw = 0.0, sw2 = 0.0, sg = 0.0, sh = 0.0, x[MF_COUNT], dev[MF_COUNT];
  for (int r = 0; r < reps; r++) {
    samp_next_replicate(s);
    size_t m = n * (size_t)(r + 1) / (size_t)reps - n * (size_t)r / (size_t)reps;
    for (size_t i = 0; i < m; i++) {
      samp_points(s, 1, x);
      double w = exp(unc_sample(u, method, x, dev)), lin = 0.0, ex = 0.0;
      for (int k = 0; k < u->dim; k++) {
        double z = z_of(u, dev, k);
        CHECK(fabs(z) <= 3.0 + 1e-9);
        ex += c11[k] * z;
        lin += a11[k] * z;
      }
      sw += w;
      sw2 += w * w;
      sg += w * exp(ex);
      sh += w * lin * lin;
    }
  }
  samp_destroy(s);
  *eg = sg / sw;
  *eh = sh / sw;
  *ess = sw * sw / sw2;
}

TEST_CASE(estimators_integrate_a_known_11_dimensional_function)
{
  load();
  unc_model_t u;
  unc_init(&u, &mis);
  CHECK(u.dim == 11);
  /* Exact answers from products of truncated-normal moments (independent
   * factors): E g = prod E exp(c_k z), E g^2 = prod E exp(2 c_k z),
   * E h = sum a_k^2 E z^2 (odd moments vanish by symmetry),
   * E h^2 = sum_k a_k^4 E z^4 + 3 sum_{k != l} a_k^2 a_l^2 (E z^2)^2. */
  double mgf = 1.0, mgf2 = 1.0, v = tn_var(), eh = 0.0, eh2 = 0.0;
  double m = gsl_cdf_ugaussian_P(3.0) - gsl_cdf_ugaussian_P(-3.0);
  double z4 = 3.0 * v - 2.0 * 27.0 * gsl_ran_ugaussian_pdf(3.0) / m; /* E z^4, by parts */
  for (int k = 0; k < 11; k++) {
    mgf *= tn_mgf(c11[k]);
    mgf2 *= tn_mgf(2.0 * c11[k]);
    eh += a11[k] * a11[k] * v;
    eh2 += pow(a11[k], 4) * z4;
    for (int l = 0; l < 11; l++)
      if (l != k)
        eh2 += 3.0 * a11[k] * a11[k] * a11[l] * a11[l] * v * v;
  }
  double sd_g = sqrt(mgf2 - mgf * mgf), sd_h = sqrt(eh2 - eh * eh);
  const size_t n = 498; /* the sampled set of N = 500 */
  double mc_se_g = sd_g / sqrt((double)n), mc_se_h = sd_h / sqrt((double)n);
  double g, h, ess;
  /* The default: scrambled Halton replicates through the inverse CDFs,
   * equal weights.  Every point counts; its error must be within three of
   * plain Monte Carlo's standard errors at the same N (each seed; QMC is
   * expected to do better on a smooth integrand). */
  double worst_g = 0.0, worst_h = 0.0;
  for (unsigned long seed = 1; seed <= 5; seed++) {
    estimate11(&u, MISSION_ESTIMATOR_F0, MISSION_SAMPLER_RQMC, seed, 10, n, &g, &h, &ess);
    CHECK_NEAR(ess, (double)n, 1e-9, "equal weights: Kish's size is N");
    CHECK_NEAR(g, mgf, 3.0 * mc_se_g, "f0, rqmc: 3 Monte Carlo standard errors at N = 498");
    CHECK_NEAR(h, eh, 3.0 * mc_se_h, "f0, rqmc: 3 Monte Carlo standard errors at N = 498");
    worst_g = fmax(worst_g, fabs(g - mgf) / mc_se_g);
    worst_h = fmax(worst_h, fabs(h - eh) / mc_se_h);
  }
  printf("E exp(c.z) = %.6f, E (a.z)^2 = %.4f; MC se at N = 498: %.2e, %.3f\n", mgf, eh,
         mc_se_g, mc_se_h);
  printf("f0 rqmc, 5 seeds: worst error %.2f and %.2f MC standard errors\n", worst_g, worst_h);
  estimate11(&u, MISSION_ESTIMATOR_F0, MISSION_SAMPLER_HALTON, 0, 1, n, &g, &h, &ess);
  printf("f0 halton: errors %.2e (%.2f se), %.3f (%.2f se)\n", g - mgf, (g - mgf) / mc_se_g,
         h - eh, (h - eh) / mc_se_h);
  CHECK_NEAR(g, mgf, 3.0 * mc_se_g, "f0, halton: 3 Monte Carlo standard errors");
  CHECK_NEAR(h, eh, 3.0 * mc_se_h, "f0, halton: 3 Monte Carlo standard errors");
  /* A large f0 run converges: 50000 points, 3 MC standard errors there. */
  estimate11(&u, MISSION_ESTIMATOR_F0, MISSION_SAMPLER_RQMC, 7, 10, 50000, &g, &h, &ess);
  CHECK_NEAR(g, mgf, 3.0 * sd_g / sqrt(50000.0), "f0, N = 50000");
  CHECK_NEAR(h, eh, 3.0 * sd_h / sqrt(50000.0), "f0, N = 50000");
  /* The paper's box, weighted by f_0: Kish's size about 7 of 498 (issue
   * 11), and its error judged by that size: within 3 sd / sqrt(ESS). */
  estimate11(&u, MISSION_ESTIMATOR_PAPER, MISSION_SAMPLER_HALTON, 0, 1, n, &g, &h, &ess);
  printf("paper (halton box): effective samples %.2f of %zu; errors %.2e (%.2f MC se), "
         "%.3f (%.2f MC se)\n", ess, n, g - mgf, (g - mgf) / mc_se_g, h - eh,
         (h - eh) / mc_se_h);
  CHECK(ess > 3.0 && ess < 20.0);
  CHECK_NEAR(g, mgf, 3.0 * sd_g / sqrt(ess), "paper: 3 sd at its effective size");
  CHECK_NEAR(h, eh, 3.0 * sd_h / sqrt(ess), "paper: 3 sd at its effective size");
}

/* The reference for the default mission's capsule under f_0:
 * 65,536 scrambled Sobol points through the inverse CDFs with a separate
 * integrator (its own standard error under 0.1 m). */
static const double ref_east_m = 12420.9, ref_north_m = -297.7, ref_time_s = 535.39;

TEST_CASE(default_estimator_is_accurate_and_uses_its_samples)
{
  load_scenario();
  pipe_request_t rq = pipe_request_from_mission(&mis);
  CHECK(rq.method == MISSION_ESTIMATOR_F0 && rq.samples == 500);
  pipe_t *p = NULL;
  const pipe_result_t *r = run(&p, rq);
  const pipe_body_t *c = &r->body[0];
  double miss = hypot(c->exp_land_east_m - ref_east_m, c->exp_land_north_m - ref_north_m);
  printf("default (f0, rqmc, N = 500): capsule landing %.1f m east, %.1f m north, %.2f s; "
         "%.1f m and %.2f s from the reference; se %.1f m east, %.1f m north\n",
         c->exp_land_east_m, c->exp_land_north_m, c->exp_land_time_s, miss,
         c->exp_land_time_s - ref_time_s, c->exp_land_east_se_m, c->exp_land_north_se_m);
  /* issue 11: within 0.6 % of the ground radius (~9 km: 55 m) */
  CHECK(miss < 0.006 * c->level[0].radius_m);
  CHECK_NEAR(c->exp_land_time_s, ref_time_s, 2.0, "a few standard errors (~0.3 s)");
  for (int b = 0; b < r->n_bodies; b++) {
    printf("  %s: effective samples %.1f\n", r->body[b].name, r->body[b].effective_samples);
    CHECK(r->body[b].effective_samples >= 0.5 * rq.samples);
  }
  /* The paper's scheme stays as it was: about 7 effective samples, and
   * hundreds of metres off at N = 500. */
  pipe_request_t pq = rq;
  pq.method = MISSION_ESTIMATOR_PAPER;
  pq.sampler = MISSION_SAMPLER_HALTON;
  r = run(&p, pq);
  c = &r->body[0];
  double pmiss = hypot(c->exp_land_east_m - ref_east_m, c->exp_land_north_m - ref_north_m);
  printf("paper (box, halton, N = 500): %.1f m from the reference; effective samples %.2f\n",
         pmiss, c->effective_samples);
  CHECK(c->effective_samples > 3.0 && c->effective_samples < 20.0);
  CHECK(pmiss > miss);
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}

/* Every body's expected landing under f_0 on the default mission, from the
 * independent `build/tools/fp_reference --points 16384 --replicates 8`
 * (tools/reference/main.c: GSL Sobol with 8 random shifts, GSL's inverse
 * CDFs, its own Dormand-Prince integrator; none of this code's sampler or
 * estimator), with the standard errors of its replicate means. */
static const struct {
  const char *body;
  double east_m, north_m, time_s, east_se_m, north_se_m, time_se_s;
} indep_ref[3] = {
  { "capsule", 12421.00, -297.68, 535.392, 0.05, 0.07, 0.001 },
  { "cover", 15827.24, -48.52, 593.744, 0.07, 0.10, 0.001 },
  { "drogue", 26248.33, -577.59, 1104.251, 0.11, 0.15, 0.002 },
};

TEST_CASE(rqmc_standard_errors_are_honest)
{
  /* Over seeds 1-20 the independent reference lies within two combined
   * standard errors (the pipeline's jackknife over 10 replicates and the
   * reference's own) in at least 18 of 20 (90 %), for each body and each
   * coordinate of its expected landing.  The jackknife is a t with 9
   * degrees of freedom: P(|t9| <= 2) = 0.923 per coordinate, so an honest
   * error meets 18 of 20 with probability 0.81 in any one coordinate; these
   * fixed seeds are measured in docs/model.md. */
  load_scenario();
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.orthogonal_design = false;
  rq.samples = 498;
  CHECK(rq.sampler == MISSION_SAMPLER_RQMC && rq.replicates == 10);
  pipe_t *p = NULL;
  int in[3][3] = { { 0 } };
  double err2[3] = { 0 }, se2[3] = { 0 };
  for (unsigned long seed = 1; seed <= 20; seed++) {
    rq.seed = seed;
    const pipe_result_t *r = run(&p, rq);
    CHECK(r->n_bodies == 3);
    for (int b = 0; b < 3; b++) {
      const pipe_body_t *c = &r->body[b];
      CHECK(strcmp(c->name, indep_ref[b].body) == 0);
      double de = c->exp_land_east_m - indep_ref[b].east_m,
             dn = c->exp_land_north_m - indep_ref[b].north_m,
             dt = c->exp_land_time_s - indep_ref[b].time_s;
      in[b][0] += fabs(de) <= 2.0 * hypot(c->exp_land_east_se_m, indep_ref[b].east_se_m);
      in[b][1] += fabs(dn) <= 2.0 * hypot(c->exp_land_north_se_m, indep_ref[b].north_se_m);
      in[b][2] += fabs(dt) <= 2.0 * hypot(c->exp_land_time_se_s, indep_ref[b].time_se_s);
      err2[b] += de * de + dn * dn;
      se2[b] += c->exp_land_east_se_m * c->exp_land_east_se_m +
                c->exp_land_north_se_m * c->exp_land_north_se_m;
    }
  }
  for (int b = 0; b < 3; b++) {
    printf("rqmc f0 N = 498, 20 seeds, %s: within 2 se east %d, north %d, time %d of 20; RMS "
           "error %.1f m, RMS quoted se %.1f m\n", indep_ref[b].body, in[b][0], in[b][1],
           in[b][2], sqrt(err2[b] / 20.0), sqrt(se2[b] / 20.0));
    CHECK(in[b][0] >= 18 && in[b][1] >= 18 && in[b][2] >= 18);
  }
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}

TEST_CASE(pipeline_trends_and_schemes)
{
  load_scenario();
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.samples = 200;
  pipe_t *p = NULL;
  const pipe_result_t *r = run(&p, rq);
  CHECK(r->n_bodies == 3 && r->samples == 200);
  for (int b = 0; b < r->n_bodies; b++) {
    const pipe_body_t *pb = &r->body[b];
    pipe_samples_t sm = pipe_get_samples(p, b);
    CHECK(sm.n == 200);
    CHECK_NEAR(pb->level[0].safe_time_s, pb->latest_landing_time_s, 1e-9,
               "safe time at the site is the latest landing");
    double prev_r = -1.0, prev_t = -1.0; /* -1: no level checked yet */
    /* the top level is above every start: the pipeline covers every
     * height the body can be at, and says so there */
    CHECK(pb->level[pb->n_levels - 1].state == PIPE_LEVEL_NOT_REACHED);
    for (size_t j = 0; j < pb->n_levels; j++) {
      const pipe_level_t *l = &pb->level[j];
      /* each state with its own representation: never NaN for "not reached" */
      CHECK((l->n_crossing == 0) == (l->state == PIPE_LEVEL_NOT_REACHED));
      if (l->n_crossing == 0) {
        CHECK(isnan(l->radius_m) && isnan(l->passed_time_s) && l->fraction == 0.0);
        continue;
      }
      CHECK(isfinite(l->radius_m) && isfinite(l->safe_time_s) && isfinite(l->earliest_time_s) &&
            isfinite(l->east_m) && isfinite(l->north_m));
      /* every trajectory inside the radius; MEC and coverage never larger */
      for (size_t i = 0; i < sm.n; i++) {
        double t = sm.lev_t[i * sm.n_levels + j];
        if (isnan(t))
          continue;
        double d = hypot(sm.lev_e[i * sm.n_levels + j] - l->east_m,
                         sm.lev_n[i * sm.n_levels + j] - l->north_m);
        CHECK(d <= l->radius_m + 1e-9);
        CHECK(t <= l->safe_time_s && t >= l->earliest_time_s);
      }
      CHECK(l->mec_radius_m <= l->radius_m + 1e-9);
      CHECK(l->coverage_radius_m <= l->radius_m + 1e-9);
      if (l->fraction > 0.999 && fmod(l->h_agl_m, 1000.0) == 0.0) {
        /* radius and safe time fall as altitude grows (whole kilometres) */
        if (prev_r >= 0.0) {
          CHECK(l->radius_m < prev_r);
          CHECK(l->safe_time_s < prev_t);
        }
        prev_r = l->radius_m;
        prev_t = l->safe_time_s;
      }
    }
  }
  /* The crossings of the working altitude reproduce that level's eq. (16)
   * expectation and reach probability, and sit inside its pipeline. */
  static pipe_crossing_t x[200];
  for (int b = 0; b < r->n_bodies; b++) {
    const pipe_level_t *l = &r->body[b].level[20];
    CHECK_NEAR(l->h_agl_m, 2000.0, 1e-9, "level 20 of the 100 m grid");
    size_t n = pipe_crossings(p, b, 2000.0, x, 200);
    CHECK(n == 198 && pipe_crossings(p, b, 2050.0, x, 200) == 0);
    n = pipe_crossings(p, b, 2000.0, x, 200);
    double w = 0.0, we = 0.0, wn = 0.0;
    for (size_t i = 0; i < n; i++) {
      CHECK(x[i].t_in_s < x[i].t_out_s && x[i].t_out_s <= l->safe_time_s + 60.0);
      CHECK(hypot(x[i].east_m - l->east_m, x[i].north_m - l->north_m) <= l->radius_m + 1e-9);
      w += x[i].weight;
      we += x[i].weight * x[i].east_m;
      wn += x[i].weight * x[i].north_m;
    }
    CHECK_NEAR(w, l->fraction, 1e-9, "weights: the probability of reaching the level");
    CHECK_NEAR(we / w, l->east_m, 1e-6, "weighted mean east: eq. (16)");
    CHECK_NEAR(wn / w, l->north_m, 1e-6, "weighted mean north: eq. (16)");
  }
  /* Bodies that fall slower or start later spread wider (Fig. 7). */
  CHECK(r->body[1].level[0].radius_m > r->body[0].level[0].radius_m);
  CHECK(r->body[2].level[0].radius_m > r->body[0].level[0].radius_m);
  /* Table 3's physics: lightest, most drag, densest air, strongest wind. */
  const int *lv = r->body[0].od_max_dev_levels;
  CHECK(lv[MF_MASS] == 1 && lv[MF_DRAG_COEFF] == 2 && lv[MF_DENSITY] == 2 &&
        lv[MF_WIND_SPEED] == 2);
  printf("capsule max-deviation scheme:");
  for (int f = 0; f < MF_COUNT; f++)
    printf(" %s %d", unc_factor_names[f], lv[f]);
  printf("\nground radius: capsule %.0f m, cover %.0f m, drogue %.0f m\n",
         r->body[0].level[0].radius_m, r->body[1].level[0].radius_m,
         r->body[2].level[0].radius_m);
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}

/* The capsule of factors dev (sc, mis): its start y0 and sample, its
 * state y_t at t_s and its landing. */
static void capsule_truth(const double dev[MF_COUNT], double t_s, double y_t[6], double y0[6],
                          traj_sample_t *smp, traj_result_t *truth)
{
  fp_error_t err;
  unc_model_t u;
  unc_init(&u, &mis);
  unc_apply(&u, &sc, dev, y0, smp);
  traj_integrator_t *it = traj_integrator_create(1, &err);
  traj_times_t tm = { 1, &t_s, y_t };
  CHECK_OK(traj_integrate_ex(it, &sc, 0, 0.0, 1, y0, smp, truth, NULL, &tm, &err));
  traj_integrator_destroy(it);
}

TEST_CASE(tracking_narrows_the_pipeline_toward_the_truth)
{
  load_scenario();
  fp_error_t err;
  /* The truth: one draw of the factors, 2.385 sigma-ish off in the winds. */
  double dev[MF_COUNT] = { 0 };
  dev[MF_ALTITUDE] = 120.0;
  dev[MF_SPEED] = -6.0;
  dev[MF_MASS] = 2.0;
  dev[MF_DRAG_COEFF] = 0.04;
  dev[MF_DENSITY] = -0.07;
  dev[MF_WIND_SPEED] = 0.15;
  dev[MF_WIND_DIR] = 6.0;
  double y0[6];
  traj_sample_t smp;
  traj_result_t truth;
  double t_track = 250.0, y_track[6];
  capsule_truth(dev, t_track, y_track, y0, &smp, &truth);
  traj_integrator_t *it;
  /* Plan, then a track at 250 s with 50 m and 0.5 m/s (1 sigma) errors. */
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.samples = 200;
  pipe_t *p = NULL;
  const pipe_result_t *plan = run(&p, rq);
  double plan_r0 = plan->body[0].level[0].radius_m;
  double plan_miss = hypot(plan->body[0].exp_land_east_m - truth.land[0],
                           plan->body[0].exp_land_north_m - truth.land[1]);
  rq.track_body = 0;
  rq.track_t_s = t_track;
  memcpy(rq.track_y, y_track, sizeof y_track);
  rq.track_y[0] += 40.0; /* a measurement error */
  rq.track_pos_3sigma_m = 150.0;
  rq.track_vel_3sigma_mps = 1.5;
  const pipe_result_t *tr = run(&p, rq);
  const pipe_body_t *c = &tr->body[0];
  double miss = hypot(c->exp_land_east_m - truth.land[0], c->exp_land_north_m - truth.land[1]);
  printf("ground radius plan %.0f m, tracked %.0f m; landing miss plan %.0f m, tracked %.0f m\n",
         plan_r0, c->level[0].radius_m, plan_miss, miss);
  CHECK(c->computed && !tr->body[1].computed && !tr->body[2].computed);
  CHECK(c->level[0].radius_m < 0.6 * plan_r0);
  CHECK(miss < plan_miss);
  CHECK(miss < c->level[0].radius_m);
  double h_track = traj_height_agl(&sc, y_track);
  for (size_t j = 0; j < c->n_levels; j++) {
    const pipe_level_t *l = &c->level[j];
    if (l->h_agl_m > h_track + 200.0) { /* passed: above every start */
      CHECK(l->n_crossing == 0 && l->state == PIPE_LEVEL_PASSED);
      CHECK(isnan(l->radius_m) && isnan(l->east_m) && isnan(l->safe_time_s));
      CHECK_NEAR(l->passed_time_s, t_track, 0.0, "passed at the latest when tracked");
    } else if (l->h_agl_m < h_track - 200.0) {
      CHECK(l->n_crossing == 200 && l->state == PIPE_LEVEL_REACHED);
      CHECK(isnan(l->passed_time_s));
      CHECK(l->earliest_time_s > t_track);
    }
  }
  /* A tracked part alone: the drogue 100 s after deployment.  (The mass
   * factor is the capsule's: a part tracked on its own must not take it.) */
  traj_result_t cap_truth;
  it = traj_integrator_create(1, &err);
  CHECK_OK(traj_integrate(it, &sc, 0, 0.0, 1, y0, &smp, &cap_truth, NULL, &err));
  traj_sample_t smp_part = smp;
  smp_part.dmass_kg = 0.0;
  double t_d = 100.0, y_d[6];
  traj_times_t tmd = { 1, &t_d, y_d };
  traj_result_t drogue_truth;
  CHECK_OK(traj_integrate_ex(it, &sc, 2, 15.0, 1, cap_truth.sep_state[1], &smp_part,
                             &drogue_truth, NULL, &tmd, &err));
  traj_integrator_destroy(it);
  rq.track_body = 2;
  rq.track_t_s = t_d;
  memcpy(rq.track_y, y_d, sizeof y_d);
  const pipe_result_t *td = run(&p, rq);
  CHECK(td->body[2].computed && !td->body[0].computed && !td->body[1].computed);
  double dmiss = hypot(td->body[2].exp_land_east_m - drogue_truth.land[0],
                       td->body[2].exp_land_north_m - drogue_truth.land[1]);
  printf("drogue tracked at 100 s: ground radius %.0f m, landing miss %.0f m\n",
         td->body[2].level[0].radius_m, dmiss);
  CHECK(dmiss < td->body[2].level[0].radius_m);
  CHECK(td->body[2].latest_landing_time_s < 1.5 * drogue_truth.t_land_s);
  /* A capsule track exactly at the drogue's separation: the drogue has
   * separated (it keeps its pipeline), the capsule is re-predicted. */
  {
    double t15 = mis.part[1].separation_s, y15[6];
    traj_times_t tm15 = { 1, &t15, y15 };
    traj_result_t tr15;
    traj_integrator_t *it15 = traj_integrator_create(1, &err);
    CHECK_OK(traj_integrate_ex(it15, &sc, 0, 0.0, 1, y0, &smp, &tr15, NULL, &tm15, &err));
    traj_integrator_destroy(it15);
    pipe_request_t rq15 = rq;
    rq15.track_body = 0;
    rq15.track_t_s = t15;
    memcpy(rq15.track_y, y15, sizeof y15);
    const pipe_result_t *r15 = run(&p, rq15);
    CHECK(r15->body[0].computed && !r15->body[2].computed);
  }
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}

TEST_CASE(enclosing_circle_matches_brute_force)
{
  enum { N = 60 };
  double x[N], y[N], w[N], scratch[2 * N];
  size_t idx[N];
  unsigned long long st = 12345;
  for (int i = 0; i < N; i++) {
    st = st * 6364136223846793005ULL + 1442695040888963407ULL;
    x[i] = (double)(st >> 11) / 9007199254740992.0 * 2385.0;
    st = st * 6364136223846793005ULL + 1442695040888963407ULL;
    y[i] = (double)(st >> 11) / 9007199254740992.0 * 1170.0;
    w[i] = 1.0;
  }
  double cx, cy, r;
  circle_min_enclosing(x, y, N, idx, &cx, &cy, &r);
  /* Brute force: the smallest circle through 2 or 3 points holding all. */
  double best = INFINITY;
  for (int i = 0; i < N; i++)
    for (int j = i + 1; j < N; j++) {
      double mx = 0.5 * (x[i] + x[j]), my = 0.5 * (y[i] + y[j]);
      double rr = 0.5 * hypot(x[i] - x[j], y[i] - y[j]);
      int ok = 1;
      for (int k = 0; k < N && ok; k++)
        ok = hypot(x[k] - mx, y[k] - my) <= rr + 1e-9;
      if (ok && rr < best)
        best = rr;
      for (int k = j + 1; k < N; k++) {
        double ax = x[i], ay = y[i], bx = x[j] - ax, by = y[j] - ay, qx = x[k] - ax,
               qy = y[k] - ay, d = 2.0 * (bx * qy - by * qx);
        if (fabs(d) < 1e-9)
          continue;
        double b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
        double ux = (qy * b2 - by * q2) / d, uy = (bx * q2 - qx * b2) / d;
        double r3 = hypot(ux, uy);
        int ok3 = 1;
        for (int m = 0; m < N && ok3; m++)
          ok3 = hypot(x[m] - ax - ux, y[m] - ay - uy) <= r3 + 1e-9;
        if (ok3 && r3 < best)
          best = r3;
      }
    }
  CHECK_NEAR(r, best, 1e-6, "exact algorithm");
  /* Coverage: half the weight of points on a line at distances 1..N. */
  for (int i = 0; i < N; i++) {
    x[i] = i + 1.0;
    y[i] = 0.0;
  }
  CHECK_NEAR(circle_coverage_radius(x, y, w, N, 0.0, 0.0, 0.5, scratch), 30.0, 0.0,
             "30 of 60 unit weights");
  CHECK_NEAR(circle_coverage_radius(x, y, w, N, 0.0, 0.0, 1.0, scratch), 60.0, 0.0, "all");
}

/* The level of body b at h_agl_m (a pipeline's levels lie on its step). */
static pipe_level_t level_at(const pipe_result_t *r, int b, double h_agl_m)
{
  for (size_t j = 0; j < r->body[b].n_levels; j++)
    if (fabs(r->body[b].level[j].h_agl_m - h_agl_m) < 1e-6)
      return r->body[b].level[j];
  harness_fail(__FILE__, __LINE__, "no level at %g m", h_agl_m);
  return (pipe_level_t){ .state = PIPE_LEVEL_NOT_REACHED };
}

/* Common random numbers across re-predictions (docs/model.md, "Why the
 * boundary moves"): every re-prediction of a deployment draws the same
 * points (pipeline.seed), so two from start states 1 m apart carry every
 * trajectory 1 m over.  The wind and the air depend on height alone, so the
 * whole cloud at the working altitude moves by that metre and its spread
 * does not change: the centre moves 1 m, and every radius about it (the
 * envelope, the 0.97 and 0.9973 containment radii) by no more than 0.5 m
 * (the offline re-predictions of the capsule and the cover from every second
 * of a simulated track, 642 pairs, differ by at most 0.1 m; five times that
 * is the bound).  Redrawn points move them by metres (the same state with
 * another seed: 1.4 to 6.4 m here; checked to differ by more than 4 times
 * the bound, so the test fails if the re-predictions stop sharing their
 * points). */
TEST_CASE(re_predictions_1_m_apart_share_their_random_numbers)
{
  load_scenario();
  double dev[MF_COUNT] = { 0 }, y0[6]; /* the nominal capsule */
  traj_sample_t smp;
  traj_result_t res;
  double t_track = 150.0, y_track[6];
  capsule_truth(dev, t_track, y_track, y0, &smp, &res);
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.track_body = 0;
  rq.track_t_s = t_track;
  memcpy(rq.track_y, y_track, sizeof y_track);
  rq.track_pos_3sigma_m = 90.0;
  rq.track_vel_3sigma_mps = 1.5;
  double H = mis.route.working_h_agl_m;
  pipe_t *p = NULL;
  pipe_level_t a = level_at(run(&p, rq), 0, H);
  CHECK(a.state == PIPE_LEVEL_REACHED && a.radius_m > 100.0);
  pipe_request_t moved = rq;
  moved.track_y[0] += 1.0; /* 1 m east */
  pipe_level_t b = level_at(run(&p, moved), 0, H);
  pipe_request_t reseeded = rq;
  reseeded.seed = rq.seed + 1;
  pipe_level_t c = level_at(run(&p, reseeded), 0, H);
  printf("at %.0f m: envelope %.1f m, 1 m east %+.3f m, another seed %+.1f m; centre moved "
         "%.3f m east, %.3f m north\n", H, a.radius_m, b.radius_m - a.radius_m,
         c.radius_m - a.radius_m, b.east_m - a.east_m, b.north_m - a.north_m);
  CHECK_NEAR(b.east_m - a.east_m, 1.0, 0.1, "the centre moves with the start");
  CHECK_NEAR(b.north_m - a.north_m, 0.0, 0.1, "and only east");
  CHECK_NEAR(b.radius_m, a.radius_m, 0.5, "the envelope keeps its size");
  double worst_c = fabs(c.radius_m - a.radius_m);
  for (int k = 0; k < a.n_containment; k++) {
    if (a.containment[k].probability < 0.97)
      continue;
    printf("  containment %.4g: %.1f m, 1 m east %+.3f m, another seed %+.1f m\n",
           a.containment[k].probability, a.containment[k].radius_m,
           b.containment[k].radius_m - a.containment[k].radius_m,
           c.containment[k].radius_m - a.containment[k].radius_m);
    CHECK_NEAR(b.containment[k].radius_m, a.containment[k].radius_m, 0.5,
               "a containment radius keeps its size");
    worst_c = fmax(worst_c, fabs(c.containment[k].radius_m - a.containment[k].radius_m));
  }
  CHECK(worst_c > 2.0); /* redrawn points would show: the test can fail */
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}
