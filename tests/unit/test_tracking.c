/*
 * Re-prediction from tracking (traj/tracking.h) against independent
 * expectations: a track simulated with the project's own integrator from
 * a known truth (drag 1.2 times the model's, the sounding's wind off by
 * (3, -2) m/s), its fixes at 1 Hz with white noise and a pendulum's swing
 * under the canopy, must teach that truth within the stated sigma, with
 * the sigma shrinking as fixes accumulate; a track contradicting the
 * sounding must widen the pipeline, not narrow it onto a wrong point;
 * every reject reason is provoked and rejected fixes change nothing.
 */
#include "harness.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <stdlib.h>
#include <string.h>

#include "fp/geodesy.h"
#include "fp/wind_error.h"
#include "traj/descent.h"
#include "traj/pipeline.h"
#include "traj/tracking.h"
#include "traj/uncertainty.h"

static mission_t mis, mis_truth;
static traj_scenario_t sc, sc_truth;

#define MAX_T 2000

/* The truth: states at 1 Hz (NAN after the landing), its landing. */
static double truth_y[MAX_T][6];
static int truth_n;
static traj_result_t truth_land;

/* The predictor's mission (the built-in Chang'e-5 one, capsule only) and
 * the truth's: its wind the sounding's plus (de, dn) m/s at every level. */
/* The learner's prior sigma of each wind-error component under the paper's
 * factors at a sounding wind (e, n) (docs/model.md, "Learning from the
 * track"): |W| sqrt((sigma_V^2 + sigma_psi^2) / 2), at least the floor. */
static double paper_wind_sigma(const mission_t *m, double e, double n)
{
  double sv = m->three_sigma[MF_WIND_SPEED] / 3.0;
  double sd = m->three_sigma[MF_WIND_DIR] / 3.0 * GEO_DEG;
  return fmax(TRACKING_WIND_SIGMA_FLOOR_MPS, hypot(e, n) * sqrt(0.5 * (sv * sv + sd * sd)));
}

/* The truth's descent-rate factor trend: k(h) = cd_scale (rho(h) /
 * rho(site))^truth_trend, made by raising the truth's density column (k
 * is drag x density / mass: only the product acts); 0 for every case but
 * the trend's. */
static double truth_trend;

static void apply_trend(traj_scenario_t *s, double b)
{
  double air[TRAJ_AIR_COLS];
  traj_air_at(&s->air, s->site_alt_msl_m, air);
  for (size_t k = 0; k < s->air.n; k++)
    s->air.node[k][0] *= pow(s->air.node[k][0] / air[0], b);
}

/* The scenarios of mis and mis_truth, and the truth's fall (drag times
 * cd_scale) at 1 Hz into truth_y, truth_n, truth_land. */
static void make_truth(double cd_scale)
{
  fp_error_t err;
  CHECK_OK(traj_scenario_create(&sc, &mis, &err));
  CHECK_OK(traj_scenario_create(&sc_truth, &mis_truth, &err));
  if (truth_trend != 0.0)
    apply_trend(&sc_truth, truth_trend);
  traj_integrator_t *it = traj_integrator_create(1, &err);
  CHECK(it != NULL);
  static double times[MAX_T];
  for (int k = 0; k < MAX_T; k++)
    times[k] = (double)k;
  traj_sample_t smp = traj_sample_nominal;
  smp.cd_scale = cd_scale;
  traj_times_t tm = { MAX_T, times, &truth_y[0][0] };
  CHECK_OK(traj_integrate_ex(it, &sc_truth, 0, 0.0, 1, sc_truth.y0, &smp, &truth_land, NULL, &tm,
                             &err));
  traj_integrator_destroy(it);
  truth_n = (int)floor(truth_land.t_land_s);
  if (truth_n > MAX_T)
    truth_n = MAX_T;
}

/* As setup() below, the truth's wind error (de, dn) plus kappa times the
 * prior's sigma at each level along (cos phi, sin phi). */
static void setup_ex(double de, double dn, double kappa, double phi, double cd_scale)
{
  fp_error_t err;
  if (mission_load_builtin(&mis, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
  mis_truth = mis;
  for (size_t k = 0; k < mis_truth.wind.n; k++) {
    wind_level_t *l = &mis_truth.wind.level[k];
    double a = l->dir_from_deg * GEO_DEG;
    double e0 = -l->speed_mps * sin(a), n0 = -l->speed_mps * cos(a);
    double ks = kappa * paper_wind_sigma(&mis, e0, n0);
    double e = e0 + de + ks * cos(phi), n = n0 + dn + ks * sin(phi);
    l->speed_mps = hypot(e, n);
    l->dir_from_deg = fmod(atan2(-e, -n) / GEO_DEG + 360.0, 360.0);
  }
  make_truth(cd_scale);
}

static void setup(double de, double dn, double cd_scale)
{
  setup_ex(de, dn, 0.0, 0.0, cd_scale);
}

static void teardown(void)
{
  traj_scenario_destroy(&sc);
  traj_scenario_destroy(&sc_truth);
}

/* Fix k of the truth as a tracker reports it: white noise of 3 m per
 * axis and a swing of 4 m amplitude, period 6.3 s, in a random
 * horizontal direction (the canopy's pendulum: errors correlated over
 * seconds); stated sigma 5 m and 0.8 m/s. */
static tracking_fix_t fix_of(gsl_rng *r, int k, double swing_dir, double swing_phase)
{
  tracking_fix_t f = { .t_s = (double)k, .pos_sigma_m = 5.0, .vel_sigma_mps = 0.8 };
  double sw = 4.0 * sin(2.0 * GEO_PI * k / 6.3 + swing_phase);
  double sv = 4.0 * 2.0 * GEO_PI / 6.3 * cos(2.0 * GEO_PI * k / 6.3 + swing_phase);
  for (int j = 0; j < 3; j++)
    f.y[j] = truth_y[k][j] + gsl_ran_gaussian(r, 3.0);
  f.y[0] += sw * cos(swing_dir);
  f.y[1] += sw * sin(swing_dir);
  for (int j = 3; j < 6; j++)
    f.y[j] = truth_y[k][j] + gsl_ran_gaussian(r, 0.5);
  f.y[3] += sv * cos(swing_dir);
  f.y[4] += sv * sin(swing_dir);
  f.seq = (uint32_t)k;
  return f;
}

/* Feed fixes [k0, k1) of one seeded track; returns the accepted count. */
static int feed(tracking_t *tr, gsl_rng *r, int k0, int k1, double dir, double phase)
{
  int acc = 0;
  fp_error_t err;
  for (int k = k0; k < k1 && k < truth_n; k++) {
    tracking_fix_t f = fix_of(r, k, dir, phase);
    acc += tracking_add_fix(tr, &sc, 0, &f, &err) == TRACKING_ACCEPTED;
  }
  return acc;
}

/* A new seeded track: tr reset, the generator seeded, the swing's
 * direction and phase drawn from it (caller frees the generator). */
static gsl_rng *seeded_track(tracking_t *tr, unsigned long seed, double *dir, double *phase)
{
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, seed);
  *dir = gsl_rng_uniform(r) * 2.0 * GEO_PI;
  *phase = gsl_rng_uniform(r) * 2.0 * GEO_PI;
  tracking_reset(tr);
  return r;
}

/* setup(3, -2, 1.2) and a tracker fed the track of seed 3 to truth_n / div
 * s (none rejected), that time in *k1; the generator in *r for more (caller
 * frees both). */
static tracking_t *tracked_from_start(int div, int *k1, gsl_rng **r, double *dir, double *phase,
                                      fp_error_t *err)
{
  setup(3.0, -2.0, 1.2);
  *k1 = truth_n / div;
  tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, err);
  CHECK(tr != NULL);
  *r = seeded_track(tr, 3, dir, phase);
  CHECK(feed(tr, *r, 0, *k1, *dir, *phase) == *k1);
  return tr;
}

