/* IDL <-> library conversions of the predictor node (see node_io.h). */
#include "node_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/geodesy.h"
#include "fp/limits.h"
#include "fp/text.h"
#include "traj/sampler.h"


/* The computation's sample-size outcome (fp::SampleSize): fixed, or what
 * the adaptive sampling reached; every state its own enum value, the
 * fields a state does not use NaN, false, 0 or empty. */
static void sample_size_to_msg(const pipe_result_t *r, fp_SampleSize *z)
{
  const pipe_adaptive_t *ad = &r->adaptive;
  *z = (fp_SampleSize){ .mode = fp_SAMPLES_FIXED, .stop = fp_STOP_FIXED,
                        .reached_state = fp_WIDTH_NOT_JUDGED, .batches = 1,
                        .target_rel_ci = NAN, .target_probability = NAN,
                        .time_budget_s = NAN, .reached_rel_ci = NAN, .worst_h_agl_m = NAN };
  if (!ad->on)
    return;
  z->mode = fp_SAMPLES_ADAPTIVE;
  z->stop = ad->stop == PIPE_STOP_TARGET_MET    ? fp_STOP_TARGET_MET
            : ad->stop == PIPE_STOP_TIME_BUDGET ? fp_STOP_TIME_BUDGET
                                                : fp_STOP_MAX_SAMPLES;
  z->batches = ad->rounds < 1 ? 1u : (uint32_t)ad->rounds;
  z->target_rel_ci = ad->target_rel_ci;
  z->target_probability = ad->probability;
  z->has_time_budget = ad->time_budget_s > 0.0; /* the library's NaN: none */
  z->time_budget_s = z->has_time_budget ? ad->time_budget_s : (double)NAN;
  z->max_samples = ad->max_samples < 0 ? 0u : (uint32_t)ad->max_samples;
  /* the library's half-width: NaN when no level is judged, infinite when a
   * bound is missing */
  if (isnan(ad->rel_half_width) || ad->body < 0 || ad->body >= r->n_bodies) {
    z->reached_state = fp_WIDTH_NO_LEVEL;
    return;
  }
  z->reached_state = isfinite(ad->rel_half_width) ? fp_WIDTH_FINITE : fp_WIDTH_INFINITE;
  if (z->reached_state == fp_WIDTH_FINITE)
    z->reached_rel_ci = ad->rel_half_width;
  fp_strcpy(z->worst_body, sizeof z->worst_body, r->body[ad->body].name);
  z->worst_h_agl_m = ad->h_agl_m;
}

