/*
 * safety_monitor: per-helicopter safety advisories over DDS.  Holds the
 * latest FlightPipeline of every body of the mission and answers every
 * HelicopterState sample, and every helicopter again whenever a pipeline
 * changes or the predictor's liveliness is lost, with the decision of
 * safety_check() (Zou 2024 Fig. 3).  Inputs are validated; rejects are
 * counted by reason on NodeStatus.
 *   safety_monitor [--config FILE] [--domain N] [--max-age S] [--status-period S]
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/mission.h"
#include "fp/node.h"
#include "node_io.h"
#include "safety/safety.h"

#define NODE "safety_monitor"
#define MAX_HELIS 256
#define MAX_TAKE 64

static const char *node_name = NODE; /* NodeStatus key */

static const char *usage_text =
    "usage: safety_monitor [--config FILE] [--domain N] [--max-age SECONDS]\n"
    "                      [--status-period SECONDS] [--lease SECONDS]\n"
    "                      [--strength N] [--node-name NAME]\n"
    "  --lease S        liveliness lease of the advisories (default 1 s)\n"
    "  --strength N     their ownership strength (hot standby: the primary is\n"
    "                   stronger; default 0)\n"
    "  --node-name NAME NodeStatus key (default safety_monitor)\n";

typedef struct heli {
  char id[33];
  safety_heli_t last;
  uint64_t seq;
} heli_t;

typedef struct state {
  size_t n_bodies;
  const char *names[SAFETY_MAX_BODIES];
  char name_buf[SAFETY_MAX_BODIES][MISSION_NAME_LEN];
  bool have[SAFETY_MAX_BODIES];
  safety_pipeline_t pipe[SAFETY_MAX_BODIES];
  size_t n_helis;
  heli_t heli[MAX_HELIS];
  double max_age_s;
  fpn_counters_t counters;
  uint64_t advisories;
  bool predictor_alive;
} state_t;

static state_t st;

static double parse_seconds(const char *opt, const char *arg, int *bad)
{
  char *end;
  double v = strtod(arg, &end);
  if (*arg == '\0' || *end || !(v >= 0.05 && v <= 86400.0)) {
    fprintf(stderr, NODE ": %s %s: expected seconds from 0.05 to 86400\n", opt, arg);
    *bad = 1;
  }
  return v;
}

static void advise(dds_entity_t wr, heli_t *h)
{
  const safety_pipeline_t *ps[SAFETY_MAX_BODIES];
  /* without a live predictor, the pipelines held count as missing */
  for (size_t k = 0; k < st.n_bodies; k++)
    ps[k] = st.have[k] && st.predictor_alive ? &st.pipe[k] : NULL;
  safety_advisory_t a;
  safety_check(&h->last, st.names, st.n_bodies, ps, st.max_age_s, &a);
  fp_SafetyAdvisory msg;
  fp_BodyAdvice buf[8];
  sio_advisory_to_msg(&a, h->id, ++h->seq, h->last.t_utc_s, &msg, buf);
  dds_write(wr, &msg);
  st.advisories++;
}

static void advise_all(dds_entity_t wr)
{
  for (size_t i = 0; i < st.n_helis; i++)
    advise(wr, &st.heli[i]);
}

static bool on_pipeline(const fp_FlightPipeline *p)
{
  size_t k;
  for (k = 0; k < st.n_bodies; k++)
    if (strcmp(st.names[k], p->body) == 0)
      break;
  if (k == st.n_bodies) {
    fpn_reject(&st.counters, NODE, "pipeline_unknown_body",
               "FlightPipeline body %s is not a body of the mission", p->body);
    return false;
  }
  /* the predictor's periodic republication of what we hold: no change */
  if (st.have[k] && p->seq == st.pipe[k].seq && p->status == fp_PIPELINE_OK &&
      st.pipe[k].status == SAFETY_PIPE_OK && p->valid_from_utc_s == st.pipe[k].valid_from_utc_s)
    return false;
  fp_error_t err;
  if (sio_pipeline_from_msg(p, &st.pipe[k], &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, "pipeline_invalid", "%s", err.msg);
    return false;
  }
  fpn_accept(&st.counters);
  st.have[k] = true;
  return true;
}

