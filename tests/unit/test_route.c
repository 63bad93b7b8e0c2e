/* The route study on hand-made geometries with known answers, and eq. (17)
 * as printed against its closed-form integral. */
#include "harness.h"

#include <stdint.h>
#include <string.h>

#include "route/route.h"
#include "test_rng.h"

static route_input_t base(void)
{
  route_input_t in;
  memset(&in, 0, sizeof in);
  in.n = 1;
  in.c[0] = (route_circle_t){ 0.0, 0.0, 1000.0, 400.0 }; /* capsule around the landing point */
  in.expected_landing_s = 500.0;
  in.latest_landing_s = 650.0;
  in.speed_mps = 50.0;
  in.step_deg = 0.5;
  return in;
}

TEST_CASE(single_circle_every_direction_alike)
{
  route_input_t in = base();
  route_candidate_t c;
  for (double b = 0.0; b < 360.0; b += 37.3) {
    route_candidate(&in, b, &c);
    CHECK(c.valid);
    CHECK_NEAR(c.distance_m, 1000.0, 1e-9, "radius of a circle centred on the target");
    CHECK_NEAR(c.flight_time_s, 20.0, 1e-9, "1000 m at 50 m/s");
    CHECK_NEAR(c.depart_s, 400.0, 0.0, "the capsule's safe time");
    CHECK_NEAR(c.margin_expected_s, 80.0, 1e-9, "500 - 420");
    CHECK_NEAR(fmod(c.heading_deg - c.bearing_deg + 360.0, 360.0), 180.0, 1e-9,
               "flies back toward the target");
  }
}

TEST_CASE(union_boundary_and_known_optimum)
{
  route_input_t in = base();
  in.n = 2;
  in.c[1] = (route_circle_t){ 3000.0, 0.0, 2500.0, 0.0 }; /* a part east, already safe */
  route_candidate_t best, east;
  CHECK(route_plan(&in, &best, &east));
  CHECK_NEAR(east.distance_m, 5500.0, 1e-6, "the part's far edge due east");
  CHECK_NEAR(best.distance_m, 1000.0, 1e-6, "only the capsule circle westward");
  CHECK(best.flight_time_s < east.flight_time_s);
  /* among the equally short ones, the lowest printed risk (the paper's
   * index, which prefers starts near the parts) */
  route_candidate_t c;
  for (double b = 0.0; b < 360.0; b += 0.5) {
    route_candidate(&in, b, &c);
    if (c.valid && fabs(c.distance_m - 1000.0) < 1e-6)
      CHECK(best.risk_printed <= c.risk_printed + 1e-9);
  }
}

TEST_CASE(never_through_a_pipeline_before_its_safe_time)
{
  route_input_t in = base();
  in.n = 2;
  in.c[1] = (route_circle_t){ 0.0, 3000.0, 1500.0, 1e4 }; /* a part north, not safe for long */
  route_candidate_t c, best, east;
  route_candidate(&in, 0.0, &c); /* due north: starts on the part's far edge */
  CHECK(c.valid && c.held_by == 1);
  CHECK_NEAR(c.distance_m, 4500.0, 1e-6, "the part's far edge");
  CHECK_NEAR(c.depart_s, 1e4, 1e-9, "waits on the part's edge for its safe time");
  in.c[1].safe_time_s = 500.0;
  route_candidate(&in, 0.0, &c);
  CHECK_NEAR(c.depart_s, 500.0, 1e-9, "the part's safe time, later than the capsule's");
  in.c[1].safe_time_s = 1e4;
  /* a part entered part-way along the flight: a late part A at (0, 2000),
   * 300 m, on the way in from a start on an already safe part B's far edge
   * at (0, 4500): the flight reaches A's edge 2200 m on and must do so at
   * A's safe time */
  {
    route_input_t in3 = base();
    in3.n = 3;
    in3.c[1] = (route_circle_t){ 0.0, 2000.0, 300.0, 1e4 };
    in3.c[2] = (route_circle_t){ 0.0, 4000.0, 500.0, 0.0 };
    route_candidate(&in3, 0.0, &c);
    CHECK(c.valid && c.held_by == 1);
    CHECK_NEAR(c.distance_m, 4500.0, 1e-6, "part B's far edge");
    CHECK_NEAR(c.depart_s + 2200.0 / in3.speed_mps, 1e4, 1e-6,
               "enters part A exactly at its safe time");
  }
  in.c[1] = (route_circle_t){ 0.0, 3000.0, 1500.0, 1e4 };
  route_candidate(&in, 180.0, &c); /* due south: clear, leaves at the capsule's safe time */
  CHECK(c.valid && c.held_by == 0 && c.depart_s == 400.0);
  CHECK(route_plan(&in, &best, &east));
  CHECK(best.valid && east.valid);
  /* the chosen start is outside the part's circle and its flight misses it */
  double de = best.start_east_m - 0.0, dn = best.start_north_m - 3000.0;
  CHECK(hypot(de, dn) > 1500.0);
  CHECK(best.depart_s == 400.0);
  /* the paper's reading leaves at the capsule's safe time regardless */
  in.paper_rule = true;
  route_candidate(&in, 0.0, &c);
  CHECK(c.valid && c.depart_s == 400.0);
  in.paper_rule = false;
  /* a part over everything and never safe: no route */
  in.c[1] = (route_circle_t){ 0.0, 0.0, 5000.0, INFINITY };
  CHECK(!route_plan(&in, &best, &east));
  CHECK(strstr(best.why, "never safe") != NULL);
}

static double F(double x, double b)
{
  /* the antiderivative of sqrt(x^2 + b^2) */
  return 0.5 * (x * sqrt(x * x + b * b) + b * b * asinh(x / fabs(b)));
}

