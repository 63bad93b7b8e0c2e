/*
 * fp_monitor: a topic monitor for the running system (Debian's Cyclone has
 * none).  Lists participants (host, process) and the endpoints of every
 * topic with type and QoS from the built-in topics, and prints the
 * project's topics as readable text as they arrive.  A NodeStatus whose
 * node name is not its writer's (the writer's status partition,
 * docs/topics.md) prints as "NodeStatus REJECTED", never as a status.
 * --list prints what discovery found once it has settled and exits; --json
 * prints one JSON object a line (json.c) for scripts.
 * --timeline prints one line per event a range officer follows and a
 * closing summary per helicopter (timeline.c).
 *   fp_monitor [--domain N] [--duration S] [--list] [--table] [--json] [--timeline]
 *              [--topics a,b,...]
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/monitor_io.h"
#include "fp/node.h"
#include "json.h"
#include "timeline.h"

static const char *usage_text =
    "usage: fp_monitor [--domain N] [--duration SECONDS] [--list] [--table] [--json]\n"
    "                  [--timeline] [--topics T1,T2,...]\n"
    "  --domain N   DDS domain (default: Cyclone's, or CYCLONEDDS_URI's)\n"
    "  --duration S stop after S seconds (default: run until SIGINT/SIGTERM)\n"
    "  --list       print participants and endpoints (built-in topics) once discovery\n"
    "               has settled (at least 1 s, then nothing new for 1 s; at most\n"
    "               --duration, or 10 s) and exit\n"
    "  --table      print each FlightPipeline as a Table-4-style view (whole kilometres)\n"
    "  --json       one JSON object a line: {\"topic\": ..., \"sample\": {every field}}\n"
    "               (with --list: {\"participant\": ...} and {\"writer\"|\"reader\": ...})\n"
    "  --timeline   one line per event: each new pipeline (radius and safe time at the\n"
    "               working altitude), each change of a helicopter's verdict or route;\n"
    "               at the end per helicopter its verdict changes, AT-RISK and NO-DATA\n"
    "               periods, reroutes, re-timings and the samples answered by more\n"
    "               than one route (default topics: FlightPipeline, SafetyAdvisory,\n"
    "               SearchRoute)\n"
    "  --topics     project topics to print (default all): DeploymentEvent, BodyTrack,\n"
    "               WindSounding, HelicopterState, FlightPipeline, NodeStatus,\n"
    "               SafetyAdvisory, SearchRoute, RouteRequest\n"
    "Exit status: 0 done, 1 a DDS failure, 2 a bad argument (an unknown topic).\n";

/* A participant property into the caller's buffer ("?" when absent). */
static const char *prop(const dds_qos_t *q, const char *name, char *buf, size_t len)
{
  char *v = NULL;
  if (q && dds_qget_prop(q, name, &v) && v) {
    snprintf(buf, len, "%s", v);
    dds_free(v);
  } else {
    snprintf(buf, len, "?");
  }
  return buf;
}

/* The QoS that matter to a reader of the project's topics, as words. */
static const char *qos_text(const dds_qos_t *q, char *buf, size_t len)
{
  dds_reliability_kind_t rel;
  dds_durability_kind_t dur;
  dds_history_kind_t hk;
  int32_t depth;
  dds_liveliness_kind_t lk;
  dds_duration_t lease, dl;
  dds_ownership_kind_t own;
  size_t n = 0;
  buf[0] = '\0';
#define ADD(...) (n += (size_t)snprintf(buf + n, n < len ? len - n : 0, __VA_ARGS__))
  if (dds_qget_reliability(q, &rel, NULL))
    ADD(" %s", rel == DDS_RELIABILITY_RELIABLE ? "reliable" : "best-effort");
  if (dds_qget_durability(q, &dur))
    ADD(" %s", dur == DDS_DURABILITY_VOLATILE ? "volatile"
               : dur == DDS_DURABILITY_TRANSIENT_LOCAL ? "transient-local" : "durable");
  if (dds_qget_history(q, &hk, &depth)) {
    if (hk == DDS_HISTORY_KEEP_ALL)
      ADD(" keep-all");
    else
      ADD(" keep-last %d", (int)depth);
  }
  if (dds_qget_liveliness(q, &lk, &lease) && lease != DDS_INFINITY)
    ADD(" lease %.2fs", (double)lease * 1e-9);
  if (dds_qget_deadline(q, &dl) && dl != DDS_INFINITY)
    ADD(" deadline %.2fs", (double)dl * 1e-9);
  if (dds_qget_ownership(q, &own) && own == DDS_OWNERSHIP_EXCLUSIVE)
    ADD(" exclusive");
#undef ADD
  return buf[0] == ' ' ? buf + 1 : buf;
}

