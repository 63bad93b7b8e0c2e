/*
 * A body's flight pipeline as a consumer holds it (the safety monitor, the
 * route planner): the levels with an explicit state each, the landing, the
 * sampled crossings of the working altitude; its validation; and the look-up
 * of the pipeline at a height.  No DDS here (fp/monitor_io.h converts the
 * FlightPipeline topic into it).
 *
 * Invariant: every special state has its own representation, never NaN.
 * A level is REACHED (sampled trajectories cross it: radius, position, safe
 * and earliest time are finite), PASSED (the tracked body is below it since
 * passed_time_s) or NOT_REACHED (no trajectory crosses it: the body is
 * never at that height).  "Unknown" is not a level state: a pipeline whose
 * values cannot be trusted is not trusted at all (pv_distrust(),
 * pv_validate()), and a height the pipeline does not cover is an error of
 * pv_at_height(), never a guess.
 */
#ifndef FP_PIPEVIEW_H
#define FP_PIPEVIEW_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/status.h"

#define PV_MAX_LEVELS 512      /* = fp::MAX_PIPELINE_LEVELS */
#define PV_MAX_CROSSINGS 4096  /* = fp::MAX_CROSSINGS */
#define PV_MAX_CONTAINMENT 8   /* = fp::MAX_CONTAINMENT = MISSION_MAX_CONTAINMENT */
#define PV_MAX_BODIES 5
#define PV_NAME_LEN 33

/* Bounds of every value a consumer accepts (docs/topics.md). */
#define PV_MAX_ABS_M 1e6       /* positions and radii, local frame */
#define PV_MAX_ABS_S 1e6       /* times after deployment */
#define PV_MAX_H_M 1e5         /* level heights above the site */
#define PV_MAX_UTC_S 1e11      /* message times (UTC s), beyond any range's clock */

typedef enum pv_level_state {
  PV_LEVEL_REACHED,          /* trajectories cross it: the figures are finite */
  PV_LEVEL_PASSED,           /* the tracked body is below it since passed_time_s */
  PV_LEVEL_NOT_REACHED       /* no trajectory ever crosses it */
} pv_level_state_t;

/* Whether a containment radius's confidence bound could be formed. */
typedef enum pv_bound {
  PV_BOUND_FORMED,           /* the figure is finite */
  PV_BOUND_TOO_FEW_SAMPLES   /* too few effective samples in the tail: NaN, never read */
} pv_bound_t;

/* The radius about the expected position holding probability p, with its
 * interval (fp::ContainmentRadius). */
typedef struct pv_containment {
  double probability;        /* in (0, 1) */
  double radius_m;
  pv_bound_t lo_state, hi_state;
  double radius_lo_m, radius_hi_m; /* when FORMED */
  unsigned long n_eff;       /* the n of the interval */
} pv_containment_t;

typedef struct pv_level {
  double h_agl_m;
  pv_level_state_t state;
  /* REACHED only (NaN otherwise, and never read) */
  double radius_m;           /* about the expected position, holding every trajectory;
                                from pv_at_height_by(): the definition's radius */
  double safe_time_s;        /* latest crossing, after the pipeline's time origin */
  double earliest_time_s;    /* earliest crossing */
  double east_m, north_m;    /* expected position, pipeline frame */
  /* PASSED only */
  double passed_time_s;      /* when the body passed this height (after the origin) */
  /* REACHED only (0 otherwise, never read): ascending probability */
  size_t n_contain;
  pv_containment_t contain[PV_MAX_CONTAINMENT];
} pv_level_t;

/* Which radius a decision rests on (the mission's `decision` section,
 * docs/topics.md, "The decision"). */
typedef enum pv_def_kind {
  PV_DEF_ENVELOPE,           /* the paper's: radius_m, holding every trajectory */
  PV_DEF_CONTAINMENT         /* the containment radius's upper bound at probability */
} pv_def_kind_t;

typedef struct pv_definition {
  pv_def_kind_t kind;
  double probability;        /* CONTAINMENT: p in (0, 1); not read for ENVELOPE */
} pv_definition_t;

