/* The safe-airspace decision (see safety/safety.h). */
#include "safety/safety.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/geodesy.h"

const char *safety_verdict_name(safety_verdict_t v)
{
  switch (v) {
  case SAFETY_SAFE_BY_TIME: return "safe by time";
  case SAFETY_SAFE_BY_DISTANCE: return "safe by distance";
  case SAFETY_AT_RISK: return "at risk";
  case SAFETY_NO_DATA: return "no data";
  }
  return "?";
}

void safety_at_height(const safety_pipeline_t *p, double h, safety_level_t *out)
{
  const safety_level_t *L = p->level;
  size_t n = p->n;
  if (h <= L[0].h_agl_m) {
    *out = L[0];
    return;
  }
  if (h >= L[n - 1].h_agl_m) {
    *out = L[n - 1];
    return;
  }
  size_t k = 0;
  while (k + 1 < n && L[k + 1].h_agl_m < h)
    k++;
  const safety_level_t *a = &L[k], *b = &L[k + 1];
  double w = (h - a->h_agl_m) / (b->h_agl_m - a->h_agl_m);
  out->h_agl_m = h;
  /* A level nobody reaches on one side: the other side's values, so a
   * radius never shrinks to nothing by interpolation toward a NAN. */
  if (isnan(a->radius_m) || isnan(b->radius_m)) {
    *out = isnan(a->radius_m) ? *b : *a;
    out->h_agl_m = h;
    return;
  }
  out->radius_m = a->radius_m + w * (b->radius_m - a->radius_m);
  out->safe_time_s = fmax(a->safe_time_s, b->safe_time_s); /* conservative */
  out->east_m = a->east_m + w * (b->east_m - a->east_m);
  out->north_m = a->north_m + w * (b->north_m - a->north_m);
}

const char *safety_distrust(const safety_pipeline_t *p, double t_utc_s, double max_age_s)
{
  if (!p)
    return "no pipeline received for this body";
  if (p->status == SAFETY_PIPE_FAILED)
    return "the predictor reports its last computation failed";
  if (p->status != SAFETY_PIPE_OK || p->n == 0)
    return "the pipeline carries no data";
  if (isnan(p->t_origin_utc_s))
    return "the pipeline is a plan: no deployment time yet";
  if (!(t_utc_s - p->valid_from_utc_s <= max_age_s))
    return "the pipeline is stale";
  return NULL;
}

static void no_data(safety_body_result_t *r, const char *why)
{
  r->verdict = SAFETY_NO_DATA;
  snprintf(r->reason, sizeof r->reason, "%s", why);
  r->time_until_safe_s = r->distance_m = r->radius_m = r->margin_m = NAN;
  r->escape_heading_deg = NAN;
}

static void check_body(const safety_heli_t *heli, const safety_pipeline_t *p, double max_age_s,
                       safety_body_result_t *r)
{
  r->h_agl_m = NAN;
  const char *why = safety_distrust(p, heli->t_utc_s, max_age_s);
  if (why) {
    no_data(r, why);
    return;
  }
  geo_frame_t f;
  geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG, p->origin_alt_m);
  double ecef[3], enu[3];
  geo_lla_to_ecef(heli->lat_deg * GEO_DEG, heli->lon_deg * GEO_DEG, heli->alt_m, ecef);
  geo_frame_from_ecef(&f, ecef, enu);
  double h = geo_frame_height(&f, enu);
  r->h_agl_m = h;
  safety_level_t lv;
  safety_at_height(p, h, &lv);
  double t_rel = heli->t_utc_s - p->t_origin_utc_s;
  r->escape_heading_deg = NAN;
  if (isnan(lv.radius_m) || isnan(lv.safe_time_s) || t_rel > lv.safe_time_s) {
    /* Zou 2024 Fig. 3, time check: after the safe time the body cannot be
     * at or above this altitude (or no trajectory ever is). */
    r->verdict = SAFETY_SAFE_BY_TIME;
    snprintf(r->reason, sizeof r->reason, "after the safe time %.1f s at %.0f m",
             lv.safe_time_s, h);
    r->time_until_safe_s = 0.0;
    r->distance_m = r->radius_m = r->margin_m = NAN;
    return;
  }
  /* Space check: the horizontal distance to the expected position. */
  double de = enu[0] - lv.east_m, dn = enu[1] - lv.north_m;
  double d = sqrt(de * de + dn * dn);
  r->distance_m = d;
  r->radius_m = lv.radius_m;
  r->margin_m = d - lv.radius_m;
  r->time_until_safe_s = lv.safe_time_s - t_rel;
  if (d > lv.radius_m) {
    r->verdict = SAFETY_SAFE_BY_DISTANCE;
    snprintf(r->reason, sizeof r->reason, "%.0f m outside the %.0f m pipeline at %.0f m",
             r->margin_m, lv.radius_m, h);
    return;
  }
  /* At risk: fly directly away from the expected position (north if the
   * helicopter is exactly on it). */
  r->verdict = SAFETY_AT_RISK;
  r->escape_heading_deg = d > 0.0 ? fmod(atan2(de, dn) / GEO_DEG + 360.0, 360.0) : 0.0;
  snprintf(r->reason, sizeof r->reason,
           "%.0f m inside the %.0f m pipeline at %.0f m, %.0f s before its safe time",
           -r->margin_m, lv.radius_m, h, r->time_until_safe_s);
}

void safety_check(const safety_heli_t *heli, const char *const *bodies, size_t n_bodies,
                  const safety_pipeline_t *const *pipes, double max_age_s,
                  safety_advisory_t *out)
{
  memset(out, 0, sizeof *out);
  out->n = n_bodies < SAFETY_MAX_BODIES ? n_bodies : SAFETY_MAX_BODIES;
  bool risk = false, unknown = out->n == 0;
  for (size_t k = 0; k < out->n; k++) {
    safety_body_result_t *r = &out->body[k];
    snprintf(r->body, sizeof r->body, "%s", bodies[k]);
    if (!isfinite(heli->t_utc_s) || !isfinite(heli->lat_deg) || !isfinite(heli->lon_deg) ||
        !isfinite(heli->alt_m))
      no_data(r, "the helicopter sample is not finite");
    else
      check_body(heli, pipes[k], max_age_s, r);
    risk = risk || r->verdict == SAFETY_AT_RISK;
    unknown = unknown || r->verdict == SAFETY_NO_DATA;
  }
  out->overall = risk ? SAFETY_AT_RISK : unknown ? SAFETY_NO_DATA : SAFETY_SAFE_BY_DISTANCE;
  /* Overall "safe": by time only if every body is safe by time. */
  if (!risk && !unknown) {
    bool all_time = true;
    for (size_t k = 0; k < out->n; k++)
      all_time = all_time && out->body[k].verdict == SAFETY_SAFE_BY_TIME;
    if (all_time)
      out->overall = SAFETY_SAFE_BY_TIME;
  }
}
