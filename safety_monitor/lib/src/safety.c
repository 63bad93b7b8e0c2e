/* The safe-airspace decision (see safety/safety.h). */
#include "safety/safety.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/geodesy.h"
#include "fp/limits.h"
#include "fp/text.h"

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

static void no_data(safety_body_result_t *r, const char *why)
{
  r->verdict = SAFETY_NO_DATA;
  fp_strcpy(r->reason, sizeof r->reason, why);
  r->time_until_safe_s = r->distance_m = r->radius_m = r->margin_m = NAN;
  r->escape_heading_deg = r->away_heading_deg = NAN;
}

/* Safe by time; the caller writes the reason. */
static void safe_by_time(safety_body_result_t *r)
{
  r->verdict = SAFETY_SAFE_BY_TIME;
  r->time_until_safe_s = 0.0;
  r->distance_m = r->radius_m = r->margin_m = r->escape_heading_deg = NAN;
  r->away_heading_deg = NAN;
}

static const char *const PREDATES = "the sample predates the body's passage of this height";

/* The decision for one body into *r; true when the sample predates the
 * body's passage of its height (r then says NO DATA). */
static bool check_body(const safety_heli_t *heli, const pv_pipeline_t *p,
                       const safety_clock_t *clk, const pv_definition_t *def,
                       safety_body_result_t *r)
{
  r->h_agl_m = NAN;
  /* everything but its age first: the age depends on the height (below) */
  const char *why = pv_distrust(p, clk->now_utc_s, HUGE_VAL, clk->max_skew_s);
  if (why) {
    no_data(r, why);
    return false;
  }
  if (!(fabs(p->origin_lat_deg) <= FP_LAT_MAX_DEG && fabs(p->origin_lon_deg) <= FP_LON_MAX_DEG &&
        p->origin_alt_m >= FP_SITE_ALT_MIN_M && p->origin_alt_m <= FP_SITE_ALT_MAX_M)) {
    no_data(r, "the pipeline's frame origin is out of range");
    return false;
  }
  /* every level, not only the two around the helicopter: heights out of
   * order elsewhere would make the look-up pick the wrong pair */
  if (pv_validate_levels(p, "", NULL) != FP_OK) {
    no_data(r, "the pipeline's levels are invalid or out of order");
    return false;
  }
  geo_frame_t f;
  geo_frame_init(&f, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG, p->origin_alt_m);
  double enu[3];
  geo_lla_deg_to_enu(&f, heli->lat_deg, heli->lon_deg, heli->alt_m, enu);
  double h = geo_frame_height(&f, enu);
  if (!isfinite(h) || !isfinite(enu[0]) || !isfinite(enu[1])) {
    no_data(r, "the helicopter's position in the pipeline's frame is not finite");
    return false;
  }
  r->h_agl_m = h;
  /* a stale pipeline still answers where the body has passed (a passage
   * stays true: a landed body's last pipeline), and nowhere else */
  if ((why = pv_distrust_at(p, clk->now_utc_s, clk->max_age_s, clk->max_skew_s, h)) != NULL) {
    no_data(r, why);
    return false;
  }
  pv_level_t lv;
  if ((why = pv_at_height_by(p, h, def, &lv)) != NULL) {
    char d[64], text[sizeof r->reason];
    snprintf(text, sizeof text, "%s (decision: %s)", why, pv_definition_name(def, d, sizeof d));
    no_data(r, text);
    return false;
  }
  double t_rel = fmin(heli->t_utc_s, clk->now_utc_s) - p->t_origin_utc_s;
  switch (lv.state) {
  case PV_LEVEL_NOT_REACHED:
    /* Zou 2024 Fig. 3, time check: no trajectory is ever at this height. */
    safe_by_time(r);
    snprintf(r->reason, sizeof r->reason, "no trajectory reaches %.0f m", h);
    return false;
  case PV_LEVEL_PASSED:
    if (t_rel >= lv.passed_time_s) {
      safe_by_time(r);
      snprintf(r->reason, sizeof r->reason, "passed %.0f m at %.1f s", h, lv.passed_time_s);
      return false;
    }
    no_data(r, PREDATES);
    return true;
  case PV_LEVEL_REACHED: break;
  }
  if (t_rel > lv.safe_time_s) {
    /* Zou 2024 Fig. 3, time check: after the safe time the body cannot be
     * at or above this altitude. */
    safe_by_time(r);
    snprintf(r->reason, sizeof r->reason, "after the safe time %.1f s at %.0f m",
             lv.safe_time_s, h);
    return false;
  }
  /* Space check: the horizontal distance to the expected position. */
  double de = enu[0] - lv.east_m, dn = enu[1] - lv.north_m;
  double d = sqrt(de * de + dn * dn);
  r->distance_m = d;
  r->radius_m = lv.radius_m;
  r->margin_m = d - lv.radius_m;
  r->time_until_safe_s = lv.safe_time_s - t_rel;
  r->escape_heading_deg = NAN;
  /* away from the expected position (north if exactly on it) */
  r->away_heading_deg = d > 0.0 ? fmod(atan2(de, dn) / GEO_DEG + 360.0, 360.0) : 0.0;
  if (d > lv.radius_m) {
    r->verdict = SAFETY_SAFE_BY_DISTANCE;
    snprintf(r->reason, sizeof r->reason, "%.0f m outside the %.0f m pipeline at %.0f m",
             r->margin_m, lv.radius_m, h);
    return false;
  }
  /* At risk: fly directly away from the expected position (north if the
   * helicopter is exactly on it). */
  r->verdict = SAFETY_AT_RISK;
  r->escape_heading_deg = r->away_heading_deg;
  snprintf(r->reason, sizeof r->reason,
           "%.0f m inside the %.0f m pipeline at %.0f m, %.0f s before its safe time",
           -r->margin_m, lv.radius_m, h, r->time_until_safe_s);
  return false;
}