TEST_CASE(printed_risk_matches_closed_form)
{
  const double p[2][2] = { { 1000.0, 700.0 }, { 2385.0, -1170.0 } };
  double r = route_risk_printed(0.0, 0.0, 4000.0, 0.0, p, 2, 400);
  double exact = (F(4000.0 - 1000.0, 700.0) - F(-1000.0, 700.0)) +
                 (F(4000.0 - 2385.0, -1170.0) - F(-2385.0, -1170.0));
  CHECK_NEAR(r / exact, 1.0, 1e-9, "Simpson on 400 intervals of a smooth integrand");
  /* as printed, the index grows with distance from the parts */
  const double far[1][2] = { { 1000.0, 7000.0 } }, near[1][2] = { { 1000.0, 70.0 } };
  CHECK(route_risk_printed(0, 0, 4000, 0, far, 1, 400) >
        route_risk_printed(0, 0, 4000, 0, near, 1, 400));
}

/* Brute force: sample the flight finely and test the distance at every
 * moment inside each crossing's band interval. */
static double risk_brute(double se, double sn, double le, double ln, double t0, double v,
                         const route_crossing_t *x, size_t n, double sep)
{
  double len = hypot(le - se, ln - sn), t1 = t0 + len / v, p = 0.0;
  for (size_t j = 0; j < n; j++) {
    bool near = false;
    for (int i = 0; i <= 200000 && !near; i++) {
      double t = t0 + (t1 - t0) * i / 200000.0;
      if (t < x[j].t_in_s || t > x[j].t_out_s)
        continue;
      double f = (t - t0) / (t1 - t0);
      near = hypot(se + f * (le - se) - x[j].east_m, sn + f * (ln - sn) - x[j].north_m) <= sep;
    }
    if (near)
      p += x[j].weight;
  }
  return p;
}

TEST_CASE(sample_risk_known_cases_and_brute_force)
{
  /* flight from (-5000, 0) to (0, 0) at 50 m/s leaving at 100 s: at x = -2500
   * at 150 s */
  const route_crossing_t on_route = { 140.0, 160.0, -2500.0, 300.0, 0.25 };
  const route_crossing_t too_far = { 140.0, 160.0, -2500.0, 1300.0, 0.25 };
  const route_crossing_t too_late = { 300.0, 320.0, -2500.0, 0.0, 0.25 };
  /* there, but only before the helicopter comes close: at 100-110 s the
   * helicopter is 2000-2500 m from it */
  const route_crossing_t too_early = { 80.0, 110.0, -2500.0, 0.0, 0.25 };
  const route_crossing_t set[] = { on_route, too_far, too_late, too_early };
  const route_crossing_t *sets[] = { set };
  size_t n1 = 1, n4 = 4;
  CHECK_NEAR(route_risk_samples(-5000, 0, 0, 0, 100, 50, sets, &n1, 1, 1000.0), 0.25, 0.0,
             "one weighted crossing on the route at the right time");
  CHECK_NEAR(route_risk_samples(-5000, 0, 0, 0, 100, 50, sets, &n4, 1, 1000.0), 0.25, 0.0,
             "too far, too late and too early count nothing");
  CHECK_NEAR(route_risk_samples(-5000, 0, 0, 0, 100, 50, sets, &n4, 1, 1900.0), 0.5, 0.0,
             "a wider separation takes in the one 1300 m off the route");
  /* many random crossings against the brute force */
  route_crossing_t many[300];
  unsigned s = 12345;
  for (int j = 0; j < 300; j++) {
    s = s * 1103515245u + 12345u;
    double a = (s >> 8) / 16777216.0;
    s = s * 1103515245u + 12345u;
    double b = (s >> 8) / 16777216.0;
    s = s * 1103515245u + 12345u;
    double c = (s >> 8) / 16777216.0;
    many[j] = (route_crossing_t){ 60.0 + 150.0 * a, 60.0 + 150.0 * a + 30.0 * c,
                                  -6000.0 + 7000.0 * b, -2000.0 + 4000.0 * c, 1.0 / 300.0 };
  }
  const route_crossing_t *msets[] = { many };
  size_t nm = 300;
  double fast = route_risk_samples(-5000, 0, 0, 0, 100, 50, msets, &nm, 1, 800.0);
  double slow = risk_brute(-5000, 0, 0, 0, 100, 50, many, 300, 800.0);
  CHECK_NEAR(fast, slow, 1e-12, "closed-form closest approach against sampling the flight");
  CHECK(fast > 0.02 && fast < 0.98);
}

TEST_CASE(candidates_carry_sample_risk_and_avoid_the_parts)
{
  route_input_t in = base();
  in.n = 2;
  /* a part whose pipeline (safe at 380 s, before the capsule's) lies west;
   * after the capsule's safe time it has passed the altitude, so only the
   * part's late samples (band until 430 s) threaten a westward route */
  in.c[1] = (route_circle_t){ -3000.0, 0.0, 1500.0, 380.0 };
  route_crossing_t x[2] = { { 370.0, 430.0, -3200.0, 0.0, 0.5 },
                            { 300.0, 380.0, -3000.0, 500.0, 0.5 } };
  in.cross[1] = x;
  in.n_cross[1] = 2;
  in.separation_m = 500.0;
  route_candidate_t west, north;
  route_candidate(&in, 270.0, &west);
  route_candidate(&in, 0.0, &north);
  CHECK(west.valid && north.valid);
  CHECK_NEAR(west.distance_m, 4500.0, 1e-6, "the part's far edge due west");
  CHECK_NEAR(west.risk_samples, 0.5, 0.0, "the late crossing lies on the westward route");
  CHECK_NEAR(north.risk_samples, 0.0, 0.0, "nothing near the northward route");
  route_candidate_t best, east;
  CHECK(route_plan(&in, &best, &east));
  CHECK(best.risk_samples == 0.0);
}

