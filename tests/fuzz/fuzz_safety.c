/*
 * Fuzz target: the safety decision (safety_monitor/lib/src/safety.c,
 * safety_check) on arbitrary pipelines, helicopter samples and clocks, built
 * straight into the library structs (no validation in front of it: the
 * decision must not trust what it is given).
 *
 * Input: u8 bodies (1..3), per body u8 present and the pipeline (status,
 * times, frame, u16 levels mod 80 with state and figures on a 100 m grid,
 * each with u8 containment radii mod 10 and their bound states and
 * figures), then the helicopter (ENU offsets from the first body's frame
 * origin, or raw latitude/longitude), the clock and the decision's
 * definition (u8 kind mod 3, probability).
 *
 * Invariants (docs/topics.md, "The decision"):
 *   - a body is safe only if its pipeline is trusted (pv_distrust NULL at
 *     the clock; or stale and nothing else, the body having passed the
 *     helicopter's height before the sample: then safe by time, passed),
 *     its levels valid (pv_validate_levels), the helicopter
 *     sample finite and not from the future, and the pipeline answers at
 *     its height under the definition (pv_at_height_by NULL);
 *   - AT RISK comes with a finite escape heading in [0, 360), per body and
 *     overall;
 *   - a helicopter farther from the frame origin than every REACHED level's
 *     |centre| + radius (the envelope, +1 mm under a containment definition)
 *     is never at risk;
 *   - the advisory states the definition it was given;
 *   - the overall verdict is at risk iff some body is; else no data iff
 *     some body is; never safe with no bodies;
 *   - with a previous pipeline per body (safety_check_hist) a body differs
 *     only where the sample predates its passage and that pipeline was
 *     current at the sample's time, and then it is that pipeline's verdict;
 *   - the calm rule (safety_calm, from a held state and release margin,
 *     the release on the current and the previous pipelines
 *     read after the rest) keeps every AT RISK, makes nothing safe, and
 *     holds only a body safe by distance within the margin, with a finite
 *     heading.
 */
#include "fuzz_num.h"

#include "fp/geodesy.h"
#include "safety/safety.h"

#define NB 3
#define MAX_LV 80

static pv_pipeline_t pipes[NB];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  return 0;
}

