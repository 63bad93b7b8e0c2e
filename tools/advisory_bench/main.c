/*
 * fp_advisory_bench: latency and throughput of a running safety monitor.
 * Publishes a DeploymentEvent (so the predictor anchors its pipelines),
 * waits until the monitor decides (a helicopter "warmup", not timed), then flies -n helicopters at -r Hz for -t seconds and
 * times every sample from its write to the SafetyAdvisory answering it
 * (same helicopter, same sample time).  Prints median, p99 and max latency
 * and how many samples got no answer, and the answers' verdicts.  Exits 1
 * if a sample got no answer or every answer was "no data" (the decision
 * was never made: a run that measures nothing fails).
 * tools/bench-advisory runs it.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/node.h"

#define MAXH 1000

static int cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double *lat_ms;
static size_t n_lat, n_no_data, n_at_risk;
static double sent_at[MAXH][64]; /* ring of write times per helicopter, by seq */

static void drain(dds_entity_t rd)
{
  void *ptrs[256] = { NULL };
  dds_sample_info_t info[256];
  int n;
  while ((n = dds_take(rd, ptrs, info, 256, 256)) > 0) {
    double now = fp_mono_s();
    for (int i = 0; i < n; i++) {
      if (!info[i].valid_data)
        continue;
      const fp_SafetyAdvisory *a = ptrs[i];
      if (strncmp(a->helicopter_id, "h-", 2) != 0)
        continue; /* the warm-up's */
      int h = atoi(a->helicopter_id + 2);
      if (h < 0 || h >= MAXH)
        continue;
      /* the sample time encodes the sequence: t = 1e9 + seq * 0.01 */
      long seq = lround((a->t_utc_s - 1e9) * 100.0);
      double *slot = &sent_at[h][seq % 64];
      if (*slot > 0.0) {
        lat_ms[n_lat++] = (now - *slot) * 1e3;
        *slot = 0.0;
        n_no_data += a->overall == fp_NO_DATA;
        n_at_risk += a->overall == fp_AT_RISK;
      }
    }
    dds_return_loan(rd, ptrs, n);
  }
}

/* Until the monitor decides (a verdict other than "no data") for every
 * body of the mission for a helicopter "warmup" where h-0 flies: all the
 * pipelines are computed and delivered.  False after timeout seconds. */
static bool warm_up(dds_entity_t rd, dds_entity_t wr, double timeout)
{
  double t0 = fp_mono_s();
  for (uint32_t seq = 1; fp_mono_s() - t0 < timeout; seq++) {
    fp_HelicopterState s;
    memset(&s, 0, sizeof s);
    snprintf(s.helicopter_id, sizeof s.helicopter_id, "warmup");
    s.seq = seq;
    s.t_utc_s = 1e9 - 50.0 + 0.01 * (double)seq;
    s.latitude_deg = 42.03;
    s.longitude_deg = 111.52;
    s.altitude_m = 3260.0;
    dds_write(wr, &s);
    dds_sleepfor(DDS_MSECS(200));
    void *ptrs[64] = { NULL };
    dds_sample_info_t info[64];
    int n;
    bool decided = false;
    while ((n = dds_take(rd, ptrs, info, 64, 64)) > 0) {
      for (int i = 0; i < n; i++) {
        const fp_SafetyAdvisory *a = ptrs[i];
        if (!info[i].valid_data || strcmp(a->helicopter_id, "warmup") != 0)
          continue;
        /* every body of the mission decided, not just the first pipeline
         * to arrive: AT RISK from the capsule alone would end the warm-up
         * while the parts' pipelines are still being computed (2 of 55
         * samples "no data" under the sanitizers) */
        bool all = a->bodies._length > 0;
        for (uint32_t b = 0; b < a->bodies._length; b++)
          all &= a->bodies._buffer[b].verdict != fp_NO_DATA;
        decided |= all;
      }
      dds_return_loan(rd, ptrs, n);
    }
    if (decided)
      return true;
  }
  return false;
}

