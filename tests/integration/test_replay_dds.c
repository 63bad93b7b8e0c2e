/*
 * A real descent through the live predictor: `predictor mission-from-descent`
 * writes the mission of the shared descent HALO_20200202_140706 (its
 * predecessor HALO_20200202_135908 the sounding), `predictor run` starts on
 * it, and fp_replay publishes the descent on a simulated clock (20 times
 * real time) on a DDS domain of the test's own (loopback).  The pipelines
 * must come from the replay's deployment, sounding and tracks, and narrow
 * toward the real splash point (the descent's last fix): the expected
 * landing of the last tracked pipelines far closer than the deployment's,
 * their ground radius smaller, and the splash point inside it.  The safety
 * monitor, route planner and display run on the same one-body mission
 * through the whole replay and stop cleanly.
 *
 * A descent mission judges its sounding by age and distance
 * (uncertainty.wind_model = "sounding"): a live WindSounding that states no
 * place is refused and counted as wind_no_time_place, and changes no
 * pipeline; the same sounding with its place is taken.
 */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <dds/dds.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "flight_pipeline.h"
#include "fp/descent_file.h"
#include "fp/node.h"
#include "itest.h"
#include "fp/wind.h"

#define DESCENT "HALO_20200202_140706"
#define SOUNDING "HALO_20200202_135908"

static int run_wait(char *const argv[])
{
  pid_t pid = itest_spawn(argv, NULL);
  int status = -1;
  if (pid > 0)
    waitpid(pid, &status, 0);
  return status;
}

/* `predictor mission-from-descent` writes the mission of descent dpath
 * (sounding spath) to mpath; true when it exits with 0 */
static bool mission_from_descent(char *dpath, char *spath, char *mpath)
{
  char *mk[] = { (char[]){ PREDICTOR_EXE }, (char[]){ "mission-from-descent" }, dpath, (char[]){ "--sounding" }, spath, (char[]){ "--out" },
                 mpath, (char[]){ "--samples" }, (char[]){ "100" }, NULL };
  int st = run_wait(mk);
  return WIFEXITED(st) && WEXITSTATUS(st) == 0;
}

/* a reader of the FlightPipeline topic with the owned QoS the predictor writes */
static dds_entity_t pipeline_reader(dds_entity_t pp)
{
  dds_entity_t tp = dds_create_topic(pp, &fp_FlightPipeline_desc, FPN_TOPIC_PIPELINE, NULL,
                                     NULL);
  dds_qos_t *qo = fpn_qos(FPN_QOS_OWNED, 0);
  dds_entity_t rd = dds_create_reader(pp, tp, qo, NULL);
  dds_delete_qos(qo);
  return rd;
}

/* The tracked pipelines after the replay ended: counted on n_tracked, the
 * last one's error of the expected landing from the splash point `last`,
 * its ground radius and its track's time to go (the fall fall_s long). */
typedef struct late {
  const fp_descent_fix_t *last;
  double fall_s;
  int n_tracked;
  double err_m, r_m, ttg_s;
} late_t;

static bool see_late(void *ctx, const void *sample)
{
  late_t *l = ctx;
  const fp_FlightPipeline *p = sample;
  if (p->status != fp_PIPELINE_OK || p->track_seq == 0 || p->levels._length == 0)
    return false;
  double e, nn;
  fp_descent_offset_m(p->origin_latitude_deg, p->origin_longitude_deg, l->last->lat_deg,
                      l->last->lon_deg, &e, &nn);
  l->n_tracked++;
  l->err_m = hypot(p->expected_landing_east_m - e, p->expected_landing_north_m - nn);
  l->r_m = p->levels._buffer[0].radius_m;
  l->ttg_s = l->fall_s - (p->track_t_utc_s - p->t_origin_utc_s);
  return true;
}