typedef enum pv_status {
  PV_PIPE_OK,
  PV_PIPE_FAILED,            /* the predictor says its last computation failed */
  PV_PIPE_NO_DATA            /* nothing computed yet */
} pv_status_t;

/* How a pipeline's sample size was chosen (fp::SampleSize): every state
 * its own value, never NaN. */
typedef enum pv_samples_mode {
  PV_SAMPLES_FIXED,          /* the mission's N: nothing below but samples is read */
  PV_SAMPLES_ADAPTIVE        /* batches until the target, the time budget or max_samples */
} pv_samples_mode_t;

typedef enum pv_stop {
  PV_STOP_FIXED,             /* exactly when FIXED */
  PV_STOP_TARGET_MET,        /* exactly when the width is FINITE and at most the target */
  PV_STOP_TIME_BUDGET,       /* target not met: the next batch would not fit the budget */
  PV_STOP_MAX_SAMPLES        /* target not met: max_samples (or the replicates' bound) */
} pv_stop_t;

typedef enum pv_width {
  PV_WIDTH_NOT_JUDGED,       /* exactly when FIXED */
  PV_WIDTH_FINITE,           /* reached_rel_ci finite, at worst_body, worst_h_agl_m */
  PV_WIDTH_INFINITE,         /* a bound of the worst radius not formed (or radius 0):
                                reached_rel_ci NaN, never read; worst_* say where */
  PV_WIDTH_NO_LEVEL          /* no computed body reaches the criterion's levels */
} pv_width_t;

typedef struct pv_sample_size {
  pv_samples_mode_t mode;
  pv_stop_t stop;
  pv_width_t reached_state;
  unsigned long samples;     /* used (FlightPipeline.samples), both modes */
  /* ADAPTIVE only (FIXED: 0, NaN, false, empty; never read) */
  unsigned long batches;     /* >= 1 */
  double target_rel_ci;      /* (0, 1] */
  double target_probability; /* (0, 1) */
  bool has_time_budget;
  double time_budget_s;      /* has_time_budget: (0, 86400] */
  unsigned long max_samples; /* >= samples */
  double reached_rel_ci;     /* FINITE: >= 0 */
  char worst_body[PV_NAME_LEN]; /* FINITE, INFINITE: not empty */
  double worst_h_agl_m;      /* FINITE, INFINITE: [0, PV_MAX_H_M] */
} pv_sample_size_t;

/* One sampled trajectory in the band about the working altitude. */
typedef struct pv_crossing {
  double t_in_s, t_out_s, east_m, north_m, weight;
} pv_crossing_t;

typedef struct pv_pipeline {
  char body[PV_NAME_LEN];
  unsigned long long seq;    /* the publication's */
  pv_status_t status;
  double t_origin_utc_s;     /* NaN: a plan, not anchored in time */
  double valid_from_utc_s;   /* newest input it used */
  double origin_lat_deg, origin_lon_deg, origin_alt_m; /* its frame; alt = site */
  double exp_land_time_s, exp_land_east_m, exp_land_north_m, latest_land_time_s;
  pv_sample_size_t sample_size; /* for display and export: no decision reads it */
  size_t n;                  /* levels, ascending h_agl_m */
  pv_level_t level[PV_MAX_LEVELS];
  /* level k's expected crossing time, REACHED only (NaN otherwise): for
   * display and export, no decision reads it */
  double expected_time_s[PV_MAX_LEVELS];
  double crossing_h_agl_m, crossing_band_m;
  size_t n_cross;
  pv_crossing_t cross[PV_MAX_CROSSINGS];
} pv_pipeline_t;

/* A helicopter sample as the decisions take it (the safety monitor's and
 * the route planner's). */
typedef struct pv_heli {
  double t_utc_s;
  double lat_deg, lon_deg, alt_m;  /* alt above the WGS-84 ellipsoid */
} pv_heli_t;

/* Check one level's values against its state (heights, finiteness,
 * earliest <= safe, bounds; a reached level's containment radii: at most
 * PV_MAX_CONTAINMENT, probabilities in (0, 1) strictly ascending, radii
 * non-decreasing, 0 <= lo <= radius <= hi <= the envelope radius (+1 mm) for
 * each bound formed, bound states known).  FP_OK or an error naming level k
 * of src. */
