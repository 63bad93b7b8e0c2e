/*
 * situation_display: the range's situation picture in a web browser.  A DDS
 * process that subscribes to FlightPipeline, SafetyAdvisory, SearchRoute,
 * HelicopterState, BodyTrack and NodeStatus, keeps the scene
 * (display/scene.h) and serves it over HTTP (http.h): one page, its files,
 * /state.json and /events.  Inputs are validated like the other nodes';
 * what it cannot use is a counted reject and shown as NO DATA.  The DDS
 * loop never waits for a browser: it renders the snapshot and swaps it in
 * under the server's mutex (docs/display.md).
 *   situation_display [--config FILE] [--domain N] [--http ADDR:PORT] ...
 *
 * Topics:  FlightPipeline, SafetyAdvisory, SearchRoute   in (owned, state)
 *          HelicopterState, BodyTrack                    in (stream)
 *          NodeStatus                                    in (every status partition)
 *          NodeStatus                                    out (fp.status.situation_display)
 */
#define _POSIX_C_SOURCE 200809L
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "display/scene.h"
#include "fp/mission.h"
#include "fp/monitor_io.h"
#include "fp/node.h"
#include "fp/node_loop.h"
#include "fp/export.h"
#include "http.h"
#include "live_export.h"
#include "node_io.h"

#define NODE "situation_display"
#define RENDER_MIN_S 0.2    /* a changed scene is rendered at most this often */
#define RENDER_MAX_S 1.0    /* and at least this often (the ages move on) */
#define EXPORT_MIN_S 2.0    /* the exports: a changed scene at most this often */
#define EXPORT_MAX_S 10.0   /* and at least this often (ages: stale bodies) */

#ifndef DISPLAY_WWW_INSTALLED
#define DISPLAY_WWW_INSTALLED "../share/flight-pipeline/www"
#endif

static const char *usage_text =
    "usage: situation_display [--config FILE] [--domain N] [--http ADDR:PORT]\n"
    "                         [--www DIR] [--max-age SECONDS] [--status-period SECONDS]\n"
    "                         [--node-name NAME] [--clock SPEC] [--max-skew SECONDS]\n"
    "  --http ADDR:PORT the page's address (default 127.0.0.1:8080; port 0: any\n"
    "                   free port, printed at start)\n"
    "  --www DIR        the page's files (default: " DISPLAY_WWW_INSTALLED "\n"
    "                   beside the executable; from the build tree, the sources')\n"
    "  --config FILE    mission file (default: the embedded default mission)\n"
    "  --domain N       DDS domain (default: Cyclone's, or CYCLONEDDS_URI's)\n"
    "  --max-age S      a pipeline whose newest input is older, or a helicopter\n"
    "                   not heard for S, is shown as NO DATA (60)\n"
    "  --status-period S  NodeStatus period (1)\n"
    "  --node-name NAME NodeStatus key (situation_display or situation_display-...)\n"
    "  --clock SPEC     the clock it reasons on: system (default), or\n"
    "                   sim:ORIGIN_UTC_S:SCALE for a faster-than-real-time run\n"
    "  --max-skew S     message times more than S ahead of the clock are\n"
    "                   rejected (5)\n";

typedef struct state {
  fpn_node_opts_t o;
  fpn_counters_t counters;
  fpn_node_t node;           /* the node skeleton (fp/node_loop.h) */
  scene_t *scene;
  pv_pipeline_t work;        /* conversion workspace (200 kB) */
} state_t;

static state_t st;

static double now_utc(void)
{
  return fp_clock_now(&st.o.clock);
}


