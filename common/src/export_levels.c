/*
 * What every export draws, in one place (export_internal.h): which bodies
 * are drawn or no data and why, the input check, and the walk over each
 * drawn body's REACHED levels and further circles, so that the GeoJSON, KML
 * and airspace documents always draw the same circles.
 */
#define _POSIX_C_SOURCE 200809L
#include "export_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fp/limits.h"


bool exp_body_drawn(const exp_input_t *in, size_t k)
{
  const pv_pipeline_t *p = in->pipe[k];
  if (in->no_data && in->no_data[k])
    return false;
  return p && p->status == PV_PIPE_OK && pv_validate(p, "export", NULL) == FP_OK;
}

size_t exp_containment_circles(const exp_input_t *in, double p, exp_circle_t *out, size_t max)
{
  size_t n = 0;
  for (size_t k = 0; k < in->n_bodies; k++) {
    if (!exp_body_drawn(in, k))
      continue;
    const pv_pipeline_t *pp = in->pipe[k];
    for (size_t j = 0; j < pp->n; j++) {
      const pv_level_t *l = &pp->level[j];
      if (l->state != PV_LEVEL_REACHED)
        continue;
      for (size_t c = 0; c < l->n_contain && n < max; c++) {
        const pv_containment_t *r = &l->contain[c];
        if (fabs(r->probability - p) > 1e-9 || r->hi_state != PV_BOUND_FORMED)
          continue;
        out[n++] = (exp_circle_t){ .body = k, .level = j, .definition = "containment",
                                   .probability = p, .east_m = l->east_m,
                                   .north_m = l->north_m, .radius_m = r->radius_hi_m };
      }
    }
  }
  return n;
}

const char *exp_body_name(const exp_input_t *in, size_t k)
{
  if (in->names && in->names[k])
    return in->names[k];
  return in->pipe[k] ? in->pipe[k]->body : "?";
}

const char *exp_no_data_reason(const exp_input_t *in, size_t k)
{
  const pv_pipeline_t *p = in->pipe[k];
  if (in->no_data && in->no_data[k])
    return in->no_data[k];
  if (!p)
    return "no pipeline received";
  if (p->status == PV_PIPE_FAILED)
    return "the predictor's computation failed";
  if (p->status == PV_PIPE_NO_DATA)
    return "nothing computed yet";
  return "the pipeline is not valid";
}

static void slab(const pv_pipeline_t *p, size_t k, double *lo, double *hi)
{
  const pv_level_t *L = p->level;
  double h = L[k].h_agl_m;
  double below = k > 0 ? 0.5 * (L[k - 1].h_agl_m + h) : h;
  double above = k + 1 < p->n ? 0.5 * (h + L[k + 1].h_agl_m)
                              : (k > 0 ? h + 0.5 * (h - L[k - 1].h_agl_m) : h);
  if (k == 0 && k + 1 < p->n)
    below = fmax(0.0, h - 0.5 * (L[1].h_agl_m - h));
  *lo = fmax(0.0, below);
  *hi = above;
}

static void geom_of(const pv_pipeline_t *p, size_t k, double east_m, double north_m,
                    double radius_m, level_geom_t *g)
{
  geo_frame_t f;
  geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG, p->origin_alt_m);
  g->p = p;
  g->k = k;
  g->l = &p->level[k];
  g->radius_m = radius_m;
  g->plan = !isfinite(p->t_origin_utc_s);
  geo_frame_point(&f, east_m, north_m, g->l->h_agl_m, &g->lat_deg, &g->lon_deg, NULL);
  slab(p, k, &g->lower_agl_m, &g->upper_agl_m);
}

fp_status_t exp_check_input(const exp_input_t *in, fp_error_t *err)
{
  unsigned nv = in->vertices ? in->vertices : EXP_DEFAULT_VERTICES;
  if (nv < 8 || nv > EXP_MAX_VERTICES)
    return fp_fail(err, FP_ERR_ARG, "export: %u vertices per ring, expected 8 to %d", nv,
                   EXP_MAX_VERTICES);
  if (in->n_bodies > PV_MAX_BODIES || (in->n_bodies && !in->pipe))
    return fp_fail(err, FP_ERR_ARG, "export: %zu bodies, at most %d", in->n_bodies,
                   PV_MAX_BODIES);
  for (size_t i = 0; i < in->n_circles; i++) {
    const exp_circle_t *c = &in->circle[i];
    if (c->body >= in->n_bodies || !exp_body_drawn(in, c->body) ||
        c->level >= in->pipe[c->body]->n ||
        in->pipe[c->body]->level[c->level].state != PV_LEVEL_REACHED)
      return fp_fail(err, FP_ERR_ARG, "export: circle %zu names body %zu level %zu, which is "
                     "not a reached level of a drawn pipeline", i, c->body, c->level);
    if (!(isfinite(c->radius_m) && c->radius_m >= 0.0 && c->radius_m <= PV_MAX_ABS_M &&
          fabs(c->east_m) <= PV_MAX_ABS_M && fabs(c->north_m) <= PV_MAX_ABS_M))
      return fp_fail(err, FP_ERR_RANGE, "export: circle %zu: radius %g m, centre %g, %g m out "
                     "of range", i, c->radius_m, c->east_m, c->north_m);
  }
  for (size_t i = 0; i < in->n_routes; i++)
    for (size_t j = 0; j < in->route[i].n; j++) {
      const exp_point_t *q = &in->route[i].pt[j];
      if (!(fabs(q->lat_deg) <= FP_LAT_MAX_DEG && fabs(q->lon_deg) <= FP_LON_MAX_DEG &&
            isfinite(q->alt_msl_m)))
        return fp_fail(err, FP_ERR_RANGE, "export: route %zu point %zu (%g, %g, %g) out of "
                       "range", i, j, q->lat_deg, q->lon_deg, q->alt_msl_m);
    }
  return FP_OK;
}

fp_status_t exp_begin_rings(const exp_input_t *in, double (**ring)[2], unsigned *nv,
                            fp_error_t *err)
{
  fp_status_t rc = exp_check_input(in, err);
  if (rc != FP_OK)
    return rc;
  *nv = in->vertices ? in->vertices : EXP_DEFAULT_VERTICES;
  *ring = malloc((*nv + 1) * sizeof **ring);
  if (!*ring)
    return fp_fail(err, FP_ERR_NOMEM, "export: no memory for a ring of %u vertices", *nv);
  return FP_OK;
}

void exp_each_level(const exp_input_t *in, size_t b, level_fn fn, void *ctx)
{
  const pv_pipeline_t *p = in->pipe[b];
  for (size_t k = 0; k < p->n; k++) {
    const pv_level_t *l = &p->level[k];
    if (l->state != PV_LEVEL_REACHED)
      continue;
    level_geom_t g;
    geom_of(p, k, l->east_m, l->north_m, l->radius_m, &g);
    g.definition = "envelope";
    g.probability = NAN;
    fn(in, b, &g, ctx);
  }
  for (size_t i = 0; i < in->n_circles; i++) {
    const exp_circle_t *c = &in->circle[i];
    if (c->body != b)
      continue;
    level_geom_t g;
    geom_of(p, c->level, c->east_m, c->north_m, c->radius_m, &g);
    g.definition = c->definition ? c->definition : "circle";
    g.probability = c->probability;
    fn(in, b, &g, ctx);
  }
}
