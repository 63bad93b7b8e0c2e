/* The process clock (see fp/clock.h). */
#define _POSIX_C_SOURCE 200809L
#include "fp/clock.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double system_now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

fp_clock_t fp_clock_system(void)
{
  fp_clock_t c = { false, 0.0, 1.0 };
  return c;
}

fp_status_t fp_clock_parse(const char *spec, fp_clock_t *out, fp_error_t *err)
{
  if (strcmp(spec, "system") == 0) {
    *out = fp_clock_system();
    return FP_OK;
  }
  if (strncmp(spec, "sim:", 4) != 0)
    return fp_fail(err, FP_ERR_ARG, "clock '%s': expected 'system' or "
                   "'sim:ORIGIN_UTC_S:SCALE'", spec);
  char *end;
  double origin = strtod(spec + 4, &end);
  if (end == spec + 4 || *end != ':')
    return fp_fail(err, FP_ERR_ARG, "clock '%s': expected 'sim:ORIGIN_UTC_S:SCALE'", spec);
  const char *s2 = end + 1;
  double scale = strtod(s2, &end);
  if (end == s2 || *end)
    return fp_fail(err, FP_ERR_ARG, "clock '%s': expected 'sim:ORIGIN_UTC_S:SCALE'", spec);
  double now = system_now();
  if (!(fabs(origin - now) <= 10.0 * 365.25 * 86400.0))
    return fp_fail(err, FP_ERR_RANGE, "clock '%s': origin %.3f s is not within 10 years of "
                   "now (%.0f s)", spec, origin, now);
  if (!(scale >= 0.01 && scale <= 1000.0))
    return fp_fail(err, FP_ERR_RANGE, "clock '%s': scale %g outside [0.01, 1000]", spec,
                   scale);
  out->simulated = true;
  out->origin_utc_s = origin;
  out->scale = scale;
  return FP_OK;
}

double fp_clock_now(const fp_clock_t *c)
{
  double t = system_now();
  return c->simulated ? c->origin_utc_s + c->scale * (t - c->origin_utc_s) : t;
}

void fp_clock_describe(const fp_clock_t *c, char *buf, size_t len)
{
  if (c->simulated)
    snprintf(buf, len, "sim x%g from %.0f", c->scale, c->origin_utc_s);
  else
    snprintf(buf, len, "system");
}

void fp_clock_spec(const fp_clock_t *c, char *buf, size_t len)
{
  if (c->simulated)
    snprintf(buf, len, "sim:%.3f:%.17g", c->origin_utc_s, c->scale);
  else
    snprintf(buf, len, "system");
}

int fp_clock_judge(double t_utc_s, double now_utc_s, double max_skew_s)
{
  if (!isfinite(t_utc_s) || !(t_utc_s > 0.0))
    return -1;
  return t_utc_s - now_utc_s > max_skew_s ? 1 : 0;
}

double fp_mono_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}
