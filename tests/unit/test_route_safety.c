/*
 * One answer across processes: the route planner and the safety monitor
 * judge the same pipelines by the same rules.  Over random pipelines
 * (reached, passed and unreached levels, radii, centres and safe times
 * drawn without any physical order), random helicopter positions and
 * times, every route the planner would publish is flown in time (the wait
 * where the helicopter is, the transit, the hold at the start, the straight
 * leg), and at every sampled moment the safety decision, given the
 * helicopter there and then, calls no body "at risk".  Review item 2: the
 * demo showed "AT RISK" beside "fly straight to it".
 */
#include "harness.h"

#include <stdint.h>
#include <string.h>

#include "fp/geodesy.h"
#include "geo_point.h"
#include "route/route.h"
#include "safety/safety.h"
#include "test_pipeview.h"
#include "test_rng.h"

static const double O_LAT = 42.03, O_LON = 111.36, SITE = 1260.0, T0 = 1.8e9;
static const double H_WORK = 2000.0, STEP = 100.0;
#define NL 41 /* 0 .. 4000 m */

static uint64_t rng = 0x2385u;

static double uni(double lo, double hi)
{
  return test_uni(&rng, lo, hi);
}

static pv_pipeline_t pipes[3];

/* A random pipeline: reached from the ground to a random top (above or
 * below the working altitude), then passed or unreached; every figure a
 * random walk or drawn anew, so that no monotony is assumed. */
static void random_pipeline(pv_pipeline_t *p, const char *name, double land_e, double land_n)
{
  memset(p, 0, offsetof(pv_pipeline_t, level));
  test_pv_ok(p, name, T0, T0 + 10.0, O_LAT, O_LON, SITE);
  p->exp_land_east_m = land_e;
  p->exp_land_north_m = land_n;
  p->exp_land_time_s = uni(400.0, 900.0);
  p->latest_land_time_s = p->exp_land_time_s + uni(0.0, 200.0);
  p->n = NL;
  int top = (int)uni(12.0, (double)NL); /* highest reached level */
  bool passed = uni(0.0, 1.0) < 0.4;
  double e = land_e + uni(-3000.0, 3000.0), n = land_n + uni(-3000.0, 3000.0);
  double r = uni(300.0, 9000.0), safe = uni(100.0, 1000.0);
  bool wild = uni(0.0, 1.0) < 0.3; /* figures drawn anew per level */
  double t_pass = uni(0.0, 600.0);
  for (int k = 0; k < NL; k++) {
    pv_level_t *l = &p->level[k];
    l->h_agl_m = STEP * k;
    if (k > top) {
      *l = (pv_level_t){ .h_agl_m = l->h_agl_m,
                         .state = passed ? PV_LEVEL_PASSED : PV_LEVEL_NOT_REACHED,
                         .radius_m = NAN, .safe_time_s = NAN, .earliest_time_s = NAN,
                         .east_m = NAN, .north_m = NAN,
                         .passed_time_s = passed ? t_pass + uni(0.0, 5.0) : (double)NAN };
      continue;
    }
    if (wild) {
      e = land_e + uni(-15000.0, 15000.0);
      n = land_n + uni(-15000.0, 15000.0);
      r = uni(0.0, 9000.0);
      safe = uni(50.0, 1200.0);
    } else {
      e += uni(-400.0, 400.0);
      n += uni(-400.0, 400.0);
      r = fmax(0.0, r + uni(-300.0, 300.0));
      safe = fmax(10.0, safe + uni(-40.0, 30.0));
    }
    *l = (pv_level_t){ .h_agl_m = l->h_agl_m, .state = PV_LEVEL_REACHED, .radius_m = r,
                       .safe_time_s = safe, .earliest_time_s = safe - uni(0.0, 200.0),
                       .east_m = e, .north_m = n, .passed_time_s = NAN };
    /* containment radii at 0.9 and 0.97 from r alone (the random stream,
     * and so the envelope cases' figures, stay as they were): the 0.97
     * upper bound somewhere in [0.5 r, r] */
    double f = 0.5 + 0.5 * fmod(0.618034 * (k + 1) + r * 1e-3, 1.0);
    l->n_contain = 2;
    l->contain[0] = (pv_containment_t){ 0.9, 0.4 * r, PV_BOUND_FORMED, PV_BOUND_FORMED,
                                        0.3 * r, 0.45 * r, 498 };
    l->contain[1] = (pv_containment_t){ 0.97, 0.45 * r, PV_BOUND_FORMED, PV_BOUND_FORMED,
                                        0.4 * r, f * r, 498 };
  }
}

