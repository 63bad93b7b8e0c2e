/*
 * The safe-airspace decision flow (Zou 2024 Fig. 3) on hand-made pipelines
 * with known answers: every branch, the escape heading, interpolation,
 * heights above the top and below the site, passed and unreached levels,
 * and every kind of "no data": the broken inputs found in review (a NaN safe
 * time, passed levels next to reached ones, samples from the future) among
 * them.
 */
#include "harness.h"

#include <stdint.h>
#include <string.h>

#include "fp/geodesy.h"
#include "geo_point.h"
#include "fp/limits.h"
#include "safety/safety.h"
#include "test_pipeview.h"

static const double O_LAT = 42.0, O_LON = 111.0, SITE = 1000.0, T0 = 1.8e9;

static pv_level_t reached(double h, double r, double safe, double e, double n)
{
  pv_level_t l = { .h_agl_m = h, .state = PV_LEVEL_REACHED, .radius_m = r, .safe_time_s = safe,
                   .earliest_time_s = safe - 100.0, .east_m = e, .north_m = n,
                   .passed_time_s = NAN };
  return l;
}

static pv_level_t passed(double h, double t)
{
  pv_level_t l = { .h_agl_m = h, .state = PV_LEVEL_PASSED, .radius_m = NAN,
                   .safe_time_s = NAN, .earliest_time_s = NAN, .east_m = NAN, .north_m = NAN,
                   .passed_time_s = t };
  return l;
}

static pv_level_t unreached(double h)
{
  pv_level_t l = { .h_agl_m = h, .state = PV_LEVEL_NOT_REACHED, .radius_m = NAN,
                   .safe_time_s = NAN, .earliest_time_s = NAN, .east_m = NAN, .north_m = NAN,
                   .passed_time_s = NAN };
  return l;
}

/* Levels 0, 1, 2 km: radius 3, 2, 1 km; safe 600, 400, 200 s; expected
 * position 5, 3, 1 km east; a 3 km level no trajectory reaches. */
static void make(pv_pipeline_t *p, const char *body)
{
  memset(p, 0, sizeof *p);
  test_pv_ok(p, body, T0, T0 + 50.0, O_LAT, O_LON, SITE);
  p->exp_land_east_m = 5000.0;
  p->exp_land_time_s = p->latest_land_time_s = 600.0;
  p->n = 4;
  for (int k = 0; k < 3; k++)
    p->level[k] = reached(1000.0 * k, 3000.0 - 1000.0 * k, 600.0 - 200.0 * k,
                          5000.0 - 2000.0 * k, 0.0);
  p->level[3] = unreached(3000.0);
}

/* A helicopter at ENU (e, n) of the pipeline frame, h above the site, at
 * t seconds after the time origin. */
static safety_heli_t heli(double e, double n, double h, double t)
{
  safety_heli_t s = { T0 + t, 0, 0, 0 };
  test_geo_point(O_LAT, O_LON, SITE, e, n, h, &s.lat_deg, &s.lon_deg, &s.alt_m);
  return s;
}

static const char *const one[] = { "capsule" };

/* The decision on a process clock at the sample's time, or just after the
 * pipeline's newest input when the sample is older. */
static safety_advisory_t check1(const pv_pipeline_t *p, safety_heli_t h)
{
  const pv_pipeline_t *ps[1] = { p };
  safety_clock_t clk = { fmax(h.t_utc_s, T0 + 60.0), 1000.0, 5.0 }; /* staleness: own case */
  safety_advisory_t a;
  safety_check(&h, one, 1, ps, &clk, NULL, &a);
  return a;
}

TEST_CASE(time_check_space_check_and_escape)
{
  static pv_pipeline_t p;
  make(&p, "capsule");
  /* At 1.5 km: radius 1.5 km, expected 2 km east, safe time 400 s (the
   * later of the two levels around it). */
  safety_advisory_t a = check1(&p, heli(2500.0, 0.0, 1500.0, 60.0));
  CHECK(a.overall == SAFETY_AT_RISK && a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].h_agl_m, 1500.0, 1e-3, "constructed height");
  CHECK_NEAR(a.body[0].radius_m, 1500.0, 1e-9, "linear between 2 and 1 km");
  CHECK_NEAR(a.body[0].distance_m, 500.0, 1e-3, "2.5 km vs 2 km east");
  CHECK_NEAR(a.body[0].escape_heading_deg, 90.0, 1e-6, "away from the body: east");
  CHECK_NEAR(a.body[0].time_until_safe_s, 340.0, 1e-9, "400 s - 60 s");
  /* West of the expected position: escape west. */
  a = check1(&p, heli(1000.0, 0.0, 1500.0, 60.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].escape_heading_deg, 270.0, 1e-6, "away: west");
  /* South-east: heading 135. */
  a = check1(&p, heli(2000.0 + 300.0, -300.0, 1500.0, 60.0));
  CHECK_NEAR(a.body[0].escape_heading_deg, 135.0, 1e-6, "away: south-east");
  /* Outside the radius: safe by distance, with the margin. */
  a = check1(&p, heli(2000.0, 2000.0, 1500.0, 60.0));
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  CHECK_NEAR(a.body[0].margin_m, 500.0, 1e-3, "2 km from the centre, radius 1.5 km");
  CHECK(isnan(a.body[0].escape_heading_deg));
  /* After the safe time: safe by time, wherever it is. */
  a = check1(&p, heli(2000.0, 0.0, 1500.0, 401.0));
  CHECK(a.overall == SAFETY_SAFE_BY_TIME && a.body[0].time_until_safe_s == 0.0);
  /* Exactly on the expected position: at risk, a defined heading. */
  a = check1(&p, heli(2000.0, 0.0, 1500.0, 10.0));
  if (!(a.body[0].verdict == SAFETY_AT_RISK && a.body[0].escape_heading_deg >= 0.0))
    harness_fail(__FILE__, __LINE__, "%s: %s, heading %g", safety_verdict_name(a.overall),
                 a.body[0].reason, a.body[0].escape_heading_deg);
}

