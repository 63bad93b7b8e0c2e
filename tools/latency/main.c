/*
 * fp_latency: the tracking-to-pipeline latency of a running predictor.
 * Publishes a DeploymentEvent, then --count capsule BodyTrack samples, one
 * at a time, and times each from the write until the capsule's
 * FlightPipeline computed from that very track (track_seq) arrives.
 * Prints the median, 90th percentile and maximum.  Run it against a
 * predictor on a private domain: tools/bench-latency does that.
 * Every message is stamped on the predictor's own clock (--clock SPEC, the
 * spec the predictor runs with; default system), which rejects a stamp
 * more than --max-skew ahead of it (docs/topics.md, "Time"): the deployment
 * is put far enough in the past that the last track's stamp (100 + 5 (N-1)
 * s after it, the same descent as ever) is not in the future.  Exits 1
 * unless every track's pipeline arrived: a run that measures nothing fails.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/clock.h"
#include "fp/geodesy.h"
#include "fp/node.h"

static int cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* A capsule pipeline with the given sequence numbers, computed (status OK:
 * a failed computation is not a measurement). */
typedef struct pipeline_wait {
  uint32_t dep_seq, track_seq;
} pipeline_wait_t;

static bool pipeline_answers(void *ctx, const void *sample)
{
  const pipeline_wait_t *w = ctx;
  const fp_FlightPipeline *p = sample;
  return strcmp(p->body, "capsule") == 0 && p->deployment_seq == w->dep_seq &&
         p->track_seq == w->track_seq && p->status == fp_PIPELINE_OK;
}

static bool wait_pipeline(dds_entity_t rd, uint32_t dep_seq, uint32_t track_seq, double timeout)
{
  pipeline_wait_t w = { dep_seq, track_seq };
  return fpn_take_until(rd, pipeline_answers, &w, timeout, 200e-6);
}

int main(int argc, char **argv)
{
  long domain = -1, count = 30;
  static const struct option longopts[] = {
    { "domain", required_argument, NULL, 'd' },
    { "count", required_argument, NULL, 'n' },
    { "clock", required_argument, NULL, 'C' },
    { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  const char *usage = "usage: fp_latency [-d|--domain DOMAIN] [-n|--count COUNT] "
                      "[--clock SPEC]\n"
                      "  --clock SPEC  the predictor's clock (system, the default, or\n"
                      "                sim:ORIGIN_UTC_S:SCALE): every stamp is on it\n";
  fp_clock_t clock = fp_clock_system();
  int c;
  while ((c = getopt_long(argc, argv, "d:n:h", longopts, NULL)) != -1) {
    if (c == 'd')
      domain = strtol(optarg, NULL, 10);
    else if (c == 'n')
      count = strtol(optarg, NULL, 10);
    else if (c == 'C') {
      fp_error_t err;
      if (fp_clock_parse(optarg, &clock, &err) != FP_OK) {
        fprintf(stderr, "fp_latency: --clock: %s\n", err.msg);
        return 2;
      }
    } else if (c == 'h') {
      fputs(usage, stdout);
      return 0;
    } else {
      fputs(usage, stderr);
      return 2;
    }
  }
  if (count < 1 || count > 10000) {
    fprintf(stderr, "fp_latency: -n %ld: expected 1 to 10000\n", count);
    return 2;
  }
  dds_entity_t pp = fpn_participant((int)domain);
  if (pp < 0) {
    fprintf(stderr, "fp_latency: no participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t rd = fpn_reader(pp, FPN_T_PIPELINE, 0);
  dds_entity_t wr_dep = fpn_writer(pp, FPN_T_DEPLOYMENT, 0, 0);
  dds_entity_t wr_tr = fpn_writer(pp, FPN_T_TRACK, 0, 0);
  if (rd < 0 || wr_dep < 0 || wr_tr < 0) {
    fprintf(stderr, "fp_latency: DDS set-up failed\n");
    dds_delete(pp);
    return 1;
  }
  dds_sleepfor(DDS_MSECS(500));
  /* the last track 100 + 5 (count - 1) s after the deployment, 5 s before now */
  double origin = fp_clock_now(&clock) - (100.0 + 5.0 * (double)count);
  /* the built-in mission's key (deploy/missions/change5-default.cfg) */
  fp_DeploymentEvent e = { "change5", 1, origin, 42.03, 111.36, 11000.0, 125.0, -80.0, 70.0 };
  dds_write(wr_dep, &e);
  if (!wait_pipeline(rd, 1, 0, 20.0)) {
    fprintf(stderr, "fp_latency: no pipeline from the deployment event (is the predictor "
            "running on domain %ld?)\n", domain);
    dds_delete(pp);
    return 1;
  }
  double *lat = malloc((size_t)count * sizeof *lat);
  int got = 0;
  for (long i = 0; i < count; i++) {
    double t_rel = 100.0 + 5.0 * (double)i, east = 4000.0 + 100.0 * (double)i;
    fp_BodyTrack tr = { "capsule", (uint32_t)(i + 1), origin + t_rel,
                        42.03, 111.36 + east / (6.38e6 * cos(42.03 * GEO_DEG)) / GEO_DEG,
                        1260.0 + 7000.0 - 70.0 * (double)i, 20.0, 0.0, -14.0, 50.0, 0.5,
                        "latency" };
    double t0 = fp_mono_s();
    dds_write(wr_tr, &tr);
    if (!wait_pipeline(rd, 1, (uint32_t)(i + 1), 10.0)) {
      fprintf(stderr, "fp_latency: no pipeline for track %ld\n", i + 1);
      continue;
    }
    lat[got++] = (fp_mono_s() - t0) * 1e3;
  }
  qsort(lat, (size_t)got, sizeof *lat, cmp);
  if (got > 0)
    printf("tracking sample -> capsule pipeline: %d of %ld, median %.1f ms, p90 %.1f ms, "
           "max %.1f ms\n", got, count, lat[got / 2], lat[(got * 9) / 10 < got ? (got * 9) / 10 : got - 1],
           lat[got - 1]);
  free(lat);
  dds_delete(pp);
  return got == count ? 0 : 1;
}