static bool take_pipeline(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_FlightPipeline *p = sample;
  int k = scene_body_index(st.scene, p->body);
  if (k < 0) {
    fpn_reject(&st.counters, NODE, "pipeline_unknown_body",
               "FlightPipeline body %.32s is not a body of the mission", p->body);
    return false;
  }
  scene_body_t *b = &st.scene->body[k];
  /* the predictor's periodic republication of what is held: no change */
  if (b->pipe_in == SCENE_USABLE && p->seq == b->pipe.seq && p->status == fp_PIPELINE_OK &&
      b->pipe.status == PV_PIPE_OK && p->valid_from_utc_s == b->pipe.valid_from_utc_s)
    return false;
  fp_error_t err;
  if (mio_pipeline_from_msg(p, &st.work, &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, "pipeline_invalid", "%s", err.msg);
    scene_reject_pipeline(st.scene, (size_t)k, err.msg);
    return true;
  }
  double now = now_utc();
  double newest = st.work.valid_from_utc_s;
  if (!isnan(st.work.t_origin_utc_s))
    newest = fmax(newest, st.work.t_origin_utc_s);
  if (isfinite(newest) && newest - now > st.o.max_skew_s) {
    char why[200];
    snprintf(why, sizeof why, "FlightPipeline body %.32s seq %llu: its inputs are %.3f s "
             "ahead of the clock (at most %g s)", p->body, (unsigned long long)p->seq,
             newest - now, st.o.max_skew_s);
    fpn_reject(&st.counters, NODE, "pipeline_future", "%s", why);
    scene_reject_pipeline(st.scene, (size_t)k, why);
    return true;
  }
  fpn_accept(&st.counters);
  scene_set_pipeline(st.scene, (size_t)k, &st.work);
  return true;
}

static bool take_track(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_BodyTrack *m = sample;
  int k = scene_body_index(st.scene, m->body);
  if (k < 0) {
    fpn_reject(&st.counters, NODE, "track_unknown_body",
               "BodyTrack body %.32s is not a body of the mission", m->body);
    return false;
  }
  scene_track_t t;
  dio_track_from_msg(m, &t);
  char src[80];
  snprintf(src, sizeof src, "BodyTrack %.32s seq %u", m->body, m->seq);
  fp_error_t err;
  if (scene_track_validate(st.scene, &t, now_utc(), src, &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, "track_invalid", "%s", err.msg);
    scene_reject_track(st.scene, (size_t)k, err.msg);
    return true;
  }
  fpn_accept(&st.counters);
  scene_set_track(st.scene, (size_t)k, &t);
  return true;
}

/* The helicopter of id (taken if new); NULL, counted, when there is no
 * room or no id. */
static scene_heli_t *heli_of(const char *id, const char *topic)
{
  if (id[0] == '\0') {
    fpn_reject(&st.counters, NODE, "helicopter_invalid", "%s: empty helicopter_id", topic);
    return NULL;
  }
  scene_heli_t *h = scene_heli(st.scene, id, now_utc());
  if (!h)
    fpn_reject(&st.counters, NODE, "helicopter_too_many",
               "%s %.32s: %d helicopters heard within %g s", topic, id, SCENE_MAX_HELIS,
               st.o.max_age_s);
  return h;
}

static bool take_heli(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_HelicopterState *m = sample;
  pv_heli_t s;
  fp_error_t err;
  const char *reason;
  double now = now_utc();
  fp_status_t rc = mio_heli_from_msg(m, now, st.o.max_skew_s, &s, &reason, &err);
  scene_heli_t *h = heli_of(m->helicopter_id, FPN_TOPIC_HELICOPTER);
  if (!h)
    return false;
  if (rc != FP_OK) {
    fpn_reject(&st.counters, NODE, reason, "%s", err.msg);
    h->state_in = SCENE_REJECTED;
    fp_strcpy(h->state_why, sizeof h->state_why, err.msg);
    return true;
  }
  if (h->state_in == SCENE_USABLE &&
      !mio_heli_newer(&st.counters, NODE, m, s.t_utc_s, h->state.t_utc_s))
    return false;
  fpn_accept(&st.counters);
  h->state = s;
  h->state_in = SCENE_USABLE;
  h->state_why[0] = '\0';
  return true;
}

