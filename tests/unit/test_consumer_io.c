/*
 * The consumers' message conversions that had no test: the safety
 * monitor's sio_advisory_to_msg (safety_monitor/src/node_io.c) and the
 * display's dio_*_from_msg (situation_display/src/node_io.c), each against
 * the struct it came from, across the topic (the monitor's advisory read
 * back by the display), and on every bad value, *out unchanged.  And the
 * one track rule (fp/limits.h): the display takes exactly the tracks the
 * predictor takes, on both sides of every limit.
 *
 * The three node_io.h headers are included by path (each node's folder has
 * one of that name).
 */
#include "harness.h"

#include <math.h>
#include <string.h>

#include "../../predictor/src/node_io.h"
#include "../../safety_monitor/src/node_io.h"
#include "../../situation_display/src/node_io.h"
#include "fp/limits.h"

static safety_advisory_t three_bodies(void)
{
  safety_advisory_t a;
  memset(&a, 0, sizeof a);
  a.overall = SAFETY_AT_RISK;
  a.def = (pv_definition_t){ PV_DEF_CONTAINMENT, 0.97 };
  a.n = 3;
  const char *name[3] = { "capsule", "cover", "drogue" };
  const safety_verdict_t v[3] = { SAFETY_SAFE_BY_DISTANCE, SAFETY_AT_RISK, SAFETY_AT_RISK };
  const double dist[3] = { 5230.5, 812.25, 437.75 }, head[3] = { NAN, 45.5, 201.25 };
  for (int k = 0; k < 3; k++) {
    safety_body_result_t *r = &a.body[k];
    snprintf(r->body, sizeof r->body, "%s", name[k]);
    r->verdict = v[k];
    snprintf(r->reason, sizeof r->reason, "reason %d", k);
    r->h_agl_m = 2000.0;
    r->time_until_safe_s = 10.5 * (k + 1);
    r->distance_m = dist[k];
    r->radius_m = 1000.0 + k;
    r->margin_m = dist[k] - r->radius_m;
    r->escape_heading_deg = head[k];
  }
  return a;
}

TEST_CASE(advisory_to_msg_carries_every_field)
{
  safety_advisory_t a = three_bodies();
  fp_SafetyAdvisory msg;
  fp_BodyAdvice buf[8];
  sio_advisory_to_msg(&a, "heli-2", 77, 1.8e9 + 241.4, &msg, buf);
  CHECK(strcmp(msg.helicopter_id, "heli-2") == 0);
  CHECK(msg.seq == 77 && msg.t_utc_s == 1.8e9 + 241.4);
  CHECK(msg.overall == fp_AT_RISK);
  CHECK(msg.definition == fp_DEF_CONTAINMENT && msg.definition_probability == 0.97);
  CHECK(msg.h_agl_m == 2000.0);
  /* the overall heading is the nearest at-risk body's: the drogue at 437.75 m */
  CHECK(msg.escape_heading_deg == 201.25);
  CHECK(msg.bodies._length == 3 && msg.bodies._buffer == buf && !msg.bodies._release);
  for (uint32_t k = 0; k < 3; k++) {
    const fp_BodyAdvice *b = &buf[k];
    const safety_body_result_t *r = &a.body[k];
    CHECK(strcmp(b->body, r->body) == 0 && strcmp(b->reason, r->reason) == 0);
    CHECK(b->time_until_safe_s == r->time_until_safe_s && b->distance_m == r->distance_m);
    CHECK(b->radius_m == r->radius_m && b->margin_m == r->margin_m);
    CHECK(k == 0 ? isnan(b->escape_heading_deg) : b->escape_heading_deg == r->escape_heading_deg);
  }
  CHECK(buf[0].verdict == fp_SAFE_BY_DISTANCE && buf[1].verdict == fp_AT_RISK);
}

