/* Bounded string copy and numbers from text (see fp/text.h). */
#define _POSIX_C_SOURCE 200809L /* strnlen */
#include "fp/text.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

void fp_strcpy(char *dst, size_t size, const char *src)
{
  if (size == 0)
    return;
  size_t n = src ? strnlen(src, size - 1) : 0;
  if (n)
    memmove(dst, src, n);
  dst[n] = '\0';
}

bool fp_parse_double(const char *text, double lo, double hi, double *out)
{
  char *end;
  double v = strtod(text, &end);
  if (*text == '\0' || *end != '\0' || !(v >= lo && v <= hi))
    return false;
  *out = v;
  return true;
}

bool fp_parse_long(const char *text, long lo, long hi, long *out)
{
  char *end;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (*text == '\0' || *end != '\0' || errno == ERANGE || v < lo || v > hi)
    return false;
  *out = v;
  return true;
}
