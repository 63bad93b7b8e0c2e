/*
 * fp_monitor --timeline: what a range officer follows, one line per event
 * (timeline.c):
 *   - a body's new pipeline (a new seq, not the once-a-second repeat) when
 *     it tells something new: a change of status or of the working
 *     altitude's level state, the radius there by more than 10 % or the
 *     safe time by more than 10 s since the last one shown, or 30 s since
 *     then (TL_* below): its radius and safe time at the working altitude
 *     and the expected landing;
 *   - every change of a helicopter's overall verdict (with its escape
 *     heading when AT RISK);
 *   - every change of a helicopter's search route (route_change(): status,
 *     straight to the landing point or not, start bearing by at least 5
 *     degrees, arrival by at least 15 s);
 * and on tl_summary() per helicopter: its verdict changes, AT-RISK and
 * NO-DATA periods and the time spent in each (on the samples' own clock),
 * its reroutes (a change of the route's status or path: straight or not,
 * the start bearing) and re-timings (the same path, the arrival moved),
 * and how many helicopter samples its routes answered, how many of them
 * more than once (the same sample time in consecutive routes) and how many
 * got both ROUTE and NO ROUTE (docs/topics.md, "Calm routes").
 * Times print as T+seconds after deployment once a pipeline has told the
 * deployment instant, else as UTC seconds.
 */
#ifndef FP_MONITOR_TIMELINE_H
#define FP_MONITOR_TIMELINE_H

#include <stdio.h>

#include "flight_pipeline.h"
#include "route/route.h"

#define TL_RADIUS_REL 0.10    /* a pipeline update is shown when its radius moved this much */
#define TL_SAFE_S 10.0        /* or its safe time this much */
#define TL_QUIET_S 30.0       /* or this long passed since the last one shown */
#define TL_MAX_BODIES 8
#define TL_MAX_HELIS 64

typedef struct tl_body {
  char name[33];
  unsigned long long seq;
  int seen;
  /* the last update printed: what the next must differ from */
  int printed;
  fp_PipelineStatus status;
  fp_LevelState state;
  double radius_m, safe_time_s, at_utc_s;
  unsigned long long updates, shown;
} tl_body_t;

typedef struct tl_heli {
  char id[33];
  int have_verdict;
  fp_SafetyVerdict verdict;
  double since_utc_s;          /* when the current verdict began */
  unsigned changes, at_risk_periods, no_data_periods;
  double at_risk_s, no_data_s; /* closed periods' total */
  double last_utc_s;
  route_shown_t route;           /* the last route shown (route_change) */
  unsigned route_changes;        /* reroutes: status or path */
  unsigned route_retimes;        /* the same path, the arrival moved */
  double route_sample_utc_s;     /* the sample time the last route answered */
  unsigned route_seen;           /* statuses among its answers: bit per fp_RouteStatus */
  int route_again;               /* it was answered more than once */
  unsigned route_samples;        /* samples answered */
  unsigned route_multi;          /* of them answered more than once */
  unsigned route_both;           /* of them answered ROUTE and NO ROUTE */
} tl_heli_t;

typedef struct tl_state {
  FILE *out;
  double origin_utc_s;         /* NaN until a pipeline is anchored */
  size_t n_bodies, n_helis;
  unsigned long long dropped;  /* helicopters beyond TL_MAX_HELIS */
  tl_body_t body[TL_MAX_BODIES];
  tl_heli_t heli[TL_MAX_HELIS];
} tl_state_t;

void tl_init(tl_state_t *s, FILE *out);
void tl_pipeline(tl_state_t *s, const fp_FlightPipeline *p);
void tl_advisory(tl_state_t *s, const fp_SafetyAdvisory *a);
void tl_route(tl_state_t *s, const fp_SearchRoute *r);
/* The closing summary, one line per helicopter (open periods counted up
 * to the helicopter's last sample). */
void tl_summary(const tl_state_t *s);
/* The closing lines per body: pipeline updates received and shown. */
void tl_body_summary(const tl_state_t *s);

#endif
