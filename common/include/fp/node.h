/*
 * Node plumbing shared by the DDS processes: participant, the project's QoS
 * profiles (docs/topics.md), signal handling, input-reject counters with
 * rate-limited logging, and UTC time.  Only node code includes this (it
 * pulls in Cyclone DDS); the libraries stay free of DDS.
 */
#ifndef FP_NODE_H
#define FP_NODE_H

#include <dds/dds.h>
#include <stdbool.h>
#include <stdint.h>

#include "flight_pipeline.h"
#include "fp/clock.h"
#include "fp/text.h"

struct fpn_counters;

/* Topic names: the stable interface other range software subscribes to. */
#define FPN_TOPIC_DEPLOYMENT "DeploymentEvent"
#define FPN_TOPIC_TRACK "BodyTrack"
#define FPN_TOPIC_WIND "WindSounding"
#define FPN_TOPIC_HELICOPTER "HelicopterState"
#define FPN_TOPIC_PIPELINE "FlightPipeline"
#define FPN_TOPIC_STATUS "NodeStatus"
#define FPN_TOPIC_ADVISORY "SafetyAdvisory"
#define FPN_TOPIC_ROUTE "SearchRoute"
#define FPN_TOPIC_ROUTE_REQUEST "RouteRequest"

/* QoS profiles.  The caller deletes the returned dds_qos_t. */
typedef enum fpn_qos_kind {
  FPN_QOS_STATE,    /* reliable, transient-local, keep-last 1 per instance:
                       latest-state topics a late joiner must get at once
                       (DeploymentEvent, WindSounding, NodeStatus) */
  FPN_QOS_OWNED,    /* FPN_QOS_STATE with exclusive ownership: the outputs
                       a range may run hot-standby copies of (FlightPipeline,
                       SafetyAdvisory, SearchRoute); readers take the
                       strongest live writer's samples */
  FPN_QOS_STREAM    /* reliable, volatile, keep-last 8 per instance for
                       writers; fpn_reader() keeps all, bounded (below):
                       telemetry streams where only fresh samples matter
                       (BodyTrack, HelicopterState, RouteRequest) */
} fpn_qos_kind_t;

/* lease_s > 0 adds manual-by-topic liveliness with that lease: the writer
 * counts as alive only while it writes or its process's main loop calls
 * fpn_tick(), so readers learn that a writer died, stopped or hung.  This
 * is the writers' profile; fpn_reader() adjusts the history of stream
 * readers (keep-all) and bounds every reader. */
dds_qos_t *fpn_qos(fpn_qos_kind_t kind, double lease_s);

/* Every reader fpn_reader() creates holds at most this many instances
 * (keys): a writer inventing keys cannot grow a process's memory without
 * bound (docs/topics.md: what happens past the limit). */
#define FPN_READER_MAX_INSTANCES 4096

/* The project's topics, each with its one QoS profile (docs/topics.md), so
 * that every process creates them alike. */
typedef enum fpn_topic_id {
  FPN_T_DEPLOYMENT, FPN_T_TRACK, FPN_T_WIND, FPN_T_HELICOPTER, FPN_T_PIPELINE,
  FPN_T_STATUS, FPN_T_ADVISORY, FPN_T_ROUTE, FPN_T_ROUTE_REQUEST, FPN_T_COUNT
} fpn_topic_id_t;

const char *fpn_topic_name(fpn_topic_id_t t);

/*
 * A reader or writer of a project topic with that topic's QoS (creating the
 * topic on pp).  history: 0 keeps the profile's depth (for a reader of a
 * stream topic: all), n > 0 keeps the last n per instance, n < 0 keeps all.
 * A reader that keeps all holds at most the topic's sample limit
 * (docs/topics.md); past it, a reliable writer's further samples wait
 * (flow control) until the process takes, rather than overwrite older
 * ones.  lease_s > 0 sets the writer's manual-by-topic liveliness lease
 * (and makes a dead writer's instances NO_WRITERS, not disposed) and
 * registers the writer with fpn_tick(); strength is its ownership strength
 * on an owned topic (the primary of a hot-standby pair is the stronger).
 * A NodeStatus reader reads every status partition ("fp.status.*");
 * NodeStatus writers come from fpn_status_writer() only (fpn_writer
 * refuses them).  Negative on failure (a DDS code).
 */
dds_entity_t fpn_reader(dds_entity_t pp, fpn_topic_id_t t, int history);
dds_entity_t fpn_writer(dds_entity_t pp, fpn_topic_id_t t, double lease_s, int strength);