TEST_CASE(replay_narrows_toward_splash)
{
  itest_loopback();
  int domain = itest_domain();
  const char *tmp = itest_tmpdir();
  CHECK(domain > 0 && tmp);
  char dpath[1024], spath[1024], mpath[1024];
  snprintf(dpath, sizeof dpath, "%s/data/dropsondes/%s.csv", harness_source_dir(), DESCENT);
  snprintf(spath, sizeof spath, "%s/data/dropsondes/%s.csv", harness_source_dir(), SOUNDING);
  snprintf(mpath, sizeof mpath, "%s/m.cfg", tmp);
  fp_descent_t d;
  fp_error_t err;
  CHECK_OK(fp_descent_load(dpath, &d, &err));
  const fp_descent_fix_t *last = &d.fix[d.n - 1];
  double fall_s = last->t_utc_s - d.fix[0].t_utc_s;

  CHECK(mission_from_descent(dpath, spath, mpath));

  char *dom = itest_domain_arg(), *clk = itest_clock_arg();
  char *pr[] = { (char[]){ PREDICTOR_EXE }, (char[]){ "run" }, (char[]){ "--config" }, mpath, (char[]){ "--domain" }, dom, (char[]){ "--clock" }, clk,
                 (char[]){ "--status-period" }, (char[]){ "0.5" }, NULL };
  pid_t pred = itest_spawn(pr, NULL);
  /* the consumers on the same one-body mission at sea level: they must run
   * through the whole descent and stop cleanly */
  char *sm[] = { (char[]){ SAFETY_EXE }, (char[]){ "--config" }, mpath, (char[]){ "--domain" }, dom,
                 (char[]){ "--clock" }, clk, NULL };
  char *rt[] = { (char[]){ ROUTE_EXE }, (char[]){ "--config" }, mpath, (char[]){ "--domain" }, dom,
                 (char[]){ "--clock" }, clk, NULL };
  char *sd[] = { (char[]){ DISPLAY_EXE }, (char[]){ "--config" }, mpath, (char[]){ "--domain" }, dom,
                 (char[]){ "--clock" }, clk, (char[]){ "--http" }, (char[]){ "127.0.0.1:0" }, NULL };
  pid_t consumer[3] = { itest_spawn(sm, NULL), itest_spawn(rt, NULL), itest_spawn(sd, NULL) };

  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  dds_entity_t rd = pipeline_reader(pp);
  CHECK(pp > 0 && rd > 0);
  dds_sleepfor(DDS_MSECS(1500)); /* the predictor's plan first, then the replay */

  char *rp[] = { (char[]){ REPLAY_EXE }, dpath, (char[]){ "--sounding" }, spath, (char[]){ "--domain" }, dom, (char[]){ "--clock" }, clk,
                 (char[]){ "--quiet" }, NULL };
  double t_start = itest_clock_now();
  pid_t rep = itest_spawn(rp, NULL);

  /* Early: the first pipeline of the replay's timeline; late: the tracked
   * ones whose track is in the last 90 s before the splash. */
  double first_err = NAN, first_r = NAN, late_err = NAN, late_r = NAN, late_ttg = NAN;
  int n_tracked = 0;
  bool wind_ok = false;
  double deadline = fp_mono_s() + fall_s / ITEST_TIME_SCALE + 60.0;
  while (fp_mono_s() < deadline) {
    void *ptrs[8] = { NULL };
    dds_sample_info_t info[8];
    int n = dds_take(rd, ptrs, info, 8, 8);
    for (int i = 0; i < n; i++) {
      const fp_FlightPipeline *p = ptrs[i];
      if (!info[i].valid_data || p->status != fp_PIPELINE_OK || p->deployment_seq != 1 ||
          p->levels._length == 0)
        continue;
      double e, nn;
      fp_descent_offset_m(p->origin_latitude_deg, p->origin_longitude_deg, last->lat_deg,
                          last->lon_deg, &e, &nn);
      const fp_PipelineLevel *g = &p->levels._buffer[0];
      double err_m = hypot(p->expected_landing_east_m - e, p->expected_landing_north_m - nn);
      double dc = hypot(g->east_m - e, g->north_m - nn);
      if (strcmp(p->wind_station, SOUNDING) == 0)
        wind_ok = true;
      /* the earliest of the replay's timeline: from the deployment, or
       * (when the predictor drained the first track with it) the first
       * track's, a few seconds after it */
      if (isnan(first_err)) {
        first_err = err_m;
        first_r = g->radius_m;
      }
      if (p->track_seq > 0) {
        n_tracked++;
        double ttg = fall_s - (p->track_t_utc_s - p->t_origin_utc_s);
        if (ttg < 90.0) {
          late_err = err_m;
          late_r = g->radius_m;
          late_ttg = ttg;
          CHECK(dc <= g->radius_m); /* the envelope holds the splash point */
        }
      }
    }
    if (n > 0)
      dds_return_loan(rd, ptrs, n);
    int ws;
    if (waitpid(rep, &ws, WNOHANG) == rep) {
      CHECK(WIFEXITED(ws) && WEXITSTATUS(ws) == 0);
      rep = -1;
      dds_sleepfor(DDS_MSECS(1500)); /* the last computations */
      break;
    }
    dds_sleepfor(DDS_MSECS(20));
  }
  if (rep > 0) {
    harness_fail(__FILE__, __LINE__, "the replay did not finish in time");
    itest_stop(rep, SIGTERM);
  }
  /* drain what came after the replay ended */
  late_t lt = { last, fall_s, n_tracked, late_err, late_r, late_ttg };
  (void)fpn_take_each(rd, see_late, &lt, NULL);
  n_tracked = lt.n_tracked, late_err = lt.err_m, late_r = lt.r_m, late_ttg = lt.ttg_s;
  printf("FIGURE replay %s: the first pipeline %.0f m off (radius %.0f m); %d tracked "
         "pipelines, the last %.0f s before the splash %.0f m off (radius %.0f m); %.1f s "
         "simulated\n", DESCENT, first_err, first_r, n_tracked, late_ttg, late_err, late_r,
         itest_clock_now() - t_start);
  CHECK(wind_ok);
  CHECK(isfinite(first_err) && isfinite(late_err));
  CHECK(n_tracked >= 10);
  CHECK(late_ttg < 90.0);
  CHECK(late_err < 0.5 * first_err);
  CHECK(late_r < 0.5 * first_r);
  int ps = itest_stop(pred, SIGTERM);
  CHECK(WIFEXITED(ps) && WEXITSTATUS(ps) == 0);
  for (int k = 0; k < 3; k++) {
    int cs = itest_stop(consumer[k], SIGTERM);
    if (!(WIFEXITED(cs) && WEXITSTATUS(cs) == 0))
      harness_fail(__FILE__, __LINE__, "%s: wait status %d, not a clean exit",
                   k == 0 ? "safety_monitor" : k == 1 ? "route_planner" : "situation_display", cs);
  }
  dds_delete(pp);
  fp_descent_free(&d);
}

