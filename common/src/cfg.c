/* Table-driven libconfig reading (see fp/cfg.h). */
#include "fp/cfg.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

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
