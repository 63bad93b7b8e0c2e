/* Table-driven libconfig reading, and the diagnosis of its syntax errors
 * (see fp/cfg.h). */
#define _POSIX_C_SOURCE 200809L
#include "fp/cfg.h"
#include "fp/text.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

void cfg_where(const config_setting_t *s, char *buf, size_t len)
{
  const char *file = config_setting_source_file(s);
  if (!file) {
    /* Read from a string: the loader put the source name on the root. */
    const config_setting_t *r = s;
    while (r->parent)
      r = r->parent;
    file = config_setting_get_hook(r);
  }
  snprintf(buf, len, "%s:%u", file ? (const char *)file : "(config)",
           config_setting_source_line(s));
}

static const char *type_name(int t)
{
  switch (t) {
  case CONFIG_TYPE_GROUP: return "group";
  case CONFIG_TYPE_INT: case CONFIG_TYPE_INT64: return "integer";
  case CONFIG_TYPE_FLOAT: return "number";
  case CONFIG_TYPE_STRING: return "string";
  case CONFIG_TYPE_BOOL: return "boolean";
  case CONFIG_TYPE_ARRAY: return "array";
  case CONFIG_TYPE_LIST: return "list";
  default: return "value";
  }
}

static const char *kind_name(cfg_kind_t k)
{
  switch (k) {
  case CFG_DOUBLE: return "number";
  case CFG_INT: return "integer";
  case CFG_BOOL: return "boolean (true/false)";
  case CFG_STRING: return "string";
  case CFG_ENUM: return "string";
  case CFG_GROUP: return "group or list";
  case CFG_ARRAY: return "array [ ... ]";
  }
  return "value";
}

static fp_status_t read_field(const config_setting_t *s, const char *path,
                              const cfg_field_t *f, void *dst, fp_error_t *err)
{
  char where[300];
  cfg_where(s, where, sizeof where);
  int t = config_setting_type(s);
  char *base = (char *)dst + f->offset;
  switch (f->kind) {
  case CFG_DOUBLE:
  case CFG_INT: {
    double v;
    if (t == CONFIG_TYPE_FLOAT)
      v = config_setting_get_float(s);
    else if (t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64)
      v = (double)config_setting_get_int64(s);
    else
      return fp_fail(err, FP_ERR_TYPE, "%s: %s.%s is a %s; expected a %s", where, path,
                     f->key, type_name(t), kind_name(f->kind));
    if (f->kind == CFG_INT && t == CONFIG_TYPE_FLOAT)
      return fp_fail(err, FP_ERR_TYPE, "%s: %s.%s = %g; expected an integer", where, path,
                     f->key, v);
    if (!isfinite(v))
      return fp_fail(err, FP_ERR_NONFINITE, "%s: %s.%s = %g is not finite", where, path,
                     f->key, v);
    if (v < f->min || v > f->max)
      return fp_fail(err, FP_ERR_RANGE, "%s: %s.%s = %g %s is out of range [%g, %g]",
                     where, path, f->key, v, f->unit ? f->unit : "", f->min, f->max);
    if (f->kind == CFG_DOUBLE)
      memcpy(base, &v, sizeof v);
    else {
      int iv = (int)v;
      memcpy(base, &iv, sizeof iv);
    }
    return FP_OK;
  }
  case CFG_BOOL: {
    if (t != CONFIG_TYPE_BOOL)
      return fp_fail(err, FP_ERR_TYPE, "%s: %s.%s is a %s; expected true or false", where,
                     path, f->key, type_name(t));
    bool b = config_setting_get_bool(s) != 0;
    memcpy(base, &b, sizeof b);
    return FP_OK;
  }
  case CFG_STRING:
  case CFG_ENUM: {
    if (t != CONFIG_TYPE_STRING)
      return fp_fail(err, FP_ERR_TYPE, "%s: %s.%s is a %s; expected a string", where, path,
                     f->key, type_name(t));
    const char *v = config_setting_get_string(s);
    if (f->kind == CFG_STRING && (strlen(v) == 0 || strlen(v) >= f->len))
      return fp_fail(err, FP_ERR_RANGE, "%s: %s.%s = \"%s\" must have 1 to %zu characters",
                     where, path, f->key, v, f->len - 1);
    int index = -1;
    if (f->choices) {
      bool ok = false;
      char allowed[256] = "";
      for (const char *const *c = f->choices; *c; c++) {
        if (strcmp(*c, v) == 0) {
          ok = true;
          index = (int)(c - f->choices);
        }
        size_t used = strlen(allowed);
        snprintf(allowed + used, sizeof allowed - used, "%s\"%s\"", used ? ", " : "", *c);
      }
      if (!ok)
        return fp_fail(err, FP_ERR_RANGE, "%s: %s.%s = \"%s\" is not one of %s", where,
                       path, f->key, v, allowed);
    }
    if (f->kind == CFG_ENUM)
      memcpy(base, &index, sizeof index);
    else
      memcpy(base, v, strlen(v) + 1);
    return FP_OK;
  }
  case CFG_GROUP:
    if (t != CONFIG_TYPE_GROUP && t != CONFIG_TYPE_LIST)
      return fp_fail(err, FP_ERR_TYPE, "%s: %s.%s is a %s; expected a group or list",
                     where, path, f->key, type_name(t));
    return FP_OK;
  case CFG_ARRAY:
    if (t != CONFIG_TYPE_ARRAY && t != CONFIG_TYPE_LIST)
      return fp_fail(err, FP_ERR_TYPE, "%s: %s.%s is a %s; expected an array [ ... ]",
                     where, path, f->key, type_name(t));
    return FP_OK;
  }
  return fp_fail(err, FP_ERR_ARG, "%s: %s.%s: bad field table", where, path, f->key);
}