static bool json_mode;

/* A JSON string literal of s (control characters and quotes escaped). */
static void json_str(const char *s)
{
  putchar('"');
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\')
      printf("\\%c", c);
    else if (c < 0x20)
      printf("\\u%04x", c);
    else
      putchar(c);
  }
  putchar('"');
}

/* Samples not read before on the built-in reader rd (and marks them read):
 * how discovery is seen to go on. */
static int unread(dds_entity_t rd)
{
  void *ptrs[64] = { NULL };
  dds_sample_info_t info[64];
  int total = 0, n;
  while ((n = dds_read_mask(rd, ptrs, info, 64, 64, DDS_NOT_READ_SAMPLE_STATE)) > 0) {
    total += n;
    dds_return_loan(rd, ptrs, n);
  }
  return total;
}

#define LIST_MIN_S 1.0   /* discovery runs at least this long */
#define LIST_QUIET_S 1.0 /* then settles: nothing new for this long */
#define LIST_MAX_S 10.0  /* without --duration, never longer */

/* Participants and endpoints from the built-in topics, printed once
 * discovery has settled (or at max_s).  0, or 1 when a built-in reader
 * cannot be made. */
static int list_builtin(dds_entity_t pp, double max_s)
{
  dds_entity_t rd[3] = {
    dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL),
    dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL),
    dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, NULL, NULL),
  };
  for (int k = 0; k < 3; k++)
    if (rd[k] < 0) {
      fprintf(stderr, "fp_monitor: cannot read the built-in topics: %s\n",
              dds_strretcode(rd[k]));
      return 1;
    }
  double t0 = fp_mono_s(), last_new = t0;
  for (;;) {
    double now = fp_mono_s();
    if (now - t0 >= max_s || fpn_stop_requested())
      break;
    if (now - t0 >= LIST_MIN_S && now - last_new >= LIST_QUIET_S)
      break;
    int n = 0;
    for (int k = 0; k < 3; k++)
      n += unread(rd[k]);
    if (n > 0)
      last_new = fp_mono_s();
    dds_sleepfor(DDS_MSECS(50));
  }
  static void *ptrs[1024];
  static dds_sample_info_t info[1024];
  int n = dds_read(rd[0], ptrs, info, 1024, 1024);
  if (!json_mode)
    printf("participants:\n");
  for (int i = 0; i < n; i++) {
    if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE)
      continue;
    const dds_builtintopic_participant_t *p = ptrs[i];
    char host[128], proc[128], pid[32];
    prop(p->qos, "__Hostname", host, sizeof host);
    prop(p->qos, "__ProcessName", proc, sizeof proc);
    prop(p->qos, "__Pid", pid, sizeof pid);
    if (json_mode) {
      printf("{\"participant\": {\"host\": ");
      json_str(host);
      printf(", \"process\": ");
      json_str(proc);
      printf(", \"pid\": ");
      json_str(pid);
      printf("}}\n");
    } else {
      printf("  host %-16s process %-18s pid %s\n", host, proc, pid);
    }
  }
  if (n > 0)
    dds_return_loan(rd[0], ptrs, n);
  for (int k = 1; k < 3; k++) {
    n = dds_read(rd[k], ptrs, info, 1024, 1024);
    const char *kind = k == 1 ? "writer" : "reader";
    if (!json_mode)
      printf("%ss:\n", kind);
    for (int i = 0; i < n; i++) {
      if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE)
        continue;
      const dds_builtintopic_endpoint_t *e = ptrs[i];
      if (strncmp(e->topic_name, "DCPS", 4) == 0)
        continue;
      char q[256];
      qos_text(e->qos, q, sizeof q);
      if (json_mode) {
        printf("{\"%s\": {\"topic\": ", kind);
        json_str(e->topic_name);
        printf(", \"type\": ");
        json_str(e->type_name);
        printf(", \"qos\": ");
        json_str(q);
        printf("}}\n");
      } else {
        printf("  %-16s %-22s %s\n", e->topic_name, e->type_name, q);
      }
    }
    if (n > 0)
      dds_return_loan(rd[k], ptrs, n);
  }
  fflush(stdout);
  return 0;
}