TEST_CASE(advisory_to_msg_bounds_and_no_data)
{
  safety_advisory_t a = three_bodies();
  /* no body at risk: no heading; no height known: NaN, never 0 */
  a.overall = SAFETY_NO_DATA;
  for (int k = 0; k < 3; k++) {
    a.body[k].verdict = k ? SAFETY_NO_DATA : SAFETY_SAFE_BY_TIME;
    a.body[k].h_agl_m = NAN;
  }
  fp_SafetyAdvisory msg;
  fp_BodyAdvice buf[8];
  char long_id[200];
  memset(long_id, 'x', sizeof long_id - 1);
  long_id[sizeof long_id - 1] = '\0';
  sio_advisory_to_msg(&a, long_id, 1, 1.8e9, &msg, buf);
  CHECK(msg.overall == fp_NO_DATA && isnan(msg.escape_heading_deg) && isnan(msg.h_agl_m));
  CHECK(buf[0].verdict == fp_SAFE_BY_TIME && buf[2].verdict == fp_NO_DATA);
  /* the id cut to the IDL bound, terminated */
  CHECK(strlen(msg.helicopter_id) == sizeof msg.helicopter_id - 1);
  /* a verdict outside the enum is never sent as a verdict it is not */
  a.body[1].verdict = (safety_verdict_t)9;
  sio_advisory_to_msg(&a, "h", 2, 1.8e9, &msg, buf);
  CHECK(buf[1].verdict == fp_NO_DATA);
}

/* Across the topic: what the monitor writes, the display reads back as the
 * same advisory. */
TEST_CASE(the_display_reads_the_monitors_advisory)
{
  safety_advisory_t a = three_bodies();
  fp_SafetyAdvisory msg;
  fp_BodyAdvice buf[8];
  sio_advisory_to_msg(&a, "sar-1", 5, 1.8e9 + 10.0, &msg, buf);
  scene_advisory_t got;
  fp_error_t err;
  CHECK_OK(dio_advisory_from_msg(&msg, &got, &err));
  CHECK(got.seq == 5 && got.t_utc_s == 1.8e9 + 10.0 && got.overall == SCENE_AT_RISK);
  CHECK(got.escape_heading_deg == 201.25 && got.h_agl_m == 2000.0);
  CHECK(got.definition.kind == PV_DEF_CONTAINMENT && got.definition.probability == 0.97);
  CHECK(got.n == 3);
  for (size_t k = 0; k < 3; k++) {
    CHECK(strcmp(got.body[k].body, a.body[k].body) == 0);
    CHECK(strcmp(got.body[k].reason, a.body[k].reason) == 0);
    CHECK((int)got.body[k].verdict == (int)a.body[k].verdict); /* the enums agree */
    CHECK(got.body[k].distance_m == a.body[k].distance_m);
    CHECK(got.body[k].margin_m == a.body[k].margin_m);
  }
}

