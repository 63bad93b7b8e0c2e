/*
 * Helpers for the libFuzzer targets: read typed fields from the fuzz bytes
 * front to back, and stop the process loudly when an invariant fails.
 * A read past the end yields zeros (the input is simply shorter), never an
 * out-of-bounds access.  Header-only: each target is one file.
 */
#ifndef FP_FUZZ_INPUT_H
#define FP_FUZZ_INPUT_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/status.h"

typedef struct fz {
  const uint8_t *p;
  size_t n; /* bytes left */
} fz_t;

static inline void fz_bytes(fz_t *f, void *dst, size_t len)
{
  size_t k = len < f->n ? len : f->n;
  if (k)
    memcpy(dst, f->p, k);
  memset((uint8_t *)dst + k, 0, len - k);
  f->p += k;
  f->n -= k;
}

static inline bool fz_empty(const fz_t *f) { return f->n == 0; }

/* fz_u8, fz_u16, fz_u32 and fz_double: the next sizeof(type) raw bytes as
 * a type (for a double every NaN, infinity, subnormal and huge value can
 * occur). */
#define FZ_SCALAR(name, type)                                               \
  static inline type name(fz_t *f)                                          \
  {                                                                         \
    type v;                                                                 \
    fz_bytes(f, &v, sizeof v);                                              \
    return v;                                                               \
  }
FZ_SCALAR(fz_u8, uint8_t)
FZ_SCALAR(fz_u16, uint16_t)
FZ_SCALAR(fz_u32, uint32_t)
FZ_SCALAR(fz_double, double)
#undef FZ_SCALAR

/* A string for a char[cap] field: a length byte (mod cap, so at most cap-1
 * characters, the IDL bound), that many bytes, then NUL. */
static inline void fz_str(fz_t *f, char *dst, size_t cap)
{
  size_t len = fz_u8(f) % cap;
  fz_bytes(f, dst, len);
  dst[len] = '\0';
}

/* The input as NUL-terminated text, as fp_read_text_file() gives (the
 * caller frees it). */
static inline char *fz_text(const uint8_t *data, size_t size)
{
  char *text = malloc(size + 1);
  if (!text)
    abort();
  if (size)
    memcpy(text, data, size);
  text[size] = '\0';
  return text;
}

/* A char[cap] field holds a NUL. */
static inline bool fz_terminated(const char *s, size_t cap) { return memchr(s, '\0', cap) != NULL; }

/* FP_FUZZ_VERBOSE is set: print each result (how seeds are checked). */
static inline bool fz_verbose(void)
{
  static int v = -1;
  if (v < 0)
    v = getenv("FP_FUZZ_VERBOSE") != NULL;
  return v != 0;
}

/* Abort with a message: libFuzzer reports it as a crash and saves the input. */
#define FZ_CHECK(cond)                                                        \
  do {                                                                        \
    if (!(cond)) {                                                            \
      fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__,    \
              #cond);                                                         \
      abort();                                                                \
    }                                                                         \
  } while (0)

/* A refusal as status.h promises it: rc a failure of the table, and err
 * saying so (code rc, a message, NUL-terminated). */
static inline void fz_check_error(fp_status_t rc, const fp_error_t *err)
{
  FZ_CHECK(rc > FP_OK && rc < FP_STATUS_COUNT);
  FZ_CHECK(err->code == rc && err->msg[0] != '\0' && fz_terminated(err->msg, sizeof err->msg));
}

/* A target of a text parser: parse the input as text into out (out_size
 * bytes, first filled with 0xa5; before the same size, a copy); on FP_OK
 * check(out), else the refusal as status.h promises it and out unchanged. */
static inline int fz_text_target(const uint8_t *data, size_t size,
                                 fp_status_t (*parse)(const char *text, void *out,
                                                      fp_error_t *err),
                                 void (*check)(const void *out), void *out, void *before,
                                 size_t out_size)
{
  char *text = fz_text(data, size);
  memset(out, 0xa5, out_size);
  memcpy(before, out, out_size);
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = parse(text, out, &err);
  if (rc == FP_OK) {
    check(out);
  } else {
    fz_check_error(rc, &err);
    FZ_CHECK(memcmp(out, before, out_size) == 0);
  }
  free(text);
  return 0;
}

/* v finite and in [lo, hi]. */
#define FZ_CHECK_IN(v, lo, hi) FZ_CHECK(isfinite(v) && (v) >= (lo) && (v) <= (hi))

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

#endif