TEST_CASE(above_the_top_and_below_the_site)
{
  static pv_pipeline_t p;
  make(&p, "capsule");
  /* Between the 2 km level and the unreached 3 km one: the 2 km level's
   * values (safe 200 s, radius 1 km at 1 km east). */
  safety_advisory_t a = check1(&p, heli(1000.0, 500.0, 2500.0, 100.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].radius_m, 1000.0, 0.0, "the reached level's");
  a = check1(&p, heli(1000.0, 500.0, 2500.0, 201.0));
  CHECK(a.body[0].verdict == SAFETY_SAFE_BY_TIME);
  /* Above the unreached top: the body is never there. */
  a = check1(&p, heli(1000.0, 500.0, 4000.0, 100.0));
  CHECK(a.body[0].verdict == SAFETY_SAFE_BY_TIME && strstr(a.body[0].reason, "no trajectory"));
  /* A pipeline that stops at a reached level says nothing above it
   * (review item 10: judged with the top level's values before). */
  p.n = 3;
  a = check1(&p, heli(1000.0, 500.0, 2500.0, 100.0));
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "stops below"));
  /* Below the site: the ground level (radius 3 km at 5 km east, safe 600 s). */
  a = check1(&p, heli(5000.0, 2900.0, -50.0, 500.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].radius_m, 3000.0, 0.0, "ground level");
}

TEST_CASE(unreached_levels_are_safe_by_time)
{
  static pv_pipeline_t p;
  make(&p, "drogue");
  p.level[2] = unreached(2000.0); /* no trajectory at 2 km (above its release) */
  safety_advisory_t a = check1(&p, heli(1000.0, 0.0, 2100.0, 10.0));
  CHECK(a.body[0].verdict == SAFETY_SAFE_BY_TIME); /* the body is never up there */
  /* between a reached and an unreached level: the reached one's values */
  a = check1(&p, heli(3000.0, 0.0, 1500.0, 10.0));
  if (a.body[0].verdict != SAFETY_AT_RISK)
    harness_fail(__FILE__, __LINE__, "%s", a.body[0].reason);
  CHECK_NEAR(a.body[0].radius_m, 2000.0, 0.0, "the 1 km level's radius, not a blend");
}

/* Review item 2: a tracked capsule has passed the levels above it.  Next to
 * a reached level the decision used to blend toward NaN positions and call
 * everybody at risk with a NaN heading, 36 km away too. */
TEST_CASE(passed_levels_say_when_and_never_poison_their_neighbours)
{
  static pv_pipeline_t p;
  make(&p, "capsule");
  p.level[2] = passed(2000.0, 180.0);
  p.level[3] = passed(3000.0, 120.0);
  /* Far away between the reached 1 km and the passed 2 km level: safe by
   * distance on the 1 km level's circle (2 km radius, 3 km east). */
  safety_advisory_t a = check1(&p, heli(-33000.0, 0.0, 1900.0, 150.0));
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  CHECK_NEAR(a.body[0].radius_m, 2000.0, 0.0, "the reached neighbour's");
  CHECK(isfinite(a.body[0].distance_m));
  /* On it: at risk, with a finite heading. */
  a = check1(&p, heli(3500.0, 0.0, 1900.0, 150.0));
  CHECK(a.overall == SAFETY_AT_RISK && isfinite(a.body[0].escape_heading_deg));
  /* Between two passed levels: safe by time since the later passage, and
   * the reason says when (review item 3). */
  a = check1(&p, heli(1000.0, 0.0, 2500.0, 190.0));
  CHECK(a.overall == SAFETY_SAFE_BY_TIME && strstr(a.body[0].reason, "at 180.0 s"));
  /* A sample from before the passage: the pipeline cannot say where the
   * body was then. */
  a = check1(&p, heli(1000.0, 0.0, 2500.0, 170.0));
  CHECK(a.overall == SAFETY_NO_DATA);
}

/* The demo's end: the capsule landed, its tracks stopped, its last pipeline
 * went stale and every helicopter got NO DATA for ever.  A passage stays
 * true however old: a stale pipeline still says "passed" where the body
 * has passed, and nothing else (no radius, no safe time from it). */
TEST_CASE(a_stale_pipeline_still_says_passed_and_nothing_else)
{
  static pv_pipeline_t p;
  make(&p, "capsule");
  p.level[1] = passed(1000.0, 400.0);
  p.level[2] = passed(2000.0, 300.0);
  p.level[3] = passed(3000.0, 200.0);
  const pv_pipeline_t *ps[1] = { &p };
  safety_clock_t stale = { p.valid_from_utc_s + 5000.0, 1000.0, 5.0 };
  safety_heli_t above = heli(5000.0, 0.0, 1500.0, 4000.0); /* between two passed levels */
  safety_advisory_t a;
  safety_check(&above, one, 1, ps, &stale, NULL, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_TIME && strstr(a.body[0].reason, "at 400.0 s"));
  /* below the lowest passed level the 0 m level is REACHED: a prediction,
   * which goes stale */
  safety_heli_t low = heli(50000.0, 0.0, 500.0, 4000.0);
  safety_check(&low, one, 1, ps, &stale, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "stale"));
  /* nor does age excuse anything else: a failed or unanchored pipeline */
  p.status = PV_PIPE_FAILED;
  safety_check(&above, one, 1, ps, &stale, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "failed"));
  p.status = PV_PIPE_OK;
  p.t_origin_utc_s = NAN;
  safety_check(&above, one, 1, ps, &stale, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA);
}

/* Review item 1: a level with a finite radius and a NaN safe time told a
 * helicopter on the expected position "safe by time". */