static heli_t *on_heli(const fp_HelicopterState *m)
{
  safety_heli_t s;
  fp_error_t err;
  if (sio_heli_from_msg(m, &s, &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, "helicopter_invalid", "%s", err.msg);
    return NULL;
  }
  size_t i;
  for (i = 0; i < st.n_helis; i++)
    if (strcmp(st.heli[i].id, m->helicopter_id) == 0)
      break;
  if (i == st.n_helis) {
    if (st.n_helis == MAX_HELIS) {
      fpn_reject(&st.counters, NODE, "helicopter_too_many",
                 "HelicopterState %s: more than %d helicopters", m->helicopter_id, MAX_HELIS);
      return NULL;
    }
    memset(&st.heli[i], 0, sizeof st.heli[i]);
    fpn_strcpy(st.heli[i].id, sizeof st.heli[i].id, m->helicopter_id);
    st.heli[i].last.t_utc_s = -INFINITY;
    st.n_helis++;
  } else if (s.t_utc_s <= st.heli[i].last.t_utc_s) {
    fpn_reject(&st.counters, NODE, "helicopter_stale",
               "HelicopterState %s seq %u at %.3f s is not newer than %.3f s",
               m->helicopter_id, m->seq, s.t_utc_s, st.heli[i].last.t_utc_s);
    return NULL;
  }
  fpn_accept(&st.counters);
  st.heli[i].last = s;
  return &st.heli[i];
}