TEST_CASE(learning_recovers_a_known_drag_factor_and_wind_bias)
{
  setup(3.0, -2.0, 1.2);
  fp_error_t err;
  tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  CHECK(tr != NULL);
  int stops[3] = { truth_n / 4, truth_n / 2, 3 * truth_n / 4 };
  for (unsigned long seed = 1; seed <= 5; seed++) {
    double dir, phase;
    gsl_rng *r = seeded_track(tr, seed, &dir, &phase);
    double prev_rs = INFINITY;
    int k = 0;
    for (int si = 0; si < 3; si++) {
      CHECK(feed(tr, r, k, stops[si], dir, phase) == stops[si] - k); /* none rejected */
      k = stops[si];
      pipe_request_t rq = pipe_request_from_mission(&mis);
      CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &rq, &err));
      const tracking_learned_t *L = tracking_learned(tr, 0);
      printf("seed %lu, %4d s: %3d windows, rate %.3f (sigma %.3f, prior %.3f, x%.1f), wind "
             "error %+.2f %+.2f m/s (sigma %.2f, prior %.2f, x%.1f), ratio %.2f\n",
             seed, k, L->windows, L->rate_factor, L->rate_sigma, L->rate_prior_sigma,
             L->rate_inflation, L->wind_east_mps, L->wind_north_mps, L->wind_sigma_mps,
             L->wind_prior_sigma_mps, L->wind_inflation, L->wind_ratio);
      CHECK(L->on && rq.learn.on && L->windows > 3 && L->fixes_rejected == 0);
      /* within 3 of its stated sigma: the truth's ln 1.2 and (3, -2) */
      CHECK(fabs(log(L->rate_factor) - log(1.2)) <= 3.0 * L->rate_sigma);
      CHECK(fabs(L->wind_east_mps - 3.0) <= 3.0 * L->wind_sigma_mps);
      CHECK(fabs(L->wind_north_mps + 2.0) <= 3.0 * L->wind_sigma_mps);
      /* and it has learned: sharper than the prior, the wind sharper with
       * more fixes; the factor (6 sigma of the prior's drag off: the prior
       * inflated by the consistency check) levels off where the inflated
       * prior's trend in height limits it at the newest height, never wider */
      CHECK(L->rate_sigma < 0.6 * L->rate_prior_sigma && L->rate_sigma < 1.05 * prev_rs);
      /* (the bias is the same at every height, which the prior's
       * correlation in height does not expect: inflated, sharper than that;
       * with the fitted correlation lengths, a few hundred metres, the
       * value at the newest height rests on the windows of the last few
       * hundred metres, so its sigma levels off rather than shrinking with
       * every fix, and follows the prior's inflation and its sigma there) */
      CHECK(L->wind_sigma_mps < 0.5 * L->wind_prior_sigma_mps * sqrt(L->wind_inflation));
      CHECK(L->rate_inflation > 1.0); /* 1.2 lies 6 of the prior's drag sigma off */
      prev_rs = L->rate_sigma;
    }
    gsl_rng_free(r);
  }
  tracking_destroy(tr);
  teardown();
}

/*
 * The descent-rate factor's trend in ln rho (docs/model.md, "The
 * descent-rate factor's trend"): the truth's factor 1.1 (rho /
 * rho_site)^0.3, the prior's trend 0.1 with sigma 0.15 (the truth 1.33
 * sigma off it), the same noisy, swinging fixes as above.  The learned
 * trend and the factor at the body's height lie within 3 of their stated
 * sigma of the truth's, the trend's sigma below the prior's; and the
 * pipeline re-predicted from the half-way fix through the learned profile
 * lands nearer the truth's landing time than the same learner without a
 * trend (a factor constant in height, learned over heights where it was
 * lower).
 */
