/* Node plumbing (see fp/node.h). */
#define _POSIX_C_SOURCE 200809L
#include "fp/node.h"
#include "fp/wind.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

dds_qos_t *fpn_qos(fpn_qos_kind_t kind, double lease_s)
{
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  if (lease_s > 0.0)
    dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC,
                        DDS_MSECS((int64_t)(lease_s * 1000.0)));
  switch (kind) {
  case FPN_QOS_OWNED:
    dds_qset_ownership(q, DDS_OWNERSHIP_EXCLUSIVE);
    /* fall through */
  case FPN_QOS_STATE:
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    break;
  case FPN_QOS_STREAM:
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 8);
    break;
  }
  return q;
}

/* max_samples: what a keep-all reader of the topic holds at most (all
 * instances together), sized to the sample: about 1.5 MB of BodyTrack,
 * 0.7 MB of WindSounding at its 256 levels. */
static const struct {
  const char *name;
  const dds_topic_descriptor_t *desc;
  fpn_qos_kind_t kind;
  int32_t max_samples;
} topics[FPN_T_COUNT] = {
  [FPN_T_DEPLOYMENT] = { FPN_TOPIC_DEPLOYMENT, &fp_DeploymentEvent_desc, FPN_QOS_STATE, 1024 },
  [FPN_T_TRACK] = { FPN_TOPIC_TRACK, &fp_BodyTrack_desc, FPN_QOS_STREAM, 4096 },
  [FPN_T_WIND] = { FPN_TOPIC_WIND, &fp_WindSounding_desc, FPN_QOS_STATE, 64 },
  [FPN_T_HELICOPTER] = { FPN_TOPIC_HELICOPTER, &fp_HelicopterState_desc, FPN_QOS_STREAM, 4096 },
  [FPN_T_PIPELINE] = { FPN_TOPIC_PIPELINE, &fp_FlightPipeline_desc, FPN_QOS_OWNED, 64 },
  [FPN_T_STATUS] = { FPN_TOPIC_STATUS, &fp_NodeStatus_desc, FPN_QOS_STATE, 1024 },
  [FPN_T_ADVISORY] = { FPN_TOPIC_ADVISORY, &fp_SafetyAdvisory_desc, FPN_QOS_OWNED, 4096 },
  [FPN_T_ROUTE] = { FPN_TOPIC_ROUTE, &fp_SearchRoute_desc, FPN_QOS_OWNED, 1024 },
  [FPN_T_ROUTE_REQUEST] = { FPN_TOPIC_ROUTE_REQUEST, &fp_RouteRequest_desc, FPN_QOS_STREAM, 4096 },
};

const char *fpn_topic_name(fpn_topic_id_t t)
{
  return t < FPN_T_COUNT ? topics[t].name : "?";
}

/* The writers whose liveliness fpn_tick() asserts. */
#define MAX_LIVE 8
static struct live {
  dds_entity_t wr;
  double lease_s;
  double asserted_s;  /* last successful assertion (monotonic) */
  double logged_s;    /* last logged failure */
} live[MAX_LIVE];
static int n_live;

/* A publisher or subscriber in one partition (NULL: pp itself). */
static dds_entity_t in_partition(dds_entity_t pp, const char *part, bool writer)
{
  if (!part)
    return pp;
  dds_qos_t *q = dds_create_qos();
  dds_qset_partition1(q, part);
  dds_entity_t e = writer ? dds_create_publisher(pp, q, NULL) : dds_create_subscriber(pp, q, NULL);
  dds_delete_qos(q);
  return e;
}

