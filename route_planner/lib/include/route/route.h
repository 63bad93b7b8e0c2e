/*
 * The search-route study of Zou 2024 (section 3) at the helicopter's working
 * altitude: candidate start points on the outer boundary of the union of
 * the bodies' pipeline circles, in every direction around the capsule's
 * expected landing point; a straight flight from there to that point,
 * leaving at the capsule's safe time at the working altitude; its distance,
 * flight time and arrival against the capsule's expected and latest
 * landing; and the collision-risk index of eq. (17) exactly as printed.  A
 * candidate that would enter another body's circle before that body's safe
 * time there is invalid.  No DDS here.
 *
 * Not yet here: the sample-based risk (it needs the parts' crossings of the
 * working altitude, which the FlightPipeline topic does not carry yet).
 */
#ifndef ROUTE_ROUTE_H
#define ROUTE_ROUTE_H

#include <stdbool.h>
#include <stddef.h>

#define ROUTE_MAX_BODIES 5

/* One body's pipeline at the working altitude. */
typedef struct route_circle {
  double east_m, north_m;   /* expected position */
  double radius_m;
  double safe_time_s;       /* after deployment */
} route_circle_t;

typedef struct route_input {
  size_t n;                 /* circles; [0] the capsule, the others the parts */
  route_circle_t c[ROUTE_MAX_BODIES];
  double land_east_m, land_north_m;        /* the capsule's expected landing */
  double expected_landing_s, latest_landing_s;
  double speed_mps;         /* 260 km/h = 72.2 m/s in the paper */
  double step_deg;          /* direction step of the candidates */
} route_input_t;

typedef struct route_candidate {
  bool valid;
  char why[128];            /* why invalid */
  double bearing_deg;       /* compass bearing of the start from the landing point */
  double heading_deg;       /* compass heading flown (start -> landing point) */
  double start_east_m, start_north_m;
  double distance_m, flight_time_s;
  double depart_s, arrive_s; /* after deployment */
  double margin_expected_s;  /* expected landing - arrival (> 0: arrives first) */
  double risk_printed;       /* eq. (17) as printed, m^2 */
} route_candidate_t;

/* The candidate starting in direction bearing_deg from the landing point. */
void route_candidate(const route_input_t *in, double bearing_deg, route_candidate_t *out);

/* The best valid candidate over all directions (shortest flight, then the
 * lower printed risk), and the due-east one for comparison.  Returns false
 * when no direction gives a valid route (best->why says the last reason). */
bool route_plan(const route_input_t *in, route_candidate_t *best, route_candidate_t *due_east);

/* Zou 2024, eq. (17) as printed: the integral along the straight segment
 * from a to b of the distances to the points p[k] (the parts' expected
 * positions), by composite Simpson's rule on n intervals. */
double route_risk_printed(double ae, double an, double be, double bn, const double (*p)[2],
                          size_t np, int n);

#endif