TEST_CASE(learning_recovers_a_known_trend_of_the_descent_rate_factor)
{
  const double b_true = 0.3, level = 1.1;
  truth_trend = b_true;
  setup(0.0, 0.0, level);
  truth_trend = 0.0;
  mission_t mt = mis;
  mt.rate_trend = 0.1;
  mt.rate_trend_3sigma = 0.45;
  fp_error_t err;
  tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  CHECK(tr != NULL);
  double air0[TRAJ_AIR_COLS];
  traj_air_at(&sc.air, sc.site_alt_msl_m, air0);
  int stops[3] = { truth_n / 4, truth_n / 2, 3 * truth_n / 4 };
  for (unsigned long seed = 1; seed <= 5; seed++) {
    double dir, phase;
    gsl_rng *r = seeded_track(tr, seed, &dir, &phase);
    int k = 0;
    for (int si = 0; si < 3; si++) {
      CHECK(feed(tr, r, k, stops[si], dir, phase) == stops[si] - k);
      k = stops[si];
      pipe_request_t rq = pipe_request_from_mission(&mt);
      CHECK_OK(tracking_fill_request(tr, &sc, &mt, 0, &rq, &err));
      const tracking_learned_t *L = tracking_learned(tr, 0);
      double air[TRAJ_AIR_COLS], h = traj_height_agl(&sc, tracking_last(tr, 0)->y);
      traj_air_at(&sc.air, h + sc.site_alt_msl_m, air);
      double x = log(air[0] / air0[0]), lnk_true = log(level) + b_true * x;
      printf("seed %lu, %4d s, %5.0f m (ln rho/rho0 %.2f): %3d windows, trend %.3f (sigma "
             "%.3f, prior %.3f), rate %.3f (truth %.3f, sigma %.3f), x%.1f\n", seed, k, h, x,
             L->windows, L->rate_trend, L->rate_trend_sigma, L->rate_trend_prior_sigma,
             L->rate_factor, exp(lnk_true), L->rate_sigma, L->rate_inflation);
      CHECK(L->on && rq.learn.on && rq.learn.n_rate >= 2 && rq.learn.n_rate == rq.learn.n_wind);
      CHECK_NEAR(L->rate_trend_prior_sigma, 0.15, 1e-12, "the mission's 3 sigma / 3");
      CHECK(fabs(L->rate_trend - b_true) <= 3.0 * L->rate_trend_sigma);
      CHECK(L->rate_trend_sigma < L->rate_trend_prior_sigma);
      CHECK(fabs(log(L->rate_factor) - lnk_true) <= 3.0 * L->rate_sigma);
      /* the profile handed to the pipeline: ln k rises toward the ground
       * (rho grows) by the learned trend over ln rho */
      double gx0 = 0.0, gxt = log(air[0] / air0[0]);
      double d_prof = rq.learn.rate_dlnk[0] - rq.learn.rate_dlnk[rq.learn.n_rate - 1];
      CHECK(d_prof > 0.0);
      CHECK(fabs(d_prof - L->rate_trend * (gx0 - gxt)) <= 0.5 * fabs(d_prof) + 0.01);
      if (seed == 1 && si == 1) {
        /* against the integrator: the landing time of the learned profile
         * and of the same learner without a trend */
        mission_t m0 = mis;
        pipe_request_t r0 = pipe_request_from_mission(&m0);
        CHECK_OK(tracking_fill_request(tr, &sc, &m0, 0, &r0, &err));
        CHECK(r0.learn.n_rate == 0);
        CHECK_OK(tracking_fill_request(tr, &sc, &mt, 0, &rq, &err));
        rq.samples = r0.samples = 100;
        rq.n_bodies = r0.n_bodies = 1;
        pipe_t *p = pipe_create(&sc, &mt, rq.samples, 2, &err);
        CHECK(p != NULL);
        const pipe_result_t *res;
        CHECK_OK(pipe_compute(p, &r0, &res, &err));
        double dt0 = res->body[0].exp_land_time_s - truth_land.t_land_s;
        CHECK_OK(pipe_compute(p, &rq, &res, &err));
        double dt1 = res->body[0].exp_land_time_s - truth_land.t_land_s;
        printf("landing time from %d s: without the trend %+.1f s, with it %+.1f s (se %.1f)\n",
               k, dt0, dt1, res->body[0].exp_land_time_se_s);
        CHECK(fabs(dt1) < fabs(dt0));
        CHECK(dt0 < 0.0); /* without: the factor of the heights flown, too low: early */
        pipe_destroy(p);
      }
    }
    gsl_rng_free(r);
  }
  tracking_destroy(tr);
  teardown();
}

/*
 * The learned mean wind error below the body against the analytic
 * conditional of its Gaussian-process prior.  The truth's wind error is
 * kappa times the prior's sigma at every height, so the standardised error
 * the windows see is the constant kappa, and the fixes are exact (stated
 * sigma 0.05 m and 0.01 m/s): the posterior is the noise-free conditional,
 * whatever the consistency check inflates.  A Matern 3/2 process is Markov
 * in (value, slope); dense exact values over the heights flown fix the
 * value kappa and slope 0 at the lowest window h0, so below it the mean is
 * kappa sigma(h) rho(h0, h), rho the model's correlation
 * (wind_error_corr_m32(): the fitted length per height; with a length that
 * varies in height this holds to the length's change over the distance).
 * h0, the newest window's middle, lies between the heights the body had 5
 * and 14 s before its newest fix (a window spans 10 s and a new one starts
 * once 10 s more are in), and rho
 * falls with distance, so the learned mean lies between the two
 * conditionals; the old kernel (Matern 3/2 over the exponential's 709 m)
 * lies outside that band a length below the body.
 */
/* The truth's fixes [0, stop) fed exactly (a track without noise) and the
 * request the learner makes of them. */
static pipe_request_t learn_exact(tracking_t *tr, int stop)
{
  fp_error_t err;
  for (int k = 0; k < stop; k++) {
    tracking_fix_t f = { .t_s = (double)k, .pos_sigma_m = 0.05, .vel_sigma_mps = 0.01 };
    memcpy(f.y, truth_y[k], sizeof f.y);
    CHECK(tracking_add_fix(tr, &sc, 0, &f, &err) == TRACKING_ACCEPTED);
  }
  pipe_request_t rq = pipe_request_from_mission(&mis);
  CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &rq, &err));
  CHECK(rq.learn.on && rq.learn.n_wind >= 2 && rq.learn.n_wind <= TRACKING_GRID);
  return rq;
}