/* The helicopter at ENU (e, n) of the frame, H_WORK above the site, at t
 * seconds after the time origin. */
static safety_heli_t at(double e, double n, double t)
{
  safety_heli_t s = { T0 + t, 0, 0, 0 };
  test_geo_point(O_LAT, O_LON, SITE, e, n, H_WORK, &s.lat_deg, &s.lon_deg, &s.alt_m);
  return s;
}

/* Where the helicopter flying candidate c of input in is at t. */
static void position(const route_input_t *in, const route_candidate_t *c, double t, double *e,
                     double *n)
{
  double t_at_start = c->transit_depart_s + c->transit_time_s;
  if (t <= c->transit_depart_s) {
    *e = in->heli_east_m;
    *n = in->heli_north_m;
  } else if (t < t_at_start) {
    double f = (t - c->transit_depart_s) / c->transit_time_s;
    *e = in->heli_east_m + f * (c->start_east_m - in->heli_east_m);
    *n = in->heli_north_m + f * (c->start_north_m - in->heli_north_m);
  } else if (t <= c->depart_s || c->distance_m <= 0.0) {
    *e = c->start_east_m;
    *n = c->start_north_m;
  } else {
    double f = fmin((t - c->depart_s) * in->speed_mps / c->distance_m, 1.0);
    *e = c->start_east_m + f * (in->land_east_m - c->start_east_m);
    *n = c->start_north_m + f * (in->land_north_m - c->start_north_m);
  }
}

/* What flying the routes of the random cases found. */
typedef struct flown {
  int cases, routed, none, checked, risky_now, waited, at_risk, kept, calm;
  int verdicts[4];
  char first[512]; /* the first at-risk moment, described */
} flown_t;

/* Plan and fly 1500 random cases (the same ones every call) with the
 * route planner's circles grown by margin_m and margin_s, and under the
 * paper's rule when asked; every moment judged by the safety decision.
 * kept: fly route_choose()'s answer for a route kept from before at a
 * random bearing (any margin: the kept one whenever it is valid) rather
 * than the best; calm (with kept): then route_calm_depart()'s departure
 * for a departure published before drawn 60 s before to 120 s after the
 * rule's (release margin 100 m, keep margin 20 s). */
static flown_t fly_random_cases_kept(double margin_m, double margin_s, bool paper_rule,
                                     const pv_definition_t *plan_def,
                                     const pv_definition_t *fly_def, bool kept, bool calm)
{
  static const char *const names[3] = { "capsule", "cover", "drogue" };
  static route_crossing_t store[3][PV_MAX_CROSSINGS];
  flown_t r;
  memset(&r, 0, sizeof r);
  rng = 0x2385u;
  for (int trial = 0; trial < 1500; trial++) {
    double le = uni(-5000.0, 20000.0), ln = uni(-5000.0, 5000.0);
    for (int k = 0; k < 3; k++)
      random_pipeline(&pipes[k], names[k], le, ln);
    const pv_pipeline_t *ps[3] = { &pipes[0], &pipes[1], &pipes[2] };
    route_input_t in;
    size_t bad;
    const char *why = route_input_from_pipelines(ps, names, 3, H_WORK, margin_m, margin_s,
                                                 plan_def, store, &in, &bad);
    if (why)
      harness_fail(__FILE__, __LINE__, "trial %d: %s (%s)", trial, why, names[bad]);
    in.speed_mps = 260.0 / 3.6;
    in.step_deg = 2.0;
    in.separation_m = 1000.0;
    in.from_heli = true;
    in.paper_rule = paper_rule;
    in.heli_east_m = le + uni(-30000.0, 30000.0);
    in.heli_north_m = ln + uni(-30000.0, 30000.0);
    in.now_s = uni(0.0, 900.0);
    r.cases++;
    safety_clock_t clk = { T0 + in.now_s, 1e5, 5.0 };
    safety_advisory_t a;
    safety_heli_t h0 = at(in.heli_east_m, in.heli_north_m, in.now_s);
    safety_check(&h0, names, 3, ps, &clk, fly_def, &a);
    r.risky_now += a.overall == SAFETY_AT_RISK;
    route_candidate_t best, east;
    if (kept) {
      route_candidate_t b;
      double kb = 2.0 * floor(uni(0.0, 180.0)); /* on the 2 deg grid */
      route_choice_t ch = route_choose(&in, kb, 1e9, &best, &b, &east);
      if (ch == ROUTE_CHOICE_NONE) {
        r.none++;
        continue;
      }
      r.kept += ch == ROUTE_CHOICE_KEPT;
      if (calm) {
        for (size_t k = 0; k < in.n; k++)
          in.release_m[k] = 100.0;
        double rule = best.depart_s;
        r.calm += route_calm_depart(&in, ch, kb, rule + uni(-60.0, 120.0), 20.0, &best);
      }
    } else if (!route_plan(&in, &best, &east)) {
      r.none++;
      continue;
    }
    r.routed++;
    r.waited += best.transit_depart_s > in.now_s;
    /* Fly it: 600 moments from now to the arrival, and every corner. */
    double t_end = best.arrive_s;
    double corners[4] = { best.transit_depart_s, best.transit_depart_s + best.transit_time_s,
                          best.depart_s, best.arrive_s };
    for (int i = 0; i <= 604; i++) {
      double t = i <= 600 ? in.now_s + (t_end - in.now_s) * i / 600.0 : corners[i - 601];
      double e, n;
      position(&in, &best, t, &e, &n);
      safety_heli_t h = at(e, n, t);
      clk.now_utc_s = h.t_utc_s;
      safety_check(&h, names, 3, ps, &clk, fly_def, &a);
      r.checked++;
      for (size_t k = 0; k < a.n; k++) {
        r.verdicts[a.body[k].verdict]++;
        if (a.body[k].verdict == SAFETY_AT_RISK && r.at_risk++ == 0)
          snprintf(r.first, sizeof r.first, "trial %d: the route (start %.0f deg, leave %.1f "
                   "s, arrive %.1f s) is at (%.0f, %.0f) m at %.1f s, where the monitor says "
                   "%s: %s", trial, best.bearing_deg, best.depart_s, best.arrive_s, e, n, t,
                   a.body[k].body, a.body[k].reason);
      }
    }
  }
  return r;
}

