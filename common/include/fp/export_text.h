/*
 * The growing text buffer: a string that grows as the writers append to it
 * (common/src/export_text.c, which also escapes JSON and XML text for the
 * exports); the exports and the descent's mission writer use it.
 */
#ifndef FP_EXPORT_TEXT_H
#define FP_EXPORT_TEXT_H

#include <stdbool.h>
#include <stddef.h>

/* A text that grows as it is written; `failed` once an allocation failed
 * (everything after it is dropped, and the writers return FP_ERR_NOMEM).
 * The buffer owns s; exp_buf_free() releases it (NULL-safe, idempotent). */
typedef struct exp_buf {
  char *s;
  size_t len, cap;
  bool failed;
} exp_buf_t;

void exp_buf_init(exp_buf_t *b);
void exp_buf_free(exp_buf_t *b);

/* printf into b, growing it; after an allocation failure b->failed and
 * nothing more is added. */
__attribute__((format(printf, 2, 3))) void exp_put(exp_buf_t *b, const char *fmt, ...);

#endif