TEST_CASE(the_learned_mean_below_the_body_is_the_prior_conditional)
{
  const double kappa = 1.5, phi = 0.7;
  setup_ex(0.0, 0.0, kappa, phi, 1.0);
  fp_error_t err;
  tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  CHECK(tr != NULL);
  int stop = 3 * truth_n / 4;
  pipe_request_t rq = learn_exact(tr, stop);
  const tracking_fix_t *l = tracking_last(tr, 0);
  double site = sc.site_alt_msl_m, h_now = traj_height_agl(&sc, l->y);
  /* the newest window's middle: 5 to 14 s before the newest fix */
  double h_near = traj_height_agl(&sc, truth_y[stop - 1 - 5]);
  double h_far = traj_height_agl(&sc, truth_y[stop - 1 - 14]);
  const wind_error_model_t *wm = &wind_error_default;
  int checked = 0, old_outside = 0;
  for (size_t g = 0; g < rq.learn.n_wind; g++) {
    double h = rq.learn.wind_h_agl_m[g], we, wn;
    if (h > h_now - 200.0)
      continue; /* at the body the value itself: shown by the cases above */
    wind_at(&mis.wind, h + site, &we, &wn);
    double ks = kappa * paper_wind_sigma(&mis, we, wn);
    double hi = ks * wind_error_corr_m32(wm, h_near + site, h + site);
    double lo = ks * wind_error_corr_m32(wm, h_far + site, h + site);
    double got = hypot(rq.learn.wind_east_mps[g], rq.learn.wind_north_mps[g]);
    double dir = atan2(rq.learn.wind_north_mps[g], rq.learn.wind_east_mps[g]);
    double slack = 0.03 * ks + 0.02;
    printf("%6.0f m (%5.0f below): learned %.3f m/s, conditional %.3f-%.3f, dir %.3f\n", h,
           h_now - h, got, lo, hi, dir);
    CHECK(got >= lo - slack && got <= hi + slack);
    if (got > 0.05 * ks)
      CHECK(fabs(dir - phi) < 0.05);
    double d = h_near - h, x = 1.7320508075688772 * d / wm->corr_length_m;
    double old = ks * (1.0 + x) * exp(-x);
    old_outside += old > hi + slack;
    checked++;
  }
  printf("%d heights checked, the old kernel outside at %d\n", checked, old_outside);
  CHECK(checked >= 8);
  CHECK(old_outside >= 3);
  tracking_destroy(tr);
  teardown();
}

/* Ground level's containment radius at probability p of body 0. */
static double radius_at(const pipe_result_t *r, double p)
{
  const pipe_level_t *l = &r->body[0].level[0];
  for (int c = 0; c < l->n_containment; c++)
    if (fabs(l->containment[c].probability - p) < 1e-9)
      return l->containment[c].radius_m;
  return NAN;
}

TEST_CASE(a_track_contradicting_the_sounding_widens_the_pipeline)
{
  /* the truth's wind 12.8 m/s off the sounding, ~5 of the prior's sigma */
  setup(-10.0, 8.0, 1.0);
  fp_error_t err;
  tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 7);
  int stop = truth_n / 3;
  CHECK(feed(tr, r, 0, stop, 0.4, 1.1) == stop);
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.samples = 200;
  rq.n_bodies = 1;
  CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &rq, &err));
  const tracking_learned_t *L = tracking_learned(tr, 0);
  printf("wind error %+.2f %+.2f m/s (sigma %.2f, prior %.2f), inflation %.1f, ratio %.2f\n",
         L->wind_east_mps, L->wind_north_mps, L->wind_sigma_mps, L->wind_prior_sigma_mps,
         L->wind_inflation, L->wind_ratio);
  CHECK(L->wind_inflation > 4.0 && L->wind_ratio > 1.0);
  pipe_t *p = pipe_create(&sc, &mis, rq.samples, 2, &err);
  CHECK(p != NULL);
  const pipe_result_t *res;
  pipe_request_t prior = rq;
  prior.learn.on = false;
  CHECK_OK(pipe_compute(p, &prior, &res, &err));
  double r_prior = radius_at(res, 0.9), env_prior = res->body[0].level[0].radius_m;
  double miss_prior = hypot(res->body[0].exp_land_east_m - truth_land.land[0],
                            res->body[0].exp_land_north_m - truth_land.land[1]);
  CHECK_OK(pipe_compute(p, &rq, &res, &err));
  double r_learn = radius_at(res, 0.9), env_learn = res->body[0].level[0].radius_m;
  double miss_learn = hypot(res->body[0].exp_land_east_m - truth_land.land[0],
                            res->body[0].exp_land_north_m - truth_land.land[1]);
  printf("0.9 radius %.0f -> %.0f m, envelope %.0f -> %.0f m, miss %.0f -> %.0f m\n", r_prior,
         r_learn, env_prior, env_learn, miss_prior, miss_learn);
  CHECK(r_learn > r_prior && env_learn > env_prior);
  /* the truth, outside the prior's envelope, is inside the learned one */
  CHECK(miss_learn < env_learn);
  CHECK(miss_learn < miss_prior);
  pipe_destroy(p);
  gsl_rng_free(r);
  tracking_destroy(tr);
  teardown();
}

/* uncertainty.learn = false (`--no-learn`): on the same track the body
 * learns nothing (the learned state is the prior's: no window, rate and
 * wind ratio 1) and the re-prediction starts from the same smoothed state
 * as with learning, so its pipeline is the prior's from that state (the
 * learning request switched off by hand: the diagnostic the switch
 * replaces); with learning, on the same fixes, it learns and the pipeline
 * differs. */
