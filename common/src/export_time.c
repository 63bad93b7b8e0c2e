/*
 * UTC times of the exports (fp/export_time.h): ISO 8601 with milliseconds,
 * rounded in the direction the caller asks (a safe time up, an earliest
 * time down), and its parser for --deployment-utc.
 */
#define _POSIX_C_SOURCE 200809L
#include "fp/export_time.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

fp_status_t exp_iso8601(double t_utc_s, int mode, char *buf, size_t n, fp_error_t *err)
{
  if (!isfinite(t_utc_s) || t_utc_s < 0.0 || t_utc_s > 253402300799.0)
    return fp_fail(err, FP_ERR_RANGE, "time %g s UTC is not finite or outside years 1970..9999",
                   t_utc_s);
  double ms = t_utc_s * 1000.0;
  ms = mode < 0 ? floor(ms) : mode > 0 ? ceil(ms) : round(ms);
  long long total = (long long)ms;
  time_t secs = (time_t)(total / 1000);
  struct tm tm;
  if (!gmtime_r(&secs, &tm))
    return fp_fail(err, FP_ERR_RANGE, "time %g s UTC cannot be converted", t_utc_s);
  char head[24];
  if (strftime(head, sizeof head, "%Y-%m-%dT%H:%M:%S", &tm) == 0)
    return fp_fail(err, FP_ERR_RANGE, "time %g s UTC cannot be formatted", t_utc_s);
  int k = snprintf(buf, n, "%s.%03dZ", head, (int)(total % 1000));
  if (k < 0 || (size_t)k >= n)
    return fp_fail(err, FP_ERR_ARG, "time buffer of %zu bytes too short", n);
  return FP_OK;
}

/* Days from 1970-01-01 to y-m-d, proleptic Gregorian (Hinnant's
 * days_from_civil). */
static long days_from_civil(long y, long m, long d)
{
  y -= m <= 2;
  long era = (y >= 0 ? y : y - 399) / 400;
  long yoe = y - era * 400;
  long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

fp_status_t exp_parse_utc(const char *text, double *t_utc_s, fp_error_t *err)
{
  char *end;
  double v = strtod(text, &end);
  if (*text != '\0' && *end == '\0') {
    if (!(v >= 0.0 && v < 32503680000.0))
      return fp_fail(err, FP_ERR_RANGE, "UTC %s: outside years 1970..2999", text);
    *t_utc_s = v;
    return FP_OK;
  }
  int y, mo, d, h, mi, used = 0;
  double sec;
  if (sscanf(text, "%4d-%2d-%2dT%2d:%2d:%lf%n", &y, &mo, &d, &h, &mi, &sec, &used) != 6 ||
      strcmp(text + used, "Z") != 0)
    return fp_fail(err, FP_ERR_SYNTAX, "UTC %s: expected YYYY-MM-DDTHH:MM:SS[.fff]Z", text);
  static const int mdays[12] = { 31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31 };
  bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (y < 1970 || y > 2999 || mo < 1 || mo > 12 || d < 1 || d > mdays[mo - 1] ||
      (mo == 2 && d == 29 && !leap) || h > 23 || h < 0 || mi < 0 || mi > 59 ||
      !(sec >= 0.0 && sec < 60.0))
    return fp_fail(err, FP_ERR_RANGE, "UTC %s: a field is out of range", text);
  *t_utc_s = (double)days_from_civil(y, mo, d) * 86400.0 + h * 3600.0 + mi * 60.0 + sec;
  return FP_OK;
}
