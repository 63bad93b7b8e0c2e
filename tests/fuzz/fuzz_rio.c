/*
 * Fuzz target: the route planner node's IDL conversions
 * (route_planner/src/node_io.c): rio_request_from_msg, and rio_route_to_msg
 * on route_choose()'s answers for fuzzed inputs and on raw candidates.
 *
 * Input layout (fuzz_input.h readers, numbers through fz_num; missing bytes
 * read as zero):
 *   u8 mode (mod 3): 0 RouteRequest, 1 planned route, 2 raw candidates
 *   RouteRequest:   str id, u32 seq, num t offset from the clock (s),
 *                   num max skew (s)
 *   planned route:  u8 bodies (mod 3, + 1); per body num east, north, radius,
 *                   safe time; num landing east, north, expected and latest
 *                   landing; u8 from_heli (bit 0); num heli east, north, now;
 *                   num kept bearing (NaN: none), keep margin; u8 no_data
 *                   (bit 0: the ROUTE_NO_DATA form instead)
 *   raw candidates: u8 choice (mod 5), then for the route and the due-east
 *                   leg: u8 valid (bit 0), num bearing, heading, start east,
 *                   north, distance, flight time, depart, arrive, risk
 *                   printed, risk samples, transit depart, distance, time;
 *                   then num landing east, north, expected, latest; u8
 *                   from_heli
 * (str: a length byte mod the field size, that many bytes, NUL.)
 * tests/fuzz/rio_seeds.py writes the seed corpus in this layout.
 *
 * Invariants: never a crash or undefined behaviour; a request accepted is
 * the sample's, with a non-empty id and a time finite, positive and at
 * most the skew ahead; a request refused leaves the output unchanged and
 * says why under one of its two reasons.  Every SearchRoute written has
 * NUL-terminated strings, a known status and a status text; ROUTE_OK only
 * with a valid route whose every figure is finite and in range (bearing
 * and heading in [0, 360], latitude and longitude in range, arrival after
 * departure, the landing and, from a helicopter, the transit finite);
 * otherwise every figure of the route leg NaN, and under ROUTE_NO_DATA the
 * landing too; a due-east leg is valid only with finite figures; an error
 * return only with ROUTE_NO_DATA and the message filled.
 */
#include "fuzz_num.h"

#include "node_io.h"

static const double T0 = 1.8e9;

static void fuzz_request(fz_t *f)
{
  fp_RouteRequest m;
  memset(&m, 0, sizeof m);
  fz_str(f, m.helicopter_id, sizeof m.helicopter_id);
  m.seq = fz_u32(f);
  double now = T0 + 1000.0;
  m.t_utc_s = now + fz_num(f, 0.25);
  double skew = fabs(fz_num(f, 0.01));
  if (!(skew <= 86400.0))
    skew = 1.0; /* --max-skew is validated (fpn_parse_seconds): finite, at most a day */
  rio_request_t q, before;
  memset(&q, 0xa5, sizeof q);
  before = q;
  const char *reason = NULL;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = rio_request_from_msg(&m, now, skew, &q, &reason, &err);
  if (fz_verbose())
    fprintf(stderr, "RouteRequest: %s%s%s\n", fp_strerror(rc), rc ? ": " : "", rc ? err.msg : "");
  if (rc != FP_OK) {
    FZ_CHECK(rc > FP_OK && rc < FP_STATUS_COUNT && err.code == rc && err.msg[0] != '\0');
    FZ_CHECK(reason && (strcmp(reason, "request_invalid") == 0 ||
                        strcmp(reason, "request_future") == 0));
    FZ_CHECK(memcmp(&q, &before, sizeof q) == 0);
    return;
  }
  FZ_CHECK(q.helicopter_id[0] != '\0' && strcmp(q.helicopter_id, m.helicopter_id) == 0);
  FZ_CHECK(q.seq == m.seq && q.t_utc_s == m.t_utc_s);
  FZ_CHECK(isfinite(q.t_utc_s) && q.t_utc_s > 0.0 && q.t_utc_s <= now + skew);
}

