/*
 * Fault and security tests on a simulated range: every process on its own
 * "range computer" (a network namespace, range.h), Cyclone unicast-only with
 * a peer list, the test itself an observer on a host of its own.
 *   - the whole scenario end to end across hosts;
 *   - the predictor's link cut for longer than every lease, then restored:
 *     "no data" (never "safe") while cut, then recovery by itself;
 *   - hot standby: the primary predictor and then the primary safety monitor
 *     killed with SIGKILL: the standbys take over within the lease and
 *     advisories never stop or say "no data";
 *   - hot standby again with primaries that stop working without dying:
 *     SIGSTOP, and a main thread hung while Cyclone's threads run on (the
 *     test-only hook FP_TEST_HOOKS=1 + SIGUSR1, fp/node.h fpn_tick): their
 *     outputs' liveliness (manual, asserted by the main loop) ends within
 *     the lease and the standbys take over, never "no data";
 *   - a killed predictor restarted: it republishes and subscribers recover;
 *   - DDS Security: authorised processes work; a participant without a
 *     certificate sees and injects nothing; a participant with a valid
 *     certificate but no permission cannot publish a forged pipeline; the
 *     route planner's identity cannot report NodeStatus as "predictor" (its
 *     writer in the predictor's status partition is refused, and what it
 *     writes in its own partition under that name is rejected by readers).
 * Each measured figure is printed as "FIGURE name value" for
 * tools/bench-faults, which repeats the cases and prints medians.
 */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <dds/dds.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "flight_pipeline.h"
#include "fp/node.h"
#include "itest.h"
#include "range.h"

#define DOMAIN 7
#define DOMAIN_S "7"
#define LEASE 1.0
/*
 * Wall-clock bounds, wide enough for the sanitizer build on a busy 2-core
 * machine; the tight figures are tools/bench-faults' (docs/operations.md).
 * A takeover is the lease plus the standby's next sample, 1.0-1.2 s
 * (medians); the bound is 3 times that and still below the 5 s participant
 * lease (deploy/dds-config), so a standby that takes over only when the
 * primary's participant is dropped, not by the 1 s liveliness lease, fails.
 */
#define TAKEOVER_MAX_S 3.5
/* "no data" after a cut: the lease plus a sample, 1.02 s median; 3 times. */
#define NO_DATA_MAX_S (3.0 * LEASE)
/* Every advisory this long after a cut says "no data" (a 3 s cut must stay
 * within the participant lease, so this window is 2 leases, not 3). */
#define CUT_SETTLED_S (2.0 * LEASE)
/* The first tracked pipeline: well under a second plain (one recomputation,
 * docs/performance.md); the bound is a deadline, not a figure. */
#define TRACKED_MAX_S 20.0

/* The observer's endpoints. */
static dds_entity_t pp, rd_pipe, rd_adv, rd_route, rd_stat, wr_dep, wr_heli, wr_track, wr_req;

static void observer(bool writers)
{
  pp = dds_create_participant(DOMAIN, NULL, NULL);
  CHECK(pp > 0);
  rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, 0);
  rd_adv = fpn_reader(pp, FPN_T_ADVISORY, 0);
  rd_route = fpn_reader(pp, FPN_T_ROUTE, 0);
  rd_stat = fpn_reader(pp, FPN_T_STATUS, 0);
  if (writers) {
    wr_dep = fpn_writer(pp, FPN_T_DEPLOYMENT, 0, 0);
    wr_heli = fpn_writer(pp, FPN_T_HELICOPTER, 0, 0);
    wr_track = fpn_writer(pp, FPN_T_TRACK, 0, 0);
    wr_req = fpn_writer(pp, FPN_T_ROUTE_REQUEST, 0, 0);
    CHECK(wr_dep > 0 && wr_heli > 0 && wr_track > 0 && wr_req > 0);
  }
  CHECK(rd_pipe > 0 && rd_adv > 0 && rd_route > 0 && rd_stat > 0);
}

/* The newest pipeline per body seen so far, and who wrote it. */
static const char *bodies[3] = { "capsule", "cover", "drogue" };
static fp_FlightPipeline pipe_[3];
static fp_PipelineLevel pipe_lv[3][512];
static dds_instance_handle_t pipe_writer[3];
static int forged_seen;

static int take_pipelines(void)
{
  void *ptrs[16] = { NULL };
  dds_sample_info_t info[16];
  int n, got = 0;
  while ((n = dds_take(rd_pipe, ptrs, info, 16, 16)) > 0) {
    for (int i = 0; i < n; i++) {
      const fp_FlightPipeline *p = ptrs[i];
      if (!info[i].valid_data)
        continue;
      if (p->samples == 7)
        forged_seen++;
      for (int k = 0; k < 3; k++)
        if (strcmp(p->body, bodies[k]) == 0 && p->status == fp_PIPELINE_OK) {
          itest_keep_pipeline(&pipe_[k], pipe_lv[k], p);
          pipe_writer[k] = info[i].publication_handle;
          got++;
        }
    }
    dds_return_loan(rd_pipe, ptrs, n);
  }
  return got;
}

