/* IDL <-> library conversions of the safety monitor (see node_io.h). */
#include "node_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

fp_status_t sio_pipeline_from_msg(const fp_FlightPipeline *msg, safety_pipeline_t *out,
                                  fp_error_t *err)
{
  char src[80];
  snprintf(src, sizeof src, "FlightPipeline body %.32s seq %llu", msg->body,
           (unsigned long long)msg->seq);
  if (msg->levels._length > SAFETY_MAX_LEVELS)
    return fp_fail(err, FP_ERR_RANGE, "%s: %u levels, at most %d", src, msg->levels._length,
                   SAFETY_MAX_LEVELS);
  if (!isfinite(msg->origin_latitude_deg) || fabs(msg->origin_latitude_deg) > 89.0 ||
      !isfinite(msg->origin_longitude_deg) || fabs(msg->origin_longitude_deg) > 180.0 ||
      !isfinite(msg->origin_altitude_m) || fabs(msg->origin_altitude_m) > 10000.0)
    return fp_fail(err, FP_ERR_RANGE, "%s: frame origin (%g, %g, %g) out of range", src,
                   msg->origin_latitude_deg, msg->origin_longitude_deg, msg->origin_altitude_m);
  if (msg->status == fp_PIPELINE_OK && !isfinite(msg->valid_from_utc_s))
    return fp_fail(err, FP_ERR_NONFINITE, "%s: valid_from_utc_s not finite", src);
  static safety_pipeline_t tmp; /* the monitor's single thread */
  memset(&tmp, 0, sizeof tmp);
  snprintf(tmp.body, sizeof tmp.body, "%s", msg->body);
  tmp.seq = msg->seq;
  tmp.status = msg->status == fp_PIPELINE_OK       ? SAFETY_PIPE_OK
               : msg->status == fp_PIPELINE_FAILED ? SAFETY_PIPE_FAILED
                                                   : SAFETY_PIPE_NO_DATA;
  tmp.t_origin_utc_s = msg->t_origin_utc_s;
  tmp.valid_from_utc_s = msg->valid_from_utc_s;
  tmp.origin_lat_deg = msg->origin_latitude_deg;
  tmp.origin_lon_deg = msg->origin_longitude_deg;
  tmp.origin_alt_m = msg->origin_altitude_m;
  tmp.n = msg->levels._length;
  for (uint32_t k = 0; k < msg->levels._length; k++) {
    const fp_PipelineLevel *l = &msg->levels._buffer[k];
    if (!isfinite(l->h_agl_m) || (k > 0 && !(l->h_agl_m > msg->levels._buffer[k - 1].h_agl_m)))
      return fp_fail(err, FP_ERR_ORDER, "%s: level %u height %g m not finite or not above "
                     "the level below", src, k, l->h_agl_m);
    if (!isnan(l->radius_m) && !(l->radius_m >= 0.0 && l->radius_m < 1e6))
      return fp_fail(err, FP_ERR_RANGE, "%s: level %u radius %g m out of range", src, k,
                     l->radius_m);
    tmp.level[k] = (safety_level_t){ l->h_agl_m, l->radius_m, l->safe_time_s, l->east_m,
                                     l->north_m };
  }
  tmp.exp_land_time_s = msg->expected_landing_time_s;
  tmp.exp_land_east_m = msg->expected_landing_east_m;
  tmp.exp_land_north_m = msg->expected_landing_north_m;
  tmp.latest_land_time_s = msg->latest_landing_time_s;
  if (msg->status == fp_PIPELINE_OK &&
      !(fabs(tmp.exp_land_east_m) < 1e6 && fabs(tmp.exp_land_north_m) < 1e6 &&
        fabs(tmp.exp_land_time_s) < 1e6 && fabs(tmp.latest_land_time_s) < 1e6))
    return fp_fail(err, FP_ERR_RANGE, "%s: expected landing (%g m, %g m, %g s) or latest "
                   "landing %g s not finite or out of range", src, tmp.exp_land_east_m,
                   tmp.exp_land_north_m, tmp.exp_land_time_s, tmp.latest_land_time_s);
  if (msg->crossings._length > SAFETY_MAX_CROSSINGS)
    return fp_fail(err, FP_ERR_RANGE, "%s: %u crossings, at most %d", src,
                   msg->crossings._length, SAFETY_MAX_CROSSINGS);
  tmp.crossing_h_agl_m = msg->crossing_h_agl_m;
  tmp.crossing_band_m = msg->crossing_band_m;
  tmp.n_cross = msg->crossings._length;
  for (uint32_t k = 0; k < msg->crossings._length; k++) {
    const fp_Crossing *x = &msg->crossings._buffer[k];
    if (!(x->time_in_s <= x->time_out_s && fabs(x->time_in_s) < 1e6 &&
          fabs(x->time_out_s) < 1e6 && fabs(x->east_m) < 1e6 && fabs(x->north_m) < 1e6 &&
          x->weight >= 0.0 && x->weight <= 1.0))
      return fp_fail(err, FP_ERR_RANGE, "%s: crossing %u (%g s to %g s at %g, %g m, weight "
                     "%g) not finite, out of range or leaving before entering", src, k,
                     x->time_in_s, x->time_out_s, x->east_m, x->north_m, x->weight);
    tmp.cross[k] = (safety_crossing_t){ x->time_in_s, x->time_out_s, x->east_m, x->north_m,
                                        x->weight };
  }
  *out = tmp;
  return FP_OK;
}

