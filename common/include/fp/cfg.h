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
  CFG_GROUP,   /* nested group or list: presence-checked only; read by the caller */
  CFG_ARRAY    /* array [ ... ] or list ( ... ): type-checked only; read by the caller */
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

/*
 * Why libconfig refused `text` (it says only "syntax error" and, at the end
 * of the file, a line past it): the first token its grammar does not allow,
 * at its own line, and what was expected there.  Returns false when this
 * reading finds nothing wrong (the caller then reports libconfig's text).
 */
typedef struct cfg_syntax {
  int line;             /* 1-based line of the offending token (for the end of
                           the file: its last line with text) */
  char token[48];       /* the token as written, shortened; "" at the end of file */
  char expected[200];   /* what is wrong: "expected ..." (what the grammar
                           allows there), or why the token is not allowed */
  char key[160];        /* dotted path of the setting whose value is bad
                           ("deployment.speed_mps", "parts.[1].mass_kg"), or "" */
  bool bare_word;       /* the bad value is an unquoted word (speed_mps = fast;) */
} cfg_syntax_t;

bool cfg_syntax_find(const char *text, cfg_syntax_t *out);

#endif
