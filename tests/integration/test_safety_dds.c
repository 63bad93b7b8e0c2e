/*
 * The safety monitor and the predictor as real processes on a DDS domain of
 * the test process's own (itest_domain(); loopback): a helicopter flown into the capsule's pipeline before
 * its safe time is told "at risk" with an escape heading away from the
 * capsule; after the safe time the capsule is "safe by time"; when the
 * predictor dies, the advisory becomes "no data", never "safe".
 */
#define _POSIX_C_SOURCE 200809L
#include "harness.h"

#include <dds/dds.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>

#include "flight_pipeline.h"
#include "fp/node.h"
#include "itest.h"

static const fp_BodyAdvice *body(const fp_SafetyAdvisory *a, const char *name)
{
  for (uint32_t k = 0; k < a->bodies._length; k++)
    if (strcmp(a->bodies._buffer[k].body, name) == 0)
      return &a->bodies._buffer[k];
  return NULL;
}

TEST_CASE(at_risk_then_safe_by_time_then_no_data)
{
  itest_loopback();
  int domain = itest_domain();
  static char p0[] = PREDICTOR_EXE, p1[] = "run", p2[] = "--domain", p4[] = "--lease",
              p5[] = "0.5", p6[] = "--samples", p7[] = "200";
  char *pargv[] = { p0, p1, p2, itest_domain_arg(), p4, p5, p6, p7, NULL };
  static char s0[] = SAFETY_EXE, s1[] = "--domain", s3[] = "--max-age", s4[] = "3600";
  char *sargv[] = { s0, s1, itest_domain_arg(), s3, s4, NULL };
  pid_t pred = itest_spawn(pargv, NULL), safe = itest_spawn(sargv, NULL);
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  CHECK(pp > 0);
  dds_qos_t *qs = fpn_qos(FPN_QOS_STATE, 0), *qt = fpn_qos(FPN_QOS_STREAM, 0);
  dds_qos_t *qo = fpn_qos(FPN_QOS_OWNED, 0); /* exclusive: the outputs' profile */
  dds_entity_t rd_pipe = dds_create_reader(
      pp, dds_create_topic(pp, &fp_FlightPipeline_desc, FPN_TOPIC_PIPELINE, NULL, NULL), qo, NULL);
  dds_entity_t rd_adv = dds_create_reader(
      pp, dds_create_topic(pp, &fp_SafetyAdvisory_desc, FPN_TOPIC_ADVISORY, NULL, NULL), qo, NULL);
  dds_entity_t wr_dep = dds_create_writer(
      pp, dds_create_topic(pp, &fp_DeploymentEvent_desc, FPN_TOPIC_DEPLOYMENT, NULL, NULL), qs, NULL);
  dds_entity_t wr_heli = dds_create_writer(
      pp, dds_create_topic(pp, &fp_HelicopterState_desc, FPN_TOPIC_HELICOPTER, NULL, NULL), qt, NULL);
  dds_delete_qos(qs);
  dds_delete_qos(qt);
  dds_delete_qos(qo);
  /* deployment long enough ago that every sample below lies in the
   * clock's past (samples from the future are rejected: their own case) */
  double origin = fpn_now_utc() - 2000.0;
  fp_DeploymentEvent e = { "change5", 1, /* the built-in mission's key */
                           origin, 42.03, 111.36, 11000.0, 125.0, -80.0, 70.0 };
  dds_sleepfor(DDS_MSECS(500));
  CHECK(dds_write(wr_dep, &e) == 0);
  /* The capsule pipeline anchored by that event: its 2 km level. */
  static fp_FlightPipeline capsule;
  static fp_PipelineLevel cap_lv[fp_MAX_PIPELINE_LEVELS];
  fp_PipelineLevel l2 = { 0 };
  CHECK(itest_capsule_level(rd_pipe, 1, 2000.0, 60.0, &capsule, cap_lv, &l2) &&
        l2.radius_m > 500.0);
  /* 300 m east of the capsule's expected position at 2 km, 100 s after deployment. */
  fp_HelicopterState h = { "rescue-1", 1, origin + 100.0, 0, 0, 0, 0, 0, 0 };
  itest_point(capsule.origin_latitude_deg, capsule.origin_longitude_deg,
              capsule.origin_altitude_m, l2.east_m + 300.0, l2.north_m, 2000.0, &h.latitude_deg,
              &h.longitude_deg, &h.altitude_m);
  CHECK(dds_write(wr_heli, &h) == 0);
  fp_SafetyAdvisory a;
  fp_BodyAdvice bb[8];
  CHECK(itest_advisory(rd_adv, NULL, h.t_utc_s, &a, bb, 30.0));
  const fp_BodyAdvice *cap = body(&a, "capsule");
  CHECK(cap != NULL);
  if (cap) {
    printf("at %.0f s: capsule %d, %s; escape %.1f deg\n", a.t_utc_s - origin, cap->verdict,
           cap->reason, cap->escape_heading_deg);
    CHECK(a.overall == fp_AT_RISK && cap->verdict == fp_AT_RISK);
    CHECK_NEAR(cap->escape_heading_deg, 90.0, 2.0, "away from the capsule: east");
    CHECK_NEAR(cap->distance_m, 300.0, 5.0, "placed 300 m away");
    CHECK_NEAR(a.h_agl_m, 2000.0, 1.0, "placed at 2 km");
  }
  /* After the capsule's safe time at 2 km: safe by time for the capsule. */
  h.seq = 2;
  h.t_utc_s = origin + l2.safe_time_s + 20.0;
  CHECK(dds_write(wr_heli, &h) == 0);
  CHECK(itest_advisory(rd_adv, NULL, h.t_utc_s, &a, bb, 30.0));
  cap = body(&a, "capsule");
  CHECK(cap && cap->verdict == fp_SAFE_BY_TIME);
  /* The predictor dies: once its lease ends, no data, never safe.  A new
   * state every 0.2 s until the answer is "no data" (the lease is 0.5 s;
   * how long it took is a figure, 30 s only bounds a monitor that never
   * notices). */
  itest_stop(pred, SIGKILL);
  double t_kill = fp_mono_s();
  bool got = false;
  while (fp_mono_s() - t_kill < 30.0 && !got) {
    h.seq++;
    h.t_utc_s += 1.0;
    CHECK(dds_write(wr_heli, &h) == 0);
    got = itest_advisory(rd_adv, NULL, h.t_utc_s, &a, bb, 0.2) && a.overall == fp_NO_DATA;
  }
  printf("FIGURE no_data_advisory_after_sigkill_s %.3f\n", fp_mono_s() - t_kill);
  CHECK(got);
  cap = got ? body(&a, "capsule") : NULL;
  CHECK(cap && cap->verdict == fp_NO_DATA);
  int status = itest_stop(safe, SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  dds_delete(pp);
}

/* Review item 5: 300 distinct helicopter ids filled the 256 slots for good,
 * and a new helicopter got no advisory until a restart.  Now a helicopter
 * not heard for --max-age gives up its slot. */
TEST_CASE(stale_helicopters_give_their_slots_to_new_ones)
{
  itest_loopback();
  int domain = itest_domain();
  static char s0[] = SAFETY_EXE, s1[] = "--domain", s3[] = "--max-age", s4[] = "2";
  char *sargv[] = { s0, s1, itest_domain_arg(), s3, s4, NULL };
  pid_t safe = itest_spawn(sargv, NULL);
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  CHECK(pp > 0);
  dds_entity_t rd_adv = fpn_reader(pp, FPN_T_ADVISORY, -1);
  dds_entity_t wr_heli = fpn_writer(pp, FPN_T_HELICOPTER, 0, 0);
  CHECK(rd_adv > 0 && wr_heli > 0);
  dds_sleepfor(DDS_MSECS(800));
  double t = fpn_now_utc();
  for (int i = 0; i < 300; i++) {
    fp_HelicopterState h = { "", 1, t, 42.1, 111.4, 3000.0, 0, 0, 0 };
    snprintf(h.helicopter_id, sizeof h.helicopter_id, "h%03d", i);
    CHECK(dds_write(wr_heli, &h) == 0);
  }
  /* every one of the first 256 is answered, none of the rest */
  int answered[300] = { 0 };
  double t0 = fp_mono_s();
  int n_ans = 0;
  while (fp_mono_s() - t0 < 20.0 && n_ans < 256) {
    void *ptrs[64] = { NULL };
    dds_sample_info_t info[64];
    int n = dds_take(rd_adv, ptrs, info, 64, 64);
    for (int i = 0; i < n; i++) {
      const fp_SafetyAdvisory *a = ptrs[i];
      int k;
      if (info[i].valid_data && sscanf(a->helicopter_id, "h%d", &k) == 1 && k >= 0 && k < 300 &&
          !answered[k]++) {
        n_ans++;
        CHECK(a->overall == fp_NO_DATA); /* no predictor here: never safe */
      }
    }
    if (n > 0)
      dds_return_loan(rd_adv, ptrs, n);
    else
      dds_sleepfor(DDS_MSECS(20));
  }
  dds_sleepfor(DDS_MSECS(300));
  int late = 0;
  for (int k = 256; k < 300; k++)
    late += answered[k] != 0;
  printf("%d of 300 answered while all were fresh, %d beyond the 256 slots\n", n_ans, late);
  CHECK(n_ans == 256 && late == 0);
  /* 2 s later they are all stale: a newcomer is answered */
  dds_sleepfor(DDS_MSECS(2500));
  fp_HelicopterState nh = { "newcomer", 1, fpn_now_utc(), 42.1, 111.4, 3000.0, 0, 0, 0 };
  CHECK(dds_write(wr_heli, &nh) == 0);
  bool got = false;
  t0 = fp_mono_s();
  while (fp_mono_s() - t0 < 20.0 && !got) {
    void *ptrs[16] = { NULL };
    dds_sample_info_t info[16];
    int n = dds_take(rd_adv, ptrs, info, 16, 16);
    for (int i = 0; i < n; i++)
      got = got || (info[i].valid_data &&
                    strcmp(((const fp_SafetyAdvisory *)ptrs[i])->helicopter_id, "newcomer") == 0);
    if (n > 0)
      dds_return_loan(rd_adv, ptrs, n);
    else
      dds_sleepfor(DDS_MSECS(20));
  }
  CHECK(got);
  int status = itest_stop(safe, SIGTERM);
  CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  dds_delete(pp);
}

/* The capsule's newest pipeline of deployment seq 1 from track seq `want`
 * or later (0: the deployment's own); its level at height h into *lv.
 * False on timeout. */
static bool capsule_from_track(dds_entity_t rd, uint32_t want, double h, fp_PipelineLevel *lv,
                               double timeout)
{
  double t0 = fp_mono_s();
  bool got = false;
  while (fp_mono_s() - t0 < timeout && !got) {
    void *ptrs[8] = { NULL };
    dds_sample_info_t info[8];
    int n = dds_take(rd, ptrs, info, 8, 8);
    for (int i = 0; i < n; i++) {
      const fp_FlightPipeline *p = ptrs[i];
      if (info[i].valid_data && strcmp(p->body, "capsule") == 0 && p->track_seq >= want &&
          p->deployment_seq == 1 && p->status == fp_PIPELINE_OK)
        for (uint32_t k = 0; k < p->levels._length; k++)
          if (p->levels._buffer[k].h_agl_m == h) {
            *lv = p->levels._buffer[k];
            lv->containment._buffer = NULL;
            got = true;
          }
    }
    if (n > 0)
      dds_return_loan(rd, ptrs, n);
    if (!got)
      dds_sleepfor(DDS_MSECS(20));
  }
  return got;
}

/* Issue 19 finding 4 through the real predictor and monitor: a capsule
 * tracked above, within 3-sigma below, above, clearly below and above
 * again a helicopter at 2050 m.  Once the track is below by more than its
 * 3-sigma (150 m) the 2000 and 2100 m levels stay passed, and the monitor
 * keeps saying "safe by time" for the capsule at 2050 m, though the last
 * track is above it (before: reached again, the helicopter at risk).  The
 * noise is one a tracker states (sigma 50 m, 3-sigma 150 m), so no fix is an outlier
 * or an impossible climb to the tracking's gates (traj/tracking.h): each
 * step lies within them. */
TEST_CASE(a_passage_made_certain_holds_in_the_advice)
{
  itest_loopback();
  int domain = itest_domain();
  static char p0[] = PREDICTOR_EXE, p1[] = "run", p2[] = "--domain", p6[] = "--samples",
              p7[] = "200";
  char *pargv[] = { p0, p1, p2, itest_domain_arg(), p6, p7, NULL };
  static char s0[] = SAFETY_EXE, s1[] = "--domain", s3[] = "--max-age", s4[] = "3600";
  char *sargv[] = { s0, s1, itest_domain_arg(), s3, s4, NULL };
  pid_t pred = itest_spawn(pargv, NULL), safe = itest_spawn(sargv, NULL);
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  CHECK(pp > 0);
  dds_entity_t rd_pipe = fpn_reader(pp, FPN_T_PIPELINE, 0);
  dds_entity_t rd_adv = fpn_reader(pp, FPN_T_ADVISORY, 0);
  dds_entity_t wr_dep = fpn_writer(pp, FPN_T_DEPLOYMENT, 0, 0);
  dds_entity_t wr_track = fpn_writer(pp, FPN_T_TRACK, 0, 0);
  dds_entity_t wr_heli = fpn_writer(pp, FPN_T_HELICOPTER, 0, 0);
  CHECK(rd_pipe > 0 && rd_adv > 0 && wr_dep > 0 && wr_track > 0 && wr_heli > 0);
  double origin = fpn_now_utc() - 2000.0;
  fp_DeploymentEvent e = { "change5", 1, origin, 42.03, 111.36, 11000.0, 125.0, -80.0, 70.0 };
  dds_sleepfor(DDS_MSECS(500));
  CHECK(dds_write(wr_dep, &e) == 0);
  const double site = 1260.0; /* the built-in mission's */
  const double hs[] = { 2100.0, 1990.0, 2080.0, 1840.0, 2030.0 };
  fp_PipelineLevel lv = { 0 };
  /* the deployment applied first: a track before it has no time origin */
  CHECK(capsule_from_track(rd_pipe, 0, 2000.0, &lv, 60.0));
  for (uint32_t k = 0; k < 5; k++) {
    fp_BodyTrack tr = { "capsule", k + 1, origin + 300.0 + k, 42.035, 111.50, site + hs[k],
                        5.0, 0.0, -14.0, 50.0, 0.5, "test" };
    CHECK(dds_write(wr_track, &tr) == 0);
    CHECK(capsule_from_track(rd_pipe, k + 1, 2000.0, &lv, 60.0));
    /* a helicopter right over the track's point at 2050 m, just after it */
    fp_HelicopterState h = { "rescue-1", k + 1, tr.t_utc_s + 0.5, 42.035, 111.50,
                             site + 2050.0, 0, 0, 0 };
    CHECK(dds_write(wr_heli, &h) == 0);
    fp_SafetyAdvisory a;
    fp_BodyAdvice bb[8];
    CHECK(itest_advisory(rd_adv, NULL, h.t_utc_s, &a, bb, 30.0));
    const fp_BodyAdvice *cap = body(&a, "capsule");
    /* the monitor may answer on the pipeline before ours and re-advise
     * when this one reaches it: from the passage on, wait for "safe" */
    double w0 = fp_mono_s();
    while (k >= 3 && cap && cap->verdict != fp_SAFE_BY_TIME && fp_mono_s() - w0 < 30.0 &&
           itest_advisory(rd_adv, NULL, h.t_utc_s, &a, bb, 1.0))
      cap = body(&a, "capsule");
    CHECK(cap != NULL);
    if (!cap)
      break;
    printf("track at %.0f m: the 2000 m level %s; capsule %d (%s)\n", hs[k],
           lv.state == fp_LEVEL_PASSED ? "passed" : "not passed", cap->verdict, cap->reason);
    if (k >= 3) {
      CHECK(lv.state == fp_LEVEL_PASSED);
      CHECK_NEAR(lv.passed_time_s, 302.0 + 80.0 / 240.0, 0.05,
                 "between the 2080 m and 1840 m tracks, and kept");
      CHECK(cap->verdict == fp_SAFE_BY_TIME && strstr(cap->reason, "passed"));
    }
  }
  CHECK(WIFEXITED(itest_stop(safe, SIGTERM)));
  CHECK(WIFEXITED(itest_stop(pred, SIGTERM)));
  dds_delete(pp);
}
