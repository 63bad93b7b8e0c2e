/*
 * telemetry_sim: publishes a simulated recovery over DDS.  A "true" descent
 * is drawn from the mission's uncertainty model (deterministic given
 * --seed) and every body is tracked at --track-rate with Gaussian noise and
 * dropouts; the sounding and the deployment event are published, and
 * helicopters fly circles at the working altitude while the search
 * helicopter sar-1 holds 25 km west of them.  --clock sim:T0:K (or
 * --time-scale K) runs the recovery faster than real time: every message
 * carries that clock's time, and the other processes, given the same
 * --clock, judge it on theirs (docs/topics.md, "Time").  --bad-rate injects
 * invalid samples of every kind the validators reject.
 */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fp/geodesy.h"
#include "fp/node.h"
#include "traj/descent.h"
#include "traj/uncertainty.h"

#define NODE "telemetry_sim"

static const char *usage_text =
    "usage: telemetry_sim [--config FILE] [--domain N] [--seed S] [--duration SECONDS]\n"
    "                     [--time-scale K] [--track-rate HZ] [--pos-noise M]\n"
    "                     [--vel-noise MPS] [--dropout P] [--bad-rate P]\n"
    "                     [--helicopters N] [--id-prefix P] [--clock SPEC] [--quiet]\n"
    "  --id-prefix P  prefix of the helicopter ids (default none: heli-1 ..., sar-1)\n"
    "  --clock SPEC   the run's clock, the same for every process: system, or\n"
    "                 sim:ORIGIN_UTC_S:SCALE (faster than real time; the messages\n"
    "                 carry its time).  --time-scale K alone means sim:NOW:K and\n"
    "                 prints the spec to give the other processes.\n";

typedef struct truth_body {
  size_t n;           /* track times */
  double *t;          /* seconds after deployment */
  double *y;          /* 6 per time, NAN after landing */
  double t_land;
} truth_body_t;

#define parse_double(opt, arg, lo, hi, bad) fpn_parse_double(NODE, opt, arg, lo, hi, bad)

static double truncated_normal(gsl_rng *r, double three_sigma)
{
  if (three_sigma <= 0.0)
    return 0.0;
  double sigma = three_sigma / 3.0, x;
  do
    x = gsl_ran_gaussian(r, sigma);
  while (fabs(x) > three_sigma);
  return x;
}

/* Geodetic position and local-ENU velocity of an ENU state of the frame. */
static void to_geodetic(const traj_scenario_t *s, const double y[6], double *lat, double *lon,
                        double *alt, double v[3])
{
  double ve[3];
  geo_enu_to_lla_deg(&s->frame, y, lat, lon, alt);
  geo_frame_vec_to_ecef(&s->frame, y + 3, ve);
  geo_frame_t here;
  geo_frame_init(&here, *lat * GEO_DEG, *lon * GEO_DEG, *alt);
  geo_frame_vec_from_ecef(&here, ve, v);
}