/*
 * Liveliness that means "working".  Call fpn_tick() once per iteration of
 * the process's main loop: it asserts the liveliness of every writer
 * fpn_writer() made with a lease (at most every tenth of its lease; each
 * dds_write asserts it too), checks dds_assert_liveliness's result (a
 * failure is logged, at most once per 10 s per writer), and warns when the
 * loop went longer than half the shortest lease between two calls.  So a
 * process whose main loop stops (SIGSTOP, or a main thread stuck while
 * Cyclone's threads run on) loses its outputs' liveliness within the lease,
 * and a hot standby's samples take over.  A computation inside one
 * iteration (the predictor's ~0.1 s pipelines) must stay shorter than the
 * lease, or readers count the writer dead while it computes.
 * Test-only hook: with FP_TEST_HOOKS=1 in the environment,
 * fpn_install_signals() makes SIGUSR1 park the main loop inside its next
 * fpn_tick() (no more assertions; DDS's threads run on) until SIGINT or
 * SIGTERM; without it SIGUSR1 keeps its default action.  Never set it in
 * operation.
 */
void fpn_tick(void);

/*
 * NodeStatus only as oneself.  A process of role ROLE ("predictor",
 * "safety_monitor", "route_planner") writes NodeStatus in partition
 * "fp.status.ROLE" (FPN_STATUS_PARTITION_PREFIX ROLE), which the DDS
 * Security permissions of identity ROLE alone may publish in
 * (deploy/security/make-dev-pki), and its node name must be ROLE or start
 * with "ROLE-" (hot standby: predictor-a, predictor-b).  Readers check each
 * sample against the partition of the writer that wrote it
 * (fpn_status_forged).  Without DDS Security, anyone may write in any
 * partition: the rule then only catches mistakes.
 */
#define FPN_STATUS_PARTITION_PREFIX "fp.status."

/* NULL when node may report its status in partition part, else why not
 * (in buf, len bytes). */
const char *fpn_status_name_check(const char *part, const char *node, char *buf, size_t len);

/* The NodeStatus writer of a process of that role with that node name;
 * DDS_RETCODE_BAD_PARAMETER (message printed) when node_name breaks the
 * rule above, another negative DDS code (a refusal by DDS Security:
 * DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) when the writer cannot be made. */
dds_entity_t fpn_status_writer(dds_entity_t pp, const char *role, const char *node_name);

/* NULL when NodeStatus sample s, read from rd with info, was written in the
 * status partition of its own node name; else the reason (in buf): another
 * role's partition, no status partition, or a writer no longer known.
 * Readers reject (or mark) such samples. */
const char *fpn_status_forged(dds_entity_t rd, const dds_sample_info_t *info,
                              const fp_NodeStatus *s, char *buf, size_t len);

/* The options every monitoring process (safety monitor, route planner)
 * takes; defaults from fpn_node_opts_default(). */
typedef struct fpn_node_opts {
  const char *config;       /* --config FILE; NULL: the embedded mission */
  int domain;               /* --domain N; -1: Cyclone's default */
  double max_age_s;         /* --max-age S: pipelines older than this are stale */
  double status_period_s;   /* --status-period S */
  double lease_s;           /* --lease S: liveliness lease of the output */
  int strength;             /* --strength N: ownership strength of the output */
  const char *node_name;    /* --node-name NAME: the NodeStatus key (the
                               process's role or ROLE-..., see fpn_status_writer) */
  fp_clock_t clock;         /* --clock SPEC: system (default) or sim:ORIGIN:SCALE */
  double max_skew_s;        /* --max-skew S: message times further ahead are rejected */
} fpn_node_opts_t;

fpn_node_opts_t fpn_node_opts_default(const char *node);

/* getopt_long entries for those options ('c', 'd', 'a', 'p', 'l', 's', 'N',
 * 'C', 'K'), to copy at the start of a process's table. */
#define FPN_NODE_LONGOPTS                                                     \
  { "config", required_argument, NULL, 'c' },                                 \
  { "domain", required_argument, NULL, 'd' },                                 \
  { "max-age", required_argument, NULL, 'a' },                                \
  { "status-period", required_argument, NULL, 'p' },                          \
  { "lease", required_argument, NULL, 'l' },                                  \
  { "strength", required_argument, NULL, 's' },                               \
  { "node-name", required_argument, NULL, 'N' },                              \
  { "clock", required_argument, NULL, 'C' },                                  \
  { "max-skew", required_argument, NULL, 'K' }