fp_status_t pv_level_validate(const pv_level_t *l, size_t k, const char *src, fp_error_t *err);

/* The levels alone: each valid, heights strictly ascending, no PASSED
 * level below a REACHED one (what a decision rests on; cheap enough to
 * check on every decision). */
fp_status_t pv_validate_levels(const pv_pipeline_t *p, const char *src, fp_error_t *err);

/* Check a sample-size outcome against its states (the rules of
 * pv_sample_size_t; STOP_TIME_BUDGET only with a budget).  FP_OK or an
 * error naming the field of src. */
fp_status_t pv_sample_size_validate(const pv_sample_size_t *z, const char *src,
                                    fp_error_t *err);

/*
 * Check a whole pipeline: header values (a trusted OK pipeline has a finite
 * landing and at least one level), every level (pv_level_validate), heights
 * strictly ascending, no PASSED level below a REACHED one, crossings
 * finite with t_in <= t_out and weights in [0, 1], and the sample size
 * (pv_sample_size_validate).  src names the sample in the message.
 */
fp_status_t pv_validate(const pv_pipeline_t *p, const char *src, fp_error_t *err);

/*
 * Why pipeline p cannot be trusted for a decision at now_utc_s (the
 * deciding process's own clock), or NULL when it can: not received (NULL),
 * failed, no data, a plan without a time origin, its newest input older
 * than max_age_s, or newer than now + max_skew_s.
 */
const char *pv_distrust(const pv_pipeline_t *p, double now_utc_s, double max_age_s,
                        double max_skew_s);

/*
 * pv_distrust() for a decision at height h: a stale pipeline is still
 * trusted there when the body has passed h (pv_at_height() says PASSED):
 * a passage measured by tracking stays true however old it is (a body
 * under parachute does not climb), so a landed body's last pipeline keeps
 * answering "passed" at every height it passed, and nothing else.
 */
const char *pv_distrust_at(const pv_pipeline_t *p, double now_utc_s, double max_age_s,
                           double max_skew_s, double h);

/*
 * The pipeline at height h above the site, into *out; NULL, or why the
 * pipeline cannot answer (out unchanged):
 *   - between two REACHED levels: radius and position interpolated
 *     linearly, the later safe time and the earlier earliest time;
 *   - between a REACHED level and one that is not: the REACHED one's
 *     values (trajectories start or end between them);
 *   - between levels neither REACHED: PASSED at the later passage if
 *     either is PASSED, else NOT_REACHED;
 *   - below the lowest level: the lowest level's; above the highest, its
 *     state if it is not REACHED, else an error (the pipeline stops below h);
 *   - a level it reads that is invalid (pv_level_validate) or heights out
 *     of order: an error.
 */
const char *pv_at_height(const pv_pipeline_t *p, double h, pv_level_t *out);

/*
 * As pv_at_height(), with out->radius_m the radius of definition def (NULL:
 * the envelope) at every REACHED level it reads, under the same
 * interpolation rules: for PV_DEF_CONTAINMENT the upper bound radius_hi_m
 * of the level's containment radius at def->probability (the conservative
 * end of its interval).  A REACHED level it reads with no radius at that
 * probability, or whose upper bound could not be formed, is an error (a
 * reason saying which), never a fall-back to a smaller radius.
 */
const char *pv_at_height_by(const pv_pipeline_t *p, double h, const pv_definition_t *def,
                            pv_level_t *out);

/* Level l's radius under def into *radius_m: NULL, or why there is none
 * (l must be REACHED). */
const char *pv_level_radius(const pv_level_t *l, const pv_definition_t *def, double *radius_m);

/* "envelope" or "containment p = 0.97 (upper bound)" into buf. */
const char *pv_definition_name(const pv_definition_t *def, char *buf, size_t n);

/* "reached", "passed", "not reached". */
const char *pv_level_state_name(pv_level_state_t s);

#endif