TEST_CASE(transit_from_the_helicopter)
{
  route_input_t in = base();
  in.from_heli = true;
  in.heli_east_m = 0.0;
  in.heli_north_m = 6000.0;
  in.now_s = 100.0;
  route_candidate_t best, east, c;
  CHECK(route_plan(&in, &best, &east));
  /* the nearest start is due north: 5000 m of transit, 1000 m of route */
  CHECK_NEAR(best.bearing_deg, 0.0, 1e-9, "start on the helicopter's side");
  CHECK_NEAR(best.transit_distance_m, 5000.0, 1e-6, "to the circle's edge");
  CHECK_NEAR(best.depart_s, 400.0, 1e-9, "holds until the capsule's safe time");
  /* a start due south needs a transit straight through the capsule's
   * pipeline: it leaves so as to enter it 5 km on at its safe time */
  route_candidate(&in, 180.0, &c);
  CHECK(c.valid);
  CHECK_NEAR(c.transit_depart_s, 300.0, 1e-9, "400 s - 5000 m / 50 m/s");
  CHECK_NEAR(c.depart_s, 440.0, 1e-9, "300 s + 7 km of transit at 50 m/s");
  /* leaving late: the departure waits for the transit */
  in.now_s = 390.0;
  route_candidate(&in, 0.0, &c);
  CHECK(c.valid);
  CHECK_NEAR(c.depart_s, 490.0, 1e-9, "390 s + 5000 m / 50 m/s");
  /* inside the capsule's pipeline before its safe time: no route */
  in.heli_north_m = 500.0;
  in.now_s = 100.0;
  CHECK(!route_plan(&in, &best, &east));
  CHECK(strstr(best.why, "inside") != NULL);
}

/* Calm routes (route_choose): a helicopter 6 km north of a 1 km capsule
 * circle (safe at 400 s), leaving at 390 s at 50 m/s, so that the transit
 * sets the arrival: a start at bearing b on the circle is
 * d(b) = sqrt(1000^2 + 6000^2 - 2 1000 6000 cos b) from it, and the route
 * arrives at 390 + d(b)/50 + 1000/50 s.  The best is due north (510 s). */
static route_input_t calm_base(void)
{
  route_input_t in = base();
  in.from_heli = true;
  in.heli_east_m = 0.0;
  in.heli_north_m = 6000.0;
  in.now_s = 390.0;
  return in;
}

static double calm_arrival(double bearing_deg)
{
  double b = bearing_deg * 3.14159265358979323846 / 180.0;
  return 390.0 + sqrt(1e6 + 36e6 - 12e6 * cos(b)) / 50.0 + 20.0;
}

TEST_CASE(a_route_is_kept_unless_one_arrives_the_margin_earlier)
{
  route_input_t in = calm_base();
  route_candidate_t out, best, east;
  /* nothing kept: the best */
  CHECK(route_choose(&in, NAN, 20.0, &out, &best, &east) == ROUTE_CHOICE_FIRST);
  CHECK_NEAR(out.bearing_deg, 0.0, 0.0, "due north, toward the helicopter");
  CHECK_NEAR(out.arrive_s, 510.0, 1e-9, "390 + 5000/50 + 1000/50");
  /* kept at 30 deg, 3.17 s later than the best: kept, re-timed */
  CHECK(route_choose(&in, 30.0, 20.0, &out, &best, &east) == ROUTE_CHOICE_KEPT);
  CHECK(out.valid);
  CHECK_NEAR(out.bearing_deg, 30.0, 0.0, "the kept start");
  CHECK_NEAR(out.arrive_s, calm_arrival(30.0), 1e-6, "its arrival, re-timed from here");
  CHECK_NEAR(best.arrive_s, 510.0, 1e-9, "the best is still told");
  CHECK(out.arrive_s - best.arrive_s > 3.0 && out.arrive_s - best.arrive_s < 3.5);
  /* the same kept route under a margin of 3 s: the best is better by it */
  CHECK(route_choose(&in, 30.0, 3.0, &out, &best, &east) == ROUTE_CHOICE_BETTER);
  CHECK_NEAR(out.bearing_deg, 0.0, 0.0, "replaced by the best");
  /* kept at 90 deg, 21.66 s later: replaced under 20 s, kept under 25 s */
  CHECK_NEAR(calm_arrival(90.0) - 510.0, 21.66, 0.01, "sqrt(37e6)/50 - 100");
  CHECK(route_choose(&in, 90.0, 20.0, &out, &best, &east) == ROUTE_CHOICE_BETTER);
  CHECK_NEAR(out.arrive_s, 510.0, 1e-9, "the best");
  CHECK(route_choose(&in, 90.0, 25.0, &out, &best, &east) == ROUTE_CHOICE_KEPT);
  CHECK_NEAR(out.arrive_s, calm_arrival(90.0), 1e-6, "the kept one, re-timed");
  /* margin 0: the best whenever it is no later */
  CHECK(route_choose(&in, 0.0, 0.0, &out, &best, &east) == ROUTE_CHOICE_BETTER);
  CHECK_NEAR(out.bearing_deg, 0.0, 0.0, "the best itself");
}

TEST_CASE(a_kept_route_that_breaks_the_rules_is_replaced_at_once)
{
  route_input_t in = calm_base();
  route_candidate_t out, best, east;
  CHECK(route_choose(&in, 30.0, 600.0, &out, &best, &east) == ROUTE_CHOICE_KEPT);
  /* a part 3 km out at 30 deg, never safe: every start within
   * asin(300/3000) = 5.7 deg of 30 deg flies through it; due north does not */
  in.n = 2;
  in.c[1] = (route_circle_t){ 1500.0, 2598.0762, 300.0, INFINITY };
  route_candidate(&in, 30.0, &out);
  CHECK(!out.valid && strstr(out.why, "never safe") != NULL);
  CHECK(route_choose(&in, 30.0, 600.0, &out, &best, &east) == ROUTE_CHOICE_INVALID);
  CHECK(out.valid);
  CHECK_NEAR(out.bearing_deg, 0.0, 0.0, "the best, whatever the margin");
  CHECK_NEAR(out.arrive_s, 510.0, 1e-9, "unchanged by the part off its way");
  /* the helicopter inside the capsule's pipeline before its safe time: no
   * route at all, the kept one neither */
  in = calm_base();
  in.heli_north_m = 500.0;
  CHECK(route_choose(&in, 30.0, 20.0, &out, &best, &east) == ROUTE_CHOICE_NONE);
  CHECK(!out.valid && strstr(out.why, "inside") != NULL);
}