#define FPN_NODE_SHORTOPTS "c:d:a:p:l:s:N:C:K:"
#define FPN_NODE_USAGE                                                          \
  "  --config FILE    mission file (default: the embedded default mission)\n"   \
  "  --domain N       DDS domain (default: Cyclone's, or CYCLONEDDS_URI's)\n"    \
  "  --max-age S      a pipeline whose newest input is older is stale, and a\n"  \
  "                   helicopter not heard for S is forgotten (60)\n"           \
  "  --status-period S  NodeStatus period (1)\n"                                \
  "  --lease S        liveliness lease of the output (1): its main loop must\n"  \
  "                   go round within it\n"                                     \
  "  --strength N     ownership strength of the output (hot standby: the\n"     \
  "                   primary is stronger; 0)\n"                                \
  "  --node-name NAME NodeStatus key: the process's name, or it and \"-...\"\n"  \
  "                   (default: the process's name)\n"                          \
  "  --clock SPEC     the clock it reasons on: system (default), or\n"          \
  "                   sim:ORIGIN_UTC_S:SCALE for a faster-than-real-time run\n" \
  "  --max-skew S     message times more than S ahead of the clock are\n"       \
  "                   rejected (5)\n"

/* Handle getopt_long's c and optarg if c is one of those options: 1 when
 * handled, 0 when not one of them, -1 when the value is bad (the message,
 * naming node, option and allowed range, is printed). */
int fpn_node_option(int c, const char *arg, const char *node, fpn_node_opts_t *o);

/* Take the samples of reader rd and hand each valid one to fn with ctx;
 * *changed (may be NULL) is set true when fn returned true for any of them
 * (the samples changed something), else false.  Takes at most
 * FPN_TAKE_MAX samples a call, so that a flood cannot keep it from
 * returning (the rest wait in the reader for the next call).  The loans
 * are returned before it returns.  DDS_RETCODE_OK, or dds_take's error
 * (samples handed to fn before it still count in *changed). */
#define FPN_TAKE_MAX 4096
dds_return_t fpn_take_each(dds_entity_t rd, bool (*fn)(void *ctx, const void *sample), void *ctx,
                           bool *changed);

/* fpn_take_each() again every poll_s until fn returned true for a sample
 * (that call's samples all handed to fn first) or timeout_s passed: true
 * when one did.  For tools and tests that wait for an answer; a process's
 * loop waits on its waitset instead. */
bool fpn_take_until(dds_entity_t rd, bool (*fn)(void *ctx, const void *sample), void *ctx,
                    double timeout_s, double poll_s);

/* Count a failed fpn_take_each() (rc < 0) as a reject of reason
 * "take_error" of topic `what`; nothing when rc >= 0. */
void fpn_reject_take(struct fpn_counters *c, const char *node, const char *what, dds_return_t rc);

/* Seconds from 0.05 to 86400 for option opt of node; -1 (message printed
 * naming node, option and range) when arg is not that. */
int fpn_parse_seconds(const char *node, const char *opt, const char *arg, double *out);

/* Domain id from --domain (negative: Cyclone's default, or CYCLONEDDS_URI). */
dds_entity_t fpn_participant(int domain);

/* SIGINT / SIGTERM set a flag; fpn_stop_requested() reads it.  With
 * FP_TEST_HOOKS=1, also the test-only SIGUSR1 hook (fpn_tick).  0, or -1
 * when a handler cannot be installed (errno set). */
int fpn_install_signals(void);

/* A waitset on pp with a read condition on each of the n readers (any
 * sample state), attached with the reader as its argument.  Negative (a
 * DDS code) on failure, with nothing left behind. */
dds_entity_t fpn_waitset(dds_entity_t pp, const dds_entity_t *readers, int n);
bool fpn_stop_requested(void);

/* UTC now, seconds since the Unix epoch. */
double fpn_now_utc(void);


/*
 * Input accounting for NodeStatus: accepted samples and rejects by reason.
 * fpn_reject() counts and logs to stderr at most once per reason per 10 s
 * (saying how many were suppressed), so a flood of bad samples cannot flood
 * the log.
 */
#define FPN_MAX_REASONS 32
typedef struct fpn_counters {
  uint64_t accepted;
  uint64_t written, write_failed;   /* output samples */
  double write_log_s;               /* last failure logged (monotonic; 0: never) */
  uint64_t write_suppressed;
  int n_reasons;
  struct {
    char reason[33];
    uint64_t count;
    double last_log_s;
    uint64_t suppressed;
  } r[FPN_MAX_REASONS];
} fpn_counters_t;

void fpn_accept(fpn_counters_t *c);