TEST_CASE(bad_values_at_the_height_are_no_data)
{
  static pv_pipeline_t p;
  safety_heli_t on = heli(3000.0, 0.0, 1000.0, 60.0);
  double *fields[] = { &p.level[1].safe_time_s, &p.level[1].earliest_time_s,
                       &p.level[1].radius_m, &p.level[1].east_m, &p.level[1].north_m };
  double bad[] = { NAN, INFINITY, -INFINITY, 1e300 };
  for (size_t f = 0; f < sizeof fields / sizeof fields[0]; f++)
    for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
      make(&p, "capsule");
      *fields[f] = bad[b];
      safety_advisory_t a = check1(&p, on);
      if (a.overall != SAFETY_NO_DATA)
        harness_fail(__FILE__, __LINE__, "field %zu = %g: %s (%s)", f, bad[b],
                     safety_verdict_name(a.overall), a.body[0].reason);
    }
  /* safe before earliest, a negative radius, an unknown state */
  make(&p, "capsule");
  p.level[1].earliest_time_s = p.level[1].safe_time_s + 1.0;
  CHECK(check1(&p, on).overall == SAFETY_NO_DATA);
  make(&p, "capsule");
  p.level[1].radius_m = -1.0;
  CHECK(check1(&p, on).overall == SAFETY_NO_DATA);
  make(&p, "capsule");
  p.level[1].state = (pv_level_state_t)7;
  CHECK(check1(&p, on).overall == SAFETY_NO_DATA);
  /* a passed level without a finite time */
  make(&p, "capsule");
  p.level[1] = passed(1000.0, NAN);
  CHECK(check1(&p, on).overall == SAFETY_NO_DATA);
  /* heights out of order around the helicopter */
  make(&p, "capsule");
  p.level[1].h_agl_m = 2500.0;
  CHECK(check1(&p, heli(3000.0, 0.0, 1800.0, 60.0)).overall == SAFETY_NO_DATA);
}

TEST_CASE(missing_stale_future_failed_unanchored_never_safe)
{
  static pv_pipeline_t p;
  make(&p, "capsule");
  safety_heli_t far = heli(50000.0, 50000.0, 1500.0, 60.0); /* would be safe by distance */
  CHECK(check1(&p, far).overall == SAFETY_SAFE_BY_DISTANCE);
  CHECK(check1(NULL, far).overall == SAFETY_NO_DATA);
  p.status = PV_PIPE_FAILED;
  CHECK(check1(&p, far).overall == SAFETY_NO_DATA);
  p.status = PV_PIPE_NO_DATA;
  CHECK(check1(&p, far).overall == SAFETY_NO_DATA);
  make(&p, "capsule");
  p.t_origin_utc_s = NAN;
  CHECK(check1(&p, far).overall == SAFETY_NO_DATA);
  make(&p, "capsule");
  /* stale on the process's clock, whatever the sample says */
  const pv_pipeline_t *ps1[1] = { &p };
  safety_clock_t late = { p.valid_from_utc_s + 1000.5, 1000.0, 5.0 };
  safety_advisory_t a;
  safety_check(&far, one, 1, ps1, &late, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "stale"));
  /* a pipeline whose inputs are ahead of the clock */
  safety_clock_t early = { p.valid_from_utc_s - 10.0, 1000.0, 5.0 };
  safety_check(&far, one, 1, ps1, &early, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "future"));
  /* review item 4: a sample an hour ahead of the clock is not judged */
  safety_heli_t ahead = far;
  ahead.t_utc_s += 3600.0;
  safety_clock_t now = { far.t_utc_s, 1000.0, 5.0 };
  safety_check(&ahead, one, 1, ps1, &now, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "future"));
  safety_heli_t bad = far;
  bad.alt_m = NAN;
  CHECK(check1(&p, bad).overall == SAFETY_NO_DATA);
  /* the helicopter altitude rule is the receiving side's (fp/limits.h):
   * a sample the monitor could never receive is not judged either */
  bad.alt_m = FP_HELI_ALT_MAX_M + 1.0;
  CHECK(check1(&p, bad).overall == SAFETY_NO_DATA);
  bad.alt_m = FP_HELI_ALT_MIN_M - 1.0;
  CHECK(check1(&p, bad).overall == SAFETY_NO_DATA);
  bad = far;
  bad.lat_deg = FP_LAT_MAX_DEG + 0.5;
  CHECK(check1(&p, bad).overall == SAFETY_NO_DATA);
  /* Overall: one body without data makes the whole advisory "no data";
   * at risk wins over it; every body safe by time gives safe by time. */
  static pv_pipeline_t q;
  make(&q, "cover");
  const char *const two[] = { "capsule", "cover" };
  const pv_pipeline_t *ps[2] = { &p, NULL };
  safety_clock_t clk = { far.t_utc_s, 1000.0, 5.0 };
  safety_check(&far, two, 2, ps, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && a.body[0].verdict == SAFETY_SAFE_BY_DISTANCE);
  safety_heli_t near = heli(2500.0, 0.0, 1500.0, 60.0);
  safety_check(&near, two, 2, ps, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_AT_RISK);
  ps[1] = &q;
  safety_heli_t after = heli(2500.0, 0.0, 1500.0, 401.0);
  clk.now_utc_s = after.t_utc_s;
  safety_check(&after, two, 2, ps, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_TIME);
  safety_check(&far, two, 0, ps, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA); /* nothing checked is nothing known */
}

/* The make() pipeline with containment radii on its reached levels, as
 * fractions of the level's envelope r: p = 0.9 at 0.5 r (upper bound
 * 0.6 r), p = 0.97 at 0.6 r in [0.55 r, 0.7 r], p = 0.99 at 0.8 r with no
 * upper bound (too few samples). */