static bool wait_pipelines(uint32_t dep_seq, double timeout)
{
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < timeout) {
    take_pipelines();
    int ok = 0;
    for (int k = 0; k < 3; k++)
      ok += pipe_[k].deployment_seq >= dep_seq && pipe_[k].levels._length > 0;
    if (ok == 3)
      return true;
    dds_sleepfor(DDS_MSECS(20));
  }
  return false;
}

static double origin_utc;

static void deploy(void)
{
  /* on the run's clock, long enough ago that every track the test writes
   * (at origin + a level's expected time) lies in the clock's past */
  origin_utc = itest_clock_now() - 2000.0;
  fp_DeploymentEvent e = { "change5", 1, /* the built-in mission's key */
                           origin_utc, 42.03, 111.36, 11000.0, 125.0, -80.0, 70.0 };
  CHECK(dds_write(wr_dep, &e) == 0);
}

/* A helicopter 40 km west of the deployment point at 2 km above the site:
 * outside every pipeline, so "safe by distance" whenever data is there. */
static fp_HelicopterState far_heli(uint32_t seq)
{
  fp_HelicopterState h = { "far", seq, itest_clock_now(), 0, 0, 0, 0, 0, 0 };
  itest_point(42.03, 111.36, 1260.0, -40000.0, 0.0, 2000.0, &h.latitude_deg, &h.longitude_deg,
              &h.altitude_m);
  return h;
}

/* Advisories received: (receipt time, overall verdict) for one helicopter. */
typedef struct adv_log {
  int n;
  double t[4096];
  fp_SafetyVerdict v[4096];
  dds_instance_handle_t writer[4096];
} adv_log_t;

static void take_advisories(const char *id, adv_log_t *log)
{
  void *ptrs[32] = { NULL };
  dds_sample_info_t info[32];
  int n;
  while ((n = dds_take(rd_adv, ptrs, info, 32, 32)) > 0) {
    double now = fp_mono_s();
    for (int i = 0; i < n; i++) {
      const fp_SafetyAdvisory *a = ptrs[i];
      if (info[i].valid_data && strcmp(a->helicopter_id, id) == 0 && log->n < 4096) {
        log->t[log->n] = now;
        log->v[log->n] = a->overall;
        log->writer[log->n] = info[i].publication_handle;
        log->n++;
      }
    }
    dds_return_loan(rd_adv, ptrs, n);
  }
}

/* Fly "far" at 10 Hz for `secs`, logging its advisories. */
static uint32_t heli_seq;

static void fly(double secs, adv_log_t *log)
{
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < secs) {
    fp_HelicopterState h = far_heli(++heli_seq);
    dds_write(wr_heli, &h);
    dds_sleepfor(DDS_MSECS(100));
    take_advisories("far", log);
    take_pipelines();
  }
}

static bool is_safe(fp_SafetyVerdict v)
{
  return v == fp_SAFE_BY_TIME || v == fp_SAFE_BY_DISTANCE;
}

/* A writable copy of an argument for posix_spawn, from a static pool. */
static char *mkarg(const char *s)
{
  static char pool[32768];
  static size_t used;
  size_t n = strlen(s) + 1;
  if (used + n > sizeof pool) {
    harness_fail(__FILE__, __LINE__, "argument pool exhausted");
    used = 0;
  }
  char *p = memcpy(pool + used, s, n);
  used += n;
  return p;
}

#define ARGV(...) ((char *[]){ __VA_ARGS__, NULL })

static pid_t start_predictor(range_t *r, int host, const char *strength, const char *name)
{
  return range_spawn(r, host, "predictor",
                     ARGV(mkarg(PREDICTOR_EXE), mkarg("run"), mkarg("--domain"), mkarg(DOMAIN_S),
                          mkarg("--samples"), mkarg("100"), mkarg("--lease"), mkarg("1"),
                          mkarg("--strength"), mkarg(strength), mkarg("--node-name"),
                          mkarg(name), mkarg("--clock"), itest_clock_arg()),
                     NULL);
}

static pid_t start_monitor(range_t *r, int host, const char *strength, const char *name)
{
  return range_spawn(r, host, "safety_monitor",
                     ARGV(mkarg(SAFETY_EXE), mkarg("--domain"), mkarg(DOMAIN_S),
                          mkarg("--max-age"), mkarg("3600"), mkarg("--lease"), mkarg("1"),
                          mkarg("--strength"), mkarg(strength), mkarg("--node-name"),
                          mkarg(name), mkarg("--clock"), itest_clock_arg()),
                     NULL);
}

static pid_t start_route_as(range_t *r, int host, const char *replan, const char *strength,
                            const char *name)
{
  return range_spawn(r, host, "route_planner",
                     ARGV(mkarg(ROUTE_EXE), mkarg("--domain"), mkarg(DOMAIN_S),
                          mkarg("--max-age"), mkarg("3600"), mkarg("--replan-period"),
                          mkarg(replan), mkarg("--lease"), mkarg("1"), mkarg("--strength"),
                          mkarg(strength), mkarg("--node-name"), mkarg(name),
                          mkarg("--clock"), itest_clock_arg()),
                     NULL);
}