static void check_nan_leg(const fp_RouteLeg *l)
{
  FZ_CHECK(!l->valid && memchr(l->why, '\0', sizeof l->why));
  FZ_CHECK(isnan(l->bearing_deg) && isnan(l->heading_deg) && isnan(l->start_latitude_deg) &&
           isnan(l->start_longitude_deg) && isnan(l->start_east_m) &&
           isnan(l->start_north_m) && isnan(l->distance_m) && isnan(l->flight_time_s) &&
           isnan(l->depart_time_s) && isnan(l->arrive_time_s) && isnan(l->risk_printed_m2) &&
           isnan(l->risk_samples));
}

static void check_leg(const fp_RouteLeg *l)
{
  if (!l->valid) {
    check_nan_leg(l);
    return;
  }
  FZ_CHECK_IN(l->bearing_deg, 0.0, 360.0);
  FZ_CHECK_IN(l->heading_deg, 0.0, 360.0);
  FZ_CHECK_IN(l->start_latitude_deg, -90.0, 90.0);
  FZ_CHECK_IN(l->start_longitude_deg, -180.0, 180.0);
  FZ_CHECK(isfinite(l->start_east_m) && isfinite(l->start_north_m));
  FZ_CHECK(l->distance_m >= 0.0 && isfinite(l->distance_m) && l->flight_time_s >= 0.0 &&
           isfinite(l->flight_time_s));
  FZ_CHECK(isfinite(l->depart_time_s) && isfinite(l->arrive_time_s) &&
           l->arrive_time_s >= l->depart_time_s);
  FZ_CHECK(isfinite(l->risk_printed_m2) && l->risk_printed_m2 >= 0.0);
  FZ_CHECK(isnan(l->risk_samples) || (isfinite(l->risk_samples) && l->risk_samples >= 0.0));
}

static void check_msg(const rio_route_t *r, fp_status_t rc, const fp_error_t *err,
                      const fp_SearchRoute *m)
{
  if (fz_verbose())
    fprintf(stderr, "SearchRoute: %s, status %d: %s\n", fp_strerror(rc), (int)m->status,
            m->status_text);
  FZ_CHECK(memchr(m->helicopter_id, '\0', sizeof m->helicopter_id));
  FZ_CHECK(memchr(m->status_text, '\0', sizeof m->status_text) && m->status_text[0] != '\0');
  FZ_CHECK(m->status == fp_ROUTE_OK || m->status == fp_ROUTE_NONE ||
           m->status == fp_ROUTE_NO_DATA);
  FZ_CHECK(m->seq == r->seq && m->t_utc_s == r->t_utc_s);
  if (rc != FP_OK)
    FZ_CHECK(m->status == fp_ROUTE_NO_DATA && err->code == rc && err->msg[0] != '\0');
  if (m->status == fp_ROUTE_OK) {
    FZ_CHECK(m->route.valid);
    check_leg(&m->route);
    FZ_CHECK_IN(m->landing_latitude_deg, -90.0, 90.0);
    FZ_CHECK_IN(m->landing_longitude_deg, -180.0, 180.0);
    FZ_CHECK(isfinite(m->landing_east_m) && isfinite(m->landing_north_m) &&
             isfinite(m->expected_landing_time_s) && isfinite(m->latest_landing_time_s));
    FZ_CHECK(isfinite(m->margin_expected_s) && isfinite(m->margin_latest_s));
    if (m->from_helicopter)
      FZ_CHECK(isfinite(m->transit_depart_time_s) && isfinite(m->transit_distance_m) &&
               m->transit_distance_m >= 0.0 && isfinite(m->transit_time_s) &&
               m->transit_time_s >= 0.0);
    else
      FZ_CHECK(isnan(m->transit_depart_time_s) && isnan(m->transit_distance_m) &&
               isnan(m->transit_time_s));
  } else {
    check_nan_leg(&m->route);
    FZ_CHECK(isnan(m->margin_expected_s) && isnan(m->margin_latest_s) &&
             isnan(m->transit_distance_m));
  }
  if (m->status == fp_ROUTE_NO_DATA) {
    FZ_CHECK(!m->from_helicopter && isnan(m->landing_east_m) && isnan(m->landing_latitude_deg));
    check_nan_leg(&m->due_east);
  }
  check_leg(&m->due_east);
}

static pv_pipeline_t cap; /* only the frame and time origin are read */
static geo_frame_t frame;