static void make_contained(pv_pipeline_t *p)
{
  make(p, "capsule");
  for (int k = 0; k < 3; k++) {
    pv_level_t *l = &p->level[k];
    double r = l->radius_m;
    l->n_contain = 3;
    l->contain[0] = (pv_containment_t){ 0.9, 0.5 * r, PV_BOUND_FORMED, PV_BOUND_FORMED,
                                        0.45 * r, 0.6 * r, 498 };
    l->contain[1] = (pv_containment_t){ 0.97, 0.6 * r, PV_BOUND_FORMED, PV_BOUND_FORMED,
                                        0.55 * r, 0.7 * r, 498 };
    l->contain[2] = (pv_containment_t){ 0.99, 0.8 * r, PV_BOUND_FORMED,
                                        PV_BOUND_TOO_FEW_SAMPLES, 0.75 * r, NAN, 498 };
  }
}

static safety_advisory_t check_def(const pv_pipeline_t *p, safety_heli_t h,
                                   const pv_definition_t *def)
{
  const pv_pipeline_t *ps[1] = { p };
  safety_clock_t clk = { fmax(h.t_utc_s, T0 + 60.0), 1000.0, 5.0 };
  safety_advisory_t a;
  safety_check(&h, one, 1, ps, &clk, def, &a);
  return a;
}

/* Issue 11: the decision uses a stated definition.  At 1.5 km the envelope
 * is 1.5 km about 2 km east; the 0.97 upper bound interpolates as the
 * envelope does, 0.7 x 1.5 km = 1050 m.  A helicopter 1200 m from the
 * expected position lies between the two. */
TEST_CASE(the_definition_moves_the_verdict_the_expected_way)
{
  static pv_pipeline_t p;
  make_contained(&p);
  const pv_definition_t env = { PV_DEF_ENVELOPE, NAN }, c97 = { PV_DEF_CONTAINMENT, 0.97 },
                        c90 = { PV_DEF_CONTAINMENT, 0.9 }, c99 = { PV_DEF_CONTAINMENT, 0.99 },
                        c50 = { PV_DEF_CONTAINMENT, 0.5 };
  safety_heli_t between = heli(2000.0 + 1200.0, 0.0, 1500.0, 60.0);
  safety_advisory_t a = check_def(&p, between, &env);
  CHECK(a.overall == SAFETY_AT_RISK && a.def.kind == PV_DEF_ENVELOPE);
  CHECK_NEAR(a.body[0].radius_m, 1500.0, 1e-9, "envelope, linear between 2 and 1 km");
  /* NULL is the envelope too (the paper's) */
  CHECK(check_def(&p, between, NULL).overall == SAFETY_AT_RISK);
  a = check_def(&p, between, &c97);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE && a.def.kind == PV_DEF_CONTAINMENT &&
        a.def.probability == 0.97);
  CHECK_NEAR(a.body[0].radius_m, 1050.0, 1e-9, "0.7 x (2000 + 1000) / 2: the upper bound, "
             "interpolated as the envelope");
  CHECK_NEAR(a.body[0].margin_m, 150.0, 1e-3, "1200 m - 1050 m");
  /* the conservative end: not the estimate (900 m) nor the lower bound */
  CHECK(a.body[0].radius_m > 0.6 * 1500.0);
  /* a smaller p, a smaller circle: 0.6 x 1.5 km = 900 m */
  a = check_def(&p, heli(2000.0 + 1000.0, 0.0, 1500.0, 60.0), &c90);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  CHECK_NEAR(a.body[0].radius_m, 900.0, 1e-9, "0.6 x 1.5 km");
  CHECK(check_def(&p, heli(2000.0 + 1000.0, 0.0, 1500.0, 60.0), &c97).overall == SAFETY_AT_RISK);
  /* inside the upper bound: at risk under both, the same heading */
  safety_heli_t inside = heli(2000.0 + 800.0, 0.0, 1500.0, 60.0);
  safety_advisory_t ae = check_def(&p, inside, &env), ac = check_def(&p, inside, &c97);
  CHECK(ae.overall == SAFETY_AT_RISK && ac.overall == SAFETY_AT_RISK);
  CHECK_NEAR(ac.body[0].escape_heading_deg, ae.body[0].escape_heading_deg, 0.0, "same centre");
  /* at a level's own height: that level's bound, 0.7 x 2 km */
  a = check_def(&p, heli(3000.0 + 1500.0, 0.0, 1000.0, 60.0), &c97);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  CHECK_NEAR(a.body[0].radius_m, 1400.0, 1e-6, "0.7 x 2 km at 1 km");
  /* the time check is the same under every definition */
  CHECK(check_def(&p, heli(2000.0, 0.0, 1500.0, 401.0), &c97).overall == SAFETY_SAFE_BY_TIME);
  /* between the 2 km level and the unreached 3 km one: the reached one's */
  a = check_def(&p, heli(1000.0 + 600.0, 0.0, 2500.0, 100.0), &c97);
  CHECK(a.overall == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].radius_m, 700.0, 0.0, "0.7 x 1 km of the reached level");

  /* No upper bound at 0.99: no data, saying so and naming p, never the
   * estimate or the envelope in its place. */
  a = check_def(&p, between, &c99);
  CHECK(a.overall == SAFETY_NO_DATA && isnan(a.body[0].radius_m));
  if (!strstr(a.body[0].reason, "upper bound") || !strstr(a.body[0].reason, "p = 0.99"))
    harness_fail(__FILE__, __LINE__, "reason: %s", a.body[0].reason);
  /* even far away, and even where the bound is missing on one level only */
  CHECK(check_def(&p, heli(50000.0, 50000.0, 1500.0, 60.0), &c99).overall == SAFETY_NO_DATA);
  make_contained(&p);
  p.level[2].contain[1].hi_state = PV_BOUND_TOO_FEW_SAMPLES;
  p.level[2].contain[1].radius_hi_m = NAN;
  a = check_def(&p, between, &c97);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "upper bound"));
  /* below that level, where only formed bounds are read: decided */
  CHECK(check_def(&p, heli(3000.0 + 1500.0, 0.0, 1000.0, 60.0), &c97).overall ==
        SAFETY_SAFE_BY_DISTANCE);
  /* a probability the pipeline does not carry, or no radii at all */
  make_contained(&p);
  a = check_def(&p, between, &c50);
  CHECK(a.overall == SAFETY_NO_DATA);
  if (!strstr(a.body[0].reason, "no containment radius") || !strstr(a.body[0].reason, "p = 0.5"))
    harness_fail(__FILE__, __LINE__, "reason: %s", a.body[0].reason);
  make(&p, "capsule");
  CHECK(check_def(&p, between, &c97).overall == SAFETY_NO_DATA);
  CHECK(check_def(&p, between, &env).overall == SAFETY_AT_RISK);
  /* a definition that is not one */
  make_contained(&p);
  const pv_definition_t badp = { PV_DEF_CONTAINMENT, 1.5 }, badk = { (pv_def_kind_t)5, 0.97 };
  CHECK(check_def(&p, between, &badp).overall == SAFETY_NO_DATA);
  CHECK(check_def(&p, between, &badk).overall == SAFETY_NO_DATA);
  /* an invalid radius anywhere (upper bound beyond the envelope) is no
   * data under every definition, as any invalid level */
  p.level[0].contain[1].radius_hi_m = p.level[0].radius_m + 10.0;
  CHECK(check_def(&p, between, &env).overall == SAFETY_NO_DATA);
  CHECK(check_def(&p, between, &c97).overall == SAFETY_NO_DATA);
}

