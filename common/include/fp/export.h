/*
 * The situation picture as documents other tools read: GeoJSON (RFC 7946),
 * KML 2.2 and an airspace summary in the style of a NOTAM, written from the
 * pipelines a consumer holds (fp/pipeview.h), plus optional search-route
 * polylines.  Pure: no DDS, no files (the caller writes the text).
 *
 * Invariants: every position is WGS-84 longitude/latitude in degrees (7
 * decimals, about 1 cm); a level polygon is the pipeline circle at that
 * level, its vertices at the circle's radius along the ellipsoid from the
 * circle's centre, the ring counter-clockwise and closed; only REACHED
 * levels of an OK pipeline are drawn (PASSED and NOT_REACHED levels draw
 * nothing, a pipeline that is not OK is listed as "no data", never drawn);
 * a time is ISO 8601 UTC only when the pipeline has a time origin (a plan
 * has none: the UTC fields are null and `plan` is true), and always as
 * seconds after deployment.  Heights: the system's altitudes are metres
 * above mean sea level (MSL; the site's altitude is the frame's origin),
 * given also above the site (AGL).  docs/exports.md describes every field.
 *
 * The writers are one file each (common/src/export_geojson.c, export_kml.c,
 * export_airspace.c) over one level walk (export_levels.c); their building
 * blocks have headers of their own: the text buffer (fp/export_text.h),
 * UTC times (fp/export_time.h), circles on the ellipsoid (fp/export_geo.h).
 */
#ifndef FP_EXPORT_H
#define FP_EXPORT_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/export_geo.h"
#include "fp/export_text.h"
#include "fp/export_time.h"
#include "fp/geodesy.h"
#include "fp/pipeview.h"
#include "fp/status.h"

#define EXP_DEFAULT_VERTICES 72   /* per ring, before closing: every 5 degrees */
#define EXP_MAX_VERTICES 3600
#define EXP_DEFAULT_BLOCK_M 1000.0 /* airspace blocks */

typedef struct exp_point {
  double lat_deg, lon_deg, alt_msl_m;
} exp_point_t;

/* A polyline, e.g. a helicopter's search route (start, then the landing
 * point) at the working altitude.  pt is the caller's. */
typedef struct exp_route {
  const char *name;
  size_t n;
  const exp_point_t *pt;
} exp_route_t;

/* A further circle about one level of one body, drawn as its own feature
 * with that level's limits and times: e.g. the containment circle holding
 * probability p (definition "containment"), where a pipeline carries one.
 * Centre and radius in the pipeline's frame, like the level's own. */
typedef struct exp_circle {
  size_t body;              /* index into exp_input_t.pipe */
  size_t level;             /* index into that pipeline's levels (REACHED) */
  const char *definition;   /* e.g. "containment" */
  double probability;       /* NaN: none */
  double east_m, north_m, radius_m;
} exp_circle_t;

/* What to export; every pointer is the caller's, read only during the call. */
typedef struct exp_input {
  const char *title;        /* the document's name, e.g. the mission's */
  size_t n_bodies;
  const pv_pipeline_t *const *pipe;   /* [n_bodies]; NULL: nothing received */
  const char *const *names;           /* [n_bodies] body names */
  const char *const *no_data;         /* NULL, or [n_bodies]: non-NULL: the body is no
                                         data for this reason (e.g. stale; not drawn) */
  size_t n_routes;
  const exp_route_t *route;
  size_t n_circles;
  const exp_circle_t *circle;
  unsigned vertices;        /* per ring; 0: EXP_DEFAULT_VERTICES */
} exp_input_t;

/* Whether body k of in is drawn: not no data by the caller's word
 * (no_data[k]), a pipeline received, OK and valid (pv_validate); otherwise
 * the documents list it as no data, with the reason. */
bool exp_body_drawn(const exp_input_t *in, size_t k);

/* The containment circles of every drawn body (exp_body_drawn) at
 * probability p, for in->circle: one per REACHED level that carries a
 * radius at p whose upper bound was formed, of that upper bound (the
 * decision's conservative end, docs/topics.md), definition "containment".
 * Levels without one get none (never a smaller radius).  At most max
 * into out; returns how many. */
size_t exp_containment_circles(const exp_input_t *in, double p, exp_circle_t *out, size_t max);

/* The documents, for exp_document(). */
typedef enum exp_doc { EXP_DOC_GEOJSON, EXP_DOC_KML, EXP_DOC_AIRSPACE, EXP_N_DOCS } exp_doc_t;

/* The composition both the predictor's offline exports and the display's
 * live ones use: in->circle and in->n_circles become the containment
 * circles of every drawn body at probability p (exp_containment_circles,
 * into circles[cap]: the decision's conservative radius beside the
 * envelope). */
void exp_add_containment(exp_input_t *in, double p, exp_circle_t *circles, size_t cap);

/* Append document `doc` of in to out: exp_geojson, exp_kml or
 * exp_airspace (with blocks of block_m), with their codes; FP_ERR_ARG for
 * a doc outside the enum. */
fp_status_t exp_document(const exp_input_t *in, exp_doc_t doc, double block_m, exp_buf_t *out,
                         fp_error_t *err);

/* Append the GeoJSON FeatureCollection of in to out.  FP_OK, FP_ERR_ARG
 * (bad input: vertices out of range, a circle naming a level that is not
 * REACHED) or FP_ERR_NOMEM; on error out's added text means nothing. */
fp_status_t exp_geojson(const exp_input_t *in, exp_buf_t *out, fp_error_t *err);

/* Append the KML 2.2 document of in to out (codes as exp_geojson). */
fp_status_t exp_kml(const exp_input_t *in, exp_buf_t *out, fp_error_t *err);

/* Append the airspace summary of in to out: per body, blocks of block_m
 * metres MSL (multiples of block_m) with the circle covering the pipeline
 * at every height of the block and the block's time window (codes as
 * exp_geojson; block_m must be in [10, 100000]). */
fp_status_t exp_airspace(const exp_input_t *in, double block_m, exp_buf_t *out,
                         fp_error_t *err);





#endif
