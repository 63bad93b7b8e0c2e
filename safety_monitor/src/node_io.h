/* The safety monitor's conversion of its output (its inputs come through
 * fp/monitor_io.h, shared with the route planner). */
#ifndef SAFETY_NODE_IO_H
#define SAFETY_NODE_IO_H

#include <stdint.h>

#include "flight_pipeline.h"
#include "safety/safety.h"

/* SafetyAdvisory sample from an advisory; msg->bodies points into buf (8).
 * The overall escape heading is the nearest at-risk body's, finite whenever
 * the overall verdict is AT_RISK. */
void sio_advisory_to_msg(const safety_advisory_t *a, const char *heli_id, uint64_t seq,
                         double t_utc_s, fp_SafetyAdvisory *msg, fp_BodyAdvice *buf);

#endif