void pio_pipeline_to_msg(const pipe_t *p, const pipe_result_t *r, int b, const mission_t *m, const pio_meta_t *meta, uint64_t seq,
                         fp_PipelineStatus status, const char *status_text,
                         fp_FlightPipeline *msg, fp_PipelineLevel *buf,
                         fp_ContainmentRadius *kbuf, fp_Crossing *cbuf)
{
  const pipe_body_t *pb = &r->body[b];
  memset(msg, 0, sizeof *msg);
  fp_strcpy(msg->body, sizeof msg->body, pb->name);
  msg->seq = seq;
  msg->status = status;
  fp_strcpy(msg->status_text, sizeof msg->status_text, status_text);
  msg->t_origin_utc_s = meta->t_origin_utc_s;
  msg->origin_latitude_deg = m->deployment.latitude_deg;
  msg->origin_longitude_deg = m->deployment.longitude_deg;
  msg->origin_altitude_m = m->site.altitude_m;
  msg->computed_utc_s = meta->computed_utc_s;
  msg->valid_from_utc_s = meta->valid_from_utc_s;
  msg->compute_ms = r->compute_ms;
  msg->samples = (uint32_t)r->samples;
  msg->effective_samples = pb->effective_samples;
  fp_strcpy(msg->sampler, sizeof msg->sampler, samp_name(r->sampler));
  sample_size_to_msg(r, &msg->sample_size);
  pio_learned_to_msg(NULL, &msg->learned);
  msg->coverage_probability = m->pipeline.coverage_probability;
  msg->containment_confidence = PIPE_CONTAINMENT_CONFIDENCE;
  msg->deployment_seq = meta->deployment_seq;
  msg->track_seq = meta->track_seq;
  msg->track_t_utc_s = meta->track_t_utc_s;
  fp_strcpy(msg->wind_station, sizeof msg->wind_station, meta->wind_station);
  msg->wind_seq = meta->wind_seq;
  msg->expected_landing_time_s = pb->exp_land_time_s;
  msg->expected_landing_east_m = pb->exp_land_east_m;
  msg->expected_landing_north_m = pb->exp_land_north_m;
  msg->latest_landing_time_s = pb->latest_landing_time_s;
  size_t n = pb->n_levels < fp_MAX_PIPELINE_LEVELS ? pb->n_levels : fp_MAX_PIPELINE_LEVELS;
  for (size_t j = 0; j < n; j++) {
    const pipe_level_t *l = &pb->level[j];
    fp_PipelineLevel *o = &buf[j];
    o->h_agl_m = l->h_agl_m;
    o->state = l->state == PIPE_LEVEL_REACHED  ? fp_LEVEL_REACHED
               : l->state == PIPE_LEVEL_PASSED ? fp_LEVEL_PASSED
                                               : fp_LEVEL_NOT_REACHED;
    o->passed_time_s = l->passed_time_s;
    o->radius_m = l->radius_m;
    o->safe_time_s = l->safe_time_s;
    o->earliest_time_s = l->earliest_time_s;
    o->expected_time_s = l->expected_time_s;
    o->east_m = l->east_m;
    o->north_m = l->north_m;
    o->mec_radius_m = l->mec_radius_m;
    o->mec_east_m = l->mec_east_m;
    o->mec_north_m = l->mec_north_m;
    o->coverage_radius_m = l->coverage_radius_m;
    o->reach_probability = l->fraction;
    /* a bound that cannot be formed is its state; its figure NaN, not read */
    fp_ContainmentRadius *k = &kbuf[j * fp_MAX_CONTAINMENT];
    uint32_t nc = l->state != PIPE_LEVEL_REACHED || l->n_containment < 0 ? 0
                  : l->n_containment > fp_MAX_CONTAINMENT ? fp_MAX_CONTAINMENT
                                                          : (uint32_t)l->n_containment;
    for (uint32_t c = 0; c < nc; c++) {
      const pipe_containment_t *q = &l->containment[c];
      k[c] = (fp_ContainmentRadius){
        .probability = q->probability,
        .radius_m = q->radius_m,
        .lo_state = q->no_lower ? fp_BOUND_TOO_FEW_SAMPLES : fp_BOUND_FORMED,
        .radius_lo_m = q->no_lower ? (double)NAN : q->radius_lo_m,
        .hi_state = q->no_upper ? fp_BOUND_TOO_FEW_SAMPLES : fp_BOUND_FORMED,
        .radius_hi_m = q->no_upper ? (double)NAN : q->radius_hi_m,
        .effective_samples = q->n_eff < 0 ? 0u : (uint32_t)q->n_eff,
      };
    }
    o->containment._buffer = k;
    o->containment._length = o->containment._maximum = nc;
    o->containment._release = false;
  }
  msg->levels._buffer = buf;
  msg->levels._length = msg->levels._maximum = (uint32_t)n;
  msg->levels._release = false;
  msg->crossing_h_agl_m = m->route.working_h_agl_m;
  msg->crossing_band_m = m->pipeline.level_step_m;
  /* fp_Crossing and pipe_crossing_t are the same five doubles */
  _Static_assert(sizeof(fp_Crossing) == sizeof(pipe_crossing_t), "crossing layout");
  msg->crossings._buffer = cbuf;
  msg->crossings._length = msg->crossings._maximum = (uint32_t)pipe_crossings(
      p, b, m->route.working_h_agl_m, (pipe_crossing_t *)(void *)cbuf, fp_MAX_CROSSINGS);
  msg->crossings._release = false;
}

