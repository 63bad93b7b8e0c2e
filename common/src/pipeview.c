/* A received flight pipeline: validation and look-up (see fp/pipeview.h). */
#include "fp/pipeview.h"

#include <math.h>
#include <stdio.h>

#include "fp/limits.h"

const char *pv_level_state_name(pv_level_state_t s)
{
  switch (s) {
  case PV_LEVEL_REACHED: return "reached";
  case PV_LEVEL_PASSED: return "passed";
  case PV_LEVEL_NOT_REACHED: return "not reached";
  }
  return "?";
}

static bool within(double v, double lim)
{
  return fabs(v) <= lim; /* false for NaN */
}

/* The envelope holds every trajectory and a containment bound is a
 * quantile of the same sampled distances, so a bound above it is an
 * inconsistency; the millimetre covers the two computations' rounding. */
#define PV_ENVELOPE_SLACK_M 1e-3

/* A reached level's containment radii (see pv_level_validate). */
static fp_status_t containment_validate(const pv_level_t *l, size_t k, const char *src,
                                        fp_error_t *err)
{
  if (l->n_contain > PV_MAX_CONTAINMENT)
    return fp_fail(err, FP_ERR_RANGE, "%s: level %zu (%g m): %zu containment radii, at most %d",
                   src, k, l->h_agl_m, l->n_contain, PV_MAX_CONTAINMENT);
  for (size_t c = 0; c < l->n_contain; c++) {
    const pv_containment_t *q = &l->contain[c];
    if (!(q->probability > 0.0 && q->probability < 1.0))
      return fp_fail(err, FP_ERR_RANGE, "%s: level %zu (%g m): containment %zu probability %g "
                     "not in (0, 1)", src, k, l->h_agl_m, c, q->probability);
    if (c > 0 && !(q->probability > l->contain[c - 1].probability))
      return fp_fail(err, FP_ERR_ORDER, "%s: level %zu (%g m): containment %zu probability %g "
                     "not above the previous %g", src, k, l->h_agl_m, c, q->probability,
                     l->contain[c - 1].probability);
    if ((q->lo_state != PV_BOUND_FORMED && q->lo_state != PV_BOUND_TOO_FEW_SAMPLES) ||
        (q->hi_state != PV_BOUND_FORMED && q->hi_state != PV_BOUND_TOO_FEW_SAMPLES))
      return fp_fail(err, FP_ERR_RANGE, "%s: level %zu (%g m): containment %zu (p = %g) bound "
                     "state %d/%d unknown", src, k, l->h_agl_m, c, q->probability,
                     (int)q->lo_state, (int)q->hi_state);
    bool lo = q->lo_state == PV_BOUND_FORMED, hi = q->hi_state == PV_BOUND_FORMED;
    if (!(q->radius_m >= 0.0 && q->radius_m <= l->radius_m + PV_ENVELOPE_SLACK_M) ||
        (lo && !(q->radius_lo_m >= 0.0 && q->radius_lo_m <= q->radius_m)) ||
        (hi && !(q->radius_hi_m >= q->radius_m &&
                 q->radius_hi_m <= l->radius_m + PV_ENVELOPE_SLACK_M)))
      return fp_fail(err, FP_ERR_RANGE, "%s: level %zu (%g m): containment %zu (p = %g) radius "
                     "%g m in [%g, %g] m not finite or not 0 <= lo <= radius <= hi <= the "
                     "envelope %g m", src, k, l->h_agl_m, c, q->probability, q->radius_m,
                     lo ? q->radius_lo_m : 0.0, hi ? q->radius_hi_m : l->radius_m,
                     l->radius_m);
    if (c > 0 && !(q->radius_m >= l->contain[c - 1].radius_m))
      return fp_fail(err, FP_ERR_ORDER, "%s: level %zu (%g m): containment radius %g m at p = "
                     "%g below %g m at p = %g", src, k, l->h_agl_m, q->radius_m, q->probability,
                     l->contain[c - 1].radius_m, l->contain[c - 1].probability);
  }
  return FP_OK;
}