TEST_CASE(the_choice_is_deterministic)
{
  route_input_t in = calm_base();
  in.n = 2;
  in.c[1] = (route_circle_t){ -2500.0, 1500.0, 800.0, 450.0 };
  const double kept[] = { NAN, 0.0, 30.0, 90.0, 211.5, 300.0 };
  for (size_t i = 0; i < sizeof kept / sizeof kept[0]; i++) {
    route_candidate_t a, ab, ae, b, bb, be;
    memset(&a, 0x5a, sizeof a);
    memset(&b, 0xa5, sizeof b);
    route_choice_t ca = route_choose(&in, kept[i], 20.0, &a, &ab, &ae);
    route_input_t copy = in;
    route_choice_t cb = route_choose(&copy, kept[i], 20.0, &b, &bb, &be);
    CHECK(ca == cb);
    CHECK(memcmp(&a, &b, sizeof a) == 0 && memcmp(&ab, &bb, sizeof ab) == 0 &&
          memcmp(&ae, &be, sizeof ae) == 0);
    CHECK(strcmp(route_choice_name(ca), "unknown") != 0);
  }
}

/* Calm routes, the hold (route_hold, the calm rule of fp/calm.h): a
 * helicopter due north of the capsule's 1 km circle (safe at 400 s), the
 * release margin max(2 % of 1000 m, 100 m) = 100 m.  Every route there
 * starts due north and arrives at 400 + 1000/50 = 420 s, so a route change
 * (route_change, as fp_monitor --timeline counts) is a change of status:
 * ROUTE or NO ROUTE. */
static const calm_release_t HOLD_REL = { 0.02, 100.0 };
static const double HOLD_T0 = 1.8e9; /* the pipelines' time origin */

typedef struct hold_run {
  calm_hold_t h;
  route_shown_t shown;
  double kept;
  unsigned reroutes;
  route_choice_t last;
  route_input_t in;     /* the last input, held[] as route_hold set it */
  route_candidate_t out;
} hold_run_t;

static void hold_run_init(hold_run_t *r)
{
  memset(r, 0, sizeof *r);
  calm_hold_reset(&r->h);
  r->kept = NAN;
}

/* One answer of the helicopter at (east_m, north_m), now_s: with the hold
 * when hold is true (before: the circles of the pipelines before, or NULL),
 * by the rule alone when not; keep margin 0 for both, so only the hold
 * differs. */
static route_choice_t hold_answer_at(hold_run_t *r, const route_input_t *base_in, double east_m,
                                     double north_m, double now_s, bool hold,
                                     const route_circle_t *const *before, double t0,
                                     const calm_release_t *rel)
{
  r->in = *base_in;
  r->in.from_heli = true;
  r->in.heli_east_m = east_m;
  r->in.heli_north_m = north_m;
  r->in.now_s = now_s;
  if (hold)
    route_hold(&r->h, rel, t0, before, &r->in);
  route_candidate_t best, east;
  r->last = route_choose(&r->in, r->kept, 0.0, &r->out, &best, &east);
  bool ok = r->last != ROUTE_CHOICE_NONE;
  r->kept = ok ? r->out.bearing_deg : (double)NAN;
  r->reroutes += route_change(&r->shown, ok ? 0 : 1, ok, ok ? r->out.distance_m : (double)NAN,
                              ok ? r->out.bearing_deg : (double)NAN,
                              ok ? r->out.arrive_s : (double)NAN) == ROUTE_CHANGE_REROUTED;
  return r->last;
}

/* The same due north of the landing point. */
static route_choice_t hold_answer(hold_run_t *r, const route_input_t *base_in, double north_m,
                                  double now_s, bool hold, const route_circle_t *const *before,
                                  double t0, const calm_release_t *rel)
{
  return hold_answer_at(r, base_in, 0.0, north_m, now_s, hold, before, t0, rel);
}

TEST_CASE(the_hold_gives_one_route_change_where_the_rule_gives_many)
{
  route_input_t in = base();
  in.name[0] = "capsule";
  /* outside; entering (10 m in); back and forth across the boundary by
   * less than the 100 m margin; out by 150 m and 160 m */
  const double y[] = { 1500.0, 990.0, 1050.0, 995.0, 1080.0, 990.0, 1060.0, 999.0, 1150.0, 1160.0 };
  const size_t n = sizeof y / sizeof y[0];
  hold_run_t plain, calm;
  hold_run_init(&plain);
  hold_run_init(&calm);
  unsigned toggles = 0;
  for (size_t i = 0; i < n; i++) {
    double now = 100.0 + (double)i;
    route_choice_t cp = hold_answer(&plain, &in, y[i], now, false, NULL, HOLD_T0, &HOLD_REL);
    route_choice_t cc = hold_answer(&calm, &in, y[i], now, true, NULL, HOLD_T0, &HOLD_REL);
    bool inside = y[i] < 1000.0;
    toggles += i > 0 && inside != (y[i - 1] < 1000.0);
    /* the rule alone: a route exactly when outside */
    CHECK((cp == ROUTE_CHOICE_NONE) == inside);
    if (inside) {
      /* entering (and every sample inside): no route at once, as by the rule */
      CHECK(cc == ROUTE_CHOICE_NONE);
      CHECK(!calm.in.held[0]); /* inside by the rule: no hold needed to say so */
      CHECK(strstr(calm.out.why, "is inside the capsule pipeline") != NULL);
    } else if (i >= 2 && y[i] - 1000.0 <= 100.0) {
      /* outside within the margin after being inside: held, no route */
      CHECK(cc == ROUTE_CHOICE_NONE);
      CHECK(calm.in.held[0]);
      CHECK_NEAR(calm.in.release_m[0], 100.0, 0.0, "max(0.02 * 1000 m, 100 m)");
      CHECK(strstr(calm.out.why, "held inside the capsule pipeline") != NULL &&
            strstr(calm.out.why, "released beyond 100 m") != NULL);
    } else {
      CHECK(cc != ROUTE_CHOICE_NONE && !calm.in.held[0]);
      CHECK_NEAR(calm.out.arrive_s, 420.0, 1e-9, "400 s + 1000 m / 50 m/s");
    }
  }
  CHECK(toggles == 8);
  CHECK(plain.reroutes == toggles); /* ROUTE, NO ROUTE, ROUTE, ... */
  CHECK(calm.reroutes == 2);        /* NO ROUTE on entering, ROUTE 150 m out */
}

