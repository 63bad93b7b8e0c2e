/*
 * route_planner: the search route per helicopter over DDS.  Holds the latest
 * FlightPipeline of every body and the latest HelicopterState of every
 * helicopter, and answers each helicopter sample at most once: on its state
 * samples at most once per --replan-period of message time, and on the
 * first one after the pipelines changed; on every RouteRequest; and with
 * ROUTE_NO_DATA at once when the predictor's liveliness is lost.  A pipeline
 * change re-answers no sample (each body's pipeline arrives on its own, so
 * re-answering gave one sample a route and "no route" from two different
 * sets of pipelines).  The route is route_choose()'s (Zou 2024 section 3)
 * from the helicopter's position: transit to a start point on the union of
 * the pipelines at the working altitude, hold until the capsule's safe time
 * there, fly straight to the expected landing point; the route published
 * before is kept while it keeps the rules and no other arrives
 * route.keep_margin_s earlier, and a helicopter found inside a pipeline (no
 * route: the safety advisory first) is held inside it by the safety
 * monitor's calm rule (route_hold(), fp/calm.h) until it is outside by the
 * release margin on the body's current and previous pipeline; the kept
 * route's departure is kept too unless the rule makes it later (taken at
 * once) or an earlier one holds on the circles grown by the release margin
 * and is route.keep_margin_s earlier (route_calm_depart()).  Inputs are validated (node_io.c,
 * fp/monitor_io.h); rejects are counted by reason on NodeStatus.  Without a
 * current pipeline for every body the route says ROUTE_NO_DATA, never a
 * route.
 *   route_planner [--config FILE] [--domain N] [--max-age S] [--replan-period S]
 *                 [--status-period S] [--lease S] [--strength N] [--node-name NAME]
 *                 [--clock SPEC] [--max-skew S]
 * A body's pipeline at the working altitude is read with the same look-up
 * as the safety monitor's decision (pv_at_height), so that the two never
 * disagree about where a body may be.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/geodesy.h"
#include "fp/mission.h"
#include "fp/monitor_io.h"
#include "fp/node.h"
#include "fp/node_loop.h"
#include "node_io.h"
#include "route/route.h"

#define NODE "route_planner"


static const char *usage_text =
    "usage: route_planner [--config FILE] [--domain N] [--max-age SECONDS]\n"
    "                     [--replan-period SECONDS] [--status-period SECONDS]\n"
    "                     [--lease SECONDS] [--strength N] [--node-name NAME]\n"
    "                     [--clock SPEC] [--max-skew SECONDS]\n"
    "  (the output: SearchRoute)\n" FPN_NODE_USAGE
    "  --replan-period S  a new route on a helicopter's state at most this often (5),\n"
    "                     and on its first state after a pipeline change\n";

typedef struct heli {
  bool has_state;
  pv_heli_t last;             /* newest accepted state */
  double last_request_t;      /* newest accepted request time */
  double last_plan_t;         /* message time of the last route published */
  bool due;                   /* the pipelines changed since the last route published */
  double kept_bearing_deg;    /* start bearing of the route published, NaN: none */
  double kept_depart_s;       /* its departure (route_calm_depart), NaN: none */
  double plain_bearing_deg;   /* the same by the plain rule (the closing count) */
  calm_hold_t hold;           /* the bodies it is held inside (route_hold) */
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
  fpn_node_t node;             /* the node skeleton (fp/node_loop.h) */
  dds_entity_t rd_pipe, rd_heli, rd_req, wr_route;
  uint64_t routes, routes_ok, routes_kept;
  pv_definition_t def;         /* the mission's decision definition */
  calm_release_t release;      /* the mission's release margin (the calm hold) */
  /* reroutes and re-timings per helicopter id over the whole run, of the
   * routes published (route.keep_margin_s, the hold and calm departures)
   * and of the ones the plain rule (keep margin 0, no hold, the rule's
   * departure) would have published on the same answers: printed on exit */
  char tally_id[MIO_MAX_HELIS][33]; /* mio_id_index */
  struct {
    route_shown_t shown[3];    /* the plain rule, the mission's, the mission's routes
                                  with the rule's departure */
    unsigned reroutes[2], retimes[3];
    unsigned long long answers;
  } tally[MIO_MAX_HELIS];
  size_t n_tally;
  unsigned long long untallied;
} state_t;