int main(int argc, char **argv)
{
  static const struct option opts[] = {
    FPN_PUBLISHER_LONGOPTS,
    { "config", required_argument, NULL, 'c' },     { "seed", required_argument, NULL, 's' },
    { "duration", required_argument, NULL, 'D' },   { "track-rate", required_argument, NULL, 'r' },
    { "pos-noise", required_argument, NULL, 'p' },  { "vel-noise", required_argument, NULL, 'v' },
    { "dropout", required_argument, NULL, 'o' },    { "bad-rate", required_argument, NULL, 'b' },
    { "helicopters", required_argument, NULL, 'H' }, { "quiet", no_argument, NULL, 'q' },
    { "id-prefix", required_argument, NULL, 'P' },  { "help", no_argument, NULL, 'h' },
    { NULL, 0, NULL, 0 },
  };
  const char *config = NULL, *id_prefix = "";
  double seed = 1, duration = 1e9, rate = 1.0, pos_noise = 30.0,
         vel_noise = 0.5, dropout = 0.05, bad_rate = 0.0, helis = 2;
  int quiet = 0, bad = 0, c;
  fpn_publisher_opts_t po = FPN_PUBLISHER_OPTS_UNSET;
  while ((c = fpn_publisher_getopt(NODE, argc, argv, "c:d:s:D:k:r:p:v:o:b:H:P:C:qh", opts, &po)) != -1) {
    switch (c) {
    case 'c': config = optarg; break;
    case 's': seed = parse_double("--seed", optarg, 0, 4e9, &bad); break;
    case 'D': duration = parse_double("--duration", optarg, 0.1, 1e7, &bad); break;
    case 'r': rate = parse_double("--track-rate", optarg, 0.01, 100, &bad); break;
    case 'p': pos_noise = parse_double("--pos-noise", optarg, 0.01, 10000, &bad); break;
    case 'v': vel_noise = parse_double("--vel-noise", optarg, 0.001, 100, &bad); break;
    case 'o': dropout = parse_double("--dropout", optarg, 0, 1, &bad); break;
    case 'b': bad_rate = parse_double("--bad-rate", optarg, 0, 1, &bad); break;
    case 'H': helis = parse_double("--helicopters", optarg, 0, 100, &bad); break;
    case 'q': quiet = 1; break;
    case 'P':
      if (strlen(optarg) > 20) {
        fprintf(stderr, NODE ": --id-prefix '%s': at most 20 characters\n", optarg);
        bad = 1;
      }
      id_prefix = optarg;
      break;
    case 'h': printf("%s", usage_text); return 0;
    case FPN_BAD_VALUE: return 2;
    default: fprintf(stderr, "%s", usage_text); return 2;
    }
    if (bad)
      return 2;
  }
  if (optind < argc) {
    fprintf(stderr, NODE ": unexpected argument '%s'\n%s", argv[optind], usage_text);
    return 2;
  }
  fp_clock_t clock;
  if (fpn_publisher_clock(NODE, po.clock_arg, po.have_scale, po.scale, &clock) != 0)
    return 2;
  double scale = clock.simulated ? clock.scale : 1.0;
  static mission_t m;
  static traj_scenario_t s;
  static fpn_counters_t wc; /* writes: counted, failures logged */
  fp_error_t err;
  if (traj_scenario_load(config, &m, &s, &err) != FP_OK) {
    fprintf(stderr, NODE ": %s\n", err.msg);
    return 1;
  }
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, (unsigned long)seed);

  /* The truth: one draw of every factor, integrated for every body. */
  unc_model_t u;
  unc_init(&u, &m);
  double dev[MF_COUNT];
  for (int f = 0; f < MF_COUNT; f++)
    dev[f] = truncated_normal(rng, m.three_sigma[f]);
  double y0[6];
  traj_sample_t smp;
  unc_apply(&u, &s, dev, y0, &smp);
  traj_integrator_t *it = traj_integrator_create(1, &err);
  static truth_body_t tb[TRAJ_MAX_BODIES];
  traj_result_t capsule;
  double dt_track = 1.0 / rate;
  for (int b = 0; b < s.n_bodies && it; b++) {
    double t0 = s.body[b].t_first_s;
    size_t n = (size_t)ceil((s.max_descent_s - t0) / dt_track) + 1;
    tb[b].n = n;
    tb[b].t = malloc(n * sizeof(double));
    tb[b].y = malloc(6 * n * sizeof(double));
    for (size_t k = 0; k < n; k++)
      tb[b].t[k] = t0 + (double)k * dt_track;
    traj_times_t tm = { n, tb[b].t, tb[b].y };
    traj_sample_t sb = smp;
    if (b > 0)
      sb.dmass_kg = 0.0;
    const double *start = b == 0 ? y0 : capsule.sep_state[s.body[b].part_index];
    traj_result_t res;
    if (traj_integrate_ex(it, &s, b, t0, 1, start, &sb, &res, NULL, &tm, &err) != FP_OK) {
      fprintf(stderr, NODE ": the true descent failed: %s\n", err.msg);
      return 1;
    }
    tb[b].t_land = res.t_land_s;
    if (b == 0)
      capsule = res;
    if (!quiet) {
      double la, lo, al, v[3], yl[6] = { res.land[0], res.land[1], res.land[2], 0, 0, 0 };
      to_geodetic(&s, yl, &la, &lo, &al, v);
      printf(NODE ": true %s lands %.1f s after deployment at east %.0f m, north %.0f m "
             "(lat %.6f lon %.6f)\n", s.body[b].name, res.t_land_s, res.land[0], res.land[1],
             la, lo);
    }
  }
  traj_integrator_destroy(it);
  double t_end = 0.0;
  for (int b = 0; b < s.n_bodies; b++)
    t_end = fmax(t_end, tb[b].t_land + 5.0);

  fpn_publisher_t pub;
  if (fpn_publisher_open(NODE, &po, true, &pub) != 0)
    return 1;
  /* the deployment now on the run's clock; the messages carry that clock's
   * time, which the other processes judge on the same clock */
  double origin = fpn_publisher_origin(NODE, &clock, quiet), w0 = fp_mono_s();
  static fp_WindLevel wl[WIND_MAX_LEVELS];
  fp_WindSounding ws;
  fpn_wind_to_msg(&m.wind, "sim", 1, origin, &ws, wl);
  fpn_write(pub.wr_wind, &ws, &wc, NODE, "WindSounding");
  fp_DeploymentEvent de = { "", 1, origin, u.dep_lat_deg + dev[MF_LATITUDE],
                            u.dep_lon_deg + dev[MF_LONGITUDE], u.dep_alt_m + dev[MF_ALTITUDE],
                            u.dep_speed_mps + dev[MF_SPEED], u.dep_fpa_deg + dev[MF_FLIGHT_PATH],
                            fmod(u.dep_az_deg + dev[MF_AZIMUTH] + 360.0, 360.0) };
  fp_strcpy(de.mission, sizeof de.mission, m.key); /* the mission's key */
  fpn_write(pub.wr_dep, &de, &wc, NODE, "DeploymentEvent");
  if (!quiet)
    printf(NODE ": deployment event and sounding published; time scale %g\n", scale);

  size_t next[TRAJ_MAX_BODIES] = { 0 };
  uint32_t seq[TRAJ_MAX_BODIES] = { 0 }, heli_seq = 0, bad_seq = 1000000;
  double next_heli = 0.0, next_print = 0.0, next_bad_state = 30.0;
  int rc = 0;
  while (!fpn_stop_requested()) {
    double tau = fp_clock_now(&clock) - origin; /* seconds after deployment, run's clock */
    if (tau > t_end || fp_mono_s() - w0 > duration)
      break;
    for (int b = 0; b < s.n_bodies; b++) {
      while (next[b] < tb[b].n && tb[b].t[next[b]] <= tau) {
        size_t k = next[b]++;
        const double *y = tb[b].y + 6 * k;
        if (isnan(y[0]) || gsl_rng_uniform(rng) < dropout)
          continue;
        double noisy[6];
        for (int q = 0; q < 6; q++)
          noisy[q] = y[q] + gsl_ran_gaussian(rng, q < 3 ? pos_noise : vel_noise);
        fp_BodyTrack tr;
        memset(&tr, 0, sizeof tr);
        fp_strcpy(tr.body, sizeof tr.body, s.body[b].name);
        tr.seq = ++seq[b];
        tr.t_utc_s = origin + tb[b].t[k];
        double v[3];
        to_geodetic(&s, noisy, &tr.latitude_deg, &tr.longitude_deg, &tr.altitude_m, v);
        tr.vel_east_mps = v[0];
        tr.vel_north_mps = v[1];
        tr.vel_up_mps = v[2];
        tr.pos_sigma_m = pos_noise;
        tr.vel_sigma_mps = vel_noise;
        fp_strcpy(tr.source, sizeof tr.source, "sim radar");
        fpn_write(pub.wr_track, &tr, &wc, NODE, "BodyTrack");
        if (bad_rate > 0.0 && gsl_rng_uniform(rng) < bad_rate) {
          /* one invalid sample of a kind the validators reject */
          fp_BodyTrack badt = tr;
          badt.seq = ++bad_seq;
          switch (gsl_rng_uniform_int(rng, 4)) {
          case 0: badt.vel_up_mps = NAN; break;
          case 1: fp_strcpy(badt.body, sizeof badt.body, "meteorite"); break;
          case 2: badt.t_utc_s = origin - 100.0; break;
          default: badt.pos_sigma_m = -1.0; break;
          }
          fpn_write(pub.wr_track, &badt, &wc, NODE, "BodyTrack");
        }
      }
    }
    if (bad_rate > 0.0 && tau >= next_bad_state) {
      /* now and then an invalid sounding (levels out of order) and an
       * invalid deployment event (speed not finite): both must be rejected
       * and leave the good ones in force */
      next_bad_state = tau + 60.0;
      fp_WindLevel bl[3] = { { 1260.0, 5.0, 270.0, NAN, NAN }, { 900.0, 6.0, 270.0, NAN, NAN },
                             { 3000.0, 9.0, 270.0, NAN, NAN } };
      fp_WindSounding bw = { "sim", ++ws.seq, origin + tau, false, { 3, 3, bl, false },
                             NAN, NAN, NAN };
      fpn_write(pub.wr_wind, &bw, &wc, NODE, "WindSounding");
      fp_DeploymentEvent bd = de;
      bd.seq = ++de.seq;
      bd.t_utc_s = origin + tau;
      bd.speed_mps = NAN;
      fpn_write(pub.wr_dep, &bd, &wc, NODE, "DeploymentEvent");
    }
    if (helis > 0 && tau >= next_heli) {
      next_heli = tau + 1.0;
      for (int h = 0; h <= (int)helis; h++) {
        /* circles of 6 km radius at 2 km above the site, 260 km/h; and the
         * search helicopter sar-1 holding on a 2 km circle 25 km west,
         * outside every pipeline, waiting for its route */
        bool sar = h == (int)helis;
        double rad = sar ? 2000.0 : 6000.0, ce = sar ? -25000.0 : 8000.0;
        double w = 72.2 / rad, ph = w * tau + (sar ? 0.0 : 2.0 * GEO_PI * h / helis);
        double yh[6] = { ce + rad * cos(ph), rad * sin(ph), 2000.0,
                         -72.2 * sin(ph), 72.2 * cos(ph), 0.0 };
        fp_HelicopterState hs;
        memset(&hs, 0, sizeof hs);
        if (sar)
          snprintf(hs.helicopter_id, sizeof hs.helicopter_id, "%ssar-1", id_prefix);
        else
          snprintf(hs.helicopter_id, sizeof hs.helicopter_id, "%sheli-%d", id_prefix, h + 1);
        hs.seq = ++heli_seq;
        hs.t_utc_s = origin + tau;
        double v[3];
        to_geodetic(&s, yh, &hs.latitude_deg, &hs.longitude_deg, &hs.altitude_m, v);
        hs.vel_east_mps = v[0];
        hs.vel_north_mps = v[1];
        hs.vel_up_mps = v[2];
        fpn_write(pub.wr_heli, &hs, &wc, NODE, "HelicopterState");
      }
    }
    fpn_publisher_progress(NODE, quiet, tau, "deployment", &next_print);
    dds_sleepfor(DDS_MSECS(5));
  }
  if (!quiet)
    printf(NODE ": done, %llu samples written, %llu writes failed\n",
           (unsigned long long)wc.written, (unsigned long long)wc.write_failed);
  if (wc.write_failed)
    rc = 1; /* a simulation that lost samples is not the recovery it claims */
  dds_sleepfor(DDS_MSECS(200)); /* let reliable samples drain */
  dds_delete(pub.pp);
  for (int b = 0; b < s.n_bodies; b++) {
    free(tb[b].t);
    free(tb[b].y);
  }
  gsl_rng_free(rng);
  traj_scenario_destroy(&s);
  return rc;
}