static void publish_status(dds_entity_t wr)
{
  static fp_RejectCount buf[FPN_MAX_REASONS];
  char detail[128];
  snprintf(detail, sizeof detail, "%zu helicopters, %llu advisories, predictor %s", st.n_helis,
           (unsigned long long)st.advisories, st.predictor_alive ? "alive" : "not alive");
  fp_NodeStatus msg;
  fpn_status_fill(&msg, node_name, st.predictor_alive ? "ok" : "degraded", "message times",
                  &st.counters, 0.0, detail, buf);
  dds_write(wr, &msg);
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    { "config", required_argument, NULL, 'c' },  { "domain", required_argument, NULL, 'd' },
    { "max-age", required_argument, NULL, 'a' }, { "status-period", required_argument, NULL, 'p' },
    { "lease", required_argument, NULL, 'l' },
    { "strength", required_argument, NULL, 's' },
    { "node-name", required_argument, NULL, 'N' },
    { "help", no_argument, NULL, 'h' },          { NULL, 0, NULL, 0 },
  };
  const char *config = NULL;
  long domain = -1;
  double max_age = 60.0, period = 1.0, lease = 1.0;
  long strength = 0;
  int c, bad = 0;
  while ((c = getopt_long(argc, argv, "c:d:a:p:l:s:N:h", opts, NULL)) != -1) {
    char *end;
    switch (c) {
    case 'c': config = optarg; break;
    case 'd':
      domain = strtol(optarg, &end, 10);
      if (*optarg == '\0' || *end || domain < 0 || domain > 232) {
        fprintf(stderr, NODE ": --domain %s: expected 0 to 232\n", optarg);
        return 2;
      }
      break;
    case 'a': max_age = parse_seconds("--max-age", optarg, &bad); break;
    case 'p': period = parse_seconds("--status-period", optarg, &bad); break;
    case 'l': lease = parse_seconds("--lease", optarg, &bad); break;
    case 's':
      strength = strtol(optarg, &end, 10);
      if (*optarg == '\0' || *end || strength < 0 || strength > 1000000) {
        fprintf(stderr, NODE ": --strength %s: expected 0 to 1000000\n", optarg);
        return 2;
      }
      break;
    case 'N':
      if (!*optarg || strlen(optarg) > 32) {
        fprintf(stderr, NODE ": --node-name '%s': expected 1 to 32 characters\n", optarg);
        return 2;
      }
      node_name = optarg;
      break;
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
  static mission_t m;
  fp_error_t err;
  if ((config ? mission_load_file(config, &m, &err) : mission_load_builtin(&m, &err)) != FP_OK) {
    fprintf(stderr, NODE ": %s\n", err.msg);
    return 1;
  }
  st.max_age_s = max_age;
  fpn_strcpy(st.name_buf[0], MISSION_NAME_LEN, m.capsule.name);
  st.n_bodies = 1;
  for (int i = 0; i < m.n_parts && st.n_bodies < SAFETY_MAX_BODIES; i++)
    fpn_strcpy(st.name_buf[st.n_bodies++], MISSION_NAME_LEN, m.part[i].name);
  for (size_t k = 0; k < st.n_bodies; k++)
    st.names[k] = st.name_buf[k];

  fpn_install_signals();
  dds_entity_t pp = fpn_participant((int)domain);
  if (pp < 0) {
    fprintf(stderr, NODE ": cannot create a DDS participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, 0);
  dds_entity_t rd_heli = fpn_reader(pp, FPN_T_HELICOPTER, 0);
  dds_entity_t wr_adv = fpn_writer(pp, FPN_T_ADVISORY, lease, (int)strength);
  dds_entity_t wr_stat = fpn_writer(pp, FPN_T_STATUS, 0, 0);
  if (rd_pipe < 0 || rd_heli < 0 || wr_adv < 0 || wr_stat < 0) {
    fprintf(stderr, NODE ": creating readers or writers failed\n");
    dds_delete(pp);
    return 1;
  }
  dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(rd_pipe, DDS_ANY_STATE), 0);
  dds_waitset_attach(ws, dds_create_readcondition(rd_heli, DDS_ANY_STATE), 1);
  printf(NODE ": %s, domain %ld, ownership strength %ld, %zu bodies, max pipeline age %.0f s\n",
         node_name, domain, strength, st.n_bodies, max_age);
  fflush(stdout);
  double next_status = 0.0;
  while (!fpn_stop_requested()) {
    dds_attach_t trig[2];
    dds_waitset_wait(ws, trig, 2, DDS_MSECS(50));
    void *ptrs[MAX_TAKE] = { NULL };
    dds_sample_info_t info[MAX_TAKE];
    int n;
    bool changed = false;
    while ((n = dds_take(rd_pipe, ptrs, info, MAX_TAKE, MAX_TAKE)) > 0) {
      for (int i = 0; i < n; i++)
        if (info[i].valid_data && on_pipeline(ptrs[i]))
          changed = true;
      dds_return_loan(rd_pipe, ptrs, n);
    }
    /* Without a live predictor (every one of a hot-standby set gone) the
     * pipelines held are not trusted; when one is back, they are again
     * (their age still counts), and it republishes on its next input. */
    dds_liveliness_changed_status_t lc;
    if (dds_get_liveliness_changed_status(rd_pipe, &lc) == 0) {
      bool alive = lc.alive_count > 0;
      if (alive != st.predictor_alive) {
        changed = true;
        fprintf(stderr, alive ? NODE ": a predictor is alive\n"
                              : NODE ": the predictor's liveliness was lost: no data until "
                                     "one returns\n");
      }
      st.predictor_alive = alive;
    }
    if (changed)
      advise_all(wr_adv);
    while ((n = dds_take(rd_heli, ptrs, info, MAX_TAKE, MAX_TAKE)) > 0) {
      for (int i = 0; i < n; i++) {
        if (!info[i].valid_data)
          continue;
        heli_t *h = on_heli(ptrs[i]);
        if (h)
          advise(wr_adv, h);
      }
      dds_return_loan(rd_heli, ptrs, n);
    }
    double now = fpn_now_utc();
    if (now >= next_status) {
      publish_status(wr_stat);
      next_status = now + period;
    }
  }
  printf(NODE ": stopping\n");
  dds_delete(pp);
  return 0;
}
