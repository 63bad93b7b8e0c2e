/*
 * The helicopter safe-airspace decision of Zou 2024 (section 2.2, Fig. 3),
 * for every body's flight pipeline: at the helicopter's height above the
 * site, the time check against the body's safe time, then the space check
 * against the pipeline radius around the body's expected position, and,
 * when at risk, the escape heading straight away from that position.
 *
 * Distrust is the default (docs/topics.md, "The decision"): a body whose
 * pipeline is missing, stale, from the future, failed, not anchored in time,
 * or whose values at the helicopter's height are non-finite, inconsistent or
 * out of range gives "no data" with the reason, which a crew must treat as
 * unsafe; "safe" needs every value it rests on to be valid, and "at risk"
 * always comes with a finite escape heading.  The overall verdict is never
 * "safe" unless every required body is safe.  No DDS here.
 */
#ifndef SAFETY_SAFETY_H
#define SAFETY_SAFETY_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/calm.h"
#include "fp/pipeview.h"

#define SAFETY_MAX_BODIES PV_MAX_BODIES

typedef pv_heli_t safety_heli_t;

typedef enum safety_verdict {
  SAFETY_SAFE_BY_TIME,       /* the body is below this altitude, or never at it */
  SAFETY_SAFE_BY_DISTANCE,   /* outside the pipeline radius here */
  SAFETY_AT_RISK,            /* inside it before the safe time: fly the escape heading */
  SAFETY_NO_DATA             /* cannot tell: treat as unsafe */
} safety_verdict_t;

typedef struct safety_body_result {
  char body[PV_NAME_LEN];
  safety_verdict_t verdict;
  char reason[224];
  double h_agl_m;            /* helicopter height above the site; NAN without data */
  double time_until_safe_s;  /* 0 when safe by time; NAN without data */
  double distance_m;         /* to the expected position at this height; NAN if none */
  double radius_m;           /* pipeline radius at this height under the definition;
                                NAN if none */
  double margin_m;           /* distance - radius (negative: inside); NAN if none */
  double escape_heading_deg; /* compass, away from the expected position (at risk) */
  double away_heading_deg;   /* compass, away from the expected position, whenever
                                distance_m is finite (NAN otherwise) */
  bool held;                 /* AT RISK by the calm rule alone (safety_calm) */
} safety_body_result_t;

typedef struct safety_advisory {
  safety_verdict_t overall;  /* at risk > no data > safe */
  pv_definition_t def;       /* the pipeline radius every verdict used */
  size_t n;
  safety_body_result_t body[SAFETY_MAX_BODIES];
} safety_advisory_t;

/* How a process judges time (its own clock, fp/clock.h). */
typedef struct safety_clock {
  double now_utc_s;          /* the deciding process's clock now */
  double max_age_s;          /* a pipeline whose newest input is older is stale */
  double max_skew_s;         /* message times further ahead of now are not trusted */
} safety_clock_t;

/*
 * Decide for one helicopter sample against the pipelines of the required
 * bodies.  pipes[k] may be NULL (never received, or no live predictor).
 * The time check is made at the earlier of the sample's time and now; a
 * sample further ahead of now than max_skew_s is no data.  The space check
 * uses the radius of definition def (NULL: the envelope, as the paper;
 * pv_at_height_by): under a containment definition a body whose pipeline
 * has no upper bound at that probability where the helicopter is, is no
 * data, never judged on a smaller radius.
 */
void safety_check(const safety_heli_t *heli, const char *const *bodies, size_t n_bodies,
                  const pv_pipeline_t *const *pipes, const safety_clock_t *clk,
                  const pv_definition_t *def, safety_advisory_t *out);

/*
 * As safety_check(), and a sample that predates the body's passage of its
 * height (NO DATA there) is judged against prev[k], the body's pipeline
 * before the current one, when that one was current at the sample's time:
 * the same deployment (t_origin_utc_s), its inputs not after the sample
 * (+ max_skew_s) and not older than max_age_s at it.  prev or prev[k] may
 * be NULL (then NO DATA, as safety_check).  The reason says which pipeline.
 */
void safety_check_hist(const safety_heli_t *heli, const char *const *bodies, size_t n_bodies,
                       const pv_pipeline_t *const *pipes, const pv_pipeline_t *const *prev,
                       const safety_clock_t *clk, const pv_definition_t *def,
                       safety_advisory_t *out);

/*
 * Calm verdicts (docs/topics.md, "Calm verdicts"): the calm hold of
 * fp/calm.h (the route planner's too) on the decision: a helicopter AT RISK
 * for a body stays AT RISK for it until the decision says safe by time or
 * safe by distance beyond the release margin on the body's current pipeline
 * and, when the caller gives it, on the one before.  The state is per
 * helicopter (safety_hold_t) and per body; the caller resets it
 * (calm_hold_reset) when it forgets the helicopter.
 */
typedef calm_release_t safety_release_t;
typedef calm_hold_t safety_hold_t;

/* Apply the calm rule to a (from safety_check for the same bodies, pipes
 * as it was given) and update h (calm_step() per body, the verdicts read
 * as AT RISK: inside, safe by distance: outside by margin_m, safe by time:
 * clear, no data: unknown): a held body that the decision calls safe by
 * distance within the margin stays AT RISK (held, escape heading away
 * from the expected position, the reason saying so); so does one beyond
 * the margin on its current pipeline that before (the same sample judged
 * by safety_check against each body's previous pipeline of the same
 * deployment, or NULL; a body there NO DATA or safe by time does not
 * count; nor with a release margin of 0: the rule off) calls AT RISK or
 * safe by distance within that pipeline's margin.
 * The overall verdict is formed again. */
void safety_calm(safety_hold_t *h, const safety_release_t *rel,
                 const pv_pipeline_t *const *pipes, const safety_advisory_t *before,
                 safety_advisory_t *a);

/* Whether result r lies within the release margin (calm_within_release()
 * on it): AT RISK, or safe by distance not beyond calm_release_margin() of
 * its radius. */
bool safety_within_release(const safety_release_t *rel, const safety_body_result_t *r);

/*
 * The two rules side by side on the same advisories (the safety monitor's
 * closing lines, tools/demo's summary): the overall verdict of the plain
 * decision (safety_check_hist) and of the calm one (safety_calm on it), and
 * how often each changed from one advisory of the helicopter to the next,
 * counted as fp_monitor --timeline counts them (any of the four verdicts to
 * another).
 */
typedef struct safety_tally {
  bool have;                 /* an advisory counted */
  safety_verdict_t plain, calm;    /* the last advisory's, by each rule */
  unsigned plain_changes, calm_changes;
  unsigned long long advisories;
} safety_tally_t;

/* Count one advisory: its overall verdict by the plain and the calm rule. */
void safety_tally_add(safety_tally_t *t, safety_verdict_t plain, safety_verdict_t calm);

/* "safe by time", "safe by distance", "at risk", "no data". */
const char *safety_verdict_name(safety_verdict_t v);

#endif
