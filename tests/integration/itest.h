/*
 * Helpers of the integration tests: real processes on a private DDS domain,
 * traffic on loopback only.
 */
#ifndef FP_ITEST_H
#define FP_ITEST_H

#include <stdbool.h>
#include <stdint.h>
#include <sys/types.h>

#include <dds/dds.h>

#include "flight_pipeline.h"

/* Domain ids itest_domain() chooses from (Cyclone's default port mapping
 * ends at 232; the fixed-domain tools, demo 42 and benches 43/44, and the
 * namespace test's 7 lie below). */
#define ITEST_DOMAIN_FIRST 100
#define ITEST_DOMAIN_LAST 230

/* CYCLONEDDS_URI for this process and its children: interface lo, no
 * multicast, the peer 127.0.0.1, participant index auto. */
void itest_loopback(void);

/* A DDS domain id of this test process's own among every test run on the
 * machine: the first id N in ITEST_DOMAIN_FIRST..LAST whose lock file
 * /tmp/fp-test-domain-<N>.lock this process can flock exclusively.  The
 * first call takes the lock, later calls return the same id.  The lock is
 * released when this process and every child started after the first call
 * have exited (they inherit the descriptor, so a child left running keeps
 * its domain from the next run).  Fails the test (-1) when every id is
 * taken.  tests/deploy/test_install.sh takes the same locks. */
int itest_domain(void);

/* The test process's simulated clock for runs with the telemetry
 * simulator: ITEST_TIME_SCALE times real time, agreeing with the system
 * clock when first asked.  itest_clock_arg() is its --clock spec (static
 * storage) for every process the test starts; itest_clock_now() is now on
 * it, for the samples the test writes itself; itest_clock_wait(t) sleeps
 * until it reaches t. */
#define ITEST_TIME_SCALE 20.0
char *itest_clock_arg(void);
double itest_clock_now(void);
void itest_clock_wait(double t_utc_s);

/* itest_domain() in decimal, for an argv built at run time (static storage,
 * never NULL: "-1" when no domain could be reserved). */
char *itest_domain_arg(void);

/* A folder of this process's own under /tmp (mkdtemp /tmp/fp-itest-XXXXXX),
 * created on the first call and removed with its contents at exit; NULL
 * (the test failed) when it cannot be created. */
const char *itest_tmpdir(void);

/* Quiescence of the predictor's pipelines, told from their content: every
 * computation publishes a new seq, the 1 s republication of unchanged
 * pipelines (predictor run --republish-period) repeats seq and
 * valid_from_utc_s.  Settled means no new seq for quiet_s and, since the
 * last new one, a republication of each of n bodies (so the predictor is
 * alive and idle, not merely slow). */
#define ITEST_SETTLE_MAX_BODIES 8
typedef struct itest_settle {
  int n;
  char body[ITEST_SETTLE_MAX_BODIES][33];
  uint64_t seq[ITEST_SETTLE_MAX_BODIES];
  bool republished[ITEST_SETTLE_MAX_BODIES];
  double last_new_mono_s;       /* fp_mono_s() of the last new seq */
} itest_settle_t;

void itest_settle_init(itest_settle_t *q);
/* One pipeline sample (valid data) of body with seq. */
void itest_settle_see(itest_settle_t *q, const char *body, uint64_t seq);
bool itest_settled(const itest_settle_t *q, int n_bodies, double quiet_s);

/* Start argv[0] with argv; its stdout goes to out_path (NULL: /dev/null). */
pid_t itest_spawn(char *const argv[], const char *out_path);

/* Send sig, reap, and return the wait status (-1 if pid <= 0). */
int itest_stop(pid_t pid, int sig);

/* Geodetic point at ENU (e, n) of the frame with origin (olat, olon, oalt),
 * h above the origin's height along the local vertical. */
void itest_point(double olat, double olon, double oalt, double e, double n, double h,
                 double *lat, double *lon, double *alt);

/* The newest advisory on reader rd for helicopter id (NULL: any) answering a
 * sample at min_t_utc_s or later (not its seq: the monitor re-advises, with
 * a new seq, whenever the pipelines are written, republications included),
 * taking every sample until one came or timeout_s passed.  *out is a copy
 * whose bodies point into bodies[] (room for 8, the IDL bound); false when
 * none came. */
bool itest_advisory(dds_entity_t rd, const char *id, double min_t_utc_s, fp_SafetyAdvisory *out,
                    fp_BodyAdvice *bodies, double timeout_s);

/* *keep = *p with its levels copied into lv (room for p's levels), no
 * crossings and no levels' containment radii (they point into the loan): a
 * pipeline the test keeps after the loan is returned. */
void itest_keep_pipeline(fp_FlightPipeline *keep, fp_PipelineLevel *lv,
                         const fp_FlightPipeline *p);

/* The newest capsule pipeline on reader rd, taking every sample until one
 * came or timeout_s passed, from deployment dep_seq (0: any) with a level
 * at h_agl_m that the trajectories reached (NAN: any with a level): kept
 * in *keep with its levels in lv (room for fp_MAX_PIPELINE_LEVELS), that
 * level (the first with NAN) copied to *level; false (nothing changed)
 * when none came. */
bool itest_capsule_level(dds_entity_t rd, uint32_t dep_seq, double h_agl_m, double timeout_s,
                         fp_FlightPipeline *keep, fp_PipelineLevel *lv, fp_PipelineLevel *level);

/* The count of reject `reason` (NULL: the accepted count) in the newest
 * NodeStatus of node `node` (NULL: any node) on reader rd, read (not taken,
 * so that a later call sees it again); 0 when there is none.  A status
 * whose node name is not its writer's (fpn_status_forged) is passed over. */
uint64_t itest_status_count(dds_entity_t rd, const char *node, const char *reason);

#endif