TEST_CASE(learning_switched_off_learns_nothing_on_the_same_track)
{
  fp_error_t err;
  double dir, phase;
  gsl_rng *r;
  int stop;
  tracking_t *tr = tracked_from_start(2, &stop, &r, &dir, &phase, &err);
  static mission_t off;
  off = mis;
  off.learn = false;
  CHECK(mis.learn); /* the default */
  pipe_request_t on_rq = pipe_request_from_mission(&mis), off_rq = on_rq;
  CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &on_rq, &err));
  tracking_learned_t on_l = *tracking_learned(tr, 0);
  CHECK(on_l.on && on_l.windows > 3 && on_rq.learn.on);
  CHECK(on_l.rate_sigma < 0.6 * on_l.rate_prior_sigma && fabs(on_l.rate_factor - 1.0) > 0.05);
  CHECK_OK(tracking_fill_request(tr, &sc, &off, 0, &off_rq, &err));
  const tracking_learned_t *L = tracking_learned(tr, 0);
  printf("learning on: %d windows, rate %.3f (sigma %.3f), ratio %.2f; off: %d windows, rate "
         "%.3f, ratio %.2f\n", on_l.windows, on_l.rate_factor, on_l.rate_sigma, on_l.wind_ratio,
         L->windows, L->rate_factor, L->wind_ratio);
  CHECK(!L->on && !off_rq.learn.on && L->windows == 0 && L->fixes_used == 0);
  CHECK(L->rate_factor == 1.0 && L->wind_ratio == 1.0);
  /* the stated sigma the prior's */
  CHECK(L->rate_prior_sigma > 0.0 && L->rate_prior_sigma == on_l.rate_prior_sigma &&
        L->rate_sigma == L->rate_prior_sigma);
  CHECK(L->wind_prior_sigma_mps > 0.0 && L->wind_sigma_mps == L->wind_prior_sigma_mps);
  CHECK(L->wind_east_mps == 0.0 && L->wind_north_mps == 0.0);
  CHECK(L->fixes_rejected == on_l.fixes_rejected);
  CHECK(off_rq.learn.n_rate == 0 && off_rq.learn.n_wind == 0 && off_rq.learn.rate_mean == 0.0);
  /* the same start, smoothed over the last window */
  CHECK(off_rq.track_body == on_rq.track_body && off_rq.track_t_s == on_rq.track_t_s);
  CHECK(memcmp(off_rq.track_y, on_rq.track_y, sizeof on_rq.track_y) == 0);
  CHECK(off_rq.track_pos_3sigma_m == on_rq.track_pos_3sigma_m &&
        off_rq.track_vel_3sigma_mps == on_rq.track_vel_3sigma_mps);
  pipe_t *p = pipe_create(&sc, &mis, 200, 2, &err);
  CHECK(p != NULL);
  on_rq.samples = off_rq.samples = 200;
  on_rq.n_bodies = off_rq.n_bodies = 1;
  pipe_request_t by_hand = on_rq;
  by_hand.learn.on = false;
  const pipe_result_t *res;
  CHECK_OK(pipe_compute(p, &off_rq, &res, &err));
  double e_off = res->body[0].exp_land_east_m, n_off = res->body[0].exp_land_north_m;
  double r_off = radius_at(res, 0.9);
  CHECK_OK(pipe_compute(p, &by_hand, &res, &err));
  CHECK(res->body[0].exp_land_east_m == e_off && res->body[0].exp_land_north_m == n_off);
  CHECK(radius_at(res, 0.9) == r_off);
  CHECK_OK(pipe_compute(p, &on_rq, &res, &err));
  double moved = hypot(res->body[0].exp_land_east_m - e_off, res->body[0].exp_land_north_m - n_off);
  printf("0.9 radius off %.0f m, on %.0f m; expected landing moved %.0f m by the learning\n",
         r_off, radius_at(res, 0.9), moved);
  CHECK(moved > 50.0 && fabs(radius_at(res, 0.9) - r_off) > 50.0);
  /* back on, the same fixes teach the same again */
  CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &on_rq, &err));
  L = tracking_learned(tr, 0);
  CHECK(L->on && L->windows == on_l.windows && L->rate_factor == on_l.rate_factor);
  pipe_destroy(p);
  gsl_rng_free(r);
  tracking_destroy(tr);
  teardown();
}

TEST_CASE(every_reject_reason_and_rejects_change_nothing)
{
  setup(3.0, -2.0, 1.2);
  fp_error_t err;
  tracking_t *a = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  tracking_t *b = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  gsl_rng *ra = gsl_rng_alloc(gsl_rng_mt19937), *rb = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(ra, 3);
  gsl_rng_set(rb, 3);
  int stop = truth_n / 2;
  /* the same fixes into both; into a, every kind of bad fix among them */
  for (int k = 0; k < stop; k++) {
    tracking_fix_t f = fix_of(ra, k, 1.0, 0.5);
    tracking_fix_t g = fix_of(rb, k, 1.0, 0.5);
    CHECK(tracking_add_fix(b, &sc, 0, &g, &err) == TRACKING_ACCEPTED);
    CHECK(tracking_add_fix(a, &sc, 0, &f, &err) == TRACKING_ACCEPTED);
    if (k == 100) {
      tracking_fix_t x = f; /* the same instant again */
      CHECK(tracking_add_fix(a, &sc, 0, &x, &err) == TRACKING_STALE);
      x.t_s -= 0.5; /* older */
      CHECK(tracking_add_fix(a, &sc, 0, &x, &err) == TRACKING_STALE);
      x = f;
      x.t_s += 0.5;
      x.y[0] += 1000.0; /* 2 km/s */
      CHECK(tracking_add_fix(a, &sc, 0, &x, &err) == TRACKING_SPEED);
      printf("%s\n", err.msg);
      x.y[0] = f.y[0] + 150.0; /* 300 m/s: possible, but far outside the gate */
      CHECK(tracking_add_fix(a, &sc, 0, &x, &err) == TRACKING_OUTLIER);
      printf("%s\n", err.msg);
      x.y[0] = f.y[0];
      x.y[2] = f.y[2] + 60.0; /* a falling body 60 m higher half a second later */
      CHECK(tracking_add_fix(a, &sc, 0, &x, &err) == TRACKING_CLIMB);
      printf("%s\n", err.msg);
      x.y[2] = NAN;
      CHECK(tracking_add_fix(a, &sc, 0, &x, &err) == TRACKING_BAD_ARG);
      x = f;
      x.t_s += 0.5;
      x.pos_sigma_m = 0.0;
      CHECK(tracking_add_fix(a, &sc, 0, &x, &err) == TRACKING_BAD_ARG);
      CHECK(tracking_add_fix(a, &sc, 9, &x, &err) == TRACKING_BAD_ARG); /* no such body */
    }
  }
  CHECK(tracking_rejected(a, 0) == 7 && tracking_rejected(b, 0) == 0);
  CHECK(tracking_count(a, 0) == tracking_count(b, 0));
  CHECK(strcmp(tracking_reason(TRACKING_OUTLIER), "track_outlier") == 0);
  CHECK(tracking_reason(TRACKING_ACCEPTED) == NULL);
  pipe_request_t qa = pipe_request_from_mission(&mis), qb = qa;
  CHECK_OK(tracking_fill_request(a, &sc, &mis, 0, &qa, &err));
  CHECK_OK(tracking_fill_request(b, &sc, &mis, 0, &qb, &err));
  const tracking_learned_t *la = tracking_learned(a, 0), *lb = tracking_learned(b, 0);
  /* never learned from: what was learned is the same to the bit */
  CHECK(la->windows == lb->windows && la->rate_factor == lb->rate_factor &&
        la->wind_east_mps == lb->wind_east_mps && la->wind_ratio == lb->wind_ratio);
  CHECK(la->fixes_rejected == 7 && lb->fixes_rejected == 0);
  /* a track that has moved (5 outliers in a row, the same offset): the
   * sixth restarts the history from itself */
  tracking_fix_t base = *tracking_last(a, 0);
  for (int i = 0; i < 6; i++) {
    tracking_fix_t f = base;
    double dt = 0.2 * (i + 1); /* 100 m off: possible speeds, beyond the gate */
    for (int j = 0; j < 3; j++)
      f.y[j] += base.y[3 + j] * dt;
    f.y[1] += 100.0;
    f.t_s += dt;
    tracking_verdict_t v = tracking_add_fix(a, &sc, 0, &f, &err);
    CHECK(v == (i < 5 ? TRACKING_OUTLIER : TRACKING_ACCEPTED));
  }
  CHECK(tracking_count(a, 0) == 1);
  /* a new deployment: back to the prior */
  tracking_reset(a);
  CHECK(tracking_last(a, 0) == NULL && !tracking_learned(a, 0)->on);
  CHECK(tracking_fill_request(a, &sc, &mis, 0, &qa, &err) == FP_ERR_ARG);
  gsl_rng_free(ra);
  gsl_rng_free(rb);
  tracking_destroy(a);
  tracking_destroy(b);
  teardown();
}

