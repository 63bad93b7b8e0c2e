/* Status codes and error records (see fp/status.h). */
#include "fp/status.h"

#include <stdarg.h>
#include <stdio.h>

const char *fp_strerror(fp_status_t code)
{
  static const char *const msgs[] = {
#define FP_STATUS_MSG(name, msg) msg,
    FP_STATUS_LIST(FP_STATUS_MSG)
#undef FP_STATUS_MSG
  };
  if ((int)code < 0 || code >= FP_STATUS_COUNT)
    return "unknown status";
  return msgs[code];
}

fp_status_t fp_fail(fp_error_t *err, fp_status_t code, const char *fmt, ...)
{
  if (err) {
    va_list ap;
    err->code = code;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
  }
  return code;
}
