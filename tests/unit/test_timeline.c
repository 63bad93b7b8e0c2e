/*
 * fp_monitor --timeline (tools/monitor/timeline.c): what it shows and what
 * its summary counts, from constructed samples with known histories.
 */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "timeline.h"

static fp_SafetyAdvisory adv(const char *id, double t, fp_SafetyVerdict v)
{
  fp_SafetyAdvisory a;
  memset(&a, 0, sizeof a);
  snprintf(a.helicopter_id, sizeof a.helicopter_id, "%s", id);
  a.t_utc_s = t;
  a.h_agl_m = 2000.0;
  a.overall = v;
  a.escape_heading_deg = v == fp_AT_RISK ? 90.0 : (double)NAN;
  return a;
}

/* A timeline writing into memory: capture_open starts it, capture_close
 * ends it, prints its output and returns it (the caller frees it). */
typedef struct {
  char *buf;
  size_t len;
  FILE *out;
  tl_state_t s;
} capture_t;

static tl_state_t *capture_open(capture_t *c)
{
  c->buf = NULL;
  c->len = 0;
  c->out = open_memstream(&c->buf, &c->len);
  tl_init(&c->s, c->out);
  return &c->s;
}

static char *capture_close(capture_t *c)
{
  fclose(c->out);
  printf("%s", c->buf);
  return c->buf;
}

static size_t count_lines(const char *buf, const char *needle)
{
  size_t n = 0;
  for (const char *p = buf; (p = strstr(p, needle)) != NULL; p += strlen(needle))
    n++;
  return n;
}

/* A helicopter's history: safe, AT RISK 10 s, safe, NO DATA 5 s, AT RISK
 * until its last sample 7 s later; repeated samples change nothing. */
TEST_CASE(verdict_periods_are_counted_and_timed)
{
  static capture_t c;
  tl_state_t *s = capture_open(&c);
  struct { double t; fp_SafetyVerdict v; } h[] = {
    { 100, fp_SAFE_BY_DISTANCE }, { 101, fp_SAFE_BY_DISTANCE }, { 102, fp_AT_RISK },
    { 105, fp_AT_RISK },          { 112, fp_SAFE_BY_TIME },     { 113, fp_SAFE_BY_TIME },
    { 120, fp_NO_DATA },          { 125, fp_AT_RISK },          { 132, fp_AT_RISK },
  };
  for (size_t k = 0; k < sizeof h / sizeof h[0]; k++) {
    fp_SafetyAdvisory a = adv("heli-9", h[k].t, h[k].v);
    tl_advisory(s, &a);
  }
  tl_summary(s);
  char *buf = capture_close(&c);
  CHECK(count_lines(buf, "  heli-9   ") == 5); /* the five verdicts, each once */
  CHECK(count_lines(buf, "AT RISK at 2000 m: fly 90 deg") == 2);
  /* changes 4, AT RISK 2 periods of 10 + 7 s, NO DATA 1 of 5 s */
  CHECK(strstr(buf, "heli-9            4        2         17        1          5") != NULL);
  free(buf);
}

static fp_FlightPipeline pipe_at(unsigned long long seq, double t, double radius, double safe)
{
  static fp_PipelineLevel lv[3];
  fp_FlightPipeline p;
  memset(&p, 0, sizeof p);
  snprintf(p.body, sizeof p.body, "capsule");
  p.seq = seq;
  p.status = fp_PIPELINE_OK;
  p.t_origin_utc_s = 1000.0;
  p.valid_from_utc_s = 1000.0 + t;
  p.crossing_h_agl_m = 2000.0;
  for (int j = 0; j < 3; j++) {
    memset(&lv[j], 0, sizeof lv[j]);
    lv[j].h_agl_m = 1000.0 * (j + 1);
    lv[j].state = fp_LEVEL_REACHED;
    lv[j].radius_m = radius;
    lv[j].safe_time_s = safe;
  }
  p.levels._buffer = lv;
  p.levels._length = 3;
  return p;
}

/* Pipeline updates are shown when they tell something: not the repeat of
 * a seq, not a small change within the quiet time; a 10 % radius change,
 * a 10 s safe-time change, a failure or 30 s of quiet are shown. */