static flown_t fly_random_cases(double margin_m, double margin_s, bool paper_rule,
                                const pv_definition_t *plan_def, const pv_definition_t *fly_def)
{
  return fly_random_cases_kept(margin_m, margin_s, paper_rule, plan_def, fly_def, false, false);
}

static bool routed_enough(const flown_t *r)
{
  return r->routed > 500 && r->waited > 50 && r->none > 20;
}

TEST_CASE(no_route_passes_where_the_monitor_says_at_risk)
{
  flown_t r = fly_random_cases(ROUTE_MARGIN_M, ROUTE_MARGIN_S, false, NULL, NULL);
  printf("verdicts along the routes: %d safe by time, %d safe by distance, %d at risk, %d no "
         "data\n", r.verdicts[0], r.verdicts[1], r.verdicts[2], r.verdicts[3]);
  printf("%d random cases: %d routes flown (%d waited before leaving), %d without a route; "
         "%d moments judged; %d helicopters at risk where they were\n", r.cases, r.routed,
         r.waited, r.none, r.checked, r.risky_now);
  if (r.at_risk)
    harness_fail(__FILE__, __LINE__, "%d body-moments at risk; the first: %s", r.at_risk,
                 r.first);
  /* the property is not empty: routes were flown, some had to wait, and
   * some helicopters started at risk (they got no route) */
  CHECK(routed_enough(&r));
}

/* The kept routes (calm: with calm departures) flown; fails on any
 * body-moment at risk. */
static flown_t fly_kept_never_at_risk(bool calm)
{
  flown_t r = fly_random_cases_kept(ROUTE_MARGIN_M, ROUTE_MARGIN_S, false, NULL, NULL, true,
                                    calm);
  printf("%d random cases: %d routes flown, %d of them kept at a random bearing, %d without a "
         "route, %d with a departure other than the rule's; %d moments judged\n", r.cases,
         r.routed, r.kept, r.none, r.calm, r.checked);
  if (r.at_risk)
    harness_fail(__FILE__, __LINE__, "%d body-moments at risk; the first: %s", r.at_risk,
                 r.first);
  return r;
}

/* A route kept from before (route_choose() with a random start bearing,
 * re-timed for the current pipelines) keeps the same rule: the keep-or-
 * replace decision never publishes what the monitor calls at risk. */
TEST_CASE(kept_routes_pass_nowhere_the_monitor_says_at_risk)
{
  flown_t r = fly_kept_never_at_risk(false);
  CHECK(routed_enough(&r) && r.kept > 500);
}

