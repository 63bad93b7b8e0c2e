/*
 * Every boundary where data changes form between the IDL and the library
 * structs (the review found none tested, and a NaN safe time went through):
 * the predictor's FlightPipeline out (pio_pipeline_to_msg) and the
 * consumers' in (mio_pipeline_from_msg) round-trip a real pipeline, plan and
 * tracked, with a fixed N and with each adaptive outcome (the sample size's
 * states against the criterion recomputed from the levels); every field a
 * decision rests on, and the sample size's, is broken with NaN, infinities,
 * huge values, wrong states, disorder, empty and over-long sequences, and
 * each is refused with a message naming it; the maximal sizes pass; the
 * helicopter and input conversions and the helicopter table under the
 * values that break them.  No DDS traffic: the generated types only.
 */
#include "harness.h"

#include <stdlib.h>
#include <string.h>

#include "flight_pipeline.h"
#include "fp/clock.h"
#include "fp/monitor_io.h"
#include "node_io.h"
#include "traj/pipeline.h"

static mission_t mis;
static traj_scenario_t sc;
static pipe_t *pipe_;

/* Messages and their buffers (large: static). */
static fp_FlightPipeline msg;
static fp_PipelineLevel lv[fp_MAX_PIPELINE_LEVELS];
static fp_ContainmentRadius kr[fp_MAX_PIPELINE_LEVELS * fp_MAX_CONTAINMENT];
static fp_Crossing cx[fp_MAX_CROSSINGS];
static pv_pipeline_t got;