TEST_CASE(pipeline_updates_are_shown_when_they_tell_something)
{
  static capture_t c;
  tl_state_t *s = capture_open(&c);
  fp_FlightPipeline p;
  p = pipe_at(1, 0, 5000, 400);  tl_pipeline(s, &p); /* first: shown */
  p = pipe_at(1, 0, 5000, 400);  tl_pipeline(s, &p); /* repeat: not */
  p = pipe_at(2, 2, 4800, 398);  tl_pipeline(s, &p); /* small: not */
  p = pipe_at(3, 4, 4400, 397);  tl_pipeline(s, &p); /* 12 % smaller: shown */
  p = pipe_at(4, 6, 4300, 385);  tl_pipeline(s, &p); /* safe 12 s earlier: shown */
  p = pipe_at(5, 8, 4250, 384);  tl_pipeline(s, &p); /* small: not */
  p = pipe_at(6, 37, 4200, 383); tl_pipeline(s, &p); /* 31 s quiet: shown */
  p = pipe_at(7, 38, 4200, 383);
  p.status = fp_PIPELINE_FAILED;
  snprintf(p.status_text, sizeof p.status_text, "a test failure");
  tl_pipeline(s, &p);                                  /* failure: shown */
  tl_body_summary(s);
  char *buf = capture_close(&c);
  CHECK(count_lines(buf, "capsule  pipeline #") == 5);
  CHECK(strstr(buf, "pipeline #3 ") && strstr(buf, "pipeline #4 ") && strstr(buf, "pipeline #6 "));
  CHECK(strstr(buf, "pipeline #7 FAILED: a test failure") != NULL);
  CHECK(strstr(buf, "R 4.40 km, safe at T+397.0 s (in 393 s)") != NULL);
  CHECK(strstr(buf, "capsule  7 pipeline updates, 5 shown above") != NULL);
  free(buf);
}

static fp_SearchRoute route_at(double t, fp_RouteStatus st, double bearing, double dist,
                               double arrive)
{
  fp_SearchRoute r;
  memset(&r, 0, sizeof r);
  snprintf(r.helicopter_id, sizeof r.helicopter_id, "heli-7");
  r.t_utc_s = t;
  r.status = st;
  r.route.bearing_deg = bearing;
  r.route.distance_m = dist;
  r.route.arrive_time_s = arrive;
  r.margin_expected_s = 500.0 - arrive;
  snprintf(r.status_text, sizeof r.status_text, "test %d", (int)st);
  return r;
}

/* The timeline's output for routes h[0..n) and its summary into *buf (the
 * caller frees it). */
static void routes_output(const fp_SearchRoute *h, size_t n, char **buf)
{
  static capture_t c;
  tl_state_t *s = capture_open(&c);
  for (size_t k = 0; k < n; k++)
    tl_route(s, &h[k]);
  tl_summary(s);
  *buf = capture_close(&c);
}

/* A helicopter's routes: a reroute is a change of status or of the path
 * (straight or not, the start bearing by 5 deg or more); the same path with
 * the arrival moved by 15 s or more is re-timed; smaller moves are not
 * shown.  Every change shown once. */
TEST_CASE(reroutes_and_retimings_are_counted_apart)
{
  fp_SearchRoute h[] = {
    route_at(100, fp_ROUTE_NO_DATA, NAN, NAN, NAN), /* first: shown, no reroute */
    route_at(101, fp_ROUTE_OK, 268.0, 9000.0, 420.0), /* status: reroute 1 */
    route_at(102, fp_ROUTE_OK, 270.5, 9000.0, 431.0), /* 2.5 deg, 11 s: nothing */
    route_at(103, fp_ROUTE_OK, 266.0, 9000.0, 440.0), /* 20 s later: re-timed 1 */
    route_at(104, fp_ROUTE_OK, 252.0, 9000.0, 441.0), /* 14 deg: reroute 2 */
    route_at(105, fp_ROUTE_NONE, NAN, NAN, NAN),      /* status: reroute 3 */
    route_at(106, fp_ROUTE_NONE, NAN, NAN, NAN),      /* the same: nothing */
    route_at(107, fp_ROUTE_OK, 252.0, 0.0, 300.0),    /* straight: reroute 4 */
    route_at(108, fp_ROUTE_OK, 11.0, 0.0, 310.0),     /* straight, any bearing: nothing */
    route_at(109, fp_ROUTE_OK, 99.0, 0.0, 330.0),     /* 30 s later: re-timed 2 */
  };
  char *buf = NULL;
  routes_output(h, sizeof h / sizeof h[0], &buf);
  CHECK(count_lines(buf, "heli-7   route ") == 7);
  char *sum = strstr(buf, "heli-7     ");
  CHECK(sum != NULL);
  unsigned ch, ar, nd, rr, rt;
  double ars, nds;
  CHECK(sum && sscanf(sum, "heli-7 %u %u %lf %u %lf %u %u", &ch, &ar, &ars, &nd, &nds, &rr, &rt) == 7);
  CHECK(sum && rr == 4 && rt == 2);
  free(buf);
}