static pid_t start_route(range_t *r, int host, const char *replan)
{
  return start_route_as(r, host, replan, "0", "route_planner");
}

/* Routes for "far" received since the last call: receipt times and writers. */
typedef struct route_log {
  int n;
  double t[4096];
  dds_instance_handle_t writer[4096];
  int no_data;
} route_log_t;

static void take_routes(route_log_t *log)
{
  void *ptrs[32] = { NULL };
  dds_sample_info_t info[32];
  int n;
  while ((n = dds_take(rd_route, ptrs, info, 32, 32)) > 0) {
    double now = fp_mono_s();
    for (int i = 0; i < n; i++) {
      const fp_SearchRoute *q = ptrs[i];
      if (!info[i].valid_data || strcmp(q->helicopter_id, "far") != 0 || log->n >= 4096)
        continue;
      log->t[log->n] = now;
      log->writer[log->n] = info[i].publication_handle;
      log->no_data += q->status == fp_ROUTE_NO_DATA;
      log->n++;
    }
    dds_return_loan(rd_route, ptrs, n);
  }
}

/* Advisories and routes seen per helicopter id. */
typedef struct tally_h {
  char id[33];
  int adv, adv_data;        /* advisories; of them not "no data" */
  int routes, routes_ok;    /* routes; of them with a route */
} tally_h_t;

typedef struct tally {
  int n;
  tally_h_t h[32];
} tally_t;

static void count_outputs(tally_t *t)
{
  void *ptrs[32] = { NULL };
  dds_sample_info_t info[32];
  for (int topic = 0; topic < 2; topic++) {
    dds_entity_t rd = topic == 0 ? rd_adv : rd_route;
    int n;
    while ((n = dds_take(rd, ptrs, info, 32, 32)) > 0) {
      for (int i = 0; i < n; i++) {
        if (!info[i].valid_data)
          continue;
        const char *id = topic == 0 ? ((const fp_SafetyAdvisory *)ptrs[i])->helicopter_id
                                    : ((const fp_SearchRoute *)ptrs[i])->helicopter_id;
        int k = 0;
        while (k < t->n && strcmp(t->h[k].id, id) != 0)
          k++;
        if (k == t->n) {
          if (t->n == 32)
            continue;
          memset(&t->h[k], 0, sizeof t->h[k]);
          snprintf(t->h[k].id, sizeof t->h[k].id, "%s", id);
          t->n++;
        }
        if (topic == 0) {
          t->h[k].adv++;
          t->h[k].adv_data += ((const fp_SafetyAdvisory *)ptrs[i])->overall != fp_NO_DATA;
        } else {
          t->h[k].routes++;
          t->h[k].routes_ok += ((const fp_SearchRoute *)ptrs[i])->status == fp_ROUTE_OK;
        }
      }
      dds_return_loan(rd, ptrs, n);
    }
  }
}

/* Helicopter id's entry (all zero when none was seen). */
static const tally_h_t *tally_of(const tally_t *t, const char *id)
{
  static const tally_h_t none;
  for (int k = 0; k < t->n; k++)
    if (strcmp(t->h[k].id, id) == 0)
      return &t->h[k];
  return &none;
}

/* The telemetry simulator on host h, on the run's clock (ITEST_TIME_SCALE
 * times real time). */
static pid_t start_sim(range_t *r, int host, const char *identity, const char *seconds,
                       const char *id_prefix)
{
  return range_spawn(r, host, identity,
                     ARGV(mkarg(SIM_EXE), mkarg("--domain"), mkarg(DOMAIN_S),
                          mkarg("--clock"), itest_clock_arg(), mkarg("--duration"),
                          mkarg(seconds), mkarg("--id-prefix"), mkarg(id_prefix),
                          mkarg("--quiet")),
                     NULL);
}

TEST_CASE(separate_hosts_unicast_end_to_end)
{
  range_t r;
  range_up(&r, "fpa", 5, false);
  start_predictor(&r, 1, "0", "predictor");
  start_monitor(&r, 2, "0", "safety_monitor");
  start_route(&r, 3, "1");
  range_enter(&r, 5, "monitor");
  observer(false);
  CHECK(wait_pipelines(0, 20.0)); /* the plan, across the bridge */
  double t0 = fp_mono_s();
  start_sim(&r, 4, "simulator", "10", "");
  static tally_t seen;
  bool tracked = false, all = false;
  while (fp_mono_s() - t0 < 30.0 && !all) {
    take_pipelines();
    count_outputs(&seen);
    tracked = pipe_[0].track_seq > 0 && pipe_[0].deployment_seq > 0;
    all = tracked && tally_of(&seen, "heli-1")->adv_data && tally_of(&seen, "heli-2")->adv_data &&
          tally_of(&seen, "sar-1")->adv_data && tally_of(&seen, "sar-1")->routes_ok;
    dds_sleepfor(DDS_MSECS(50));
  }
  int adv_ok[3] = { tally_of(&seen, "heli-1")->adv_data, tally_of(&seen, "heli-2")->adv_data,
                    tally_of(&seen, "sar-1")->adv_data };
  bool route_ok = tally_of(&seen, "sar-1")->routes_ok > 0;
  printf("across 5 hosts: tracked capsule pipeline %d (track seq %u), advisories with data "
         "%d/%d/%d, sar-1 route %d, after %.1f s\n", tracked, pipe_[0].track_seq, adv_ok[0],
         adv_ok[1], adv_ok[2], route_ok, fp_mono_s() - t0);
  CHECK(tracked);
  CHECK(adv_ok[0] > 0 && adv_ok[1] > 0 && adv_ok[2] > 0);
  CHECK(route_ok);
  dds_delete(pp);
  range_down(&r);
}

