/*
 * Status codes shared by the project's libraries, and an error record that
 * carries a human-readable message naming what was wrong and where.
 * Invariant: a call that returns a code other than FP_OK has filled the
 * fp_error_t it was given (when not NULL) and changed none of its outputs.
 */
#ifndef FP_STATUS_H
#define FP_STATUS_H

#include <stddef.h>

#define FP_STATUS_LIST(X)                                          \
  X(FP_OK, "ok")                                                   \
  X(FP_ERR_ARG, "bad argument")                                    \
  X(FP_ERR_IO, "cannot read or write a file")                      \
  X(FP_ERR_SYNTAX, "syntax error")                                 \
  X(FP_ERR_MISSING, "required value missing")                      \
  X(FP_ERR_UNKNOWN_KEY, "unknown key")                             \
  X(FP_ERR_TYPE, "value of the wrong type")                        \
  X(FP_ERR_RANGE, "value out of range")                            \
  X(FP_ERR_NONFINITE, "value not finite")                          \
  X(FP_ERR_ORDER, "values out of order")                           \
  X(FP_ERR_DUPLICATE, "duplicate value")                           \
  X(FP_ERR_NOMEM, "out of memory")                                 \
  X(FP_ERR_INTEGRATOR, "integrator failure")                       \
  X(FP_ERR_NOT_LANDED, "body did not reach the ground in time")

typedef enum fp_status {
#define FP_STATUS_ENUM(name, msg) name,
  FP_STATUS_LIST(FP_STATUS_ENUM)
#undef FP_STATUS_ENUM
  FP_STATUS_COUNT
} fp_status_t;

typedef struct fp_error {
  fp_status_t code;
  char msg[1024];
} fp_error_t;

/* Short fixed description of a code ("value out of range"). */
const char *fp_strerror(fp_status_t code);

/* Fill `err` (may be NULL) and return `code`, for `return fp_fail(...)`. */
fp_status_t fp_fail(fp_error_t *err, fp_status_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
