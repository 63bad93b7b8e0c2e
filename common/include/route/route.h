/*
 * The search-route study of Zou 2024 (section 3) at the helicopter's working
 * altitude: candidate start points on the outer boundary of the union of
 * the bodies' pipeline circles, in every direction around the capsule's
 * expected landing point; a straight flight from there to that point,
 * leaving at the capsule's safe time at the working altitude; its distance,
 * flight time and arrival against the capsule's expected and latest
 * landing; and the collision-risk index of eq. (17) exactly as printed.  A
 * candidate that would enter another body's circle before that body's safe
 * time there waits at the start point until it would not (the paper's own
 * reading, leaving at the capsule's safe time, is an option).  No DDS here.
 *
 * Because eq. (17) as printed grows with the distance from the parts, a
 * second risk is grounded in the samples: the Koopman-weighted probability
 * that a part is in the working-altitude band within a separation distance
 * of the helicopter while the helicopter flies the route, summed over the
 * parts (docs/model.md, "Search route").
 *
 * From a helicopter's position, the route adds the transit leg to the start
 * point: the helicopter leaves now (or later, so that the transit enters no
 * body's pipeline before that body's safe time) and holds at the start
 * point until the route may begin.  A helicopter already inside a pipeline
 * before its safe time gets no route: the safety advisory comes first; so
 * does one held inside it by the calm hold (route_hold()).
 */
#ifndef ROUTE_ROUTE_H
#define ROUTE_ROUTE_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/calm.h"
#include "fp/mission.h"
#include "fp/pipeview.h"

#define ROUTE_MAX_BODIES PV_MAX_BODIES

/* How the route keeps clear of what the safety monitor calls "at risk"
 * (inside the radius or on it, not after the safe time, at the helicopter's
 * height): every circle grown by ROUTE_MARGIN_M and its safe time put off
 * by ROUTE_MARGIN_S, and each taken over the working altitude and
 * ROUTE_BAND_M either side, so that a helicopter a little off the working
 * altitude is judged by the monitor with no pipeline the route did not keep
 * out of (test_route_safety). */
#define ROUTE_MARGIN_M 5.0
#define ROUTE_MARGIN_S 1.0
#define ROUTE_BAND_M 1.0

/* One body's pipeline at the working altitude. */
typedef struct route_circle {
  double east_m, north_m;   /* expected position */
  double radius_m;
  double safe_time_s;       /* after deployment */
} route_circle_t;

/* One sampled trajectory of a part in the working-altitude band. */
typedef struct route_crossing {
  double t_in_s, t_out_s;   /* enters and leaves the band, after deployment */
  double east_m, north_m;   /* where it crosses the working altitude */
  double weight;            /* Koopman weight; a body's sampled weights sum to 1 */
} route_crossing_t;

typedef struct route_input {
  size_t n;                 /* circles; [0] the capsule, the others the parts */
  route_circle_t c[ROUTE_MAX_BODIES];
  const char *name[ROUTE_MAX_BODIES];      /* for messages; NULL: "body k" */
  double land_east_m, land_north_m;        /* the capsule's expected landing */
  double expected_landing_s, latest_landing_s;
  double speed_mps;         /* 260 km/h = 72.2 m/s in the paper */
  double step_deg;          /* direction step of the candidates */
  /* the parts' samples (index as c[]; [0] unused), n_cross 0: none */
  const route_crossing_t *cross[ROUTE_MAX_BODIES];
  size_t n_cross[ROUTE_MAX_BODIES];
  double separation_m;      /* "near" */
  /* false (the rule): the departure waits until the route enters no part's
   * pipeline before that part's safe time.  true: the paper's reading, leave
   * at the capsule's safe time and only score the parts by the risks. */
  bool paper_rule;
  /* a helicopter's position and the time now (after deployment) */
  bool from_heli;
  double heli_east_m, heli_north_m, now_s;
  /* the calm hold (route_hold()): the helicopter taken as inside circle k
   * although the rule finds it outside, by less than release_m[k] here or
   * on the body's pipeline before; all false: the rule alone */
  bool held[ROUTE_MAX_BODIES];
  double release_m[ROUTE_MAX_BODIES];
} route_input_t;

typedef struct route_candidate {
  bool valid;
  char why[192];            /* why invalid */
  double bearing_deg;       /* compass bearing of the start from the landing point */
  double heading_deg;       /* compass heading flown (start -> landing point) */
  double start_east_m, start_north_m;
  double distance_m, flight_time_s;
  double depart_s, arrive_s; /* after deployment */
  int held_by;               /* what sets depart_s: 0 the capsule's safe time, k > 0
                                part k's, -1 the helicopter reaching the start */
  double margin_expected_s;  /* expected landing - arrival (> 0: arrives first) */
  double risk_printed;       /* eq. (17) as printed, m^2 */
  double risk_samples;       /* sum over parts of P(near); NAN without samples */
  double transit_distance_m, transit_time_s; /* from the helicopter (from_heli) */
  double transit_depart_s;   /* when to leave for the start point */
  double rule_depart_s;      /* the rule's departure: depart_s but after
                                route_calm_depart() */
  bool depart_kept;          /* depart_s is the one published before, later than the
                                rule's (route_calm_depart) */
} route_candidate_t;