/* Cut the predictor's host off for cut_s, then restore it. */
static void cut_and_restore(const char *tag, double cut_s, const char *figure)
{
  range_t r;
  range_up(&r, tag, 4, false);
  start_predictor(&r, 1, "0", "predictor");
  start_monitor(&r, 2, "0", "safety_monitor");
  start_route(&r, 3, "0.2");
  range_enter(&r, 4, NULL);
  observer(true);
  dds_sleepfor(DDS_MSECS(1000));
  deploy();
  CHECK(wait_pipelines(1, 20.0));
  static adv_log_t log;
  fly(2.0, &log);
  int before = log.n;
  CHECK(before > 5 && is_safe(log.v[log.n - 1]));
  double t_cut = fp_mono_s();
  range_link(&r, 1, false);
  fly(cut_s, &log);
  double t_up = fp_mono_s();
  range_link(&r, 1, true);
  int cut_end = log.n;
  fly(8.0, &log);
  /* while cut: once the lease is over, only "no data", and plenty of it */
  double first_nodata = NAN, recovered = NAN;
  int in_window = 0, safe_in_window = 0;
  for (int i = before; i < log.n; i++) {
    if (isnan(first_nodata) && log.v[i] == fp_NO_DATA)
      first_nodata = log.t[i];
    if (i < cut_end && log.t[i] > t_cut + CUT_SETTLED_S) {
      in_window++;
      safe_in_window += log.v[i] != fp_NO_DATA;
    }
    if (i >= cut_end && isnan(recovered) && is_safe(log.v[i]))
      recovered = log.t[i];
  }
  printf("%.0f s cut: no data %.2f s after the cut; %d advisories while cut, %d not \"no "
         "data\"; safe again %.2f s after the link returned\n", cut_s, first_nodata - t_cut,
         in_window, safe_in_window, recovered - t_up);
  printf("FIGURE no_data_after_cut_s %.3f\nFIGURE %s %.3f\n", first_nodata - t_cut, figure,
         recovered - t_up);
  /* advisories at about 9 Hz while cut: at least a third of them */
  CHECK(in_window >= (int)((cut_s - CUT_SETTLED_S) * 3.0) && safe_in_window == 0);
  CHECK(first_nodata - t_cut < NO_DATA_MAX_S);
  CHECK(!isnan(recovered) && recovered - t_up < 6.0);
  CHECK(is_safe(log.v[log.n - 1]));
  /* the route planner said "no data" too while cut, and routes again now */
  fp_RouteRequest q = { "far", 1, itest_clock_now() };
  CHECK(dds_write(wr_req, &q) == 0);
  bool route_ok = false;
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 5.0 && !route_ok) {
    void *ptrs[16] = { NULL };
    dds_sample_info_t info[16];
    int n = dds_take(rd_route, ptrs, info, 16, 16);
    for (int i = 0; i < n; i++) {
      const fp_SearchRoute *rt = ptrs[i];
      if (info[i].valid_data && strcmp(rt->helicopter_id, "far") == 0 &&
          rt->status == fp_ROUTE_OK && rt->t_utc_s >= q.t_utc_s)
        route_ok = true;
    }
    if (n > 0)
      dds_return_loan(rd_route, ptrs, n);
    dds_sleepfor(DDS_MSECS(20));
  }
  CHECK(route_ok);
  dds_delete(pp);
  range_down(&r);
}

/* 3 s: past the 1 s liveliness lease, within the 5 s participant lease
 * (still matched: the republished pipelines bring the liveliness back) */
TEST_CASE(short_cut_says_no_data_then_recovers)
{
  cut_and_restore("fpb", 3.0, "recovery_after_short_cut_s");
}

/* 8 s: past the participant lease too (unmatched, then rediscovered) */
TEST_CASE(long_cut_says_no_data_then_recovers)
{
  cut_and_restore("fpf", 8.0, "recovery_after_long_cut_s");
}

/* Tracks of the capsule at 5 Hz down its expected trajectory, from the
 * plan's levels: every one makes both predictors recompute. */
static int track_level = -1;
static uint32_t track_seq;

