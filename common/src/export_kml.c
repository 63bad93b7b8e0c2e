/*
 * The KML 2.2 document of fp/export.h: a placemark per drawn level with
 * its vertical limits and time span, the landing points and the routes.
 */
#define _POSIX_C_SOURCE 200809L
#include "export_internal.h"

#include <math.h>
#include <string.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>


typedef struct kml_ctx {
  exp_buf_t *b;
  double (*ring)[2];
  unsigned nv;
} kml_ctx_t;

static void kml_timespan(exp_buf_t *b, const pv_pipeline_t *p, double t0_s, double t1_s)
{
  char a[40], z[40];
  if (!isfinite(p->t_origin_utc_s) ||
      exp_iso8601(p->t_origin_utc_s + t0_s, -1, a, sizeof a, NULL) != FP_OK ||
      exp_iso8601(p->t_origin_utc_s + t1_s, +1, z, sizeof z, NULL) != FP_OK)
    return; /* a plan: not anchored in time */
  exp_put(b, "<TimeSpan><begin>%s</begin><end>%s</end></TimeSpan>", a, z);
}

static void kml_data(exp_buf_t *b, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void kml_data(exp_buf_t *b, const char *name, const char *fmt, ...)
{
  char v[128];
  va_list ap;
  va_start(ap, fmt);
  int k = vsnprintf(v, sizeof v, fmt, ap);
  va_end(ap);
  if (k < 0)
    v[0] = '\0';
  exp_put(b, "<Data name=\"%s\"><value>", name);
  exp_put_xml_str(b, v);
  exp_put(b, "</value></Data>");
}

static void kml_level(const exp_input_t *in, size_t body, const level_geom_t *g, void *ctx)
{
  kml_ctx_t *c = ctx;
  exp_buf_t *b = c->b;
  const pv_pipeline_t *p = g->p;
  double alt = g->l->h_agl_m + p->origin_alt_m;
  exp_put(b, "<Placemark><name>");
  exp_put_xml_str(b, exp_body_name(in, body));
  exp_put(b, " %.0f m MSL%s%s</name>", alt, strcmp(g->definition, "envelope") ? " " : "",
      strcmp(g->definition, "envelope") ? g->definition : "");
  exp_put(b, "<styleUrl>#%s</styleUrl>", strcmp(g->definition, "envelope") ? "circle" : "level");
  kml_timespan(b, p, g->l->earliest_time_s, g->l->safe_time_s);
  exp_put(b, "<ExtendedData>");
  kml_data(b, "definition", "%s", g->definition);
  if (isfinite(g->probability))
    kml_data(b, "probability", "%.4f", g->probability);
  kml_data(b, "radius_m", "%.1f", g->radius_m);
  kml_data(b, "lower_m_msl", "%.1f", g->lower_agl_m + p->origin_alt_m);
  kml_data(b, "upper_m_msl", "%.1f", g->upper_agl_m + p->origin_alt_m);
  kml_data(b, "earliest_time_s", "%.3f", g->l->earliest_time_s);
  kml_data(b, "safe_time_s", "%.3f", g->l->safe_time_s);
  exp_put(b, "</ExtendedData>");
  exp_put(b, "<Polygon><extrude>1</extrude><altitudeMode>absolute</altitudeMode>"
      "<outerBoundaryIs><LinearRing><coordinates>");
  exp_circle_ring(g->lat_deg, g->lon_deg, g->radius_m, c->nv, c->ring);
  for (unsigned v = 0; v <= c->nv; v++)
    exp_put(b, "%s%.7f,%.7f,%.1f", v ? " " : "", c->ring[v][0], c->ring[v][1], alt);
  exp_put(b, "</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>\n");
}

fp_status_t exp_kml(const exp_input_t *in, exp_buf_t *out, fp_error_t *err)
{
  unsigned nv;
  double(*ring)[2];
  fp_status_t rc = exp_begin_rings(in, &ring, &nv, err);
  if (rc != FP_OK)
    return rc;
  kml_ctx_t c = { out, ring, nv };
  exp_put(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document><name>");
  exp_put_xml_str(out, in->title ? in->title : "flight pipelines");
  exp_put(out, "</name>\n"
      "<Style id=\"level\"><LineStyle><color>ff0055d5</color><width>1</width></LineStyle>"
      "<PolyStyle><color>400055d5</color></PolyStyle></Style>\n"
      "<Style id=\"circle\"><LineStyle><color>ffb27200</color><width>1</width></LineStyle>"
      "<PolyStyle><color>40b27200</color></PolyStyle></Style>\n"
      "<Style id=\"route\"><LineStyle><color>ff000000</color><width>3</width></LineStyle>"
      "</Style>\n");
  for (size_t k = 0; k < in->n_bodies; k++) {
    const pv_pipeline_t *p = in->pipe[k];
    exp_put(out, "<Folder><name>");
    exp_put_xml_str(out, exp_body_name(in, k));
    exp_put(out, "</name>");
    if (!exp_body_drawn(in, k)) {
      exp_put(out, "<description>no data: ");
      exp_put_xml_str(out, exp_no_data_reason(in, k));
      exp_put(out, "</description></Folder>\n");
      continue;
    }
    exp_put(out, "<description>%s pipeline seq %llu; circles: the pipeline at each level "
        "(docs/exports.md)</description>\n", isfinite(p->t_origin_utc_s) ? "live" : "planned",
        p->seq);
    exp_each_level(in, k, kml_level, &c);
    geo_frame_t f;
    geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG,
                   p->origin_alt_m);
    double lat, lon;
    geo_frame_point(&f, p->exp_land_east_m, p->exp_land_north_m, 0.0, &lat, &lon, NULL);
    exp_put(out, "<Placemark><name>");
    exp_put_xml_str(out, exp_body_name(in, k));
    exp_put(out, " expected landing</name>");
    kml_timespan(out, p, p->exp_land_time_s, p->latest_land_time_s);
    exp_put(out, "<Point><altitudeMode>clampToGround</altitudeMode><coordinates>%.7f,%.7f,0"
        "</coordinates></Point></Placemark>\n", lon, lat);
    exp_put(out, "</Folder>\n");
  }
  for (size_t i = 0; i < in->n_routes; i++) {
    const exp_route_t *r = &in->route[i];
    if (r->n < 2)
      continue;
    exp_put(out, "<Placemark><name>");
    exp_put_xml_str(out, r->name ? r->name : "route");
    exp_put(out, "</name><styleUrl>#route</styleUrl><LineString><altitudeMode>absolute"
        "</altitudeMode><coordinates>");
    for (size_t j = 0; j < r->n; j++)
      exp_put(out, "%s%.7f,%.7f,%.1f", j ? " " : "", r->pt[j].lon_deg, r->pt[j].lat_deg,
          r->pt[j].alt_msl_m);
    exp_put(out, "</coordinates></LineString></Placemark>\n");
  }
  exp_put(out, "</Document>\n</kml>\n");
  free(ring);
  if (out->failed)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for the KML text");
  return FP_OK;
}