/*
 * The pipelines at the working altitude h_work_m as route_plan() takes
 * them, with the safety decision's own look-up under the same definition
 * def (pv_at_height_by; NULL: the envelope) at h_work_m
 * and ROUTE_BAND_M either side: per body the circle holding every REACHED
 * answer, grown by margin_m, with their latest safe time plus margin_s (the
 * route planner passes ROUTE_MARGIN_M and ROUTE_MARGIN_S); a body passed or never at those heights keeps nothing out
 * (radius 0 at the landing point, safe time -inf); a part's sampled
 * crossings of the working altitude are copied to store[k] (when the
 * pipeline's crossing altitude is h_work_m).  p[0] is the capsule; every
 * p[k] non-NULL and trusted (pv_distrust) by the caller.  Fills in->n, c,
 * name, cross, n_cross, the landing point and times; the caller sets speed,
 * step, separation and the helicopter.  NULL, or why the pipelines cannot
 * be combined or a body has no radius under def there (*bad: which body),
 * with *in then meaningless.
 */
const char *route_input_from_pipelines(const pv_pipeline_t *const *p, const char *const *names,
                                       size_t n, double h_work_m, double margin_m,
                                       double margin_s, const pv_definition_t *def,
                                       route_crossing_t (*store)[PV_MAX_CROSSINGS],
                                       route_input_t *in, size_t *bad);

/* route_input_from_pipelines() as the mission sets it up: the one way the
 * route planner and the predictor's offline exports plan.  At the mission's
 * working altitude with the route planner's margins (ROUTE_MARGIN_M,
 * ROUTE_MARGIN_S), then the mission's speed, bearing step and separation;
 * the caller adds the helicopter, if any.  Returns as above. */
const char *route_input_from_mission(const pv_pipeline_t *const *p, const char *const *names,
                                     size_t n, const mission_t *m, const pv_definition_t *def,
                                     route_crossing_t (*store)[PV_MAX_CROSSINGS],
                                     route_input_t *in, size_t *bad);

/*
 * Where a helicopter at (east_m, north_m) is, now_s after deployment,
 * against circle c by the route's own rule, the one every candidate keeps:
 * CALM_CLEAR at or after the circle's safe time, CALM_INSIDE strictly
 * inside it before (no route from there: follow the safety advisory), else
 * CALM_OUTSIDE by its distance beyond the radius.
 */
calm_obs_t route_circle_obs(const route_circle_t *c, double east_m, double north_m,
                            double now_s);

/*
 * Calm routes, the hold: the calm rule of fp/calm.h (the safety monitor's)
 * on route_circle_obs() of the helicopter of in (in->from_heli; without it
 * nothing changes) for each body k: held inside circle k (in->held[k],
 * in->release_m[k] the margin) while h holds it there, released only
 * beyond calm_release_margin() of the circle on in->c[k] and, when
 * before[k] is given (before NULL or before[k] NULL: none), on that circle
 * of the body's previous pipeline of the same deployment.  t_origin_utc_s
 * is the pipelines' time origin.  A held body makes every candidate
 * invalid, as inside does: only routes that the rule alone would also give
 * are given, and none later than under the rule (no hold starts but where
 * the rule finds the helicopter inside).
 */
void route_hold(calm_hold_t *h, const calm_release_t *rel, double t_origin_utc_s,
                const route_circle_t *const *before, route_input_t *in);

/* The candidate starting in direction bearing_deg from the landing point. */
void route_candidate(const route_input_t *in, double bearing_deg, route_candidate_t *out);

/* The best valid candidate over all directions (earliest arrival at the
 * landing point, i.e. the shortest flight without a helicopter position;
 * then the lower sample risk, then the lower printed risk), and the
 * due-east one for comparison.  Returns false
 * when no direction gives a valid route (best->why says the last reason). */
bool route_plan(const route_input_t *in, route_candidate_t *best, route_candidate_t *due_east);

/*
 * Calm routes: what a route planner publishes for a helicopter that was
 * given a route before.  The published route is named by its start bearing
 * (the direction the helicopter comes in from); kept, it is that bearing's
 * candidate under the current input (the start on the current union's
 * boundary, the departure re-timed by the same rules as every candidate),
 * so a kept route keeps the rules for the current pipelines as surely as
 * the best does.  It is kept while it is valid and the best does not arrive
 * keep_margin_s or more earlier; replaced at once when it is not valid.
 */