/* Whether topic is in the comma-separated list (NULL: every topic). */
static bool wanted(const char *list, const char *topic)
{
  if (!list)
    return true;
  size_t n = strlen(topic);
  for (const char *p = list; *p;) {
    const char *e = strchr(p, ',');
    size_t len = e ? (size_t)(e - p) : strlen(p);
    if (len == n && strncmp(p, topic, n) == 0)
      return true;
    if (!e)
      break;
    p = e + 1;
  }
  return false;
}

/* Every name of --topics is a project topic: else the message names it and
 * the known ones, and false. */
static bool topics_known(const char *list)
{
  for (const char *p = list;;) {
    const char *e = strchr(p, ',');
    size_t len = e ? (size_t)(e - p) : strlen(p);
    bool known = false;
    for (int k = 0; k < FPN_T_COUNT && !known; k++) {
      const char *name = fpn_topic_name((fpn_topic_id_t)k);
      known = strlen(name) == len && strncmp(p, name, len) == 0;
    }
    if (!known) {
      fprintf(stderr, "fp_monitor: --topics: unknown topic '%.*s'; known topics:", (int)len, p);
      for (int k = 0; k < FPN_T_COUNT; k++)
        fprintf(stderr, "%s %s", k ? "," : "", fpn_topic_name((fpn_topic_id_t)k));
      fprintf(stderr, "\n");
      return false;
    }
    if (!e)
      return true;
    p = e + 1;
  }
}

static bool table_mode, timeline_mode;

static void timeline_sample(tl_state_t *tl, fpn_topic_id_t t, const void *d)
{
  if (t == FPN_T_PIPELINE)
    tl_pipeline(tl, d);
  else if (t == FPN_T_ADVISORY)
    tl_advisory(tl, d);
  else if (t == FPN_T_ROUTE)
    tl_route(tl, d);
}

/* Table-4-style view of a pipeline: every whole kilometre above the site. */
static void print_table(const fp_FlightPipeline *p)
{
  printf("  %5s %8s %9s %9s %9s %9s\n", "h km", "R km", "T_s s", "east km", "north km",
         "P reach");
  for (uint32_t j = 0; j < p->levels._length; j++) {
    const fp_PipelineLevel *l = &p->levels._buffer[j];
    if (fmod(l->h_agl_m, 1000.0) != 0.0)
      continue;
    if (l->state == fp_LEVEL_PASSED)
      printf("  %5.0f   passed at %.1f s\n", l->h_agl_m / 1000.0, l->passed_time_s);
    else if (l->state != fp_LEVEL_REACHED)
      printf("  %5.0f   not reached\n", l->h_agl_m / 1000.0);
    else
      printf("  %5.0f %8.2f %9.1f %9.2f %9.2f %9.3f\n", l->h_agl_m / 1000.0,
             l->radius_m / 1000.0, l->safe_time_s, l->east_m / 1000.0, l->north_m / 1000.0,
             l->reach_probability);
  }
}

