/*
 * safety_monitor: per-helicopter safety advisories over DDS.  Holds the
 * latest FlightPipeline of every body of the mission and answers every
 * HelicopterState sample, and every helicopter again whenever a pipeline
 * changes or the predictor's liveliness is lost, with the decision of
 * safety_check_hist() (Zou 2024 Fig. 3; a sample older than a passage
 * judged against the pipeline current then) made calm by safety_calm() (an
 * AT RISK released only beyond the mission's margin).  Inputs are validated; rejects are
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
#include "fp/monitor_io.h"
#include "fp/node.h"
#include "node_io.h"
#include "safety/safety.h"

#define NODE "safety_monitor"

static const char *usage_text =
    "usage: safety_monitor [--config FILE] [--domain N] [--max-age SECONDS]\n"
    "                      [--status-period SECONDS] [--lease SECONDS]\n"
    "                      [--strength N] [--node-name NAME] [--clock SPEC]\n"
    "                      [--max-skew SECONDS]\n"
    "  (the output: SafetyAdvisory; a helicopter not heard for --max-age is\n"
    "  forgotten)\n" FPN_NODE_USAGE;

typedef struct heli {
  safety_heli_t last;
  uint64_t seq;
  safety_hold_t hold;        /* calm verdicts: the bodies it is held AT RISK for */
} heli_t;

typedef struct state {
  mio_store_t pipes;
  mio_heli_table_t table;
  heli_t heli[MIO_MAX_HELIS];
  fpn_node_opts_t o;
  fpn_counters_t counters;
  pv_definition_t def;       /* the mission's decision definition */
  safety_release_t release;  /* the mission's release margin (calm verdicts) */
} state_t;

static state_t st;

static void advise(dds_entity_t wr, size_t i)
{
  heli_t *h = &st.heli[i];
  const pv_pipeline_t *ps[SAFETY_MAX_BODIES], *prev[SAFETY_MAX_BODIES];
  /* without a live predictor, the pipelines held count as missing */
  for (size_t k = 0; k < st.pipes.n_bodies; k++) {
    ps[k] = mio_store_get(&st.pipes, k);
    prev[k] = mio_store_get_prev(&st.pipes, k);
  }
  safety_clock_t clk = { fp_clock_now(&st.o.clock), st.o.max_age_s, st.o.max_skew_s };
  safety_advisory_t a;
  safety_check_hist(&h->last, st.pipes.names, st.pipes.n_bodies, ps, prev, &clk, &st.def, &a);
  safety_calm(&h->hold, &st.release, ps, &a);
  fp_SafetyAdvisory msg;
  fp_BodyAdvice buf[8];
  sio_advisory_to_msg(&a, st.table.slot[i].id, ++h->seq, h->last.t_utc_s, &msg, buf);
  fpn_write(wr, &msg, &st.counters, NODE, "SafetyAdvisory");
}

static void advise_all(dds_entity_t wr)
{
  for (size_t i = 0; i < MIO_MAX_HELIS; i++)
    if (mio_heli_used(&st.table, i))
      advise(wr, i);
}

