/*
 * The predictor as a real process on a DDS domain of the test process's own
 * (itest_domain(); loopback only):
 * a late joiner gets every body's pipeline (a fixed N, or an adaptive
 * sample size with what it reached); a new sounding or deployment
 * event produces new pipelines that say so; bad samples are rejected,
 * counted and change nothing; SIGTERM stops it cleanly; after SIGKILL the
 * readers learn it (how soon, about the liveliness lease, is printed as a
 * FIGURE line).
 */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <dds/dds.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "flight_pipeline.h"
#include "fp/geodesy.h"
#include "fp/monitor_io.h"
#include "fp/node.h"
#include "itest.h"

static pid_t child = -1;
static dds_entity_t pp, rd_pipe, rd_stat, wr_wind, wr_dep, wr_track;


static const char *start_config; /* NULL: the embedded mission */
static char **start_extra;       /* NULL-terminated further options, or NULL */

static void start(void)
{
  itest_loopback(); /* loopback only; a domain of our own per case */
  int domain = itest_domain();
  char *dom = itest_domain_arg();
  /* 200 samples: the sanitizer build computes several times slower */
  static char a0[] = PREDICTOR_EXE, a1[] = "run", a2[] = "--domain", a4[] = "--lease",
              a5[] = "0.5", a6[] = "--status-period", a7[] = "0.2", a8[] = "--samples",
              a9[] = "200", a11[] = "--clock";
  static char a10[] = "--config";
  char *argv[24] = { a0, a1, a2, dom, a4, a5, a6, a7, a8, a9, a11, itest_clock_arg() };
  int n = 12;
  if (start_config) {
    argv[n++] = a10;
    argv[n++] = (char *)start_config;
  }
  for (int k = 0; start_extra && start_extra[k] && n < 23; k++)
    argv[n++] = start_extra[k];
  argv[n] = NULL;
  child = itest_spawn(argv, NULL);
  pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  dds_qos_t *q = fpn_qos(FPN_QOS_STATE, 0);
  dds_entity_t tp = dds_create_topic(pp, &fp_FlightPipeline_desc, FPN_TOPIC_PIPELINE, NULL, NULL);
  dds_entity_t tw = dds_create_topic(pp, &fp_WindSounding_desc, FPN_TOPIC_WIND, NULL, NULL);
  dds_entity_t td = dds_create_topic(pp, &fp_DeploymentEvent_desc, FPN_TOPIC_DEPLOYMENT, NULL, NULL);
  dds_entity_t tt = dds_create_topic(pp, &fp_BodyTrack_desc, FPN_TOPIC_TRACK, NULL, NULL);
  dds_qos_t *qs = fpn_qos(FPN_QOS_STREAM, 0);
  wr_track = dds_create_writer(pp, tt, qs, NULL);
  dds_delete_qos(qs);
  dds_qos_t *qo = fpn_qos(FPN_QOS_OWNED, 0); /* exclusive: FlightPipeline's profile */
  rd_pipe = dds_create_reader(pp, tp, qo, NULL);
  dds_delete_qos(qo);
  rd_stat = fpn_reader(pp, FPN_T_STATUS, 0); /* every status partition */
  wr_wind = dds_create_writer(pp, tw, q, NULL);
  wr_dep = dds_create_writer(pp, td, q, NULL);
  dds_delete_qos(q);
  CHECK(rd_pipe > 0 && rd_stat > 0 && wr_wind > 0 && wr_dep > 0);
}

static int stop(int sig)
{
  int status = -1;
  if (child > 0) {
    kill(child, sig);
    waitpid(child, &status, 0);
    child = -1;
  }
  dds_delete(pp);
  return status;
}

/* Latest pipeline per body seen so far (read, not take: keeps state). */
typedef struct seen {
  int n;
  char body[3][33];
  uint64_t seq[3];
  double t_origin[3];
  uint32_t wind_seq[3], dep_seq[3];
  char wind_station[3][33];
  fp_PipelineStatus status[3];
  uint32_t n_levels[3];
  double ground_radius[3];
  uint32_t track_seq[3];
  uint32_t samples[3];
  fp_SampleSize size[3];
  char status_text[3][257];
  bool accepted[3];            /* by the consumers' validation (mio_pipeline_from_msg) */
  char refused[3][1024];
  itest_settle_t settle;       /* zeroed: last_new_mono_s 0, i.e. long ago */
} seen_t;