typedef enum route_choice {
  ROUTE_CHOICE_FIRST,   /* no route was kept: the best */
  ROUTE_CHOICE_KEPT,    /* the kept bearing, re-timed: valid, the best not margin earlier */
  ROUTE_CHOICE_INVALID, /* the kept bearing keeps the rules no more: the best */
  ROUTE_CHOICE_BETTER,  /* the best arrives at least keep_margin_s earlier: the best */
  ROUTE_CHOICE_NONE     /* no direction keeps the rules (route_plan() false) */
} route_choice_t;

/* A short name for each choice ("first", "kept", ...), for messages. */
const char *route_choice_name(route_choice_t c);

/*
 * The route to publish (*out, with its risks), route_plan()'s best and the
 * due-east one for comparison: with kept_bearing_deg NaN (no route kept)
 * the best; else as above.  keep_margin_s >= 0 (0: the best whenever it
 * arrives no later than the kept one).  Deterministic: the same inputs give
 * the same answer.  On ROUTE_CHOICE_NONE, out->why says the last reason.
 */
route_choice_t route_choose(const route_input_t *in, double kept_bearing_deg,
                            double keep_margin_s, route_candidate_t *out,
                            route_candidate_t *best, route_candidate_t *due_east);

/*
 * Calm departures: the departure to publish for the route route_choose()
 * gave (*out, choice its answer) when the route published before started
 * at kept_bearing_deg with the departure kept_depart_s (NaN: none) and
 * this one is on the same path (its start bearing within
 * ROUTE_REROUTE_DEG, what route_change() counts as a re-timing, not a
 * reroute: the kept route re-timed, or one replacing it a few degrees off).  Hysteresis on the safe
 * side only, on the rule's own candidate: a departure the rule makes later
 * than the kept one (the kept one would enter a body's pipeline before its
 * safe time, or the helicopter cannot be at the start by then) is taken at
 * once; an earlier one is offered only when the same bearing's candidate
 * with every circle grown by in->release_m[k] for the timing (the calm
 * hold's release margin, route_hold(); 0: the circles as they are) departs
 * keep_margin_s or more before the kept one, and then that candidate's
 * departure is published; else the kept one (out->depart_kept).  So a
 * circle edge jittering across the route within the release margin moves
 * the departure once, not at every pipeline.  Never earlier than the
 * rule's departure for the current input; the start, the transit and its
 * departure stay the rule's (the helicopter waits longer at the start).
 * Updates the departure, arrival, expected margin and risks of *out;
 * returns whether the departure differs from the rule's.  ROUTE_CHOICE_NONE
 * or _FIRST, or another path, leave *out as it is (the rule's).
 * route_choose() never reads the departure kept, so the choice of route is
 * the same with and without this.
 */
bool route_calm_depart(const route_input_t *in, route_choice_t choice, double kept_bearing_deg,
                       double kept_depart_s, double keep_margin_s, route_candidate_t *out);

/* Zou 2024, eq. (17) as printed: the integral along the straight segment
 * from a to b of the distances to the points p[k] (the parts' expected
 * positions), by composite Simpson's rule on n intervals. */
double route_risk_printed(double ae, double an, double be, double bn, const double (*p)[2],
                          size_t np, int n);

/* The sample risk of flying from S (at t0, speed v, toward L): sum over the
 * sets of sum of weights of the crossings whose band interval meets the
 * flight at a moment the helicopter is within sep of the crossing point. */
double route_risk_samples(double se, double sn, double le, double ln, double t0, double v,
                          const route_crossing_t *const *cross, const size_t *n_cross,
                          size_t n_sets, double sep);

/*
 * A change of a published route as a crew sees it (fp_monitor --timeline,
 * the route planner's closing count): a reroute is another status, a route
 * straight to the landing point or not (distance_m < 1 m: no pipeline left
 * around it, the bearing means nothing), or the start bearing moved by
 * ROUTE_REROUTE_DEG or more; a re-timing the same path with the arrival
 * moved by ROUTE_RETIME_S or more.  Each is judged against the last route
 * that counted (the first, a reroute or a re-timing), so a slow drift counts
 * once it adds up.  status is the caller's (fp_RouteStatus), ok whether it
 * is a route; the figures are read only when ok.
 */
#define ROUTE_REROUTE_DEG 5.0
#define ROUTE_RETIME_S 15.0
typedef struct route_shown {
  bool have;
  int status;
  bool direct;
  double bearing_deg, arrive_s;
} route_shown_t;

typedef enum route_change {
  ROUTE_CHANGE_NONE,      /* the same path and arrival: not counted */
  ROUTE_CHANGE_FIRST,     /* the first route: counted, no change */
  ROUTE_CHANGE_REROUTED,
  ROUTE_CHANGE_RETIMED
} route_change_t;

/* Judge a route against *ref and make it the reference when it counts. */
route_change_t route_change(route_shown_t *ref, int status, bool ok, double distance_m,
                            double bearing_deg, double arrive_s);

#endif