TEST_CASE(bad_advisories_routes_change_nothing)
{
  safety_advisory_t a = three_bodies();
  fp_SafetyAdvisory msg;
  fp_BodyAdvice buf[9];
  sio_advisory_to_msg(&a, "heli-1", 5, 1.8e9, &msg, buf);
  scene_advisory_t out, keep;
  memset(&out, 0x5a, sizeof out);
  keep = out;
  fp_error_t err;
  /* more bodies than the scene holds */
  msg.bodies._length = SCENE_MAX_ADVICE + 1;
  CHECK(dio_advisory_from_msg(&msg, &out, &err) == FP_ERR_RANGE);
  CHECK(memcmp(&out, &keep, sizeof out) == 0);
  msg.bodies._length = 3;
  /* at risk without a heading to fly */
  msg.escape_heading_deg = NAN;
  CHECK(dio_advisory_from_msg(&msg, &out, &err) != FP_OK);
  CHECK(memcmp(&out, &keep, sizeof out) == 0);
  msg.escape_heading_deg = 201.25;
  /* a definition outside the enum */
  msg.definition = (fp_PipelineDefinition)7;
  CHECK(dio_advisory_from_msg(&msg, &out, &err) == FP_ERR_RANGE && strstr(err.msg, "definition"));
  CHECK(memcmp(&out, &keep, sizeof out) == 0);

  fp_SearchRoute r;
  memset(&r, 0, sizeof r);
  snprintf(r.helicopter_id, sizeof r.helicopter_id, "heli-1");
  r.seq = 3;
  r.status = fp_ROUTE_OK;
  snprintf(r.status_text, sizeof r.status_text, "route");
  r.t_utc_s = 1.8e9;
  r.t_origin_utc_s = 1.8e9 - 100.0;
  r.route.start_latitude_deg = 42.1;
  r.route.start_longitude_deg = 111.2;
  r.landing_latitude_deg = 42.0;
  r.landing_longitude_deg = 111.4;
  r.route.heading_deg = 268.0;
  r.route.depart_time_s = 120.0;
  r.route.arrive_time_s = 600.5;
  r.margin_expected_s = 30.25;
  scene_route_t ro, rkeep;
  memset(&ro, 0x5a, sizeof ro);
  rkeep = ro;
  CHECK_OK(dio_route_from_msg(&r, &ro, &err));
  CHECK(ro.seq == 3 && ro.status == SCENE_ROUTE_OK && strcmp(ro.text, "route") == 0);
  CHECK(ro.start_lat_deg == 42.1 && ro.landing_lon_deg == 111.4 && ro.heading_deg == 268.0);
  CHECK(ro.arrive_time_s == 600.5 && ro.margin_expected_s == 30.25);
  ro = rkeep;
  const double bad_lat[] = { NAN, FP_LAT_MAX_DEG + 0.5, -INFINITY };
  for (size_t i = 0; i < 3; i++) {
    r.landing_latitude_deg = bad_lat[i];
    CHECK(dio_route_from_msg(&r, &ro, &err) == FP_ERR_RANGE);
    CHECK(memcmp(&ro, &rkeep, sizeof ro) == 0);
  }
  r.landing_latitude_deg = 42.0;
  r.status = (fp_RouteStatus)9;
  CHECK(dio_route_from_msg(&r, &ro, &err) == FP_ERR_RANGE && strstr(err.msg, "unknown"));
  CHECK(memcmp(&ro, &rkeep, sizeof ro) == 0);
  /* a NO ROUTE carries no points to check */
  r.status = fp_ROUTE_NONE;
  r.landing_latitude_deg = NAN;
  CHECK_OK(dio_route_from_msg(&r, &ro, &err));
  CHECK(ro.status == SCENE_ROUTE_NONE);
}

TEST_CASE(node_status_is_copied_and_bounded)
{
  static fp_NodeStatus n;
  memset(&n, 0, sizeof n);
  snprintf(n.node, sizeof n.node, "predictor");
  n.t_utc_s = 1.8e9;
  snprintf(n.health, sizeof n.health, "OK");
  snprintf(n.clock, sizeof n.clock, "system");
  n.accepted = 12;
  n.written = 34;
  n.write_failed = 1;
  static fp_RejectCount rc[SCENE_MAX_REJECTS + 3];
  for (int i = 0; i < SCENE_MAX_REJECTS + 3; i++) {
    snprintf(rc[i].reason, sizeof rc[i].reason, "reason_%d", i);
    rc[i].count = (uint64_t)(i + 1);
  }
  n.rejected._buffer = rc;
  n.rejected._length = SCENE_MAX_REJECTS + 3;
  snprintf(n.detail, sizeof n.detail, "pipelines up to seq 9");
  scene_node_t o;
  dio_node_from_msg(&n, 123.5, &o);
  CHECK(strcmp(o.node, "predictor") == 0 && strcmp(o.health, "OK") == 0);
  CHECK(strcmp(o.clock, "system") == 0 && strcmp(o.detail, "pipelines up to seq 9") == 0);
  CHECK(o.heard_mono_s == 123.5 && o.t_utc_s == 1.8e9);
  CHECK(o.accepted == 12 && o.written == 34 && o.write_failed == 1);
  CHECK(o.n_rejects == SCENE_MAX_REJECTS); /* the rest cut, not written past the table */
  CHECK(strcmp(o.reject[SCENE_MAX_REJECTS - 1].reason, "reason_31") == 0);
  CHECK(o.reject[SCENE_MAX_REJECTS - 1].count == SCENE_MAX_REJECTS);
  /* a sequence without its buffer is no rejects, not a crash */
  n.rejected._buffer = NULL;
  dio_node_from_msg(&n, 1.0, &o);
  CHECK(o.n_rejects == 0);
}

