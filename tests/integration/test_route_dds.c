/*
 * The route planner with the predictor and the telemetry simulator as real
 * processes on a DDS domain of the test process's own (itest_domain();
 * loopback): after a simulated recovery,
 * a helicopter outside every pipeline gets a route, and the route is checked
 * here against the pipelines the test itself received, by sampling the
 * flight: it starts on the outer boundary of the union at the working
 * altitude, ends at the capsule's expected landing point, leaves no earlier
 * than the capsule's safe time and is never inside a body's pipeline before
 * that body's safe time (transit included).  The safety monitor on the same
 * pipelines: a helicopter flown into the capsule's pipeline before its safe
 * time is at risk with an escape heading away from it, after the safe time
 * safe by time.  A request without a helicopter
 * state is answered; a bad request is rejected and counted; when the
 * predictor dies, the answer is "no data", never a route.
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
#include "route/route.h"

#define NB 3

static const char *names[NB] = { "capsule", "cover", "drogue" };

typedef struct circle {
  double e, n, r, safe;
} circle_t;

static dds_entity_t pp, rd_pipe, rd_route, rd_stat, rd_adv, wr_heli, wr_req;

/* pp on domain with the readers and the writer every case uses (the
 * callers check them; a case makes its own others). */
static void open_entities(int domain)
{
  pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, 0);
  rd_route = fpn_reader(pp, FPN_T_ROUTE, 0);
  rd_adv = fpn_reader(pp, FPN_T_ADVISORY, 0);
  wr_heli = fpn_writer(pp, FPN_T_HELICOPTER, 0, 0);
}

typedef struct keep_ctx {
  fp_FlightPipeline *keep;
  fp_PipelineLevel (*lv)[512];
  itest_settle_t *settle;
} keep_ctx_t;

static bool see_pipeline(void *ctx, const void *sample)
{
  keep_ctx_t *c = ctx;
  const fp_FlightPipeline *p = sample;
  itest_settle_see(c->settle, p->body, p->seq);
  for (int k = 0; k < NB; k++)
    if (strcmp(p->body, names[k]) == 0 && p->status == fp_PIPELINE_OK)
      itest_keep_pipeline(&c->keep[k], c->lv[k], p);
  return false;
}

/* The newest pipeline per body, every sample also told to `settle`; true
 * once all have one from a deployment. */
static bool take_pipelines(fp_FlightPipeline *keep, fp_PipelineLevel lv[NB][512],
                           itest_settle_t *settle)
{
  keep_ctx_t c = { keep, lv, settle };
  (void)fpn_take_each(rd_pipe, see_pipeline, &c, NULL);
  for (int k = 0; k < NB; k++)
    if (keep[k].deployment_seq == 0)
      return false;
  return true;
}

/* The newest route for id answering a sample or request at min_t_utc_s or
 * later (the planner's seq counts its own publications, as the monitor's). */
typedef struct route_wait {
  const char *id;
  double min_t_utc_s;
  fp_SearchRoute *out;
} route_wait_t;

static bool route_answers(void *ctx, const void *sample)
{
  const route_wait_t *w = ctx;
  const fp_SearchRoute *r = sample;
  if (strcmp(r->helicopter_id, w->id) != 0 || r->t_utc_s < w->min_t_utc_s)
    return false;
  *w->out = *r;
  return true;
}

static bool route_for(const char *id, double min_t_utc_s, fp_SearchRoute *out, double timeout)
{
  route_wait_t w = { id, min_t_utc_s, out };
  return fpn_take_until(rd_route, route_answers, &w, timeout, 0.01);
}

/* Every route seen while the pipelines change: which helicopter sample it
 * answers, and its status. */
typedef struct answer {
  char id[33];
  double t;
  fp_RouteStatus status;
} answer_t;
static answer_t answers[8192];
static size_t n_answers;

static bool see_answer(void *ctx, const void *sample)
{
  (void)ctx;
  const fp_SearchRoute *r = sample;
  if (n_answers == sizeof answers / sizeof answers[0])
    return false;
  answer_t *a = &answers[n_answers++];
  snprintf(a->id, sizeof a->id, "%s", r->helicopter_id);
  a->t = r->t_utc_s;
  a->status = r->status;
  return true;
}

static void take_answers(dds_entity_t rd)
{
  (void)fpn_take_each(rd, see_answer, NULL, NULL);
}

/* The route planner's count of reject `reason`. */
static uint64_t rejected(const char *reason)
{
  return itest_status_count(rd_stat, "route_planner", reason);
}