static bool take_advisory(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_SafetyAdvisory *m = sample;
  scene_heli_t *h = heli_of(m->helicopter_id, FPN_TOPIC_ADVISORY);
  if (!h)
    return false;
  fp_error_t err;
  const char *reason = "advisory_invalid";
  fp_status_t rc = dio_advisory_from_msg(m, &h->adv, &err);
  if (rc == FP_OK && fp_clock_judge(h->adv.t_utc_s, now_utc(), st.o.max_skew_s) > 0) {
    reason = "advisory_future";
    rc = fp_fail(&err, FP_ERR_RANGE, "SafetyAdvisory %.32s seq %llu: t_utc_s %.3f s ahead of "
                 "the clock", m->helicopter_id, (unsigned long long)m->seq,
                 h->adv.t_utc_s - now_utc());
  }
  if (rc != FP_OK) {
    fpn_reject(&st.counters, NODE, reason, "%s", err.msg);
    h->adv_in = SCENE_REJECTED;
    fp_strcpy(h->adv_why, sizeof h->adv_why, err.msg);
    return true;
  }
  fpn_accept(&st.counters);
  h->adv_in = SCENE_USABLE;
  h->adv_why[0] = '\0';
  return true;
}

static bool take_route(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_SearchRoute *m = sample;
  scene_heli_t *h = heli_of(m->helicopter_id, FPN_TOPIC_ROUTE);
  if (!h)
    return false;
  fp_error_t err;
  if (dio_route_from_msg(m, &h->route, &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, "route_invalid", "%s", err.msg);
    h->route_in = SCENE_REJECTED;
    fp_strcpy(h->route_why, sizeof h->route_why, err.msg);
    return true;
  }
  fpn_accept(&st.counters);
  h->route_in = SCENE_USABLE;
  h->route_why[0] = '\0';
  return true;
}

/* NodeStatus needs the sample info (who wrote it: fpn_status_forged). */
static bool take_status(dds_entity_t rd)
{
  void *ptrs[16] = { NULL };
  dds_sample_info_t info[16];
  bool any = false;
  int total = 0;
  dds_return_t n;
  while (total < FPN_TAKE_MAX && (n = dds_take(rd, ptrs, info, 16, 16)) > 0) {
    for (int i = 0; i < n; i++) {
      if (!info[i].valid_data)
        continue;
      const fp_NodeStatus *m = ptrs[i];
      char why[300];
      if (fpn_status_forged(rd, &info[i], m, why, sizeof why)) {
        fpn_reject(&st.counters, NODE, "status_forged", "NodeStatus %.32s: %s", m->node, why);
        continue;
      }
      scene_node_t node;
      dio_node_from_msg(m, fp_mono_s(), &node);
      if (!scene_set_node(st.scene, &node)) {
        fpn_reject(&st.counters, NODE, "status_too_many", "NodeStatus %.32s: %d nodes known",
                   m->node, SCENE_MAX_NODES);
        continue;
      }
      fpn_accept(&st.counters);
      any = true;
    }
    total += n;
    dds_return_t rc = dds_return_loan(rd, ptrs, n);
    if (rc < 0) {
      fpn_reject_take(&st.counters, NODE, FPN_TOPIC_STATUS, rc);
      break;
    }
  }
  if (n < 0)
    fpn_reject_take(&st.counters, NODE, FPN_TOPIC_STATUS, n);
  return any;
}

/* Whether a writer of rd's topic is alive; a failed status read counts. */
static bool alive(dds_entity_t rd, const char *topic)
{
  dds_liveliness_changed_status_t lc;
  dds_return_t rc = dds_get_liveliness_changed_status(rd, &lc);
  if (rc != DDS_RETCODE_OK) {
    fpn_reject(&st.counters, NODE, "liveliness_status", "reading the %s reader's liveliness "
               "failed: %s", topic, dds_strretcode(rc));
    return false;
  }
  return lc.alive_count > 0;
}

static void render(http_server_t *http, uint64_t seq)
{
  char desc[40];
  fp_clock_describe(&st.o.clock, desc, sizeof desc);
  scene_clock_t c = { now_utc(), st.o.clock.simulated ? st.o.clock.scale : 1.0, desc,
                      fp_mono_s() };
  char *text;
  size_t len;
  fp_error_t err;
  if (scene_render(st.scene, &c, seq, &text, &len, &err) != FP_OK) {
    fprintf(stderr, NODE ": %s\n", err.msg);
    return;
  }
  http_publish(http, text, len);
}