int main(int argc, char **argv)
{
  long domain = -1, helis = 100;
  double rate = 10.0, seconds = 10.0;
  static const struct option longopts[] = {
    { "domain", required_argument, NULL, 'd' },
    { "helicopters", required_argument, NULL, 'n' },
    { "rate", required_argument, NULL, 'r' },
    { "seconds", required_argument, NULL, 't' },
    { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  const char *usage = "usage: fp_advisory_bench [-d|--domain DOMAIN] [-n|--helicopters N] "
                      "[-r|--rate HZ] [-t|--seconds SECONDS]\n";
  int c;
  while ((c = getopt_long(argc, argv, "d:n:r:t:h", longopts, NULL)) != -1) {
    switch (c) {
    case 'd': domain = strtol(optarg, NULL, 10); break;
    case 'n': helis = strtol(optarg, NULL, 10); break;
    case 'r': rate = strtod(optarg, NULL); break;
    case 't': seconds = strtod(optarg, NULL); break;
    case 'h': fputs(usage, stdout); return 0;
    default: fputs(usage, stderr); return 2;
    }
  }
  if (helis < 1 || helis > MAXH || !(rate > 0 && rate <= 100) || !(seconds > 0 && seconds < 3600)) {
    fprintf(stderr, "fp_advisory_bench: -n 1..%d, -r (0, 100], -t (0, 3600)\n", MAXH);
    return 2;
  }
  dds_entity_t pp = fpn_participant((int)domain);
  dds_entity_t rd = fpn_reader(pp, FPN_T_ADVISORY, -1); /* keep all: count every advisory */
  dds_entity_t wr_dep = fpn_writer(pp, FPN_T_DEPLOYMENT, 0, 0);
  dds_entity_t wr = fpn_writer(pp, FPN_T_HELICOPTER, 0, 0);
  if (pp < 0 || rd < 0 || wr < 0 || wr_dep < 0) {
    fprintf(stderr, "fp_advisory_bench: DDS set-up failed\n");
    return 1;
  }
  dds_sleepfor(DDS_MSECS(800));
  /* the built-in mission's key (deploy/missions/change5-default.cfg) */
  fp_DeploymentEvent e = { "change5", 1, 1e9 - 100.0, 42.03, 111.36, 11000.0, 125.0, -80.0, 70.0 };
  dds_write(wr_dep, &e);
  if (!warm_up(rd, wr, 60.0)) { /* pipelines computed and delivered */
    fprintf(stderr, "fp_advisory_bench: no advice but \"no data\" within 60 s (are the "
            "predictor and the safety monitor running on domain %ld?)\n", domain);
    dds_delete(pp);
    return 1;
  }
  size_t total = (size_t)((double)helis * rate * seconds) + (size_t)helis + 16;
  lat_ms = malloc(total * sizeof *lat_ms);
  size_t sent = 0;
  double t0 = fp_mono_s(), period = 1.0 / rate;
  long tick = 0;
  while (fp_mono_s() - t0 < seconds) {
    double due = t0 + (double)tick * period;
    while (fp_mono_s() < due) {
      drain(rd);
      dds_sleepfor(DDS_USECS(200));
    }
    for (long h = 0; h < helis; h++) {
      fp_HelicopterState s;
      memset(&s, 0, sizeof s);
      snprintf(s.helicopter_id, sizeof s.helicopter_id, "h-%ld", h);
      s.seq = (uint32_t)(tick + 1);
      s.t_utc_s = 1e9 + (double)(tick + 1) * 0.01;
      double ang = 2.0 * 3.14159265 * (double)h / (double)helis;
      s.latitude_deg = 42.03 + 0.05 * sin(ang);
      s.longitude_deg = 111.45 + 0.07 * cos(ang);
      s.altitude_m = 3260.0;
      sent_at[h][(tick + 1) % 64] = fp_mono_s();
      dds_write(wr, &s);
      sent++;
    }
    tick++;
    drain(rd);
  }
  double end = fp_mono_s() + 2.0;
  while (fp_mono_s() < end && n_lat < sent) {
    drain(rd);
    dds_sleepfor(DDS_MSECS(1));
  }
  qsort(lat_ms, n_lat, sizeof *lat_ms, cmp);
  if (n_lat)
    printf("%ld helicopters at %g Hz for %g s: %zu samples, %zu answered, %zu missing; latency "
           "median %.2f ms, p99 %.2f ms, max %.2f ms\n", helis, rate, seconds, sent, n_lat,
           sent - n_lat, lat_ms[n_lat / 2], lat_ms[(n_lat * 99) / 100], lat_ms[n_lat - 1]);
  if (n_lat)
    printf("verdicts: %zu at risk, %zu safe, %zu no data\n", n_at_risk,
           n_lat - n_at_risk - n_no_data, n_no_data);
  else
    printf("no advisories received (is the safety monitor running on domain %ld?)\n", domain);
  free(lat_ms);
  dds_delete(pp);
  return n_lat == sent && n_no_data < n_lat ? 0 : 1;
}