static dds_entity_t endpoint(dds_entity_t pp, fpn_topic_id_t t, int history, double lease_s,
                             int strength, bool writer, const char *part)
{
  if (t >= FPN_T_COUNT)
    return DDS_RETCODE_BAD_PARAMETER;
  if (writer && lease_s > 0.0 && n_live == MAX_LIVE)
    return DDS_RETCODE_OUT_OF_RESOURCES;
  dds_entity_t topic = dds_create_topic(pp, topics[t].desc, topics[t].name, NULL, NULL);
  if (topic < 0)
    return topic;
  dds_qos_t *q = fpn_qos(topics[t].kind, writer ? lease_s : 0.0);
  if (writer && topics[t].kind == FPN_QOS_OWNED)
    dds_qset_ownership_strength(q, strength);
  /* A stream reader keeps all: a flood on a key then waits at its writer
   * (reliable flow control) instead of overwriting the key's newest valid
   * sample before the process takes it. */
  if (!writer && history == 0 && topics[t].kind == FPN_QOS_STREAM)
    history = -1;
  if (history > 0)
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, history);
  else if (history < 0)
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  if (!writer) /* bounded memory whatever the writers do */
    dds_qset_resource_limits(q, history < 0 ? topics[t].max_samples : DDS_LENGTH_UNLIMITED,
                             FPN_READER_MAX_INSTANCES, DDS_LENGTH_UNLIMITED);
  if (writer && lease_s > 0.0) /* a dead writer shows as NO_WRITERS, not disposed */
    dds_qset_writer_data_lifecycle(q, false);
  dds_entity_t parent = in_partition(pp, part, writer);
  dds_entity_t e = parent < 0 ? parent
                   : writer   ? dds_create_writer(parent, topic, q, NULL)
                              : dds_create_reader(parent, topic, q, NULL);
  dds_delete_qos(q);
  if (e < 0 && parent > 0 && parent != pp)
    dds_delete(parent);
  if (e > 0 && writer && lease_s > 0.0)
    live[n_live++] = (struct live){ e, lease_s, fp_mono_s(), -1e9 };
  return e;
}

dds_entity_t fpn_reader(dds_entity_t pp, fpn_topic_id_t t, int history)
{
  return endpoint(pp, t, history, 0.0, 0, false,
                  t == FPN_T_STATUS ? FPN_STATUS_PARTITION_PREFIX "*" : NULL);
}

dds_entity_t fpn_writer(dds_entity_t pp, fpn_topic_id_t t, double lease_s, int strength)
{
  if (t == FPN_T_STATUS)
    return DDS_RETCODE_BAD_PARAMETER; /* fpn_status_writer: in the role's partition */
  return endpoint(pp, t, 0, lease_s, strength, true, NULL);
}

const char *fpn_status_name_check(const char *part, const char *node, char *buf, size_t len)
{
  const size_t np = sizeof FPN_STATUS_PARTITION_PREFIX - 1;
  if (!part || strncmp(part, FPN_STATUS_PARTITION_PREFIX, np) != 0 || part[np] == '\0') {
    snprintf(buf, len, "written in partition '%s', not in " FPN_STATUS_PARTITION_PREFIX "ROLE",
             part ? part : "");
    return buf;
  }
  const char *role = part + np;
  size_t n = strlen(role);
  if (strncmp(node, role, n) == 0 && (node[n] == '\0' || (node[n] == '-' && node[n + 1])))
    return NULL;
  snprintf(buf, len, "node '%s' written in partition '%s': that role may report only as '%s' "
           "or '%s-...'", node, part, role, role);
  return buf;
}

dds_entity_t fpn_status_writer(dds_entity_t pp, const char *role, const char *node_name)
{
  char part[64], why[200];
  snprintf(part, sizeof part, FPN_STATUS_PARTITION_PREFIX "%s", role);
  if (fpn_status_name_check(part, node_name, why, sizeof why)) {
    fprintf(stderr, "%s: --node-name %s: a %s reports its NodeStatus as '%s' or '%s-...' "
            "(%s)\n", role, node_name, role, role, role, why);
    return DDS_RETCODE_BAD_PARAMETER;
  }
  dds_entity_t wr = endpoint(pp, FPN_T_STATUS, 0, 0.0, 0, true, part);
  if (wr < 0)
    fprintf(stderr, "%s: cannot write NodeStatus in partition %s: %s\n", role, part,
            dds_strretcode(wr));
  return wr;
}