/* "ADDR:PORT" into addr (len bytes) and *port; false (message printed). */
static bool parse_http(const char *arg, char *addr, size_t len, int *port)
{
  const char *colon = strrchr(arg, ':');
  char *end;
  long p = colon ? strtol(colon + 1, &end, 10) : -1;
  if (!colon || colon == arg || (size_t)(colon - arg) >= len || colon[1] == '\0' || *end ||
      p < 0 || p > 65535) {
    fprintf(stderr, NODE ": --http '%s': expected ADDR:PORT, e.g. 127.0.0.1:8080 (port 0 to "
            "65535)\n", arg);
    return false;
  }
  memcpy(addr, arg, (size_t)(colon - arg));
  addr[colon - arg] = '\0';
  *port = (int)p;
  return true;
}

/* The page's files: --www; else, for the executable of the build tree,
 * the source tree's; else the installed ones beside the executable. */
static const char *www_dir(const char *opt, char *buf, size_t len)
{
  if (opt)
    return opt;
  char exe[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  exe[n > 0 ? n : 0] = '\0';
  char *slash = strrchr(exe, '/');
  if (slash)
    *slash = '\0';
#if defined(DISPLAY_BUILD_DIR) && defined(DISPLAY_WWW_SOURCE)
  if (strcmp(exe, DISPLAY_BUILD_DIR) == 0)
    return DISPLAY_WWW_SOURCE;
#endif
  snprintf(buf, len, "%s/%s", exe, DISPLAY_WWW_INSTALLED);
  return buf;
}

enum { R_PIPE, R_TRACK, R_HELI, R_ADV, R_ROUTE, R_STAT, N_RD };

/* The loop's own state: the readers, the page, what is due. */
static struct {
  dds_entity_t rd[N_RD];
  http_server_t *http;
  live_export_t *lx;
  char addr[64];
  int port, bound;
  const char *www_opt;
  uint64_t seq;
  double last_render, last_export;
  bool dirty, export_dirty;
  bool pa, ma;               /* predictor, monitor alive (for NodeStatus) */
} loop = { .addr = "127.0.0.1", .port = 8080, .bound = -1, .last_render = -1e9,
           .last_export = -1e9, .dirty = true, .export_dirty = true };

/* --http, --www */
static int own_option(void *ctx, int c, const char *arg)
{
  (void)ctx;
  if (c == 'H')
    return parse_http(arg, loop.addr, sizeof loop.addr, &loop.port) ? 1 : -1;
  if (c == 'W') {
    loop.www_opt = arg;
    return 1;
  }
  return 0;
}

/* One round of the loop: every input, the liveliness of the outputs
 * shown, then the page and the exports when due. */
static void step(void *ctx)
{
  (void)ctx;
  fpn_node_t *n = &st.node;
  bool ch = fpn_node_take(n, loop.rd[R_PIPE], FPN_TOPIC_PIPELINE, take_pipeline, NULL);
  loop.dirty |= ch;
  loop.export_dirty |= ch;
  loop.dirty |= fpn_node_take(n, loop.rd[R_TRACK], FPN_TOPIC_TRACK, take_track, NULL);
  loop.dirty |= fpn_node_take(n, loop.rd[R_HELI], FPN_TOPIC_HELICOPTER, take_heli, NULL);
  loop.dirty |= fpn_node_take(n, loop.rd[R_ADV], FPN_TOPIC_ADVISORY, take_advisory, NULL);
  ch = fpn_node_take(n, loop.rd[R_ROUTE], FPN_TOPIC_ROUTE, take_route, NULL);
  loop.dirty |= ch;
  loop.export_dirty |= ch;
  loop.dirty |= take_status(loop.rd[R_STAT]);
  bool pa = alive(loop.rd[R_PIPE], FPN_TOPIC_PIPELINE),
       ma = alive(loop.rd[R_ADV], FPN_TOPIC_ADVISORY), ra = alive(loop.rd[R_ROUTE], FPN_TOPIC_ROUTE);
  if (pa != st.scene->predictor_alive || ma != st.scene->monitor_alive ||
      ra != st.scene->planner_alive)
    loop.dirty = loop.export_dirty = true;
  st.scene->predictor_alive = loop.pa = pa;
  st.scene->monitor_alive = loop.ma = ma;
  st.scene->planner_alive = ra;
  if (scene_expire(st.scene, now_utc()) > 0)
    loop.dirty = true;
  double mono = fp_mono_s();
  if ((loop.dirty && mono - loop.last_render >= RENDER_MIN_S) ||
      mono - loop.last_render >= RENDER_MAX_S) {
    render(loop.http, ++loop.seq);
    loop.last_render = mono;
    loop.dirty = false;
  }
  if ((loop.export_dirty && mono - loop.last_export >= EXPORT_MIN_S) ||
      mono - loop.last_export >= EXPORT_MAX_S) {
    lx_offer(loop.lx, st.scene, now_utc()); /* a copy; rendered on the export thread */
    loop.last_export = mono;
    loop.export_dirty = false;
  }
}

static void publish_status(void *ctx)
{
  (void)ctx;
  char detail[160];
  snprintf(detail, sizeof detail, "http://%s:%d/, snapshot %llu, predictor %s, monitor %s",
           loop.addr, loop.bound, (unsigned long long)loop.seq,
           loop.pa ? "alive" : "not alive", loop.ma ? "alive" : "not alive");
  fpn_node_status(&st.node, loop.pa && loop.ma ? "ok" : "degraded", 0.0, detail);
}

int main(int argc, char **argv)
{
  static const struct option own[] = {
    { "http", required_argument, NULL, 'H' },
    { "www", required_argument, NULL, 'W' },
    { NULL, 0, NULL, 0 },
  };
  fpn_node_init(&st.node, NODE, &st.o, &st.counters);
  int rc = fpn_node_parse(&st.node, argc, argv, FPN_OPT_MAX_AGE, own, "H:W:", usage_text,
                          own_option, NULL);
  if (rc >= 0)
    return rc;
  static mission_t m;
  if (fpn_node_mission(&st.node, &m) != 0)
    return 1;
  st.scene = scene_create(&m, st.o.max_age_s, st.o.max_skew_s);
  if (!st.scene) {
    fprintf(stderr, NODE ": out of memory\n");
    return 1;
  }
  /* the port first: a port in use ends it before DDS is touched */
  char wbuf[PATH_MAX + 64], why[512];
  loop.http = http_start(loop.addr, loop.port, www_dir(loop.www_opt, wbuf, sizeof wbuf),
                         &loop.bound, why, sizeof why);
  if (!loop.http) {
    fprintf(stderr, NODE ": %s\n", why);
    scene_destroy(st.scene);
    return 1;
  }
  if (fpn_node_open(&st.node) != 0) {
    http_stop(loop.http);
    scene_destroy(st.scene);
    return 1;
  }
  dds_entity_t pp = st.node.pp;
  loop.rd[R_PIPE] = fpn_reader(pp, FPN_T_PIPELINE, -1);
  loop.rd[R_TRACK] = fpn_reader(pp, FPN_T_TRACK, 0);
  loop.rd[R_HELI] = fpn_reader(pp, FPN_T_HELICOPTER, 0);
  loop.rd[R_ADV] = fpn_reader(pp, FPN_T_ADVISORY, -1);
  loop.rd[R_ROUTE] = fpn_reader(pp, FPN_T_ROUTE, -1);
  loop.rd[R_STAT] = fpn_reader(pp, FPN_T_STATUS, -1);
  if (fpn_node_ready(&st.node, loop.rd, N_RD, true) != 0) {
    http_stop(loop.http);
    scene_destroy(st.scene);
    return 1;
  }
  char clock[40];
  fp_clock_describe(&st.o.clock, clock, sizeof clock);
  printf(NODE ": %s, domain %d, %zu bodies, max age %.0f s, clock %s\n", st.o.node_name,
         st.o.domain, st.scene->n_bodies, st.o.max_age_s, clock);
  printf(NODE ": http://%s:%d/\n", loop.addr, loop.bound);
  fflush(stdout);

  loop.lx = lx_start(loop.http, m.name, m.decision.probability, EXP_DEFAULT_BLOCK_M);
  if (!loop.lx)
    fprintf(stderr, NODE ": the export thread did not start: /export/ answers 503\n");
  fpn_node_run(&st.node, 0.1, step, publish_status, NULL);
  lx_stop(loop.lx);
  http_stop(loop.http);
  fpn_node_close(&st.node);
  scene_destroy(st.scene);
  return 0;
}
