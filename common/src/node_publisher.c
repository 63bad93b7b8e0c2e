/*
 * A publisher of inputs started (fp/node.h, "publisher"): telemetry_sim
 * and fp_replay open their participant and writers, and tell the operator
 * their clock, the same way.
 */
#include "fp/node.h"

#include <stdio.h>

int fpn_publisher_open(const char *node, const fpn_publisher_opts_t *o, bool helicopters,
                       fpn_publisher_t *p)
{
  fpn_install_signals();
  p->pp = fpn_participant(o->domain);
  if (p->pp < 0) {
    fprintf(stderr, "%s: cannot create a DDS participant: %s\n", node, dds_strretcode(p->pp));
    return 1;
  }
  p->wr_dep = fpn_writer(p->pp, FPN_T_DEPLOYMENT, 0, 0);
  p->wr_wind = fpn_writer(p->pp, FPN_T_WIND, 0, 0);
  p->wr_track = fpn_writer(p->pp, FPN_T_TRACK, 0, 0);
  p->wr_heli = helicopters ? fpn_writer(p->pp, FPN_T_HELICOPTER, 0, 0) : 0;
  if (p->wr_dep < 0 || p->wr_wind < 0 || p->wr_track < 0 || p->wr_heli < 0) {
    fprintf(stderr, "%s: creating writers failed\n", node);
    return 1;
  }
  dds_sleepfor(DDS_MSECS(300));
  return 0;
}

double fpn_publisher_origin(const char *node, const fp_clock_t *clock, bool quiet)
{
  double origin = fp_clock_now(clock);
  if (!quiet && clock->simulated) {
    char spec[80];
    fp_clock_spec(clock, spec, sizeof spec);
    printf("%s: clock %s (give the other processes --clock %s)\n", node, spec, spec);
  }
  return origin;
}

void fpn_publisher_progress(const char *node, bool quiet, double tau, const char *since,
                            double *next_print)
{
  if (quiet || tau < *next_print)
    return;
  *next_print = tau + 30.0;
  printf("%s: t = %6.1f s after %s\n", node, tau, since);
  fflush(stdout);
}