/* One track rule (fp/limits.h): on both sides of every limit, the display
 * accepts a track exactly when the predictor does. */
TEST_CASE(the_display_takes_the_tracks_the_predictor_takes)
{
  fp_error_t err;
  static mission_t m;
  CHECK_OK(mission_load(NULL, &m, &err));
  static traj_scenario_t s;
  CHECK_OK(traj_scenario_create(&s, &m, &err));
  scene_t *sc = scene_create(&m, 60.0, 5.0);
  CHECK(sc != NULL);
  double t0 = 1.8e9, site = m.site.altitude_m;
  const fp_BodyTrack good = { "capsule", 1, t0 + 250.0, m.deployment.latitude_deg,
                              m.deployment.longitude_deg, site + 3500.0, 5.0, 0.0, -9.0,
                              50.0, 0.5, "radar" };
  struct { double *field; double value; bool ok; } cases[16];
  fp_BodyTrack tr = good;
  size_t n = 0;
#define CASE(f, v, o) cases[n++] = (__typeof__(cases[0])){ &tr.f, (v), (o) }
  CASE(altitude_m, site + 50.0, true);
  CASE(altitude_m, site - FP_TRACK_BELOW_SITE_M - 1.0, false);
  CASE(altitude_m, FP_TRACK_ALT_MAX_M - 10.0, true);
  CASE(altitude_m, FP_TRACK_ALT_MAX_M + 10.0, false); /* the display took up to 200 km */
  CASE(vel_east_mps, FP_SPEED_MAX_MPS - 1.0, true);
  CASE(vel_up_mps, -FP_SPEED_MAX_MPS - 1.0, false);
  CASE(vel_north_mps, 2.0 * FP_SPEED_MAX_MPS, false);
  CASE(pos_sigma_m, FP_TRACK_POS_SIGMA_MAX_M, true);
  CASE(pos_sigma_m, FP_TRACK_POS_SIGMA_MAX_M * 1.01, false);
  CASE(pos_sigma_m, 0.0, false); /* the display took 0 */
  CASE(pos_sigma_m, FP_TRACK_POS_SIGMA_MIN_M, true);
  CASE(latitude_deg, FP_LAT_MAX_DEG + 0.5, false);
  CASE(longitude_deg, NAN, false);
#undef CASE
  for (size_t i = 0; i < n; i++) {
    tr = good;
    *cases[i].field = cases[i].value;
    pio_track_t pt;
    const char *reason;
    bool pred = pio_track_from_msg(&tr, &s, &m, t0, &pt, &reason, &err) == FP_OK;
    scene_track_t st;
    dio_track_from_msg(&tr, &st);
    bool disp = scene_track_validate(sc, &st, t0 + 300.0, "t", &err) == FP_OK;
    if (pred != cases[i].ok || disp != cases[i].ok)
      harness_fail(__FILE__, __LINE__, "case %zu (value %g): predictor %s, display %s, "
                   "expected %s", i, cases[i].value, pred ? "takes" : "refuses",
                   disp ? "takes" : "refuses", cases[i].ok ? "taken" : "refused");
  }
  scene_destroy(sc);
  traj_scenario_destroy(&s);
}