/* ---- Calm verdicts (issue 19 finding 2: heli-2 AT RISK "inside by 8 m",
 * safe by distance, AT RISK "inside by 54 m" within 1.1 s) ---- */

static const safety_release_t REL = { 0.02, 100.0 }; /* the mission's defaults */

/* One sample through the decision and the calm rule. */
static safety_advisory_t calm1(safety_hold_t *h, const pv_pipeline_t *p, safety_heli_t s)
{
  const pv_pipeline_t *ps[1] = { p };
  safety_advisory_t a = check1(p, s);
  safety_calm(h, &REL, ps, NULL, &a);
  return a;
}

TEST_CASE(calm_verdicts_hold_until_the_margin_then_release_there)
{
  static pv_pipeline_t p;
  make(&p, "capsule");
  /* at 1000 m: radius 2000 m about (3000, 0), safe time 400 s; the release
   * margin max(0.02 * 2000, 100) = 100 m */
  CHECK_NEAR(calm_release_margin(&REL, 2000.0), 100.0, 0.0, "the floor");
  CHECK_NEAR(calm_release_margin(&REL, 10000.0), 200.0, 1e-9, "2 % of the radius");
  safety_hold_t h;
  calm_hold_reset(&h);
  /* outside, never held: safe by distance as today */
  safety_advisory_t a = calm1(&h, &p, heli(3000.0, 2010.0, 1000.0, 60.0));
  CHECK(a.body[0].verdict == SAFETY_SAFE_BY_DISTANCE && !a.body[0].held);
  /* inside: at risk; then 10 m and 99 m outside: held at risk, away from
   * the expected position (north), the reason saying so */
  a = calm1(&h, &p, heli(3000.0, 1990.0, 1000.0, 61.0));
  CHECK(a.overall == SAFETY_AT_RISK && !a.body[0].held);
  a = calm1(&h, &p, heli(3000.0, 2010.0, 1000.0, 62.0));
  CHECK(a.overall == SAFETY_AT_RISK && a.body[0].held);
  double hd = a.body[0].escape_heading_deg;
  CHECK_NEAR(fmin(hd, 360.0 - hd), 0.0, 1e-6, "due north of the expected position");
  CHECK(strstr(a.body[0].reason, "held at risk: 10 m outside") &&
        strstr(a.body[0].reason, "released beyond 100 m"));
  CHECK_NEAR(a.body[0].margin_m, 10.0, 0.05, "the distance as measured");
  a = calm1(&h, &p, heli(3000.0, 2099.0, 1000.0, 63.0));
  CHECK(a.overall == SAFETY_AT_RISK && a.body[0].held);
  /* 101 m outside: released; 50 m outside afterwards is safe as today */
  a = calm1(&h, &p, heli(3000.0, 2101.0, 1000.0, 64.0));
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE && !a.body[0].held);
  a = calm1(&h, &p, heli(3000.0, 2050.0, 1000.0, 65.0));
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  /* held, then NO DATA (a sample from the future) keeps it held */
  a = calm1(&h, &p, heli(3000.0, 1000.0, 1000.0, 66.0));
  CHECK(a.overall == SAFETY_AT_RISK);
  {
    const pv_pipeline_t *ps[1] = { &p };
    safety_clock_t clk = { T0 + 60.0, 1000.0, 5.0 };
    safety_heli_t fut = heli(3000.0, 2050.0, 1000.0, 90.0);
    safety_check(&fut, one, 1, ps, &clk, NULL, &a);
    safety_calm(&h, &REL, ps, NULL, &a);
    CHECK(a.overall == SAFETY_NO_DATA);
  }
  a = calm1(&h, &p, heli(3000.0, 2050.0, 1000.0, 67.0));
  CHECK(a.overall == SAFETY_AT_RISK && a.body[0].held);
  /* the safe time comes: released at once */
  a = calm1(&h, &p, heli(3000.0, 2050.0, 1000.0, 401.0));
  CHECK(a.overall == SAFETY_SAFE_BY_TIME);
  CHECK(!h.held[0]);
  /* a new deployment (another time origin) clears what was held */
  a = calm1(&h, &p, heli(3000.0, 1000.0, 1000.0, 70.0));
  CHECK(a.overall == SAFETY_AT_RISK && h.held[0]);
  p.t_origin_utc_s = T0 + 1.0;
  a = calm1(&h, &p, heli(3000.0, 2050.0, 1000.0, 72.0));
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE && !h.held[0]);
  /* margins 0 and 0: today's rule exactly */
  p.t_origin_utc_s = T0;
  safety_release_t off = { 0.0, 0.0 };
  const pv_pipeline_t *ps[1] = { &p };
  a = check1(&p, heli(3000.0, 1000.0, 1000.0, 73.0));
  safety_calm(&h, &off, ps, NULL, &a);
  CHECK(a.overall == SAFETY_AT_RISK);
  a = check1(&p, heli(3000.0, 2000.5, 1000.0, 74.0));
  safety_calm(&h, &off, ps, NULL, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
}

