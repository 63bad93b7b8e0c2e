/*
 * The exports' growing text buffer and its escaping (fp/export_text.h,
 * export_internal.h): JSON strings and XML text from names that arrive
 * from the network, kept valid UTF-8 (a malformed byte becomes U+FFFD).
 */
#define _POSIX_C_SOURCE 200809L
#include "export_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void exp_buf_init(exp_buf_t *b)
{
  memset(b, 0, sizeof *b);
}

void exp_buf_free(exp_buf_t *b)
{
  if (!b)
    return;
  free(b->s);
  memset(b, 0, sizeof *b);
}

void exp_put(exp_buf_t *b, const char *fmt, ...)
{
  if (b->failed)
    return;
  for (;;) {
    size_t room = b->cap - b->len;
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? room : 0, fmt, ap);
    va_end(ap);
    if (k < 0) {
      b->failed = true;
      return;
    }
    if (b->s && (size_t)k < room) {
      b->len += (size_t)k;
      return;
    }
    size_t cap = b->cap ? b->cap : 4096;
    while (cap - b->len <= (size_t)k)
      cap *= 2;
    char *s = realloc(b->s, cap);
    if (!s) {
      b->failed = true;
      return;
    }
    b->s = s;
    b->cap = cap;
  }
}

/* The length of the well-formed UTF-8 sequence at s (RFC 3629: no
 * overlong forms, no surrogates, at most U+10FFFF), 0 if there is none:
 * names arrive from the network and the documents must stay valid. */
static size_t utf8_len(const unsigned char *s)
{
  if (s[0] < 0x80)
    return 1;
  size_t n = s[0] >= 0xc2 && s[0] <= 0xdf ? 2 : s[0] >= 0xe0 && s[0] <= 0xef ? 3
           : s[0] >= 0xf0 && s[0] <= 0xf4 ? 4 : 0;
  for (size_t i = 1; i < n; i++)
    if ((s[i] & 0xc0) != 0x80)
      return 0;
  if ((s[0] == 0xe0 && s[1] < 0xa0) || (s[0] == 0xed && s[1] >= 0xa0) ||
      (s[0] == 0xf0 && s[1] < 0x90) || (s[0] == 0xf4 && s[1] >= 0x90))
    return 0;
  return n;
}

/* One character of s (advanced past it) into b, unchanged when it is
 * well-formed UTF-8, else U+FFFD; returns false for a character the caller
 * escapes itself (ASCII). */
static bool put_utf8(exp_buf_t *b, const char **s)
{
  const unsigned char *u = (const unsigned char *)*s;
  if (u[0] < 0x80)
    return false;
  size_t n = utf8_len(u);
  if (n == 0) {
    exp_put(b, "\xef\xbf\xbd");
    n = 1;
  } else {
    exp_put(b, "%.*s", (int)n, *s);
  }
  *s += n - 1;
  return true;
}

/* JSON string (quotes included): escapes '"', '\\' and control characters. */
void exp_put_json_str(exp_buf_t *b, const char *s)
{
  exp_put(b, "\"");
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (put_utf8(b, &s))
      continue;
    if (c == '"' || c == '\\')
      exp_put(b, "\\%c", c);
    else if (c < 0x20)
      exp_put(b, "\\u%04x", c);
    else
      exp_put(b, "%c", c);
  }
  exp_put(b, "\"");
}

/* XML character data or attribute text. */
void exp_put_xml_str(exp_buf_t *b, const char *s)
{
  for (; *s; s++) {
    if (put_utf8(b, &s))
      continue;
    switch (*s) {
    case '&': exp_put(b, "&amp;"); break;
    case '<': exp_put(b, "&lt;"); break;
    case '>': exp_put(b, "&gt;"); break;
    case '"': exp_put(b, "&quot;"); break;
    case '\'': exp_put(b, "&apos;"); break;
    default:
      if ((unsigned char)*s >= 0x20 || *s == '\t' || *s == '\n')
        exp_put(b, "%c", *s); /* other control characters are not XML 1.0 */
    }
  }
}

/* A JSON number with `dec` decimals, or null. */
void exp_put_num(exp_buf_t *b, double v, int dec)
{
  if (isfinite(v))
    exp_put(b, "%.*f", dec, v);
  else
    exp_put(b, "null");
}
