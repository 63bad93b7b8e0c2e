/*
 * The display's input validators (see display/scene.h): tracks (the rule of
 * fp/limits.h the predictor applies), advisories and routes.  Each names
 * the field, the value and the limit; none changes the scene.
 */
#include "display/scene.h"

#include <math.h>
#include <stdio.h>

#include "fp/limits.h"

fp_status_t scene_track_validate(const scene_t *s, const scene_track_t *t, double now_utc_s,
                                 const char *src, fp_error_t *err)
{
  if (!(isfinite(t->t_utc_s) && t->t_utc_s > 0.0))
    return fp_fail(err, FP_ERR_NONFINITE, "%s: t_utc_s = %g", src, t->t_utc_s);
  if (t->t_utc_s - now_utc_s > s->max_skew_s)
    return fp_fail(err, FP_ERR_RANGE, "%s: t_utc_s = %.3f s is %.3f s ahead of the clock "
                   "(at most %g s)", src, t->t_utc_s, t->t_utc_s - now_utc_s, s->max_skew_s);
  if (!(fabs(t->lat_deg) <= FP_LAT_MAX_DEG) || !(fabs(t->lon_deg) <= FP_LON_MAX_DEG))
    return fp_fail(err, FP_ERR_RANGE, "%s: position (%g, %g) deg out of range", src,
                   t->lat_deg, t->lon_deg);
  /* the predictor's rule (fp/limits.h): the same tracks are taken by both */
  double alt_lo = s->site_alt_m - FP_TRACK_BELOW_SITE_M;
  if (!(t->alt_m >= alt_lo && t->alt_m <= FP_TRACK_ALT_MAX_M))
    return fp_fail(err, FP_ERR_RANGE, "%s: altitude_m = %g out of range [%g, %g]", src,
                   t->alt_m, alt_lo, FP_TRACK_ALT_MAX_M);
  double v[3] = { t->vel_east_mps, t->vel_north_mps, t->vel_up_mps };
  for (int i = 0; i < 3; i++)
    if (!(fabs(v[i]) <= FP_SPEED_MAX_MPS))
      return fp_fail(err, FP_ERR_RANGE, "%s: velocity component %d = %g m/s out of range "
                     "(at most %g)", src, i, v[i], FP_SPEED_MAX_MPS);
  if (!(t->pos_sigma_m >= FP_TRACK_POS_SIGMA_MIN_M && t->pos_sigma_m <= FP_TRACK_POS_SIGMA_MAX_M))
    return fp_fail(err, FP_ERR_RANGE, "%s: pos_sigma_m = %g out of range [%g, %g]", src,
                   t->pos_sigma_m, FP_TRACK_POS_SIGMA_MIN_M, FP_TRACK_POS_SIGMA_MAX_M);
  return FP_OK;
}

static bool verdict_ok(scene_verdict_t v)
{
  return v == SCENE_SAFE_BY_TIME || v == SCENE_SAFE_BY_DISTANCE || v == SCENE_AT_RISK ||
         v == SCENE_NO_DATA;
}

fp_status_t scene_advisory_validate(const scene_advisory_t *a, const char *src,
                                    fp_error_t *err)
{
  if (!verdict_ok(a->overall))
    return fp_fail(err, FP_ERR_RANGE, "%s: overall verdict %d unknown", src, (int)a->overall);
  if (!(isfinite(a->t_utc_s) && a->t_utc_s > 0.0 && a->t_utc_s < PV_MAX_UTC_S))
    return fp_fail(err, FP_ERR_RANGE, "%s: t_utc_s = %g", src, a->t_utc_s);
  if (a->n > SCENE_MAX_ADVICE)
    return fp_fail(err, FP_ERR_RANGE, "%s: %zu bodies, at most %d", src, a->n,
                   SCENE_MAX_ADVICE);
  bool at_risk = false;
  for (size_t k = 0; k < a->n; k++) {
    const scene_advice_t *b = &a->body[k];
    if (!verdict_ok(b->verdict))
      return fp_fail(err, FP_ERR_RANGE, "%s: body %zu verdict %d unknown", src, k,
                     (int)b->verdict);
    if (b->verdict == SCENE_AT_RISK) {
      at_risk = true;
      if (!(fabs(b->escape_heading_deg) <= 360.0))
        return fp_fail(err, FP_ERR_RANGE, "%s: body %.32s AT_RISK with escape heading %g deg",
                       src, b->body, b->escape_heading_deg);
    }
  }
  /* the overall verdict is the worst: AT_RISK > NO_DATA > safe */
  if (a->overall == SCENE_AT_RISK) {
    if (!at_risk)
      return fp_fail(err, FP_ERR_RANGE, "%s: overall AT_RISK without an at-risk body", src);
    if (!(fabs(a->escape_heading_deg) <= 360.0))
      return fp_fail(err, FP_ERR_RANGE, "%s: AT_RISK with escape heading %g deg", src,
                     a->escape_heading_deg);
  } else if (at_risk) {
    return fp_fail(err, FP_ERR_RANGE, "%s: a body AT_RISK but overall %s", src,
                   scene_verdict_name(a->overall));
  }
  return FP_OK;
}

fp_status_t scene_route_validate(const scene_route_t *r, const char *src, fp_error_t *err)
{
  if (r->status != SCENE_ROUTE_OK && r->status != SCENE_ROUTE_NONE &&
      r->status != SCENE_ROUTE_NO_DATA)
    return fp_fail(err, FP_ERR_RANGE, "%s: status %d unknown", src, (int)r->status);
  if (r->status != SCENE_ROUTE_OK)
    return FP_OK;
  const double ll[4] = { r->start_lat_deg, r->start_lon_deg, r->landing_lat_deg,
                         r->landing_lon_deg };
  for (int i = 0; i < 4; i++)
    if (!(fabs(ll[i]) <= (i % 2 ? FP_LON_MAX_DEG : FP_LAT_MAX_DEG)))
      return fp_fail(err, FP_ERR_RANGE, "%s: route point coordinate %d = %g deg out of range",
                     src, i, ll[i]);
  if (!(fabs(r->heading_deg) <= 360.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: heading %g deg", src, r->heading_deg);
  if (!(fabs(r->depart_time_s) <= PV_MAX_ABS_S) || !(fabs(r->arrive_time_s) <= PV_MAX_ABS_S))
    return fp_fail(err, FP_ERR_RANGE, "%s: depart %g s, arrive %g s out of range", src,
                   r->depart_time_s, r->arrive_time_s);
  return FP_OK;
}