fp_status_t pv_level_validate(const pv_level_t *l, size_t k, const char *src, fp_error_t *err)
{
  if (!within(l->h_agl_m, PV_MAX_H_M))
    return fp_fail(err, FP_ERR_RANGE, "%s: level %zu height %g m not finite or beyond %g m",
                   src, k, l->h_agl_m, PV_MAX_H_M);
  switch (l->state) {
  case PV_LEVEL_REACHED:
    if (!(l->radius_m >= 0.0 && l->radius_m <= PV_MAX_ABS_M) ||
        !within(l->east_m, PV_MAX_ABS_M) || !within(l->north_m, PV_MAX_ABS_M))
      return fp_fail(err, FP_ERR_RANGE, "%s: level %zu (%g m, reached): radius %g m at "
                     "(%g, %g) m not finite or out of range", src, k, l->h_agl_m,
                     l->radius_m, l->east_m, l->north_m);
    if (!within(l->safe_time_s, PV_MAX_ABS_S) || !within(l->earliest_time_s, PV_MAX_ABS_S) ||
        !(l->earliest_time_s <= l->safe_time_s))
      return fp_fail(err, FP_ERR_RANGE, "%s: level %zu (%g m, reached): earliest time %g s, "
                     "safe time %g s not finite, out of range or safe before earliest", src,
                     k, l->h_agl_m, l->earliest_time_s, l->safe_time_s);
    return containment_validate(l, k, src, err);
  case PV_LEVEL_PASSED:
    if (!within(l->passed_time_s, PV_MAX_ABS_S))
      return fp_fail(err, FP_ERR_RANGE, "%s: level %zu (%g m, passed): passed time %g s not "
                     "finite or out of range", src, k, l->h_agl_m, l->passed_time_s);
    return FP_OK;
  case PV_LEVEL_NOT_REACHED:
    return FP_OK;
  }
  return fp_fail(err, FP_ERR_RANGE, "%s: level %zu state %d unknown", src, k, (int)l->state);
}

fp_status_t pv_validate_levels(const pv_pipeline_t *p, const char *src, fp_error_t *err)
{
  if (p->n > PV_MAX_LEVELS)
    return fp_fail(err, FP_ERR_RANGE, "%s: %zu levels, at most %d", src, p->n, PV_MAX_LEVELS);
  bool reached_above = false;
  for (size_t k = p->n; k-- > 0;) {
    const pv_level_t *l = &p->level[k];
    fp_status_t rc = pv_level_validate(l, k, src, err);
    if (rc != FP_OK)
      return rc;
    if (k + 1 < p->n && !(l->h_agl_m < p->level[k + 1].h_agl_m))
      return fp_fail(err, FP_ERR_ORDER, "%s: level %zu height %g m not below level %zu's %g m",
                     src, k, l->h_agl_m, k + 1, p->level[k + 1].h_agl_m);
    if (l->state == PV_LEVEL_PASSED && reached_above)
      return fp_fail(err, FP_ERR_ORDER, "%s: level %zu (%g m) passed below a reached level",
                     src, k, l->h_agl_m);
    reached_above = reached_above || l->state == PV_LEVEL_REACHED;
  }
  return FP_OK;
}

