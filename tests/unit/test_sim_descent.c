/*
 * The simulated tracked descent (traj/sim_descent.h) against expectations
 * that do not come from its own code: its fixes are 1 Hz whole seconds
 * while the body is in the air (a part after its separation, none after
 * the landing: the last one near the ground, the first part's fix beside
 * the capsule's), the same options give the same fixes to the bit, two
 * seeds' fixes differ by the noise alone (the truth cancels: sqrt(2)
 * sigma per component), and every bad option is refused.
 */
#include "harness.h"

#include <stdlib.h>
#include <string.h>

#include "traj/model.h"
#include "traj/sim_descent.h"

static mission_t mis;
static traj_scenario_t sc;

static void setup(void)
{
  fp_error_t err;
  CHECK_OK(traj_scenario_load(NULL, &mis, &sc, &err));
}

/* All fixes of one simulated track into f (at most cap); their count. */
static int track(const sim_descent_opts_t *o, tracking_fix_t *f, int cap)
{
  fp_error_t err;
  sim_descent_t *sd = sim_descent_create(&sc, &mis, o, &err);
  CHECK(sd != NULL);
  if (!sd)
    return 0;
  int n = 0;
  while (n < cap && sim_descent_next(sd, &f[n]))
    n++;
  /* the end stays the end and leaves the fix alone */
  tracking_fix_t g = { .t_s = -7.25 };
  CHECK(n < cap && !sim_descent_next(sd, &g) && g.t_s == -7.25);
  sim_descent_destroy(sd);
  return n;
}

enum { CAP = 4000 };
static tracking_fix_t fa[CAP], fb[CAP];

TEST_CASE(the_capsule_is_fixed_every_second_until_it_lands)
{
  setup();
  sim_descent_opts_t o = { .body = 0, .last_s = 3600, .pos_sigma_m = 1e-6,
                           .vel_sigma_mps = 1e-6, .seed = 3 };
  int n = track(&o, fa, CAP);
  /* the default mission's capsule lands after ~535 s (docs/model.md) */
  CHECK(n > 400 && n < 800);
  for (int i = 0; i < n; i++) {
    CHECK(fa[i].t_s == (double)(i + 1));
    CHECK(fa[i].pos_sigma_m == 1e-6 && fa[i].vel_sigma_mps == 1e-6);
  }
  /* falling all the way; the last fix within one second's fall of the site
   * (the capsule's descent rate under its main canopy: well below 30 m/s) */
  double h_last = traj_height_agl(&sc, fa[n - 1].y), h = traj_height_agl(&sc, fa[0].y);
  CHECK(h_last >= -1e-3 && h_last < 30.0);
  CHECK(h > 5000.0);
  for (int i = 1; i < n; i++) {
    double hi = traj_height_agl(&sc, fa[i].y);
    CHECK(hi < h);
    h = hi;
  }
  sim_descent_destroy(NULL);
  traj_scenario_destroy(&sc);
}

TEST_CASE(a_part_is_fixed_only_after_its_separation_beside_the_capsule)
{
  setup();
  CHECK(sc.n_bodies >= 2);
  double tf = sc.body[1].t_first_s;
  sim_descent_opts_t o = { .body = 1, .last_s = 3600, .pos_sigma_m = 1e-6,
                           .vel_sigma_mps = 1e-6, .seed = 3 };
  int n = track(&o, fb, CAP);
  CHECK(n > 0);
  CHECK(fb[0].t_s > tf && fb[0].t_s <= floor(tf) + 1.0);
  for (int i = 1; i < n; i++)
    CHECK(fb[i].t_s == fb[i - 1].t_s + 1.0);
  /* the part left the capsule less than a second before its first fix:
   * within a second's relative motion of the capsule at that time (the
   * velocities differ by tens of m/s at most) */
  o.body = 0;
  int nc = track(&o, fa, CAP);
  int k = (int)fb[0].t_s - 1;
  CHECK(k >= 0 && k < nc && fa[k].t_s == fb[0].t_s);
  if (k >= 0 && k < nc) {
    double d = hypot(hypot(fb[0].y[0] - fa[k].y[0], fb[0].y[1] - fa[k].y[1]),
                     fb[0].y[2] - fa[k].y[2]);
    CHECK(d < 100.0);
  }
  traj_scenario_destroy(&sc);
}

