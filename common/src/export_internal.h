/*
 * Internal to the export writers (common/src/export_*.c): the text
 * buffer's escaping (export_text.c) and the level walk every
 * writer shares (export_levels.c).  Not installed, not for other modules.
 */
#ifndef FP_EXPORT_INTERNAL_H
#define FP_EXPORT_INTERNAL_H

#include "fp/export.h"

/* JSON string (quotes included): escapes '"', '\\' and control characters. */
void exp_put_json_str(exp_buf_t *b, const char *s);
/* XML character data or attribute text. */
void exp_put_xml_str(exp_buf_t *b, const char *s);
/* A JSON number with `dec` decimals, or null. */
void exp_put_num(exp_buf_t *b, double v, int dec);

/* One level as drawn: its slab (half-way to the neighbouring levels), the
 * centre and radius (the level's, or a further circle's), the times. */
typedef struct level_geom {
  const pv_pipeline_t *p;
  const pv_level_t *l;
  size_t k;
  const char *definition;
  double probability;
  double lat_deg, lon_deg, radius_m;
  double lower_agl_m, upper_agl_m;
  bool plan;
} level_geom_t;

/* Body k's name: the caller's, else the pipeline's. */
const char *exp_body_name(const exp_input_t *in, size_t k);
/* Why body k is not drawn (for a body exp_body_drawn() refuses). */
const char *exp_no_data_reason(const exp_input_t *in, size_t k);
/* The input every writer accepts: vertices, bodies, circles, routes. */
fp_status_t exp_check_input(const exp_input_t *in, fp_error_t *err);
/* What the polygon writers begin with: exp_check_input(), then a ring of
 * *nv + 1 points for in's vertices (*ring, the caller frees). */
fp_status_t exp_begin_rings(const exp_input_t *in, double (**ring)[2], unsigned *nv,
                            fp_error_t *err);

/* Calls fn for every drawn circle: each REACHED level's envelope, then the
 * further circles, body by body. */
typedef void (*level_fn)(const exp_input_t *in, size_t body, const level_geom_t *g, void *ctx);

void exp_each_level(const exp_input_t *in, size_t b, level_fn fn, void *ctx);

#endif