/* The pipeline definition an advisory or route used (docs/topics.md). */
static void print_definition(fp_PipelineDefinition d, double p)
{
  pv_definition_t def;
  char name[64];
  if (mio_definition_from_msg(d, p, &def) == FP_OK)
    printf(" | pipeline: %s", pv_definition_name(&def, name, sizeof name));
  else
    printf(" | pipeline: definition %d with probability %g unknown", (int)d, p);
}

/* An adaptive sample size's outcome, " adaptive ...", into buf; "" for a
 * fixed N. */
static const char *sample_size_text(const fp_SampleSize *z, char *buf, size_t n)
{
  static const char *stop[] = { "fixed", "target met", "time budget: target NOT met",
                                "max samples: target NOT met" };
  buf[0] = '\0';
  if (z->mode != fp_SAMPLES_ADAPTIVE)
    return buf;
  char w[64];
  if (z->reached_state == fp_WIDTH_FINITE)
    snprintf(w, sizeof w, "%.3f", z->reached_rel_ci);
  else
    snprintf(w, sizeof w, "%s", z->reached_state == fp_WIDTH_INFINITE
                                    ? "infinite (a bound not formed)"
                                    : "not judged (no level reached)");
  snprintf(buf, n, " adaptive: %u batches, %g radius half-width %s (target %.3f), %s;",
           z->batches, z->target_probability, w, z->target_rel_ci,
           (unsigned)z->stop < 4 ? stop[z->stop] : "?");
  return buf;
}

