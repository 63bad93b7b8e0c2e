/*
 * What the display cannot show and why (scene_internal.h): a body's
 * pipeline or a helicopter's verdict is no data when its input was never
 * received or its latest sample was rejected, when the process behind it is
 * lost, or when it is stale or not to be trusted (pv_distrust).  The one
 * place these rules live; the snapshot and the live exports ask here.
 */
#include "scene_internal.h"

#include <stdio.h>

/* Why body b is no data at now, or NULL when its pipeline can be drawn. */
const char *scene_body_why(const scene_t *s, const scene_body_t *b, double now, char *buf,
                           size_t len)
{
  if (b->pipe_in == SCENE_NEVER)
    return "no pipeline received";
  if (b->pipe_in == SCENE_REJECTED) {
    snprintf(buf, len, "latest pipeline rejected: %s", b->pipe_why);
    return buf;
  }
  if (!s->predictor_alive)
    return "the predictor's liveliness is lost";
  const char *why = pv_distrust(&b->pipe, now, s->max_age_s, s->max_skew_s);
  if (why) {
    snprintf(buf, len, "pipeline not usable: %s", why);
    return buf;
  }
  return NULL;
}

const char *scene_body_no_data(const scene_t *s, size_t k, double now_s, char *buf, size_t len)
{
  if (k >= s->n_bodies)
    return "no such body";
  return scene_body_why(s, &s->body[k], now_s, buf, len);
}

/* Why helicopter h's verdict cannot be shown, or NULL. */
const char *scene_heli_why(const scene_t *s, const scene_heli_t *h, double now, char *buf,
                           size_t len)
{
  if (h->state_in == SCENE_REJECTED) {
    snprintf(buf, len, "latest state rejected: %s", h->state_why);
    return buf;
  }
  if (h->adv_in == SCENE_NEVER)
    return "no advisory received";
  if (h->adv_in == SCENE_REJECTED) {
    snprintf(buf, len, "latest advisory rejected: %s", h->adv_why);
    return buf;
  }
  if (!s->monitor_alive)
    return "the safety monitor's liveliness is lost";
  /* the monitor answers a predictor's loss with NO_DATA: until it has,
   * its last verdict is not shown as if it still held */
  if (!s->predictor_alive)
    return "the predictor's liveliness is lost";
  if (!(now - h->adv.t_utc_s <= s->max_age_s)) {
    snprintf(buf, len, "advisory %.0f s old (at most %g s)", now - h->adv.t_utc_s,
             s->max_age_s);
    return buf;
  }
  if (h->adv.overall == SCENE_NO_DATA)
    return "the safety monitor says NO_DATA";
  return NULL;
}
