/*
 * route_planner: the search route per helicopter over DDS.  Holds the latest
 * FlightPipeline of every body and the latest HelicopterState of every
 * helicopter, and publishes a SearchRoute for a helicopter when a pipeline
 * changes, when the predictor's liveliness is lost, when the helicopter asks
 * on RouteRequest, and on its state samples at most once per
 * --replan-period of message time.  The route is route_plan()'s (Zou 2024
 * section 3) from the helicopter's position: transit to a start point on the
 * union of the pipelines at the working altitude, hold until the capsule's
 * safe time there, fly straight to the expected landing point.  Inputs are
 * validated; rejects are counted by reason on NodeStatus.  Without a current
 * pipeline for every body the route says ROUTE_NO_DATA, never a route.
 *   route_planner [--config FILE] [--domain N] [--max-age S] [--replan-period S]
 *                 [--status-period S] [--lease S] [--strength N] [--node-name NAME]
 *                 [--clock SPEC] [--max-skew S]
 * A body's pipeline at the working altitude is read with the same look-up
 * as the safety monitor's decision (pv_at_height), so that the two never
 * disagree about where a body may be.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/geodesy.h"
#include "fp/mission.h"
#include "fp/monitor_io.h"
#include "fp/node.h"
#include "route/route.h"
#include "safety/safety.h"

#define NODE "route_planner"


static const char *usage_text =
    "usage: route_planner [--config FILE] [--domain N] [--max-age SECONDS]\n"
    "                     [--replan-period SECONDS] [--status-period SECONDS]\n"
    "                     [--lease SECONDS] [--strength N] [--node-name NAME]\n"
    "                     [--clock SPEC] [--max-skew SECONDS]\n"
    "  (the output: SearchRoute)\n" FPN_NODE_USAGE
    "  --replan-period S  a new route on a helicopter's state at most this often (5)\n";

typedef struct heli {
  bool has_state;
  safety_heli_t last;         /* newest accepted state */
  double last_request_t;      /* newest accepted request time */
  double last_plan_t;         /* message time of the last route published */
  uint64_t seq;
} heli_t;

typedef struct state {
  mission_t m;
  mio_store_t pipes;
  route_crossing_t cross[PV_MAX_BODIES][PV_MAX_CROSSINGS];
  mio_heli_table_t table;
  heli_t heli[MIO_MAX_HELIS];
  fpn_node_opts_t o;
  double replan_s;
  fpn_counters_t counters;
  uint64_t routes, routes_ok;
  pv_definition_t def;         /* the mission's decision definition */
} state_t;

static state_t st;

static void leg_to_msg(const route_candidate_t *c, const geo_frame_t *f, double h_agl,
                       fp_RouteLeg *o)
{
  memset(o, 0, sizeof *o);
  o->valid = c->valid;
  fp_strcpy(o->why, sizeof o->why, c->why);
  o->bearing_deg = c->bearing_deg;
  o->heading_deg = c->heading_deg;
  double enu[3] = { c->start_east_m, c->start_north_m, h_agl };
  geo_enu_to_lla_deg(f, enu, &o->start_latitude_deg, &o->start_longitude_deg, NULL);
  o->start_east_m = c->start_east_m;
  o->start_north_m = c->start_north_m;
  o->distance_m = c->distance_m;
  o->flight_time_s = c->flight_time_s;
  o->depart_time_s = c->depart_s;
  o->arrive_time_s = c->arrive_s;
  o->risk_printed_m2 = c->risk_printed;
  o->risk_samples = c->risk_samples;
}

/* A leg that says nothing: not valid, every figure NaN. */
static void empty_leg(fp_RouteLeg *o)
{
  memset(o, 0, sizeof *o);
  double *f[] = { &o->bearing_deg, &o->heading_deg, &o->start_latitude_deg,
                  &o->start_longitude_deg, &o->start_east_m, &o->start_north_m,
                  &o->distance_m, &o->flight_time_s, &o->depart_time_s, &o->arrive_time_s,
                  &o->risk_printed_m2, &o->risk_samples };
  for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
    *f[i] = NAN;
}