/* dds_write(wr, sample), counted on c as written or failed; a failure is
 * logged (rate-limited like rejects) naming node and what.  True when
 * written. */
bool fpn_write(dds_entity_t wr, const void *sample, fpn_counters_t *c, const char *node,
               const char *what);
void fpn_reject(fpn_counters_t *c, const char *node, const char *reason, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Fill a NodeStatus sample from the counters (its rejected sequence points
 * into `buf`, which must have FPN_MAX_REASONS entries). */
void fpn_status_fill(fp_NodeStatus *st, const char *node, const char *health,
                     const char *clock, const fpn_counters_t *c, double last_compute_ms,
                     const char *detail, fp_RejectCount *buf);

/* Fill a NodeStatus from the counters with the clock in force and write it
 * on wr (a fpn_status_writer); a failed write is logged naming node (the
 * status is not an output sample: not counted in c).  True when written. */
bool fpn_status_publish(dds_entity_t wr, const char *node, const char *health,
                        const fp_clock_t *clock, const fpn_counters_t *c,
                        double last_compute_ms, const char *detail);


/* A number option of a tool in [lo, hi]: its value; on a bad one prints
 * "NODE: OPT ARG: expected a number from LO to HI" and sets *bad. */
double fpn_parse_double(const char *node, const char *opt, const char *arg, double lo,
                        double hi, int *bad);

/* A publisher's clock from its --clock SPEC (clock_arg, NULL: not given)
 * and --time-scale K (have_scale): they must agree; K alone means sim:NOW:K,
 * neither the system clock.  Returns 0, or prints naming the option and
 * returns 2 (the exit status of a bad argument). */
int fpn_publisher_clock(const char *node, const char *clock_arg, bool have_scale, double scale,
                        fp_clock_t *clock);

/* The options every publisher of inputs takes (telemetry_sim, fp_replay):
 * --domain N (0 to 232; -1, not given: Cyclone's default), --clock SPEC
 * and --time-scale K, for fpn_publisher_clock(). */
typedef struct fpn_publisher_opts {
  int domain;
  const char *clock_arg; /* NULL: not given */
  double scale;
  bool have_scale;
} fpn_publisher_opts_t;
#define FPN_PUBLISHER_OPTS_UNSET { -1, NULL, 1.0, false }
/* getopt_long entries for them ('d', 'C', 'k'). */
#define FPN_PUBLISHER_LONGOPTS                                                \
  { "domain", required_argument, NULL, 'd' },                                 \
  { "clock", required_argument, NULL, 'C' },                                  \
  { "time-scale", required_argument, NULL, 'k' }
/* getopt_long() that takes them into *o itself: returns the next other
 * option character, -1 at the end, or FPN_BAD_VALUE after a bad value
 * (printed as fpn_parse_double() does: exit 2). */
#define FPN_BAD_VALUE (-2)
struct option;
int fpn_publisher_getopt(const char *node, int argc, char **argv, const char *shortopts,
                         const struct option *opts, fpn_publisher_opts_t *o);

/* A publisher's participant and writers: deployment, wind, track, and with
 * helicopters the helicopter states. */
typedef struct fpn_publisher {
  dds_entity_t pp, wr_dep, wr_wind, wr_track, wr_heli;
} fpn_publisher_t;

/* Start a publisher: signal handlers, the participant on o->domain, the
 * writers, then 300 ms for discovery so that the first samples reach
 * everyone.  0, or 1 (the exit status; "NODE: why" printed). */
int fpn_publisher_open(const char *node, const fpn_publisher_opts_t *o, bool helicopters,
                       fpn_publisher_t *p);

/* Now on the publisher's clock (the deployment's time); a simulated clock's
 * spec printed, unless quiet, for the --clock of the other processes. */
double fpn_publisher_origin(const char *node, const fp_clock_t *clock, bool quiet);
/* Unless quiet, a progress line "NODE: t = TAU s after SINCE" when the
 * publisher's time tau has reached *next_print, the next 30 s later. */
void fpn_publisher_progress(const char *node, bool quiet, double tau, const char *since,
                            double *next_print);

/* A wind profile as a WindSounding from `station` (seq, t_utc_s); its
 * levels go into buf (WIND_MAX_LEVELS entries, owned by the caller, which
 * must outlive msg).  Fields not named here are zero.  Used by every
 * publisher of soundings (telemetry_sim, fp_replay). */
struct wind_profile;
void fpn_wind_to_msg(const struct wind_profile *w, const char *station, uint32_t seq,
                     double t_utc_s, fp_WindSounding *msg, fp_WindLevel *buf);

#endif