const char *fpn_status_forged(dds_entity_t rd, const dds_sample_info_t *info,
                              const fp_NodeStatus *s, char *buf, size_t len)
{
  dds_builtintopic_endpoint_t *ep = dds_get_matched_publication_data(rd, info->publication_handle);
  if (!ep) {
    snprintf(buf, len, "node '%s': its writer is not (or no longer) known", s->node);
    return buf;
  }
  uint32_t n = 0;
  char **ps = NULL;
  const char *why;
  if (!dds_qget_partition(ep->qos, &n, &ps) || n != 1)
    why = fpn_status_name_check(n > 1 ? "(several)" : "", s->node, buf, len);
  else
    why = fpn_status_name_check(ps[0], s->node, buf, len);
  for (uint32_t k = 0; k < n; k++)
    dds_free(ps[k]);
  dds_free(ps);
  dds_builtintopic_free_endpoint(ep);
  return why;
}

/* Test-only hook (fp/node.h, fpn_tick): SIGUSR1 sets park_flag. */
static volatile sig_atomic_t park_flag;
static volatile sig_atomic_t stop_flag;

static void park(void)
{
  fprintf(stderr, "test hook: SIGUSR1: the main loop is parked (DDS threads run on) until "
          "SIGTERM\n");
  while (!stop_flag) {
    struct timespec ts = { 0, 20000000 };
    nanosleep(&ts, NULL);
  }
}

void fpn_tick(void)
{
  static double last_tick_s, warned_s = -1e9;
  if (park_flag)
    park();
  double now = fp_mono_s(), min_lease = 1e9;
  for (int i = 0; i < n_live; i++) {
    struct live *l = &live[i];
    if (l->lease_s < min_lease)
      min_lease = l->lease_s;
    if (now - l->asserted_s < l->lease_s / 10.0)
      continue;
    dds_return_t rc = dds_assert_liveliness(l->wr);
    if (rc == DDS_RETCODE_OK) {
      l->asserted_s = now;
    } else if (now - l->logged_s >= 10.0) {
      fprintf(stderr, "asserting the liveliness of writer %d failed: %s (readers will count "
              "it dead after its %.2f s lease)\n", (int)l->wr, dds_strretcode(rc), l->lease_s);
      l->logged_s = now;
    }
  }
  if (last_tick_s > 0.0 && n_live > 0 && now - last_tick_s > min_lease / 2.0 &&
      now - warned_s >= 10.0) {
    fprintf(stderr, "main loop: %.2f s between two rounds, more than half the %.2f s liveliness "
            "lease (a longer round makes readers count this process dead)\n",
            now - last_tick_s, min_lease);
    warned_s = now;
  }
  last_tick_s = now;
}

fpn_node_opts_t fpn_node_opts_default(const char *node)
{
  fpn_node_opts_t o = { NULL, -1, 60.0, 1.0, 1.0, 0, node, fp_clock_system(), 5.0 };
  return o;
}

int fpn_parse_seconds(const char *node, const char *opt, const char *arg, double *out)
{
  if (!fp_parse_double(arg, 0.05, 86400.0, out)) {
    fprintf(stderr, "%s: %s %s: expected seconds from 0.05 to 86400\n", node, opt, arg);
    return -1;
  }
  return 1;
}

static int integer(const char *node, const char *opt, const char *arg, long lo, long hi,
                   int *out)
{
  long v;
  if (!fp_parse_long(arg, lo, hi, &v)) {
    fprintf(stderr, "%s: %s %s: expected %ld to %ld\n", node, opt, arg, lo, hi);
    return -1;
  }
  *out = (int)v;
  return 1;
}