/* The pipelines at the working altitude as route_plan() takes them, built
 * once per change of the store (not per helicopter); the per-helicopter
 * fields are filled in by plan(). */
static struct {
  bool dirty;
  const char *why;          /* the pipelines cannot be combined, or NULL */
  size_t bad;               /* the body that says why */
  route_input_t in;
  geo_frame_t f;
  double land_lat_deg, land_lon_deg;
} geo = { .dirty = true };

static void build_geometry(void)
{
  const mio_store_t *ps = &st.pipes;
  const pv_pipeline_t *cap = &ps->pipe[0];
  geo.dirty = false;
  const pv_pipeline_t *pp[PV_MAX_BODIES];
  for (size_t k = 0; k < ps->n_bodies; k++)
    pp[k] = &ps->pipe[k]; /* plan() checks each is received and trusted first */
  route_input_t *in = &geo.in;
  geo.why = route_input_from_mission(pp, ps->names, ps->n_bodies, &st.m, &st.def, st.cross, in,
                                     &geo.bad);
  if (geo.why)
    return;
  geo_frame_init(&geo.f, cap->origin_lat_deg * GEO_DEG, cap->origin_lon_deg * GEO_DEG,
                 cap->origin_alt_m);
  double enu[3] = { in->land_east_m, in->land_north_m, 0.0 };
  geo_enu_to_lla_deg(&geo.f, enu, &geo.land_lat_deg, &geo.land_lon_deg, NULL);
}