fp_status_t cfg_read_group(const config_setting_t *group, const char *path,
                           const cfg_field_t *fields, size_t n_fields, void *dst,
                           fp_error_t *err)
{
  char where[300];
  cfg_where(group, where, sizeof where);
  if (config_setting_type(group) != CONFIG_TYPE_GROUP)
    return fp_fail(err, FP_ERR_TYPE, "%s: %s is a %s; expected a group { ... }", where,
                   path, type_name(config_setting_type(group)));
  int n = config_setting_length(group);
  for (int i = 0; i < n; i++) {
    const config_setting_t *s = config_setting_get_elem(group, (unsigned)i);
    const char *name = config_setting_name(s);
    bool known = false;
    for (size_t k = 0; k < n_fields && !known; k++)
      known = strcmp(fields[k].key, name) == 0;
    if (!known) {
      char sw[300], keys[512] = "";
      cfg_where(s, sw, sizeof sw);
      for (size_t k = 0; k < n_fields; k++) {
        size_t used = strlen(keys);
        snprintf(keys + used, sizeof keys - used, "%s%s", k ? ", " : "", fields[k].key);
      }
      return fp_fail(err, FP_ERR_UNKNOWN_KEY, "%s: unknown key %s.%s (known keys: %s)", sw,
                     path, name, keys);
    }
  }
  for (size_t k = 0; k < n_fields; k++) {
    const config_setting_t *s = config_setting_get_member(group, fields[k].key);
    if (!s) {
      if (fields[k].required)
        return fp_fail(err, FP_ERR_MISSING, "%s: %s.%s is required (a %s)", where, path,
                       fields[k].key, kind_name(fields[k].kind));
      continue;
    }
    fp_status_t rc = read_field(s, path, &fields[k], dst, err);
    if (rc != FP_OK)
      return rc;
  }
  return FP_OK;
}

/* ---- Syntax diagnosis: a small reader of libconfig's grammar ----
 * setting := NAME ('=' | ':') value [';' | ',']
 * value   := scalar | '{' setting* '}' | '[' scalars ']' | '(' values ')'
 * scalar  := true | false | number | "string"... */

typedef enum { TK_EOF, TK_NAME, TK_BOOL, TK_NUMBER, TK_STRING, TK_PUNCT, TK_BAD } tk_kind_t;

typedef struct syn {
  const char *p;      /* next character */
  int line;           /* line of p */
  int last_line;      /* line of the last token read */
  tk_kind_t kind;     /* the current token */
  char punct;
  const char *start;  /* its text */
  size_t len;
  int tline;          /* its line */
  const char *bad_why;
  cfg_syntax_t *out;
  int depth;
} syn_t;

static bool name_start(char c)
{
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '*';
}

static bool name_char(char c)
{
  return name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '_';
}

