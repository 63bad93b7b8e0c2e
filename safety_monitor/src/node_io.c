/* IDL conversion of the safety monitor's output (see node_io.h). */
#include "node_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/monitor_io.h"
#include "fp/text.h"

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
  fp_strcpy(msg->helicopter_id, sizeof msg->helicopter_id, heli_id);
  msg->seq = seq;
  msg->t_utc_s = t_utc_s;
  msg->overall = verdict(a->overall);
  msg->h_agl_m = NAN;
  msg->escape_heading_deg = NAN;
  mio_definition_to_msg(&a->def, &msg->definition, &msg->definition_probability);
  double nearest = INFINITY;
  /* at most the advisory's bodies (a->n beyond is a caller's error, never
   * read past the array) and the IDL sequence's 8 */
  size_t n = a->n < SAFETY_MAX_BODIES ? a->n : SAFETY_MAX_BODIES;
  n = n < 8 ? n : 8;
  for (size_t k = 0; k < n; k++) {
    const safety_body_result_t *r = &a->body[k];
    fp_BodyAdvice *b = &buf[k];
    memset(b, 0, sizeof *b);
    fp_strcpy(b->body, sizeof b->body, r->body);
    b->verdict = verdict(r->verdict);
    fp_strcpy(b->reason, sizeof b->reason, r->reason);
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
