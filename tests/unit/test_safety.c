/*
 * The safe-airspace decision flow (Zou 2024 Fig. 3) on hand-made pipelines
 * with known answers: every branch, the escape heading, interpolation,
 * heights above the top and below the site, passed and unreached levels,
 * and every kind of "no data": the broken inputs found in review (a NaN safe
 * time, passed levels next to reached ones, samples from the future) among
 * them.
 */
#include "harness.h"

#include <string.h>

#include "fp/geodesy.h"
#include "geo_point.h"
#include "fp/limits.h"
#include "safety/safety.h"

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
  snprintf(p->body, sizeof p->body, "%s", body);
  p->status = PV_PIPE_OK;
  p->t_origin_utc_s = T0;
  p->valid_from_utc_s = T0 + 50.0;
  p->origin_lat_deg = O_LAT;
  p->origin_lon_deg = O_LON;
  p->origin_alt_m = SITE;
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