TEST_CASE(the_hold_releases_on_two_pipelines_in_a_row)
{
  route_input_t in = base();
  /* the capsule's pipeline before reached 100 m further out */
  route_circle_t prev = { 0.0, 0.0, 1100.0, 400.0 };
  const route_circle_t *before[ROUTE_MAX_BODIES] = { &prev };
  hold_run_t r;
  hold_run_init(&r);
  CHECK(hold_answer(&r, &in, 990.0, 100.0, true, before, HOLD_T0, &HOLD_REL) ==
        ROUTE_CHOICE_NONE);
  /* 150 m out on the current circle, 50 m on the one before: held */
  CHECK(hold_answer(&r, &in, 1150.0, 101.0, true, before, HOLD_T0, &HOLD_REL) ==
        ROUTE_CHOICE_NONE);
  CHECK(r.in.held[0]);
  /* the same without the one before: released */
  hold_run_t r2;
  hold_run_init(&r2);
  hold_answer(&r2, &in, 990.0, 100.0, true, NULL, HOLD_T0, &HOLD_REL);
  CHECK(hold_answer(&r2, &in, 1150.0, 101.0, true, NULL, HOLD_T0, &HOLD_REL) !=
        ROUTE_CHOICE_NONE);
  /* 250 m and 150 m out: beyond the margin on both, released */
  CHECK(hold_answer(&r, &in, 1250.0, 102.0, true, before, HOLD_T0, &HOLD_REL) !=
        ROUTE_CHOICE_NONE);
  CHECK(!r.in.held[0]);
  /* a pipeline before that is past its safe time holds nothing */
  route_circle_t gone = { 0.0, 0.0, 1100.0, 50.0 };
  const route_circle_t *before_gone[ROUTE_MAX_BODIES] = { &gone };
  hold_run_init(&r);
  hold_answer(&r, &in, 990.0, 100.0, true, before_gone, HOLD_T0, &HOLD_REL);
  CHECK(hold_answer(&r, &in, 1150.0, 101.0, true, before_gone, HOLD_T0, &HOLD_REL) !=
        ROUTE_CHOICE_NONE);
}

TEST_CASE(the_hold_ends_with_the_safe_time_a_new_deployment_or_margin_0)
{
  route_input_t in = base();
  hold_run_t r;
  /* held 50 m out until the capsule's safe time (400 s): then clear */
  hold_run_init(&r);
  hold_answer(&r, &in, 990.0, 100.0, true, NULL, HOLD_T0, &HOLD_REL);
  CHECK(hold_answer(&r, &in, 1050.0, 399.0, true, NULL, HOLD_T0, &HOLD_REL) ==
        ROUTE_CHOICE_NONE);
  CHECK(hold_answer(&r, &in, 1050.0, 400.0, true, NULL, HOLD_T0, &HOLD_REL) !=
        ROUTE_CHOICE_NONE);
  CHECK(!r.h.held[0]);
  /* ... and when the pipelines are of another deployment */
  hold_run_init(&r);
  hold_answer(&r, &in, 990.0, 100.0, true, NULL, HOLD_T0, &HOLD_REL);
  CHECK(hold_answer(&r, &in, 1050.0, 101.0, true, NULL, HOLD_T0 + 3600.0, &HOLD_REL) !=
        ROUTE_CHOICE_NONE);
  /* margins 0 and 0: the rule off, the circle before too */
  const calm_release_t off = { 0.0, 0.0 };
  route_circle_t prev = { 0.0, 0.0, 1100.0, 400.0 };
  const route_circle_t *before[ROUTE_MAX_BODIES] = { &prev };
  hold_run_init(&r);
  hold_answer(&r, &in, 990.0, 100.0, true, before, HOLD_T0, &off);
  CHECK(hold_answer(&r, &in, 1000.5, 101.0, true, before, HOLD_T0, &off) != ROUTE_CHOICE_NONE);
  /* without a helicopter position nothing is held or changed */
  hold_run_init(&r);
  hold_answer(&r, &in, 990.0, 100.0, true, NULL, HOLD_T0, &HOLD_REL);
  route_input_t none = in;
  route_hold(&r.h, &HOLD_REL, HOLD_T0, NULL, &none);
  CHECK(!none.held[0] && r.h.held[0]);
}

static uint64_t hold_rng = 0x19u;

static double hold_uni(double lo, double hi)
{
  return test_uni(&hold_rng, lo, hi);
}

/*
 * Property, over random circles (their boundary jittering from one answer
 * to the next, the circle before as the one before) and helicopters
 * wandering across them: the hold never gives a route where the rule alone
 * gives none, every route it gives is the rule's own for the same kept
 * route, and a body is held only where the rule had the helicopter inside
 * it since its last release (clear by time, out by more than the margin on
 * the circle and on the one before, or a new deployment).  The reroutes
 * fall.
 */
