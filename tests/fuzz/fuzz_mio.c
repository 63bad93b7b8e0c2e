/*
 * Fuzz target: the consumers' conversions (common/src/monitor_io.c):
 * mio_pipeline_from_msg (FlightPipeline -> pv_pipeline_t, with
 * pv_validate) and mio_heli_from_msg, and the look-up pv_at_height on what
 * they accept.
 *
 * Input: u8 status (mod 4: one beyond the enum), f64-ish times and frame,
 * u16 levels (mod 600: beyond the 512 bound, backed by our buffer), per
 * level u8 state (mod 4) and its figures on a 100 m grid with fuzzed
 * offsets, then u8 containment radii (mod 10: beyond the 8 bound) with
 * u8 bound states (mod 3) and figures, u16 crossings (mod 40) with their
 * figures, the sample size (u16 samples; u8 mode mod 3, stop mod 5, width
 * state mod 5: one beyond each enum; u16 batches mod 8, target, probability,
 * u8 has_time_budget bit 0, budget, u16 max_samples, reached width, str
 * worst body, its height), then (when accepted) a decision definition (u8
 * kind mod 3, probability) and heights to look up with it, and a helicopter
 * sample.
 *
 * Invariants: never a crash; on FP_OK the pipeline passes pv_validate again,
 * every REACHED level's figures are finite, heights strictly ascend, its
 * containment radii ascend in p within (0, 1) with 0 <= lo <= r <= hi <=
 * the envelope (+1 mm) where formed; its sample size's states agree (fixed
 * exactly with STOP_FIXED and WIDTH_NOT_JUDGED, its figures NaN; adaptive:
 * target in (0, 1], p in (0, 1), at least one batch, max_samples >= the
 * samples, a finite width where stated and NaN otherwise, STOP_TARGET_MET
 * exactly when a finite width is at most the target); a look-up that
 * answers, under any definition, gives a valid state whose figures are
 * finite where they apply; an accepted helicopter sample is finite and not
 * beyond the skew.
 */
#include "fuzz_num.h"

#include "fp/limits.h"
#include "fp/monitor_io.h"

#define MAX_LV 600
#define MAX_CX 40