static void track_once(void)
{
  const fp_FlightPipeline *c = &pipe_[0];
  if (track_level < 0)
    track_level = (int)c->levels._length - 10;
  if (track_level < 25)
    return;
  const fp_PipelineLevel *l = &c->levels._buffer[track_level];
  const fp_PipelineLevel *b = &c->levels._buffer[track_level - 1];
  fp_BodyTrack t;
  memset(&t, 0, sizeof t);
  snprintf(t.body, sizeof t.body, "capsule");
  t.seq = ++track_seq;
  t.t_utc_s = origin_utc + l->expected_time_s;
  itest_point(c->origin_latitude_deg, c->origin_longitude_deg, c->origin_altitude_m, l->east_m,
              l->north_m, l->h_agl_m, &t.latitude_deg, &t.longitude_deg, &t.altitude_m);
  t.vel_up_mps = -(l->h_agl_m - b->h_agl_m) / (b->expected_time_s - l->expected_time_s);
  t.pos_sigma_m = 30.0;
  t.vel_sigma_mps = 1.0;
  snprintf(t.source, sizeof t.source, "test");
  dds_write(wr_track, &t);
  track_level--;
}

/* Advisories from index `from` on: how many said "no data", the longest gap
 * (from t_start), and when the first not from writer `old` arrived. */
static void adv_since(const adv_log_t *log, int from, double t_start, dds_instance_handle_t old,
                      int *nodata, double *gap, double *first_other)
{
  *nodata = 0;
  *gap = 0.0;
  *first_other = NAN;
  for (int i = from; i < log->n; i++) {
    *nodata += log->v[i] == fp_NO_DATA;
    *gap = fmax(*gap, log->t[i] - (i > from ? log->t[i - 1] : t_start));
    if (isnan(*first_other) && log->writer[i] != old)
      *first_other = log->t[i];
  }
}

/* Primaries (ownership strength 20) and standbys (10) on hosts of their own:
 * the predictor on 1 and 2, the safety monitor on 3 and 4, with `routes` the
 * route planner on 5 and 6; the test on the next host, deployed and
 * tracking until a tracked pipeline arrived (2 s at least, longer on a busy
 * sanitizer build, at most TRACKED_MAX_S).  The primaries' pids (route 0
 * without `routes`). */
typedef struct primaries {
  pid_t pred, mon, route;
} primaries_t;

static primaries_t failover_range_up(range_t *r, const char *tag, bool routes, adv_log_t *log)
{
  int test_host = routes ? 7 : 5;
  range_up(r, tag, test_host, false);
  primaries_t a = { 0, 0, 0 };
  a.pred = start_predictor(r, 1, "20", "predictor-a");
  start_predictor(r, 2, "10", "predictor-b");
  a.mon = start_monitor(r, 3, "20", "safety_monitor-a");
  start_monitor(r, 4, "10", "safety_monitor-b");
  if (routes) {
    a.route = start_route_as(r, 5, "0.2", "20", "route_planner-a");
    start_route_as(r, 6, "0.2", "10", "route_planner-b");
  }
  range_enter(r, test_host, NULL);
  observer(true);
  dds_sleepfor(DDS_MSECS(1500));
  deploy();
  CHECK(wait_pipelines(1, 20.0));
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 2.0 ||
         (pipe_[0].track_seq == 0 && fp_mono_s() - t0 < TRACKED_MAX_S)) {
    track_once();
    fly(0.2, log);
  }
  CHECK(pipe_[0].track_seq > 0);
  return a;
}

/* After the primary predictor stopped working at t_stop: tracks at 5 Hz,
 * flying, until the pipelines come from another writer than `primary` (at
 * most 5 s), then 1 s more.  When they first did (fp_mono_s()), or NaN. */
static double standby_pipelines_at(dds_instance_handle_t primary, double t_stop, adv_log_t *log)
{
  double t_fo = NAN;
  while (fp_mono_s() - t_stop < 5.0 && isnan(t_fo)) {
    track_once();
    double t1 = fp_mono_s();
    while (fp_mono_s() - t1 < 0.2 && isnan(t_fo)) {
      fly(0.02, log);
      if (pipe_writer[0] != primary)
        t_fo = fp_mono_s();
    }
  }
  fly(1.0, log);
  return t_fo;
}