TEST_CASE(the_same_options_give_the_same_fixes_and_seeds_differ_by_the_noise)
{
  setup();
  const double sp = 7.5, sv = 0.35;
  sim_descent_opts_t o = { .body = 0, .last_s = 400, .pos_sigma_m = sp, .vel_sigma_mps = sv,
                           .seed = 1 };
  int n = track(&o, fa, CAP);
  static tracking_fix_t fc[CAP];
  CHECK(track(&o, fc, CAP) == n && n == 400);
  CHECK(memcmp(fa, fc, (size_t)n * sizeof *fa) == 0);
  o.seed = 2;
  CHECK(track(&o, fb, CAP) == n);
  /* fa - fb = two independent noises: mean 0, sd sqrt(2) sigma; with 3 n =
   * 1200 deviates per kind the sample sd is within 10 % of it (its
   * relative standard error is 1 / sqrt(2 * 1200) = 2 %: 5 of them) and
   * the mean within 5 standard errors */
  double s1[2] = { 0 }, s2[2] = { 0 };
  for (int i = 0; i < n; i++) {
    CHECK(fa[i].t_s == fb[i].t_s);
    for (int j = 0; j < 6; j++) {
      double d = fa[i].y[j] - fb[i].y[j];
      s1[j >= 3] += d;
      s2[j >= 3] += d * d;
    }
  }
  const double m = 3.0 * n, sig[2] = { sp, sv };
  for (int c = 0; c < 2; c++) {
    double mean = s1[c] / m, sd = sqrt(s2[c] / m - mean * mean), want = sqrt(2.0) * sig[c];
    CHECK_NEAR(mean, 0.0, 5.0 * want / sqrt(m), "5 standard errors of the mean");
    CHECK_NEAR(sd, want, 0.1 * want, "5 relative standard errors of the sd");
  }
  traj_scenario_destroy(&sc);
}

TEST_CASE(bad_options_are_refused)
{
  setup();
  fp_error_t err;
  const sim_descent_opts_t good = { .body = 0, .last_s = 30, .pos_sigma_m = 10.0,
                                    .vel_sigma_mps = 0.5, .seed = 1 };
  sim_descent_opts_t o = good;
  o.body = sc.n_bodies;
  CHECK(sim_descent_create(&sc, &mis, &o, &err) == NULL && err.code == FP_ERR_ARG);
  CHECK(strstr(err.msg, "body") != NULL);
  o = good;
  o.body = -1;
  CHECK(sim_descent_create(&sc, &mis, &o, &err) == NULL && err.code == FP_ERR_ARG);
  o = good;
  o.last_s = 0;
  CHECK(sim_descent_create(&sc, &mis, &o, &err) == NULL && err.code == FP_ERR_RANGE);
  CHECK(strstr(err.msg, "last_s") != NULL);
  o = good;
  o.pos_sigma_m = 0.0;
  CHECK(sim_descent_create(&sc, &mis, &o, &err) == NULL && err.code == FP_ERR_RANGE);
  o = good;
  o.vel_sigma_mps = NAN;
  CHECK(sim_descent_create(&sc, &mis, &o, &err) == NULL && err.code == FP_ERR_RANGE);
  CHECK(strstr(err.msg, "sigma") != NULL);
  CHECK(sim_descent_create(&sc, &mis, NULL, &err) == NULL && err.code == FP_ERR_ARG);
  sim_descent_t *sd = sim_descent_create(&sc, &mis, &good, &err);
  CHECK(sd != NULL);
  sim_descent_destroy(sd);
  traj_scenario_destroy(&sc);
}