int fpn_node_option(int c, const char *arg, const char *node, fpn_node_opts_t *o)
{
  switch (c) {
  case 'c': o->config = arg; return 1;
  case 'd': return integer(node, "--domain", arg, 0, 232, &o->domain);
  case 'a': return fpn_parse_seconds(node, "--max-age", arg, &o->max_age_s);
  case 'p': return fpn_parse_seconds(node, "--status-period", arg, &o->status_period_s);
  case 'l': return fpn_parse_seconds(node, "--lease", arg, &o->lease_s);
  case 's': return integer(node, "--strength", arg, 0, 1000000, &o->strength);
  case 'N':
    if (!*arg || strlen(arg) > 32) {
      fprintf(stderr, "%s: --node-name '%s': expected 1 to 32 characters\n", node, arg);
      return -1;
    }
    char part[64], why[200];
    snprintf(part, sizeof part, FPN_STATUS_PARTITION_PREFIX "%s", node);
    if (fpn_status_name_check(part, arg, why, sizeof why)) {
      fprintf(stderr, "%s: --node-name '%s': expected '%s' or '%s-...' (NodeStatus only as "
              "oneself, docs/topics.md)\n", node, arg, node, node);
      return -1;
    }
    o->node_name = arg;
    return 1;
  case 'C': {
    fp_error_t err;
    if (fp_clock_parse(arg, &o->clock, &err) != FP_OK) {
      fprintf(stderr, "%s: --clock: %s\n", node, err.msg);
      return -1;
    }
    return 1;
  }
  case 'K': return fpn_parse_seconds(node, "--max-skew", arg, &o->max_skew_s);
  default: return 0;
  }
}

dds_return_t fpn_take_each(dds_entity_t rd, bool (*fn)(void *ctx, const void *sample), void *ctx,
                           bool *changed)
{
  void *ptrs[32] = { NULL };
  dds_sample_info_t info[32];
  bool any = false;
  int total = 0;
  dds_return_t n = 0;
  while (total < FPN_TAKE_MAX && (n = dds_take(rd, ptrs, info, 32, 32)) > 0) {
    for (int i = 0; i < n; i++)
      if (info[i].valid_data && fn(ctx, ptrs[i]))
        any = true;
    total += n;
    dds_return_t rc = dds_return_loan(rd, ptrs, n);
    if (rc < 0) {
      n = rc;
      break;
    }
  }
  if (changed)
    *changed = any;
  return n < 0 ? n : DDS_RETCODE_OK;
}

bool fpn_take_until(dds_entity_t rd, bool (*fn)(void *ctx, const void *sample), void *ctx,
                    double timeout_s, double poll_s)
{
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < timeout_s) {
    bool hit = false;
    fpn_take_each(rd, fn, ctx, &hit);
    if (hit)
      return true;
    dds_sleepfor((dds_duration_t)(poll_s * 1e9));
  }
  return false;
}

void fpn_reject_take(struct fpn_counters *c, const char *node, const char *what, dds_return_t rc)
{
  if (rc < 0)
    fpn_reject(c, node, "take_error", "taking %s failed: %s", what, dds_strretcode(rc));
}

dds_entity_t fpn_participant(int domain)
{
  return dds_create_participant(domain < 0 ? DDS_DOMAIN_DEFAULT : (dds_domainid_t)domain, NULL,
                                NULL);
}

static void on_signal(int sig)
{
  if (sig == SIGUSR1)
    park_flag = 1;
  else
    stop_flag = 1;
}

int fpn_install_signals(void)
{
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sa.sa_flags = SA_RESTART;
  if (sigemptyset(&sa.sa_mask) != 0 || sigaction(SIGINT, &sa, NULL) != 0 ||
      sigaction(SIGTERM, &sa, NULL) != 0)
    return -1;
  const char *hooks = getenv("FP_TEST_HOOKS");
  if (hooks && strcmp(hooks, "1") == 0) {
    if (sigaction(SIGUSR1, &sa, NULL) != 0)
      return -1;
    fprintf(stderr, "FP_TEST_HOOKS=1: test hooks on (SIGUSR1 parks the main loop); never in "
            "operation\n");
  }
  return 0;
}

