/*
 * The GeoJSON (RFC 7946) FeatureCollection of fp/export.h: a polygon per
 * drawn level, the expected landing points and the routes.
 */
#define _POSIX_C_SOURCE 200809L
#include "export_internal.h"

#include <math.h>
#include <string.h>
#include <stdlib.h>


typedef struct gj_ctx {
  exp_buf_t *b;
  bool *first;
  double (*ring)[2];
  unsigned nv;
} gj_ctx_t;

static void gj_sep(gj_ctx_t *c)
{
  exp_put(c->b, *c->first ? "\n" : ",\n");
  *c->first = false;
}

/* "name": ISO time or null, "name_s": seconds after deployment */
static void gj_time(exp_buf_t *b, const char *name, const pv_pipeline_t *p, double t_s, int mode)
{
  char iso[40];
  exp_put(b, ", \"%s\": ", name);
  if (isfinite(p->t_origin_utc_s) && isfinite(t_s) &&
      exp_iso8601(p->t_origin_utc_s + t_s, mode, iso, sizeof iso, NULL) == FP_OK)
    exp_put(b, "\"%s\"", iso);
  else
    exp_put(b, "null");
  exp_put(b, ", \"%s_s\": ", name);
  exp_put_num(b, t_s, 3);
}

static void gj_level(const exp_input_t *in, size_t body, const level_geom_t *g, void *ctx)
{
  gj_ctx_t *c = ctx;
  exp_buf_t *b = c->b;
  const pv_pipeline_t *p = g->p;
  gj_sep(c);
  exp_put(b, "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Polygon\", \"coordinates\": [[");
  exp_circle_ring(g->lat_deg, g->lon_deg, g->radius_m, c->nv, c->ring);
  for (unsigned v = 0; v <= c->nv; v++)
    exp_put(b, "%s[%.7f, %.7f]", v ? ", " : "", c->ring[v][0], c->ring[v][1]);
  exp_put(b, "]]},\n \"properties\": {\"kind\": \"level\", \"body\": ");
  exp_put_json_str(b, exp_body_name(in, body));
  exp_put(b, ", \"level\": %zu, \"h_agl_m\": %.1f, \"alt_msl_m\": %.1f", g->k, g->l->h_agl_m,
      g->l->h_agl_m + p->origin_alt_m);
  exp_put(b, ", \"lower_m\": %.1f, \"lower_ref\": \"MSL\", \"upper_m\": %.1f, \"upper_ref\": "
      "\"MSL\", \"lower_agl_m\": %.1f, \"upper_agl_m\": %.1f",
      g->lower_agl_m + p->origin_alt_m, g->upper_agl_m + p->origin_alt_m, g->lower_agl_m,
      g->upper_agl_m);
  exp_put(b, ", \"definition\": ");
  exp_put_json_str(b, g->definition);
  exp_put(b, ", \"probability\": ");
  exp_put_num(b, g->probability, 4);
  exp_put(b, ", \"radius_m\": %.1f, \"centre\": [%.7f, %.7f]", g->radius_m, g->lon_deg, g->lat_deg);
  gj_time(b, "earliest_time", p, g->l->earliest_time_s, -1);
  gj_time(b, "expected_time", p, p->expected_time_s[g->k], 0);
  gj_time(b, "safe_time", p, g->l->safe_time_s, +1);
  exp_put(b, ", \"plan\": %s, \"seq\": %llu}}", g->plan ? "true" : "false", p->seq);
}

fp_status_t exp_geojson(const exp_input_t *in, exp_buf_t *out, fp_error_t *err)
{
  unsigned nv;
  double(*ring)[2];
  fp_status_t rc = exp_begin_rings(in, &ring, &nv, err);
  if (rc != FP_OK)
    return rc;
  bool first = true;
  gj_ctx_t c = { out, &first, ring, nv };
  exp_put(out, "{\"type\": \"FeatureCollection\", \"name\": ");
  exp_put_json_str(out, in->title ? in->title : "flight pipelines");
  exp_put(out, ", \"features\": [");
  for (size_t k = 0; k < in->n_bodies; k++) {
    const pv_pipeline_t *p = in->pipe[k];
    if (!exp_body_drawn(in, k)) {
      /* an unlocated Feature (RFC 7946 section 3.2: geometry null) */
      gj_sep(&c);
      exp_put(out, "{\"type\": \"Feature\", \"geometry\": null, \"properties\": {\"kind\": "
          "\"no_data\", \"body\": ");
      exp_put_json_str(out, exp_body_name(in, k));
      exp_put(out, ", \"reason\": ");
      exp_put_json_str(out, exp_no_data_reason(in, k));
      exp_put(out, "}}");
      continue;
    }
    exp_each_level(in, k, gj_level, &c);
    geo_frame_t f;
    geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG,
                   p->origin_alt_m);
    double lat, lon;
    geo_frame_point(&f, p->exp_land_east_m, p->exp_land_north_m, 0.0, &lat, &lon, NULL);
    gj_sep(&c);
    exp_put(out, "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": "
        "[%.7f, %.7f]},\n \"properties\": {\"kind\": \"expected_landing\", \"body\": ", lon, lat);
    exp_put_json_str(out, exp_body_name(in, k));
    exp_put(out, ", \"alt_msl_m\": %.1f", p->origin_alt_m);
    gj_time(out, "expected_time", p, p->exp_land_time_s, 0);
    gj_time(out, "latest_time", p, p->latest_land_time_s, +1);
    exp_put(out, ", \"plan\": %s, \"seq\": %llu}}", isfinite(p->t_origin_utc_s) ? "false" : "true",
        p->seq);
  }
  for (size_t i = 0; i < in->n_routes; i++) {
    const exp_route_t *r = &in->route[i];
    if (r->n < 2)
      continue; /* a LineString needs two positions */
    gj_sep(&c);
    exp_put(out, "{\"type\": \"Feature\", \"geometry\": {\"type\": \"LineString\", "
        "\"coordinates\": [");
    for (size_t j = 0; j < r->n; j++)
      exp_put(out, "%s[%.7f, %.7f]", j ? ", " : "", r->pt[j].lon_deg, r->pt[j].lat_deg);
    exp_put(out, "]},\n \"properties\": {\"kind\": \"search_route\", \"name\": ");
    exp_put_json_str(out, r->name ? r->name : "route");
    exp_put(out, ", \"alt_msl_m\": [");
    for (size_t j = 0; j < r->n; j++)
      exp_put(out, "%s%.1f", j ? ", " : "", r->pt[j].alt_msl_m);
    exp_put(out, "]}}");
  }
  exp_put(out, "\n]}\n");
  free(ring);
  if (out->failed)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the GeoJSON text");
  return FP_OK;
}