/* Sample the straight leg a -> b flown from t0 at v: never inside circle k
 * before its safe time (allowing `tol` m at the leg's end, where a start
 * point lies on a boundary). */
static void check_leg(const char *what, double ae, double an, double be, double bn, double t0,
                      double v, const circle_t *c, int k0, double tol)
{
  double len = hypot(be - ae, bn - an);
  for (double s = 0.0; s <= len; s += 5.0) {
    double e = ae + (be - ae) * s / len, n = an + (bn - an) * s / len, t = t0 + s / v;
    for (int k = k0; k < NB; k++) {
      double d = hypot(e - c[k].e, n - c[k].n);
      if (d < c[k].r - tol && t < c[k].safe - 1e-6) {
        harness_fail(__FILE__, __LINE__, "%s: %.0f m along, at %.1f s, %.0f m inside %s's "
                     "pipeline before its safe time %.1f s", what, s, t, c[k].r - d, names[k],
                     c[k].safe);
        return;
      }
    }
  }
}

TEST_CASE(routes_keep_the_rules_and_say_no_data_without_a_predictor)
{
  itest_loopback();
  int domain = itest_domain();
  char *dom = itest_domain_arg();
  char *clk = itest_clock_arg();
  static char p0[] = PREDICTOR_EXE, p1[] = "run", p2[] = "--domain", p4[] = "--lease",
              p5[] = "0.5", p6[] = "--samples", p7[] = "200", c0[] = "--clock";
  char *pargv[] = { p0, p1, p2, dom, p4, p5, p6, p7, c0, clk, NULL };
  static char r0[] = ROUTE_EXE, r1[] = "--domain", r3[] = "--max-age", r4[] = "3600",
              r5[] = "--status-period", r6[] = "0.2";
  char *rargv[] = { r0, r1, dom, r3, r4, r5, r6, c0, clk, NULL };
  static char s0[] = SIM_EXE, s1[] = "--domain", s5[] = "--duration", s6[] = "4",
              s7[] = "--quiet";
  char *sargv[] = { s0, s1, dom, c0, clk, s5, s6, s7, NULL };
  static char m0[] = SAFETY_EXE, m1[] = "--domain", m3[] = "--max-age", m4[] = "3600";
  char *margv[] = { m0, m1, dom, m3, m4, c0, clk, NULL };
  pid_t pred = itest_spawn(pargv, NULL), route = itest_spawn(rargv, NULL);
  pid_t safe = itest_spawn(margv, NULL);
  open_entities(domain);
  CHECK(pp > 0);
  rd_stat = fpn_reader(pp, FPN_T_STATUS, 0);
  wr_req = fpn_writer(pp, FPN_T_ROUTE_REQUEST, 0, 0);
  /* every route while the simulator runs (keep-all: none overwritten) */
  dds_entity_t rd_every = fpn_reader(pp, FPN_T_ROUTE, -1);
  CHECK(rd_pipe > 0 && rd_route > 0 && rd_stat > 0 && wr_heli > 0 && wr_req > 0 &&
        rd_every > 0);
  dds_sleepfor(DDS_MSECS(500));
  pid_t sim = itest_spawn(sargv, NULL);
  int status = -1;
  n_answers = 0;
  while (waitpid(sim, &status, WNOHANG) == 0) {
    take_answers(rd_every);
    dds_sleepfor(DDS_MSECS(10));
  }
  take_answers(rd_every);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  /* Issue 19: each helicopter sample is answered once, while the pipelines
   * of the three bodies arrive one after another (the planner used to
   * re-answer the last sample on each: ROUTE and NO ROUTE for one sample).
   * The one exception is the withdrawal when the predictor's liveliness is
   * lost (a busy machine can miss the 0.5 s lease): "no data" for the
   * sample answered last.  How many had a route depends on the machine's
   * speed: a figure. */
  size_t twice = 0, both = 0, routed = 0, withdrawn = 0;
  for (size_t i = 0; i < n_answers; i++) {
    routed += answers[i].status == fp_ROUTE_OK;
    for (size_t j = i + 1; j < n_answers; j++)
      if (answers[j].t == answers[i].t && strcmp(answers[j].id, answers[i].id) == 0) {
        if (answers[j].status == fp_ROUTE_NO_DATA) {
          withdrawn++;
          continue;
        }
        twice++;
        both += (answers[i].status == fp_ROUTE_OK && answers[j].status == fp_ROUTE_NONE) ||
                (answers[i].status == fp_ROUTE_NONE && answers[j].status == fp_ROUTE_OK);
      }
  }
  printf("FIGURE routes_during_the_recovery %zu (%zu with a route), samples answered twice "
         "%zu (and %zu withdrawn: no data), ROUTE and NO ROUTE for one sample %zu\n",
         n_answers, routed, twice, withdrawn, both);
  CHECK(n_answers > 20);
  CHECK(twice == 0 && both == 0);
  dds_delete(rd_every);

  /* The pipelines once they stop changing (the simulator has finished):
   * no new computation (seq) for 2 s and every body republished since, so
   * the route planner and the safety monitor hold these same pipelines.
   * 60 s only bounds a predictor that never settles. */
  static fp_FlightPipeline keep[NB];
  static fp_PipelineLevel lv[NB][512];
  itest_settle_t settle;
  itest_settle_init(&settle);
  bool settled = false;
  double t0 = fp_mono_s();
  while (!settled && fp_mono_s() - t0 < 60.0) {
    bool all = take_pipelines(keep, lv, &settle);
    settled = all && itest_settled(&settle, NB, 2.0);
    if (!settled)
      dds_sleepfor(DDS_MSECS(50));
  }
  printf("FIGURE pipelines_settled_after_simulator_s %.3f\n", fp_mono_s() - t0);
  CHECK(settled);
  CHECK(keep[0].deployment_seq > 0 && keep[1].deployment_seq > 0 && keep[2].deployment_seq > 0);
  circle_t c[NB];
  for (int k = 0; k < NB; k++) {
    c[k].r = NAN;
    for (uint32_t j = 0; j < keep[k].levels._length; j++)
      if (keep[k].levels._buffer[j].h_agl_m == 2000.0) {
        const fp_PipelineLevel *l = &keep[k].levels._buffer[j];
        c[k] = (circle_t){ l->east_m, l->north_m, l->radius_m, l->safe_time_s };
      }
    printf("%s at 2 km: (%.0f, %.0f) m, radius %.0f m, safe %.0f s\n", names[k], c[k].e,
           c[k].n, c[k].r, c[k].safe);
    CHECK(!isnan(c[k].r));
  }
  const fp_FlightPipeline *cap = &keep[0];
  double origin = cap->t_origin_utc_s;
  /* 40 km west of the landing point at 2 km, outside every pipeline, at the
   * simulator's message time (x20 since the deployment) */
  double now = itest_clock_now();
  double he = cap->expected_landing_east_m - 40000.0, hn = cap->expected_landing_north_m;
  fp_HelicopterState h = { "far-west", 1, now, 0, 0, 0, 0, 0, 0 };
  itest_point(cap->origin_latitude_deg, cap->origin_longitude_deg, cap->origin_altitude_m, he,
              hn, 2000.0, &h.latitude_deg, &h.longitude_deg, &h.altitude_m);
  CHECK(dds_write(wr_heli, &h) == 0);
  fp_SearchRoute r;
  CHECK(route_for("far-west", h.t_utc_s, &r, 30.0));
  printf("far-west: status %d, %s\n", r.status, r.status_text);
  CHECK(r.status == fp_ROUTE_OK && r.from_helicopter && r.route.valid);
  if (r.status == fp_ROUTE_OK) {
    double v = r.speed_mps;
    CHECK_NEAR(v, 260.0 / 3.6, 1e-9, "the mission's 260 km/h");
    CHECK_NEAR(r.landing_east_m, cap->expected_landing_east_m, 1e-6, "to the expected landing");
    CHECK_NEAR(r.landing_north_m, cap->expected_landing_north_m, 1e-6, "to the expected landing");
    double se = r.route.start_east_m, sn = r.route.start_north_m;
    /* on the outer boundary of the union grown by the route's margin:
     * clear of every circle by it, on one (the safety monitor calls the
     * boundary itself "inside") */
    double on = INFINITY;
    for (int k = 0; k < NB; k++) {
      double d = hypot(se - c[k].e, sn - c[k].n);
      CHECK(d >= c[k].r + ROUTE_MARGIN_M - 1e-3);
      on = fmin(on, fabs(d - c[k].r - ROUTE_MARGIN_M));
    }
    printf("start %.3f m off the grown boundary of the nearest circle\n", on);
    CHECK(on < 5.0); /* the band of 1 m either side moves a centre by up to about 2 m */
    double dist = hypot(se - r.landing_east_m, sn - r.landing_north_m);
    CHECK_NEAR(r.route.distance_m, dist, 1e-6, "distance of the straight leg");
    CHECK_NEAR(r.route.arrive_time_s - r.route.depart_time_s, dist / v, 1e-6,
               "flight time at the speed");
    double brg = fmod(atan2(se - r.landing_east_m, sn - r.landing_north_m) * 57.29577951308232 + 360.0,
                      360.0);
    CHECK_NEAR(r.route.bearing_deg, brg, 1e-6, "bearing of the start from the landing point");
    CHECK(r.route.depart_time_s >= c[0].safe - 1e-9);
    CHECK(r.transit_depart_time_s >= now - origin - 1e-6);
    CHECK_NEAR(r.transit_distance_m, hypot(se - he, sn - hn), 5.0, "transit from the helicopter");
    CHECK(r.transit_depart_time_s + r.transit_time_s <= r.route.depart_time_s + 1e-6);
    check_leg("route", se, sn, r.landing_east_m, r.landing_north_m, r.route.depart_time_s, v,
              c, 1, 0.0);
    check_leg("transit", he, hn, se, sn, r.transit_depart_time_s, v, c, 0, 1.0);
    CHECK(r.due_east.bearing_deg == 90.0);
    CHECK(r.due_east.arrive_time_s >= r.route.arrive_time_s - 1e-6);
    CHECK(isfinite(r.route.risk_printed_m2) && r.route.risk_samples >= 0.0);
    printf("route: start %.1f deg, %.0f m, leave %.0f s, arrive %.0f s; transit %.0f m "
           "from %.0f s; due east arrives %.0f s\n", r.route.bearing_deg, r.route.distance_m,
           r.route.depart_time_s, r.route.arrive_time_s, r.transit_distance_m,
           r.transit_depart_time_s, r.due_east.arrive_time_s);
  }
  /* The safety monitor on the simulated recovery's pipelines: a helicopter
   * flown into the capsule's pipeline at 2 km before its safe time there is
   * at risk and told to fly away (east of the capsule: heading east); after
   * the safe time the capsule is safe by time for it. */
  fp_HelicopterState in = { "into-capsule", 1, origin + 100.0, 0, 0, 0, 0, 0, 0 };
  itest_point(cap->origin_latitude_deg, cap->origin_longitude_deg, cap->origin_altitude_m,
              c[0].e + 0.3 * c[0].r, c[0].n, 2000.0, &in.latitude_deg, &in.longitude_deg,
              &in.altitude_m);
  CHECK(dds_write(wr_heli, &in) == 0);
  fp_SafetyAdvisory adv;
  fp_BodyAdvice advb[8];
  CHECK(itest_advisory(rd_adv, "into-capsule", in.t_utc_s, &adv, advb, 30.0));
  const fp_BodyAdvice *ca = adv.bodies._length ? &adv.bodies._buffer[0] : NULL;
  CHECK(ca && strcmp(ca->body, "capsule") == 0);
  if (ca) {
    printf("into-capsule at 100 s: %s, escape %.1f deg (%s)\n",
           ca->verdict == fp_AT_RISK ? "at risk" : "NOT at risk", ca->escape_heading_deg,
           ca->reason);
    CHECK(adv.overall == fp_AT_RISK && ca->verdict == fp_AT_RISK);
    CHECK_NEAR(ca->escape_heading_deg, 90.0, 3.0, "away from the capsule, which is west");
  }
  in.seq = 2;
  /* The decision looks the pipeline up over a band about 2 km and takes the
   * later safe time of the levels either side (common/src/pipeview.c
   * between()): after the level below's too. */
  double safe_below = c[0].safe;
  for (uint32_t j = 0; j < cap->levels._length; j++)
    if (cap->levels._buffer[j].h_agl_m == 2000.0 - cap->crossing_band_m)
      safe_below = fmax(safe_below, cap->levels._buffer[j].safe_time_s);
  in.t_utc_s = origin + safe_below + 5.0;
  itest_clock_wait(in.t_utc_s); /* samples from the future are rejected */
  CHECK(dds_write(wr_heli, &in) == 0);
  CHECK(itest_advisory(rd_adv, "into-capsule", in.t_utc_s, &adv, advb, 30.0));
  ca = adv.bodies._length ? &adv.bodies._buffer[0] : NULL;
  CHECK(ca && ca->verdict == fp_SAFE_BY_TIME);

  /* A request from a helicopter that has sent no state: the route alone. */
  fp_RouteRequest q = { "asker", 1, now + 1.0 };
  CHECK(dds_write(wr_req, &q) == 0);
  CHECK(route_for("asker", q.t_utc_s, &r, 30.0));
  CHECK(r.status == fp_ROUTE_OK && !r.from_helicopter && isnan(r.transit_distance_m));
  /* A bad request is rejected and counted. */
  fp_RouteRequest bad = { "", 1, now };
  CHECK(dds_write(wr_req, &bad) == 0);
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 15.0 && rejected("request_invalid") < 1)
    dds_sleepfor(DDS_MSECS(50));
  CHECK(rejected("request_invalid") == 1);
  /* The predictor dies: after its lease (0.5 s), no data, never a route.
   * A new request every 0.2 s until the answer says so; how long it took
   * is a figure, 30 s only bounds a planner that never notices. */
  itest_stop(pred, SIGKILL);
  double t_kill = fp_mono_s();
  bool nodata = false;
  while (fp_mono_s() - t_kill < 30.0 && !nodata) {
    q.seq++;
    q.t_utc_s += 1.0;
    CHECK(dds_write(wr_req, &q) == 0);
    nodata = route_for("asker", q.t_utc_s, &r, 0.2) && r.status == fp_ROUTE_NO_DATA;
  }
  printf("FIGURE no_data_route_after_sigkill_s %.3f\n", fp_mono_s() - t_kill);
  CHECK(nodata && !r.route.valid);
  printf("after the predictor's death: %s\n", r.status_text);
  status = itest_stop(route, SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  status = itest_stop(safe, SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  dds_delete(pp);
}

/* Issue 11: the mission states the pipeline definition, and every
 * SafetyAdvisory and SearchRoute says which one it used.  A mission file
 * with decision.pipeline = "containment" (p = 0.97) for all three
 * processes; a helicopter between the capsule's 0.97 upper bound and its
 * envelope at 2 km is safe by distance under it, judged on the upper bound
 * (the envelope would call it at risk: test_safety has that case). */
TEST_CASE(advisory_and_route_carry_the_missions_definition)
{
  itest_loopback();
  const char *dir = itest_tmpdir();
  CHECK(dir != NULL);
  if (!dir)
    return;
  static char cfg[160];
  snprintf(cfg, sizeof cfg, "%s/containment.cfg", dir);
  CHECK(harness_mission_variant("s/pipeline = \"envelope\";/pipeline = \"containment\";/", cfg) ==
        0);
  int domain = itest_domain();
  char *dom = itest_domain_arg();
  char *clk = itest_clock_arg();
  static char p0[] = PREDICTOR_EXE, p1[] = "run", p2[] = "--domain", p4[] = "--samples",
              p5[] = "200", c0[] = "--clock", k0[] = "--config";
  char *pargv[] = { p0, p1, p2, dom, p4, p5, c0, clk, k0, cfg, NULL };
  static char r0[] = ROUTE_EXE, r1[] = "--domain", r3[] = "--max-age", r4[] = "3600";
  char *rargv[] = { r0, r1, dom, r3, r4, c0, clk, k0, cfg, NULL };
  static char m0[] = SAFETY_EXE;
  char *margv[] = { m0, r1, dom, r3, r4, c0, clk, k0, cfg, NULL };
  char route_log[200];
  snprintf(route_log, sizeof route_log, "%s/route.out", dir);
  pid_t pred = itest_spawn(pargv, NULL), route = itest_spawn(rargv, route_log);
  pid_t safe = itest_spawn(margv, NULL);
  open_entities(domain);
  CHECK(pp > 0);
  dds_entity_t wr_dep = fpn_writer(pp, FPN_T_DEPLOYMENT, 0, 0);
  CHECK(rd_pipe > 0 && rd_route > 0 && rd_adv > 0 && wr_heli > 0 && wr_dep > 0);
  dds_sleepfor(DDS_MSECS(500));
  double origin = itest_clock_now() - 100.0;
  fp_DeploymentEvent e = { "change5", 1, /* the built-in mission's key */
                           origin, 42.03, 111.36, 11000.0, 125.0, -80.0, 70.0 };
  CHECK(dds_write(wr_dep, &e) == 0);
  /* the capsule at 2 km: envelope, expected position, the 0.97 entry */
  double env = NAN, hi = NAN, ce = NAN, cn = NAN, safe_s = NAN, olat = NAN, olon = NAN,
         oalt = NAN;
  fp_BoundState hi_state = fp_BOUND_TOO_FEW_SAMPLES;
  double t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 60.0 && isnan(env)) {
    void *ptrs[8] = { NULL };
    dds_sample_info_t info[8];
    int n = dds_take(rd_pipe, ptrs, info, 8, 8);
    for (int i = 0; i < n; i++) {
      const fp_FlightPipeline *p = ptrs[i];
      if (!info[i].valid_data || strcmp(p->body, "capsule") != 0 || p->deployment_seq != 1)
        continue;
      for (uint32_t k = 0; k < p->levels._length; k++) {
        const fp_PipelineLevel *l = &p->levels._buffer[k];
        if (l->h_agl_m != 2000.0 || l->state != fp_LEVEL_REACHED)
          continue;
        for (uint32_t c = 0; c < l->containment._length; c++)
          if (l->containment._buffer[c].probability == 0.97) {
            hi = l->containment._buffer[c].radius_hi_m;
            hi_state = l->containment._buffer[c].hi_state;
          }
        env = l->radius_m;
        ce = l->east_m;
        cn = l->north_m;
        safe_s = l->safe_time_s;
        olat = p->origin_latitude_deg;
        olon = p->origin_longitude_deg;
        oalt = p->origin_altitude_m;
      }
    }
    if (n > 0)
      dds_return_loan(rd_pipe, ptrs, n);
    dds_sleepfor(DDS_MSECS(20));
  }
  printf("capsule at 2 km: envelope %.0f m, 0.97 upper bound %.0f m, safe %.0f s\n", env, hi,
         safe_s);
  CHECK(!isnan(env) && hi_state == fp_BOUND_FORMED && hi > 100.0 && env - hi > 50.0);
  CHECK(safe_s > 150.0);
  /* halfway between the upper bound and the envelope, 100 s after deployment */
  double d = 0.5 * (hi + env);
  fp_HelicopterState h = { "rescue-c", 1, origin + 100.0, 0, 0, 0, 0, 0, 0 };
  itest_point(olat, olon, oalt, ce + d, cn, 2000.0, &h.latitude_deg, &h.longitude_deg,
              &h.altitude_m);
  CHECK(dds_write(wr_heli, &h) == 0);
  fp_SafetyAdvisory a;
  fp_BodyAdvice bb[8];
  CHECK(itest_advisory(rd_adv, "rescue-c", h.t_utc_s, &a, bb, 30.0));
  CHECK(a.definition == fp_DEF_CONTAINMENT && a.definition_probability == 0.97);
  const fp_BodyAdvice *capb = NULL;
  for (uint32_t k = 0; k < a.bodies._length; k++)
    if (strcmp(a.bodies._buffer[k].body, "capsule") == 0)
      capb = &a.bodies._buffer[k];
  CHECK(capb != NULL);
  if (capb) {
    printf("capsule: %d, %s\n", capb->verdict, capb->reason);
    CHECK(capb->verdict == fp_SAFE_BY_DISTANCE);
    CHECK_NEAR(capb->radius_m, hi, 1.0, "the upper bound at 2 km (the height within mm)");
    CHECK_NEAR(capb->distance_m, d, 5.0, "placed halfway");
  }
  /* fp_monitor prints it on the advisory's line (the writer is
   * transient-local: the latest advisory reaches it at once) */
  char mcmd[512], mline[4096];
  snprintf(mcmd, sizeof mcmd, "%s --domain %s --topics SafetyAdvisory --duration 3", MONITOR_EXE,
           dom);
  FILE *mp = popen(mcmd, "r");
  bool printed = false;
  while (mp && fgets(mline, sizeof mline, mp))
    printed = printed || (strstr(mline, "SafetyAdvisory rescue-c") &&
                          strstr(mline, "| pipeline: containment p = 0.97 (upper bound)"));
  CHECK(mp && pclose(mp) == 0 && printed);
  fp_SearchRoute r;
  CHECK(route_for("rescue-c", h.t_utc_s, &r, 30.0));
  CHECK(r.definition == fp_DEF_CONTAINMENT && r.definition_probability == 0.97);
  printf("route: status %d, %s\n", r.status, r.status_text);
  int status = itest_stop(route, SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  /* it says so when it starts, too */
  FILE *f = fopen(route_log, "r");
  char line[512];
  bool said = false;
  while (f && fgets(line, sizeof line, f))
    said = said || strstr(line, "pipeline containment p = 0.97 (upper bound)");
  if (f)
    fclose(f);
  CHECK(said);
  status = itest_stop(safe, SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  itest_stop(pred, SIGTERM);
  dds_delete(pp);
}