TEST_CASE(killed_primaries_fail_over_within_the_lease)
{
  range_t r;
  static adv_log_t log;
  primaries_t a = failover_range_up(&r, "fpc", true, &log);
  /* the primary predictor's pipelines are the ones delivered */
  dds_instance_handle_t primary = pipe_writer[0];
  int before = log.n;
  double t_kill = fp_mono_s();
  itest_stop(a.pred, SIGKILL);
  double t_fo = standby_pipelines_at(primary, t_kill, &log);
  /* advisories went on, never "no data", never a gap */
  int nodata;
  double gap, unused;
  adv_since(&log, before, t_kill, 0, &nodata, &gap, &unused);
  printf("predictor failover: the standby's pipelines arrive %.2f s after SIGKILL of the "
         "primary; advisories %d, none \"no data\": %d, longest gap %.2f s\n", t_fo - t_kill,
         log.n - before, nodata == 0, gap);
  printf("FIGURE predictor_failover_s %.3f\n", t_fo - t_kill);
  CHECK(!isnan(t_fo) && t_fo - t_kill < TAKEOVER_MAX_S);
  CHECK(nodata == 0 && gap < 0.5);
  /* then the primary safety monitor */
  dds_instance_handle_t mon_primary = log.writer[log.n - 1];
  before = log.n;
  double t_kill2 = fp_mono_s();
  itest_stop(a.mon, SIGKILL);
  fly(TAKEOVER_MAX_S + 0.5, &log);
  double first_b;
  adv_since(&log, before, t_kill2, mon_primary, &nodata, &gap, &first_b);
  printf("safety monitor failover: the standby's advisories arrive %.2f s after SIGKILL; "
         "longest gap %.2f s, \"no data\" %d\n", first_b - t_kill2, gap, nodata);
  printf("FIGURE monitor_failover_s %.3f\n", first_b - t_kill2);
  CHECK(!isnan(first_b) && first_b - t_kill2 < TAKEOVER_MAX_S);
  CHECK(gap < TAKEOVER_MAX_S && nodata == 0);
  /* and the primary route planner */
  static route_log_t routes;
  take_routes(&routes); /* everything since the start (plans: "no data") */
  memset(&routes, 0, sizeof routes);
  for (int i = 0; i < 10; i++) {
    fly(0.1, &log);
    take_routes(&routes);
  }
  CHECK(routes.n >= 3 && routes.no_data == 0);
  dds_instance_handle_t route_primary = routes.writer[routes.n - 1];
  int rbefore = routes.n;
  double t_kill3 = fp_mono_s();
  itest_stop(a.route, SIGKILL);
  double t_end = fp_mono_s();
  while (fp_mono_s() - t_end < TAKEOVER_MAX_S + 0.5) {
    fly(0.1, &log);
    take_routes(&routes);
  }
  double first_rb = NAN;
  for (int i = rbefore; i < routes.n && isnan(first_rb); i++)
    if (routes.writer[i] != route_primary)
      first_rb = routes.t[i];
  printf("route planner failover: the standby's routes arrive %.2f s after SIGKILL; %d routes, "
         "\"no data\" %d\n", first_rb - t_kill3, routes.n - rbefore, routes.no_data);
  printf("FIGURE route_failover_s %.3f\n", first_rb - t_kill3);
  CHECK(!isnan(first_rb) && first_rb - t_kill3 < TAKEOVER_MAX_S);
  CHECK(routes.no_data == 0);
  dds_delete(pp);
  range_down(&r);
}

/*
 * The primary predictor, then the primary safety monitor, stop working
 * without dying: SIGSTOP (hang = false), or the main thread parked by the
 * test-only hook while the process's DDS threads run on (hang = true).
 */
static void stalled_primaries_fail_over(const char *tag, bool hang)
{
  const char *how = hang ? "hang" : "stop";
  int sig = hang ? SIGUSR1 : SIGSTOP;
  if (hang)
    CHECK(setenv("FP_TEST_HOOKS", "1", 1) == 0); /* every process started from here */
  range_t r;
  static adv_log_t log;
  primaries_t a = failover_range_up(&r, tag, false, &log);
  dds_instance_handle_t primary = pipe_writer[0];
  CHECK(log.n > 5);
  /* the predictor */
  int before = log.n;
  double t_stall = fp_mono_s();
  CHECK(kill(a.pred, sig) == 0);
  double t_fo = standby_pipelines_at(primary, t_stall, &log);
  int nodata;
  double gap, unused;
  adv_since(&log, before, t_stall, 0, &nodata, &gap, &unused);
  printf("predictor %s: the standby's pipelines arrive %.2f s after the primary stopped "
         "working (%s); advisories %d, \"no data\" %d, longest gap %.2f s\n", how,
         t_fo - t_stall, hang ? "main thread parked, DDS threads running" : "SIGSTOP",
         log.n - before, nodata, gap);
  printf("FIGURE predictor_failover_%s_s %.3f\n", how, t_fo - t_stall);
  CHECK(!isnan(t_fo) && t_fo - t_stall < TAKEOVER_MAX_S);
  CHECK(nodata == 0 && gap < 0.5);
  CHECK(kill(a.pred, 0) == 0); /* still there: stopped or hung, not dead */
  /* the safety monitor */
  dds_instance_handle_t mon_primary = log.writer[log.n - 1];
  before = log.n;
  double t_stall2 = fp_mono_s();
  CHECK(kill(a.mon, sig) == 0);
  fly(TAKEOVER_MAX_S + 0.5, &log);
  double first_b;
  adv_since(&log, before, t_stall2, mon_primary, &nodata, &gap, &first_b);
  printf("safety monitor %s: the standby's advisories arrive %.2f s after the primary stopped "
         "working; longest gap %.2f s, \"no data\" %d\n", how, first_b - t_stall2, gap, nodata);
  printf("FIGURE monitor_failover_%s_s %.3f\n", how, first_b - t_stall2);
  CHECK(!isnan(first_b) && first_b - t_stall2 < TAKEOVER_MAX_S);
  CHECK(gap < TAKEOVER_MAX_S && nodata == 0);
  CHECK(kill(a.mon, 0) == 0);
  dds_delete(pp);
  range_down(&r);
}