static fp_FlightPipeline msg;
static fp_PipelineLevel lv[MAX_LV];
#define MAX_KQ (fp_MAX_CONTAINMENT + 2)
static fp_ContainmentRadius kq[MAX_LV][MAX_KQ];
static fp_Crossing cx[MAX_CX];
static pv_pipeline_t work;
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  fz_t f = { data, size };
  memset(&msg, 0, sizeof msg);
  fz_str(&f, msg.body, sizeof msg.body);
  msg.seq = fz_u32(&f);
  msg.status = (fp_PipelineStatus)(fz_u8(&f) % 4);
  msg.t_origin_utc_s = 1.8e9 + fz_num(&f, 1.0);
  msg.valid_from_utc_s = 1.8e9 + fz_num(&f, 1.0);
  msg.origin_latitude_deg = fz_num(&f, 0.01);
  msg.origin_longitude_deg = fz_num(&f, 0.01);
  msg.origin_altitude_m = fz_num(&f, 1.0);
  msg.expected_landing_time_s = fz_num(&f, 1.0);
  msg.expected_landing_east_m = fz_num(&f, 1.0);
  msg.expected_landing_north_m = fz_num(&f, 1.0);
  msg.latest_landing_time_s = fz_num(&f, 1.0);
  uint32_t n = fz_u16(&f) % MAX_LV;
  for (uint32_t k = 0; k < n; k++) {
    fp_PipelineLevel *l = &lv[k];
    memset(l, 0, sizeof *l);
    l->state = (fp_LevelState)(fz_u8(&f) % 4);
    l->h_agl_m = 100.0 * k + (fz_u8(&f) < 16 ? fz_num(&f, 1.0) : 0.0);
    l->radius_m = fz_num(&f, 1.0);
    l->safe_time_s = fz_num(&f, 0.1);
    l->earliest_time_s = l->safe_time_s - fz_num(&f, 0.1);
    l->east_m = fz_num(&f, 1.0);
    l->north_m = fz_num(&f, 1.0);
    l->passed_time_s = fz_num(&f, 0.1);
    uint32_t nq = fz_u8(&f) % MAX_KQ;
    for (uint32_t c = 0; c < nq; c++) {
      fp_ContainmentRadius *q = &kq[k][c];
      q->probability = fz_num(&f, 1e-4);
      q->radius_m = fz_num(&f, 1.0);
      q->lo_state = (fp_BoundState)(fz_u8(&f) % 3);
      q->radius_lo_m = fz_num(&f, 1.0);
      q->hi_state = (fp_BoundState)(fz_u8(&f) % 3);
      q->radius_hi_m = fz_num(&f, 1.0);
      q->effective_samples = fz_u16(&f);
    }
    l->containment._buffer = kq[k];
    l->containment._length = l->containment._maximum = nq;
  }
  msg.levels._buffer = lv;
  msg.levels._length = msg.levels._maximum = n;
  uint32_t nc = fz_u8(&f) % MAX_CX;
  for (uint32_t k = 0; k < nc; k++) {
    double t = fz_num(&f, 0.1);
    cx[k] = (fp_Crossing){ t, t + fz_num(&f, 0.01), fz_num(&f, 1.0), fz_num(&f, 1.0),
                           fz_num(&f, 1e-4) };
  }
  msg.crossings._buffer = cx;
  msg.crossings._length = msg.crossings._maximum = nc;
  msg.crossing_h_agl_m = fz_num(&f, 1.0);
  msg.crossing_band_m = fz_num(&f, 1.0);
  msg.samples = fz_u16(&f);
  fp_SampleSize *z = &msg.sample_size;
  z->mode = (fp_SampleSizeMode)(fz_u8(&f) % 3);
  z->stop = (fp_SampleStop)(fz_u8(&f) % 5);
  z->reached_state = (fp_WidthState)(fz_u8(&f) % 5);
  z->batches = fz_u16(&f) % 8;
  z->target_rel_ci = fz_num(&f, 1e-3);
  z->target_probability = fz_num(&f, 1e-4);
  z->has_time_budget = fz_u8(&f) & 1;
  z->time_budget_s = fz_num(&f, 0.1);
  z->max_samples = fz_u16(&f);
  z->reached_rel_ci = fz_num(&f, 1e-3);
  fz_str(&f, z->worst_body, sizeof z->worst_body);
  z->worst_h_agl_m = fz_num(&f, 1.0);

  fp_error_t err;
  fp_status_t rc = mio_pipeline_from_msg(&msg, &work, &err);
  if (fz_verbose())
    fprintf(stderr, "FlightPipeline: %s%s%s (sample size mode %d stop %d width %d)\n",
            fp_strerror(rc), rc ? ": " : "", rc ? err.msg : "", (int)work.sample_size.mode,
            (int)work.sample_size.stop, (int)work.sample_size.reached_state);
  if (rc != FP_OK) {
    FZ_CHECK(err.code == rc && err.msg[0] != '\0');
  } else {
    FZ_CHECK(pv_validate(&work, "again", &err) == FP_OK);
    FZ_CHECK(work.n == n && work.n_cross == nc);
    const pv_sample_size_t *g = &work.sample_size;
    bool fixed = g->mode == PV_SAMPLES_FIXED;
    FZ_CHECK(fixed || g->mode == PV_SAMPLES_ADAPTIVE);
    FZ_CHECK(fixed == (g->stop == PV_STOP_FIXED) &&
             fixed == (g->reached_state == PV_WIDTH_NOT_JUDGED));
    FZ_CHECK(g->samples == msg.samples);
    if (fixed) {
      FZ_CHECK(isnan(g->target_rel_ci) && isnan(g->reached_rel_ci) && isnan(g->worst_h_agl_m) &&
               g->worst_body[0] == '\0');
    } else {
      FZ_CHECK(g->target_rel_ci > 0.0 && g->target_rel_ci <= 1.0);
      FZ_CHECK(g->target_probability > 0.0 && g->target_probability < 1.0);
      FZ_CHECK(g->batches >= 1 && g->max_samples >= g->samples);
      FZ_CHECK(g->has_time_budget ? g->time_budget_s > 0.0 && g->time_budget_s <= 86400.0
                                  : isnan(g->time_budget_s));
      bool finite = g->reached_state == PV_WIDTH_FINITE;
      FZ_CHECK(finite ? isfinite(g->reached_rel_ci) && g->reached_rel_ci >= 0.0
                      : isnan(g->reached_rel_ci));
      if (finite || g->reached_state == PV_WIDTH_INFINITE)
        FZ_CHECK(g->worst_body[0] != '\0' && g->worst_h_agl_m >= 0.0 &&
                 g->worst_h_agl_m <= PV_MAX_H_M);
      else
        FZ_CHECK(g->worst_body[0] == '\0' && isnan(g->worst_h_agl_m));
      FZ_CHECK((g->stop == PV_STOP_TARGET_MET) ==
               (finite && g->reached_rel_ci <= g->target_rel_ci));
      FZ_CHECK(g->stop != PV_STOP_TIME_BUDGET || g->has_time_budget);
    }
    for (size_t k = 0; k < work.n; k++) {
      const pv_level_t *l = &work.level[k];
      FZ_CHECK(isfinite(l->h_agl_m));
      FZ_CHECK(k == 0 || l->h_agl_m > work.level[k - 1].h_agl_m);
      if (l->state == PV_LEVEL_REACHED)
        FZ_CHECK(isfinite(l->radius_m) && l->radius_m >= 0.0 && isfinite(l->safe_time_s) &&
                 isfinite(l->earliest_time_s) && isfinite(l->east_m) &&
                 isfinite(l->north_m) && l->earliest_time_s <= l->safe_time_s);
      if (l->state == PV_LEVEL_PASSED)
        FZ_CHECK(isfinite(l->passed_time_s));
      FZ_CHECK(l->n_contain <= PV_MAX_CONTAINMENT);
      FZ_CHECK(l->state == PV_LEVEL_REACHED || l->n_contain == 0);
      for (size_t c = 0; c < l->n_contain; c++) {
        const pv_containment_t *q = &l->contain[c];
        FZ_CHECK(q->probability > 0.0 && q->probability < 1.0);
        FZ_CHECK(c == 0 || q->probability > l->contain[c - 1].probability);
        FZ_CHECK(q->radius_m >= 0.0 && q->radius_m <= l->radius_m + 1e-3);
        FZ_CHECK(q->lo_state == PV_BOUND_FORMED ? q->radius_lo_m >= 0.0 && q->radius_lo_m <= q->radius_m
                                                : isnan(q->radius_lo_m));
        FZ_CHECK(q->hi_state == PV_BOUND_FORMED
                     ? q->radius_hi_m >= q->radius_m && q->radius_hi_m <= l->radius_m + 1e-3
                     : isnan(q->radius_hi_m));
      }
    }
    pv_definition_t def = { (pv_def_kind_t)(fz_u8(&f) % 3), fz_num(&f, 1e-4) };
    for (int q = 0; q < 4; q++) {
      double h = fz_num(&f, 1.0);
      pv_level_t out;
      if (work.n > 0 && pv_at_height_by(&work, h, &def, &out) == NULL) {
        if (out.state == PV_LEVEL_REACHED)
          FZ_CHECK(out.radius_m >= 0.0 && out.radius_m <= PV_MAX_ABS_M + 1e-3);
        FZ_CHECK(out.state == PV_LEVEL_REACHED || out.state == PV_LEVEL_PASSED ||
                 out.state == PV_LEVEL_NOT_REACHED);
        if (out.state == PV_LEVEL_REACHED)
          FZ_CHECK(isfinite(out.radius_m) && isfinite(out.east_m) && isfinite(out.north_m) &&
                   isfinite(out.safe_time_s));
        if (out.state == PV_LEVEL_PASSED)
          FZ_CHECK(isfinite(out.passed_time_s));
      }
    }
  }

  fp_HelicopterState h;
  memset(&h, 0, sizeof h);
  fz_str(&f, h.helicopter_id, sizeof h.helicopter_id);
  h.t_utc_s = 1.8e9 + fz_num(&f, 1.0);
  h.latitude_deg = fz_num(&f, 0.01);
  h.longitude_deg = fz_num(&f, 0.01);
  h.altitude_m = fz_num(&f, 1.0);
  pv_heli_t s, keep;
  memset(&s, 0x5a, sizeof s);
  keep = s;
  const char *reason = NULL;
  rc = mio_heli_from_msg(&h, 1.8e9, 5.0, &s, &reason, &err);
  if (rc == FP_OK) {
    FZ_CHECK(isfinite(s.t_utc_s) && s.t_utc_s <= 1.8e9 + 5.0 && isfinite(s.lat_deg) &&
             isfinite(s.lon_deg) && isfinite(s.alt_m) && h.helicopter_id[0] != '\0');
    /* within the one rule the safety decision applies too (fp/limits.h) */
    FZ_CHECK(fabs(s.lat_deg) <= FP_LAT_MAX_DEG && fabs(s.lon_deg) <= FP_LON_MAX_DEG &&
             s.alt_m >= FP_HELI_ALT_MIN_M && s.alt_m <= FP_HELI_ALT_MAX_M);
  } else {
    FZ_CHECK(reason && (strcmp(reason, "helicopter_invalid") == 0 ||
                        strcmp(reason, "helicopter_future") == 0));
    FZ_CHECK(memcmp(&s, &keep, sizeof s) == 0);
  }
  return 0;
}
