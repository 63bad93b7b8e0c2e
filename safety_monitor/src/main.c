/*
 * safety_monitor: per-helicopter safety advisories over DDS.  Holds the
 * latest FlightPipeline of every body of the mission and answers every
 * HelicopterState sample, and every helicopter again whenever a pipeline
 * changes or the predictor's liveliness is lost, with the decision of
 * safety_check() (Zou 2024 Fig. 3).  Inputs are validated; rejects are
 * counted by reason on NodeStatus.
 *   safety_monitor [--config FILE] [--domain N] [--max-age S] [--status-period S]
 *                  [--lease S] [--strength N] [--node-name NAME]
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


static const char *usage_text =
    "usage: safety_monitor [--config FILE] [--domain N] [--max-age SECONDS]\n"
    "                      [--status-period SECONDS] [--lease SECONDS]\n"
    "                      [--strength N] [--node-name NAME]\n"
    "  (the output: SafetyAdvisory)\n" FPN_NODE_USAGE;

typedef struct heli {
  char id[33];
  safety_heli_t last;
  uint64_t seq;
} heli_t;

typedef struct state {
  sio_store_t pipes;
  size_t n_helis;
  heli_t heli[MAX_HELIS];
  fpn_node_opts_t o;
  fpn_counters_t counters;
  uint64_t advisories;
} state_t;

static state_t st;

static void advise(dds_entity_t wr, heli_t *h)
{
  const safety_pipeline_t *ps[SAFETY_MAX_BODIES];
  /* without a live predictor, the pipelines held count as missing */
  for (size_t k = 0; k < st.pipes.n_bodies; k++)
    ps[k] = sio_store_get(&st.pipes, k);
  safety_advisory_t a;
  safety_check(&h->last, st.pipes.names, st.pipes.n_bodies, ps, st.o.max_age_s, &a);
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

/* Answer every valid helicopter sample at once. */
static bool take_heli(void *wr, const void *sample)
{
  heli_t *h = on_heli(sample);
  if (h)
    advise(*(dds_entity_t *)wr, h);
  return false;
}

static void publish_status(dds_entity_t wr)
{
  static fp_RejectCount buf[FPN_MAX_REASONS];
  char detail[128];
  snprintf(detail, sizeof detail, "%zu helicopters, %llu advisories, predictor %s", st.n_helis,
           (unsigned long long)st.advisories, st.pipes.predictor_alive ? "alive" : "not alive");
  fp_NodeStatus msg;
  fpn_status_fill(&msg, st.o.node_name, st.pipes.predictor_alive ? "ok" : "degraded",
                  "message times",
                  &st.counters, 0.0, detail, buf);
  dds_write(wr, &msg);
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    FPN_NODE_LONGOPTS, { "help", no_argument, NULL, 'h' }, { NULL, 0, NULL, 0 },
  };
  st.o = fpn_node_opts_default(NODE);
  int c;
  while ((c = getopt_long(argc, argv, FPN_NODE_SHORTOPTS "h", opts, NULL)) != -1) {
    int r = fpn_node_option(c, optarg, NODE, &st.o);
    if (r < 0)
      return 2;
    if (r > 0)
      continue;
    if (c == 'h') {
      printf("%s", usage_text);
      return 0;
    }
    fprintf(stderr, "%s", usage_text);
    return 2;
  }
  if (optind < argc) {
    fprintf(stderr, NODE ": unexpected argument '%s'\n%s", argv[optind], usage_text);
    return 2;
  }
  static mission_t m;
  fp_error_t err;
  if (mission_load(st.o.config, &m, &err) != FP_OK) {
    fprintf(stderr, NODE ": %s\n", err.msg);
    return 1;
  }
  sio_store_init(&st.pipes, &m);

  fpn_install_signals();
  dds_entity_t pp = fpn_participant(st.o.domain);
  if (pp < 0) {
    fprintf(stderr, NODE ": cannot create a DDS participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, 0);
  dds_entity_t rd_heli = fpn_reader(pp, FPN_T_HELICOPTER, 0);
  dds_entity_t wr_adv = fpn_writer(pp, FPN_T_ADVISORY, st.o.lease_s, st.o.strength);
  dds_entity_t wr_stat = fpn_status_writer(pp, NODE, st.o.node_name);
  if (rd_pipe < 0 || rd_heli < 0 || wr_adv < 0 || wr_stat < 0) {
    fprintf(stderr, NODE ": creating readers or writers failed\n");
    dds_delete(pp);
    return 1;
  }
  dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(rd_pipe, DDS_ANY_STATE), 0);
  dds_waitset_attach(ws, dds_create_readcondition(rd_heli, DDS_ANY_STATE), 1);
  printf(NODE ": %s, domain %d, ownership strength %d, %zu bodies, max pipeline age %.0f s\n",
         st.o.node_name, st.o.domain, st.o.strength, st.pipes.n_bodies, st.o.max_age_s);
  fflush(stdout);
  double next_status = 0.0;
  while (!fpn_stop_requested()) {
    fpn_tick(); /* the outputs' liveliness: this loop is going round */
    dds_attach_t trig[2];
    dds_waitset_wait(ws, trig, 2, DDS_MSECS(50));
    bool changed = sio_store_update(&st.pipes, rd_pipe, &st.counters, NODE);
    if (changed)
      advise_all(wr_adv);
    fpn_take_each(rd_heli, take_heli, &wr_adv);
    double now = fpn_now_utc();
    if (now >= next_status) {
      publish_status(wr_stat);
      next_status = now + st.o.status_period_s;
    }
  }
  printf(NODE ": stopping\n");
  dds_delete(pp);
  return 0;
}
