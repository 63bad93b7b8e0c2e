/*
 * The clock a process reasons on (docs/topics.md, "Time").  Operations use
 * the system clock; a simulation faster than real time uses an explicit
 * simulated clock that every process of the run is given alike:
 *   now = origin + scale * (system time - origin)
 * so at the system time `origin` the simulated time is `origin` too, and it
 * runs `scale` times as fast.  No input can move a process's "now": message
 * times are judged against it, never the other way round.  No DDS here.
 */
#ifndef FP_CLOCK_H
#define FP_CLOCK_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/status.h"

typedef struct fp_clock {
  bool simulated;
  double origin_utc_s;      /* simulated: where both clocks agree */
  double scale;             /* simulated: simulated seconds per second */
} fp_clock_t;

/* The system clock. */
fp_clock_t fp_clock_system(void);

/* Parse "system" or "sim:ORIGIN_UTC_S:SCALE" (scale 0.01 to 1000, origin
 * within 10 years of now).  *out unchanged on error; err names the spec. */
fp_status_t fp_clock_parse(const char *spec, fp_clock_t *out, fp_error_t *err);

/* Seconds on the monotonic clock (CLOCK_MONOTONIC, arbitrary origin): for
 * intervals, periods and timeouts, never for message times.  The one
 * monotonic clock of the code (processes, libraries, tools and tests). */
double fp_mono_s(void);

/* Now on clock c, UTC seconds since the Unix epoch. */
double fp_clock_now(const fp_clock_t *c);

/* "system" or "sim x10 from 1797000000" (for NodeStatus.clock, < 32 characters). */
void fp_clock_describe(const fp_clock_t *c, char *buf, size_t len);

/* The spec that fp_clock_parse() reads back as c. */
void fp_clock_spec(const fp_clock_t *c, char *buf, size_t len);

/*
 * Whether a message time t_utc_s may be taken at now_utc_s: 0 when it may,
 * 1 when it is more than max_skew_s in the future, -1 when it is not finite
 * or not positive.
 */
int fp_clock_judge(double t_utc_s, double now_utc_s, double max_skew_s);

#endif