fp_status_t pio_wind_from_msg(const fp_WindSounding *msg, wind_profile_t *w, fp_error_t *err)
{
  char source[96];
  snprintf(source, sizeof source, "WindSounding station %.32s", msg->station);
  if (msg->levels._length == 0)
    return fp_fail(err, FP_ERR_MISSING, "%s: no levels", source);
  if (msg->levels._length > WIND_MAX_LEVELS)
    return fp_fail(err, FP_ERR_RANGE, "%s: %u levels, at most %d", source,
                   msg->levels._length, WIND_MAX_LEVELS);
  if (!isfinite(msg->t_utc_s))
    return fp_fail(err, FP_ERR_NONFINITE, "%s: t_utc_s = %g is not finite", source,
                   msg->t_utc_s);
  wind_profile_t tmp;
  memset(&tmp, 0, sizeof tmp);
  tmp.t_utc_s = msg->sounding_t_utc_s;
  tmp.lat_deg = msg->latitude_deg;
  tmp.lon_deg = msg->longitude_deg;
  tmp.n = msg->levels._length;
  tmp.has_thermo = msg->has_thermo;
  for (uint32_t k = 0; k < msg->levels._length; k++) {
    const fp_WindLevel *l = &msg->levels._buffer[k];
    tmp.level[k] = (wind_level_t){ l->alt_msl_m, l->speed_mps, l->dir_from_deg,
                                   msg->has_thermo ? l->temp_k : (double)NAN,
                                   msg->has_thermo ? l->pressure_pa : (double)NAN };
  }
  fp_status_t rc = wind_validate(&tmp, source, err);
  if (rc == FP_OK)
    *w = tmp;
  return rc;
}

static fp_status_t check(double v, double lo, double hi, const char *what, const char *unit,
                         const char *src, fp_error_t *err)
{
  if (!isfinite(v))
    return fp_fail(err, FP_ERR_NONFINITE, "%s: %s = %g is not finite", src, what, v);
  if (v < lo || v > hi)
    return fp_fail(err, FP_ERR_RANGE, "%s: %s = %g %s is out of range [%g, %g]", src, what, v,
                   unit, lo, hi);
  return FP_OK;
}

fp_status_t pio_deployment_mission(const fp_DeploymentEvent *msg, const mission_t *m,
                                   fp_error_t *err)
{
  if (strncmp(msg->mission, m->key, sizeof msg->mission) == 0 &&
      strlen(m->key) < sizeof msg->mission)
    return FP_OK;
  return fp_fail(err, FP_ERR_ARG, "DeploymentEvent mission %.32s seq %u: not this mission's "
                 "key \"%s\" (%s)", msg->mission, msg->seq, m->key, m->source);
}

fp_status_t pio_deployment_from_msg(const fp_DeploymentEvent *msg, mission_t *m,
                                    fp_error_t *err)
{
  char src[96];
  snprintf(src, sizeof src, "DeploymentEvent mission %.32s", msg->mission);
  fp_status_t rc;
  if ((rc = pio_deployment_mission(msg, m, err)) != FP_OK)
    return rc;
  if ((rc = check(msg->t_utc_s, 0.0, 1e10, "t_utc_s", "s", src, err)) ||
      (rc = check(msg->latitude_deg, -FP_LAT_MAX_DEG, FP_LAT_MAX_DEG, "latitude_deg", "deg", src, err)) ||
      (rc = check(msg->longitude_deg, -FP_LON_MAX_DEG, FP_LON_MAX_DEG, "longitude_deg", "deg", src, err)) ||
      (rc = check(msg->altitude_m, m->site.altitude_m + 200.0, FP_DEPLOY_ALT_MAX_M, "altitude_m",
                  "m", src, err)) ||
      (rc = check(msg->speed_mps, 1.0, FP_SPEED_MAX_MPS, "speed_mps", "m/s", src, err)) ||
      (rc = check(msg->flight_path_deg, -90.0, 30.0, "flight_path_deg", "deg", src, err)) ||
      (rc = check(msg->azimuth_deg, 0.0, 360.0, "azimuth_deg", "deg", src, err)))
    return rc;
  mission_t tmp = *m;
  tmp.deployment.latitude_deg = msg->latitude_deg;
  tmp.deployment.longitude_deg = msg->longitude_deg;
  tmp.deployment.altitude_m = msg->altitude_m;
  tmp.deployment.speed_mps = msg->speed_mps;
  tmp.deployment.flight_path_deg = msg->flight_path_deg;
  tmp.deployment.azimuth_deg = msg->azimuth_deg;
  tmp.deployment.t_utc_s = msg->t_utc_s;
  if ((rc = mission_validate(&tmp, err)) != FP_OK)
    return rc;
  *m = tmp;
  return FP_OK;
}