TEST_CASE(stopped_primaries_fail_over_within_the_lease)
{
  stalled_primaries_fail_over("fpg", false);
}

TEST_CASE(hung_primaries_fail_over_within_the_lease)
{
  stalled_primaries_fail_over("fph", true);
}

TEST_CASE(restarted_predictor_republishes)
{
  range_t r;
  range_up(&r, "fpd", 3, false);
  pid_t pred = start_predictor(&r, 1, "0", "predictor");
  start_monitor(&r, 2, "0", "safety_monitor");
  range_enter(&r, 3, NULL);
  observer(true);
  dds_sleepfor(DDS_MSECS(1000));
  deploy();
  CHECK(wait_pipelines(1, 20.0));
  static adv_log_t log;
  fly(1.5, &log);
  CHECK(log.n > 5 && is_safe(log.v[log.n - 1]));
  itest_stop(pred, SIGKILL);
  fly(2.5, &log);
  CHECK(log.v[log.n - 1] == fp_NO_DATA);
  memset(pipe_, 0, sizeof pipe_);
  int mark = log.n;
  double t_restart = fp_mono_s();
  start_predictor(&r, 1, "0", "predictor");
  fly(6.0, &log);
  double recovered = NAN;
  for (int i = mark; i < log.n && isnan(recovered); i++)
    if (is_safe(log.v[i]))
      recovered = log.t[i];
  printf("restart: safe again %.2f s after the predictor was restarted; its pipelines carry "
         "deployment seq %u\n", recovered - t_restart, pipe_[0].deployment_seq);
  printf("FIGURE restart_recovery_s %.3f\n", recovered - t_restart);
  CHECK(!isnan(recovered) && recovered - t_restart < 8.0);
  CHECK(pipe_[0].deployment_seq == 1); /* the event again, from transient-local history */
  dds_delete(pp);
  range_down(&r);
}

/* Count the NodeStatus samples with health "FORGED-ok" not read before:
 * accepted (their node name is their writer's) and rejected.  They are
 * read, not taken: itest_status_count reads the others later. */
static void forged_statuses(int *accepted, int *rejected)
{
  void *ptrs[16] = { NULL };
  dds_sample_info_t info[16];
  int n;
  while ((n = dds_read_mask(rd_stat, ptrs, info, 16, 16, DDS_NOT_READ_SAMPLE_STATE)) > 0) {
    for (int i = 0; i < n; i++) {
      const fp_NodeStatus *s = ptrs[i];
      char why[200];
      if (!info[i].valid_data || strcmp(s->health, "FORGED-ok") != 0)
        continue;
      if (fpn_status_forged(rd_stat, &info[i], s, why, sizeof why))
        ++*rejected;
      else
        ++*accepted;
    }
    dds_return_loan(rd_stat, ptrs, n);
  }
}