static bool number_text(const char *s, size_t n)
{
  char buf[64];
  if (n == 0 || n >= sizeof buf)
    return false;
  memcpy(buf, s, n);
  buf[n] = '\0';
  while (n > 0 && (buf[n - 1] == 'L' || buf[n - 1] == 'l'))
    buf[--n] = '\0'; /* 64-bit integer suffix */
  if (n == 0)
    return false;
  char *end;
  if (strpbrk(buf, "xX")) {
    (void)strtoull(buf, &end, 16);
  } else {
    (void)strtod(buf, &end);
    if (strpbrk(buf, "iInN")) /* inf, nan: not libconfig numbers */
      return false;
  }
  return *end == '\0';
}

/* Read the next token into s (comments and white space skipped). */
static void next(syn_t *s)
{
  for (;;) {
    while (*s->p == ' ' || *s->p == '\t' || *s->p == '\r' || *s->p == '\n' || *s->p == '\f') {
      if (*s->p == '\n')
        s->line++;
      s->p++;
    }
    if (*s->p == '#' || (s->p[0] == '/' && s->p[1] == '/') || *s->p == '@') {
      const char *c0 = s->p;
      while (*s->p && *s->p != '\n')
        s->p++; /* comments, and @include (not used by the missions) */
      if (*s->p == '\0' && *c0 != '@') {
        /* libconfig refuses a line comment that the file ends in */
        s->start = c0;
        s->len = (size_t)(s->p - c0);
        s->tline = s->last_line = s->line;
        s->kind = TK_BAD;
        s->bad_why = "the file ends in this comment, without a final newline (is it cut "
                     "short?)";
        return;
      }
      continue;
    }
    if (s->p[0] == '/' && s->p[1] == '*') {
      const char *e = strstr(s->p + 2, "*/");
      const char *stop = e ? e + 2 : s->p + strlen(s->p);
      for (; s->p < stop; s->p++)
        if (*s->p == '\n')
          s->line++;
      continue;
    }
    break;
  }
  s->start = s->p;
  s->tline = s->line;
  s->bad_why = NULL;
  char c = *s->p;
  if (c == '\0') {
    s->kind = TK_EOF;
    s->len = 0;
    return;
  }
  s->last_line = s->line;
  if (strchr("={}[](),;:", c)) {
    s->kind = TK_PUNCT;
    s->punct = c;
    s->p++;
  } else if (c == '"') {
    s->p++;
    while (*s->p && *s->p != '"' && *s->p != '\n') {
      if (*s->p == '\\' && s->p[1] && s->p[1] != '\n')
        s->p++;
      s->p++;
    }
    if (*s->p == '"') {
      s->kind = TK_STRING;
      s->p++;
    } else {
      s->kind = TK_BAD;
      s->bad_why = "a string not closed on its line (expected '\"')";
    }
  } else if (name_start(c)) {
    while (name_char(*s->p))
      s->p++;
    size_t n = (size_t)(s->p - s->start);
    s->kind = (n == 4 && strncasecmp(s->start, "true", 4) == 0) ||
                      (n == 5 && strncasecmp(s->start, "false", 5) == 0)
                  ? TK_BOOL
                  : TK_NAME;
  } else if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.') {
    s->p++;
    while ((*s->p >= '0' && *s->p <= '9') || name_start(*s->p) || *s->p == '.' ||
           ((*s->p == '-' || *s->p == '+') && (s->p[-1] == 'e' || s->p[-1] == 'E')))
      s->p++;
    s->kind = number_text(s->start, (size_t)(s->p - s->start)) ? TK_NUMBER : TK_BAD;
    if (s->kind == TK_BAD)
      s->bad_why = "not a number";
  } else {
    s->kind = TK_BAD;
    s->p++;
    while (*s->p && !strchr(" \t\r\n;,", *s->p))
      s->p++;
  }
  s->len = (size_t)(s->p - s->start);
}

