/* The safety monitor's conversions between IDL samples and library structs. */
#ifndef SAFETY_NODE_IO_H
#define SAFETY_NODE_IO_H

#include "flight_pipeline.h"
#include "fp/mission.h"
#include "fp/node.h"
#include "fp/status.h"
#include "safety/safety.h"

/* The pipelines a monitoring process holds: the latest valid FlightPipeline
 * of every body of the mission, and whether any predictor is alive.  Held
 * pipelines are kept when the predictor's liveliness is lost, but not
 * handed out (sio_store_get) until one is alive again. */
typedef struct sio_store {
  size_t n_bodies;
  const char *names[SAFETY_MAX_BODIES];
  char name_buf[SAFETY_MAX_BODIES][MISSION_NAME_LEN];
  bool have[SAFETY_MAX_BODIES];
  safety_pipeline_t pipe[SAFETY_MAX_BODIES];
  bool predictor_alive;
} sio_store_t;

/* The mission's bodies (the capsule first), nothing held. */
void sio_store_init(sio_store_t *s, const mission_t *m);

/* Take every FlightPipeline sample of rd, validated (rejects counted on c
 * and logged under node's name), and the readers' liveliness.  True when
 * what sio_store_get() gives changed: a new pipeline (not a republication
 * of the held seq) or a predictor lost or back. */
bool sio_store_update(sio_store_t *s, dds_entity_t rd, fpn_counters_t *c, const char *node);

/* Body k's pipeline when held and a predictor is alive, else NULL. */
const safety_pipeline_t *sio_store_get(const sio_store_t *s, size_t k);

/* Validate a FlightPipeline and convert it (levels ascending, values finite
 * or NaN where the pipeline says "not reached").  *out unchanged on error. */
fp_status_t sio_pipeline_from_msg(const fp_FlightPipeline *msg, safety_pipeline_t *out,
                                  fp_error_t *err);

/* Validate a HelicopterState sample. */
fp_status_t sio_heli_from_msg(const fp_HelicopterState *msg, safety_heli_t *out, fp_error_t *err);

/* SafetyAdvisory sample from an advisory; msg->bodies points into buf (8). */
void sio_advisory_to_msg(const safety_advisory_t *a, const char *heli_id, uint64_t seq,
                         double t_utc_s, fp_SafetyAdvisory *msg, fp_BodyAdvice *buf);

#endif