void pio_learned_to_msg(const tracking_learned_t *l, fp_LearnedFactors *o)
{
  if (!l) {
    *o = (fp_LearnedFactors){ .rate_factor = 1.0, .rate_sigma = NAN, .rate_prior_sigma = NAN,
                       .wind_sigma_mps = NAN, .wind_prior_sigma_mps = NAN,
                       .wind_ratio = 1.0, .inflation = 1.0 };
    return;
  }
  *o = (fp_LearnedFactors){ .learning = l->on,
                     .windows = (uint32_t)l->windows,
                     .fixes_used = (uint32_t)l->fixes_used,
                     .fixes_rejected = (uint64_t)l->fixes_rejected,
                     .rate_factor = l->rate_factor,
                     .rate_sigma = l->rate_sigma,
                     .rate_prior_sigma = l->rate_prior_sigma,
                     .wind_bias_east_mps = l->wind_east_mps,
                     .wind_bias_north_mps = l->wind_north_mps,
                     .wind_sigma_mps = l->wind_sigma_mps,
                     .wind_prior_sigma_mps = l->wind_prior_sigma_mps,
                     .wind_ratio = l->wind_ratio,
                     .inflation = fmax(l->rate_inflation, l->wind_inflation) };
}

fp_status_t pio_track_from_msg(const fp_BodyTrack *msg, const traj_scenario_t *s,
                               const mission_t *m, double t_origin_utc_s, pio_track_t *out,
                               const char **reason, fp_error_t *err)
{
  char src[96];
  snprintf(src, sizeof src, "BodyTrack body %.32s seq %u", msg->body, msg->seq);
  int b = traj_scenario_find_body(s, msg->body);
  if (b < 0) {
    *reason = "track_unknown_body";
    return fp_fail(err, FP_ERR_ARG, "%s: no body of that name in the mission", src);
  }
  fp_status_t rc;
  *reason = "track_invalid";
  if ((rc = check(msg->t_utc_s, 0.0, 1e10, "t_utc_s", "s", src, err)) ||
      (rc = check(msg->latitude_deg, -FP_LAT_MAX_DEG, FP_LAT_MAX_DEG, "latitude_deg", "deg", src, err)) ||
      (rc = check(msg->longitude_deg, -FP_LON_MAX_DEG, FP_LON_MAX_DEG, "longitude_deg", "deg", src, err)) ||
      (rc = check(msg->altitude_m, m->site.altitude_m - FP_TRACK_BELOW_SITE_M,
                  FP_TRACK_ALT_MAX_M, "altitude_m", "m", src, err)) ||
      (rc = check(msg->vel_east_mps, -FP_SPEED_MAX_MPS, FP_SPEED_MAX_MPS, "vel_east_mps", "m/s",
                  src, err)) ||
      (rc = check(msg->vel_north_mps, -FP_SPEED_MAX_MPS, FP_SPEED_MAX_MPS, "vel_north_mps",
                  "m/s", src, err)) ||
      (rc = check(msg->vel_up_mps, -FP_SPEED_MAX_MPS, FP_SPEED_MAX_MPS, "vel_up_mps", "m/s", src,
                  err)) ||
      (rc = check(msg->pos_sigma_m, FP_TRACK_POS_SIGMA_MIN_M, FP_TRACK_POS_SIGMA_MAX_M,
                  "pos_sigma_m", "m", src, err)) ||
      (rc = check(msg->vel_sigma_mps, 0.001, 100.0, "vel_sigma_mps", "m/s", src, err)))
    return rc;
  if (isnan(t_origin_utc_s)) {
    *reason = "track_no_deployment";
    return fp_fail(err, FP_ERR_ARG, "%s: no DeploymentEvent yet to place it in time", src);
  }
  double t_rel = msg->t_utc_s - t_origin_utc_s;
  if (t_rel < s->body[b].t_first_s || t_rel > s->max_descent_s) {
    *reason = "track_time";
    return fp_fail(err, FP_ERR_RANGE, "%s: %.3f s after deployment is outside [%g, %g] s "
                   "(%s falls on its own from %g s)", src, t_rel, s->body[b].t_first_s,
                   s->max_descent_s, msg->body, s->body[b].t_first_s);
  }
  pio_track_t t;
  t.body = b;
  t.t_rel_s = t_rel;
  t.t_utc_s = msg->t_utc_s;
  t.seq = msg->seq;
  t.pos_3sigma_m = 3.0 * msg->pos_sigma_m;
  t.vel_3sigma_mps = 3.0 * msg->vel_sigma_mps;
  traj_state_from_track(s, msg->latitude_deg, msg->longitude_deg, msg->altitude_m,
                        msg->vel_east_mps, msg->vel_north_mps, msg->vel_up_mps, t.y);
  double h = traj_height_agl(s, t.y);
  double d = hypot(t.y[0], t.y[1]);
  if (!(h > 0.0) || d > 300e3) {
    *reason = "track_invalid";
    return fp_fail(err, FP_ERR_RANGE, "%s: %.0f m above the site and %.0f km from the "
                   "deployment point (expected above the site, within 300 km)", src, h,
                   d / 1e3);
  }
  *out = t;
  *reason = NULL; /* accepted: no reject reason */
  return FP_OK;
}