static const pipe_result_t *compute(int track_body, double t_track, const double *y)
{
  fp_error_t err;
  if (!pipe_) {
    CHECK_OK(mission_load(NULL, &mis, &err));
    CHECK_OK(traj_scenario_create(&sc, &mis, &err));
    pipe_ = pipe_create(&sc, &mis, 60, 1, &err);
    CHECK(pipe_ != NULL);
  }
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.samples = 60;
  if (track_body >= 0) {
    rq.track_body = track_body;
    rq.track_t_s = t_track;
    memcpy(rq.track_y, y, sizeof rq.track_y);
    rq.track_pos_3sigma_m = 150.0;
    rq.track_vel_3sigma_mps = 1.5;
  }
  const pipe_result_t *r = NULL;
  if (pipe_compute(pipe_, &rq, &r, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "pipeline: %s", err.msg);
  return r;
}

/* Body b of r, computed on pipe pp, into msg. */
static void to_msg_of(pipe_t *pp, const pipe_result_t *r, int b)
{
  pio_meta_t meta = { 1.8e9, 1.8e9 + 300.0, 1.8e9 + 250.0, 1, 2, 3, 1.8e9 + 250.0, "sim" };
  pio_pipeline_to_msg(pp, r, b, &mis, &meta, 42, fp_PIPELINE_OK, "live", &msg, lv, kr, cx);
}

static void to_msg(const pipe_result_t *r, int b)
{
  to_msg_of(pipe_, r, b);
}

/* The message converted: FP_OK, or the error's message in *why. */
static fp_status_t from_msg(char *why, size_t n)
{
  fp_error_t err;
  fp_status_t rc = mio_pipeline_from_msg(&msg, &got, &err);
  if (rc != FP_OK && why)
    snprintf(why, n, "%s", err.msg);
  return rc;
}

/* upper bounds seen formed and not formed over the round trips (at N = 60
 * the 0.9 bound exists and the 0.97 one cannot: 121 effective samples) */
static int formed, unformed;

static void round_trip_checks(const pipe_result_t *r, int b)
{
  const pipe_body_t *pb = &r->body[b];
  char why[1024] = "";
  if (from_msg(why, sizeof why) != FP_OK)
    harness_fail(__FILE__, __LINE__, "round trip refused: %s", why);
  CHECK(got.n == pb->n_levels && got.n == msg.levels._length);
  CHECK(strcmp(got.body, pb->name) == 0 && got.seq == 42 && got.status == PV_PIPE_OK);
  CHECK(got.t_origin_utc_s == 1.8e9 && got.valid_from_utc_s == 1.8e9 + 250.0);
  CHECK(got.exp_land_east_m == pb->exp_land_east_m);
  /* the default estimator (its tail mixture's weights): at least half of
   * the sampled trajectories count (docs/model.md, "Tails") */
  CHECK(msg.effective_samples == pb->effective_samples && isfinite(msg.effective_samples));
  CHECK(r->method != MISSION_ESTIMATOR_F0 || msg.effective_samples >= 0.5 * (r->samples - 2));
  for (size_t j = 0; j < got.n; j++) {
    const pipe_level_t *a = &pb->level[j];
    const pv_level_t *g = &got.level[j];
    CHECK(g->h_agl_m == a->h_agl_m);
    CHECK((int)g->state == (int)a->state); /* the three states map one to one */
    if (a->state == PIPE_LEVEL_REACHED) {
      CHECK(g->radius_m == a->radius_m && g->safe_time_s == a->safe_time_s &&
            g->earliest_time_s == a->earliest_time_s && g->east_m == a->east_m &&
            g->north_m == a->north_m && isnan(g->passed_time_s));
      /* the containment radii: every figure, a bound not formed its own state */
      CHECK(a->n_containment == mis.pipeline.n_containment &&
            g->n_contain == (size_t)a->n_containment &&
            msg.levels._buffer[j].containment._length == (uint32_t)a->n_containment);
      for (size_t c = 0; c < g->n_contain; c++) {
        const pipe_containment_t *q = &a->containment[c];
        const pv_containment_t *o = &g->contain[c];
        CHECK(o->probability == mis.pipeline.containment_p[c] && o->radius_m == q->radius_m);
        CHECK(o->n_eff == (unsigned long)q->n_eff);
        CHECK((o->lo_state == PV_BOUND_TOO_FEW_SAMPLES) == q->no_lower &&
              (o->hi_state == PV_BOUND_TOO_FEW_SAMPLES) == q->no_upper);
        CHECK(q->no_lower ? isnan(o->radius_lo_m) : o->radius_lo_m == q->radius_lo_m);
        CHECK(q->no_upper ? isnan(o->radius_hi_m) : o->radius_hi_m == q->radius_hi_m);
        formed += !q->no_upper;
        unformed += q->no_upper;
      }
    } else if (a->state == PIPE_LEVEL_PASSED) {
      CHECK(g->passed_time_s == a->passed_time_s && isnan(g->radius_m) && g->n_contain == 0);
    } else {
      CHECK(isnan(g->radius_m) && isnan(g->passed_time_s) && isnan(g->east_m) &&
            g->n_contain == 0);
    }
  }
  CHECK(msg.containment_confidence == PIPE_CONTAINMENT_CONFIDENCE);
  /* a fixed N: its own mode, stop and width state; nothing else applies */
  const fp_SampleSize *z = &msg.sample_size;
  CHECK(!r->adaptive.on && z->mode == fp_SAMPLES_FIXED && z->stop == fp_STOP_FIXED &&
        z->reached_state == fp_WIDTH_NOT_JUDGED && z->batches == 1);
  CHECK(isnan(z->target_rel_ci) && isnan(z->target_probability) && !z->has_time_budget &&
        isnan(z->reached_rel_ci) && z->worst_body[0] == '\0' && isnan(z->worst_h_agl_m));
  CHECK(got.sample_size.mode == PV_SAMPLES_FIXED && got.sample_size.stop == PV_STOP_FIXED &&
        got.sample_size.reached_state == PV_WIDTH_NOT_JUDGED &&
        got.sample_size.samples == (unsigned long)r->samples && msg.samples == 60);
  CHECK(got.n_cross == msg.crossings._length);
  for (size_t j = 0; j < got.n_cross; j++)
    CHECK(got.cross[j].t_in_s == cx[j].time_in_s && got.cross[j].weight == cx[j].weight);
}

TEST_CASE(pipelines_round_trip_plan_and_tracked)
{
  const pipe_result_t *r = compute(-1, 0.0, NULL);
  for (int b = 0; b < r->n_bodies; b++) {
    to_msg(r, b);
    CHECK(msg.levels._length > 0 && msg.levels._buffer[msg.levels._length - 1].state ==
                                        fp_LEVEL_NOT_REACHED);
    round_trip_checks(r, b);
  }
  /* A capsule tracked 3 km above the site 300 s after deployment: the
   * levels above it are passed. */
  double y[6] = { 8000.0, -200.0, 3000.0, 5.0, 0.0, -9.0 };
  traj_state_from_track(&sc, 42.2, 111.5, mis.site.altitude_m + 3000.0, 5.0, 0.0, -9.0, y);
  r = compute(0, 300.0, y);
  to_msg(r, 0);
  int passed = 0, reached = 0;
  for (uint32_t j = 0; j < msg.levels._length; j++) {
    passed += msg.levels._buffer[j].state == fp_LEVEL_PASSED;
    reached += msg.levels._buffer[j].state == fp_LEVEL_REACHED;
  }
  CHECK(passed > 50 && reached > 20);
  round_trip_checks(r, 0);
  CHECK(formed > 0 && unformed > 0);
}

/* Set field f of level k of the message to v. */
typedef struct breaker {
  const char *what;
  void (*apply)(double v);
} breaker_t;

static uint32_t K; /* a reached level in the middle */
static void b_radius(double v) { lv[K].radius_m = v; }
static void b_safe(double v) { lv[K].safe_time_s = v; }
static void b_early(double v) { lv[K].earliest_time_s = v; }
static void b_east(double v) { lv[K].east_m = v; }
static void b_north(double v) { lv[K].north_m = v; }
static void b_height(double v) { lv[K].h_agl_m = v; }
static void b_land_e(double v) { msg.expected_landing_east_m = v; }
static void b_land_t(double v) { msg.latest_landing_time_s = v; }
static void b_valid(double v) { msg.valid_from_utc_s = v; }
static void b_olat(double v) { msg.origin_latitude_deg = v; }
static void b_cross_w(double v) { cx[0].weight = v; }
static void b_cross_t(double v) { cx[0].time_out_s = v; }

TEST_CASE(every_bad_value_a_decision_rests_on_is_refused)
{
  const pipe_result_t *r = compute(-1, 0.0, NULL);
  static const breaker_t br[] = {
    { "radius_m", b_radius }, { "safe_time_s", b_safe }, { "earliest_time_s", b_early },
    { "east_m", b_east }, { "north_m", b_north }, { "h_agl_m", b_height },
    { "expected_landing_east_m", b_land_e }, { "latest_landing_time_s", b_land_t },
    { "valid_from_utc_s", b_valid }, { "origin_latitude_deg", b_olat },
    { "crossing weight", b_cross_w }, { "crossing time_out_s", b_cross_t },
  };
  const double bad[] = { NAN, INFINITY, -INFINITY, 1e300, -1e300 };
  for (size_t f = 0; f < sizeof br / sizeof br[0]; f++)
    for (size_t v = 0; v < sizeof bad / sizeof bad[0]; v++) {
      to_msg(r, 1);
      K = msg.levels._length / 3;
      CHECK(lv[K].state == fp_LEVEL_REACHED && msg.crossings._length > 0);
      br[f].apply(bad[v]);
      char why[1024] = "";
      if (from_msg(why, sizeof why) == FP_OK)
        harness_fail(__FILE__, __LINE__, "%s = %g accepted", br[f].what, bad[v]);
      CHECK(strstr(why, "FlightPipeline body cover seq 42") != NULL); /* where */
    }
  /* Review item 1: a finite radius with a NaN safe time. */
  to_msg(r, 0);
  K = 20;
  lv[K].safe_time_s = NAN;
  char why[1024] = "";
  CHECK(from_msg(why, sizeof why) != FP_OK && strstr(why, "level 20") && strstr(why, "safe"));
  /* Inconsistent: safe before earliest, a negative radius. */
  to_msg(r, 0);
  lv[K].earliest_time_s = lv[K].safe_time_s + 1.0;
  CHECK(from_msg(NULL, 0) != FP_OK);
  to_msg(r, 0);
  lv[K].radius_m = -0.5;
  CHECK(from_msg(NULL, 0) != FP_OK);
  /* An unknown state or status. */
  to_msg(r, 0);
  lv[K].state = (fp_LevelState)3;
  CHECK(from_msg(why, sizeof why) != FP_OK && strstr(why, "state 3 unknown"));
  to_msg(r, 0);
  msg.status = (fp_PipelineStatus)9;
  CHECK(from_msg(NULL, 0) != FP_OK);
  /* Heights duplicated or out of order. */
  to_msg(r, 0);
  lv[K].h_agl_m = lv[K - 1].h_agl_m;
  CHECK(from_msg(why, sizeof why) != FP_OK && strstr(why, "not below"));
  /* A passed level below a reached one; a passed level without its time. */
  to_msg(r, 0);
  lv[K].state = fp_LEVEL_PASSED;
  lv[K].passed_time_s = 100.0;
  CHECK(from_msg(why, sizeof why) != FP_OK && strstr(why, "passed below a reached"));
  to_msg(r, 0);
  lv[msg.levels._length - 1].state = fp_LEVEL_PASSED;
  lv[msg.levels._length - 1].passed_time_s = NAN;
  CHECK(from_msg(NULL, 0) != FP_OK);
  /* A crossing that leaves before it enters. */
  to_msg(r, 1);
  cx[0].time_out_s = cx[0].time_in_s - 1.0;
  CHECK(from_msg(NULL, 0) != FP_OK);
  /* Empty: no body name; OK with no levels (FAILED and NO_DATA may be empty). */
  to_msg(r, 0);
  msg.body[0] = '\0';
  CHECK(from_msg(NULL, 0) != FP_OK);
  to_msg(r, 0);
  msg.levels._length = 0;
  CHECK(from_msg(NULL, 0) != FP_OK);
  msg.status = fp_PIPELINE_NO_DATA;
  CHECK(from_msg(NULL, 0) == FP_OK && got.status == PV_PIPE_NO_DATA && got.n == 0);
  /* Over-long sequences (a foreign writer may send them) and a missing
   * buffer. */
  to_msg(r, 0);
  msg.levels._length = fp_MAX_PIPELINE_LEVELS + 1;
  CHECK(from_msg(NULL, 0) != FP_OK);
  to_msg(r, 0);
  msg.crossings._length = fp_MAX_CROSSINGS + 1;
  CHECK(from_msg(NULL, 0) != FP_OK);
  to_msg(r, 0);
  msg.levels._buffer = NULL;
  CHECK(from_msg(NULL, 0) != FP_OK);
  /* Fields that do not apply to a state are not read: a passed or
   * unreached level's NaN figures, a reached level's NaN passed time. */
  to_msg(r, 0);
  CHECK(lv[msg.levels._length - 1].state == fp_LEVEL_NOT_REACHED);
  lv[msg.levels._length - 1].radius_m = 1e300;
  CHECK(from_msg(NULL, 0) == FP_OK && isnan(got.level[got.n - 1].radius_m));
}

/* Level K's containment entry C of the message. */
static uint32_t C;
static fp_ContainmentRadius *kq(uint32_t c) { return &lv[K].containment._buffer[c]; }
static void c_prob(double v) { kq(C)->probability = v; }
static void c_radius(double v) { kq(C)->radius_m = v; }
static void c_lo(double v) { kq(C)->radius_lo_m = v; }
static void c_hi(double v) { kq(C)->radius_hi_m = v; }

/* The first entry of level K whose lower and upper bounds are formed. */
static uint32_t both_formed(void)
{
  for (uint32_t c = 0; c < lv[K].containment._length; c++)
    if (kq(c)->lo_state == fp_BOUND_FORMED && kq(c)->hi_state == fp_BOUND_FORMED)
      return c;
  harness_fail(__FILE__, __LINE__, "level %u: no containment entry with both bounds", K);
  return 0;
}

static void expect_refused(const char *what, double v, const char *needle)
{
  char why[1024] = "";
  if (from_msg(why, sizeof why) == FP_OK)
    harness_fail(__FILE__, __LINE__, "%s = %g accepted", what, v);
  if (!strstr(why, "FlightPipeline body cover seq 42") || (needle && !strstr(why, needle)))
    harness_fail(__FILE__, __LINE__, "%s = %g: message '%s' lacks '%s'", what, v, why,
                 needle ? needle : "the source");
}

TEST_CASE(every_bad_containment_radius_is_refused)
{
  const pipe_result_t *r = compute(-1, 0.0, NULL);
  static const breaker_t br[] = {
    { "containment probability", c_prob }, { "containment radius_m", c_radius },
    { "containment radius_lo_m", c_lo }, { "containment radius_hi_m", c_hi },
  };
  const double bad[] = { NAN, INFINITY, -INFINITY, 1e300, -1e300, -1.0 };
  for (size_t f = 0; f < sizeof br / sizeof br[0]; f++)
    for (size_t v = 0; v < sizeof bad / sizeof bad[0]; v++) {
      to_msg(r, 1);
      K = msg.levels._length / 3;
      CHECK(lv[K].state == fp_LEVEL_REACHED && lv[K].containment._length == 5);
      C = both_formed();
      br[f].apply(bad[v]);
      expect_refused(br[f].what, bad[v], "containment");
    }
  /* probabilities at the ends of (0, 1) */
  const double edge[] = { 0.0, 1.0 };
  for (size_t v = 0; v < 2; v++) {
    to_msg(r, 1);
    K = msg.levels._length / 3;
    C = v == 0 ? 0 : lv[K].containment._length - 1;
    kq(C)->probability = edge[v];
    expect_refused("probability", edge[v], "not in (0, 1)");
  }
  /* disorder and duplicates */
  to_msg(r, 1);
  K = msg.levels._length / 3;
  fp_ContainmentRadius t = *kq(1);
  *kq(1) = *kq(2);
  *kq(2) = t;
  expect_refused("swapped entries", 1, "not above the previous");
  to_msg(r, 1);
  *kq(1) = *kq(0);
  expect_refused("duplicated entry", 0, "not above the previous");
  /* inconsistent: lo above the radius, hi below it, hi beyond the envelope,
   * radii falling with p */
  to_msg(r, 1);
  C = both_formed();
  kq(C)->radius_lo_m = kq(C)->radius_m + 1.0;
  expect_refused("lo > radius", kq(C)->radius_lo_m, "lo <= radius <= hi");
  to_msg(r, 1);
  kq(C)->radius_hi_m = kq(C)->radius_m - 1.0;
  expect_refused("hi < radius", kq(C)->radius_hi_m, "lo <= radius <= hi");
  to_msg(r, 1);
  kq(C)->radius_hi_m = lv[K].radius_m + 0.01;
  expect_refused("hi > envelope", kq(C)->radius_hi_m, "envelope");
  to_msg(r, 1);
  kq(C)->radius_hi_m = lv[K].radius_m + 0.0005; /* within the 1 mm of rounding */
  CHECK(from_msg(NULL, 0) == FP_OK);
  to_msg(r, 1);
  kq(C + 1)->radius_m = kq(C)->radius_m - 1.0;
  kq(C + 1)->lo_state = fp_BOUND_TOO_FEW_SAMPLES;
  expect_refused("radius falling with p", kq(C + 1)->radius_m, "below");
  /* unknown bound states */
  to_msg(r, 1);
  kq(0)->lo_state = (fp_BoundState)2;
  expect_refused("lo_state", 2, "bound state 2");
  to_msg(r, 1);
  kq(0)->hi_state = (fp_BoundState)7;
  expect_refused("hi_state", 7, "bound state");
  /* over-long, and a length without a buffer */
  to_msg(r, 1);
  lv[K].containment._length = fp_MAX_CONTAINMENT + 1;
  expect_refused("containment length", fp_MAX_CONTAINMENT + 1, "at most 8");
  to_msg(r, 1);
  lv[K].containment._buffer = NULL;
  expect_refused("containment buffer", 0, "without a buffer");
  /* empty: a level may carry none (a containment decision is then no data) */
  to_msg(r, 1);
  lv[K].containment._length = 0;
  CHECK(from_msg(NULL, 0) == FP_OK && got.level[K].n_contain == 0);
  /* a bound not formed is its state: its figure is not read */
  to_msg(r, 1);
  uint32_t last = lv[K].containment._length - 1;
  CHECK(kq(last)->hi_state == fp_BOUND_TOO_FEW_SAMPLES); /* 0.9973 at N = 60 */
  kq(last)->radius_hi_m = 1e300;
  CHECK(from_msg(NULL, 0) == FP_OK && isnan(got.level[K].contain[last].radius_hi_m) &&
        got.level[K].contain[last].hi_state == PV_BOUND_TOO_FEW_SAMPLES);
  /* nor are a level's radii when it is not reached */
  to_msg(r, 1);
  uint32_t top = msg.levels._length - 1;
  CHECK(lv[top].state == fp_LEVEL_NOT_REACHED);
  lv[top].containment = lv[K].containment;
  lv[top].containment._length = fp_MAX_CONTAINMENT + 3;
  CHECK(from_msg(NULL, 0) == FP_OK && got.level[top].n_contain == 0);
  /* maximal: eight ascending entries, every bound formed */
  to_msg(r, 1);
  static fp_ContainmentRadius eight[fp_MAX_CONTAINMENT];
  double env = lv[K].radius_m;
  for (uint32_t c = 0; c < fp_MAX_CONTAINMENT; c++)
    eight[c] = (fp_ContainmentRadius){ 0.1 + 0.11 * c, env * (0.3 + 0.08 * c), fp_BOUND_FORMED,
                                       env * (0.25 + 0.08 * c), fp_BOUND_FORMED,
                                       env * (0.35 + 0.08 * c), 498 };
  lv[K].containment._buffer = eight;
  lv[K].containment._length = fp_MAX_CONTAINMENT;
  char why[1024] = "";
  if (from_msg(why, sizeof why) != FP_OK)
    harness_fail(__FILE__, __LINE__, "eight containment radii refused: %s", why);
  CHECK(got.level[K].n_contain == fp_MAX_CONTAINMENT &&
        got.level[K].contain[7].radius_hi_m == env * (0.35 + 0.08 * 7));
}

/* Adaptive computations on a pipe of their own (room for the batches). */
static pipe_t *pipe_ad;

static const pipe_result_t *compute_adaptive(double x, double p, double budget_s, int max_n)
{
  fp_error_t err;
  compute(-1, 0.0, NULL); /* the mission and scenario */
  if (!pipe_ad) {
    pipe_ad = pipe_create(&sc, &mis, 400, 1, &err);
    CHECK(pipe_ad != NULL);
  }
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.samples = 60;
  CHECK_OK(pipe_request_set_target(&rq, x, p, &err));
  rq.time_budget_s = budget_s;
  rq.max_samples = max_n;
  const pipe_result_t *r = NULL;
  if (pipe_compute(pipe_ad, &rq, &r, &err) != FP_OK)
    harness_fail(__FILE__, __LINE__, "adaptive pipeline: %s", err.msg);
  return r;
}

/* The criterion recomputed from the levels' own radii and bounds
 * (docs/model.md, "Adaptive sample size"): the worst (hi - lo) / 2 / r of
 * the radius at p over every body at the ground and at the level nearest
 * the working altitude, infinite where a bound is missing; NaN if none. */
static double worst_width(const pipe_result_t *r, double p, int *wb, double *wh)
{
  double worst = NAN;
  for (int b = 0; b < r->n_bodies; b++) {
    const pipe_body_t *pb = &r->body[b];
    if (!pb->computed)
      continue;
    size_t near = 0;
    for (size_t j = 0; j < pb->n_levels; j++)
      if (fabs(pb->level[j].h_agl_m - mis.route.working_h_agl_m) <
          fabs(pb->level[near].h_agl_m - mis.route.working_h_agl_m))
        near = j;
    size_t js[2] = { 0, near };
    for (int k = 0; k < 2; k++) {
      const pipe_level_t *l = &pb->level[js[k]];
      if (l->state != PIPE_LEVEL_REACHED)
        continue;
      for (int c = 0; c < l->n_containment; c++) {
        const pipe_containment_t *q = &l->containment[c];
        if (q->probability != p)
          continue;
        double w = q->no_lower || q->no_upper
                       ? (double)INFINITY
                       : (q->radius_hi_m - q->radius_lo_m) / 2.0 / q->radius_m;
        if (isnan(worst) || w > worst) {
          worst = w;
          *wb = b;
          *wh = l->h_agl_m;
        }
      }
    }
  }
  return worst;
}

/* One adaptive outcome, to the wire and back: the states and figures the
 * criterion recomputed from the levels says. */
static void check_adaptive(const pipe_result_t *r, double x, double p, bool budget, int max_n,
                           fp_SampleStop stop)
{
  int wb = -1;
  double wh = NAN;
  double w = worst_width(r, p, &wb, &wh);
  for (int b = 0; b < r->n_bodies; b++) {
    if (!r->body[b].computed)
      continue;
    to_msg_of(pipe_ad, r, b);
    const fp_SampleSize *z = &msg.sample_size;
    CHECK(z->mode == fp_SAMPLES_ADAPTIVE && z->stop == stop);
    CHECK(z->target_rel_ci == x && z->target_probability == p && z->has_time_budget == budget);
    CHECK(budget ? z->time_budget_s > 0.0 : isnan(z->time_budget_s));
    CHECK(z->max_samples == (uint32_t)max_n && msg.samples <= z->max_samples);
    CHECK(z->batches >= 1 && (z->batches > 1) == (msg.samples > 60));
    CHECK(z->reached_state == (isfinite(w) ? fp_WIDTH_FINITE : fp_WIDTH_INFINITE));
    if (isfinite(w))
      CHECK(fabs(z->reached_rel_ci - w) <= 1e-12 * w);
    else
      CHECK(isnan(z->reached_rel_ci));
    CHECK(strcmp(z->worst_body, r->body[wb].name) == 0 && z->worst_h_agl_m == wh);
    CHECK((stop == fp_STOP_TARGET_MET) == (isfinite(w) && w <= x));
    char why[1024] = "";
    if (from_msg(why, sizeof why) != FP_OK)
      harness_fail(__FILE__, __LINE__, "adaptive round trip refused: %s", why);
    const pv_sample_size_t *g = &got.sample_size;
    CHECK(g->mode == PV_SAMPLES_ADAPTIVE && (int)g->stop == (int)stop && g->samples == msg.samples);
    CHECK(g->batches == z->batches && g->target_rel_ci == x && g->target_probability == p);
    CHECK(g->has_time_budget == budget && g->max_samples == z->max_samples);
    CHECK((int)g->reached_state == (int)z->reached_state &&
          strcmp(g->worst_body, z->worst_body) == 0);
    CHECK(isfinite(w) ? g->reached_rel_ci == z->reached_rel_ci : isnan(g->reached_rel_ci));
  }
}

TEST_CASE(the_sample_size_round_trips_fixed_and_adaptive)
{
  /* the 0.5 radius, formed at N = 60: a loose target is met, possibly after
   * more batches; a tight one stops at max_samples, saying what it reached */
  const pipe_result_t *r = compute_adaptive(0.2, 0.5, NAN, 400);
  check_adaptive(r, 0.2, 0.5, false, 400, fp_STOP_TARGET_MET);
  r = compute_adaptive(0.01, 0.5, NAN, 150);
  check_adaptive(r, 0.01, 0.5, false, 150, fp_STOP_MAX_SAMPLES);
  CHECK(r->samples > 60 && r->adaptive.rounds > 1);
  /* a budget no batch fits: after the first, at the 0.9973 radius whose
   * upper bound N = 60 cannot form (an infinite width, where it is) */
  r = compute_adaptive(0.05, 0.9973, 1e-6, 400);
  check_adaptive(r, 0.05, 0.9973, true, 400, fp_STOP_TIME_BUDGET);
  CHECK(r->samples == 60 && msg.sample_size.reached_state == fp_WIDTH_INFINITE);
  /* no level judged (the library's NaN): its own state, no body or height */
  static pipe_result_t none;
  none = *r;
  none.adaptive.rel_half_width = NAN;
  none.adaptive.body = -1;
  none.adaptive.h_agl_m = NAN;
  none.adaptive.stop = PIPE_STOP_CAPACITY;
  to_msg_of(pipe_ad, &none, 0);
  CHECK(msg.sample_size.reached_state == fp_WIDTH_NO_LEVEL &&
        msg.sample_size.stop == fp_STOP_MAX_SAMPLES && msg.sample_size.worst_body[0] == '\0' &&
        isnan(msg.sample_size.worst_h_agl_m) && isnan(msg.sample_size.reached_rel_ci));
  CHECK(from_msg(NULL, 0) == FP_OK && got.sample_size.reached_state == PV_WIDTH_NO_LEVEL);
  /* a fixed N after an adaptive one on the same pipe: fixed again */
  to_msg(compute(-1, 0.0, NULL), 0);
  CHECK(msg.sample_size.mode == fp_SAMPLES_FIXED && from_msg(NULL, 0) == FP_OK &&
        got.sample_size.mode == PV_SAMPLES_FIXED);
}

/* A field of the message's sample size broken. */
static fp_SampleSize *zz(void) { return &msg.sample_size; }
static void z_target(double v) { zz()->target_rel_ci = v; }
static void z_prob(double v) { zz()->target_probability = v; }
static void z_budget(double v) { zz()->has_time_budget = true; zz()->time_budget_s = v; }
static void z_reached(double v) { zz()->reached_rel_ci = v; }
static void z_height(double v) { zz()->worst_h_agl_m = v; }

/* Body 1 of r to the wire, broken by the statements `...` (on zz() and
 * msg), then refused as expect_refused(what, v, needle) says (v read after
 * the breaking). */
#define REFUSED_BROKEN(what, v, needle, ...)                                 \
  do {                                                                      \
    to_msg_of(pipe_ad, r, 1);                                               \
    __VA_ARGS__;                                                            \
    expect_refused(what, v, needle);                                        \
  } while (0)

TEST_CASE(every_bad_sample_size_is_refused)
{
  /* target met at a finite width (the 0.5 radius), then broken */
  const pipe_result_t *r = compute_adaptive(0.2, 0.5, NAN, 400);
  static const breaker_t br[] = {
    { "target_rel_ci", z_target }, { "target_probability", z_prob },
    { "time_budget_s", z_budget }, { "reached_rel_ci", z_reached },
    { "worst_h_agl_m", z_height },
  };
  const double bad[] = { NAN, INFINITY, -INFINITY, 1e300, -1e300, -0.5, 0.0 };
  for (size_t f = 0; f < sizeof br / sizeof br[0]; f++)
    for (size_t v = 0; v < sizeof bad / sizeof bad[0]; v++) {
      to_msg_of(pipe_ad, r, 1);
      CHECK(zz()->stop == fp_STOP_TARGET_MET && zz()->reached_state == fp_WIDTH_FINITE);
      /* 0 is a valid reached width and worst height: the met target stays met */
      if (bad[v] == 0.0 && (br[f].apply == z_reached || br[f].apply == z_height))
        continue;
      br[f].apply(bad[v]);
      /* named (a huge reached width is finite: the met target is what breaks) */
      expect_refused(br[f].what, bad[v], "sample_size.");
      char why[1024] = "";
      CHECK(from_msg(why, sizeof why) != FP_OK && strstr(why, br[f].what));
    }
  /* beyond their ranges: a target above 1, a probability of 1, a budget
   * over a day */
  REFUSED_BROKEN("target_rel_ci", 1.5, "target_rel_ci = 1.5 not in (0, 1]", z_target(1.5));
  REFUSED_BROKEN("target_probability", 1.0, "target_probability", z_prob(1.0));
  REFUSED_BROKEN("time_budget_s", 86401.0, "time_budget_s", z_budget(86401.0));
  /* unknown enum values */
  REFUSED_BROKEN("mode", 2, "sample_size.mode 2 unknown", zz()->mode = (fp_SampleSizeMode)2);
  REFUSED_BROKEN("stop", 4, "sample_size.stop 4 unknown", zz()->stop = (fp_SampleStop)4);
  REFUSED_BROKEN("reached_state", 9, "sample_size.reached_state 9 unknown",
                 zz()->reached_state = (fp_WidthState)9);
  /* states that contradict each other */
  REFUSED_BROKEN("adaptive with STOP_FIXED", 0, "exactly when SAMPLES_FIXED",
                 zz()->stop = fp_STOP_FIXED);
  REFUSED_BROKEN("adaptive, not judged", 0, "exactly when SAMPLES_FIXED",
                 zz()->reached_state = fp_WIDTH_NOT_JUDGED);
  REFUSED_BROKEN("fixed with a stop", 1, "exactly when SAMPLES_FIXED",
                 zz()->mode = fp_SAMPLES_FIXED);
  REFUSED_BROKEN("met above the target", zz()->reached_rel_ci, "target not met",
                 zz()->reached_rel_ci = zz()->target_rel_ci * 1.01);
  REFUSED_BROKEN("max samples with the target met", 3, "target met",
                 zz()->stop = fp_STOP_MAX_SAMPLES);
  REFUSED_BROKEN("met at an infinite width", 2, "target not met",
                 zz()->reached_state = fp_WIDTH_INFINITE);
  REFUSED_BROKEN("met with no level", 3, "target not met", zz()->reached_state = fp_WIDTH_NO_LEVEL);
  REFUSED_BROKEN("time budget without one", 2, "without a time budget",
                 zz()->stop = fp_STOP_TIME_BUDGET; zz()->reached_rel_ci = 0.5);
  REFUSED_BROKEN("batches", 0, "sample_size.batches = 0", zz()->batches = 0);
  REFUSED_BROKEN("max_samples", msg.samples - 1, "sample_size.max_samples",
                 zz()->max_samples = msg.samples - 1);
  REFUSED_BROKEN("worst_body", 0, "sample_size.worst_body empty", zz()->worst_body[0] = '\0');
  /* fields a state does not use are not read: a fixed N's, an infinite
   * width's figure, no budget's figure */
  to_msg(compute(-1, 0.0, NULL), 1);
  zz()->target_rel_ci = zz()->reached_rel_ci = 1e300;
  zz()->batches = 0;
  CHECK(from_msg(NULL, 0) == FP_OK && isnan(got.sample_size.target_rel_ci));
  to_msg_of(pipe_ad, r, 1);
  zz()->time_budget_s = -1e300;
  CHECK(from_msg(NULL, 0) == FP_OK && isnan(got.sample_size.time_budget_s));
  r = compute_adaptive(0.05, 0.9973, 1e-6, 400);
  to_msg_of(pipe_ad, r, 1);
  CHECK(zz()->reached_state == fp_WIDTH_INFINITE);
  zz()->reached_rel_ci = -1e300;
  CHECK(from_msg(NULL, 0) == FP_OK && isnan(got.sample_size.reached_rel_ci));
  /* a forged pipeline all zero in its sample size (other writers) reads as
   * a fixed N */
  to_msg(compute(-1, 0.0, NULL), 1);
  memset(zz(), 0, sizeof *zz());
  CHECK(from_msg(NULL, 0) == FP_OK && got.sample_size.mode == PV_SAMPLES_FIXED);
}

TEST_CASE(maximal_pipelines_pass)
{
  const pipe_result_t *r = compute(-1, 0.0, NULL);
  to_msg(r, 1);
  /* 512 reached levels 20 m apart and 4096 crossings */
  fp_PipelineLevel base = lv[0];
  for (uint32_t j = 0; j < fp_MAX_PIPELINE_LEVELS; j++) {
    lv[j] = base;
    lv[j].h_agl_m = 20.0 * j;
  }
  msg.levels._length = fp_MAX_PIPELINE_LEVELS;
  for (uint32_t j = 0; j < fp_MAX_CROSSINGS; j++)
    cx[j] = (fp_Crossing){ 100.0 + j * 0.01, 101.0 + j * 0.01, 2.385 * j, -1.5 * j,
                           1.0 / fp_MAX_CROSSINGS };
  msg.crossings._length = fp_MAX_CROSSINGS;
  char why[1024] = "";
  if (from_msg(why, sizeof why) != FP_OK)
    harness_fail(__FILE__, __LINE__, "maximal pipeline refused: %s", why);
  CHECK(got.n == fp_MAX_PIPELINE_LEVELS && got.n_cross == fp_MAX_CROSSINGS);
  CHECK(got.cross[fp_MAX_CROSSINGS - 1].east_m == 2.385 * (fp_MAX_CROSSINGS - 1));
}

TEST_CASE(helicopter_samples_and_the_table)
{
  fp_HelicopterState h = { "heli-7", 3, 1.8e9, 42.1, 111.4, 3000.0, 0, 0, 0 };
  pv_heli_t s = { 0 };
  const char *reason = "";
  fp_error_t err;
  CHECK(mio_heli_from_msg(&h, 1.8e9 + 1.0, 5.0, &s, &reason, &err) == FP_OK);
  CHECK(s.t_utc_s == 1.8e9 && s.alt_m == 3000.0);
  /* a sample an hour ahead of the clock: its own reason, nothing changed */
  pv_heli_t keep = s;
  h.t_utc_s = 1.8e9 + 3600.0;
  CHECK(mio_heli_from_msg(&h, 1.8e9, 5.0, &s, &reason, &err) != FP_OK);
  CHECK(strcmp(reason, "helicopter_future") == 0 && strstr(err.msg, "heli-7"));
  CHECK(memcmp(&keep, &s, sizeof s) == 0);
  /* within the skew: taken */
  h.t_utc_s = 1.8e9 + 4.0;
  CHECK(mio_heli_from_msg(&h, 1.8e9, 5.0, &s, &reason, &err) == FP_OK);
  const double bad_t[] = { NAN, INFINITY, -INFINITY, -1.0, 0.0 };
  for (size_t i = 0; i < sizeof bad_t / sizeof bad_t[0]; i++) {
    h.t_utc_s = bad_t[i];
    CHECK(mio_heli_from_msg(&h, 1.8e9, 5.0, &s, &reason, &err) != FP_OK);
    CHECK(strcmp(reason, "helicopter_invalid") == 0);
  }
  h.t_utc_s = 1.8e9;
  h.latitude_deg = NAN;
  CHECK(mio_heli_from_msg(&h, 1.8e9, 5.0, &s, &reason, &err) != FP_OK);
  h.latitude_deg = 42.1;
  h.altitude_m = 1e300;
  CHECK(mio_heli_from_msg(&h, 1.8e9, 5.0, &s, &reason, &err) != FP_OK);
  h.altitude_m = 3000.0;
  h.helicopter_id[0] = '\0';
  CHECK(mio_heli_from_msg(&h, 1.8e9, 5.0, &s, &reason, &err) != FP_OK);

  /* Review item 5: 300 distinct ids filled the 256 slots for good.  Now a
   * helicopter not heard for max_age gives its slot to a new one. */
  static mio_heli_table_t t;
  memset(&t, 0, sizeof t);
  bool fresh;
  char id[40];
  for (int i = 0; i < MIO_MAX_HELIS; i++) {
    snprintf(id, sizeof id, "h%d", i);
    CHECK(mio_heli_slot(&t, id, 100.0 + i * 0.01, 60.0, &fresh) == i && fresh);
  }
  CHECK(t.n == MIO_MAX_HELIS);
  /* all heard within 60 s: a newcomer is refused, a known one is not */
  CHECK(mio_heli_slot(&t, "new", 110.0, 60.0, &fresh) == -1);
  CHECK(mio_heli_slot(&t, "h5", 115.0, 60.0, &fresh) == 5 && !fresh);
  /* 70 s later every slot but h5's is stale: the newcomer takes the
   * stalest, h0's */
  CHECK(mio_heli_slot(&t, "new", 170.5, 60.0, &fresh) == 0 && fresh);
  CHECK(strcmp(t.slot[0].id, "new") == 0);
  /* expiry frees the stale ones and keeps the heard */
  CHECK(mio_heli_expire(&t, 171.0, 60.0) == MIO_MAX_HELIS - 2);
  CHECK(t.n == 2 && mio_heli_used(&t, 0) && mio_heli_used(&t, 5) && !mio_heli_used(&t, 1));
  CHECK(mio_heli_find(&t, "h5") == 5 && mio_heli_find(&t, "new") == 0 &&
        mio_heli_find(&t, "h1") == -1);
}

/* Issue 19 finding 5: a DeploymentEvent is this mission's only when its key
 * is the mission's `key`; another mission's (or a key that only starts
 * like it, or an empty one) is refused, naming both, and changes nothing. */
TEST_CASE(another_missions_deployment_is_refused)
{
  fp_error_t err;
  mission_t m;
  CHECK_OK(mission_load(NULL, &m, &err));
  CHECK(strcmp(m.key, "change5") == 0); /* deploy/missions/change5-default.cfg */
  fp_DeploymentEvent e = { "change5", 1, 1.8e9, 42.031, 111.361, 11050.0, 124.0, -79.5, 71.0 };
  CHECK(pio_deployment_mission(&e, &m, &err) == FP_OK);
  mission_t ok = m;
  CHECK(pio_deployment_from_msg(&e, &ok, &err) == FP_OK && ok.deployment.altitude_m == 11050.0);
  const char *other[] = { "change6", "change", "change5-b", "CHANGE5", "" };
  for (size_t k = 0; k < sizeof other / sizeof other[0]; k++) {
    fp_DeploymentEvent o = e;
    snprintf(o.mission, sizeof o.mission, "%s", other[k]);
    mission_t before = m, after = m;
    CHECK(pio_deployment_mission(&o, &m, &err) != FP_OK);
    CHECK(strstr(err.msg, "not this mission's key \"change5\"") != NULL);
    CHECK(pio_deployment_from_msg(&o, &after, &err) != FP_OK);
    CHECK(memcmp(&before, &after, sizeof after) == 0);
  }
  /* a mission file's own key is the one compared */
  snprintf(m.key, sizeof m.key, "range-b");
  CHECK(pio_deployment_mission(&e, &m, &err) != FP_OK);
  snprintf(e.mission, sizeof e.mission, "range-b");
  CHECK(pio_deployment_mission(&e, &m, &err) == FP_OK);
}

TEST_CASE(wind_sounding_states_its_time_and_place)
{
  fp_WindLevel wl[2] = { { 1260.0, 6.0, 270.0, NAN, NAN }, { 5000.0, 20.0, 280.0, NAN, NAN } };
  fp_WindSounding w = { "st", 1, 1.8e9, false, { 2, 2, wl, false }, 1.8e9 - 600.0, 42.1, 111.2 };
  wind_profile_t p;
  fp_error_t err;
  CHECK_OK(pio_wind_from_msg(&w, &p, &err));
  CHECK(p.t_utc_s == 1.8e9 - 600.0 && p.lat_deg == 42.1 && p.lon_deg == 111.2);
  w.sounding_t_utc_s = w.latitude_deg = w.longitude_deg = NAN;
  CHECK_OK(pio_wind_from_msg(&w, &p, &err));
  CHECK(!wind_has_time(&p) && !wind_has_place(&p));
  w.latitude_deg = 95.0;
  w.longitude_deg = 0.0;
  p.n = 777;
  CHECK(pio_wind_from_msg(&w, &p, &err) == FP_ERR_RANGE && strstr(err.msg, "lat_deg"));
  CHECK(p.n == 777);
}

TEST_CASE(inputs_from_the_wire_are_bounded)
{
  fp_error_t err;
  mission_t m;
  CHECK_OK(mission_load(NULL, &m, &err));
  traj_scenario_t s;
  CHECK_OK(traj_scenario_create(&s, &m, &err));
  fp_DeploymentEvent e = { "change5", 1, 1.8e9, 42.031, 111.361, 11050.0, 124.0, -79.5, 71.0 };
  mission_t before = m;
  CHECK(pio_deployment_from_msg(&e, &m, &err) == FP_OK);
  double *fields[] = { &e.t_utc_s, &e.latitude_deg, &e.longitude_deg, &e.altitude_m,
                       &e.speed_mps, &e.flight_path_deg, &e.azimuth_deg };
  const double bad[] = { NAN, INFINITY, -INFINITY, 1e300 };
  for (size_t f = 0; f < sizeof fields / sizeof fields[0]; f++)
    for (size_t v = 0; v < sizeof bad / sizeof bad[0]; v++) {
      fp_DeploymentEvent keep = e;
      *fields[f] = bad[v];
      before = m;
      CHECK(pio_deployment_from_msg(&e, &m, &err) != FP_OK);
      CHECK(memcmp(&before, &m, sizeof m) == 0); /* unchanged on error */
      e = keep;
    }
  /* a deployment altitude whose levels would exceed the bound is refused,
   * naming the key, never cut (review item 10) */
  m.pipeline.level_step_m = 15.0;
  CHECK(pio_deployment_from_msg(&e, &m, &err) != FP_OK && strstr(err.msg, "level_step_m"));
  m.pipeline.level_step_m = 100.0;
  fp_BodyTrack tr = { "capsule", 1, 1.8e9 + 250.0, 42.035, 111.50, 1260.0 + 3500.0,
                      5.0, 0.0, -9.0, 50.0, 0.5, "radar" };
  pio_track_t t;
  const char *reason;
  reason = "unset";
  CHECK(pio_track_from_msg(&tr, &s, &m, 1.8e9, &t, &reason, &err) == FP_OK && reason == NULL);
  double *tf[] = { &tr.t_utc_s, &tr.latitude_deg, &tr.altitude_m, &tr.vel_up_mps,
                   &tr.pos_sigma_m, &tr.vel_sigma_mps };
  for (size_t f = 0; f < sizeof tf / sizeof tf[0]; f++)
    for (size_t v = 0; v < sizeof bad / sizeof bad[0]; v++) {
      fp_BodyTrack keep = tr;
      *tf[f] = bad[v];
      CHECK(pio_track_from_msg(&tr, &s, &m, 1.8e9, &t, &reason, &err) != FP_OK);
      tr = keep;
    }
  /* unknown, empty and unterminated-looking names */
  snprintf(tr.body, sizeof tr.body, "%s", "capsulex");
  CHECK(pio_track_from_msg(&tr, &s, &m, 1.8e9, &t, &reason, &err) != FP_OK &&
        strcmp(reason, "track_unknown_body") == 0);
  tr.body[0] = '\0';
  CHECK(pio_track_from_msg(&tr, &s, &m, 1.8e9, &t, &reason, &err) != FP_OK);
  traj_scenario_destroy(&s);
}

TEST_CASE(the_clock_spec_and_judging_times)
{
  fp_clock_t c;
  fp_error_t err;
  CHECK(fp_clock_parse("system", &c, &err) == FP_OK && !c.simulated);
  double now = fp_clock_now(&c);
  char spec[80];
  snprintf(spec, sizeof spec, "sim:%.3f:10", now);
  CHECK(fp_clock_parse(spec, &c, &err) == FP_OK && c.simulated && c.scale == 10.0);
  /* it runs ten times as fast from where both agree */
  double a = fp_clock_now(&c);
  /* origin is printed to 1 ms, so the clock may start up to scale x 0.5 ms behind */
  CHECK(a >= now - 10.0 * 0.5e-3 - 1e-6 && a - now < 60.0);
  char back[80];
  fp_clock_spec(&c, back, sizeof back);
  fp_clock_t d;
  CHECK(fp_clock_parse(back, &d, &err) == FP_OK && d.scale == c.scale &&
        fabs(d.origin_utc_s - c.origin_utc_s) < 1e-3);
  fp_clock_describe(&c, back, sizeof back);
  CHECK(strncmp(back, "sim x10 from ", 13) == 0 && strlen(back) < 32);
  const char *bad[] = { "", "sim", "sim:", "sim:abc:10", "sim:1797000000:0", "sim:1:10",
                        "sim:1797000000:1e9", "sim:1797000000:10x", "wall", "sim:nan:10" };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    if (fp_clock_parse(bad[i], &c, &err) == FP_OK)
      harness_fail(__FILE__, __LINE__, "'%s' accepted", bad[i]);
  CHECK(fp_clock_judge(100.0, 100.0, 5.0) == 0 && fp_clock_judge(104.9, 100.0, 5.0) == 0);
  CHECK(fp_clock_judge(105.1, 100.0, 5.0) == 1 && fp_clock_judge(9.9e9, 100.0, 5.0) == 1);
  CHECK(fp_clock_judge(NAN, 100.0, 5.0) == -1 && fp_clock_judge(INFINITY, 100.0, 5.0) == -1);
  CHECK(fp_clock_judge(-3.0, 100.0, 5.0) == -1 && fp_clock_judge(1e300, 100.0, 5.0) == 1);
}

/* The definition an advisory or route carries: to the wire and back, and
 * an unknown kind or a probability outside (0, 1) refused. */
TEST_CASE(the_definition_round_trips_and_bad_ones_are_refused)
{
  pv_definition_t defs[2] = { { PV_DEF_ENVELOPE, (double)NAN }, { PV_DEF_CONTAINMENT, 0.97 } };
  for (int i = 0; i < 2; i++) {
    fp_PipelineDefinition kind;
    double p;
    mio_definition_to_msg(&defs[i], &kind, &p);
    pv_definition_t back;
    CHECK(mio_definition_from_msg(kind, p, &back) == FP_OK && back.kind == defs[i].kind);
    CHECK(i == 0 ? isnan(back.probability) : back.probability == 0.97);
  }
  pv_definition_t out = { PV_DEF_ENVELOPE, 0.5 };
  double bad_p[] = { 0.0, 1.0, -0.1, NAN, INFINITY, 1e300 };
  for (size_t k = 0; k < sizeof bad_p / sizeof bad_p[0]; k++)
    CHECK(mio_definition_from_msg(fp_DEF_CONTAINMENT, bad_p[k], &out) == FP_ERR_RANGE);
  CHECK(mio_definition_from_msg((fp_PipelineDefinition)2, 0.5, &out) == FP_ERR_RANGE);
  CHECK(out.kind == PV_DEF_ENVELOPE && out.probability == 0.5); /* untouched */
}

/* Issue 19 finding 4: a noisy track above and below a level flipped it
 * passed, reached ("R 0.13 km, safe in 2 s"), passed.  Through the real
 * computation and conversion: while the tracks stay within their 3-sigma
 * of the level it follows each computation; once a track is below it by
 * more than its 3-sigma, it (and every level above) stays passed, at the
 * time first known, against a later computation from a track above it;
 * the consumer's validation takes every result; a new deployment forgets. */
TEST_CASE(a_passage_made_certain_by_the_track_holds)
{
  const double H = 3000.0, S3 = 150.0; /* the level; compute()'s 3-sigma */
  const double hs[] = { 3100.0, 2950.0, 3080.0, 2800.0, 3050.0 };
  static pio_passages_t ps;
  pio_passages_reset(&ps);
  (void)compute(-1, 0.0, NULL); /* the mission and scenario */
  pio_track_t tr[5];
  double h[5];
  uint32_t jH = 0;
  for (int k = 0; k < 5; k++) {
    tr[k] = (pio_track_t){ 0, 300.0 + k, 1.8e9 + 300.0 + k, { 0 }, S3, 1.5, (uint32_t)k + 1 };
    traj_state_from_track(&sc, 42.2, 111.5, mis.site.altitude_m + hs[k], 5.0, 0.0, -9.0,
                          tr[k].y);
    h[k] = traj_height_agl(&sc, tr[k].y);
    const pipe_result_t *r = compute(0, tr[k].t_rel_s, tr[k].y);
    to_msg(r, 0);
    for (uint32_t j = 0; j < msg.levels._length; j++)
      if (msg.levels._buffer[j].h_agl_m == H)
        jH = j;
    CHECK(msg.levels._buffer[jH].h_agl_m == H);
    fp_LevelState computed = msg.levels._buffer[jH].state;
    pio_passages_apply(&ps, &msg, &tr[k], h[k], k ? &tr[k - 1] : NULL, k ? h[k - 1] : (double)NAN,
                       true);
    char why[1100] = "";
    if (from_msg(why, sizeof why) != FP_OK)
      harness_fail(__FILE__, __LINE__, "track %d: %s", k, why);
    fp_LevelState held = msg.levels._buffer[jH].state;
    printf("track %d at %.0f m: level %.0f m computed %d, published %d\n", k, h[k], H,
           (int)computed, (int)held);
    if (k < 3) {
      /* not yet certain: as computed (reached from a start above it) */
      CHECK(held == computed);
      CHECK(isinf(ps.certain_below_h_m) || ps.certain_below_h_m >= H);
    }
    if (k == 3) {
      CHECK_NEAR(ps.certain_below_h_m, h[3] + S3, 1e-6, "the track plus its 3-sigma");
      CHECK(computed == fp_LEVEL_PASSED && held == fp_LEVEL_PASSED);
      /* between the last track above (3080 m at 302 s) and this one */
      CHECK_NEAR(msg.levels._buffer[jH].passed_time_s,
                 302.0 + (h[2] - H) / (h[2] - h[3]) * 1.0, 1e-9, "linear in height");
    }
    if (k == 4) {
      /* the noisy track above: the computation reaches the level again,
       * the published pipeline keeps it passed, at the same time */
      CHECK(computed == fp_LEVEL_REACHED && held == fp_LEVEL_PASSED);
      CHECK_NEAR(msg.levels._buffer[jH].passed_time_s,
                 302.0 + (h[2] - H) / (h[2] - h[3]) * 1.0, 1e-9, "the time first known");
      for (uint32_t j = 0; j < msg.levels._length; j++)
        if (msg.levels._buffer[j].h_agl_m > ps.certain_below_h_m)
          CHECK(msg.levels._buffer[j].state == fp_LEVEL_PASSED &&
                msg.levels._buffer[j].containment._length == 0 &&
                isnan(msg.levels._buffer[j].radius_m));
    }
  }
  /* a new deployment: nothing held, the computation's state again */
  pio_passages_reset(&ps);
  const pipe_result_t *r = compute(0, tr[4].t_rel_s, tr[4].y);
  to_msg(r, 0);
  pio_passages_apply(&ps, &msg, &tr[4], h[4], NULL, (double)NAN, true);
  CHECK(msg.levels._buffer[jH].state == fp_LEVEL_REACHED);
  /* a track of another body (the capsule's for a part it carries) makes
   * nothing certain for this one */
  pio_passages_apply(&ps, &msg, &tr[3], h[3], NULL, (double)NAN, false);
  CHECK_NEAR(ps.certain_below_h_m, h[4] + S3, 1e-6, "its own track's, not the other's");
}

/* One staleness rule for every taker of HelicopterState (mio_heli_newer):
 * only a strictly newer sample passes; an equal or older one is counted as
 * helicopter_stale and nothing else. */
TEST_CASE(a_helicopter_sample_not_newer_is_stale)
{
  fpn_counters_t c;
  memset(&c, 0, sizeof c);
  fp_HelicopterState m;
  memset(&m, 0, sizeof m);
  fp_strcpy(m.helicopter_id, sizeof m.helicopter_id, "heli-1");
  m.seq = 7;
  CHECK(mio_heli_newer(&c, "test", &m, 100.5, 100.0));
  CHECK(c.n_reasons == 0 && c.accepted == 0);
  CHECK(!mio_heli_newer(&c, "test", &m, 100.0, 100.0));
  CHECK(!mio_heli_newer(&c, "test", &m, 99.0, 100.0));
  CHECK(c.n_reasons == 1 && strcmp(c.r[0].reason, "helicopter_stale") == 0 && c.r[0].count == 2);
  CHECK(c.accepted == 0);
}

/* The run-long id list of the closing counts: each id once, in the order
 * first seen, found again; full at MIO_MAX_HELIS, and a full list still
 * finds the ids it holds. */
TEST_CASE(the_closing_counts_list_each_helicopter_once)
{
  static char ids[MIO_MAX_HELIS][33];
  size_t n = 0;
  CHECK(mio_id_index(ids, &n, "heli-1") == 0 && n == 1);
  CHECK(mio_id_index(ids, &n, "heli-2") == 1 && n == 2);
  CHECK(mio_id_index(ids, &n, "heli-1") == 0 && n == 2);
  char id[33];
  for (int k = 2; k < MIO_MAX_HELIS; k++) {
    snprintf(id, sizeof id, "h%d", k);
    CHECK(mio_id_index(ids, &n, id) == k);
  }
  CHECK(n == MIO_MAX_HELIS);
  CHECK(mio_id_index(ids, &n, "one-too-many") == -1 && n == MIO_MAX_HELIS);
  CHECK(mio_id_index(ids, &n, "heli-2") == 1);
  snprintf(id, sizeof id, "h%d", MIO_MAX_HELIS - 1);
  CHECK(mio_id_index(ids, &n, id) == MIO_MAX_HELIS - 1);
}