/* A route for helicopter h at message time t (its state, or a request). */
static void plan(dds_entity_t wr, size_t i, double t)
{
  heli_t *h = &st.heli[i];
  fp_SearchRoute msg;
  memset(&msg, 0, sizeof msg);
  fp_strcpy(msg.helicopter_id, sizeof msg.helicopter_id, st.table.slot[i].id);
  msg.seq = ++h->seq;
  msg.t_utc_s = t;
  msg.working_h_agl_m = st.m.route.working_h_agl_m;
  msg.speed_mps = st.m.route.speed_kmh / 3.6;
  msg.status = fp_ROUTE_NO_DATA;
  mio_definition_to_msg(&st.def, &msg.definition, &msg.definition_probability);
  /* every double NaN until known, so nothing reads as a figure */
  double *nan_fields[] = { &msg.t_origin_utc_s, &msg.origin_latitude_deg,
                           &msg.origin_longitude_deg, &msg.origin_altitude_m,
                           &msg.landing_latitude_deg, &msg.landing_longitude_deg,
                           &msg.landing_east_m, &msg.landing_north_m,
                           &msg.expected_landing_time_s, &msg.latest_landing_time_s,
                           &msg.transit_depart_time_s, &msg.transit_distance_m,
                           &msg.transit_time_s,
                           &msg.margin_expected_s, &msg.margin_latest_s };
  for (size_t f = 0; f < sizeof nan_fields / sizeof nan_fields[0]; f++)
    *nan_fields[f] = NAN;
  empty_leg(&msg.route);
  empty_leg(&msg.due_east);

  const mio_store_t *ps = &st.pipes;
  const char *why = ps->predictor_alive ? NULL : "the predictor's liveliness is lost";
  size_t bad = 0;
  double now = fp_clock_now(&st.o.clock);
  for (size_t k = 0; !why && k < ps->n_bodies; k++) {
    /* a stale pipeline still counts when its body has passed the working
     * altitude (a passage stays true: a landed body's last pipeline) */
    why = pv_distrust_at(mio_store_get(ps, k), now, st.o.max_age_s, st.o.max_skew_s,
                         st.m.route.working_h_agl_m);
    bad = k;
  }
  if (!why && geo.dirty)
    build_geometry();
  const char *geo_why = NULL;
  if (!why && geo.why) {
    why = geo_why = geo.why;
    bad = geo.bad;
  }
  if (why) {
    char d[64];
    snprintf(msg.status_text, sizeof msg.status_text, "no route: %s: %s%s%s%s",
             ps->predictor_alive ? ps->names[bad] : "all bodies", why,
             geo_why ? " (decision: " : "", geo_why ? pv_definition_name(&st.def, d, sizeof d) : "",
             geo_why ? ")" : "");
  } else {
    const pv_pipeline_t *cap = &ps->pipe[0];
    route_input_t in = geo.in;
    in.now_s = fmin(t, now) - cap->t_origin_utc_s;
    if (h->has_state) {
      double enu[3];
      geo_lla_deg_to_enu(&geo.f, h->last.lat_deg, h->last.lon_deg, h->last.alt_m, enu);
      in.from_heli = true;
      in.heli_east_m = enu[0];
      in.heli_north_m = enu[1];
    }
    route_candidate_t best, east;
    bool ok = route_plan(&in, &best, &east);
    msg.t_origin_utc_s = cap->t_origin_utc_s;
    msg.origin_latitude_deg = cap->origin_lat_deg;
    msg.origin_longitude_deg = cap->origin_lon_deg;
    msg.origin_altitude_m = cap->origin_alt_m;
    msg.landing_latitude_deg = geo.land_lat_deg;
    msg.landing_longitude_deg = geo.land_lon_deg;
    msg.landing_east_m = in.land_east_m;
    msg.landing_north_m = in.land_north_m;
    msg.expected_landing_time_s = in.expected_landing_s;
    msg.latest_landing_time_s = in.latest_landing_s;
    msg.from_helicopter = in.from_heli;
    double hw = st.m.route.working_h_agl_m;
    leg_to_msg(&best, &geo.f, hw, &msg.route);
    leg_to_msg(&east, &geo.f, hw, &msg.due_east);
    if (ok) {
      msg.status = fp_ROUTE_OK;
      if (in.from_heli) {
        msg.transit_depart_time_s = best.transit_depart_s;
        msg.transit_distance_m = best.transit_distance_m;
        msg.transit_time_s = best.transit_time_s;
      }
      msg.margin_expected_s = best.margin_expected_s;
      msg.margin_latest_s = in.latest_landing_s - best.arrive_s;
      snprintf(msg.status_text, sizeof msg.status_text,
               "start %.1f deg from the landing point, %.0f m, heading %.1f deg, "
               "arrive %.0f s after deployment",
               best.bearing_deg, best.distance_m, best.heading_deg, best.arrive_s);
      st.routes_ok++;
    } else {
      msg.status = fp_ROUTE_NONE;
      snprintf(msg.status_text, sizeof msg.status_text, "no direction keeps the rules: %s",
               best.why);
    }
  }
  if (fpn_write(wr, &msg, &st.counters, NODE, "SearchRoute"))
    st.routes++;
  h->last_plan_t = t;
}

static void plan_all(dds_entity_t wr)
{
  for (size_t i = 0; i < MIO_MAX_HELIS; i++) {
    if (!mio_heli_used(&st.table, i))
      continue;
    heli_t *h = &st.heli[i];
    double t = h->has_state ? fmax(h->last.t_utc_s, h->last_request_t) : h->last_request_t;
    plan(wr, i, t);
  }
}

/* The slot of helicopter id heard now; -1 (counted) when every slot is held
 * by a helicopter heard within --max-age. */
static int find_heli(const char *id, const char *topic, double now)
{
  bool fresh;
  int i = mio_heli_slot(&st.table, id, now, st.o.max_age_s, &fresh);
  if (i < 0) {
    fpn_reject(&st.counters, NODE, "helicopter_too_many",
               "%s %.32s: %d helicopters heard within %g s", topic, id, MIO_MAX_HELIS,
               st.o.max_age_s);
    return -1;
  }
  if (fresh) {
    heli_t *h = &st.heli[i];
    memset(h, 0, sizeof *h);
    h->last.t_utc_s = h->last_request_t = h->last_plan_t = -INFINITY;
  }
  return i;
}

/* A helicopter state: its slot, *replan when it calls for a new route now;
 * -1 when rejected. */