/* The same kept routes with calm departures (route_calm_depart(): a
 * departure published before, earlier or later than the rule's, kept or
 * replaced): the departure published is never one the monitor then finds
 * at risk along the route. */
TEST_CASE(calm_departures_pass_nowhere_the_monitor_says_at_risk)
{
  flown_t r = fly_kept_never_at_risk(true);
  CHECK(routed_enough(&r) && r.calm > 200);
}

/* The property above can fail: the same cases flown without the margins
 * (the route then holds and enters on the circle itself, which the monitor
 * counts as inside) and under the paper's rule (leave at the capsule's safe
 * time, through the parts' pipelines) are caught at risk. */
TEST_CASE(the_flight_check_catches_routes_that_break_the_rule)
{
  flown_t bare = fly_random_cases(0.0, 0.0, false, NULL, NULL);
  flown_t paper = fly_random_cases(ROUTE_MARGIN_M, ROUTE_MARGIN_S, true, NULL, NULL);
  printf("at-risk body-moments: %d without the margins, %d under the paper's rule\n",
         bare.at_risk, paper.at_risk);
  CHECK(bare.at_risk > 0 && paper.at_risk > bare.at_risk);
}

/* Issue 11: the route planner and the monitor decide on the mission's
 * stated definition.  Under containment p = 0.97 (the upper bound, smaller
 * than the envelope) the routes keep out of what the monitor, under the same
 * definition, calls at risk; the same routes judged under the envelope are
 * caught at risk, so the definition changed the routes (they pass closer),
 * and a definition the pipelines cannot answer gives no route at all. */
TEST_CASE(routes_keep_the_rule_under_the_containment_definition)
{
  const pv_definition_t c97 = { PV_DEF_CONTAINMENT, 0.97 }, env = { PV_DEF_ENVELOPE, NAN };
  flown_t r = fly_random_cases(ROUTE_MARGIN_M, ROUTE_MARGIN_S, false, &c97, &c97);
  flown_t cross = fly_random_cases(ROUTE_MARGIN_M, ROUTE_MARGIN_S, false, &c97, &env);
  printf("containment 0.97: %d routes flown, %d without; at-risk body-moments %d, judged "
         "under the envelope %d\n", r.routed, r.none, r.at_risk, cross.at_risk);
  if (r.at_risk)
    harness_fail(__FILE__, __LINE__, "%d body-moments at risk; the first: %s", r.at_risk,
                 r.first);
  CHECK(routed_enough(&r));
  CHECK(cross.at_risk > 0);
  /* no radius at the decision's probability: no route, saying why, for
   * the first body reached about the working altitude */
  static const char *const names[3] = { "capsule", "cover", "drogue" };
  const pv_pipeline_t *ps[3] = { &pipes[0], &pipes[1], &pipes[2] };
  int jw = (int)(H_WORK / STEP), first = -1;
  rng = 0x2385u;
  for (int trial = 0; trial < 50 && first < 0; trial++)
    for (int k = 0; k < 3; k++) {
      random_pipeline(&pipes[k], names[k], 1000.0, 0.0);
      if (first < 0 && pipes[k].level[jw - 1].state == PV_LEVEL_REACHED)
        first = k;
    }
  CHECK(first >= 0);
  route_input_t in;
  size_t bad = 9;
  const pv_definition_t c99 = { PV_DEF_CONTAINMENT, 0.99 };
  const char *why = route_input_from_pipelines(ps, names, 3, H_WORK, ROUTE_MARGIN_M,
                                               ROUTE_MARGIN_S, &c99, NULL, &in, &bad);
  CHECK(why && strstr(why, "no containment radius") && bad == (size_t)first);
  /* an upper bound not formed at the working altitude */
  for (int k = 0; k < NL; k++) {
    pipes[first].level[k].contain[1].hi_state = PV_BOUND_TOO_FEW_SAMPLES;
    pipes[first].level[k].contain[1].radius_hi_m = NAN;
  }
  why = route_input_from_pipelines(ps, names, 3, H_WORK, ROUTE_MARGIN_M, ROUTE_MARGIN_S, &c97,
                                   NULL, &in, &bad);
  CHECK(why && strstr(why, "upper bound") && bad == (size_t)first);
  /* the envelope still answers */
  CHECK(route_input_from_pipelines(ps, names, 3, H_WORK, ROUTE_MARGIN_M, ROUTE_MARGIN_S, &env,
                                   NULL, &in, &bad) == NULL);
}