TEST_CASE(the_hold_only_removes_routes_and_only_after_an_inside)
{
  unsigned plain_reroutes = 0, calm_reroutes = 0, held_answers = 0, answers = 0;
  for (int c = 0; c < 150; c++) {
    route_input_t in = base();
    in.step_deg = 3.0; /* 120 directions: the property, not the optimum, is tested */
    in.n = 1 + (size_t)hold_uni(0.0, 2.999);
    double r0[ROUTE_MAX_BODIES];
    for (size_t k = 0; k < in.n; k++) {
      double rr = hold_uni(300.0, 3000.0), d = k == 0 ? 0.0 : hold_uni(0.0, 4000.0);
      double b = hold_uni(0.0, 6.2832);
      in.c[k] = (route_circle_t){ d * sin(b), d * cos(b), rr, hold_uni(150.0, 500.0) };
      r0[k] = rr;
    }
    calm_release_t rel = { hold_uni(0.0, 0.05), hold_uni(0.0, 200.0) };
    double t0 = HOLD_T0;
    bool redeploy = hold_uni(0.0, 1.0) < 0.2; /* a new deployment half-way */
    hold_run_t plain, calm;
    hold_run_init(&plain);
    hold_run_init(&calm);
    bool ref_held[ROUTE_MAX_BODIES] = { false };
    route_circle_t prev[ROUTE_MAX_BODIES];
    /* the helicopter: a walk around the boundary of the last circle */
    size_t aim = in.n - 1;
    double ang = hold_uni(0.0, 6.2832), dist = in.c[aim].radius_m + hold_uni(-300.0, 300.0);
    for (int i = 0; i < 80; i++) {
      double now = 100.0 + 3.0 * i;
      if (redeploy && i == 40) {
        t0 += 3600.0;
        memset(ref_held, 0, sizeof ref_held); /* another timeline: nothing held */
      }
      /* each answer on a new pipeline: the boundary moves by up to 150 m */
      for (size_t k = 0; k < in.n; k++) {
        prev[k] = in.c[k];
        in.c[k].radius_m = r0[k] + hold_uni(-150.0, 150.0);
      }
      dist += hold_uni(-60.0, 60.0);
      ang += hold_uni(-0.02, 0.02);
      double he = in.c[aim].east_m + dist * sin(ang), hn = in.c[aim].north_m + dist * cos(ang);
      const route_circle_t *before[ROUTE_MAX_BODIES] = { NULL };
      for (size_t k = 0; k < in.n; k++)
        before[k] = i > 0 && hold_uni(0.0, 1.0) < 0.8 ? &prev[k] : NULL;
      double kept_before = calm.kept;
      route_choice_t cp = hold_answer_at(&plain, &in, he, hn, now, false, NULL, t0, &rel);
      route_choice_t cc = hold_answer_at(&calm, &in, he, hn, now, true, before, t0, &rel);
      answers++;
      /* the reference: the rule's own view, and the hold by its definition */
      bool any_held = false;
      for (size_t k = 0; k < in.n; k++) {
        calm_obs_t o = route_circle_obs(&in.c[k], he, hn, now);
        bool within_before = false;
        if (before[k]) {
          calm_obs_t ob = route_circle_obs(before[k], he, hn, now);
          within_before = ob.seen == CALM_INSIDE ||
                          (ob.seen == CALM_OUTSIDE &&
                           ob.margin_m <= fmax(rel.fraction * ob.radius_m, rel.min_m));
        }
        double release = fmax(rel.fraction * in.c[k].radius_m, rel.min_m);
        if (o.seen == CALM_INSIDE)
          ref_held[k] = true;
        else if (o.seen == CALM_CLEAR)
          ref_held[k] = false;
        else if (o.margin_m > release && !(release > 0.0 && within_before))
          ref_held[k] = false;
        bool expect = ref_held[k] && o.seen == CALM_OUTSIDE;
        CHECK(calm.in.held[k] == expect);
        any_held = any_held || calm.in.held[k];
      }
      held_answers += any_held;
      /* never a route where the rule gives none */
      if (cp == ROUTE_CHOICE_NONE)
        CHECK(cc == ROUTE_CHOICE_NONE);
      /* a route given with the hold is the rule's own for the same kept route */
      if (cc != ROUTE_CHOICE_NONE) {
        route_input_t rule = calm.in;
        memset(rule.held, 0, sizeof rule.held);
        route_candidate_t o2, b2, e2;
        CHECK(route_choose(&rule, kept_before, 0.0, &o2, &b2, &e2) == cc);
        CHECK(memcmp(&o2, &calm.out, sizeof o2) == 0);
      } else {
        CHECK(cp == ROUTE_CHOICE_NONE || any_held);
      }
    }
    plain_reroutes += plain.reroutes;
    calm_reroutes += calm.reroutes;
  }
  printf("hold: %u answers, %u held (no route where the rule alone gives one); reroutes "
         "%u -> %u\n", answers, held_answers, plain_reroutes, calm_reroutes);
  CHECK(held_answers > 0);
  CHECK(calm_reroutes < plain_reroutes);
}

/*
 * Calm departures (route_calm_depart).  The capsule's 1 km circle around
 * the landing point (safe at 400 s, 50 m/s); the route kept starts due
 * north at (0, 1000) and flies 20 s.  The helicopter at (3000, 1000) flies
 * its transit west along north = 1000 m (60 s).  A part's circle centred
 * at (1500, 1800), safe at 600 s, is 800 m from the transit's line: with a
 * radius above 800 m the transit enters it and the rule makes the
 * helicopter leave late enough to enter it only at 600 s, arriving at the
 * start 60 s after leaving: the departure jumps from 400 s to about 630 s.
 * Keep margin 20 s; the release margin max(2 % of the radius, 100 m) =
 * 100 m, as route_hold() sets it.
 */
static route_input_t depart_input(double part_radius_m, double now_s)
{
  route_input_t in = base();
  in.n = 2;
  in.name[0] = "capsule";
  in.name[1] = "cover";
  in.c[1] = (route_circle_t){ 1500.0, 1800.0, part_radius_m, 600.0 };
  in.from_heli = true;
  in.heli_east_m = 3000.0;
  in.heli_north_m = 1000.0;
  in.now_s = now_s;
  calm_hold_t h;
  calm_hold_reset(&h);
  route_hold(&h, &HOLD_REL, HOLD_T0, NULL, &in); /* outside both: only release_m[] */
  CHECK(!in.held[0] && !in.held[1]);
  return in;
}

/* The rule's departure for that geometry, in closed form: the transit
 * enters the part's circle sqrt(r^2 - 800^2) before its closest point to
 * the centre, 1500 m from the helicopter; it must get there at 600 s. */
static double depart_by_hand(double part_radius_m, double now_s)
{
  double at_start = now_s + 3000.0 / 50.0;
  if (part_radius_m <= 800.0)
    return fmax(400.0, at_start);
  double e = 1500.0 - sqrt(part_radius_m * part_radius_m - 800.0 * 800.0);
  return fmax(400.0, 600.0 - e / 50.0 + 3000.0 / 50.0);
}