static int on_heli(const fp_HelicopterState *m, bool *replan)
{
  safety_heli_t s;
  fp_error_t err;
  const char *reason;
  *replan = false;
  double now = fp_clock_now(&st.o.clock);
  if (mio_heli_from_msg(m, now, st.o.max_skew_s, &s, &reason, &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, reason, "%s", err.msg);
    return -1;
  }
  int j = mio_heli_find(&st.table, m->helicopter_id);
  if (j >= 0 && st.heli[j].has_state && s.t_utc_s <= st.heli[j].last.t_utc_s) {
    fpn_reject(&st.counters, NODE, "helicopter_stale",
               "HelicopterState %.32s seq %u at %.3f s is not newer than %.3f s",
               m->helicopter_id, m->seq, s.t_utc_s, st.heli[j].last.t_utc_s);
    return -1;
  }
  int i = find_heli(m->helicopter_id, "HelicopterState", now);
  if (i < 0)
    return -1;
  heli_t *h = &st.heli[i];
  fpn_accept(&st.counters);
  bool first = !h->has_state;
  h->last = s;
  h->has_state = true;
  *replan = first || !(s.t_utc_s - h->last_plan_t < st.replan_s);
  return i;
}

static int on_request(const fp_RouteRequest *m)
{
  char src[80];
  snprintf(src, sizeof src, "RouteRequest %.32s seq %u", m->helicopter_id, m->seq);
  double now = fp_clock_now(&st.o.clock);
  int judge = fp_clock_judge(m->t_utc_s, now, st.o.max_skew_s);
  if (m->helicopter_id[0] == '\0' || judge < 0) {
    fpn_reject(&st.counters, NODE, "request_invalid", "%s: empty id or t_utc_s = %g", src,
               m->t_utc_s);
    return -1;
  }
  if (judge > 0) {
    fpn_reject(&st.counters, NODE, "request_future", "%s: t_utc_s = %.3f s is %.3f s ahead "
               "of the clock (at most %g s)", src, m->t_utc_s, m->t_utc_s - now,
               st.o.max_skew_s);
    return -1;
  }
  int j = mio_heli_find(&st.table, m->helicopter_id);
  if (j >= 0 && m->t_utc_s <= st.heli[j].last_request_t) {
    fpn_reject(&st.counters, NODE, "request_stale", "%s at %.3f s is not newer than %.3f s",
               src, m->t_utc_s, st.heli[j].last_request_t);
    return -1;
  }
  int i = find_heli(m->helicopter_id, "RouteRequest", now);
  if (i < 0)
    return -1;
  fpn_accept(&st.counters);
  st.heli[i].last_request_t = m->t_utc_s;
  return i;
}

static void publish_status(dds_entity_t wr)
{
  char detail[200];
  snprintf(detail, sizeof detail, "%zu helicopters, %llu routes written (%llu with a route), "
           "%llu failed, predictor %s", st.table.n, (unsigned long long)st.routes,
           (unsigned long long)st.routes_ok, (unsigned long long)st.counters.write_failed,
           st.pipes.predictor_alive ? "alive" : "not alive");
  fpn_status_publish(wr, st.o.node_name, st.pipes.predictor_alive ? "ok" : "degraded",
                     &st.o.clock, &st.counters, 0.0, detail);
}

static bool take_heli(void *wr, const void *s)
{
  bool replan;
  int i = on_heli(s, &replan);
  if (i >= 0 && replan)
    plan(*(dds_entity_t *)wr, (size_t)i, st.heli[i].last.t_utc_s);
  return false;
}