static state_t st;

/* The pipelines at the working altitude as route_plan() takes them, built
 * once per change of the store (not per helicopter); the per-helicopter
 * fields are filled in by plan(). */
static struct {
  bool dirty;
  const char *why;          /* the pipelines cannot be combined, or NULL */
  size_t bad;               /* the body that says why */
  route_input_t in;
  geo_frame_t f;
  /* each body's circle on its previous pipeline of the same deployment
   * (the hold's release needs the margin on both); have_before[k] false:
   * none */
  route_input_t before;
  bool have_before[PV_MAX_BODIES];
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
  /* the previous pipelines, the current one standing in for a body without
   * one (its circle then unused) */
  const pv_pipeline_t *pb[PV_MAX_BODIES];
  bool any = false;
  for (size_t k = 0; k < ps->n_bodies; k++) {
    const pv_pipeline_t *q = mio_store_get_prev(ps, k);
    geo.have_before[k] = q && q->t_origin_utc_s == pp[k]->t_origin_utc_s &&
                         q->origin_lat_deg == cap->origin_lat_deg &&
                         q->origin_lon_deg == cap->origin_lon_deg;
    pb[k] = geo.have_before[k] ? q : pp[k];
    any = any || geo.have_before[k];
  }
  size_t bad;
  if (!any || route_input_from_mission(pb, ps->names, ps->n_bodies, &st.m, &st.def, NULL,
                                       &geo.before, &bad) != NULL)
    for (size_t k = 0; k < ps->n_bodies; k++)
      geo.have_before[k] = false; /* nothing before to hold on */
}

/* Count an answer of helicopter id by the plain rule (keep margin 0, no
 * hold) and the mission's (published), by route_change() as fp_monitor
 * --timeline does. */
static void tally(const char *id, fp_RouteStatus plain, const route_candidate_t *pr,
                  const fp_SearchRoute *msg, const route_candidate_t *published)
{
  int k = mio_id_index(st.tally_id, &st.n_tally, id);
  if (k < 0) {
    st.untallied++;
    return;
  }
  bool ok = plain == fp_ROUTE_OK;
  route_change_t c[2] = {
    route_change(&st.tally[k].shown[0], (int)plain, ok, ok ? pr->distance_m : (double)NAN,
                 ok ? pr->bearing_deg : (double)NAN, ok ? pr->arrive_s : (double)NAN),
    route_change(&st.tally[k].shown[1], (int)msg->status, msg->status == fp_ROUTE_OK,
                 msg->route.distance_m, msg->route.bearing_deg, msg->route.arrive_time_s)
  };
  for (int j = 0; j < 2; j++) {
    st.tally[k].reroutes[j] += c[j] == ROUTE_CHANGE_REROUTED;
    st.tally[k].retimes[j] += c[j] == ROUTE_CHANGE_RETIMED;
  }
  /* the same routes at the rule's departure: route_choose() does not read
   * the departure kept, so this is exactly what calm departures change */
  bool mok = msg->status == fp_ROUTE_OK;
  double rule_arrive = mok ? msg->route.arrive_time_s -
                                 (published->depart_s - published->rule_depart_s)
                           : (double)NAN;
  st.tally[k].retimes[2] += route_change(&st.tally[k].shown[2], (int)msg->status, mok,
                                         msg->route.distance_m, msg->route.bearing_deg,
                                         rule_arrive) == ROUTE_CHANGE_RETIMED;
  st.tally[k].answers++;
}

/* On exit: the reroutes and re-timings per helicopter by the plain rule
 * and by the mission's, over the same answers (tools/demo's summary prints
 * these). */
