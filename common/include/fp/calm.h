/*
 * The calm hold (docs/topics.md, "Calm verdicts" and "Calm routes"):
 * hysteresis on the safe side only, one rule for the safety monitor's
 * verdicts (safety_calm) and the route planner's routes (route_hold).  A
 * helicopter found inside a body's pipeline before its safe time is taken
 * as inside it until a decision finds it clear of that body by time (the
 * body passed, or never reaches, the height, or the safe time came) or
 * outside by more than calm_release_margin() on the body's current pipeline
 * and, when the caller gives one, on the one before of the same deployment
 * (so a boundary that jitters by more than the margin between consecutive
 * pipelines does not release and catch the helicopter again).  It never
 * takes a helicopter as inside where the decision alone would not have
 * found it inside before, nor later than the decision does: it only keeps
 * "outside" as "inside", never the other way.  The state is per helicopter
 * (calm_hold_t) and per body; a body's pipeline of another deployment
 * (another time origin) clears it, "unknown" keeps it.  No DDS here.
 */
#ifndef FP_CALM_H
#define FP_CALM_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/mission.h"
#include "fp/pipeview.h"

/* How far outside a helicopter must be to be released. */
typedef struct calm_release {
  double fraction;           /* of the radius at the height: [0, 1] */
  double min_m;              /* at least this, m: [0, 10000] */
} calm_release_t;

/* What one decision says of one helicopter and one body. */
typedef enum calm_seen {
  CALM_INSIDE,               /* inside the radius before the safe time (AT RISK) */
  CALM_OUTSIDE,              /* outside it by margin_m (safe by distance) */
  CALM_CLEAR,                /* safe by time: passed, never reached, after the safe time */
  CALM_UNKNOWN               /* no data: not safe either way */
} calm_seen_t;

typedef struct calm_obs {
  calm_seen_t seen;
  double margin_m;           /* CALM_OUTSIDE: distance - radius (> -1 m), else unread */
  double radius_m;           /* CALM_OUTSIDE: the radius it was measured against */
} calm_obs_t;

typedef struct calm_hold {
  bool held[PV_MAX_BODIES];               /* found inside, not yet released */
  double t_origin_utc_s[PV_MAX_BODIES];   /* of the pipeline it was found inside */
} calm_hold_t;

/* What calm_step() made of an observation. */
typedef enum calm_hold_by {
  CALM_AS_SEEN,              /* the observation stands */
  CALM_HELD_MARGIN,          /* outside, within the release margin: taken as inside */
  CALM_HELD_BEFORE           /* outside beyond it, but within it (or inside) on the
                                pipeline before: taken as inside */
} calm_hold_by_t;

/* The mission's release margin (decision.release_margin_fraction,
 * decision.release_margin_min_m). */
calm_release_t calm_release_of(const mission_t *m);

/* Nothing held (a new helicopter). */
void calm_hold_reset(calm_hold_t *h);

/* The margin outside the radius beyond which a hold is released:
 * max(fraction * radius_m, min_m). */
double calm_release_margin(const calm_release_t *rel, double radius_m);

/* Whether o lies within the release margin: inside, or outside not beyond
 * calm_release_margin() of its radius. */
bool calm_within_release(const calm_release_t *rel, const calm_obs_t *o);

/*
 * One decision of body k (k < PV_MAX_BODIES) for the helicopter of h: now
 * is what the decision says on the body's current pipeline, whose time
 * origin is *t_origin_utc_s (NULL: no pipeline, which clears nothing);
 * before what it says of the same sample on the body's previous pipeline of
 * the same deployment, or NULL (only CALM_INSIDE or CALM_OUTSIDE within the
 * margin hold there; a release margin of 0 turns the rule off, the one
 * before included).  Updates h and returns whether an outside is to be
 * taken as inside (the caller says why: the two held cases).
 */
calm_hold_by_t calm_step(calm_hold_t *h, size_t k, const calm_release_t *rel,
                         const double *t_origin_utc_s, const calm_obs_t *now,
                         const calm_obs_t *before);

#endif
