/* Bounded string copy (see fp/text.h). */
#define _POSIX_C_SOURCE 200809L /* strnlen */
#include "fp/text.h"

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