static bool see_station(void *ctx, const void *sample)
{
  const fp_FlightPipeline *p = sample;
  int *count = ctx; /* "no-place", "with-place" */
  count[0] += strcmp(p->wind_station, "no-place") == 0;
  count[1] += strcmp(p->wind_station, "with-place") == 0;
  return false;
}

/* Pipelines taken from rd so far, counted by their sounding: on "no-place"
 * into *no, on "with-place" into *with (any body). */
static void count_by_station(dds_entity_t rd, int *no, int *with)
{
  int count[2] = { *no, *with };
  (void)fpn_take_each(rd, see_station, count, NULL);
  *no = count[0], *with = count[1];
}

TEST_CASE(a_sounding_without_its_place_is_refused_live)
{
  itest_loopback();
  int domain = itest_domain();
  const char *tmp = itest_tmpdir();
  CHECK(domain > 0 && tmp);
  if (domain <= 0 || !tmp)
    return;
  char dpath[1024], spath[1024], mpath[1024];
  snprintf(dpath, sizeof dpath, "%s/data/dropsondes/%s.csv", harness_source_dir(), DESCENT);
  snprintf(spath, sizeof spath, "%s/data/dropsondes/%s.csv", harness_source_dir(), SOUNDING);
  snprintf(mpath, sizeof mpath, "%s/m2.cfg", tmp);
  CHECK(mission_from_descent(dpath, spath, mpath));

  /* the sounding as fp_replay sends it, with its time and place */
  fp_descent_t s;
  fp_error_t err;
  CHECK_OK(fp_descent_load(spath, &s, &err));
  static wind_profile_t w;
  fp_descent_place_t place;
  CHECK_OK(fp_descent_sounding(&s, 50.0, &w, &place, &err));

  char *dom = itest_domain_arg(), *clk = itest_clock_arg();
  char *pr[] = { (char[]){ PREDICTOR_EXE }, (char[]){ "run" }, (char[]){ "--config" }, mpath, (char[]){ "--domain" }, dom, (char[]){ "--clock" }, clk,
                 (char[]){ "--status-period" }, (char[]){ "0.5" }, NULL };
  pid_t pred = itest_spawn(pr, NULL);
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  dds_entity_t rd = pipeline_reader(pp);
  dds_entity_t rd_stat = fpn_reader(pp, FPN_T_STATUS, 0);
  dds_entity_t wr_wind = fpn_writer(pp, FPN_T_WIND, 0, 0);
  CHECK(pp > 0 && rd > 0 && rd_stat > 0 && wr_wind > 0);
  dds_sleepfor(DDS_MSECS(1500)); /* discovery and the predictor's plan */

  static fp_WindLevel wl[WIND_MAX_LEVELS];
  fp_WindSounding ws;
  fpn_wind_to_msg(&w, "no-place", 1, itest_clock_now(), &ws, wl);
  CHECK(isfinite(ws.sounding_t_utc_s) && isfinite(ws.latitude_deg));
  ws.latitude_deg = ws.longitude_deg = NAN;
  CHECK(dds_write(wr_wind, &ws) == 0);
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 30.0 && itest_status_count(rd_stat, NULL, "wind_no_time_place") < 1)
    dds_sleepfor(DDS_MSECS(50));
  CHECK(itest_status_count(rd_stat, NULL, "wind_no_time_place") == 1);

  /* the same sounding with its place is taken and recomputes the pipeline */
  fpn_wind_to_msg(&w, "with-place", 2, itest_clock_now(), &ws, wl);
  CHECK(dds_write(wr_wind, &ws) == 0);
  int no_place = 0, with_place = 0;
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 60.0 && with_place == 0) {
    dds_sleepfor(DDS_MSECS(50));
    count_by_station(rd, &no_place, &with_place);
  }
  printf("FIGURE wind_no_time_place: %llu refused, %d pipelines on it, then %d on the sounding "
         "with its place\n", (unsigned long long)itest_status_count(rd_stat, NULL, "wind_no_time_place"),
         no_place, with_place);
  CHECK(no_place == 0);
  CHECK(with_place > 0);
  CHECK(itest_status_count(rd_stat, NULL, "wind_no_time_place") == 1);
  int ps = itest_stop(pred, SIGTERM);
  CHECK(WIFEXITED(ps) && WEXITSTATUS(ps) == 0);
  dds_delete(pp);
  fp_descent_free(&s);
}