TEST_CASE(a_circle_edge_jittering_across_the_transit_retimes_once)
{
  /* the edge 4 to 12 m either side of the transit on each new pipeline,
   * then off it by 150 m and 200 m: clear by the margin */
  const double r[] = { 790.0, 810.0, 792.0, 808.0, 796.0, 812.0, 788.0, 805.0,
                       795.0, 804.0, 791.0, 650.0, 600.0 };
  const size_t n = sizeof r / sizeof r[0];
  route_shown_t plain_shown = { 0 }, calm_shown = { 0 };
  unsigned plain_retimes = 0, calm_retimes = 0;
  double kept = NAN;
  for (size_t i = 0; i < n; i++) {
    double now = 100.0 + (double)i;
    route_input_t in = depart_input(r[i], now);
    route_candidate_t out;
    route_candidate(&in, 0.0, &out);
    CHECK(out.valid);
    CHECK_NEAR(out.depart_s, depart_by_hand(r[i], now), 1e-6, "closed form, rounding only");
    plain_retimes += route_change(&plain_shown, 0, true, out.distance_m, out.bearing_deg,
                                  out.arrive_s) == ROUTE_CHANGE_RETIMED;
    double rule = out.depart_s;
    route_calm_depart(&in, i == 0 ? ROUTE_CHOICE_FIRST : ROUTE_CHOICE_KEPT, 0.0, kept, 20.0,
                      &out);
    CHECK(out.depart_s >= rule);
    CHECK_NEAR(out.rule_depart_s, rule, 0.0, "the rule's departure is kept beside");
    CHECK_NEAR(out.arrive_s, out.depart_s + 20.0, 1e-9, "1000 m at 50 m/s");
    calm_retimes += route_change(&calm_shown, 0, true, out.distance_m, out.bearing_deg,
                                 out.arrive_s) == ROUTE_CHANGE_RETIMED;
    if (i == 1)
      CHECK_NEAR(out.depart_s, rule, 0.0, "the first crossing: the later departure at once");
    if (i >= 2 && i <= 10) {
      /* held at a later departure than the rule's at every non-crossing */
      CHECK(out.depart_s > 600.0);
      CHECK(r[i] > 800.0 || out.depart_kept);
    }
    if (i == n - 1) {
      /* 200 m clear of the transit: the rule's again (400 s) */
      CHECK(!out.depart_kept);
      CHECK_NEAR(out.depart_s, 400.0, 0.0, "the capsule's safe time");
    }
    kept = out.depart_s;
  }
  printf("jitter: re-timings %u by the rule, %u calm\n", plain_retimes, calm_retimes);
  CHECK(plain_retimes == 10); /* every crossing and uncrossing, then the release */
  /* the one jump to the late departure, and the release beyond the margin */
  CHECK(calm_retimes == 2);
}

TEST_CASE(a_departure_made_unsafe_is_retimed_at_once)
{
  /* kept at 420 s from a pipeline where the part was clear of the transit;
   * the new pipeline's part crosses it by 10 m: the rule's later departure
   * now, not the kept one */
  route_input_t in = depart_input(810.0, 100.0);
  route_candidate_t out;
  route_candidate(&in, 0.0, &out);
  double rule = out.depart_s;
  CHECK(rule > 600.0);
  CHECK(!route_calm_depart(&in, ROUTE_CHOICE_KEPT, 0.0, 420.0, 20.0, &out));
  CHECK(!out.depart_kept);
  CHECK_NEAR(out.depart_s, rule, 0.0, "the rule's, at once");
  /* the capsule's safe time put off past the kept departure: the same */
  route_input_t late = base();
  late.c[0].safe_time_s = 455.5;
  route_candidate(&late, 0.0, &out);
  CHECK(!route_calm_depart(&late, ROUTE_CHOICE_KEPT, 0.0, 420.0, 20.0, &out));
  CHECK_NEAR(out.depart_s, 455.5, 0.0, "the new safe time");
  /* kept later than the rule: kept while the earlier one is not 20 s
   * earlier on the grown circles (the transit clear by 10 m, not 100 m) */
  in = depart_input(790.0, 100.0);
  route_candidate(&in, 0.0, &out);
  CHECK_NEAR(out.depart_s, 400.0, 0.0, "the rule: clear of the part");
  CHECK(route_calm_depart(&in, ROUTE_CHOICE_KEPT, 0.0, 633.0, 20.0, &out));
  CHECK(out.depart_kept);
  CHECK_NEAR(out.depart_s, 633.0, 0.0, "kept");
  CHECK_NEAR(out.margin_expected_s, 500.0 - 653.0, 1e-9, "from the kept arrival");
  /* kept much later: the grown circles' departure (by hand: radius 890 m) */
  route_candidate(&in, 0.0, &out);
  CHECK(route_calm_depart(&in, ROUTE_CHOICE_KEPT, 0.0, 700.0, 20.0, &out));
  CHECK(!out.depart_kept);
  CHECK_NEAR(out.depart_s, depart_by_hand(890.0, 100.0), 1e-6, "the part grown by 100 m");
  /* the first route, none kept, or another path (5 degrees off): the
   * rule's, untouched */
  route_candidate(&in, 0.0, &out);
  route_candidate_t same = out;
  CHECK(!route_calm_depart(&in, ROUTE_CHOICE_FIRST, 0.0, 633.0, 20.0, &out));
  CHECK(!route_calm_depart(&in, ROUTE_CHOICE_KEPT, 0.0, NAN, 20.0, &out));
  CHECK(!route_calm_depart(&in, ROUTE_CHOICE_BETTER, 5.0, 633.0, 20.0, &out)); /* a reroute */
  CHECK(!route_calm_depart(&in, ROUTE_CHOICE_INVALID, 355.0, 633.0, 20.0, &out));
  CHECK(memcmp(&same, &out, sizeof out) == 0);
  /* a route replacing the kept one 4.9 degrees off is the same path: calm */
  CHECK(route_calm_depart(&in, ROUTE_CHOICE_BETTER, 355.1, 633.0, 20.0, &out));
  CHECK(out.depart_kept);
}

/* Whether a helicopter flying c from (he, hn) leaving at c->transit_depart_s,
 * waiting at the start until c->depart_s, is ever more than tol_m inside a
 * circle of in before its safe time: sampled every 2 m of flight. */