dds_entity_t fpn_waitset(dds_entity_t pp, const dds_entity_t *readers, int n)
{
  dds_entity_t ws = dds_create_waitset(pp);
  if (ws < 0)
    return ws;
  for (int i = 0; i < n; i++) {
    dds_entity_t rc = dds_create_readcondition(readers[i], DDS_ANY_STATE);
    dds_return_t r = rc < 0 ? rc : dds_waitset_attach(ws, rc, (dds_attach_t)readers[i]);
    if (r < 0) {
      dds_delete(ws);
      return r;
    }
  }
  return ws;
}

bool fpn_stop_requested(void)
{
  return stop_flag != 0;
}

double fpn_now_utc(void)
{
  fp_clock_t sys = fp_clock_system();
  return fp_clock_now(&sys);
}

double fpn_parse_double(const char *node, const char *opt, const char *arg, double lo,
                        double hi, int *bad)
{
  double v = NAN;
  if (!fp_parse_double(arg, lo, hi, &v)) {
    fprintf(stderr, "%s: %s %s: expected a number from %g to %g\n", node, opt, arg, lo, hi);
    *bad = 1;
  }
  return v;
}

int fpn_publisher_clock(const char *node, const char *clock_arg, bool have_scale, double scale,
                        fp_clock_t *clock)
{
  *clock = fp_clock_system();
  if (clock_arg) {
    fp_error_t err;
    if (fp_clock_parse(clock_arg, clock, &err) != FP_OK) {
      fprintf(stderr, "%s: --clock: %s\n", node, err.msg);
      return 2;
    }
    if (have_scale && scale != (clock->simulated ? clock->scale : 1.0)) {
      fprintf(stderr, "%s: --time-scale %g disagrees with --clock's scale\n", node, scale);
      return 2;
    }
  } else if (scale != 1.0) {
    *clock = (fp_clock_t){ true, fpn_now_utc(), scale };
  }
  return 0;
}

/* One of the publisher's options c with its argument: 1 handled, 0 not one
 * of them, -1 a bad value (printed). */
static int publisher_option(const char *node, int c, const char *arg, fpn_publisher_opts_t *o)
{
  int bad = 0;
  switch (c) {
  case 'd': o->domain = (int)fpn_parse_double(node, "--domain", arg, 0, 232, &bad); break;
  case 'C': o->clock_arg = arg; break;
  case 'k':
    o->scale = fpn_parse_double(node, "--time-scale", arg, 0.01, 1000, &bad);
    o->have_scale = true;
    break;
  default: return 0;
  }
  return bad ? -1 : 1;
}

int fpn_publisher_getopt(const char *node, int argc, char **argv, const char *shortopts,
                         const struct option *opts, fpn_publisher_opts_t *o)
{
  int c;
  while ((c = getopt_long(argc, argv, shortopts, opts, NULL)) != -1) {
    int handled = publisher_option(node, c, optarg, o);
    if (handled == 0)
      return c;
    if (handled < 0)
      return FPN_BAD_VALUE;
  }
  return -1;
}

void fpn_wind_to_msg(const wind_profile_t *w, const char *station, uint32_t seq,
                     double t_utc_s, fp_WindSounding *msg, fp_WindLevel *buf)
{
  memset(msg, 0, sizeof *msg);
  fp_strcpy(msg->station, sizeof msg->station, station);
  msg->seq = seq;
  msg->t_utc_s = t_utc_s;
  msg->has_thermo = w->has_thermo;
  msg->sounding_t_utc_s = w->t_utc_s; /* NAN when unknown */
  msg->latitude_deg = w->lat_deg;
  msg->longitude_deg = w->lon_deg;
  for (size_t k = 0; k < w->n; k++)
    buf[k] = (fp_WindLevel){ w->level[k].alt_msl_m, w->level[k].speed_mps,
                             w->level[k].dir_from_deg, w->level[k].temp_k,
                             w->level[k].pressure_pa };
  msg->levels._buffer = buf;
  msg->levels._length = msg->levels._maximum = (uint32_t)w->n;
  msg->levels._release = false;
}