TEST_CASE(security_keeps_out_the_unauthorised)
{
  range_t r;
  range_up(&r, "fpe", 5, true);
  start_predictor(&r, 1, "0", "predictor");
  start_monitor(&r, 2, "0", "safety_monitor");
  start_route(&r, 2, "1");
  range_enter(&r, 5, "monitor");
  observer(false);
  CHECK(wait_pipelines(0, 20.0));
  start_sim(&r, 3, "simulator", "12", "");
  /* intruders on host 4: no certificate at all ... */
  char mon_out[256], forge_out[256];
  snprintf(mon_out, sizeof mon_out, "%s/intruder-monitor.log", r.dir);
  snprintf(forge_out, sizeof forge_out, "%s/forge-valid-cert.log", r.dir);
  pid_t spy = range_spawn(&r, 4, NULL,
                          ARGV(mkarg(MONITOR_EXE), mkarg("--domain"), mkarg(DOMAIN_S),
                               mkarg("--duration"), mkarg("8")),
                          mon_out);
  start_sim(&r, 4, NULL, "8", "intruder-");
  pid_t forge_plain = range_spawn(&r, 4, NULL,
                                  ARGV(mkarg(FORGE_EXE), mkarg(DOMAIN_S), mkarg("6")), NULL);
  /* ... and a valid certificate (the simulator's) without permission to
   * publish pipelines */
  pid_t forge_cert = range_spawn(&r, 4, "simulator",
                                 ARGV(mkarg(FORGE_EXE), mkarg(DOMAIN_S), mkarg("6")), forge_out);
  /* ... and an authorised identity (the route planner's) reporting as the
   * predictor; an authorised monitor watching NodeStatus */
  char forge_st_out[256], watch_out[256];
  snprintf(forge_st_out, sizeof forge_st_out, "%s/forge-status.log", r.dir);
  snprintf(watch_out, sizeof watch_out, "%s/status-monitor.log", r.dir);
  pid_t watch = range_spawn(&r, 4, "monitor",
                            ARGV(mkarg(MONITOR_EXE), mkarg("--domain"), mkarg(DOMAIN_S),
                                 mkarg("--duration"), mkarg("9"), mkarg("--topics"),
                                 mkarg("NodeStatus")),
                            watch_out);
  dds_sleepfor(DDS_MSECS(1500)); /* the monitor has matched before the forger writes */
  pid_t forge_st = range_spawn(&r, 4, "route_planner",
                               ARGV(mkarg(FORGE_EXE), mkarg(DOMAIN_S), mkarg("5"),
                                    mkarg("status"), mkarg("route_planner")),
                               forge_st_out);
  int st_cert = itest_stop(forge_cert, 0);
  static tally_t seen;
  bool tracked = false;
  int forged_ok = 0, forged_rejected = 0;
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 12.0) {
    take_pipelines();
    count_outputs(&seen);
    forged_statuses(&forged_ok, &forged_rejected);
    tracked = tracked || pipe_[0].track_seq > 0;
    dds_sleepfor(DDS_MSECS(50));
  }
  int with_data = 0, intruder = 0, routes = 0;
  for (int k = 0; k < seen.n; k++) {
    if (strncmp(seen.h[k].id, "intruder-", 9) == 0) {
      intruder += seen.h[k].adv + seen.h[k].routes;
    } else {
      with_data += seen.h[k].adv_data;
      routes += seen.h[k].routes_ok;
    }
  }
  int st_spy = itest_stop(spy, 0);
  int st_plain = itest_stop(forge_plain, 0);
  int st_fst = itest_stop(forge_st, 0);
  int st_watch = itest_stop(watch, 0);
  forged_statuses(&forged_ok, &forged_rejected);
  /* the monitor printed real statuses, never a forged one as a status, and
   * said REJECTED for those written under another's name */
  int shown = 0, shown_forged = 0, shown_rejected = 0;
  FILE *w = fopen(watch_out, "r");
  char wl[512];
  while (w && fgets(wl, sizeof wl, w)) {
    bool status = strncmp(wl, "NodeStatus ", 11) == 0, rej = strstr(wl, "REJECTED") != NULL;
    shown += status && !rej;
    shown_forged += status && !rej && strstr(wl, "FORGED") != NULL;
    shown_rejected += status && rej && strstr(wl, "FORGED-ok") != NULL;
  }
  if (w)
    fclose(w);
  printf("status as oneself: forger with the route planner's identity exited %d (3: refused in "
         "the predictor's partition); in its own partition as 'predictor': %d rejected, %d "
         "accepted by the observer; the monitor showed %d statuses, %d forged, %d marked "
         "REJECTED\n", WIFEXITED(st_fst) ? WEXITSTATUS(st_fst) : -1, forged_rejected, forged_ok,
         shown, shown_forged, shown_rejected);
  CHECK(WIFEXITED(st_fst) && WEXITSTATUS(st_fst) == 3); /* refused as the predictor */
  CHECK(forged_ok == 0 && forged_rejected > 0);        /* its own partition: rejected */
  CHECK(WIFEXITED(st_watch) && shown > 0 && shown_forged == 0 && shown_rejected > 0);
  FILE *f = fopen(mon_out, "r");
  int spied = 0;
  char line[512];
  /* what only the secured processes publish (the spy does see its fellow
   * intruders: the uncertified simulator and forger) */
  while (f && fgets(line, sizeof line, f))
    spied += (strncmp(line, "FlightPipeline", 14) == 0 && strstr(line, " N=100 ")) ||
             strncmp(line, "SafetyAdvisory", 14) == 0 || strncmp(line, "NodeStatus", 10) == 0;
  if (f)
    fclose(f);
  uint64_t invalid = itest_status_count(rd_stat, "safety_monitor", "pipeline_invalid");
  printf("security: tracked pipeline %d, advisories with data %d, routes %d; the uncertified monitor "
         "printed %d samples, %d intruder advisories, forged pipelines seen %d; forger with a "
         "valid certificate exited %d (3: refused), the uncertified one %d; monitor "
         "pipeline_invalid %llu\n", tracked, with_data, routes, spied, intruder, forged_seen,
         WIFEXITED(st_cert) ? WEXITSTATUS(st_cert) : -1,
         WIFEXITED(st_plain) ? WEXITSTATUS(st_plain) : -1, (unsigned long long)invalid);
  CHECK(tracked && with_data > 0 && routes > 0);      /* authorised processes work */
  CHECK(WIFEXITED(st_spy) && spied == 0);             /* no certificate: sees nothing */
  CHECK(intruder == 0);                               /* ... and injects nothing */
  CHECK(WIFEXITED(st_plain) && WEXITSTATUS(st_plain) == 0 && forged_seen == 0);
  CHECK(WIFEXITED(st_cert) && WEXITSTATUS(st_cert) == 3); /* no permission: refused */
  CHECK(invalid == 0); /* nothing forged even reached the monitor's validation */
  dds_delete(pp);
  range_down(&r);
}