static bool flies_through_a_pipeline(const route_input_t *in, const route_candidate_t *c,
                                     double tol_m)
{
  const double legs[2][5] = {
    { in->heli_east_m, in->heli_north_m, c->start_east_m, c->start_north_m, c->transit_depart_s },
    { c->start_east_m, c->start_north_m, in->land_east_m, in->land_north_m, c->depart_s },
  };
  for (int l = in->from_heli ? 0 : 1; l < 2; l++) {
    double len = hypot(legs[l][2] - legs[l][0], legs[l][3] - legs[l][1]);
    int n = (int)ceil(len / 2.0);
    for (int i = 0; i <= n; i++) {
      double f = n ? (double)i / n : 0.0;
      double e = legs[l][0] + f * (legs[l][2] - legs[l][0]);
      double no = legs[l][1] + f * (legs[l][3] - legs[l][1]);
      double t = legs[l][4] + f * len / in->speed_mps;
      for (size_t k = 1; k < in->n; k++)
        if (hypot(e - in->c[k].east_m, no - in->c[k].north_m) < in->c[k].radius_m - tol_m &&
            t < in->c[k].safe_time_s - 1e-6)
          return true;
    }
  }
  return false;
}

/*
 * Property over random circles (one to three parts, boundaries jittering
 * by up to 120 m per answer, safe times by up to 10 s) and a helicopter
 * drifting around: every published departure (route_choose() and
 * route_calm_depart(), as the route planner) is at or after the rule's for
 * the published bearing under the current input, and the route flown from
 * it (transit, wait at the start, the leg) enters no part's circle before
 * its safe time, sampled every 2 m (an independent check of the rule); the
 * re-timings fall against the same choice of routes with the rule's
 * departures.
 */
TEST_CASE(calm_departures_are_never_earlier_than_the_rule)
{
  uint64_t rng = 0x1919u;
  unsigned plain_retimes = 0, calm_retimes = 0, kept_later = 0, answers = 0;
  for (int c = 0; c < 60; c++) {
    route_input_t in = base();
    in.step_deg = 6.0; /* 60 directions: the property, not the optimum */
    in.n = 2 + (size_t)test_uni(&rng, 0.0, 2.999);
    double r0[ROUTE_MAX_BODIES], s0[ROUTE_MAX_BODIES];
    for (size_t k = 1; k < in.n; k++) {
      double a = test_uni(&rng, 0.0, 6.2832), d = test_uni(&rng, 1500.0, 4000.0);
      in.c[k] = (route_circle_t){ d * sin(a), d * cos(a), 0.0, 0.0 };
      r0[k] = test_uni(&rng, 400.0, 1500.0);
      s0[k] = test_uni(&rng, 420.0, 650.0);
    }
    double ha = test_uni(&rng, 0.0, 6.2832), hd = test_uni(&rng, 4000.0, 7000.0);
    route_shown_t ps = { 0 }, cs = { 0 };
    double kept_b = NAN, kept_d = NAN, plain_b = NAN;
    calm_hold_t h;
    calm_hold_reset(&h);
    for (int i = 0; i < 40; i++) {
      double now = 100.0 + 2.0 * i;
      for (size_t k = 1; k < in.n; k++) {
        in.c[k].radius_m = r0[k] + test_uni(&rng, -120.0, 120.0);
        in.c[k].safe_time_s = s0[k] + test_uni(&rng, -10.0, 10.0);
      }
      ha += test_uni(&rng, -0.03, 0.03);
      in.from_heli = true;
      in.heli_east_m = hd * sin(ha);
      in.heli_north_m = hd * cos(ha);
      in.now_s = now;
      route_hold(&h, &HOLD_REL, HOLD_T0, NULL, &in);
      route_candidate_t out, best, east, pout;
      route_choice_t ch = route_choose(&in, kept_b, 20.0, &out, &best, &east);
      /* the same route without calm departures (the rule's departure for
       * the same choice of route): what they alone change */
      route_choice_t pch = route_choose(&in, plain_b, 20.0, &pout, &best, &east);
      plain_b = pch == ROUTE_CHOICE_NONE ? (double)NAN : pout.bearing_deg;
      route_calm_depart(&in, ch, kept_b, kept_d, 20.0, &out);
      bool pok = pch != ROUTE_CHOICE_NONE, ok = ch != ROUTE_CHOICE_NONE;
      plain_retimes += route_change(&ps, pok ? 0 : 1, pok, pok ? pout.distance_m : (double)NAN,
                                    pok ? pout.bearing_deg : (double)NAN,
                                    pok ? pout.arrive_s : (double)NAN) == ROUTE_CHANGE_RETIMED;
      calm_retimes += route_change(&cs, ok ? 0 : 1, ok, ok ? out.distance_m : (double)NAN,
                                   ok ? out.bearing_deg : (double)NAN,
                                   ok ? out.arrive_s : (double)NAN) == ROUTE_CHANGE_RETIMED;
      answers++;
      if (!ok) {
        kept_b = kept_d = NAN;
        continue;
      }
      /* the rule for the published bearing under this input */
      route_candidate_t rule;
      route_candidate(&in, out.bearing_deg, &rule);
      CHECK(rule.valid);
      CHECK(out.depart_s >= rule.depart_s);
      CHECK_NEAR(out.rule_depart_s, rule.depart_s, 0.0, "the same rule");
      CHECK_NEAR(out.transit_depart_s, rule.transit_depart_s, 0.0, "the transit is the rule's");
      CHECK_NEAR(out.arrive_s, out.depart_s + out.flight_time_s, 1e-9, "depart + flight");
      /* 1 m: the rule's own tolerance at the transit's end (entry_offset) */
      CHECK(!flies_through_a_pipeline(&in, &out, 1.0));
      kept_later += out.depart_s > rule.depart_s;
      kept_b = out.bearing_deg;
      kept_d = out.depart_s;
    }
  }
  printf("calm departures: %u answers, %u later than the rule; re-timings %u -> %u\n",
         answers, kept_later, plain_retimes, calm_retimes);
  CHECK(kept_later > 0);
  CHECK(calm_retimes < plain_retimes);
}
