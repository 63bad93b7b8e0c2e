/*
 * What the monitoring processes (safety monitor, route planner) receive,
 * validated: the store of every body's latest FlightPipeline with the
 * predictor's liveliness, and the conversions of FlightPipeline and
 * HelicopterState samples into library structs.  One home for both
 * processes (docs/topics.md, "Data model").  Node code: pulls in DDS.
 *
 * Time: every message time is judged against the process's own clock
 * (fp/clock.h); a sample more than max_skew_s ahead of it is rejected with a
 * *_future reason and never stored, so no input can move "now".
 */
#ifndef FP_MONITOR_IO_H
#define FP_MONITOR_IO_H

#include "flight_pipeline.h"
#include "fp/clock.h"
#include "fp/mission.h"
#include "fp/node.h"
#include "fp/pipeview.h"

/* The latest valid pipeline of every body of the mission.  Held pipelines
 * are kept when the predictor's liveliness is lost, but not handed out
 * (mio_store_get) until one is alive again. */
typedef struct mio_store {
  size_t n_bodies;
  const char *names[PV_MAX_BODIES];
  char name_buf[PV_MAX_BODIES][MISSION_NAME_LEN];
  bool have[PV_MAX_BODIES];
  pv_pipeline_t pipe[PV_MAX_BODIES];
  bool have_prev[PV_MAX_BODIES];    /* the pipeline each replaced (its levels) */
  pv_pipeline_t prev[PV_MAX_BODIES];
  pv_pipeline_t work;               /* conversion workspace */
  bool predictor_alive;
  fp_clock_t clock;
  double max_skew_s;
} mio_store_t;

/* The mission's bodies (the capsule first), nothing held; times judged on
 * clock with max_skew_s. */
void mio_store_init(mio_store_t *s, const mission_t *m, const fp_clock_t *clock,
                    double max_skew_s);

/* Take every FlightPipeline sample of rd, validated (rejects counted on c
 * and logged under node's name: pipeline_unknown_body, pipeline_invalid,
 * pipeline_future), and the readers' liveliness.  True when what
 * mio_store_get() gives changed: a new pipeline (not a republication of the
 * held seq) or a predictor lost or back. */
bool mio_store_update(mio_store_t *s, dds_entity_t rd, fpn_counters_t *c, const char *node);

/* Body k's pipeline when held and a predictor is alive, else NULL. */
const pv_pipeline_t *mio_store_get(const mio_store_t *s, size_t k);

/* The pipeline body k's current one replaced (its header and levels, no
 * crossings), under the same condition; NULL when none (safety_check_hist
 * judges a sample that predates a passage against it). */
const pv_pipeline_t *mio_store_get_prev(const mio_store_t *s, size_t k);

/* Validate a FlightPipeline (every level, then pv_validate) and convert it
 * into *work, a workspace the caller owns: on FP_OK it holds the pipeline,
 * on error its contents mean nothing (the store converts into its
 * workspace and copies only a valid result). */
fp_status_t mio_pipeline_from_msg(const fp_FlightPipeline *msg, pv_pipeline_t *work,
                                  fp_error_t *err);

/* The pipeline definition the mission's decision section states. */
pv_definition_t mio_definition(const mission_t *m);

/* A definition as SafetyAdvisory and SearchRoute carry it (the probability
 * NaN, not read, for the envelope). */
void mio_definition_to_msg(const pv_definition_t *d, fp_PipelineDefinition *kind,
                           double *probability);

/* The definition an advisory or route carries, back: FP_ERR_RANGE for an
 * unknown kind or a containment probability outside (0, 1). */
fp_status_t mio_definition_from_msg(fp_PipelineDefinition kind, double probability,
                                    pv_definition_t *out);

/* Validate a HelicopterState at now_utc_s (own clock): *reason becomes
 * "helicopter_invalid" or "helicopter_future" on error; *out unchanged. */
fp_status_t mio_heli_from_msg(const fp_HelicopterState *msg, double now_utc_s,
                              double max_skew_s, pv_heli_t *out, const char **reason,
                              fp_error_t *err);

/* mio_heli_from_msg, a failure counted on c as a reject of its reason
 * (logged naming node): true when *out holds the valid sample. */
bool mio_heli_take(fpn_counters_t *c, const char *node, const fp_HelicopterState *msg,
                   double now_utc_s, double max_skew_s, pv_heli_t *out);

/* A helicopter's sample at t_utc_s against its last accepted one at
 * last_utc_s: true when newer; else false, counted on c as a reject of
 * reason "helicopter_stale" (logged naming node, the helicopter and seq).
 * One rule for every process that takes HelicopterState. */
bool mio_heli_newer(fpn_counters_t *c, const char *node, const fp_HelicopterState *msg,
                    double t_utc_s, double last_utc_s);

/*
 * The helicopters a process answers (the safety monitor, the route
 * planner), a fixed slot each (the caller keeps its own data in a parallel
 * array).  A helicopter not heard for max_age_s on the process's clock is
 * forgotten, so a new helicopter is never refused while a slot is held by a
 * stale one.  A free slot has an empty id.
 */
#define MIO_MAX_HELIS 256
typedef struct mio_heli_table {
  size_t n;                       /* slots in use */
  struct {
    char id[33];
    double heard_s;               /* own clock */
  } slot[MIO_MAX_HELIS];
} mio_heli_table_t;

/* The slot of id, heard at now_s; a new id takes a free slot or the
 * stalest one older than max_age_s (*fresh true: the caller resets its
 * data).  -1 when every slot is held by a helicopter heard within
 * max_age_s. */
int mio_heli_slot(mio_heli_table_t *t, const char *id, double now_s, double max_age_s,
                  bool *fresh);

/* Free every slot not heard within max_age_s; returns how many. */
size_t mio_heli_expire(mio_heli_table_t *t, double now_s, double max_age_s);

/* The slot of id if held, else -1 (nothing taken or changed). */
int mio_heli_find(const mio_heli_table_t *t, const char *id);

/* Whether slot i is in use. */
bool mio_heli_used(const mio_heli_table_t *t, size_t i);

/* A run-long list of helicopter ids, never expired (a process's closing
 * counts per helicopter): the index of id in ids[0..*n), appended when
 * absent and *n < MIO_MAX_HELIS; -1 when the list is full. */
int mio_id_index(char (*ids)[33], size_t *n, const char *id);

/* A monitoring process's start line on stdout: "NODE: NAME, domain D,
 * ownership strength S, N bodies, EXTRAmax age A s, clock C, pipeline P"
 * (extra: the process's own figures, each ending in ", "; or ""). */
void mio_print_start(const char *node, const fpn_node_opts_t *o, size_t n_bodies,
                     const pv_definition_t *def, const char *extra);

#endif