fp_status_t sio_heli_from_msg(const fp_HelicopterState *msg, safety_heli_t *out, fp_error_t *err)
{
  char src[80];
  snprintf(src, sizeof src, "HelicopterState %.32s seq %u", msg->helicopter_id, msg->seq);
  if (!isfinite(msg->t_utc_s) || msg->t_utc_s <= 0.0)
    return fp_fail(err, FP_ERR_NONFINITE, "%s: t_utc_s = %g", src, msg->t_utc_s);
  if (!(fabs(msg->latitude_deg) <= 89.0) || !(fabs(msg->longitude_deg) <= 180.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: position (%g, %g) deg out of range", src,
                   msg->latitude_deg, msg->longitude_deg);
  if (!(msg->altitude_m >= -500.0 && msg->altitude_m <= 20000.0))
    return fp_fail(err, FP_ERR_RANGE, "%s: altitude_m = %g out of range [-500, 20000]", src,
                   msg->altitude_m);
  if (msg->helicopter_id[0] == '\0')
    return fp_fail(err, FP_ERR_MISSING, "%s: empty helicopter_id", src);
  out->t_utc_s = msg->t_utc_s;
  out->lat_deg = msg->latitude_deg;
  out->lon_deg = msg->longitude_deg;
  out->alt_m = msg->altitude_m;
  return FP_OK;
}

static fp_SafetyVerdict verdict(safety_verdict_t v)
{
  switch (v) {
  case SAFETY_SAFE_BY_TIME: return fp_SAFE_BY_TIME;
  case SAFETY_SAFE_BY_DISTANCE: return fp_SAFE_BY_DISTANCE;
  case SAFETY_AT_RISK: return fp_AT_RISK;
  case SAFETY_NO_DATA: return fp_NO_DATA;
  }
  return fp_NO_DATA;
}

void sio_advisory_to_msg(const safety_advisory_t *a, const char *heli_id, uint64_t seq,
                         double t_utc_s, fp_SafetyAdvisory *msg, fp_BodyAdvice *buf)
{
  memset(msg, 0, sizeof *msg);
  snprintf(msg->helicopter_id, sizeof msg->helicopter_id, "%s", heli_id);
  msg->seq = seq;
  msg->t_utc_s = t_utc_s;
  msg->overall = verdict(a->overall);
  msg->h_agl_m = NAN;
  msg->escape_heading_deg = NAN;
  double nearest = INFINITY;
  size_t n = a->n < 8 ? a->n : 8;
  for (size_t k = 0; k < n; k++) {
    const safety_body_result_t *r = &a->body[k];
    fp_BodyAdvice *b = &buf[k];
    memset(b, 0, sizeof *b);
    snprintf(b->body, sizeof b->body, "%s", r->body);
    b->verdict = verdict(r->verdict);
    snprintf(b->reason, sizeof b->reason, "%s", r->reason);
    b->time_until_safe_s = r->time_until_safe_s;
    b->distance_m = r->distance_m;
    b->radius_m = r->radius_m;
    b->margin_m = r->margin_m;
    b->escape_heading_deg = r->escape_heading_deg;
    if (!isnan(r->h_agl_m))
      msg->h_agl_m = r->h_agl_m;
    if (r->verdict == SAFETY_AT_RISK && r->distance_m < nearest) {
      nearest = r->distance_m;
      msg->escape_heading_deg = r->escape_heading_deg;
    }
  }
  msg->bodies._buffer = buf;
  msg->bodies._length = msg->bodies._maximum = (uint32_t)n;
  msg->bodies._release = false;
}

void sio_store_init(sio_store_t *s, const mission_t *m)
{
  memset(s, 0, sizeof *s);
  fpn_strcpy(s->name_buf[0], MISSION_NAME_LEN, m->capsule.name);
  s->n_bodies = 1;
  for (int i = 0; i < m->n_parts && s->n_bodies < SAFETY_MAX_BODIES; i++)
    fpn_strcpy(s->name_buf[s->n_bodies++], MISSION_NAME_LEN, m->part[i].name);
  for (size_t k = 0; k < s->n_bodies; k++)
    s->names[k] = s->name_buf[k];
}

typedef struct store_ctx {
  sio_store_t *s;
  fpn_counters_t *c;
  const char *node;
} store_ctx_t;

static bool store_one(void *ctx, const void *sample)
{
  store_ctx_t *x = ctx;
  sio_store_t *s = x->s;
  fpn_counters_t *c = x->c;
  const char *node = x->node;
  const fp_FlightPipeline *p = sample;
  size_t k;
  for (k = 0; k < s->n_bodies; k++)
    if (strcmp(s->names[k], p->body) == 0)
      break;
  if (k == s->n_bodies) {
    fpn_reject(c, node, "pipeline_unknown_body",
               "FlightPipeline body %s is not a body of the mission", p->body);
    return false;
  }
  /* the predictor's periodic republication of what is held: no change */
  if (s->have[k] && p->seq == s->pipe[k].seq && p->status == fp_PIPELINE_OK &&
      s->pipe[k].status == SAFETY_PIPE_OK && p->valid_from_utc_s == s->pipe[k].valid_from_utc_s)
    return false;
  fp_error_t err;
  if (sio_pipeline_from_msg(p, &s->pipe[k], &err) != FP_OK) {
    fpn_reject(c, node, "pipeline_invalid", "%s", err.msg);
    return false;
  }
  fpn_accept(c);
  s->have[k] = true;
  return true;
}

bool sio_store_update(sio_store_t *s, dds_entity_t rd, fpn_counters_t *c, const char *node)
{
  store_ctx_t ctx = { s, c, node };
  bool changed;
  fpn_reject_take(c, node, FPN_TOPIC_PIPELINE, fpn_take_each(rd, store_one, &ctx, &changed));
  /* Without a live predictor (every one of a hot-standby set gone) the
   * held pipelines are not trusted; when one is back they are again (their
   * age still counts), and it republishes within its republish period. */
  dds_liveliness_changed_status_t lc;
  if (dds_get_liveliness_changed_status(rd, &lc) == 0) {
    bool alive = lc.alive_count > 0;
    if (alive != s->predictor_alive) {
      changed = true;
      fprintf(stderr, alive ? "%s: a predictor is alive\n"
                            : "%s: the predictor's liveliness was lost: no data until one "
                              "returns\n", node);
    }
    s->predictor_alive = alive;
  }
  return changed;
}

const safety_pipeline_t *sio_store_get(const sio_store_t *s, size_t k)
{
  return k < s->n_bodies && s->have[k] && s->predictor_alive ? &s->pipe[k] : NULL;
}
