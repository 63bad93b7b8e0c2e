/*
 * The route planner's IDL conversions (route_planner/src/node_io.c):
 * RouteRequest validation with its reject reasons, and the SearchRoute
 * builder for each status, checked field by field against the library's
 * answer, with the geodetic points cross-checked by converting them back
 * to the local frame.  Also the mission key the keep-or-replace rule reads.
 */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <stdlib.h>
#include <string.h>

#include "fp/geodesy.h"
#include "fp/mission.h"
#include "node_io.h"

static const double O_LAT = 42.03, O_LON = 111.36, O_ALT = 1260.0, T0 = 1.8e9;

TEST_CASE(requests_are_validated_with_their_reasons)
{
  const double now = T0 + 100.0, skew = 1.0;
  rio_request_t q, before;
  memset(&q, 0x5a, sizeof q);
  before = q;
  const char *reason = NULL;
  fp_error_t err = { FP_OK, "" };
  fp_RouteRequest m = { "heli-3", 17, T0 + 99.25 };
  CHECK(rio_request_from_msg(&m, now, skew, &q, &reason, &err) == FP_OK);
  CHECK(strcmp(q.helicopter_id, "heli-3") == 0 && q.seq == 17 && q.t_utc_s == T0 + 99.25);
  /* up to max_skew ahead of the clock is taken, beyond it is "future" */
  m.t_utc_s = now + 0.75;
  CHECK(rio_request_from_msg(&m, now, skew, &q, &reason, &err) == FP_OK);
  struct { const char *id; double t; const char *reason; const char *says; } bad[] = {
    { "", T0, "request_invalid", "empty helicopter_id" },
    { "heli-3", NAN, "request_invalid", "t_utc_s = nan" },
    { "heli-3", INFINITY, "request_invalid", "t_utc_s = inf" },
    { "heli-3", -5.0, "request_invalid", "t_utc_s = -5" },
    { "heli-3", 0.0, "request_invalid", "t_utc_s = 0" },
    { "heli-3", now + 1.5, "request_future", "1.500 s ahead of the clock (at most 1 s)" },
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    fp_RouteRequest b = { "", 4, bad[i].t };
    snprintf(b.helicopter_id, sizeof b.helicopter_id, "%s", bad[i].id);
    memcpy(&q, &before, sizeof q);
    reason = NULL;
    err = (fp_error_t){ FP_OK, "" };
    CHECK(rio_request_from_msg(&b, now, skew, &q, &reason, &err) != FP_OK);
    CHECK(reason && strcmp(reason, bad[i].reason) == 0);
    if (!strstr(err.msg, bad[i].says) || !strstr(err.msg, "RouteRequest"))
      harness_fail(__FILE__, __LINE__, "case %zu: '%s' does not say '%s'", i, err.msg,
                   bad[i].says);
    CHECK(memcmp(&q, &before, sizeof q) == 0); /* unchanged */
  }
}

/* A hand-made input: a 1 km capsule circle around the landing point 12 km
 * east of the origin (safe at 400 s), a helicopter 6 km north of it at
 * 390 s, so that its transit sets the arrival (test_route.c's calm case). */
static route_input_t input(void)
{
  route_input_t in;
  memset(&in, 0, sizeof in);
  in.n = 1;
  in.land_east_m = 12000.0;
  in.land_north_m = 150.0;
  in.c[0] = (route_circle_t){ 12000.0, 150.0, 1000.0, 400.0 };
  in.expected_landing_s = 523.5;
  in.latest_landing_s = 601.25;
  in.speed_mps = 260.0 / 3.6;
  in.step_deg = 0.5;
  in.from_heli = true;
  in.heli_east_m = 12000.0;
  in.heli_north_m = 6150.0;
  in.now_s = 390.0;
  return in;
}

static pv_pipeline_t cap;
static geo_frame_t frame;

static rio_route_t answer(const route_input_t *in, route_choice_t choice,
                          const route_candidate_t *route, const route_candidate_t *best,
                          const route_candidate_t *east)
{
  cap.t_origin_utc_s = T0;
  cap.origin_lat_deg = O_LAT;
  cap.origin_lon_deg = O_LON;
  cap.origin_alt_m = O_ALT;
  geo_frame_init(&frame, O_LAT * GEO_DEG, O_LON * GEO_DEG, O_ALT);
  rio_route_t r = { .helicopter_id = "heli-3", .seq = 42, .t_utc_s = T0 + 390.0,
                    .working_h_agl_m = 2000.0, .speed_mps = 260.0 / 3.6,
                    .keep_margin_s = 20.0, .def = { PV_DEF_ENVELOPE, (double)NAN },
                    .capsule = &cap, .frame = &frame, .in = in, .choice = choice,
                    .route = route, .best = best, .due_east = east };
  return r;
}