fp_status_t pv_sample_size_validate(const pv_sample_size_t *z, const char *src,
                                    fp_error_t *err)
{
  const char *w = "sample_size";
  if (z->mode != PV_SAMPLES_FIXED && z->mode != PV_SAMPLES_ADAPTIVE)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.mode %d unknown", src, w, (int)z->mode);
  if ((unsigned)z->stop > PV_STOP_MAX_SAMPLES)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.stop %d unknown", src, w, (int)z->stop);
  if ((unsigned)z->reached_state > PV_WIDTH_NO_LEVEL)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.reached_state %d unknown", src, w,
                   (int)z->reached_state);
  bool fixed = z->mode == PV_SAMPLES_FIXED;
  if (fixed != (z->stop == PV_STOP_FIXED) || fixed != (z->reached_state == PV_WIDTH_NOT_JUDGED))
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.mode %s with stop %d and reached_state %d "
                   "(STOP_FIXED and WIDTH_NOT_JUDGED exactly when SAMPLES_FIXED)", src, w,
                   fixed ? "SAMPLES_FIXED" : "SAMPLES_ADAPTIVE", (int)z->stop,
                   (int)z->reached_state);
  if (fixed)
    return FP_OK; /* nothing else applies */
  if (z->batches < 1)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.batches = %lu, at least 1", src, w, z->batches);
  if (!(z->target_rel_ci > 0.0 && z->target_rel_ci <= 1.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.target_rel_ci = %g not in (0, 1]", src, w,
                   z->target_rel_ci);
  if (!(z->target_probability > 0.0 && z->target_probability < 1.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.target_probability = %g not in (0, 1)", src, w,
                   z->target_probability);
  if (z->has_time_budget && !(z->time_budget_s > 0.0 && z->time_budget_s <= 86400.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.time_budget_s = %g s not in (0, 86400]", src, w,
                   z->time_budget_s);
  if (z->max_samples < z->samples)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.max_samples = %lu below the %lu samples used",
                   src, w, z->max_samples, z->samples);
  bool located = z->reached_state == PV_WIDTH_FINITE || z->reached_state == PV_WIDTH_INFINITE;
  if (z->reached_state == PV_WIDTH_FINITE &&
      !(z->reached_rel_ci >= 0.0 && isfinite(z->reached_rel_ci)))
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.reached_rel_ci = %g not finite and >= 0 "
                   "(WIDTH_FINITE)", src, w, z->reached_rel_ci);
  if (located && z->worst_body[0] == '\0')
    return fp_fail(err, FP_ERR_MISSING, "%s: %s.worst_body empty with a width judged", src, w);
  if (located && !(z->worst_h_agl_m >= 0.0 && z->worst_h_agl_m <= PV_MAX_H_M))
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.worst_h_agl_m = %g m not in [0, %g]", src, w,
                   z->worst_h_agl_m, PV_MAX_H_M);
  bool met = z->reached_state == PV_WIDTH_FINITE && z->reached_rel_ci <= z->target_rel_ci;
  if (met != (z->stop == PV_STOP_TARGET_MET))
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.stop %d with the target %s (STOP_TARGET_MET "
                   "exactly when a finite reached_rel_ci %g <= target_rel_ci %g)", src, w,
                   (int)z->stop, met ? "met" : "not met", z->reached_rel_ci, z->target_rel_ci);
  if (z->stop == PV_STOP_TIME_BUDGET && !z->has_time_budget)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s.stop STOP_TIME_BUDGET without a time budget", src,
                   w);
  return FP_OK;
}

fp_status_t pv_validate(const pv_pipeline_t *p, const char *src, fp_error_t *err)
{
  if (p->n > PV_MAX_LEVELS || p->n_cross > PV_MAX_CROSSINGS)
    return fp_fail(err, FP_ERR_RANGE, "%s: %zu levels and %zu crossings, at most %d and %d",
                   src, p->n, p->n_cross, PV_MAX_LEVELS, PV_MAX_CROSSINGS);
  if (p->status != PV_PIPE_OK && p->status != PV_PIPE_FAILED && p->status != PV_PIPE_NO_DATA)
    return fp_fail(err, FP_ERR_RANGE, "%s: status %d unknown", src, (int)p->status);
  if (!within(p->origin_lat_deg, FP_LAT_MAX_DEG) || !within(p->origin_lon_deg, FP_LON_MAX_DEG) ||
      !(p->origin_alt_m >= FP_SITE_ALT_MIN_M && p->origin_alt_m <= FP_SITE_ALT_MAX_M))
    return fp_fail(err, FP_ERR_RANGE, "%s: frame origin (%g, %g, %g) out of range", src,
                   p->origin_lat_deg, p->origin_lon_deg, p->origin_alt_m);
  if (p->status == PV_PIPE_OK) {
    if (p->n == 0)
      return fp_fail(err, FP_ERR_MISSING, "%s: status OK with no levels", src);
    if (!(p->valid_from_utc_s > 0.0 && p->valid_from_utc_s < PV_MAX_UTC_S))
      return fp_fail(err, FP_ERR_RANGE, "%s: valid_from_utc_s = %g not in (0, %g)", src,
                     p->valid_from_utc_s, PV_MAX_UTC_S);
    if (!isnan(p->t_origin_utc_s) &&
        !(p->t_origin_utc_s > 0.0 && p->t_origin_utc_s < PV_MAX_UTC_S))
      return fp_fail(err, FP_ERR_RANGE, "%s: t_origin_utc_s = %g not in (0, %g) nor NaN (a "
                     "plan)", src, p->t_origin_utc_s, PV_MAX_UTC_S);
    if (!within(p->exp_land_east_m, PV_MAX_ABS_M) || !within(p->exp_land_north_m, PV_MAX_ABS_M) ||
        !within(p->exp_land_time_s, PV_MAX_ABS_S) || !within(p->latest_land_time_s, PV_MAX_ABS_S))
      return fp_fail(err, FP_ERR_RANGE, "%s: expected landing (%g m, %g m, %g s) or latest "
                     "landing %g s not finite or out of range", src, p->exp_land_east_m,
                     p->exp_land_north_m, p->exp_land_time_s, p->latest_land_time_s);
  }
  fp_status_t rc = pv_validate_levels(p, src, err);
  if (rc != FP_OK)
    return rc;
  for (size_t k = 0; k < p->n_cross; k++) {
    const pv_crossing_t *x = &p->cross[k];
    if (!(x->t_in_s <= x->t_out_s && within(x->t_in_s, PV_MAX_ABS_S) &&
          within(x->t_out_s, PV_MAX_ABS_S) && within(x->east_m, PV_MAX_ABS_M) &&
          within(x->north_m, PV_MAX_ABS_M) && x->weight >= 0.0 && x->weight <= 1.0))
      return fp_fail(err, FP_ERR_RANGE, "%s: crossing %zu (%g s to %g s at %g, %g m, weight "
                     "%g) not finite, out of range or leaving before entering", src, k,
                     x->t_in_s, x->t_out_s, x->east_m, x->north_m, x->weight);
  }
  if (p->n_cross > 0 && !(within(p->crossing_h_agl_m, PV_MAX_H_M) &&
                          p->crossing_band_m > 0.0 && p->crossing_band_m <= PV_MAX_H_M))
    return fp_fail(err, FP_ERR_RANGE, "%s: crossings at %g m in a band of %g m", src,
                   p->crossing_h_agl_m, p->crossing_band_m);
  return pv_sample_size_validate(&p->sample_size, src, err);
}