/* A valid, newer sample: its slot; -1 when rejected. */
static int on_heli(const fp_HelicopterState *m)
{
  safety_heli_t s;
  fp_error_t err;
  const char *reason;
  double now = fp_clock_now(&st.o.clock);
  if (mio_heli_from_msg(m, now, st.o.max_skew_s, &s, &reason, &err) != FP_OK) {
    fpn_reject(&st.counters, NODE, reason, "%s", err.msg);
    return -1;
  }
  /* not a fresh one: must be newer than the helicopter's last */
  int j = mio_heli_find(&st.table, m->helicopter_id);
  if (j >= 0 && s.t_utc_s <= st.heli[j].last.t_utc_s) {
    fpn_reject(&st.counters, NODE, "helicopter_stale",
               "HelicopterState %.32s seq %u at %.3f s is not newer than %.3f s",
               m->helicopter_id, m->seq, s.t_utc_s, st.heli[j].last.t_utc_s);
    return -1;
  }
  bool fresh;
  int i = mio_heli_slot(&st.table, m->helicopter_id, now, st.o.max_age_s, &fresh);
  if (i < 0) {
    fpn_reject(&st.counters, NODE, "helicopter_too_many",
               "HelicopterState %.32s: %d helicopters heard within %g s", m->helicopter_id,
               MIO_MAX_HELIS, st.o.max_age_s);
    return -1;
  }
  if (fresh) {
    /* a new helicopter (or a forgotten one back): nothing held */
    memset(&st.heli[i], 0, sizeof st.heli[i]);
    safety_hold_reset(&st.heli[i].hold);
  }
  fpn_accept(&st.counters);
  st.heli[i].last = s;
  return i;
}

/* Answer every valid helicopter sample at once. */
static bool take_heli(void *wr, const void *sample)
{
  int i = on_heli(sample);
  if (i >= 0)
    advise(*(dds_entity_t *)wr, (size_t)i);
  return false;
}

static void publish_status(dds_entity_t wr)
{
  char detail[160];
  snprintf(detail, sizeof detail, "%zu helicopters, %llu advisories written, %llu failed, "
           "predictor %s", st.table.n, (unsigned long long)st.counters.written,
           (unsigned long long)st.counters.write_failed,
           st.pipes.predictor_alive ? "alive" : "not alive");
  fpn_status_publish(wr, st.o.node_name, st.pipes.predictor_alive ? "ok" : "degraded",
                     &st.o.clock, &st.counters, 0.0, detail);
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
  mio_store_init(&st.pipes, &m, &st.o.clock, st.o.max_skew_s);
  st.def = mio_definition(&m);
  st.release = (safety_release_t){ m.decision.release_margin_fraction,
                                   m.decision.release_margin_min_m };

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
  dds_entity_t wr_adv = fpn_writer(pp, FPN_T_ADVISORY, st.o.lease_s, st.o.strength);
  dds_entity_t wr_stat = fpn_status_writer(pp, NODE, st.o.node_name);
  dds_entity_t rds[2] = { rd_pipe, rd_heli };
  dds_entity_t ws = rd_pipe < 0 || rd_heli < 0 ? -1 : fpn_waitset(pp, rds, 2);
  if (rd_pipe < 0 || rd_heli < 0 || wr_adv < 0 || wr_stat < 0 || ws < 0) {
    fprintf(stderr, NODE ": creating readers, writers or the waitset failed\n");
    dds_delete(pp);
    return 1;
  }
  char clock[40];
  fp_clock_describe(&st.o.clock, clock, sizeof clock);
  char defn[64];
  printf(NODE ": %s, domain %d, ownership strength %d, %zu bodies, max age %.0f s, clock %s, "
         "pipeline %s\n", st.o.node_name, st.o.domain, st.o.strength, st.pipes.n_bodies,
         st.o.max_age_s, clock, pv_definition_name(&st.def, defn, sizeof defn));
  fflush(stdout);
  double next_status = 0.0;
  while (!fpn_stop_requested()) {
    fpn_tick(); /* the outputs' liveliness: this loop is going round */
    dds_attach_t trig[2];
    dds_return_t wrc = dds_waitset_wait(ws, trig, 2, DDS_MSECS(50));
    if (wrc < 0) {
      fprintf(stderr, NODE ": waiting on the waitset failed: %s\n", dds_strretcode(wrc));
      dds_sleepfor(DDS_MSECS(50));
    }
    bool changed = mio_store_update(&st.pipes, rd_pipe, &st.counters, NODE);
    if (changed)
      advise_all(wr_adv);
    fpn_reject_take(&st.counters, NODE, FPN_TOPIC_HELICOPTER,
                    fpn_take_each(rd_heli, take_heli, &wr_adv, NULL));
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