/* The local point (e, n) of a geodetic one h_up above the origin's tangent
 * plane, for cross-checks.  The message carries no height: the point's
 * height above the ellipsoid is taken as the origin's + h_up + d^2 / 2R
 * (the plane rises above the curved Earth by 11.3 m at 12 km; leaving it
 * out moves the point 2 cm, the error in R a tenth of a millimetre). */
static void local(double lat_deg, double lon_deg, double h_up, double e_hint, double n_hint,
                  double *e, double *n)
{
  double ecef[3], enu[3];
  double d2 = e_hint * e_hint + n_hint * n_hint;
  geo_lla_to_ecef(lat_deg * GEO_DEG, lon_deg * GEO_DEG, O_ALT + h_up + d2 / (2.0 * 6371e3), ecef);
  geo_frame_from_ecef(&frame, ecef, enu);
  *e = enu[0];
  *n = enu[1];
}

static bool all_nan(const fp_RouteLeg *l)
{
  return !l->valid && isnan(l->bearing_deg) && isnan(l->heading_deg) &&
         isnan(l->start_latitude_deg) && isnan(l->start_longitude_deg) &&
         isnan(l->start_east_m) && isnan(l->start_north_m) && isnan(l->distance_m) &&
         isnan(l->flight_time_s) && isnan(l->depart_time_s) && isnan(l->arrive_time_s) &&
         isnan(l->risk_printed_m2) && isnan(l->risk_samples);
}

static void check_leg(const fp_RouteLeg *l, const route_candidate_t *c)
{
  CHECK(l->valid && c->valid);
  CHECK(l->bearing_deg == c->bearing_deg && l->heading_deg == c->heading_deg);
  CHECK(l->start_east_m == c->start_east_m && l->start_north_m == c->start_north_m);
  CHECK(l->distance_m == c->distance_m && l->flight_time_s == c->flight_time_s);
  CHECK(l->depart_time_s == c->depart_s && l->arrive_time_s == c->arrive_s);
  CHECK(l->risk_printed_m2 == c->risk_printed);
  CHECK(isnan(l->risk_samples) && isnan(c->risk_samples)); /* no parts' samples */
  double e, n;
  /* the start at the working altitude: back to the same local point within
   * the round trip's error (well under a millimetre at 20 km) */
  local(l->start_latitude_deg, l->start_longitude_deg, 2000.0, c->start_east_m,
        c->start_north_m, &e, &n);
  CHECK_NEAR(e, c->start_east_m, 1e-3, "geodetic start back to the frame");
  CHECK_NEAR(n, c->start_north_m, 1e-3, "geodetic start back to the frame");
}