/* A boundary that jitters by more than the margin (issue 19's demo: the
 * cover's pipeline at heli-2's height moved 147 m between two consecutive
 * pipelines, released heli-2 and caught it again at once): the release
 * needs the margin on the body's current pipeline and on the one before. */
TEST_CASE(calm_release_needs_the_margin_on_two_pipelines_in_a_row)
{
  static pv_pipeline_t p1, p2, p3;
  make(&p1, "capsule"); /* at 1000 m: radius 2000 m about (3000, 0) */
  p2 = p1;
  p2.seq = p1.seq + 1;
  p2.level[1].radius_m = 1850.0; /* the boundary 150 m in */
  p3 = p2;
  p3.seq = p2.seq + 1;
  const pv_pipeline_t *ps[1];
  safety_hold_t h;
  calm_hold_reset(&h);
  safety_heli_t s = heli(3000.0, 1990.0, 1000.0, 61.0); /* 10 m inside p1 */
  safety_advisory_t a = check1(&p1, s);
  ps[0] = &p1;
  safety_calm(&h, &REL, ps, NULL, &a);
  CHECK(a.overall == SAFETY_AT_RISK && !a.body[0].held);
  /* p2 arrives: 140 m outside it, but 10 m inside p1, the one before: held */
  s = heli(3000.0, 1990.0, 1000.0, 62.0);
  a = check1(&p2, s);
  safety_advisory_t before = check1(&p1, s);
  CHECK(a.body[0].verdict == SAFETY_SAFE_BY_DISTANCE && a.body[0].margin_m > 100.0);
  ps[0] = &p2;
  safety_calm(&h, &REL, ps, &before, &a);
  CHECK(a.overall == SAFETY_AT_RISK && a.body[0].held);
  CHECK(strstr(a.body[0].reason, "on the one before") != NULL);
  /* without the one before (the caller gives none) the margin alone rules */
  safety_hold_t h2;
  calm_hold_reset(&h2);
  h2.held[0] = true;
  h2.t_origin_utc_s[0] = T0;
  safety_advisory_t a2 = check1(&p2, s);
  safety_calm(&h2, &REL, ps, NULL, &a2);
  CHECK(a2.overall == SAFETY_SAFE_BY_DISTANCE);
  /* p3 as p2: beyond the margin on both: released */
  s = heli(3000.0, 1990.0, 1000.0, 63.0);
  a = check1(&p3, s);
  before = check1(&p2, s);
  ps[0] = &p3;
  safety_calm(&h, &REL, ps, &before, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE && !h.held[0]);
  /* before that says safe by time or no data does not hold */
  s = heli(3000.0, 1990.0, 1000.0, 64.0);
  a = check1(&p1, s);
  ps[0] = &p1;
  safety_calm(&h, &REL, ps, NULL, &a);
  CHECK(a.overall == SAFETY_AT_RISK);
  a = check1(&p2, s);
  before = check1(&p1, heli(3000.0, 1990.0, 1000.0, 700.0)); /* after p1's safe time */
  CHECK(before.body[0].verdict == SAFETY_SAFE_BY_TIME);
  ps[0] = &p2;
  safety_calm(&h, &REL, ps, &before, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  /* margins 0 and 0 turn the rule off, the one before included */
  const safety_release_t off = { 0.0, 0.0 };
  calm_hold_reset(&h);
  h.held[0] = true;
  h.t_origin_utc_s[0] = T0;
  a = check1(&p2, s);
  before = check1(&p1, s);
  CHECK(before.body[0].verdict == SAFETY_AT_RISK);
  safety_calm(&h, &off, ps, &before, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE && !h.held[0]);
}

/* The two rules side by side on the same samples (safety_tally_add, the
 * safety monitor's closing lines): a helicopter flying along the circle of
 * radius 2000 m, 10 m inside, 10 out, 5 in, 20 out, then 150 and 50 m out.
 * The plain rule: AT RISK, safe, AT RISK, safe, safe, safe: 3 changes; the
 * calm one (release beyond 100 m): AT RISK until 150 m out: 1 change. */
TEST_CASE(the_tally_counts_each_rules_changes_over_the_same_samples)
{
  static pv_pipeline_t p;
  make(&p, "capsule");
  safety_hold_t h;
  calm_hold_reset(&h);
  safety_tally_t t = { 0 };
  const double north[] = { 1990.0, 2010.0, 1995.0, 2020.0, 2150.0, 2050.0 };
  const safety_verdict_t want_calm[] = { SAFETY_AT_RISK, SAFETY_AT_RISK, SAFETY_AT_RISK,
                                         SAFETY_AT_RISK, SAFETY_SAFE_BY_DISTANCE,
                                         SAFETY_SAFE_BY_DISTANCE };
  for (size_t k = 0; k < 6; k++) {
    safety_heli_t s = heli(3000.0, north[k], 1000.0, 60.0 + (double)k);
    safety_verdict_t plain = check1(&p, s).overall;
    CHECK(plain == (north[k] < 2000.0 ? SAFETY_AT_RISK : SAFETY_SAFE_BY_DISTANCE));
    safety_verdict_t calm = calm1(&h, &p, s).overall;
    CHECK(calm == want_calm[k]);
    safety_tally_add(&t, plain, calm);
  }
  CHECK(t.advisories == 6 && t.plain_changes == 3 && t.calm_changes == 1);
  CHECK(t.plain == SAFETY_SAFE_BY_DISTANCE && t.calm == SAFETY_SAFE_BY_DISTANCE);
  /* the first advisory is no change; the same verdict again is none */
  safety_tally_t u = { 0 };
  safety_tally_add(&u, SAFETY_NO_DATA, SAFETY_NO_DATA);
  safety_tally_add(&u, SAFETY_NO_DATA, SAFETY_NO_DATA);
  CHECK(u.advisories == 2 && u.plain_changes == 0 && u.calm_changes == 0);
  safety_tally_add(&u, SAFETY_SAFE_BY_TIME, SAFETY_SAFE_BY_DISTANCE);
  CHECK(u.plain_changes == 1 && u.calm_changes == 1);
}

static uint64_t rng_state;
static double urand(void) /* splitmix64 in [0, 1) */
{
  uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return (double)(z >> 11) / 9007199254740992.0;
}

/* A random pipeline: reached levels every 500 m up to a random top, random
 * radii, centres and safe times, the top ones passed sometimes. */
static void random_pipe(pv_pipeline_t *p, const char *name, double origin)
{
  make(p, name); /* the header; the levels drawn anew below */
  p->t_origin_utc_s = origin;
  p->valid_from_utc_s = origin + 10.0;
  size_t top = 3 + (size_t)(urand() * 6);
  size_t n_passed = urand() < 0.3 ? (size_t)(urand() * 3) : 0;
  p->n = top;
  for (size_t k = 0; k < top; k++) {
    if (k + n_passed >= top && k > 0)
      p->level[k] = passed(500.0 * (double)k, 100.0 + 50.0 * urand());
    else
      p->level[k] = reached(500.0 * (double)k, 300.0 + 3000.0 * urand(), 100.0 + 500.0 * urand(),
                            2000.0 * (urand() - 0.5), 2000.0 * (urand() - 0.5));
  }
}

/* Over random pipelines and helicopter tracks (seeded, so every run is the
 * same): no sample judged safe that the decision alone calls AT RISK, AT
 * RISK added only by holding (the decision safe by distance within the
 * margin, the body AT RISK before), release exactly when the decision says
 * safe by time or safe by distance beyond the margin; so never more at-risk
 * episodes than the decision alone, and fewer verdict changes. */
TEST_CASE(calm_verdicts_never_safe_where_at_risk_and_release_exactly_by_the_rule)
{
  enum { NB = 3, TRACKS = 400, STEPS = 300 };
  static pv_pipeline_t pipes[NB], olds[NB];
  const char *names[NB] = { "capsule", "cover", "drogue" };
  const pv_pipeline_t *ps[NB] = { &pipes[0], &pipes[1], &pipes[2] };
  const pv_pipeline_t *pb[NB] = { NULL, NULL, NULL }; /* the one before, same deployment */
  long held = 0, rel_margin = 0, rel_time = 0, runs0 = 0, runs1 = 0, changes0 = 0,
       changes1 = 0, new_deployments = 0, held_by_before = 0;
  rng_state = 19;
  for (int tr = 0; tr < TRACKS; tr++) {
    double origin = T0;
    for (int b = 0; b < NB; b++) {
      random_pipe(&pipes[b], names[b], origin);
      pb[b] = NULL;
    }
    safety_hold_t hold;
    calm_hold_reset(&hold);
    bool model[NB] = { false }, prev0[NB] = { false }, prev1[NB] = { false };
    safety_verdict_t last0 = SAFETY_NO_DATA, last1 = SAFETY_NO_DATA;
    double model_origin[NB] = { NAN, NAN, NAN };
    /* a track that wanders about a body's expected position at a random
     * height, in steps of up to 60 m, so it crosses the radius often */
    int b0 = (int)(urand() * NB);
    double h = 50.0 + 3000.0 * urand(), t = 20.0 + 300.0 * urand();
    pv_level_t lv;
    double e = 0.0, n = 0.0;
    if (pv_at_height(&pipes[b0], h, &lv) == NULL && lv.state == PV_LEVEL_REACHED) {
      double az = 360.0 * GEO_DEG * urand();
      e = lv.east_m + lv.radius_m * sin(az);
      n = lv.north_m + lv.radius_m * cos(az);
    }
    for (int k = 0; k < STEPS; k++) {
      e += 120.0 * (urand() - 0.5);
      n += 120.0 * (urand() - 0.5);
      h = fmax(10.0, h + 20.0 * (urand() - 0.5));
      t += 0.5 + urand();
      if (urand() < 0.01) { /* a new pipeline of the same deployment */
        int b = (int)(urand() * NB);
        olds[b] = pipes[b];
        pb[b] = &olds[b];
        random_pipe(&pipes[b], names[b], origin);
      }
      if (urand() < 0.003) { /* a new deployment */
        origin += 1.0;
        new_deployments++;
        for (int b = 0; b < NB; b++) {
          random_pipe(&pipes[b], names[b], origin);
          pb[b] = NULL;
        }
      }
      safety_heli_t s = heli(e, n, h, t);
      safety_clock_t clk = { T0 + t + 0.2, 1e6, 5.0 };
      safety_advisory_t a0, a1, ab;
      safety_check(&s, names, NB, ps, &clk, NULL, &a0);
      safety_check(&s, names, NB, pb, &clk, NULL, &ab);
      a1 = a0;
      safety_calm(&hold, &REL, ps, &ab, &a1);
      bool any1 = false;
      for (int b = 0; b < NB; b++) {
        const safety_body_result_t *r0 = &a0.body[b], *r1 = &a1.body[b];
        bool risk0 = r0->verdict == SAFETY_AT_RISK, risk1 = r1->verdict == SAFETY_AT_RISK;
        /* the independent statement of the rule */
        if (model[b] && !(ps[b]->t_origin_utc_s == model_origin[b]))
          model[b] = false;
        const safety_body_result_t *rb = &ab.body[b];
        bool before_within = rb->verdict == SAFETY_AT_RISK ||
                             (rb->verdict == SAFETY_SAFE_BY_DISTANCE &&
                              !(rb->margin_m > fmax(0.02 * rb->radius_m, 100.0)));
        bool within = r0->verdict == SAFETY_SAFE_BY_DISTANCE &&
                      (!(r0->margin_m > fmax(0.02 * r0->radius_m, 100.0)) || before_within);
        held_by_before += model[b] && r0->verdict == SAFETY_SAFE_BY_DISTANCE &&
                          r0->margin_m > fmax(0.02 * r0->radius_m, 100.0) && before_within;
        bool expect = risk0 || (model[b] && within);
        if (risk0)
          CHECK(risk1); /* never later than today's rule */
        if (!risk1)
          CHECK(r1->verdict == r0->verdict);
        CHECK(risk1 == expect);
        if (risk1 && !risk0) {
          held++;
          CHECK(r1->held && isfinite(r1->escape_heading_deg) && r1->escape_heading_deg >= 0.0 &&
                r1->escape_heading_deg < 360.0 && prev1[b]);
        }
        if (prev1[b] && !risk1 && r0->verdict == SAFETY_SAFE_BY_DISTANCE)
          rel_margin++;
        if (prev1[b] && !risk1 && r0->verdict == SAFETY_SAFE_BY_TIME)
          rel_time++;
        if (risk0)
          model[b] = true, model_origin[b] = ps[b]->t_origin_utc_s;
        else if (r0->verdict == SAFETY_SAFE_BY_TIME ||
                 (r0->verdict == SAFETY_SAFE_BY_DISTANCE && !within))
          model[b] = false;
        runs0 += risk0 && !prev0[b];
        runs1 += risk1 && !prev1[b];
        if (r1->verdict != SAFETY_NO_DATA)
          prev1[b] = risk1;
        if (r0->verdict != SAFETY_NO_DATA)
          prev0[b] = risk0;
        any1 = any1 || risk1;
      }
      CHECK((a1.overall == SAFETY_AT_RISK) == any1);
      changes0 += k > 0 && a0.overall != last0;
      changes1 += k > 0 && a1.overall != last1;
      last0 = a0.overall;
      last1 = a1.overall;
    }
  }
  printf("%ld samples held at risk (%ld beyond the margin held by the pipeline before), %ld "
         "releases beyond the margin, %ld by time; at-risk episodes %ld -> %ld, overall "
         "verdict changes %ld -> %ld; %ld new deployments\n",
         held, held_by_before, rel_margin, rel_time, runs0, runs1, changes0, changes1,
         new_deployments);
  /* the cases exercise every branch */
  CHECK(held > 1000 && rel_margin > 100 && rel_time > 10 && new_deployments > 50 &&
        held_by_before > 10);
  CHECK(runs1 <= runs0 && changes1 < changes0);
}

/* Issue 19 finding 4: every helicopter got NO DATA for a second when the
 * capsule passed its height ("the sample predates the body's passage of
 * this height"): its last sample, taken before the passage, re-judged
 * against the new pipeline.  Now it is judged against the pipeline that
 * was current when it was taken, and only that one. */
TEST_CASE(a_sample_before_a_passage_is_judged_on_the_pipeline_of_its_time)
{
  static pv_pipeline_t before, after;
  make(&before, "capsule"); /* 1500 m: radius 1500 m about (2000, 0), safe 400 s */
  after = before;
  after.seq = before.seq + 1;
  before.seq = 7;
  after.valid_from_utc_s = T0 + 300.0;
  after.level[1] = passed(1000.0, 290.0);
  after.level[2] = passed(2000.0, 250.0);
  after.level[3] = passed(3000.0, 200.0);
  before.valid_from_utc_s = T0 + 280.0;
  const pv_pipeline_t *ps[1] = { &after }, *pr[1] = { &before };
  safety_clock_t clk = { T0 + 300.5, 1000.0, 5.0 };
  /* between two passed levels: passed at 290 s (the later passage) */
  safety_heli_t inside = heli(2000.0, 500.0, 1500.0, 285.0);   /* before the passage */
  safety_heli_t outside = heli(2000.0, 2000.0, 1500.0, 285.0);
  safety_advisory_t a;
  /* today's rule: no data */
  safety_check(&inside, one, 1, ps, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "predates"));
  /* against the pipeline of its time: at risk inside, safe outside */
  safety_check_hist(&inside, one, 1, ps, pr, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_AT_RISK && isfinite(a.body[0].escape_heading_deg));
  CHECK(strstr(a.body[0].reason, "the pipeline current at the sample's time, seq 7"));
  CHECK_NEAR(a.body[0].time_until_safe_s, 400.0 - 285.0, 1e-6, "the old pipeline's safe time");
  safety_check_hist(&outside, one, 1, ps, pr, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  /* a sample after the passage is the new pipeline's: passed */
  safety_heli_t later = heli(2000.0, 500.0, 1500.0, 295.0);
  safety_check_hist(&later, one, 1, ps, pr, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_TIME && strstr(a.body[0].reason, "passed"));
  /* not the pipeline of its time: another deployment, inputs after the
   * sample, or already stale then: no data as before */
  before.t_origin_utc_s = T0 - 1.0;
  safety_check_hist(&inside, one, 1, ps, pr, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "predates"));
  before.t_origin_utc_s = T0;
  before.valid_from_utc_s = T0 + 291.0;
  safety_check_hist(&inside, one, 1, ps, pr, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "predates"));
  before.valid_from_utc_s = T0 + 280.0;
  safety_clock_t strict = { T0 + 300.5, 4.0, 5.0 }; /* 5 s old at the sample */
  safety_check_hist(&inside, one, 1, ps, pr, &strict, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA);
  pr[0] = NULL;
  safety_check_hist(&inside, one, 1, ps, pr, &clk, NULL, &a);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "predates"));
}