const char *pv_distrust(const pv_pipeline_t *p, double now_utc_s, double max_age_s,
                        double max_skew_s)
{
  if (!p)
    return "no pipeline received for this body";
  if (p->status == PV_PIPE_FAILED)
    return "the predictor reports its last computation failed";
  if (p->status != PV_PIPE_OK || p->n == 0)
    return "the pipeline carries no data";
  if (isnan(p->t_origin_utc_s))
    return "the pipeline is a plan: no deployment time yet";
  if (!isfinite(p->t_origin_utc_s) || !isfinite(p->valid_from_utc_s))
    return "the pipeline's times are not finite";
  if (!(now_utc_s - p->valid_from_utc_s <= max_age_s))
    return "the pipeline is stale";
  if (!(p->valid_from_utc_s - now_utc_s <= max_skew_s))
    return "the pipeline's inputs are from the future";
  return NULL;
}

const char *pv_distrust_at(const pv_pipeline_t *p, double now_utc_s, double max_age_s,
                           double max_skew_s, double h)
{
  const char *why = pv_distrust(p, now_utc_s, max_age_s, max_skew_s);
  if (!why || pv_distrust(p, now_utc_s, HUGE_VAL, max_skew_s))
    return why; /* trusted, or distrusted for more than its age */
  pv_level_t l;
  if (pv_at_height(p, h, &l) == NULL && l.state == PV_LEVEL_PASSED)
    return NULL;
  return why;
}

static bool level_ok(const pv_level_t *l)
{
  return pv_level_validate(l, 0, "", NULL) == FP_OK;
}

const char *pv_definition_name(const pv_definition_t *def, char *buf, size_t n)
{
  if (!def || def->kind == PV_DEF_ENVELOPE)
    snprintf(buf, n, "envelope");
  else
    snprintf(buf, n, "containment p = %g (upper bound)", def->probability);
  return buf;
}

const char *pv_level_radius(const pv_level_t *l, const pv_definition_t *def, double *radius_m)
{
  if (l->state != PV_LEVEL_REACHED)
    return "the level is not reached: it has no radius";
  if (!def || def->kind == PV_DEF_ENVELOPE) {
    *radius_m = l->radius_m;
    return NULL;
  }
  if (def->kind != PV_DEF_CONTAINMENT || !(def->probability > 0.0 && def->probability < 1.0))
    return "the decision's pipeline definition is invalid";
  for (size_t c = 0; c < l->n_contain && c < PV_MAX_CONTAINMENT; c++) {
    const pv_containment_t *q = &l->contain[c];
    if (q->probability != def->probability)
      continue;
    if (q->hi_state != PV_BOUND_FORMED)
      return "the containment radius's upper bound at the decision's probability could not "
             "be formed (too few samples in the tail)";
    *radius_m = q->radius_hi_m;
    return NULL;
  }
  return "the pipeline carries no containment radius at the decision's probability";
}