TEST_CASE(a_route_is_written_field_by_field)
{
  route_input_t in = input();
  route_candidate_t route, best, east;
  route_choice_t ch = route_choose(&in, NAN, 20.0, &route, &best, &east);
  CHECK(ch == ROUTE_CHOICE_FIRST);
  rio_route_t r = answer(&in, ch, &route, &best, &east);
  fp_SearchRoute msg;
  fp_error_t err = { FP_OK, "" };
  CHECK(rio_route_to_msg(&r, &msg, &err) == FP_OK);
  CHECK(strcmp(msg.helicopter_id, "heli-3") == 0 && msg.seq == 42);
  CHECK(msg.t_utc_s == T0 + 390.0 && msg.status == fp_ROUTE_OK);
  CHECK(msg.definition == fp_DEF_ENVELOPE && isnan(msg.definition_probability));
  CHECK(msg.t_origin_utc_s == T0 && msg.origin_latitude_deg == O_LAT &&
        msg.origin_longitude_deg == O_LON && msg.origin_altitude_m == O_ALT);
  CHECK(msg.working_h_agl_m == 2000.0 && msg.speed_mps == 260.0 / 3.6);
  CHECK(msg.landing_east_m == 12000.0 && msg.landing_north_m == 150.0);
  double e, n;
  local(msg.landing_latitude_deg, msg.landing_longitude_deg, 0.0, 12000.0, 150.0, &e, &n);
  CHECK_NEAR(e, 12000.0, 1e-3, "geodetic landing back to the frame");
  CHECK_NEAR(n, 150.0, 1e-3, "geodetic landing back to the frame");
  CHECK(msg.expected_landing_time_s == 523.5 && msg.latest_landing_time_s == 601.25);
  CHECK(msg.from_helicopter);
  CHECK(msg.transit_depart_time_s == route.transit_depart_s &&
        msg.transit_distance_m == route.transit_distance_m &&
        msg.transit_time_s == route.transit_time_s);
  /* the start due north, 5 km from the helicopter, 1 km from the landing */
  CHECK_NEAR(msg.route.bearing_deg, 0.0, 0.0, "toward the helicopter");
  CHECK_NEAR(msg.transit_distance_m, 5000.0, 1e-6, "6 km - the 1 km radius");
  check_leg(&msg.route, &route);
  check_leg(&msg.due_east, &east);
  CHECK(msg.due_east.bearing_deg == 90.0);
  CHECK(msg.margin_expected_s == 523.5 - route.arrive_s);
  CHECK(msg.margin_latest_s == 601.25 - route.arrive_s);
  CHECK(strstr(msg.status_text, "start 0.0 deg from the landing point, 1000 m") != NULL);
  CHECK(strstr(msg.status_text, "kept") == NULL);
  /* kept at 30 deg, (5158.3 - 5000) m / 72.2 m/s = 2.2 s later than the
   * best: the text says so, with the best's lead */
  ch = route_choose(&in, 30.0, 20.0, &route, &best, &east);
  CHECK(ch == ROUTE_CHOICE_KEPT);
  r = answer(&in, ch, &route, &best, &east);
  CHECK(rio_route_to_msg(&r, &msg, &err) == FP_OK);
  CHECK(msg.route.bearing_deg == 30.0 && msg.route.arrive_time_s == route.arrive_s);
  printf("%s\n", msg.status_text);
  CHECK(strstr(msg.status_text, "start 30.0 deg") != NULL);
  CHECK(strstr(msg.status_text, "(kept: the best arrives 2 s earlier") != NULL &&
        strstr(msg.status_text, "s earlier, under the 20 s margin)") != NULL);
  /* kept at 120 deg, (6557.4 - 5000) m / 72.2 m/s = 21.6 s later:
   * replaced, the text says why */
  ch = route_choose(&in, 120.0, 20.0, &route, &best, &east);
  CHECK(ch == ROUTE_CHOICE_BETTER);
  r = answer(&in, ch, &route, &best, &east);
  CHECK(rio_route_to_msg(&r, &msg, &err) == FP_OK);
  CHECK(strstr(msg.status_text, "(replaced by one arriving earlier by the margin)") != NULL);
  /* a request from a helicopter with no state: no transit */
  in.from_heli = false;
  ch = route_choose(&in, NAN, 20.0, &route, &best, &east);
  r = answer(&in, ch, &route, &best, &east);
  CHECK(rio_route_to_msg(&r, &msg, &err) == FP_OK);
  CHECK(msg.status == fp_ROUTE_OK && !msg.from_helicopter && isnan(msg.transit_distance_m) &&
        isnan(msg.transit_time_s) && isnan(msg.transit_depart_time_s));
}

TEST_CASE(no_route_and_no_data_carry_no_figure)
{
  route_input_t in = input();
  in.heli_north_m = 650.0; /* inside the capsule's pipeline, 300 s before its safe time */
  route_candidate_t route, best, east;
  route_choice_t ch = route_choose(&in, 30.0, 20.0, &route, &best, &east);
  CHECK(ch == ROUTE_CHOICE_NONE);
  rio_route_t r = answer(&in, ch, &route, &best, &east);
  fp_SearchRoute msg;
  fp_error_t err = { FP_OK, "" };
  CHECK(rio_route_to_msg(&r, &msg, &err) == FP_OK);
  CHECK(msg.status == fp_ROUTE_NONE);
  CHECK(strstr(msg.status_text, "no direction keeps the rules: the helicopter is inside the "
               "body 0 pipeline") != NULL);
  CHECK(all_nan(&msg.route) && strstr(msg.route.why, "inside") != NULL);
  CHECK(all_nan(&msg.due_east));
  CHECK(msg.landing_east_m == 12000.0 && isfinite(msg.landing_latitude_deg)); /* known */
  CHECK(isnan(msg.transit_distance_m) && isnan(msg.margin_expected_s) &&
        isnan(msg.margin_latest_s));
  /* no data: nothing but the header and the reason */
  rio_route_t nd = { .helicopter_id = "heli-4", .seq = 7, .t_utc_s = T0 + 5.0,
                     .working_h_agl_m = 2000.0, .speed_mps = 50.0,
                     .def = { PV_DEF_CONTAINMENT, 0.97 },
                     .no_data = "no route: cover: the pipeline is a plan" };
  CHECK(rio_route_to_msg(&nd, &msg, &err) == FP_OK);
  CHECK(msg.status == fp_ROUTE_NO_DATA && strcmp(msg.helicopter_id, "heli-4") == 0);
  CHECK(strcmp(msg.status_text, "no route: cover: the pipeline is a plan") == 0);
  CHECK(msg.definition == fp_DEF_CONTAINMENT && msg.definition_probability == 0.97);
  const double f[] = { msg.t_origin_utc_s, msg.origin_latitude_deg, msg.origin_longitude_deg,
                       msg.origin_altitude_m, msg.landing_latitude_deg,
                       msg.landing_longitude_deg, msg.landing_east_m, msg.landing_north_m,
                       msg.expected_landing_time_s, msg.latest_landing_time_s,
                       msg.transit_depart_time_s, msg.transit_distance_m, msg.transit_time_s,
                       msg.margin_expected_s, msg.margin_latest_s };
  for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
    CHECK(isnan(f[i]));
  CHECK(!msg.from_helicopter && all_nan(&msg.route) && all_nan(&msg.due_east));
}

