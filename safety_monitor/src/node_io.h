/* The safety monitor's conversions between IDL samples and library structs. */
#ifndef SAFETY_NODE_IO_H
#define SAFETY_NODE_IO_H

#include "flight_pipeline.h"
#include "fp/status.h"
#include "safety/safety.h"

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