void fpn_accept(fpn_counters_t *c)
{
  c->accepted++;
}

bool fpn_write(dds_entity_t wr, const void *sample, fpn_counters_t *c, const char *node,
               const char *what)
{
  dds_return_t rc = dds_write(wr, sample);
  if (rc == DDS_RETCODE_OK) {
    c->written++;
    return true;
  }
  c->write_failed++;
  /* at most one line per 10 s, like rejects */
  double now = fp_mono_s();
  if (c->write_log_s > 0.0 && now - c->write_log_s < 10.0) {
    c->write_suppressed++;
    return false;
  }
  fprintf(stderr, "%s: writing %s failed: %s [%llu earlier failures not shown]\n", node, what,
          dds_strretcode(rc), (unsigned long long)c->write_suppressed);
  c->write_suppressed = 0;
  c->write_log_s = now;
  return false;
}

void fpn_reject(fpn_counters_t *c, const char *node, const char *reason, const char *fmt, ...)
{
  int k;
  for (k = 0; k < c->n_reasons; k++)
    if (strcmp(c->r[k].reason, reason) == 0)
      break;
  if (k == c->n_reasons) {
    if (c->n_reasons == FPN_MAX_REASONS)
      k = FPN_MAX_REASONS - 1; /* the last slot collects the overflow */
    else {
      c->n_reasons++;
      fp_strcpy(c->r[k].reason, sizeof c->r[k].reason, reason);
      c->r[k].last_log_s = -1e9;
    }
  }
  c->r[k].count++;
  double now = fp_mono_s();
  if (now - c->r[k].last_log_s < 10.0) {
    c->r[k].suppressed++;
    return;
  }
  char msg[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (c->r[k].suppressed)
    fprintf(stderr, "%s: rejected (%s): %s [%llu more of this reason not shown]\n", node,
            reason, msg, (unsigned long long)c->r[k].suppressed);
  else
    fprintf(stderr, "%s: rejected (%s): %s\n", node, reason, msg);
  c->r[k].suppressed = 0;
  c->r[k].last_log_s = now;
}

void fpn_status_fill(fp_NodeStatus *st, const char *node, const char *health,
                     const char *clock, const fpn_counters_t *c, double last_compute_ms,
                     const char *detail, fp_RejectCount *buf)
{
  memset(st, 0, sizeof *st);
  fp_strcpy(st->node, sizeof st->node, node);
  st->t_utc_s = fpn_now_utc();
  fp_strcpy(st->health, sizeof st->health, health);
  fp_strcpy(st->clock, sizeof st->clock, clock);
  st->accepted = c->accepted;
  st->written = c->written;
  st->write_failed = c->write_failed;
  for (int k = 0; k < c->n_reasons; k++) {
    fp_strcpy(buf[k].reason, sizeof buf[k].reason, c->r[k].reason);
    buf[k].count = c->r[k].count;
  }
  st->rejected._buffer = buf;
  st->rejected._length = st->rejected._maximum = (uint32_t)c->n_reasons;
  st->rejected._release = false;
  st->last_compute_ms = last_compute_ms;
  fp_strcpy(st->detail, sizeof st->detail, detail);
}

bool fpn_status_publish(dds_entity_t wr, const char *node, const char *health,
                        const fp_clock_t *clock, const fpn_counters_t *c,
                        double last_compute_ms, const char *detail)
{
  fp_RejectCount buf[FPN_MAX_REASONS];
  char clk[40];
  fp_clock_describe(clock, clk, sizeof clk);
  fp_NodeStatus msg;
  fpn_status_fill(&msg, node, health, clk, c, last_compute_ms, detail, buf);
  dds_return_t rc = dds_write(wr, &msg);
  if (rc < 0)
    fprintf(stderr, "%s: writing NodeStatus failed: %s\n", node, dds_strretcode(rc));
  return rc == DDS_RETCODE_OK;
}
