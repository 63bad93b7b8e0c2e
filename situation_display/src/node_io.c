/* IDL conversions of the display's inputs (see node_io.h). */
#include "node_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/monitor_io.h"
#include "fp/text.h"

void dio_track_from_msg(const fp_BodyTrack *msg, scene_track_t *out)
{
  *out = (scene_track_t){ msg->t_utc_s,       msg->latitude_deg,  msg->longitude_deg,
                          msg->altitude_m,    msg->vel_east_mps,  msg->vel_north_mps,
                          msg->vel_up_mps,    msg->pos_sigma_m };
}

/* Out-of-range enum values stay out of range (scene_advisory_validate
 * names them), never silently become a verdict. */
static scene_verdict_t verdict(fp_SafetyVerdict v)
{
  switch (v) {
  case fp_SAFE_BY_TIME: return SCENE_SAFE_BY_TIME;
  case fp_SAFE_BY_DISTANCE: return SCENE_SAFE_BY_DISTANCE;
  case fp_AT_RISK: return SCENE_AT_RISK;
  case fp_NO_DATA: return SCENE_NO_DATA;
  }
  return (scene_verdict_t)(int)v;
}

fp_status_t dio_advisory_from_msg(const fp_SafetyAdvisory *msg, scene_advisory_t *out,
                                  fp_error_t *err)
{
  scene_advisory_t a;
  char src[96];
  snprintf(src, sizeof src, "SafetyAdvisory %.32s seq %llu", msg->helicopter_id,
           (unsigned long long)msg->seq);
  if (msg->bodies._length > SCENE_MAX_ADVICE || (msg->bodies._length && !msg->bodies._buffer))
    return fp_fail(err, FP_ERR_RANGE, "%s: %u bodies, at most %d", src, msg->bodies._length,
                   SCENE_MAX_ADVICE);
  memset(&a, 0, sizeof a);
  a.seq = msg->seq;
  a.t_utc_s = msg->t_utc_s;
  a.h_agl_m = msg->h_agl_m;
  a.overall = verdict(msg->overall);
  a.escape_heading_deg = msg->escape_heading_deg;
  if (mio_definition_from_msg(msg->definition, msg->definition_probability, &a.definition) !=
      FP_OK)
    return fp_fail(err, FP_ERR_RANGE, "%s: definition %d with probability %g", src,
                   (int)msg->definition, msg->definition_probability);
  a.n = msg->bodies._length;
  for (uint32_t k = 0; k < msg->bodies._length; k++) {
    const fp_BodyAdvice *b = &msg->bodies._buffer[k];
    scene_advice_t *d = &a.body[k];
    fp_strcpy(d->body, sizeof d->body, b->body);
    d->verdict = verdict(b->verdict);
    fp_strcpy(d->reason, sizeof d->reason, b->reason);
    d->time_until_safe_s = b->time_until_safe_s;
    d->distance_m = b->distance_m;
    d->radius_m = b->radius_m;
    d->margin_m = b->margin_m;
    d->escape_heading_deg = b->escape_heading_deg;
  }
  fp_status_t rc = scene_advisory_validate(&a, src, err);
  if (rc == FP_OK)
    *out = a;
  return rc;
}

fp_status_t dio_route_from_msg(const fp_SearchRoute *msg, scene_route_t *out, fp_error_t *err)
{
  char src[96];
  snprintf(src, sizeof src, "SearchRoute %.32s seq %llu", msg->helicopter_id,
           (unsigned long long)msg->seq);
  scene_route_t r;
  memset(&r, 0, sizeof r);
  r.seq = msg->seq;
  switch (msg->status) {
  case fp_ROUTE_OK: r.status = SCENE_ROUTE_OK; break;
  case fp_ROUTE_NONE: r.status = SCENE_ROUTE_NONE; break;
  case fp_ROUTE_NO_DATA: r.status = SCENE_ROUTE_NO_DATA; break;
  default: return fp_fail(err, FP_ERR_RANGE, "%s: status %d unknown", src, (int)msg->status);
  }
  fp_strcpy(r.text, sizeof r.text, msg->status_text);
  r.t_utc_s = msg->t_utc_s;
  r.t_origin_utc_s = msg->t_origin_utc_s;
  r.from_helicopter = msg->from_helicopter;
  r.start_lat_deg = msg->route.start_latitude_deg;
  r.start_lon_deg = msg->route.start_longitude_deg;
  r.landing_lat_deg = msg->landing_latitude_deg;
  r.landing_lon_deg = msg->landing_longitude_deg;
  r.heading_deg = msg->route.heading_deg;
  r.depart_time_s = msg->route.depart_time_s;
  r.arrive_time_s = msg->route.arrive_time_s;
  r.margin_expected_s = msg->margin_expected_s;
  fp_status_t rc = scene_route_validate(&r, src, err);
  if (rc == FP_OK)
    *out = r;
  return rc;
}

void dio_node_from_msg(const fp_NodeStatus *msg, double heard_mono_s, scene_node_t *out)
{
  memset(out, 0, sizeof *out);
  fp_strcpy(out->node, sizeof out->node, msg->node);
  out->t_utc_s = msg->t_utc_s;
  out->heard_mono_s = heard_mono_s;
  fp_strcpy(out->health, sizeof out->health, msg->health);
  fp_strcpy(out->clock, sizeof out->clock, msg->clock);
  out->accepted = msg->accepted;
  out->written = msg->written;
  out->write_failed = msg->write_failed;
  uint32_t n = msg->rejected._buffer ? msg->rejected._length : 0;
  for (uint32_t i = 0; i < n && out->n_rejects < SCENE_MAX_REJECTS; i++) {
    snprintf(out->reject[out->n_rejects].reason, SCENE_NAME_LEN, "%s",
             msg->rejected._buffer[i].reason);
    out->reject[out->n_rejects++].count = msg->rejected._buffer[i].count;
  }
  fp_strcpy(out->detail, sizeof out->detail, msg->detail);
}