static void print_tally(void)
{
  printf(NODE ": reroutes and re-timings, plain rule (keep margin 0 s, no hold, the rule's "
         "departure) -> calm rule (keep margin %.0f s, held inside until %.0f %% of the "
         "radius, at least %.0f m, out; an earlier departure only %.0f s earlier on the "
         "circles grown by that margin), over the same answers:\n", st.m.route.keep_margin_s,
         100.0 * st.release.fraction, st.release.min_m, st.m.route.keep_margin_s);
  for (size_t k = 0; k < st.n_tally; k++)
    printf(NODE ":   %-10s reroutes %u -> %u, re-timings %u -> %u  (%llu answers; %u "
           "re-timings at the rule's departures)\n", st.tally_id[k], st.tally[k].reroutes[0],
           st.tally[k].reroutes[1], st.tally[k].retimes[0], st.tally[k].retimes[1],
           st.tally[k].answers, st.tally[k].retimes[2]);
  if (st.untallied)
    printf(NODE ":   (%llu answers of helicopters beyond the first %d not counted)\n",
           st.untallied, MIO_MAX_HELIS);
  fflush(stdout);
}

/* A route for helicopter i answering message time t (its state, or a
 * request): the route kept from before while it keeps the rules and the
 * best is not route.keep_margin_s earlier (route_choose()), none while the
 * helicopter is held inside a pipeline (route_hold()). */
static void plan(dds_entity_t wr, size_t i, double t)
{
  heli_t *h = &st.heli[i];
  rio_route_t r = { .helicopter_id = st.table.slot[i].id, .seq = ++h->seq, .t_utc_s = t,
                    .working_h_agl_m = st.m.route.working_h_agl_m,
                    .speed_mps = st.m.route.speed_kmh / 3.6,
                    .keep_margin_s = st.m.route.keep_margin_s, .def = st.def };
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
  char no_data[256];
  route_input_t in;
  route_candidate_t route, best, east, plain;
  fp_RouteStatus plain_status = fp_ROUTE_NO_DATA; /* under keep margin 0 */
  if (why) {
    char d[64];
    snprintf(no_data, sizeof no_data, "no route: %s: %s%s%s%s",
             ps->predictor_alive ? ps->names[bad] : "all bodies", why,
             geo_why ? " (decision: " : "", geo_why ? pv_definition_name(&st.def, d, sizeof d) : "",
             geo_why ? ")" : "");
    r.no_data = no_data;
  } else {
    const pv_pipeline_t *cap = &ps->pipe[0];
    in = geo.in;
    in.now_s = fmin(t, now) - cap->t_origin_utc_s;
    if (h->has_state) {
      double enu[3];
      geo_lla_deg_to_enu(&geo.f, h->last.lat_deg, h->last.lon_deg, h->last.alt_m, enu);
      in.from_heli = true;
      in.heli_east_m = enu[0];
      in.heli_north_m = enu[1];
    }
    /* the plain rule's input: the same, nothing held */
    route_input_t plain_in = in;
    /* the hold, released on the previous pipelines too (those trusted now) */
    const route_circle_t *before[PV_MAX_BODIES] = { NULL };
    for (size_t k = 0; k < ps->n_bodies; k++)
      if (geo.have_before[k] &&
          !pv_distrust_at(mio_store_get_prev(ps, k), now, st.o.max_age_s, st.o.max_skew_s,
                          st.m.route.working_h_agl_m))
        before[k] = &geo.before.c[k];
    route_hold(&h->hold, &st.release, cap->t_origin_utc_s, before, &in);
    r.choice = route_choose(&in, h->kept_bearing_deg, st.m.route.keep_margin_s, &route, &best,
                            &east);
    route_calm_depart(&in, r.choice, h->kept_bearing_deg, h->kept_depart_s,
                      st.m.route.keep_margin_s, &route);
    /* the same answer by the plain rule, for the closing count only */
    route_candidate_t pb, pe;
    plain_status = route_choose(&plain_in, h->plain_bearing_deg, 0.0, &plain, &pb, &pe) ==
                           ROUTE_CHOICE_NONE
                       ? fp_ROUTE_NONE
                       : fp_ROUTE_OK;
    h->plain_bearing_deg = plain_status == fp_ROUTE_OK ? plain.bearing_deg : (double)NAN;
    r.capsule = cap;
    r.frame = &geo.f;
    r.in = &in;
    r.route = &route;
    r.best = &best;
    r.due_east = &east;
  }
  fp_SearchRoute msg;
  fp_error_t err;
  if (rio_route_to_msg(&r, &msg, &err) != FP_OK)
    fpn_reject(&st.counters, NODE, "route_unfit", "%s", err.msg);
  if (msg.status == fp_ROUTE_OK) {
    h->kept_bearing_deg = msg.route.bearing_deg;
    h->kept_depart_s = msg.route.depart_time_s;
    st.routes_ok++;
    st.routes_kept += r.choice == ROUTE_CHOICE_KEPT;
  } else if (msg.status == fp_ROUTE_NONE) {
    h->kept_bearing_deg = h->kept_depart_s = (double)NAN; /* no longer keeps the rules */
  } /* NO_DATA: not known either way; the kept one is judged when data is back */
  if (fpn_write(wr, &msg, &st.counters, NODE, "SearchRoute")) {
    st.routes++;
    tally(st.table.slot[i].id, plain_status, &plain, &msg, &route);
  }
  h->last_plan_t = t;
  h->due = false;
}

