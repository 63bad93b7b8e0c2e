/* The calm hold (see fp/calm.h). */
#include "fp/calm.h"

#include <math.h>

calm_release_t calm_release_of(const mission_t *m)
{
  return (calm_release_t){ m->decision.release_margin_fraction,
                           m->decision.release_margin_min_m };
}

void calm_hold_reset(calm_hold_t *h)
{
  for (size_t k = 0; k < PV_MAX_BODIES; k++) {
    h->held[k] = false;
    h->t_origin_utc_s[k] = NAN;
  }
}

double calm_release_margin(const calm_release_t *rel, double radius_m)
{
  return fmax(rel->fraction * radius_m, rel->min_m);
}

bool calm_within_release(const calm_release_t *rel, const calm_obs_t *o)
{
  if (o->seen == CALM_INSIDE)
    return true;
  return o->seen == CALM_OUTSIDE && !(o->margin_m > calm_release_margin(rel, o->radius_m));
}

calm_hold_by_t calm_step(calm_hold_t *h, size_t k, const calm_release_t *rel,
                         const double *t_origin_utc_s, const calm_obs_t *now,
                         const calm_obs_t *before)
{
  if (k >= PV_MAX_BODIES)
    return CALM_AS_SEEN;
  /* another deployment's pipeline: a new timeline, nothing held */
  if (h->held[k] && t_origin_utc_s && !(*t_origin_utc_s == h->t_origin_utc_s[k]))
    h->held[k] = false;
  switch (now->seen) {
  case CALM_INSIDE:
    h->held[k] = true;
    h->t_origin_utc_s[k] = t_origin_utc_s ? *t_origin_utc_s : (double)NAN;
    return CALM_AS_SEEN;
  case CALM_CLEAR:
    h->held[k] = false;
    return CALM_AS_SEEN;
  case CALM_UNKNOWN:
    return CALM_AS_SEEN; /* not safe either way: what was held stays held */
  case CALM_OUTSIDE:
    break;
  }
  if (!h->held[k])
    return CALM_AS_SEEN;
  double release = calm_release_margin(rel, now->radius_m);
  /* margins 0 and 0: the rule off, the one before as well */
  bool held_before = release > 0.0 && before && calm_within_release(rel, before);
  if (now->margin_m > release && !held_before) {
    h->held[k] = false;
    return CALM_AS_SEEN;
  }
  return now->margin_m > release ? CALM_HELD_BEFORE : CALM_HELD_MARGIN;
}