/* Record the error at the current token; always returns false. */
static bool fail_at(syn_t *s, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static bool fail_at(syn_t *s, const char *key, const char *fmt, ...)
{
  cfg_syntax_t *o = s->out;
  o->line = s->kind == TK_EOF ? (s->last_line > 0 ? s->last_line : 1) : s->tline;
  size_t n = s->len < sizeof o->token - 1 ? s->len : sizeof o->token - 1;
  memcpy(o->token, s->start, n);
  o->token[n] = '\0';
  fp_strcpy(o->key, sizeof o->key, key ? key : "");
  o->bare_word = s->kind == TK_NAME && key && *key;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(o->expected, sizeof o->expected, fmt, ap);
  va_end(ap);
  return false;
}

static bool settings(syn_t *s, char close, const char *path, int open_line);

static bool value(syn_t *s, const char *key)
{
  static const char any[] = "a number, a \"string\", true or false, { group }, [ array ] or "
                            "( list )";
  if (s->kind == TK_BOOL || s->kind == TK_NUMBER) {
    next(s);
    return true;
  }
  if (s->kind == TK_STRING) {
    while (s->kind == TK_STRING) /* adjacent strings join */
      next(s);
    return true;
  }
  if (s->kind == TK_PUNCT && s->punct == '{') {
    int open = s->tline;
    next(s);
    return settings(s, '}', key, open);
  }
  if (s->kind == TK_PUNCT && (s->punct == '[' || s->punct == '(')) {
    char close = s->punct == '[' ? ']' : ')';
    int open = s->tline;
    if (++s->depth > 64)
      return fail_at(s, NULL, "at most 64 nested groups and lists");
    next(s);
    for (int i = 0;; i++) {
      if (s->kind == TK_PUNCT && s->punct == close) {
        next(s);
        s->depth--;
        return true;
      }
      if (s->kind == TK_EOF)
        return fail_at(s, NULL, "the file ends inside %s (opened with '%c' at line %d); "
                       "expected '%c'", key, close == ']' ? '[' : '(', open, close);
      char elem[160];
      if (snprintf(elem, sizeof elem, "%.140s.[%d]", key, i) < 0)
        elem[0] = '\0';
      if (close == ']' && s->kind != TK_BOOL && s->kind != TK_NUMBER && s->kind != TK_STRING)
        return fail_at(s, elem, "expected a value of array %s: a number, a \"string\" or true or false",
                       key);
      if (!value(s, elem))
        return false;
      if (s->kind == TK_PUNCT && s->punct == ',')
        next(s);
      else if (!(s->kind == TK_PUNCT && s->punct == close))
        return fail_at(s, NULL, "expected ',' or '%c' after %s", close, elem);
    }
  }
  if (s->kind == TK_EOF)
    return fail_at(s, NULL, "the file ends where %s's value should be (expected %s)", key, any);
  if (s->kind == TK_BAD && s->bad_why)
    return fail_at(s, key, "%s (the value of %s)", s->bad_why, key);
  return fail_at(s, key, "expected a value for %s: %s", key, any);
}

static bool settings(syn_t *s, char close, const char *path, int open_line)
{
  if (++s->depth > 64)
    return fail_at(s, NULL, "at most 64 nested groups and lists");
  for (;;) {
    if (close && s->kind == TK_PUNCT && s->punct == close) {
      next(s);
      s->depth--;
      return true;
    }
    if (s->kind == TK_EOF) {
      if (!close) {
        s->depth--;
        return true;
      }
      return fail_at(s, NULL, "the file ends inside %s (opened with '{' at line %d); "
                     "expected '}'", path, open_line);
    }
    if (s->kind == TK_BAD && s->bad_why)
      return fail_at(s, NULL, "%s", s->bad_why);
    if (s->kind != TK_NAME)
      return close ? fail_at(s, NULL, "expected a setting (name = value;) or '}' closing %s", path)
                   : fail_at(s, NULL, "expected a setting (name = value;)");
    char key[160];
    int klen = (int)(s->len < 100 ? s->len : 100);
    if (path && *path)
      snprintf(key, sizeof key, "%s.%.*s", path, klen, s->start);
    else
      snprintf(key, sizeof key, "%.*s", klen, s->start);
    next(s);
    if (!(s->kind == TK_PUNCT && (s->punct == '=' || s->punct == ':')))
      return fail_at(s, NULL, "expected '=' or ':' after %s", key);
    next(s);
    if (!value(s, key))
      return false;
    if (s->kind == TK_PUNCT && (s->punct == ';' || s->punct == ','))
      next(s);
  }
}

bool cfg_syntax_find(const char *text, cfg_syntax_t *out)
{
  memset(out, 0, sizeof *out);
  syn_t s = { .p = text, .line = 1, .out = out };
  next(&s);
  if (!settings(&s, '\0', "", 0))
    return true;
  return false;
}
