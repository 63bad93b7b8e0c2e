/*
 * Table-driven reading of libconfig groups: every key of a group must be
 * described by a cfg_field_t, so unknown keys, wrong types, missing required
 * keys and out-of-range values are all rejected with file:line, the key's
 * full path, the value and the allowed range.
 */
#ifndef FP_CFG_H
#define FP_CFG_H

#include <libconfig.h>
#include <stdbool.h>
#include <stddef.h>

#include "fp/status.h"

typedef enum cfg_kind {
  CFG_DOUBLE,  /* double; integer literals accepted */
  CFG_INT,     /* int */
  CFG_BOOL,    /* bool */
  CFG_STRING,  /* char[len]; `choices` may restrict the value */
  CFG_ENUM,    /* string from `choices`, stored as its index (an int-sized enum) */
  CFG_GROUP    /* nested group or list: presence-checked only; read by the caller */
} cfg_kind_t;

typedef struct cfg_field {
  const char *key;
  cfg_kind_t kind;
  size_t offset;      /* into the destination struct (offsetof) */
  bool required;
  double min, max;    /* CFG_DOUBLE / CFG_INT range, inclusive */
  const char *unit;   /* for messages */
  size_t len;         /* CFG_STRING buffer size */
  const char *const *choices; /* CFG_STRING: NULL-terminated allowed values, or NULL */
} cfg_field_t;

/*
 * Read `group` into `dst` by `fields`.  `path` is the group's dotted name for
 * messages ("deployment", "parts.[1]").  Optional fields that are absent keep
 * the value `dst` already holds (set defaults first).  On error `dst` may be
 * partly written; callers read into a scratch copy and publish it only on
 * success.
 */
fp_status_t cfg_read_group(const config_setting_t *group, const char *path,
                           const cfg_field_t *fields, size_t n_fields, void *dst,
                           fp_error_t *err);

/* "file:line" of a setting, for messages.  For configurations read from a
 * string, the root setting's hook may hold the source name (a const char *). */
void cfg_where(const config_setting_t *s, char *buf, size_t len);

#endif