TEST_CASE(a_gap_is_never_spanned_and_the_learning_holds)
{
  setup(3.0, -2.0, 1.2);
  fp_error_t err;
  tracking_t *full = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  tracking_t *gap = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 11);
  int stop = truth_n / 2, g0 = stop / 2, g1 = g0 + 90; /* 90 s without fixes */
  for (int k = 0; k < stop; k++) {
    tracking_fix_t f = fix_of(r, k, 2.0, 0.3);
    CHECK(tracking_add_fix(full, &sc, 0, &f, &err) == TRACKING_ACCEPTED);
    if (k < g0 || k >= g1)
      CHECK(tracking_add_fix(gap, &sc, 0, &f, &err) == TRACKING_ACCEPTED);
  }
  pipe_request_t q = pipe_request_from_mission(&mis);
  CHECK_OK(tracking_fill_request(full, &sc, &mis, 0, &q, &err));
  tracking_learned_t lf = *tracking_learned(full, 0);
  CHECK_OK(tracking_fill_request(gap, &sc, &mis, 0, &q, &err));
  const tracking_learned_t *lg = tracking_learned(gap, 0);
  printf("windows %d full, %d with the gap; rate %.3f / %.3f\n", lf.windows, lg->windows,
         lf.rate_factor, lg->rate_factor);
  /* 9 windows of 10 s fall into the gap, the one across it is not formed */
  CHECK(lg->windows == lf.windows - 9 || lg->windows == lf.windows - 10);
  CHECK(lg->fixes_used < lf.fixes_used);
  CHECK(fabs(log(lg->rate_factor) - log(1.2)) <= 3.0 * lg->rate_sigma);
  CHECK(fabs(lg->wind_east_mps - 3.0) <= 3.0 * lg->wind_sigma_mps);
  gsl_rng_free(r);
  tracking_destroy(full);
  tracking_destroy(gap);
  teardown();
}

TEST_CASE(the_prior_posterior_maps_every_sample_to_itself)
{
  unc_learn_t l = { .on = true, .rate_mean = 0.0, .rate_sigma = 0.075,
                    .rate_prior_sigma = 0.075, .mass_kg = 310.0, .wind_ratio = 1.0 };
  traj_sample_t s = { 2.385, 1.07, 0.93, 1.15, -7.5, 0.4, -0.3 }, t = s;
  unc_learn_apply(&l, &t);
  CHECK_NEAR(t.cd_scale, s.cd_scale, 1e-12, "the prior through itself");
  CHECK_NEAR(t.wind_scale, s.wind_scale, 1e-12, "ratio 1");
  CHECK_NEAR(t.wind_dir_deg, s.wind_dir_deg, 1e-10, "ratio 1");
  /* certain posterior: every sample the posterior's factor, the wind its mean */
  l.rate_mean = log(1.2);
  l.rate_sigma = 0.0;
  l.wind_ratio = 0.0;
  t = s;
  unc_learn_apply(&l, &t);
  double k = t.cd_scale * t.rho_scale / (1.0 + t.dmass_kg / l.mass_kg);
  CHECK_NEAR(k, 1.2, 1e-12, "the factor's product");
  CHECK_NEAR(t.wind_scale, 1.0, 1e-12, "no deviation left");
  CHECK_NEAR(t.wind_dir_deg, 0.0, 1e-12, "no deviation left");
  /* ratio 2: the deviation vector doubled */
  l.wind_ratio = 2.0;
  t = s;
  unc_learn_apply(&l, &t);
  double a = s.wind_dir_deg * GEO_DEG, b = t.wind_dir_deg * GEO_DEG;
  CHECK_NEAR(t.wind_scale * cos(b) - 1.0, 2.0 * (s.wind_scale * cos(a) - 1.0), 1e-12, "re");
  CHECK_NEAR(t.wind_scale * sin(b), 2.0 * s.wind_scale * sin(a), 1e-12, "im");
  /* and the sounding model's additive error doubled */
  CHECK_NEAR(t.wind_err_e, 0.8, 1e-12, "ratio 2");
  CHECK_NEAR(t.wind_err_n, -0.6, 1e-12, "ratio 2");
}

TEST_CASE(a_tracked_part_learns_without_the_capsule_mass_factor)
{
  setup(3.0, -2.0, 1.0);
  fp_error_t err;
  /* the drogue (body 2) from its separation in the truth */
  traj_integrator_t *it = traj_integrator_create(1, &err);
  traj_result_t cap;
  CHECK_OK(traj_integrate(it, &sc_truth, 0, 0.0, 1, sc_truth.y0, NULL, &cap, NULL, &err));
  static double tt[400], yy[400][6];
  double t0 = sc_truth.body[2].t_first_s;
  for (int k = 0; k < 400; k++)
    tt[k] = t0 + 1.0 + k;
  traj_times_t tm = { 400, tt, &yy[0][0] };
  traj_result_t dr;
  CHECK_OK(traj_integrate_ex(it, &sc_truth, 2, t0, 1, cap.sep_state[1], NULL, &dr, NULL, &tm,
                             &err));
  traj_integrator_destroy(it);
  tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 5);
  for (int k = 0; k < 400 && !isnan(yy[k][0]); k++) {
    tracking_fix_t f = { .t_s = tt[k], .pos_sigma_m = 5.0, .vel_sigma_mps = 0.5 };
    for (int j = 0; j < 6; j++)
      f.y[j] = yy[k][j] + gsl_ran_gaussian(r, j < 3 ? 5.0 : 0.5);
    CHECK(tracking_add_fix(tr, &sc, 2, &f, &err) == TRACKING_ACCEPTED);
  }
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.samples = 100;
  CHECK_OK(tracking_fill_request(tr, &sc, &mis, 2, &rq, &err));
  const tracking_learned_t *L = tracking_learned(tr, 2);
  printf("drogue: %d windows, rate %.3f (sigma %.3f, prior %.3f)\n", L->windows,
         L->rate_factor, L->rate_sigma, L->rate_prior_sigma);
  /* the prior: drag and density only (the mass factor is the capsule's) */
  double sd = mis.three_sigma[MF_DRAG_COEFF] / 3.0, sr = mis.three_sigma[MF_DENSITY] / 3.0;
  CHECK_NEAR(L->rate_prior_sigma, sqrt(sd * sd + sr * sr), 1e-12, "no mass term");
  CHECK(rq.learn.on && rq.learn.mass_kg == 0.0 && L->windows > 5);
  CHECK(fabs(log(L->rate_factor)) <= 3.0 * L->rate_sigma); /* the truth's drag is the model's */
  /* and the part's pipeline computes: every sample lands */
  pipe_t *p = pipe_create(&sc, &mis, rq.samples, 2, &err);
  const pipe_result_t *res;
  CHECK(p != NULL);
  CHECK_OK(pipe_compute(p, &rq, &res, &err));
  CHECK(res->body[2].computed && isfinite(res->body[2].exp_land_east_m));
  pipe_destroy(p);
  gsl_rng_free(r);
  tracking_destroy(tr);
  teardown();
}