/* The pipelines changed: every helicopter's next sample or request is
 * answered at once (not only after --replan-period), each sample once; the
 * predictor lost: every helicopter is told at once, "no data". */
static void pipelines_changed(dds_entity_t wr, bool predictor_lost)
{
  for (size_t i = 0; i < MIO_MAX_HELIS; i++) {
    if (!mio_heli_used(&st.table, i))
      continue;
    heli_t *h = &st.heli[i];
    h->due = true;
    if (predictor_lost && isfinite(h->last_plan_t))
      plan(wr, i, h->last_plan_t); /* withdraws the route: the one sample answered twice */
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
    h->kept_bearing_deg = h->kept_depart_s = h->plain_bearing_deg = (double)NAN;
    calm_hold_reset(&h->hold);
  }
  return i;
}

/* A helicopter state: its slot, *replan when it calls for a new route now;
 * -1 when rejected. */
static int on_heli(const fp_HelicopterState *m, bool *replan)
{
  pv_heli_t s;
  *replan = false;
  double now = fp_clock_now(&st.o.clock);
  if (!mio_heli_take(&st.counters, NODE, m, now, st.o.max_skew_s, &s))
    return -1;
  int j = mio_heli_find(&st.table, m->helicopter_id);
  if (j >= 0 && st.heli[j].has_state &&
      !mio_heli_newer(&st.counters, NODE, m, s.t_utc_s, st.heli[j].last.t_utc_s))
    return -1;
  int i = find_heli(m->helicopter_id, "HelicopterState", now);
  if (i < 0)
    return -1;
  heli_t *h = &st.heli[i];
  fpn_accept(&st.counters);
  bool first = !h->has_state;
  h->last = s;
  h->has_state = true;
  *replan = first || h->due || !(s.t_utc_s - h->last_plan_t < st.replan_s);
  return i;
}

static int on_request(const fp_RouteRequest *m)
{
  double now = fp_clock_now(&st.o.clock);
  rio_request_t q;
  const char *reason;
  fp_error_t err;
  if (rio_request_from_msg(m, now, st.o.max_skew_s, &q, &reason, &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, reason, "%s", err.msg);
    return -1;
  }
  int j = mio_heli_find(&st.table, q.helicopter_id);
  if (j >= 0 && q.t_utc_s <= st.heli[j].last_request_t) {
    fpn_reject(&st.counters, NODE, "request_stale", "RouteRequest %.32s seq %u at %.3f s is "
               "not newer than %.3f s", q.helicopter_id, q.seq, q.t_utc_s,
               st.heli[j].last_request_t);
    return -1;
  }
  int i = find_heli(q.helicopter_id, "RouteRequest", now);
  if (i < 0)
    return -1;
  fpn_accept(&st.counters);
  st.heli[i].last_request_t = q.t_utc_s;
  return i;
}