static void poll_pipelines(seen_t *s)
{
  void *ptrs[16] = { NULL };
  dds_sample_info_t info[16];
  int n = dds_take(rd_pipe, ptrs, info, 16, 16);
  for (int i = 0; i < n; i++) {
    if (!info[i].valid_data)
      continue;
    const fp_FlightPipeline *p = ptrs[i];
    itest_settle_see(&s->settle, p->body, p->seq);
    int k;
    for (k = 0; k < s->n; k++)
      if (strcmp(s->body[k], p->body) == 0)
        break;
    if (k == s->n && s->n < 3)
      snprintf(s->body[s->n++], 33, "%s", p->body);
    if (k >= 3)
      continue;
    s->seq[k] = p->seq;
    s->t_origin[k] = p->t_origin_utc_s;
    s->wind_seq[k] = p->wind_seq;
    s->dep_seq[k] = p->deployment_seq;
    snprintf(s->wind_station[k], 33, "%s", p->wind_station);
    s->status[k] = p->status;
    s->n_levels[k] = p->levels._length;
    s->ground_radius[k] = p->levels._length ? p->levels._buffer[0].radius_m : (double)NAN;
    s->track_seq[k] = p->track_seq;
    s->samples[k] = p->samples;
    s->size[k] = p->sample_size;
    snprintf(s->status_text[k], sizeof s->status_text[k], "%s", p->status_text);
    static pv_pipeline_t view; /* 400 kB */
    fp_error_t err;
    s->accepted[k] = mio_pipeline_from_msg(p, &view, &err) == FP_OK;
    fp_strcpy(s->refused[k], sizeof s->refused[k], s->accepted[k] ? "" : err.msg);
  }
  if (n > 0)
    dds_return_loan(rd_pipe, ptrs, n);
}

static bool wait_for(seen_t *s, bool (*pred)(const seen_t *), double timeout_s)
{
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < timeout_s) {
    poll_pipelines(s);
    if (pred(s))
      return true;
    dds_sleepfor(DDS_MSECS(20));
  }
  return false;
}

static bool all_three(const seen_t *s)
{
  return s->n == 3;
}

static bool wind_applied(const seen_t *s)
{
  for (int k = 0; k < 3; k++)
    if (s->wind_seq[k] != 7 || strcmp(s->wind_station[k], "test-station") != 0)
      return false;
  return s->n == 3;
}

static bool deployment_applied(const seen_t *s)
{
  for (int k = 0; k < 3; k++)
    if (s->dep_seq[k] != 3)
      return false;
  return s->n == 3;
}

static uint32_t want_track_seq = 11;

static bool capsule_tracked(const seen_t *s)
{
  for (int k = 0; k < s->n; k++)
    if (strcmp(s->body[k], "capsule") == 0)
      return s->track_seq[k] == want_track_seq;
  return false;
}

static void sounding(fp_WindSounding *w, fp_WindLevel *lv, uint32_t seq, double t, double shift)
{
  memset(w, 0, sizeof *w);
  snprintf(w->station, sizeof w->station, "test-station");
  w->seq = seq;
  w->t_utc_s = t;
  w->has_thermo = false;
  w->sounding_t_utc_s = w->latitude_deg = w->longitude_deg = NAN;
  for (int k = 0; k < 5; k++)
    lv[k] = (fp_WindLevel){ 1260.0 + 3000.0 * k, 5.0 + 8.0 * k, 270.0, NAN, NAN };
  lv[2].alt_msl_m += shift; /* shift < -3000 makes the levels unsorted */
  w->levels._buffer = lv;
  w->levels._length = w->levels._maximum = 5;
}

/* The predictor's count of reject `reason`. */
static uint64_t rejected(const char *reason)
{
  return itest_status_count(rd_stat, NULL, reason);
}