/* Level l with its radius replaced by def's, into *out (l REACHED). */
static const char *with_radius(const pv_level_t *l, const pv_definition_t *def, pv_level_t *out)
{
  *out = *l;
  if (l->state != PV_LEVEL_REACHED)
    return NULL;
  return pv_level_radius(l, def, &out->radius_m);
}

/* Between levels a (below) and b (above) at height h, a < h < b. */
static void between(const pv_level_t *a, const pv_level_t *b, double h, pv_level_t *out)
{
  bool ra = a->state == PV_LEVEL_REACHED, rb = b->state == PV_LEVEL_REACHED;
  if (ra && rb) {
    double w = (h - a->h_agl_m) / (b->h_agl_m - a->h_agl_m);
    *out = *a;
    out->radius_m = a->radius_m + w * (b->radius_m - a->radius_m);
    out->east_m = a->east_m + w * (b->east_m - a->east_m);
    out->north_m = a->north_m + w * (b->north_m - a->north_m);
    out->safe_time_s = fmax(a->safe_time_s, b->safe_time_s); /* conservative */
    out->earliest_time_s = fmin(a->earliest_time_s, b->earliest_time_s);
  } else if (ra || rb) {
    *out = ra ? *a : *b;
  } else if (a->state == PV_LEVEL_PASSED || b->state == PV_LEVEL_PASSED) {
    *out = a->state == PV_LEVEL_PASSED ? *a : *b;
    if (a->state == PV_LEVEL_PASSED && b->state == PV_LEVEL_PASSED)
      out->passed_time_s = fmax(a->passed_time_s, b->passed_time_s);
  } else {
    *out = *a;
  }
  out->h_agl_m = h;
}

const char *pv_at_height(const pv_pipeline_t *p, double h, pv_level_t *out)
{
  return pv_at_height_by(p, h, NULL, out);
}

const char *pv_at_height_by(const pv_pipeline_t *p, double h, const pv_definition_t *def,
                            pv_level_t *out)
{
  const pv_level_t *L = p->level;
  size_t n = p->n;
  pv_level_t tmp;
  if (n == 0 || n > PV_MAX_LEVELS)
    return "the pipeline has no levels";
  if (!isfinite(h))
    return "the height is not finite";
  if (h <= L[0].h_agl_m) {
    if (!level_ok(&L[0]))
      return "the pipeline's lowest level is invalid";
    const char *why = with_radius(&L[0], def, &tmp);
    if (why)
      return why;
    *out = tmp;
    out->h_agl_m = h;
    return NULL;
  }
  if (h >= L[n - 1].h_agl_m) {
    if (!level_ok(&L[n - 1]))
      return "the pipeline's highest level is invalid";
    if (L[n - 1].state == PV_LEVEL_REACHED && h > L[n - 1].h_agl_m)
      return "the pipeline stops below this height";
    const char *why = with_radius(&L[n - 1], def, &tmp);
    if (why)
      return why;
    *out = tmp;
    out->h_agl_m = h;
    return NULL;
  }
  /* binary search: L[lo].h < h <= L[hi].h */
  size_t lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    size_t mid = lo + (hi - lo) / 2;
    if (L[mid].h_agl_m < h)
      lo = mid;
    else
      hi = mid;
  }
  const pv_level_t *a = &L[lo], *b = &L[hi];
  if (!(a->h_agl_m < h && h <= b->h_agl_m))
    return "the pipeline's levels are out of order";
  if (!level_ok(a) || !level_ok(b))
    return "a pipeline level at this height is invalid";
  /* both levels read take the definition's radius; between() then
   * interpolates it as it does the envelope */
  pv_level_t a2, b2;
  const char *why = with_radius(b, def, &b2);
  if (!why && h < b->h_agl_m)
    why = with_radius(a, def, &a2);
  if (why)
    return why;
  if (h == b->h_agl_m) {
    *out = b2;
    return NULL;
  }
  between(&a2, &b2, h, out);
  return NULL;
}
