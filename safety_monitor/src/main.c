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
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/mission.h"
#include "fp/monitor_io.h"
#include "fp/node.h"
#include "fp/node_loop.h"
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
  fpn_node_t node;           /* the node skeleton (fp/node_loop.h) */
  dds_entity_t rd_pipe, rd_heli, wr_adv;
  pv_definition_t def;       /* the mission's decision definition */
  safety_release_t release;  /* the mission's release margin (calm verdicts) */
  /* verdict changes by the plain and the calm rule per helicopter id, over
   * the whole run (kept when a helicopter is forgotten): printed on exit */
  char tally_id[MIO_MAX_HELIS][33]; /* mio_id_index */
  safety_tally_t tally[MIO_MAX_HELIS];
  size_t n_tally;
  unsigned long long untallied; /* advisories of helicopters beyond the table */
} state_t;

static state_t st;

/* Count a written advisory of helicopter id under both rules. */
static void tally(const char *id, safety_verdict_t plain, safety_verdict_t calm)
{
  int k = mio_id_index(st.tally_id, &st.n_tally, id);
  if (k < 0)
    st.untallied++;
  else
    safety_tally_add(&st.tally[k], plain, calm);
}

/* On exit: the verdict changes per helicopter by the plain rule (the
 * decision alone) and by the calm rule published, over the same advisories
 * (tools/demo's summary prints these lines). */
static void print_tally(void)
{
  printf(NODE ": verdict changes, plain rule -> calm rule (release beyond %.0f %% of the "
         "radius, at least %.0f m), over the same advisories:\n", 100.0 * st.release.fraction,
         st.release.min_m);
  for (size_t k = 0; k < st.n_tally; k++)
    printf(NODE ":   %-10s %u -> %u  (%llu advisories)\n", st.tally_id[k],
           st.tally[k].plain_changes, st.tally[k].calm_changes, st.tally[k].advisories);
  if (st.untallied)
    printf(NODE ":   (%llu advisories of helicopters beyond the first %d not counted)\n",
           st.untallied, MIO_MAX_HELIS);
  fflush(stdout);
}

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
  safety_verdict_t plain = a.overall;
  /* the same sample on each body's pipeline before, of the same deployment
   * (the calm rule releases on two pipelines in a row) */
  const pv_pipeline_t *pb[SAFETY_MAX_BODIES];
  for (size_t k = 0; k < st.pipes.n_bodies; k++)
    pb[k] = ps[k] && prev[k] && prev[k]->t_origin_utc_s == ps[k]->t_origin_utc_s ? prev[k]
                                                                               : NULL;
  safety_advisory_t before;
  safety_check(&h->last, st.pipes.names, st.pipes.n_bodies, pb, &clk, &st.def, &before);
  safety_calm(&h->hold, &st.release, ps, &before, &a);
  fp_SafetyAdvisory msg;
  fp_BodyAdvice buf[8];
  sio_advisory_to_msg(&a, st.table.slot[i].id, ++h->seq, h->last.t_utc_s, &msg, buf);
  if (fpn_write(wr, &msg, &st.counters, NODE, "SafetyAdvisory"))
    tally(st.table.slot[i].id, plain, a.overall);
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
  double now = fp_clock_now(&st.o.clock);
  if (!mio_heli_take(&st.counters, NODE, m, now, st.o.max_skew_s, &s))
    return -1;
  /* not a fresh one: must be newer than the helicopter's last */
  int j = mio_heli_find(&st.table, m->helicopter_id);
  if (j >= 0 && !mio_heli_newer(&st.counters, NODE, m, s.t_utc_s, st.heli[j].last.t_utc_s))
    return -1;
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
    calm_hold_reset(&st.heli[i].hold);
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

static void publish_status(void *ctx)
{
  (void)ctx;
  char detail[160];
  snprintf(detail, sizeof detail, "%zu helicopters, %llu advisories written, %llu failed, "
           "predictor %s", st.table.n, (unsigned long long)st.counters.written,
           (unsigned long long)st.counters.write_failed,
           st.pipes.predictor_alive ? "alive" : "not alive");
  fpn_node_status(&st.node, st.pipes.predictor_alive ? "ok" : "degraded", 0.0, detail);
}

/* One round of the loop: pipelines, then the helicopters' samples. */
static void step(void *ctx)
{
  (void)ctx;
  if (mio_store_update(&st.pipes, st.rd_pipe, &st.counters, NODE))
    advise_all(st.wr_adv);
  fpn_node_take(&st.node, st.rd_heli, FPN_TOPIC_HELICOPTER, take_heli, &st.wr_adv);
  mio_heli_expire(&st.table, fp_clock_now(&st.o.clock), st.o.max_age_s);
}

int main(int argc, char **argv)
{
  fpn_node_init(&st.node, NODE, &st.o, &st.counters);
  int rc = fpn_node_parse(&st.node, argc, argv, FPN_OPT_ALL, NULL, NULL, usage_text, NULL, NULL);
  if (rc >= 0)
    return rc;
  static mission_t m;
  if (fpn_node_mission(&st.node, &m) != 0)
    return 1;
  mio_store_init(&st.pipes, &m, &st.o.clock, st.o.max_skew_s);
  st.def = mio_definition(&m);
  st.release = calm_release_of(&m);

  if (fpn_node_open(&st.node) != 0)
    return 1;
  dds_entity_t pp = st.node.pp;
  st.rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, -1); /* keep all, bounded */
  st.rd_heli = fpn_reader(pp, FPN_T_HELICOPTER, 0);
  st.wr_adv = fpn_writer(pp, FPN_T_ADVISORY, st.o.lease_s, st.o.strength);
  dds_entity_t rds[2] = { st.rd_pipe, st.rd_heli };
  if (fpn_node_ready(&st.node, rds, 2, st.wr_adv >= 0) != 0)
    return 1;
  mio_print_start(NODE, &st.o, st.pipes.n_bodies, &st.def, "");
  fpn_node_run(&st.node, 0.05, step, publish_status, NULL);
  print_tally();
  fpn_node_close(&st.node);
  return 0;
}