/* The answers per helicopter sample (docs/topics.md, "Calm routes"): a
 * sample answered more than once counts once however many answers it got,
 * and ROUTE and NO ROUTE for one sample is counted in whichever order;
 * NO DATA after ROUTE (the predictor lost) is an answer again, not both. */
TEST_CASE(samples_answered_more_than_once_and_route_and_no_route_are_counted)
{
  fp_SearchRoute h[] = {
    route_at(100, fp_ROUTE_OK, 268.0, 9000.0, 420.0),   /* sample 1 */
    route_at(101, fp_ROUTE_OK, 268.0, 9000.0, 421.0),   /* sample 2 */
    route_at(101, fp_ROUTE_OK, 268.0, 9000.0, 421.0),   /* 2 again */
    route_at(101, fp_ROUTE_NONE, NAN, NAN, NAN),        /* 2 a third time, and both */
    route_at(102, fp_ROUTE_NONE, NAN, NAN, NAN),        /* sample 3 */
    route_at(102, fp_ROUTE_OK, 250.0, 9000.0, 430.0),   /* 3 again, both */
    route_at(103, fp_ROUTE_OK, 250.0, 9000.0, 431.0),   /* sample 4 */
    route_at(103, fp_ROUTE_NO_DATA, NAN, NAN, NAN),     /* 4 again: the predictor lost */
    route_at(104, fp_ROUTE_NO_DATA, NAN, NAN, NAN),     /* sample 5 */
  };
  char *buf = NULL;
  routes_output(h, sizeof h / sizeof h[0], &buf);
  const char *head = strstr(buf, "route samples");
  CHECK(head != NULL);
  unsigned n, multi, both;
  const char *row = head ? strstr(head, "\nheli-7 ") : NULL;
  CHECK(row && sscanf(row, " heli-7 %u %u %u", &n, &multi, &both) == 3);
  CHECK(row && n == 5 && multi == 3 && both == 2);
  const char *all = head ? strstr(head, "\nall ") : NULL;
  CHECK(all && sscanf(all, " all %u %u %u", &n, &multi, &both) == 3 && n == 5 && multi == 3 &&
        both == 2);
  free(buf);
}

/* A body AT RISK outside its pipeline is held by the calm rule: the line
 * says so ("held: outside by 10 m"), never "inside by -10 m". */
TEST_CASE(a_held_body_reads_as_held_outside)
{
  static capture_t c;
  tl_state_t *s = capture_open(&c);
  fp_BodyAdvice b[2];
  memset(b, 0, sizeof b);
  snprintf(b[0].body, sizeof b[0].body, "cover");
  b[0].verdict = fp_AT_RISK;
  b[0].margin_m = 10.0;
  b[0].time_until_safe_s = 150.0;
  snprintf(b[1].body, sizeof b[1].body, "capsule");
  b[1].verdict = fp_AT_RISK;
  b[1].margin_m = -54.0;
  b[1].time_until_safe_s = 90.0;
  fp_SafetyAdvisory a = adv("heli-2", 100.0, fp_AT_RISK);
  a.bodies._buffer = b;
  a.bodies._length = a.bodies._maximum = 2;
  tl_advisory(s, &a);
  char *buf = capture_close(&c);
  CHECK(strstr(buf, "| cover held: outside by 10 m, safe in 150 s") != NULL);
  CHECK(strstr(buf, "| capsule inside by 54 m, safe in 90 s") != NULL);
  CHECK(strstr(buf, "by -") == NULL);
  free(buf);
}