/* A route with a figure that is not finite or out of range is never
 * written as a route: ROUTE_NO_DATA saying which, and an error. */
TEST_CASE(an_unfit_route_is_never_written_as_one)
{
  route_input_t in = input();
  route_candidate_t route, best, east;
  route_choice_t ch = route_choose(&in, NAN, 20.0, &route, &best, &east);
  /* what each spoiled figure below is called */
  const char *what[] = { "departure or arrival", "bearing or heading", "risk", "the landing",
                         "the transit", "start point", "the route (not valid)" };
  for (size_t i = 0; i < sizeof what / sizeof what[0]; i++) {
    route_candidate_t c = route;
    route_input_t ci = in;
    switch (i) {
    case 0: c.arrive_s = NAN; break;
    case 1: c.bearing_deg = 361.0; break;
    case 2: c.risk_printed = -1.0; break;
    case 3: ci.land_east_m = INFINITY; break;
    case 4: c.transit_time_s = NAN; break;
    case 5: c.start_north_m = 2e6; break;
    case 6: c.valid = false; break;
    }
    rio_route_t r = answer(&ci, ch, &c, &best, &east);
    fp_SearchRoute msg;
    fp_error_t err = { FP_OK, "" };
    CHECK(rio_route_to_msg(&r, &msg, &err) == FP_ERR_RANGE);
    CHECK(msg.status == fp_ROUTE_NO_DATA && all_nan(&msg.route) && isnan(msg.landing_east_m));
    if (!strstr(err.msg, what[i]) || !strstr(msg.status_text, what[i]))
      harness_fail(__FILE__, __LINE__, "case %zu: '%s' / '%s' do not say '%s'", i, err.msg,
                   msg.status_text, what[i]);
  }
  /* an unfit due-east leg is left out, the route still written */
  route_candidate_t e = east;
  e.arrive_s = NAN;
  rio_route_t r = answer(&in, ch, &route, &best, &e);
  fp_SearchRoute msg;
  fp_error_t err = { FP_OK, "" };
  CHECK(rio_route_to_msg(&r, &msg, &err) == FP_OK);
  CHECK(msg.status == fp_ROUTE_OK && all_nan(&msg.due_east));
}

TEST_CASE(the_keep_margin_is_a_validated_mission_key)
{
  static mission_t m;
  fp_error_t err;
  CHECK(mission_load_builtin(&m, &err) == FP_OK);
  CHECK(m.route.keep_margin_s == 20.0);
  const char *base = mission_builtin_file("change5-default.cfg");
  const char *key = "keep_margin_s = 20.0;";
  const char *at = base ? strstr(base, key) : NULL;
  CHECK(at != NULL);
  if (!at)
    return;
  const char *vals[] = { "0.0", "600.0", "-1.0", "600.5" };
  for (int i = 0; i < 4; i++) {
    size_t pre = (size_t)(at - base), len = strlen(base) + 64;
    char *text = malloc(len);
    snprintf(text, len, "%.*skeep_margin_s = %s;%s", (int)pre, base, vals[i], at + strlen(key));
    err = (fp_error_t){ FP_OK, "" };
    fp_status_t rc = mission_load_text(text, "k.cfg", "builtin:", &m, &err);
    if (i < 2) {
      CHECK(rc == FP_OK && m.route.keep_margin_s == atof(vals[i]));
    } else {
      CHECK(rc == FP_ERR_RANGE);
      if (!strstr(err.msg, "keep_margin_s") || !strstr(err.msg, "k.cfg"))
        harness_fail(__FILE__, __LINE__, "'%s' does not name the key and file", err.msg);
    }
    free(text);
  }
}