static bool take_request(void *wr, const void *s)
{
  int i = on_request(s);
  if (i >= 0)
    plan(*(dds_entity_t *)wr, (size_t)i, st.heli[i].last_request_t);
  return false;
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    FPN_NODE_LONGOPTS,
    { "replan-period", required_argument, NULL, 'r' },
    { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  st.o = fpn_node_opts_default(NODE);
  st.replan_s = 5.0;
  int c, bad = 0;
  while ((c = getopt_long(argc, argv, FPN_NODE_SHORTOPTS "r:h", opts, NULL)) != -1) {
    int r = fpn_node_option(c, optarg, NODE, &st.o);
    if (r < 0)
      return 2;
    if (r > 0)
      continue;
    switch (c) {
    case 'r': bad = fpn_parse_seconds(NODE, "--replan-period", optarg, &st.replan_s) < 0; break;
    case 'h': printf("%s", usage_text); return 0;
    default: fprintf(stderr, "%s", usage_text); return 2;
    }
    if (bad)
      return 2;
  }
  if (optind < argc) {
    fprintf(stderr, NODE ": unexpected argument '%s'\n%s", argv[optind], usage_text);
    return 2;
  }
  fp_error_t err;
  if (mission_load(st.o.config, &st.m, &err) != FP_OK) {
    fprintf(stderr, NODE ": %s\n", err.msg);
    return 1;
  }
  mio_store_init(&st.pipes, &st.m, &st.o.clock, st.o.max_skew_s);
  st.def = mio_definition(&st.m);

  if (fpn_install_signals() != 0) {
    perror(NODE ": installing signal handlers");
    return 1;
  }
  dds_entity_t pp = fpn_participant(st.o.domain);
  if (pp < 0) {
    fprintf(stderr, NODE ": cannot create a DDS participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, -1); /* keep all, bounded */
  dds_entity_t rd_heli = fpn_reader(pp, FPN_T_HELICOPTER, 0);
  dds_entity_t rd_req = fpn_reader(pp, FPN_T_ROUTE_REQUEST, 0);
  dds_entity_t wr_route = fpn_writer(pp, FPN_T_ROUTE, st.o.lease_s, st.o.strength);
  dds_entity_t wr_stat = fpn_status_writer(pp, NODE, st.o.node_name);
  dds_entity_t rds[3] = { rd_pipe, rd_heli, rd_req };
  dds_entity_t ws = rd_pipe < 0 || rd_heli < 0 || rd_req < 0 ? -1 : fpn_waitset(pp, rds, 3);
  if (rd_pipe < 0 || rd_heli < 0 || rd_req < 0 || wr_route < 0 || wr_stat < 0 || ws < 0) {
    fprintf(stderr, NODE ": creating readers, writers or the waitset failed\n");
    dds_delete(pp);
    return 1;
  }
  char clock[40];
  fp_clock_describe(&st.o.clock, clock, sizeof clock);
  char defn[64];
  printf(NODE ": %s, domain %d, ownership strength %d, %zu bodies, working altitude %.0f m, "
         "%.0f km/h, max age %.0f s, clock %s, pipeline %s\n", st.o.node_name, st.o.domain,
         st.o.strength, st.pipes.n_bodies, st.m.route.working_h_agl_m, st.m.route.speed_kmh,
         st.o.max_age_s, clock, pv_definition_name(&st.def, defn, sizeof defn));
  fflush(stdout);
  double next_status = 0.0;
  while (!fpn_stop_requested()) {
    fpn_tick(); /* the outputs' liveliness: this loop is going round */
    dds_attach_t trig[3];
    dds_return_t wrc = dds_waitset_wait(ws, trig, 3, DDS_MSECS(50));
    if (wrc < 0) {
      fprintf(stderr, NODE ": waiting on the waitset failed: %s\n", dds_strretcode(wrc));
      dds_sleepfor(DDS_MSECS(50));
    }
    if (mio_store_update(&st.pipes, rd_pipe, &st.counters, NODE)) {
      geo.dirty = true;
      plan_all(wr_route);
    }
    fpn_reject_take(&st.counters, NODE, FPN_TOPIC_HELICOPTER,
                    fpn_take_each(rd_heli, take_heli, &wr_route, NULL));
    fpn_reject_take(&st.counters, NODE, FPN_TOPIC_ROUTE_REQUEST,
                    fpn_take_each(rd_req, take_request, &wr_route, NULL));
    mio_heli_expire(&st.table, fp_clock_now(&st.o.clock), st.o.max_age_s);
    double now = fp_mono_s();
    if (now >= next_status) {
      publish_status(wr_stat);
      next_status = now + st.o.status_period_s;
    }
  }
  printf(NODE ": stopping\n");
  dds_delete(pp);
  return 0;
}
