/*
 * UTC times as the exports write and read them (common/src/export_time.c).
 */
#ifndef FP_EXPORT_TIME_H
#define FP_EXPORT_TIME_H

#include <stddef.h>

#include "fp/status.h"

/* ISO 8601 UTC with milliseconds ("2026-12-15T03:12:45.125Z") of t_utc_s,
 * rounded by mode: -1 down, 0 to nearest, +1 up (a safe time is rounded up,
 * an earliest time down).  FP_ERR_RANGE when t is not finite or outside
 * years 1970..9999. */
fp_status_t exp_iso8601(double t_utc_s, int mode, char *buf, size_t n, fp_error_t *err);

/* UTC from "YYYY-MM-DDTHH:MM:SS[.fff]Z" or a number of seconds since 1970,
 * years 1970..2999.  FP_ERR_SYNTAX or FP_ERR_RANGE; *t_utc_s unchanged on
 * error. */
fp_status_t exp_parse_utc(const char *text, double *t_utc_s, fp_error_t *err);

#endif