static void publish_status(void *ctx)
{
  (void)ctx;
  char detail[200];
  snprintf(detail, sizeof detail, "%zu helicopters, %llu routes written (%llu with a route, "
           "%llu of them kept), %llu failed, predictor %s", st.table.n,
           (unsigned long long)st.routes, (unsigned long long)st.routes_ok,
           (unsigned long long)st.routes_kept, (unsigned long long)st.counters.write_failed,
           st.pipes.predictor_alive ? "alive" : "not alive");
  fpn_node_status(&st.node, st.pipes.predictor_alive ? "ok" : "degraded", 0.0, detail);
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

/* One round of the loop: pipelines, then the helicopters' states and
 * requests. */
static void step(void *ctx)
{
  (void)ctx;
  bool was_alive = st.pipes.predictor_alive;
  if (mio_store_update(&st.pipes, st.rd_pipe, &st.counters, NODE)) {
    geo.dirty = true;
    pipelines_changed(st.wr_route, was_alive && !st.pipes.predictor_alive);
  }
  fpn_node_take(&st.node, st.rd_heli, FPN_TOPIC_HELICOPTER, take_heli, &st.wr_route);
  fpn_node_take(&st.node, st.rd_req, FPN_TOPIC_ROUTE_REQUEST, take_request, &st.wr_route);
  mio_heli_expire(&st.table, fp_clock_now(&st.o.clock), st.o.max_age_s);
}

/* --replan-period */
static int own_option(void *ctx, int c, const char *arg)
{
  (void)ctx;
  if (c != 'r')
    return 0;
  return fpn_parse_seconds(NODE, "--replan-period", arg, &st.replan_s);
}

int main(int argc, char **argv)
{
  static const struct option own[] = {
    { "replan-period", required_argument, NULL, 'r' },
    { NULL, 0, NULL, 0 },
  };
  fpn_node_init(&st.node, NODE, &st.o, &st.counters);
  st.replan_s = 5.0;
  int rc = fpn_node_parse(&st.node, argc, argv, FPN_OPT_ALL, own, "r:", usage_text, own_option,
                          NULL);
  if (rc >= 0)
    return rc;
  if (fpn_node_mission(&st.node, &st.m) != 0)
    return 1;
  mio_store_init(&st.pipes, &st.m, &st.o.clock, st.o.max_skew_s);
  st.def = mio_definition(&st.m);
  st.release = calm_release_of(&st.m);

  if (fpn_node_open(&st.node) != 0)
    return 1;
  dds_entity_t pp = st.node.pp;
  st.rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, -1); /* keep all, bounded */
  st.rd_heli = fpn_reader(pp, FPN_T_HELICOPTER, 0);
  st.rd_req = fpn_reader(pp, FPN_T_ROUTE_REQUEST, 0);
  st.wr_route = fpn_writer(pp, FPN_T_ROUTE, st.o.lease_s, st.o.strength);
  dds_entity_t rds[3] = { st.rd_pipe, st.rd_heli, st.rd_req };
  if (fpn_node_ready(&st.node, rds, 3, st.wr_route >= 0) != 0)
    return 1;
  char route[64];
  snprintf(route, sizeof route, "working altitude %.0f m, %.0f km/h, ",
           st.m.route.working_h_agl_m, st.m.route.speed_kmh);
  mio_print_start(NODE, &st.o, st.pipes.n_bodies, &st.def, route);
  fpn_node_run(&st.node, 0.05, step, publish_status, NULL);
  print_tally();
  fpn_node_close(&st.node);
  return 0;
}