static void print_sample(const char *topic, const void *d)
{
  if (strcmp(topic, FPN_TOPIC_PIPELINE) == 0 && table_mode) {
    const fp_FlightPipeline *p = d;
    printf("\n== %s (seq %llu, %s; %s): expected landing %.1f s at east %.2f km, north "
           "%.2f km; latest %.1f s\n", p->body, (unsigned long long)p->seq,
           p->status == fp_PIPELINE_OK ? "ok" : "FAILED", p->status_text,
           p->expected_landing_time_s, p->expected_landing_east_m / 1000.0,
           p->expected_landing_north_m / 1000.0, p->latest_landing_time_s);
    print_table(p);
    return;
  }
  if (strcmp(topic, FPN_TOPIC_PIPELINE) == 0) {
    const fp_FlightPipeline *p = d;
    static const char *st[] = { "OK", "FAILED", "NO_DATA" };
    const fp_PipelineLevel *g = p->levels._length ? &p->levels._buffer[0] : NULL;
    char ss[160];
    printf("FlightPipeline %-8s seq %llu %s (%s) N=%u %s%s %.0f ms  landing %.1f s at "
           "(%.0f, %.0f) m, latest %.1f s; ground R %.0f m; track seq %u, wind %s/%u; "
           "%u levels, %u crossings\n",
           p->body, (unsigned long long)p->seq, st[p->status % 3], p->status_text, p->samples,
           p->sampler, sample_size_text(&p->sample_size, ss, sizeof ss), p->compute_ms,
           p->expected_landing_time_s, p->expected_landing_east_m,
           p->expected_landing_north_m, p->latest_landing_time_s, g ? g->radius_m : (double)NAN,
           p->track_seq, p->wind_station, p->wind_seq, p->levels._length, p->crossings._length);
  } else if (strcmp(topic, FPN_TOPIC_STATUS) == 0) {
    const fp_NodeStatus *s = d;
    printf("NodeStatus %s %s clock=%s accepted %llu last compute %.1f ms", s->node, s->health,
           s->clock, (unsigned long long)s->accepted, s->last_compute_ms);
    for (uint32_t k = 0; k < s->rejected._length; k++)
      printf(" %s=%llu", s->rejected._buffer[k].reason,
             (unsigned long long)s->rejected._buffer[k].count);
    printf(" | %s\n", s->detail);
  } else if (strcmp(topic, FPN_TOPIC_TRACK) == 0) {
    const fp_BodyTrack *t = d;
    printf("BodyTrack %-8s seq %u t %.3f (%.5f, %.5f, %.0f m) v (%.1f, %.1f, %.1f) m/s "
           "sigma %.0f m %.1f m/s\n", t->body, t->seq, t->t_utc_s, t->latitude_deg,
           t->longitude_deg, t->altitude_m, t->vel_east_mps, t->vel_north_mps, t->vel_up_mps,
           t->pos_sigma_m, t->vel_sigma_mps);
  } else if (strcmp(topic, FPN_TOPIC_HELICOPTER) == 0) {
    const fp_HelicopterState *h = d;
    printf("HelicopterState %s seq %u t %.3f (%.5f, %.5f, %.0f m)\n", h->helicopter_id, h->seq,
           h->t_utc_s, h->latitude_deg, h->longitude_deg, h->altitude_m);
  } else if (strcmp(topic, FPN_TOPIC_WIND) == 0) {
    const fp_WindSounding *w = d;
    printf("WindSounding %s seq %u t %.3f, %u levels\n", w->station, w->seq, w->t_utc_s,
           w->levels._length);
  } else if (strcmp(topic, FPN_TOPIC_ADVISORY) == 0) {
    const fp_SafetyAdvisory *a = d;
    static const char *v[] = { "safe by time", "safe by distance", "AT RISK", "NO DATA" };
    char at[32] = "at an unknown height";
    if (isfinite(a->h_agl_m))
      snprintf(at, sizeof at, "at %.0f m", a->h_agl_m);
    printf("SafetyAdvisory %s seq %llu t %.3f %s: %s", a->helicopter_id,
           (unsigned long long)a->seq, a->t_utc_s, at, v[a->overall % 4]);
    if (a->overall == fp_AT_RISK)
      printf(", escape heading %.0f deg", a->escape_heading_deg);
    for (uint32_t k = 0; k < a->bodies._length; k++) {
      const fp_BodyAdvice *b = &a->bodies._buffer[k];
      printf(" | %s: %s", b->body, v[b->verdict % 4]);
      /* the margin the verdict was judged on (AT RISK outside: held by the
       * calm rule, docs/topics.md "Calm verdicts") */
      if ((b->verdict == fp_AT_RISK || b->verdict == fp_SAFE_BY_DISTANCE) && isfinite(b->margin_m))
        printf(" (%s by %.0f m)", b->margin_m > 0 ? "outside" : "inside", fabs(b->margin_m));
    }
    print_definition(a->definition, a->definition_probability);
    printf("\n");
  } else if (strcmp(topic, FPN_TOPIC_ROUTE) == 0) {
    const fp_SearchRoute *r = d;
    static const char *st[] = { "ROUTE", "NO ROUTE", "NO DATA" };
    printf("SearchRoute %s seq %llu t %.3f: %s", r->helicopter_id, (unsigned long long)r->seq,
           r->t_utc_s, st[r->status % 3]);
    if (r->status == fp_ROUTE_OK) {
      const fp_RouteLeg *g = &r->route;
      if (r->from_helicopter)
        printf(" | leave at %.0f s for the start, %.1f km", r->transit_depart_time_s,
               r->transit_distance_m / 1e3);
      if (g->distance_m < 1.0)
        printf(" | no pipeline around the landing point (%.5f, %.5f) at the working altitude "
               "any more: fly straight to it, arrive %.0f s (%.0f s %s the expected landing)",
               r->landing_latitude_deg, r->landing_longitude_deg, g->arrive_time_s,
               fabs(r->margin_expected_s), r->margin_expected_s >= 0 ? "before" : "after");
      else
        printf(" | start %.1f deg from the landing point (%.5f, %.5f), %.2f km; at %.0f s fly "
               "%.1f deg for %.0f s, arrive %.0f s (%.0f s %s the expected landing); risk "
               "eq.17 %.3g m^2, samples %.4f | due east: %.2f km, arrive %.0f s",
               g->bearing_deg, g->start_latitude_deg, g->start_longitude_deg,
               g->distance_m / 1e3, g->depart_time_s, g->heading_deg, g->flight_time_s,
               g->arrive_time_s, fabs(r->margin_expected_s),
               r->margin_expected_s >= 0 ? "before" : "after", g->risk_printed_m2,
               g->risk_samples, r->due_east.distance_m / 1e3, r->due_east.arrive_time_s);
    } else {
      printf(" | %s", r->status_text);
    }
    print_definition(r->definition, r->definition_probability);
    printf("\n");
  } else if (strcmp(topic, FPN_TOPIC_ROUTE_REQUEST) == 0) {
    const fp_RouteRequest *q = d;
    printf("RouteRequest %s seq %u t %.3f\n", q->helicopter_id, q->seq, q->t_utc_s);
  } else if (strcmp(topic, FPN_TOPIC_DEPLOYMENT) == 0) {
    const fp_DeploymentEvent *e = d;
    printf("DeploymentEvent %s seq %u t %.3f (%.5f, %.5f, %.0f m) %.1f m/s %.1f deg %.1f deg\n",
           e->mission, e->seq, e->t_utc_s, e->latitude_deg, e->longitude_deg, e->altitude_m,
           e->speed_mps, e->flight_path_deg, e->azimuth_deg);
  }
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    { "domain", required_argument, NULL, 'd' }, { "duration", required_argument, NULL, 't' },
    { "list", no_argument, NULL, 'l' },         { "topics", required_argument, NULL, 'T' },
    { "table", no_argument, NULL, 'b' },         { "json", no_argument, NULL, 'j' },
    { "timeline", no_argument, NULL, 'L' },
    { "help", no_argument, NULL, 'h' },         { NULL, 0, NULL, 0 },
  };
  long domain = -1;
  double duration = -1.0; /* not given */
  bool list = false;
  const char *topics = NULL;
  int c;
  while ((c = getopt_long(argc, argv, "d:t:lT:bjLh", opts, NULL)) != -1) {
    char *end;
    switch (c) {
    case 'd':
      if (!fp_parse_long(optarg, 0, 232, &domain)) {
        fprintf(stderr, "fp_monitor: --domain %s: expected 0 to 232\n", optarg);
        return 2;
      }
      break;
    case 't':
      duration = strtod(optarg, &end);
      if (!*optarg || *end || !(duration > 0) || !isfinite(duration)) {
        fprintf(stderr, "fp_monitor: --duration %s: expected positive seconds\n", optarg);
        return 2;
      }
      break;
    case 'l': list = true; break;
    case 'T': topics = optarg; break;
    case 'b': table_mode = true; break;
    case 'j': json_mode = true; break;
    case 'L': timeline_mode = true; break;
    case 'h': printf("%s", usage_text); return 0;
    default: fprintf(stderr, "%s", usage_text); return 2;
    }
  }
  if (optind < argc) {
    fprintf(stderr, "fp_monitor: unexpected argument '%s'\n%s", argv[optind], usage_text);
    return 2;
  }
  if (topics && !topics_known(topics))
    return 2;
  if (timeline_mode && (json_mode || table_mode || list)) {
    fprintf(stderr, "fp_monitor: --timeline cannot be combined with --json, --table or --list\n");
    return 2;
  }
  if (timeline_mode && !topics)
    topics = "FlightPipeline,SafetyAdvisory,SearchRoute";
  static tl_state_t tl;
  tl_init(&tl, stdout);
  if (fpn_install_signals() != 0) {
    perror("fp_monitor: installing signal handlers");
    return 1;
  }
  dds_entity_t pp = fpn_participant((int)domain);
  if (pp < 0) {
    fprintf(stderr, "fp_monitor: cannot create a participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  if (list) {
    int lrc = list_builtin(pp, duration > 0 ? duration : LIST_MAX_S);
    dds_delete(pp);
    return lrc;
  }
  if (duration <= 0)
    duration = 1e12;
  enum { NT = FPN_T_COUNT };
  dds_entity_t rd[NT];
  dds_entity_t ws = dds_create_waitset(pp);
  if (ws < 0) {
    fprintf(stderr, "fp_monitor: cannot create a waitset: %s\n", dds_strretcode(ws));
    dds_delete(pp);
    return 1;
  }
  for (int k = 0; k < (int)NT; k++) {
    rd[k] = 0;
    if (!wanted(topics, fpn_topic_name((fpn_topic_id_t)k)))
      continue;
    /* the timeline counts every advisory and route (keep-all, bounded): a
     * keep-last reader could merge two answers to one sample */
    bool every = timeline_mode && (k == FPN_T_ADVISORY || k == FPN_T_ROUTE);
    rd[k] = fpn_reader(pp, (fpn_topic_id_t)k, every ? -1 : 0);
    if (rd[k] < 0) {
      fprintf(stderr, "fp_monitor: cannot read %s: %s\n", fpn_topic_name((fpn_topic_id_t)k),
              dds_strretcode(rd[k]));
      rd[k] = 0;
      continue;
    }
    dds_entity_t cond = dds_create_readcondition(rd[k], DDS_ANY_STATE);
    dds_return_t arc = cond < 0 ? cond : dds_waitset_attach(ws, cond, k);
    if (arc < 0) {
      fprintf(stderr, "fp_monitor: cannot wait on %s: %s\n", fpn_topic_name((fpn_topic_id_t)k),
              dds_strretcode(arc));
      dds_delete(pp);
      return 1;
    }
  }
  double t0 = fp_mono_s();
  while (!fpn_stop_requested() && fp_mono_s() - t0 < duration) {
    dds_attach_t trig[NT];
    dds_waitset_wait(ws, trig, NT, DDS_MSECS(100));
    for (int k = 0; k < (int)NT; k++) {
      if (rd[k] <= 0)
        continue;
      void *ptrs[16] = { NULL };
      dds_sample_info_t info[16];
      int n;
      while ((n = dds_take(rd[k], ptrs, info, 16, 16)) > 0) {
        char why[200];
        for (int i = 0; i < n; i++)
          if (info[i].valid_data && k == FPN_T_STATUS &&
              fpn_status_forged(rd[k], &info[i], ptrs[i], why, sizeof why) && json_mode)
            monitor_print_json((fpn_topic_id_t)k, ptrs[i], why);
          else if (info[i].valid_data && k == FPN_T_STATUS &&
                   fpn_status_forged(rd[k], &info[i], ptrs[i], why, sizeof why))
            printf("NodeStatus REJECTED (not as itself: %s): health %s\n", why,
                   ((const fp_NodeStatus *)ptrs[i])->health);
          else if (info[i].valid_data && timeline_mode)
            timeline_sample(&tl, (fpn_topic_id_t)k, ptrs[i]);
          else if (timeline_mode) {
            /* an instance without writers: nothing for the timeline */
          }
          else if (info[i].valid_data && json_mode)
            monitor_print_json((fpn_topic_id_t)k, ptrs[i], NULL);
          else if (info[i].valid_data)
            print_sample(fpn_topic_name((fpn_topic_id_t)k), ptrs[i]);
          else if (json_mode)
            printf("{\"topic\": \"%s\", \"instance\": \"%s\", \"sample\": null}\n",
                   fpn_topic_name((fpn_topic_id_t)k),
                   info[i].instance_state == DDS_IST_NOT_ALIVE_DISPOSED ? "disposed"
                                                                        : "no_writers");
          else
            printf("%s: an instance lost its writers\n", fpn_topic_name((fpn_topic_id_t)k));
        dds_return_loan(rd[k], ptrs, n);
      }
    }
    fflush(stdout);
  }
  if (timeline_mode) {
    printf("\n--- summary ---\n");
    tl_body_summary(&tl);
    tl_summary(&tl);
  }
  dds_delete(pp);
  return 0;
}