void pio_passages_reset(pio_passages_t *ps)
{
  ps->certain_below_h_m = HUGE_VAL;
  for (int j = 0; j < fp_MAX_PIPELINE_LEVELS; j++)
    ps->passed_s[j] = NAN;
}

/* Level l as pio_pipeline_to_msg writes a passed one: passed at t, no
 * figures, no containment. */
static void level_passed(fp_PipelineLevel *l, double t)
{
  l->state = fp_LEVEL_PASSED;
  l->passed_time_s = t;
  l->radius_m = l->safe_time_s = l->earliest_time_s = l->expected_time_s = NAN;
  l->east_m = l->north_m = l->mec_radius_m = l->mec_east_m = l->mec_north_m = NAN;
  l->coverage_radius_m = NAN;
  l->reach_probability = 0.0;
  l->containment._length = 0;
}

void pio_passages_apply(pio_passages_t *ps, fp_FlightPipeline *g, const pio_track_t *tr,
                        double h_tr, const pio_track_t *prev, double h_prev, bool own)
{
  if (tr && own && isfinite(h_tr) && tr->pos_3sigma_m >= 0.0)
    ps->certain_below_h_m = fmin(ps->certain_below_h_m, h_tr + tr->pos_3sigma_m);
  uint32_t n = g->levels._length < fp_MAX_PIPELINE_LEVELS ? g->levels._length
                                                          : fp_MAX_PIPELINE_LEVELS;
  for (uint32_t j = 0; j < n; j++) {
    fp_PipelineLevel *l = &g->levels._buffer[j];
    bool certain = l->h_agl_m > ps->certain_below_h_m;
    if (l->state != fp_LEVEL_PASSED && !certain)
      continue; /* reached or not by this computation: nothing known holds it */
    double t = ps->passed_s[j];
    if (isnan(t) && tr) {
      t = tr->t_rel_s;
      if (prev && h_prev > l->h_agl_m && h_prev > h_tr)
        t = prev->t_rel_s + (h_prev - l->h_agl_m) / (h_prev - h_tr) * (tr->t_rel_s - prev->t_rel_s);
    }
    if (l->state == fp_LEVEL_PASSED) {
      if (isnan(t))
        t = l->passed_time_s;
      t = fmin(t, l->passed_time_s);
    } else if (isnan(t)) {
      continue; /* certain, but no time for it (cannot happen: a track made it certain) */
    } else {
      level_passed(l, t); /* a noisier track since: the passage holds */
    }
    ps->passed_s[j] = t;
    l->passed_time_s = t;
  }
}