/* The overall verdict from the bodies': at risk > no data > safe (by time
 * only if every body is safe by time); never safe with no bodies. */
static void form_overall(safety_advisory_t *out)
{
  bool risk = false, unknown = out->n == 0, all_time = true;
  for (size_t k = 0; k < out->n; k++) {
    risk = risk || out->body[k].verdict == SAFETY_AT_RISK;
    unknown = unknown || out->body[k].verdict == SAFETY_NO_DATA;
    all_time = all_time && out->body[k].verdict == SAFETY_SAFE_BY_TIME;
  }
  out->overall = risk      ? SAFETY_AT_RISK
                 : unknown ? SAFETY_NO_DATA
                 : all_time ? SAFETY_SAFE_BY_TIME
                            : SAFETY_SAFE_BY_DISTANCE;
}

/* Whether prev was the body's pipeline current at the sample's time (see
 * safety_check_hist), given the current one p. */
static bool current_then(const pv_pipeline_t *prev, const pv_pipeline_t *p,
                         const safety_heli_t *heli, const safety_clock_t *clk)
{
  return prev && p && prev->t_origin_utc_s == p->t_origin_utc_s &&
         !(prev->valid_from_utc_s > p->valid_from_utc_s) &&
         prev->valid_from_utc_s - heli->t_utc_s <= clk->max_skew_s;
}

void safety_check_hist(const safety_heli_t *heli, const char *const *bodies, size_t n_bodies,
                       const pv_pipeline_t *const *pipes, const pv_pipeline_t *const *prev,
                       const safety_clock_t *clk, const pv_definition_t *def,
                       safety_advisory_t *out)
{
  memset(out, 0, sizeof *out);
  out->def = def ? *def : (pv_definition_t){ PV_DEF_ENVELOPE, (double)NAN };
  out->n = n_bodies < SAFETY_MAX_BODIES ? n_bodies : SAFETY_MAX_BODIES;
  for (size_t k = 0; k < out->n; k++) {
    safety_body_result_t *r = &out->body[k];
    fp_strcpy(r->body, sizeof r->body, bodies[k]);
    r->h_agl_m = NAN;
    if (!isfinite(heli->t_utc_s) || !isfinite(heli->lat_deg) || !isfinite(heli->lon_deg) ||
        !isfinite(heli->alt_m) || !(fabs(heli->lat_deg) <= FP_LAT_MAX_DEG) ||
        !(fabs(heli->lon_deg) <= FP_LON_MAX_DEG) ||
        !(heli->alt_m >= FP_HELI_ALT_MIN_M && heli->alt_m <= FP_HELI_ALT_MAX_M))
      no_data(r, "the helicopter sample is not finite or out of range");
    else if (!isfinite(clk->now_utc_s) || !(heli->t_utc_s - clk->now_utc_s <= clk->max_skew_s))
      no_data(r, "the helicopter sample is from the future");
    else if (check_body(heli, pipes[k], clk, def, r) && prev &&
             current_then(prev[k], pipes[k], heli, clk)) {
      /* judged as when it was taken: the pipeline then, its age then */
      safety_clock_t then = { fmin(heli->t_utc_s, clk->now_utc_s), clk->max_age_s,
                              clk->max_skew_s };
      safety_body_result_t r2 = *r;
      if (!check_body(heli, prev[k], &then, def, &r2)) {
        *r = r2;
        size_t len = strlen(r->reason);
        snprintf(r->reason + len, sizeof r->reason - len,
                 " (the pipeline current at the sample's time, seq %llu)",
                 (unsigned long long)prev[k]->seq);
      }
    }
  }
  form_overall(out);
}