TEST_CASE(late_joiner_gets_pipelines_and_inputs_update_them)
{
  start();
  seen_t s = { 0 };
  CHECK(wait_for(&s, all_three, 60.0));
  for (int k = 0; k < s.n; k++) {
    CHECK(s.status[k] == fp_PIPELINE_OK);
    CHECK(isnan(s.t_origin[k])); /* a plan until a deployment event */
    CHECK(s.n_levels[k] == 104); /* 0 to 10.3 km: one step above the highest start */
    CHECK(s.ground_radius[k] > 1000.0);
    /* --samples 200: a fixed N, said by its own states */
    CHECK(s.samples[k] == 200 && s.size[k].mode == fp_SAMPLES_FIXED &&
          s.size[k].stop == fp_STOP_FIXED && s.size[k].reached_state == fp_WIDTH_NOT_JUDGED);
    if (!s.accepted[k])
      harness_fail(__FILE__, __LINE__, "%s refused: %s", s.body[k], s.refused[k]);
  }
  /* A new sounding: new pipelines computed from it. */
  fp_WindSounding w;
  fp_WindLevel lv[5];
  /* every stamp below lies in the clock's past: the predictor rejects
   * inputs from the future (its own case) */
  double now = itest_clock_now() - 1000.0;
  sounding(&w, lv, 7, now, 0.0);
  CHECK(dds_write(wr_wind, &w) == 0);
  CHECK(wait_for(&s, wind_applied, 30.0));
  uint64_t seq_after_wind = s.seq[0];
  /* A bad sounding (unsorted levels), then a stale one: rejected, counted,
   * nothing republished. */
  sounding(&w, lv, 8, now + 1.0, -5000.0);
  CHECK(dds_write(wr_wind, &w) == 0);
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 15.0 && rejected("wind_invalid") < 1)
    dds_sleepfor(DDS_MSECS(50));
  sounding(&w, lv, 9, now - 100.0, 0.0);
  CHECK(dds_write(wr_wind, &w) == 0);
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 15.0 && rejected("wind_stale") < 1)
    dds_sleepfor(DDS_MSECS(50));
  CHECK(rejected("wind_invalid") >= 1);
  CHECK(rejected("wind_stale") >= 1);
  poll_pipelines(&s);
  CHECK(s.seq[0] == seq_after_wind);
  /* A deployment event anchors the pipelines in time. */
  fp_DeploymentEvent e = { "change5", 3, now + 2.0, 42.031, 111.361, 11050.0, 124.0, -79.5, 71.0 };
  CHECK(dds_write(wr_dep, &e) == 0);
  CHECK(wait_for(&s, deployment_applied, 30.0));
  for (int k = 0; k < 3; k++)
    CHECK_NEAR(s.t_origin[k], now + 2.0, 1e-6, "the event's time");
  /* An invalid one is rejected. */
  fp_DeploymentEvent bad = e;
  bad.seq = 4;
  bad.t_utc_s = now + 3.0;
  bad.speed_mps = NAN;
  CHECK(dds_write(wr_dep, &bad) == 0);
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 15.0 && rejected("deployment_invalid") < 1)
    dds_sleepfor(DDS_MSECS(50));
  CHECK(rejected("deployment_invalid") >= 1);
  /* Issue 19 finding 5: another mission's event, newer and valid, used to
   * restart the timeline.  Now it is refused, counted, and the pipelines
   * keep this mission's deployment (checked again after the tracks below). */
  fp_DeploymentEvent other = e;
  snprintf(other.mission, sizeof other.mission, "another-range");
  other.seq = 1;
  other.t_utc_s = now + 40.0;
  other.altitude_m = 10500.0;
  uint64_t seq_before_other = s.seq[0];
  CHECK(dds_write(wr_dep, &other) == 0);
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 15.0 && rejected("deployment_other_mission") < 1)
    dds_sleepfor(DDS_MSECS(50));
  CHECK(rejected("deployment_other_mission") == 1);
  poll_pipelines(&s);
  CHECK(s.seq[0] == seq_before_other); /* nothing recomputed */
  for (int k = 0; k < 3; k++)
    CHECK_NEAR(s.t_origin[k], now + 2.0, 1e-6, "this mission's deployment, not the other's");
  /* A capsule track 250 s after deployment, 3.5 km above the site: the
   * capsule's pipeline is re-predicted from it and narrows. */
  double plan_radius = s.ground_radius[0];
  int cap = 0;
  for (int k = 0; k < 3; k++)
    if (strcmp(s.body[k], "capsule") == 0)
      cap = k;
  plan_radius = s.ground_radius[cap];
  fp_BodyTrack tr = { "capsule", 11, now + 2.0 + 250.0, 42.035, 111.50, 1260.0 + 3500.0,
                      20.0, 0.5, -14.0, 50.0, 0.5, "test" };
  CHECK(dds_write(wr_track, &tr) == 0);
  CHECK(wait_for(&s, capsule_tracked, 30.0));
  printf("capsule ground radius: plan %.0f m, tracked %.0f m\n", plan_radius,
         s.ground_radius[cap]);
  CHECK(s.ground_radius[cap] < 0.6 * plan_radius);
  /* Bad tracks are rejected and counted. */
  fp_BodyTrack bad_tr = tr;
  bad_tr.seq = 12;
  bad_tr.t_utc_s += 1.0;
  bad_tr.vel_up_mps = NAN;
  CHECK(dds_write(wr_track, &bad_tr) == 0);
  fp_BodyTrack odd = tr;
  snprintf(odd.body, sizeof odd.body, "parachute");
  odd.seq = 13;
  CHECK(dds_write(wr_track, &odd) == 0);
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 15.0 && (rejected("track_invalid") < 1 || rejected("track_unknown_body") < 1))
    dds_sleepfor(DDS_MSECS(50));
  CHECK(rejected("track_invalid") >= 1);
  CHECK(rejected("track_unknown_body") >= 1);
  /* Review item 4: one sample stamped in the future locked its key out
   * until a restart.  Now it is rejected on the predictor's clock and the
   * real ones after it still count: a DeploymentEvent at 9.9e9 s, a
   * sounding at 1e300 s, a capsule track re-stamped 843 s ahead. */
  fp_DeploymentEvent fut = e;
  fut.seq = 5;
  fut.t_utc_s = 9.9e9;
  CHECK(dds_write(wr_dep, &fut) == 0);
  sounding(&w, lv, 10, 1e300, 0.0);
  CHECK(dds_write(wr_wind, &w) == 0);
  fp_BodyTrack ahead = tr;
  ahead.seq = 14;
  ahead.t_utc_s = itest_clock_now() + 843.0;
  CHECK(dds_write(wr_track, &ahead) == 0);
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 15.0 && (rejected("deployment_future") < 1 ||
                                      rejected("wind_future") < 1 || rejected("track_future") < 1))
    dds_sleepfor(DDS_MSECS(50));
  CHECK(rejected("deployment_future") == 1 && rejected("wind_future") == 1 &&
        rejected("track_future") == 1);
  fp_BodyTrack later = tr;
  later.seq = 15;
  later.t_utc_s = tr.t_utc_s + 5.0;
  later.altitude_m -= 70.0;
  CHECK(dds_write(wr_track, &later) == 0);
  want_track_seq = 15;
  CHECK(wait_for(&s, capsule_tracked, 30.0)); /* the real track after them is used */
  for (int k = 0; k < 3; k++)
    CHECK_NEAR(s.t_origin[k], now + 2.0, 1e-6, "the real deployment still anchors it");
  /* A track 5 m above the site with 50 m of position error: the samples
   * that start below the site have landed already.  The capsule's
   * pipeline is published OK from it, never FAILED (the demo's end: every
   * track near the ground failed the computation, and with it the other
   * bodies' pipelines). */
  fp_BodyTrack low = later;
  low.seq = 16;
  low.t_utc_s = later.t_utc_s + 250.0;
  low.altitude_m = 1260.0 + 5.0;
  low.vel_up_mps = -7.0;
  CHECK(dds_write(wr_track, &low) == 0);
  want_track_seq = 16;
  CHECK(wait_for(&s, capsule_tracked, 30.0));
  for (int k = 0; k < 3; k++)
    CHECK(s.status[k] == fp_PIPELINE_OK);
  int status = stop(SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

static pid_t spawn_sim(const char *bad_rate, const char *seconds)
{
  char *dom = itest_domain_arg();
  static char a0[] = SIM_EXE, a2[] = "--domain", a4[] = "--clock",
              a6[] = "--bad-rate", a8[] = "--duration", a10[] = "--quiet";
  char *argv[] = { a0, a2, dom, a4, itest_clock_arg(), a6, (char *)bad_rate, a8,
                   (char *)seconds, a10, NULL };
  return itest_spawn(argv, NULL);
}

static uint64_t total_rejected(void)
{
  void *ptrs[4] = { NULL };
  dds_sample_info_t info[4];
  uint64_t count = 0;
  int n = dds_read(rd_stat, ptrs, info, 4, 4);
  for (int i = 0; i < n; i++)
    if (info[i].valid_data) {
      const fp_NodeStatus *st = ptrs[i];
      count = 0;
      for (uint32_t k = 0; k < st->rejected._length; k++)
        count += st->rejected._buffer[k].count;
    }
  if (n > 0)
    dds_return_loan(rd_stat, ptrs, n);
  return count;
}

/* The newest good capsule track on the topic so far (the simulator numbers
 * its invalid samples from 1000000). */
static bool see_capsule_track(void *ctx, const void *sample)
{
  uint32_t *newest = ctx;
  const fp_BodyTrack *t = sample;
  if (strcmp(t->body, "capsule") != 0 || t->seq >= 1000000 || t->seq <= *newest)
    return false;
  *newest = t->seq;
  return true;
}

static uint32_t newest_good_capsule_track(dds_entity_t rd_track, uint32_t newest)
{
  (void)fpn_take_each(rd_track, see_capsule_track, &newest, NULL);
  return newest;
}

TEST_CASE(a_flood_of_bad_samples_does_not_stall_good_ones)
{
  /* Every good track is followed by a bad one (NaN, unknown body, before
   * deployment, negative sigma): the predictor keeps re-predicting, and once
   * the flood is over the capsule's pipeline is from the newest good track. */
  start();
  dds_entity_t rd_track = fpn_reader(pp, FPN_T_TRACK, 0);
  CHECK(rd_track > 0);
  seen_t s = { 0 };
  CHECK(wait_for(&s, all_three, 60.0));
  pid_t sim = spawn_sim("1.0", "10");
  uint32_t first = 0, last = 0, newest = 0;
  int updates = 0, sim_status = -1;
  bool sim_done = false, settled = false;
  double t0 = fp_mono_s();
  /* the simulator runs 10 s; 90 s is only the bound on a stuck predictor */
  while (!settled && fp_mono_s() - t0 < 90.0) {
    poll_pipelines(&s);
    newest = newest_good_capsule_track(rd_track, newest);
    for (int k = 0; k < s.n; k++)
      if (strcmp(s.body[k], "capsule") == 0 && s.track_seq[k] != last) {
        if (!first)
          first = s.track_seq[k];
        last = s.track_seq[k];
        updates++;
      }
    if (!sim_done && waitpid(sim, &sim_status, WNOHANG) == sim)
      sim_done = true;
    /* settled: idle for 1 s after the simulator ended, so every track it
     * sent has been taken and computed */
    settled = sim_done && itest_settled(&s.settle, 3, 1.0);
    dds_sleepfor(DDS_MSECS(20));
  }
  if (!sim_done)
    itest_stop(sim, SIGKILL);
  uint64_t rej = total_rejected();
  printf("capsule re-predicted %d times (tracks %u..%u, newest good track %u) while %llu bad "
         "samples were rejected\nFIGURE flood_repredictions %d\n", updates, first, last, newest,
         (unsigned long long)rej, updates);
  CHECK(sim_done && WIFEXITED(sim_status) && WEXITSTATUS(sim_status) == 0);
  CHECK(settled);
  CHECK(updates >= 2); /* re-predicted during the flood, not once at its end */
  CHECK(newest > 0 && last == newest);
  CHECK(rej >= 20);
  int status = stop(SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

/* Ground distance between a pipeline's expected landing (east/north in its
 * own frame) and a geodetic point. */
static double miss_m(double olat, double olon, double oalt, double east, double north,
                     double lat, double lon)
{
  geo_frame_t f;
  geo_frame_init(&f, olat * GEO_DEG, olon * GEO_DEG, oalt);
  double enu[3];
  geo_lla_deg_to_enu(&f, lat, lon, oalt, enu);
  return hypot(enu[0] - east, enu[1] - north);
}

/* A pipeline taken while the simulator tracks: told to settle, and the
 * newest tracked capsule pipeline kept in *last (no levels) with its
 * ground level in *ground. */
typedef struct tracked {
  itest_settle_t *settle;
  fp_FlightPipeline *last;
  fp_PipelineLevel *ground;
} tracked_t;

static bool see_tracked(void *ctx, const void *sample)
{
  const fp_FlightPipeline *p = sample;
  tracked_t *tr = ctx;
  itest_settle_see(tr->settle, p->body, p->seq);
  if (strcmp(p->body, "capsule") != 0 || p->track_seq == 0 || !p->levels._length)
    return false;
  *tr->last = *p;
  *tr->ground = p->levels._buffer[0];
  tr->last->levels._buffer = NULL;
  return true;
}

/* The capsule's pipeline from the new deployment event 99: the learned
 * state back to the prior. */
static bool see_reverted(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_FlightPipeline *p = sample;
  if (strcmp(p->body, "capsule") != 0 || p->deployment_seq != 99)
    return false;
  CHECK(!p->learned.learning && p->learned.windows == 0 && p->track_seq == 0);
  CHECK(p->learned.rate_factor == 1.0 && p->learned.wind_ratio == 1.0);
  return true;
}

/* The simulator's track of the capsule through the predictor; with
 * no_learn the predictor runs with --no-learn (uncertainty.learn = false). */
static void tracking_case(bool no_learn)
{
  static char o1[] = "--no-learn";
  char *extra[] = { o1, NULL };
  start_extra = no_learn ? extra : NULL;
  start();
  start_extra = NULL;
  /* the plan, before any tracking */
  static fp_FlightPipeline plan;
  static fp_PipelineLevel plan_lv[fp_MAX_PIPELINE_LEVELS];
  fp_PipelineLevel plan_ground = { .radius_m = NAN };
  CHECK(itest_capsule_level(rd_pipe, 0, NAN, 60.0, &plan, plan_lv, &plan_ground));
  double plan_radius = plan_ground.radius_m;
  /* the simulator: 20x real time for 12 s, i.e. tracking to 240 s after deployment;
   * seed 2 draws a truth landing about 3 km from the plan's expectation */
  const char *dir = itest_tmpdir();
  CHECK(dir != NULL);
  char log[96];
  snprintf(log, sizeof log, "%s/sim.log", dir ? dir : "/nonexistent");
  static char a0[] = SIM_EXE, a1[] = "--domain", a3[] = "--clock",
              a5[] = "--duration", a6[] = "12", a7[] = "--seed", a8[] = "2";
  char *argv[] = { a0, a1, itest_domain_arg(), a3, itest_clock_arg(), a5, a6, a7, a8, NULL };
  pid_t sim = itest_spawn(argv, log);
  fp_FlightPipeline last;
  memset(&last, 0, sizeof last);
  static fp_PipelineLevel ground;
  itest_settle_t settle;
  itest_settle_init(&settle);
  bool sim_done = false, settled = false;
  int sim_status = -1;
  double t0 = fp_mono_s();
  /* until the simulator has ended and the predictor is idle (every track
   * computed); the simulator runs 12 s, 90 s only bounds a stuck predictor */
  while (!settled && fp_mono_s() - t0 < 90.0) {
    tracked_t tr = { &settle, &last, &ground };
    (void)fpn_take_each(rd_pipe, see_tracked, &tr, NULL);
    if (!sim_done && waitpid(sim, &sim_status, WNOHANG) == sim)
      sim_done = true;
    settled = sim_done && itest_settled(&settle, 3, 1.0);
    dds_sleepfor(DDS_MSECS(20));
  }
  if (!sim_done)
    itest_stop(sim, SIGKILL);
  CHECK(sim_done && WIFEXITED(sim_status) && WEXITSTATUS(sim_status) == 0);
  CHECK(settled);
  FILE *f = fopen(log, "r");
  double tlat = NAN, tlon = NAN;
  char line[512];
  while (f && fgets(line, sizeof line, f))
    if (strstr(line, "true capsule lands"))
      sscanf(strstr(line, "(lat "), "(lat %lf lon %lf)", &tlat, &tlon);
  if (f)
    fclose(f);
  CHECK(!isnan(tlat) && last.track_seq > 0);
  double miss_plan = miss_m(plan.origin_latitude_deg, plan.origin_longitude_deg,
                           plan.origin_altitude_m, plan.expected_landing_east_m,
                           plan.expected_landing_north_m, tlat, tlon);
  double miss_track = miss_m(last.origin_latitude_deg, last.origin_longitude_deg,
                             last.origin_altitude_m, last.expected_landing_east_m,
                             last.expected_landing_north_m, tlat, tlon);
  printf("capsule: ground radius plan %.0f m, tracked (track %u) %.0f m; expected landing "
         "%.0f m from the truth in the plan, %.0f m after tracking\n", plan_radius,
         last.track_seq, ground.radius_m, miss_plan, miss_track);
  CHECK(ground.radius_m < 0.7 * plan_radius);
  if (no_learn) {
    /* the track restarts the state, nothing is learned: the prior's state
     * on the pipeline (no window, rate factor and wind ratio 1, the
     * prior's sigma), where with learning (the same run) windows and a
     * sharper rate are learned */
    const fp_LearnedFactors *L = &last.learned;
    printf("capsule with --no-learn: learning %d, %u windows, rate factor %.3f (sigma %.3f, "
           "prior %.3f), wind ratio %.2f\n", (int)L->learning, L->windows, L->rate_factor,
           L->rate_sigma, L->rate_prior_sigma, L->wind_ratio);
    CHECK(!L->learning && L->windows == 0 && L->fixes_used == 0);
    CHECK(L->rate_factor == 1.0 && L->wind_ratio == 1.0 && L->inflation == 1.0);
    CHECK(L->rate_prior_sigma > 0.0 && L->rate_sigma == L->rate_prior_sigma);
    CHECK(L->wind_bias_east_mps == 0.0 && L->wind_bias_north_mps == 0.0);
    int status = stop(SIGTERM);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    return;
  }
  CHECK(miss_track < miss_plan);
  CHECK(miss_track < ground.radius_m);
  /* what the capsule's track taught, on its pipeline (docs/model.md,
   * "Learning from the track"): steady windows, a posterior sharper than
   * the prior, the sigma ratio it widened or narrowed the samples by */
  const fp_LearnedFactors *L = &last.learned;
  printf("capsule learned: %u windows of %u fixes (%llu rejected), rate factor %.3f (sigma "
         "%.3f, prior %.3f), wind error %+.2f %+.2f m/s (sigma %.2f, prior %.2f), ratio %.2f, "
         "inflation %.1f\n", L->windows, L->fixes_used, (unsigned long long)L->fixes_rejected,
         L->rate_factor, L->rate_sigma, L->rate_prior_sigma, L->wind_bias_east_mps,
         L->wind_bias_north_mps, L->wind_sigma_mps, L->wind_prior_sigma_mps, L->wind_ratio,
         L->inflation);
  CHECK(L->learning && L->windows >= 5 && L->fixes_used > 10 * L->windows / 2);
  CHECK(L->rate_factor > 0.5 && L->rate_factor < 2.0 && L->rate_sigma < L->rate_prior_sigma);
  CHECK(L->wind_sigma_mps < L->wind_prior_sigma_mps && L->wind_ratio > 0.0);
  CHECK(L->inflation >= 1.0);
  /* a new deployment event: the model changed, back to the prior */
  fp_DeploymentEvent e = { "change5", 99, itest_clock_now() - 1.0, 42.031, 111.361, 11050.0,
                           124.0, -79.5, 71.0 };
  CHECK(dds_write(wr_dep, &e) == 0);
  CHECK(fpn_take_until(rd_pipe, see_reverted, NULL, 60.0, 0.02));
  int status = stop(SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

TEST_CASE(tracking_narrows_the_capsule_pipeline_toward_the_truth)
{
  tracking_case(false);
}

TEST_CASE(no_learn_tracks_without_learning)
{
  tracking_case(true);
}

static bool all_no_data(const seen_t *s)
{
  for (int k = 0; k < s->n; k++)
    if (s->status[k] != fp_PIPELINE_NO_DATA || s->n_levels[k] != 0)
      return false;
  return s->n == 3;
}

/* A target the capacity cannot reach: every body's pipeline is published
 * with what the sampling reached (the 0.5 radius's half-width, finite, above
 * the target) and says so (stop at max samples); the consumers' validation
 * takes it. */
TEST_CASE(an_adaptive_sample_size_publishes_what_it_reached)
{
  static char x0[] = "--target-rel-ci", x1[] = "0.01", x2[] = "--target-probability",
              x3[] = "0.5", x4[] = "--max-samples", x5[] = "400";
  static char *extra[] = { x0, x1, x2, x3, x4, x5, NULL };
  start_extra = extra;
  start();
  start_extra = NULL;
  seen_t s = { 0 };
  CHECK(wait_for(&s, all_three, 90.0));
  for (int k = 0; k < s.n; k++) {
    const fp_SampleSize *z = &s.size[k];
    CHECK(s.status[k] == fp_PIPELINE_OK);
    CHECK(z->mode == fp_SAMPLES_ADAPTIVE && z->stop == fp_STOP_MAX_SAMPLES);
    CHECK(z->target_rel_ci == 0.01 && z->target_probability == 0.5 && !z->has_time_budget);
    CHECK(z->max_samples == 400 && s.samples[k] > 200 && s.samples[k] <= 400 && z->batches > 1);
    CHECK(z->reached_state == fp_WIDTH_FINITE && z->reached_rel_ci > 0.01 &&
          z->reached_rel_ci < 1.0);
    CHECK(z->worst_h_agl_m >= 0.0 && z->worst_body[0] != '\0');
    /* one computation: the same outcome on every body */
    CHECK(strcmp(z->worst_body, s.size[0].worst_body) == 0 &&
          z->reached_rel_ci == s.size[0].reached_rel_ci);
    CHECK(strstr(s.status_text[k], "adaptive N") && strstr(s.status_text[k], "not met"));
    printf("%s: N %u in %u batches, 0.5 radius half-width %.4f at %s %.0f m (target 0.01), "
           "stop max samples\n", s.body[k], s.samples[k], z->batches, z->reached_rel_ci,
           z->worst_body, z->worst_h_agl_m);
    /* the consumers take it as published */
    if (!s.accepted[k])
      harness_fail(__FILE__, __LINE__, "%s refused: %s", s.body[k], s.refused[k]);
  }
  int status = stop(SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

TEST_CASE(a_failing_computation_is_published_never_silent)
{
  /* A mission whose integrator cannot finish (max_steps 100): the very
   * first computation fails, and every body's pipeline says NO_DATA. */
  const char *dir = itest_tmpdir(); /* removed at exit */
  CHECK(dir != NULL);
  if (!dir)
    return;
  char cfg[128];
  snprintf(cfg, sizeof cfg, "%s/m.cfg", dir);
  CHECK(harness_mission_variant("s/max_steps = 200000;/max_steps = 100;/", cfg) == 0);
  start_config = cfg;
  start();
  start_config = NULL;
  seen_t s = { 0 };
  CHECK(wait_for(&s, all_no_data, 60.0));
  int status = stop(SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

/* The time from SIGKILL to the reader's loss of liveliness is a figure
 * (docs/topics.md), not an assertion: under load it exceeds the 0.5 s lease
 * by the scheduling delay.  The behaviour checked is that it is noticed. */
TEST_CASE(killed_predictor_is_noticed)
{
  start();
  seen_t s = { 0 };
  CHECK(wait_for(&s, all_three, 60.0));
  dds_liveliness_changed_status_t lc;
  dds_get_liveliness_changed_status(rd_pipe, &lc);
  CHECK(lc.alive_count == 1);
  kill(child, SIGKILL);
  double t_kill = fp_mono_s();
  double noticed = NAN;
  while (fp_mono_s() - t_kill < 30.0) {
    dds_get_liveliness_changed_status(rd_pipe, &lc);
    if (lc.alive_count == 0) {
      noticed = fp_mono_s() - t_kill;
      break;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  printf("liveliness lost %.3f s after SIGKILL (lease 0.5 s)\n"
         "FIGURE liveliness_lost_after_sigkill_s %.3f\n", noticed, noticed);
  CHECK(!isnan(noticed));
  waitpid(child, NULL, 0);
  child = -1;
  dds_delete(pp);
}