static void set_frame(void)
{
  cap.t_origin_utc_s = T0;
  cap.origin_lat_deg = 42.03;
  cap.origin_lon_deg = 111.36;
  cap.origin_alt_m = 1260.0;
  geo_frame_init(&frame, cap.origin_lat_deg * GEO_DEG, cap.origin_lon_deg * GEO_DEG,
                 cap.origin_alt_m);
}

static rio_route_t header(void)
{
  rio_route_t r = { .helicopter_id = "heli-f", .seq = 9, .t_utc_s = T0 + 100.0,
                    .working_h_agl_m = 2000.0, .speed_mps = 72.2, .keep_margin_s = 20.0,
                    .def = { PV_DEF_ENVELOPE, (double)NAN }, .capsule = &cap, .frame = &frame };
  return r;
}

static void fuzz_planned(fz_t *f)
{
  static route_input_t in;
  memset(&in, 0, sizeof in);
  in.n = (size_t)(fz_u8(f) % 3) + 1;
  for (size_t k = 0; k < in.n; k++) {
    route_circle_t *c = &in.c[k];
    c->east_m = fz_num(f, 10.0);
    c->north_m = fz_num(f, 10.0);
    c->radius_m = fz_num(f, 5.0);
    c->safe_time_s = fz_num(f, 0.1);
  }
  in.land_east_m = fz_num(f, 10.0);
  in.land_north_m = fz_num(f, 10.0);
  in.expected_landing_s = fz_num(f, 0.1);
  in.latest_landing_s = fz_num(f, 0.1);
  in.from_heli = (fz_u8(f) & 1) != 0;
  in.heli_east_m = fz_num(f, 10.0);
  in.heli_north_m = fz_num(f, 10.0);
  in.now_s = fz_num(f, 0.1);
  in.speed_mps = 72.2;
  in.step_deg = 10.0; /* 36 directions: enough for the conversion, cheap per input */
  in.separation_m = 1000.0;
  double kept = fz_num(f, 0.1), margin = fabs(fz_num(f, 0.01));
  bool no_data = (fz_u8(f) & 1) != 0;
  route_candidate_t route, best, east;
  rio_route_t r = header();
  r.keep_margin_s = margin;
  if (no_data) {
    r.no_data = "no route: the fuzzer says so";
  } else {
    r.in = &in;
    r.choice = route_choose(&in, kept, margin, &route, &best, &east);
    r.route = &route;
    r.best = &best;
    r.due_east = &east;
  }
  static fp_SearchRoute m;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = rio_route_to_msg(&r, &m, &err);
  check_msg(&r, rc, &err, &m);
}

static void fuzz_candidate(fz_t *f, route_candidate_t *c)
{
  memset(c, 0, sizeof *c);
  c->valid = (fz_u8(f) & 1) != 0;
  fz_str(f, c->why, sizeof c->why);
  double *v[] = { &c->bearing_deg, &c->heading_deg, &c->start_east_m, &c->start_north_m,
                  &c->distance_m, &c->flight_time_s, &c->depart_s, &c->arrive_s,
                  &c->risk_printed, &c->risk_samples, &c->transit_depart_s,
                  &c->transit_distance_m, &c->transit_time_s };
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
    *v[i] = fz_num(f, 0.5);
}

static void fuzz_raw(fz_t *f)
{
  static route_input_t in;
  memset(&in, 0, sizeof in);
  route_choice_t choice = (route_choice_t)(fz_u8(f) % 5);
  route_candidate_t route, east;
  fuzz_candidate(f, &route);
  fuzz_candidate(f, &east);
  in.land_east_m = fz_num(f, 10.0);
  in.land_north_m = fz_num(f, 10.0);
  in.expected_landing_s = fz_num(f, 0.1);
  in.latest_landing_s = fz_num(f, 0.1);
  in.from_heli = (fz_u8(f) & 1) != 0;
  rio_route_t r = header();
  r.in = &in;
  r.choice = choice;
  r.route = &route;
  r.best = &route;
  r.due_east = &east;
  static fp_SearchRoute m;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = rio_route_to_msg(&r, &m, &err);
  check_msg(&r, rc, &err, &m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  fz_t f = { data, size };
  set_frame();
  switch (fz_u8(&f) % 3) {
  case 0: fuzz_request(&f); break;
  case 1: fuzz_planned(&f); break;
  default: fuzz_raw(&f); break;
  }
  return 0;
}