/* Level k of a profile set to the wind (e, n) m/s at alt_msl_m (no thermo). */
static void set_level(wind_profile_t *p, size_t k, double alt_msl_m, double e, double n)
{
  p->level[k].alt_msl_m = alt_msl_m;
  p->level[k].speed_mps = hypot(e, n);
  p->level[k].dir_from_deg = fmod(atan2(-e, -n) / GEO_DEG + 360.0, 360.0);
  p->level[k].temp_k = NAN;
  p->level[k].pressure_pa = NAN;
}

/* A well-mixed layer (docs/model.md, "The mixed layer"): the sounding
 * sheared linearly in the lowest D = 1,000 m (by (-6, +3) m/s from its
 * value at D to the surface), the truth uniform there at the sounding's
 * layer mean (its value at D / 2, the profile being linear) plus (3, -1.5)
 * m/s (the value at D: the truth well mixed, the wind at the layer's top
 * carried to the surface), the same as the sounding above.  With a layer of that depth, no
 * shear kept (f = 0), one error for the layer (w = 1) and none shared with
 * the error above (k = 0), exact fixes to half the layer's depth teach the
 * error below the body as the truth minus the sounding at every height;
 * without the layer (the fitted Matern alone) the learned error near the
 * surface stays far from it. */
TEST_CASE(the_mixed_layer_carries_the_wind_seen_in_it_to_the_surface)
{
  fp_error_t err;
  if (mission_load_builtin(&mis, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
  /* the truth's layer wind continuous with the wind above (a jump would
   * leave the body's velocity lagging the wind over the first window) */
  const double D = 1000.0, off_e = 3.0, off_n = -1.5;
  double site = mis.site.altitude_m, top_e, top_n;
  wind_at(&mis.wind, site + D, &top_e, &top_n);
  /* the sounding: below D every 50 m, then the built-in levels above */
  wind_profile_t snd = mis.wind, tru = mis.wind;
  size_t n = 0;
  for (int i = 0; i * 50.0 < D; i++, n++) {
    double h = i * 50.0, u = 1.0 - h / D;
    set_level(&snd, n, site + h, top_e - 6.0 * u, top_n + 3.0 * u);
    set_level(&tru, n, site + h, top_e - 3.0 + off_e, top_n + 1.5 + off_n);
  }
  set_level(&snd, n, site + D - 1.0, top_e - 6.0 / D, top_n + 3.0 / D);
  set_level(&tru, n, site + D - 1.0, top_e - 3.0 + off_e, top_n + 1.5 + off_n);
  n++;
  set_level(&snd, n, site + D, top_e, top_n);
  set_level(&tru, n, site + D, top_e, top_n);
  n++;
  for (size_t k = 0; k < mis.wind.n; k++)
    if (mis.wind.level[k].alt_msl_m > site + D && n < WIND_MAX_LEVELS) {
      snd.level[n] = tru.level[n] = mis.wind.level[k];
      n++;
    }
  snd.n = tru.n = n;
  snd.has_thermo = tru.has_thermo = false;
  mis.wind = snd;
  mis_truth = mis;
  mis_truth.wind = tru;
  make_truth(1.0);
  int stop = 0;
  while (stop < truth_n && traj_height_agl(&sc, truth_y[stop]) > 0.5 * D)
    stop++;
  CHECK(stop > 0 && stop < truth_n);
  wind_error_model_t layer = wind_error_default, none = wind_error_default;
  layer.ml_depth_m = D;
  layer.ml_shear_factor = 0.0;
  layer.ml_common = 1.0;
  layer.ml_coupling = 0.0;
  none.ml_depth_m = 0.0;
  CHECK_OK(wind_error_validate(&layer, "test", &err));
  double worst_layer = 0.0, worst_none = INFINITY;
  /* without the layer first: the layer's pass damps the scenario's table */
  for (int it = 0; it < 2; it++) {
    int pass = 1 - it;
    /* the sounding model's learner (s->wind_err_model): the scenario's air
     * table holds no error column here, so the prior sigma is the floor;
     * with the layer, the table's wind there is the prior's mean (f = 0:
     * the sounding's mean over the layer) */
    sc.wind_err_model = pass == 0 ? &layer : &none;
    sc.wind_err_k = 1.0;
    if (pass == 0)
      traj_air_set_mixed_layer(&sc.air, &layer, site);
    tracking_t *tr = tracking_create(TRACKING_DEFAULT_CAPACITY, &err);
    CHECK(tr != NULL);
    pipe_request_t rq = learn_exact(tr, stop);
    double h_now = traj_height_agl(&sc, tracking_last(tr, 0)->y);
    int checked = 0;
    for (size_t g = 0; g < rq.learn.n_wind; g++) {
      double h = rq.learn.wind_h_agl_m[g], se, sn;
      if (h > h_now - 100.0)
        continue;
      wind_at(&snd, site + h, &se, &sn);
      /* the truth minus the sounding: independent of the model; the
       * learned error is on top of the prior's mean, which with the layer
       * is the sounding's mean over it, (top - 3, top + 1.5) */
      double xe = top_e - 3.0 + off_e - se, xn = top_n + 1.5 + off_n - sn;
      double air[TRAJ_AIR_COLS];
      traj_air_at(&sc.air, site + h, air);
      if (pass == 0)
        CHECK(fabs(air[1] - (top_e - 3.0)) < 0.02 && fabs(air[2] - (top_n + 1.5)) < 0.02);
      double le = rq.learn.wind_east_mps[g] + air[1] - se,
             ln = rq.learn.wind_north_mps[g] + air[2] - sn;
      double d = hypot(le - xe, ln - xn);
      printf("%s: %5.0f m: learned (%6.3f, %6.3f), truth - sounding (%6.3f, %6.3f)\n",
             pass == 0 ? "layer" : "none ", h, le, ln, xe, xn);
      if (pass == 0) {
        CHECK(d < 0.1 + 0.05 * hypot(xe, xn));
        worst_layer = fmax(worst_layer, d);
      } else if (h < 0.25 * D) {
        worst_none = fmin(worst_none, d);
      }
      checked++;
    }
    CHECK(checked >= 8);
    tracking_destroy(tr);
  }
  printf("worst miss with the layer %.3f m/s; nearest without it below %.0f m: %.3f m/s\n",
         worst_layer, 0.25 * D, worst_none);
  /* without the layer the error near the surface is far off (the
   * sounding's shear there not taken out) */
  CHECK(worst_none > 1.0);
  teardown();
}

/*
 * What is learned changes only with information (issues 18, 19; docs/model.md,
 * "Why the boundary moves between pipelines"): between two windows the
 * learned state (the windows' posterior) is the same.  The learned wind
 * ratio is R = sqrt(N / D) over the remaining fall [0, h], N = int_0^h w v,
 * D = int_0^h w s^2 (w = sqrt(rho), the time spent at a height; s the
 * prior sigma; v the posterior variance, never above the inflated prior
 * lam s^2); evaluated from the body's height h it moves, the windows the
 * same, by d ln R / dh = (w v / N - w s^2 / D) / 2 and, v lying in
 * [0, lam s^2] and N = R^2 D, by at most
 *   |d ln R| <= dh / 2 * w(h) s(h)^2 / D(h) * max(1, lam / R^2),
 * w, s and D computed here from the sounding and the paper's factors with
 * a 1 m midpoint rule (independent of the learner's grid): 0.1-0.8 % for
 * the body 4-18 m lower at 2 km, each step of a rise of 3-4 % per window
 * that the next window takes back.  Evaluated from where the windows end
 * (the information), the ratio must stay the same between windows (to
 * 1e-12: the body within a window of the newest one, the track without
 * gaps) and within that bound in any case; a new window, information,
 * moves it beyond twice its fall's bound at some steps.  After a gap of
 * 40 s (TRACKING_WINDOW_MAX_S past the newest window) the fall is the
 * body's again: the same windows farther above it, the ratio wider.
 */
static double ws2_at(double h)
{
  double air[TRAJ_AIR_COLS];
  traj_air_at(&sc.air, h + sc.site_alt_msl_m, air);
  double s = paper_wind_sigma(&mis, air[1], air[2]);
  return sqrt(air[0]) * s * s;
}

TEST_CASE(the_learned_wind_ratio_moves_with_information_not_with_the_body)
{
  fp_error_t err;
  double dir, phase;
  gsl_rng *r;
  int k0;
  tracking_t *tr = tracked_from_start(5, &k0, &r, &dir, &phase, &err);
  double prev_ratio = NAN, prev_h = NAN, worst = 0.0, worst_same = 0.0, worst_new = 0.0;
  int prev_win = -1, same = 0, beyond_new = 0, added = 0;
  for (int k = k0; k < truth_n - 30; k++) {
    CHECK(feed(tr, r, k, k + 1, dir, phase) == 1);
    pipe_request_t rq = pipe_request_from_mission(&mis);
    CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &rq, &err));
    const tracking_learned_t *L = tracking_learned(tr, 0);
    CHECK(rq.learn.wind_ratio == L->wind_ratio);
    double h = traj_height_agl(&sc, tracking_last(tr, 0)->y);
    if (prev_win >= 0 && h < prev_h && h > 200.0) {
      double D = 0.0;
      for (double z = 0.5; z < h; z += 1.0)
        D += ws2_at(z);
      double lam = L->wind_inflation, R = L->wind_ratio;
      double bound = 0.5 * (prev_h - h) * ws2_at(h) / D * fmax(1.0, lam / (R * R));
      double step = fabs(log(R / prev_ratio));
      if (L->windows == prev_win) {
        worst = fmax(worst, step / bound);
        worst_same = fmax(worst_same, step);
        CHECK(step <= bound);
        CHECK(step <= 1e-12);
        same++;
      } else {
        worst_new = fmax(worst_new, step / bound);
        beyond_new += step > 2.0 * bound;
        added++;
      }
    }
    prev_ratio = L->wind_ratio;
    prev_h = h;
    prev_win = L->windows;
  }
  printf("%d re-predictions between windows: largest |d ln R| %.2g (%.2f of its bound); %d "
         "new windows, %d beyond twice the bound (largest %.1f)\n",
         same, worst_same, worst, added, beyond_new, worst_new);
  CHECK(same > 100 && added > 10);
  CHECK(beyond_new > 0);
  /* a gap of 40 s (no window formed across it): the information lies far
   * above, the remaining fall is the body's again, farther from the
   * windows: the ratio no smaller than before the gap, never narrower */
  gsl_rng_set(r, 5);
  tracking_reset(tr);
  int stop = truth_n / 2;
  CHECK(feed(tr, r, 0, stop, dir, phase) == stop);
  pipe_request_t q = pipe_request_from_mission(&mis);
  CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &q, &err));
  tracking_learned_t before = *tracking_learned(tr, 0);
  CHECK(feed(tr, r, stop + 40, stop + 41, dir, phase) == 1);
  CHECK_OK(tracking_fill_request(tr, &sc, &mis, 0, &q, &err));
  const tracking_learned_t *after = tracking_learned(tr, 0);
  printf("a 40 s gap: %d windows, ratio %.4f -> %.4f\n", after->windows, before.wind_ratio,
         after->wind_ratio);
  CHECK(after->windows == before.windows);
  CHECK(after->wind_ratio > before.wind_ratio * (1.0 + 1e-6));
  gsl_rng_free(r);
  tracking_destroy(tr);
  teardown();
}