static void build(fz_t *f, pv_pipeline_t *p)
{
  p->status = (pv_status_t)(fz_u8(f) % 4);
  p->t_origin_utc_s = fz_u8(f) < 8 ? (double)NAN : 1.8e9 + fz_num(f, 1.0);
  p->valid_from_utc_s = 1.8e9 + fz_num(f, 1.0);
  p->origin_lat_deg = 42.0 + (fz_u8(f) < 16 ? fz_num(f, 0.01) : 0.0);
  p->origin_lon_deg = 111.0;
  p->origin_alt_m = 1000.0 + (fz_u8(f) < 16 ? fz_num(f, 1.0) : 0.0);
  p->n = fz_u8(f) % MAX_LV;
  for (size_t k = 0; k < p->n; k++) {
    pv_level_t *l = &p->level[k];
    l->state = (pv_level_state_t)(fz_u8(f) % 4);
    l->h_agl_m = 100.0 * (double)k + (fz_u8(f) < 8 ? fz_num(f, 1.0) : 0.0);
    l->radius_m = fz_num(f, 10.0);
    l->safe_time_s = fz_num(f, 0.1);
    l->earliest_time_s = l->safe_time_s - fz_num(f, 0.1);
    l->east_m = fz_num(f, 10.0);
    l->north_m = fz_num(f, 10.0);
    l->passed_time_s = fz_num(f, 0.1);
    l->n_contain = fz_u8(f) % (PV_MAX_CONTAINMENT + 2);
    for (size_t c = 0; c < l->n_contain && c < PV_MAX_CONTAINMENT; c++) {
      pv_containment_t *q = &l->contain[c];
      q->probability = fz_num(f, 1e-4);
      q->radius_m = fz_num(f, 10.0);
      q->lo_state = (pv_bound_t)(fz_u8(f) % 3);
      q->radius_lo_m = fz_num(f, 10.0);
      q->hi_state = (pv_bound_t)(fz_u8(f) % 3);
      q->radius_hi_m = fz_num(f, 10.0);
    }
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  fz_t f = { data, size };
  size_t nb = fz_u8(&f) % (NB + 1); /* 0 too: nothing checked is nothing known */
  const pv_pipeline_t *ps[NB] = { NULL };
  const char *names[NB] = { "capsule", "cover", "drogue" };
  for (size_t k = 0; k < nb; k++) {
    memset(&pipes[k], 0, offsetof(pv_pipeline_t, level));
    if (fz_u8(&f) % 4 == 0)
      continue; /* never received */
    build(&f, &pipes[k]);
    ps[k] = &pipes[k];
  }
  safety_heli_t h;
  double e = fz_num(&f, 10.0), n = fz_num(&f, 10.0), up = fz_num(&f, 1.0);
  if (fz_u8(&f) < 32) {
    h.lat_deg = fz_num(&f, 0.01);
    h.lon_deg = fz_num(&f, 0.01);
    h.alt_m = fz_num(&f, 1.0);
  } else {
    /* ENU of the standard frame (42 N, 111 E, 1000 m) */
    geo_frame_t fr;
    geo_frame_init(&fr, 42.0 * GEO_DEG, 111.0 * GEO_DEG, 1000.0);
    double enu[3] = { isfinite(e) ? fmod(e, 1e6) : e, isfinite(n) ? fmod(n, 1e6) : n,
                      isfinite(up) ? fmod(up, 2e4) : up };
    geo_enu_to_lla_deg(&fr, enu, &h.lat_deg, &h.lon_deg, &h.alt_m);
  }
  h.t_utc_s = 1.8e9 + fz_num(&f, 0.1);
  safety_clock_t clk = { 1.8e9 + fz_num(&f, 0.1), fabs(fz_num(&f, 1.0)), fabs(fz_num(&f, 0.01)) };
  pv_definition_t def = { (pv_def_kind_t)(fz_u8(&f) % 3), fz_num(&f, 1e-4) };
  safety_advisory_t a;
  safety_check(&h, names, nb, ps, &clk, &def, &a);
  FZ_CHECK(a.def.kind == def.kind && (a.def.probability == def.probability ||
                                      (isnan(a.def.probability) && isnan(def.probability))));

  bool any_risk = false, any_unknown = nb == 0;
  for (size_t k = 0; k < a.n; k++) {
    const safety_body_result_t *r = &a.body[k];
    FZ_CHECK(r->verdict >= SAFETY_SAFE_BY_TIME && r->verdict <= SAFETY_NO_DATA);
    FZ_CHECK(memchr(r->reason, '\0', sizeof r->reason) && r->reason[0] != '\0');
    any_risk = any_risk || r->verdict == SAFETY_AT_RISK;
    any_unknown = any_unknown || r->verdict == SAFETY_NO_DATA;
    if (r->verdict == SAFETY_AT_RISK)
      FZ_CHECK(isfinite(r->escape_heading_deg) && r->escape_heading_deg >= 0.0 &&
               r->escape_heading_deg < 360.0 && isfinite(r->distance_m) &&
               isfinite(r->radius_m) && r->distance_m <= r->radius_m);
    if (r->verdict == SAFETY_SAFE_BY_DISTANCE)
      FZ_CHECK(isfinite(r->distance_m) && isfinite(r->radius_m) && r->distance_m > r->radius_m);
    if (r->verdict == SAFETY_SAFE_BY_TIME || r->verdict == SAFETY_SAFE_BY_DISTANCE) {
      /* never safe on a bad input it depends on */
      const pv_pipeline_t *p = ps[k];
      FZ_CHECK(p != NULL);
      FZ_CHECK(pv_validate_levels(p, "", NULL) == FP_OK);
      FZ_CHECK(isfinite(h.t_utc_s) && isfinite(h.lat_deg) && isfinite(h.lon_deg) &&
               isfinite(h.alt_m) && h.t_utc_s - clk.now_utc_s <= clk.max_skew_s);
      pv_level_t lv;
      FZ_CHECK(isfinite(r->h_agl_m) && pv_at_height_by(p, r->h_agl_m, &def, &lv) == NULL);
      /* trusted, or stale (and nothing else) where the body has passed the
       * height, at or after the passage: docs/topics.md, "A stale
       * pipeline's passage" */
      FZ_CHECK(pv_distrust(p, clk.now_utc_s, HUGE_VAL, clk.max_skew_s) == NULL);
      if (pv_distrust(p, clk.now_utc_s, clk.max_age_s, clk.max_skew_s) != NULL)
        FZ_CHECK(r->verdict == SAFETY_SAFE_BY_TIME && lv.state == PV_LEVEL_PASSED &&
                 fmin(h.t_utc_s, clk.now_utc_s) - p->t_origin_utc_s >= lv.passed_time_s);
      /* and, independently of the validators, what it rests on is finite */
      if (lv.state == PV_LEVEL_REACHED)
        FZ_CHECK(isfinite(lv.safe_time_s) && isfinite(lv.radius_m) && isfinite(lv.east_m) &&
                 isfinite(lv.north_m) && isfinite(p->t_origin_utc_s));
      else
        FZ_CHECK(lv.state == PV_LEVEL_NOT_REACHED ||
                 (lv.state == PV_LEVEL_PASSED && isfinite(lv.passed_time_s)));
    }
    if (r->verdict == SAFETY_AT_RISK && ps[k]) {
      /* a helicopter outside every reached level's reach is never at risk */
      const pv_pipeline_t *p = ps[k];
      geo_frame_t fr;
      geo_frame_init(&fr, p->origin_lat_deg * GEO_DEG, p->origin_lon_deg * GEO_DEG,
                     p->origin_alt_m);
      double enu[3];
      geo_lla_deg_to_enu(&fr, h.lat_deg, h.lon_deg, h.alt_m, enu);
      double reach = 0.0;
      for (size_t j = 0; j < p->n; j++)
        if (p->level[j].state == PV_LEVEL_REACHED)
          reach = fmax(reach, hypot(p->level[j].east_m, p->level[j].north_m) +
                                  p->level[j].radius_m);
      FZ_CHECK(hypot(enu[0], enu[1]) <= reach * (1.0 + 1e-9) + 1e-6 +
                                            (def.kind == PV_DEF_ENVELOPE ? 0.0 : 1e-3));
    }
  }
  FZ_CHECK((a.overall == SAFETY_AT_RISK) == any_risk);
  if (!any_risk)
    FZ_CHECK((a.overall == SAFETY_NO_DATA) == any_unknown);
  if (a.overall == SAFETY_AT_RISK) {
    bool finite = false;
    for (size_t k = 0; k < a.n; k++)
      finite = finite || (a.body[k].verdict == SAFETY_AT_RISK &&
                          isfinite(a.body[k].escape_heading_deg));
    FZ_CHECK(finite);
  }
  /* The sample judged with a previous pipeline per body (another body's,
   * as arbitrary as any): a body differs from safety_check only where that
   * said the sample predates the passage and the previous one was current
   * at the sample's time, and then it is that pipeline's decision at the
   * sample's time. */
  static pv_pipeline_t prevbuf[NB];
  const pv_pipeline_t *prev[NB] = { NULL };
  uint8_t pbits = fz_u8(&f);
  for (size_t k = 0; k < nb; k++) {
    const pv_pipeline_t *o = ps[(k + 1) % nb];
    if (!o || !ps[k])
      continue;
    /* another body's levels, as of this body's deployment when the input
     * says so (else the times as they are) */
    memcpy(&prevbuf[k], o, offsetof(pv_pipeline_t, level));
    memcpy(prevbuf[k].level, o->level, o->n * sizeof o->level[0]);
    if (((unsigned)pbits >> k) & 1u) {
      prevbuf[k].t_origin_utc_s = ps[k]->t_origin_utc_s;
      prevbuf[k].valid_from_utc_s = fmin(o->valid_from_utc_s, ps[k]->valid_from_utc_s);
    }
    prev[k] = &prevbuf[k];
  }
  safety_advisory_t hh;
  safety_check_hist(&h, names, nb, ps, prev, &clk, &def, &hh);
  for (size_t k = 0; k < hh.n; k++) {
    const pv_pipeline_t *p = ps[k], *q = prev[k];
    bool predates = a.body[k].verdict == SAFETY_NO_DATA &&
                    strstr(a.body[k].reason, "predates the body's passage") != NULL;
    bool then = predates && q && p && q->t_origin_utc_s == p->t_origin_utc_s &&
                !(q->valid_from_utc_s > p->valid_from_utc_s) &&
                q->valid_from_utc_s - h.t_utc_s <= clk.max_skew_s;
    safety_advisory_t one;
    safety_clock_t at = { fmin(h.t_utc_s, clk.now_utc_s), clk.max_age_s, clk.max_skew_s };
    if (then)
      safety_check(&h, &names[k], 1, &prev[k], &at, &def, &one);
    if (then && !(one.body[0].verdict == SAFETY_NO_DATA &&
                  strstr(one.body[0].reason, "predates the body's passage")))
      FZ_CHECK(hh.body[k].verdict == one.body[0].verdict &&
               strstr(hh.body[k].reason, "current at the sample's time") != NULL);
    else
      FZ_CHECK(hh.body[k].verdict == a.body[k].verdict);
  }
  /* The calm rule (safety_calm) from an arbitrary held state and margin:
   * it only keeps an AT RISK, never makes anything safe, holds only a body
   * safe by distance within the margin, with a finite heading. */
  safety_hold_t hold;
  calm_hold_reset(&hold);
  uint8_t bits = fz_u8(&f);
  for (size_t k = 0; k < nb; k++) {
    hold.held[k] = ((unsigned)bits >> k) & 1u;
    hold.t_origin_utc_s[k] = ps[k] && (((unsigned)bits >> (k + 4)) & 1u) ? ps[k]->t_origin_utc_s
                                                               : 1.8e9 + fz_num(&f, 1.0);
  }
  safety_release_t rel = { fabs(fz_num(&f, 0.01)), fabs(fz_num(&f, 1.0)) };
  /* the same sample on the previous pipelines (the second of the two in a
   * row the release needs) */
  safety_advisory_t before;
  safety_check(&h, names, nb, prev, &clk, &def, &before);
  safety_advisory_t c = a;
  safety_calm(&hold, &rel, ps, &before, &c);
  bool c_risk = false;
  for (size_t k = 0; k < c.n; k++) {
    const safety_body_result_t *r0 = &a.body[k], *r = &c.body[k];
    c_risk = c_risk || r->verdict == SAFETY_AT_RISK;
    if (r0->verdict == SAFETY_AT_RISK)
      FZ_CHECK(r->verdict == SAFETY_AT_RISK && !r->held);
    if (r->verdict != SAFETY_AT_RISK)
      FZ_CHECK(r->verdict == r0->verdict);
    if (r->held)
      FZ_CHECK(r0->verdict == SAFETY_SAFE_BY_DISTANCE && r->verdict == SAFETY_AT_RISK &&
               (!(r0->margin_m > calm_release_margin(&rel, r0->radius_m)) ||
                safety_within_release(&rel, &before.body[k])) &&
               isfinite(r->escape_heading_deg) && r->escape_heading_deg >= 0.0 &&
               r->escape_heading_deg < 360.0);
  }
  FZ_CHECK((c.overall == SAFETY_AT_RISK) == c_risk);
  return 0;
}
