/*
 * fp_replay: publishes a recorded descent (docs/configuration.md, "Descent
 * file format") over DDS as the range would have received it: the
 * DeploymentEvent at its deployment fix (the first that passes, the state
 * fitted robustly over the seconds after it, as `predictor
 * mission-from-descent` writes it: fp_descent_fit_deployment()), the sounding of
 * another descent as a WindSounding (binned, stamped with that descent's
 * own time), and a BodyTrack for every fix at its recorded rate (the state
 * over the last seconds, with its sigma) after it, all on the run's clock: the
 * deployment fix is the clock's now, every later one its recorded offset
 * after it.
 * The live predictor, safety monitor, route planner and display, started
 * with the mission `predictor mission-from-descent` wrote for the same
 * descent and the same --clock, then run on a real descent.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/descent_mission.h"
#include "fp/node.h"

#define NODE "fp_replay"

static const char *usage_text =
    "usage: fp_replay DESCENT.csv --sounding OTHER.csv [--domain N] [--clock SPEC]\n"
    "                 [--time-scale K] [--body NAME] [--mission NAME] [--bin M]\n"
    "                 [--pos-sigma M] [--vel-sigma MPS] [--quiet]\n"
    "  publishes DESCENT as DeploymentEvent (its first fix), WindSounding (OTHER's\n"
    "  profile binned every --bin m, 50) and BodyTrack (every fix at its recorded\n"
    "  rate, 1-sigma --pos-sigma 5 m, --vel-sigma 1 m/s) for --body (capsule);\n"
    "  start the processes with `predictor mission-from-descent`'s mission\n"
    "  --clock SPEC   the run's clock, the same for every process: system, or\n"
    "                 sim:ORIGIN_UTC_S:SCALE; --time-scale K alone means sim:NOW:K\n"
    "                 and prints the spec to give the other processes\n";

#define parse_double(opt, arg, lo, hi, bad) fpn_parse_double(NODE, opt, arg, lo, hi, bad)

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    FPN_PUBLISHER_LONGOPTS,
    { "sounding", required_argument, NULL, 'S' },  { "body", required_argument, NULL, 'B' },
    { "mission", required_argument, NULL, 'M' },
    { "bin", required_argument, NULL, 'b' },       { "pos-sigma", required_argument, NULL, 'p' },
    { "vel-sigma", required_argument, NULL, 'v' }, { "quiet", no_argument, NULL, 'q' },
    { "help", no_argument, NULL, 'h' },            { NULL, 0, NULL, 0 },
  };
  const char *sounding = NULL, *body = "capsule", *mission = "replay";
  fp_descent_mission_opts_t mo = fp_descent_mission_defaults();
  double pos_sigma = FP_DESCENT_TRACK_POS_SIGMA_M, vel_sigma = FP_DESCENT_TRACK_VEL_SIGMA_MPS;
  int quiet = 0, bad = 0, c;
  fpn_publisher_opts_t po = FPN_PUBLISHER_OPTS_UNSET;
  while ((c = fpn_publisher_getopt(NODE, argc, argv, "S:d:C:k:B:M:b:p:v:qh", opts, &po)) != -1) {
    switch (c) {
    case 'S': sounding = optarg; break;
    case 'B': body = optarg; break;
    case 'M': mission = optarg; break;
    case 'b': mo.bin_m = parse_double("--bin", optarg, 1, 2000, &bad); break;
    case 'p': pos_sigma = parse_double("--pos-sigma", optarg, 0.01, 10000, &bad); break;
    case 'v': vel_sigma = parse_double("--vel-sigma", optarg, 0.001, 100, &bad); break;
    case 'q': quiet = 1; break;
    case 'h': printf("%s", usage_text); return 0;
    case FPN_BAD_VALUE: return 2;
    default: fprintf(stderr, "%s", usage_text); return 2;
    }
    if (bad)
      return 2;
  }
  if (optind + 1 != argc || !sounding) {
    fprintf(stderr, NODE ": one descent file and --sounding are required\n%s", usage_text);
    return 2;
  }
  fp_clock_t clock;
  if (fpn_publisher_clock(NODE, po.clock_arg, po.have_scale, po.scale, &clock) != 0)
    return 2;

  fp_descent_t d, s;
  fp_error_t err;
  if (fp_descent_load(argv[optind], &d, &err) != FP_OK) {
    fprintf(stderr, NODE ": %s\n", err.msg);
    return 1;
  }
  if (fp_descent_load(sounding, &s, &err) != FP_OK) {
    fprintf(stderr, NODE ": --sounding %s\n", err.msg);
    fp_descent_free(&d);
    return 1;
  }
  static wind_profile_t w;
  fp_descent_place_t place;
  fp_descent_state_t dep;
  double t0 = 0.0; /* the deployment fix's time: the replay starts there */
  if (fp_descent_sounding(&s, mo.bin_m, &w, &place, &err) != FP_OK ||
      fp_descent_fit_deployment(&d, mo.fit_window_s, &dep, &err) != FP_OK) {
    fprintf(stderr, NODE ": %s\n", err.msg);
    fp_descent_free(&d);
    fp_descent_free(&s);
    return 1;
  }
  t0 = dep.t_utc_s;

  fpn_publisher_t pub;
  if (fpn_publisher_open(NODE, &po, false, &pub) != 0)
    return 1;
  static fpn_counters_t wc;
  double origin = fpn_publisher_origin(NODE, &clock, quiet);
  static fp_WindLevel wl[WIND_MAX_LEVELS];
  fp_WindSounding ws;
  /* the sounding's own time, its recorded age before the first fix */
  fpn_wind_to_msg(&w, s.name, 1, origin + (place.t_utc_s - t0), &ws, wl);
  fpn_write(pub.wr_wind, &ws, &wc, NODE, "WindSounding");
  fp_DeploymentEvent de;
  memset(&de, 0, sizeof de);
  fp_strcpy(de.mission, sizeof de.mission, mission);
  de.seq = 1;
  de.t_utc_s = origin;
  de.latitude_deg = dep.lat_deg;
  de.longitude_deg = dep.lon_deg;
  de.altitude_m = dep.height_m;
  fp_descent_state_motion(&dep, &de.speed_mps, &de.flight_path_deg, &de.azimuth_deg);
  fpn_write(pub.wr_dep, &de, &wc, NODE, "DeploymentEvent");
  if (!quiet) {
    printf(NODE ": %s: deployment at %.6f %.6f %.0f m and sounding %s published; %zu fixes "
           "over %.0f s follow\n", d.name, dep.lat_deg, dep.lon_deg, dep.height_m, s.name,
           d.n, d.fix[d.n - 1].t_utc_s - t0);
    fflush(stdout);
  }

  uint32_t seq = 0;
  size_t next = dep.i_start + 1, skipped = 0;
  double next_print = 0.0;
  while (!fpn_stop_requested() && next < d.n) {
    double tau = fp_clock_now(&clock) - origin;
    while (next < d.n && d.fix[next].t_utc_s - t0 <= tau) {
      size_t i = next++;
      fp_descent_state_t st;
      if (fp_descent_track_at(&d, i, FP_DESCENT_TRACK_WINDOW_S, &st, NULL) != FP_OK) {
        skipped++; /* a gap: too few fixes for a velocity, no track, as a tracker */
        continue;
      }
      fp_BodyTrack tr;
      memset(&tr, 0, sizeof tr);
      fp_strcpy(tr.body, sizeof tr.body, body);
      tr.seq = ++seq;
      tr.t_utc_s = origin + (d.fix[i].t_utc_s - t0);
      tr.latitude_deg = st.lat_deg;
      tr.longitude_deg = st.lon_deg;
      tr.altitude_m = st.height_m;
      tr.vel_east_mps = st.ve_mps;
      tr.vel_north_mps = st.vn_mps;
      tr.vel_up_mps = st.vu_mps;
      tr.pos_sigma_m = pos_sigma;
      tr.vel_sigma_mps = vel_sigma;
      fp_strcpy(tr.source, sizeof tr.source, "replay GPS");
      fpn_write(pub.wr_track, &tr, &wc, NODE, "BodyTrack");
    }
    fpn_publisher_progress(NODE, quiet, tau, "the first fix", &next_print);
    dds_sleepfor(DDS_MSECS(5));
  }
  const fp_descent_fix_t *last = &d.fix[d.n - 1];
  if (!quiet)
    printf(NODE ": done, %llu samples written, %llu writes failed, %zu fixes without a "
           "track; splash at %.6f %.6f, %.1f s after the first fix\n",
           (unsigned long long)wc.written, (unsigned long long)wc.write_failed, skipped,
           last->lat_deg, last->lon_deg, last->t_utc_s - t0);
  int rc = wc.write_failed ? 1 : 0;
  dds_sleepfor(DDS_MSECS(200)); /* let reliable samples drain */
  dds_delete(pub.pp);
  fp_descent_free(&d);
  fp_descent_free(&s);
  return rc;
}