void safety_check(const safety_heli_t *heli, const char *const *bodies, size_t n_bodies,
                  const pv_pipeline_t *const *pipes, const safety_clock_t *clk,
                  const pv_definition_t *def, safety_advisory_t *out)
{
  safety_check_hist(heli, bodies, n_bodies, pipes, NULL, clk, def, out);
}

/* A body's verdict as the calm hold reads it. */
static calm_obs_t calm_obs_of(const safety_body_result_t *r)
{
  switch (r->verdict) {
  case SAFETY_AT_RISK: return (calm_obs_t){ CALM_INSIDE, r->margin_m, r->radius_m };
  case SAFETY_SAFE_BY_DISTANCE: return (calm_obs_t){ CALM_OUTSIDE, r->margin_m, r->radius_m };
  case SAFETY_SAFE_BY_TIME: return (calm_obs_t){ CALM_CLEAR, (double)NAN, (double)NAN };
  case SAFETY_NO_DATA: break;
  }
  return (calm_obs_t){ CALM_UNKNOWN, (double)NAN, (double)NAN };
}

bool safety_within_release(const safety_release_t *rel, const safety_body_result_t *r)
{
  calm_obs_t o = calm_obs_of(r);
  return calm_within_release(rel, &o);
}

void safety_calm(safety_hold_t *h, const safety_release_t *rel,
                 const pv_pipeline_t *const *pipes, const safety_advisory_t *before,
                 safety_advisory_t *a)
{
  for (size_t k = 0; k < a->n; k++) {
    safety_body_result_t *r = &a->body[k];
    const pv_pipeline_t *p = pipes[k];
    const safety_body_result_t *b = before && k < before->n ? &before->body[k] : NULL;
    calm_obs_t now = calm_obs_of(r), then = b ? calm_obs_of(b) : now;
    calm_hold_by_t by = calm_step(h, k, rel, p ? &p->t_origin_utc_s : NULL, &now,
                                  b ? &then : NULL);
    if (by == CALM_AS_SEEN)
      continue;
    double release = calm_release_margin(rel, r->radius_m);
    r->verdict = SAFETY_AT_RISK;
    r->held = true;
    r->escape_heading_deg = r->away_heading_deg;
    if (by == CALM_HELD_BEFORE)
      snprintf(r->reason, sizeof r->reason,
               "held at risk: %.0f m outside the %.0f m pipeline at %.0f m but %.0f m on the "
               "one before, released beyond %.0f m on both, %.0f s before its safe time",
               r->margin_m, r->radius_m, r->h_agl_m, b->margin_m, release,
               r->time_until_safe_s);
    else
      snprintf(r->reason, sizeof r->reason,
               "held at risk: %.0f m outside the %.0f m pipeline at %.0f m, released beyond "
               "%.0f m, %.0f s before its safe time", r->margin_m, r->radius_m, r->h_agl_m,
               release, r->time_until_safe_s);
  }
  form_overall(a);
}

void safety_tally_add(safety_tally_t *t, safety_verdict_t plain, safety_verdict_t calm)
{
  if (t->have) {
    t->plain_changes += plain != t->plain;
    t->calm_changes += calm != t->calm;
  }
  t->have = true;
  t->plain = plain;
  t->calm = calm;
  t->advisories++;
}
